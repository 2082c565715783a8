//! Collecting an explanation's frames: a drawn picture and its text
//! panel become one [`ExplainFrame`], in order.
//!
//! Shared by every explanation (the fill, the shadow look-up). It draws
//! the panel onto the picture and nothing else: the layout is module
//! `draw`'s, what a frame shows is the explanation's own.

use super::draw::{self, Panel};
use super::{ExplainFrame, Explanation};
use crate::overlay::Canvas;

/// The frames so far.
#[derive(Debug, Default)]
pub struct Frames {
    out: Vec<ExplainFrame>,
}

impl Frames {
    /// No frames yet.
    pub fn new() -> Frames {
        Frames::default()
    }

    /// Adds a frame: the picture `c` with the panel `p` drawn on it,
    /// titled `title`, shown for `delay` milliseconds.
    pub fn push(&mut self, c: Canvas, p: Panel, delay: u32, title: &str) {
        let mut c = c;
        draw::draw_panel(&mut c, &p);
        self.out.push(ExplainFrame {
            title: title.to_string(),
            text: p.lines.iter().map(|l| l.text.clone()).collect(),
            image: c.into_opaque_rgba(),
            delay_ms: delay,
        });
    }

    /// The explanation: every frame, in the order pushed.
    pub fn finish(self) -> Explanation {
        Explanation { frames: self.out }
    }
}
