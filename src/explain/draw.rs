//! The frame layout shared by every explanation: a title bar, a picture
//! area (a zoomed pixel grid, or the image), a strip for plots under it,
//! and a text panel on the right; the colours, the panel's wrapping, and
//! the number formats.
//!
//! Layout and primitives only: what a frame shows is the explanation's
//! (modules `fill` and `shadows`), collecting frames is module `frames`'.

use image::RgbImage;

use crate::error::Result;
use crate::font;
use crate::overlay::{Canvas, Rgba};

/// Frame width in pixels.
pub const FRAME_W: u32 = 1040;
/// Frame height in pixels.
pub const FRAME_H: u32 = 680;
/// The picture area: x, y, width, height.
pub const AREA: (f32, f32, f32, f32) = (12.0, 36.0, 620.0, 480.0);
/// The plot strip under the picture area.
pub const STRIP: (f32, f32, f32, f32) = (12.0, 528.0, 620.0, 140.0);
/// The text panel.
pub const PANEL: (i32, i32, i32, i32) = (648, 36, 380, 632);
/// Characters per panel line.
pub const PANEL_CHARS: usize = (PANEL.2 as usize) / font::CELL_WIDTH as usize;

/// Frame background.
pub const BG: [u8; 3] = [24, 26, 30];
/// Plain text.
pub const TEXT: [u8; 3] = [225, 225, 225];
/// Headings.
pub const HEAD: [u8; 3] = [255, 205, 80];
/// Secondary text.
pub const DIM: [u8; 3] = [150, 155, 165];
/// Passing depth tests.
pub const PASS: [u8; 3] = [90, 220, 110];
/// Failing depth tests.
pub const FAIL: [u8; 3] = [255, 80, 70];
/// The current scan line.
pub const SCAN: Rgba = [70, 230, 255, 255];
/// Top-left-rule marks.
pub const RULE: Rgba = [255, 230, 40, 255];

/// Colours of the edges of the edge table, by index.
#[must_use]
pub fn edge_color(k: usize) -> Rgba {
    const C: [[u8; 3]; 6] = [
        [255, 120, 80],
        [120, 170, 255],
        [200, 120, 255],
        [120, 230, 140],
        [255, 160, 220],
        [240, 240, 120],
    ];
    let c = C[k % C.len()];
    [c[0], c[1], c[2], 255]
}

/// One line of the text panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// The text.
    pub text: String,
    /// Its colour.
    pub color: [u8; 3],
}

/// Builds a panel.
#[derive(Debug, Default, Clone)]
pub struct Panel {
    /// The lines.
    pub lines: Vec<Line>,
}

impl Panel {
    /// Adds a heading (with a blank line before it unless first).
    pub fn head(&mut self, t: impl Into<String>) {
        if !self.lines.is_empty() {
            self.blank();
        }
        self.push(t, HEAD);
    }
    /// Adds plain text.
    pub fn text(&mut self, t: impl Into<String>) {
        self.push(t, TEXT);
    }
    /// Adds dim text.
    pub fn dim(&mut self, t: impl Into<String>) {
        self.push(t, DIM);
    }
    /// Adds an empty line.
    pub fn blank(&mut self) {
        self.push("", TEXT);
    }
    /// Adds text of a colour; long text is wrapped at spaces.
    pub fn push(&mut self, t: impl Into<String>, color: [u8; 3]) {
        let t = t.into();
        let mut rest = t.as_str();
        let mut first = true;
        loop {
            let indent = if first { "" } else { "   " };
            let room = PANEL_CHARS - indent.len();
            if rest.chars().count() <= room {
                self.lines.push(Line {
                    text: format!("{indent}{rest}"),
                    color,
                });
                return;
            }
            let cut: usize = rest
                .char_indices()
                .take(room + 1)
                .filter(|(_, c)| *c == ' ')
                .map(|(i, _)| i)
                .last()
                .unwrap_or_else(|| rest.char_indices().nth(room).map_or(rest.len(), |(i, _)| i));
            let cut = if cut == 0 {
                rest.char_indices().nth(room).map_or(rest.len(), |(i, _)| i)
            } else {
                cut
            };
            self.lines.push(Line {
                text: format!("{indent}{}", &rest[..cut]),
                color,
            });
            rest = rest[cut..].trim_start();
            first = false;
        }
    }
}

/// A new frame with its title.
pub fn frame(title: &str) -> Result<Canvas> {
    let mut c = Canvas::new(FRAME_W, FRAME_H, BG)?;
    c.fill_rect(0.0, 0.0, FRAME_W as f32, 28.0, [40, 44, 52, 255]);
    c.text(12, 5, 2, title, [240, 240, 240]);
    let (x, y, w, h) = AREA;
    c.fill_rect(x, y, w, h, [14, 15, 18, 255]);
    let (x, y, w, h) = STRIP;
    c.fill_rect(x, y, w, h, [14, 15, 18, 255]);
    Ok(c)
}

/// Draws the panel's lines (as many as fit).
pub fn draw_panel(c: &mut Canvas, panel: &Panel) {
    let (x, y, _, h) = PANEL;
    let lh = font::CELL_HEIGHT as i32 + 2;
    for (k, line) in panel.lines.iter().enumerate() {
        let ty = y + k as i32 * lh;
        if ty + lh > y + h {
            c.text(x, ty, 1, "…", DIM);
            break;
        }
        c.text(x, ty, 1, &line.text, line.color);
    }
}

/// Draws `img` fitted into the picture area (nearest-neighbour, on
/// whole pixels); returns its placement (x, y, scale).
pub fn draw_image(
    c: &mut Canvas,
    img: &RgbImage,
    area: (f32, f32, f32, f32),
) -> Result<(f32, f32, f32)> {
    let (ax, ay, aw, ah) = area;
    let s = (aw / img.width() as f32).min(ah / img.height() as f32);
    let (w, h) = (
        (img.width() as f32 * s).floor(),
        (img.height() as f32 * s).floor(),
    );
    let (x, y) = ((ax + (aw - w) / 2.0).floor(), (ay + (ah - h) / 2.0).floor());
    c.blit_scaled(img, x as i32, y as i32, w as i32, h as i32);
    Ok((x, y, w / img.width() as f32))
}

/// A small number: 3 decimals, trailing zeros kept off.
#[must_use]
pub fn num(v: f64) -> String {
    crate::overlay::short(v)
}

/// A fixed-point coordinate as `n/256 = v`.
#[must_use]
pub fn fixed(v: i32) -> String {
    format!("{}/256 = {}", v, num(f64::from(v) / 256.0))
}
