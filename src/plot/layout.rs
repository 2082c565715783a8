//! Where everything of a figure goes, in pixels, before anything is
//! drawn: the text scale, the header (title and subtitle), the panels'
//! plot areas with room for their ticks and labels, and the legend rows.
//!
//! ```text
//!  ┌──────────────────── figure ────────────────────┐
//!  │        title (1.5× text, if it fits)           │  header
//!  │   subtitle parts, flowed into lines            │
//!  │ (a) panel title        │ (b) panel title       │
//!  │ y ┌──────────┐         │ y ┌──────────┐ y2     │  one column per
//!  │   │   area   │         │   │   area   │        │  panel; margins from
//!  │   └──────────┘         │   └──────────┘        │  the tick labels
//!  │     x label            │     x label           │
//!  │  ── entry   ── entry   ● entry                 │  legend rows, centred
//!  └────────────────────────────────────────────────┘
//! ```
//!
//! Sizes are multiples of the character cell (`ch`, `cw`: the bitmap
//! font's cell at the figure's integer text scale), so a figure keeps its
//! proportions at every size. Layout is pure arithmetic on the texts and
//! axes: testable without pixels, and the same numbers everywhere.
//!
//! What it does not do: draw (module `figure`) or choose ticks (module
//! `axis`).

use super::axis::Axis;
use crate::font;

/// A pixel rectangle: left, top, width, height.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rect {
    /// Left edge.
    pub x: f32,
    /// Top edge.
    pub y: f32,
    /// Width.
    pub w: f32,
    /// Height.
    pub h: f32,
}

impl Rect {
    /// The right edge.
    #[must_use]
    pub fn right(&self) -> f32 {
        self.x + self.w
    }
    /// The bottom edge.
    #[must_use]
    pub fn bottom(&self) -> f32 {
        self.y + self.h
    }
    /// Whether the two rectangles share interior pixels.
    #[must_use]
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.x < o.right() && o.x < self.right() && self.y < o.bottom() && o.y < self.bottom()
    }
}

/// The sizes of a figure, from its integer text scale: every font pixel is
/// `scale`×`scale`, and lines, ticks and gaps grow with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Style {
    /// Text scale, 1..=8.
    pub scale: u32,
}

impl Style {
    /// The scale for a figure of `width`×`height`: 1 up to 600×310, one
    /// more per 600×310, at most 8.
    #[must_use]
    pub fn for_size(width: u32, height: u32) -> Style {
        Style {
            scale: (width / 600).min(height / 310).clamp(1, 8),
        }
    }
    /// Character (line) height in pixels.
    #[must_use]
    pub fn ch(&self) -> f32 {
        (font::CELL_HEIGHT * self.scale) as f32
    }
    /// Character width in pixels.
    #[must_use]
    pub fn cw(&self) -> f32 {
        (font::CELL_WIDTH * self.scale) as f32
    }
    /// Width of `text` in pixels.
    #[must_use]
    pub fn text_width(&self, text: &str) -> f32 {
        font::text_width(text, self.scale) as f32
    }
    /// The plain line width of curves.
    #[must_use]
    pub fn line_width(&self) -> f32 {
        1.25 * self.scale as f32
    }
    /// The width of axis lines and ticks.
    #[must_use]
    pub fn axis_width(&self) -> f32 {
        (0.75 * self.scale as f32).max(1.0)
    }
    /// Length of a major tick.
    #[must_use]
    pub fn tick(&self) -> f32 {
        self.ch() * 0.5
    }
    /// Length of a minor tick.
    #[must_use]
    pub fn minor_tick(&self) -> f32 {
        self.ch() * 0.28
    }
    /// The radius of a marker.
    #[must_use]
    pub fn marker_size(&self) -> f32 {
        self.ch() * 0.3
    }
    /// Gap between the figure's edge and anything in it.
    #[must_use]
    pub fn pad(&self) -> f32 {
        self.ch() * 0.5
    }
}

/// A panel: its title, axes and (after [`Figure::layout`]) its plot area.
///
/// [`Figure::layout`]: super::Figure::layout
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// Drawn above the area, left-aligned; may be empty.
    pub title: String,
    /// The horizontal axis, under the area.
    pub x: Axis,
    /// The vertical axis, left of the area.
    pub y: Axis,
    /// A second vertical axis right of the area: its own range over the
    /// same pixels (the stored value next to the voltage).
    pub y2: Option<Axis>,
    /// The plot area in pixels; set by the layout.
    pub area: Rect,
}

/// Room a panel needs around its area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// Left of the area: ticks, tick labels, the rotated y label.
    pub left: f32,
    /// Right of the area.
    pub right: f32,
    /// Above the area: the panel title.
    pub top: f32,
    /// Under the area: ticks, tick labels, the x label and a gap.
    pub bottom: f32,
}

impl Axes {
    /// A panel with a title and two axes, not yet placed.
    #[must_use]
    pub fn new(title: &str, x: Axis, y: Axis) -> Axes {
        Axes {
            title: title.to_owned(),
            x,
            y,
            y2: None,
            area: Rect::default(),
        }
    }

    /// The same panel with a right-hand axis.
    #[must_use]
    pub fn with_y2(mut self, y2: Axis) -> Axes {
        self.y2 = Some(y2);
        self
    }

    /// The pixel column of x (beyond the area for values outside the
    /// range; `None` where the axis has no place for it).
    #[must_use]
    pub fn px(&self, x: f64) -> Option<f32> {
        let f = self.x.fraction(x)?;
        Some(self.area.x + f as f32 * self.area.w)
    }

    /// The pixel row of y on the left axis (up is larger y).
    #[must_use]
    pub fn py(&self, y: f64) -> Option<f32> {
        let f = self.y.fraction(y)?;
        Some(self.area.bottom() - f as f32 * self.area.h)
    }

    /// The pixel row of y on the right axis, if there is one.
    #[must_use]
    pub fn py2(&self, y: f64) -> Option<f32> {
        let f = self.y2.as_ref()?.fraction(y)?;
        Some(self.area.bottom() - f as f32 * self.area.h)
    }

    /// The pixel of a data point on the left axis.
    #[must_use]
    pub fn point(&self, (x, y): (f64, f64)) -> Option<(f32, f32)> {
        Some((self.px(x)?, self.py(y)?))
    }

    /// The room the panel needs around its area at `st`'s sizes.
    #[must_use]
    pub fn margins(&self, st: &Style) -> Margins {
        let ch = st.ch();
        let side = |axis: &Axis| {
            let labels = label_width(axis, st);
            let title = if axis.title().is_empty() {
                0.0
            } else {
                ch * 1.8
            };
            st.tick() + ch * 0.3 + labels + title
        };
        let half_last_x = axis_end_half(&self.x, st);
        Margins {
            left: side(&self.y),
            right: match &self.y2 {
                Some(y2) => side(y2),
                None => (ch * 1.5).max(half_last_x + ch * 0.3),
            },
            top: if self.title.is_empty() { ch } else { ch * 2.5 },
            bottom: if self.x.title().is_empty() {
                ch * 3.0
            } else {
                ch * 4.4
            },
        }
    }
}

/// The widest tick label of an axis.
pub(super) fn label_width(axis: &Axis, st: &Style) -> f32 {
    axis.tick_labels()
        .iter()
        .map(|(_, l)| st.text_width(l))
        .fold(0.0, f32::max)
}

/// Half the width of the label of the axis's last tick (it overhangs the
/// area's right edge).
fn axis_end_half(axis: &Axis, st: &Style) -> f32 {
    axis.tick_labels()
        .last()
        .map_or(0.0, |(_, l)| st.text_width(l) / 2.0)
}

/// How plot areas are shaped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aspect {
    /// Square areas, all the same size (the largest every panel fits).
    Square,
    /// As large as each column allows, all the same height.
    Fill,
}

/// The figure's title and the parameters under it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Header {
    /// One line, centred; drawn larger if it fits.
    pub title: String,
    /// Short parts ("γ = 2.2"), joined by ", " into as few centred lines
    /// as fit the width.
    pub parts: Vec<String>,
}

/// A line's look.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Opaque colour.
    pub color: [u8; 3],
    /// Width in pixels.
    pub width: f32,
    /// Dash and gap length in pixels, if dashed.
    pub dash: Option<f32>,
}

/// The shape of a scatter marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A filled disc.
    Circle,
    /// A filled square, sides parallel to the axes.
    Square,
    /// A filled square on its corner.
    Diamond,
    /// A filled triangle, point up.
    Triangle,
    /// A diagonal cross (×) of two strokes: see-through, for dense data.
    Cross,
}

/// A scatter marker's look: filled shapes get a white rim so that
/// overlapping markers stay apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Its shape.
    pub shape: Shape,
    /// Opaque colour.
    pub color: [u8; 3],
    /// The radius of a circle marker in pixels; the other shapes are sized
    /// to look about as heavy (a square of half side 0.85·size, a diamond
    /// of half diagonal size, a triangle in a circle of 1.2·size).
    pub size: f32,
}

/// How a legend entry's sample is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sample {
    /// A short stretch of line.
    Line(Line),
    /// One marker.
    Marker(Marker),
    /// A stretch of line with a marker on it.
    LineMarker(Line, Marker),
}

/// One legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// What the entry looks like in the plot.
    pub sample: Sample,
    /// What it is.
    pub label: String,
}

/// The legend under the panels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Legend {
    /// Entries in reading order.
    pub entries: Vec<Entry>,
}

impl Legend {
    /// Adds an entry.
    pub fn push(&mut self, sample: Sample, label: impl Into<String>) {
        self.entries.push(Entry {
            sample,
            label: label.into(),
        });
    }
}

/// One legend entry placed: its index, the rectangle of its sample and the
/// top-left corner of its label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// Index into [`Legend::entries`].
    pub entry: usize,
    /// Where the sample is drawn (its vertical middle is the label's).
    pub sample: Rect,
    /// Top-left corner of the label text.
    pub text: (f32, f32),
    /// The whole entry, sample and label.
    pub bounds: Rect,
}

/// A line of text placed: top-left corner and scale.
#[derive(Debug, Clone, PartialEq)]
pub struct TextLine {
    /// The text.
    pub text: String,
    /// Left edge.
    pub x: f32,
    /// Top edge.
    pub y: f32,
    /// Text scale.
    pub scale: u32,
}

/// Everything placed.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Title and subtitle lines.
    pub header: Vec<TextLine>,
    /// The legend entries, row by row.
    pub legend: Vec<Placed>,
    /// The rectangle the legend rows take (zero height without a legend).
    pub legend_box: Rect,
}

/// Sample length, gap to the label and gap to the next entry, in ch.
const SAMPLE: f32 = 2.6;
const SAMPLE_GAP: f32 = 0.6;
const ENTRY_GAP: f32 = 2.0;
/// Legend row pitch, in ch.
const ROW: f32 = 1.5;

/// Places the header, the panels' areas (written into `panels`) and the
/// legend on a `width`×`height` figure.
#[must_use]
pub fn layout(
    st: &Style,
    (width, height): (f32, f32),
    header: &Header,
    panels: &mut [Axes],
    legend: &Legend,
    aspect: Aspect,
) -> Layout {
    let ch = st.ch();
    let header_lines = header_lines(st, width, header);
    let subtitles = header_lines.len().saturating_sub(1) as f32;
    let top = ch * (2.9 + 1.2 * subtitles);
    let rows = legend_rows(st, width, legend);
    let legend_h = rows.len() as f32 * ch * ROW;
    let legend_top = if rows.is_empty() {
        height - st.pad()
    } else {
        height - ch * 0.9 - legend_h
    };
    let placed = place_legend(st, width, legend, &rows, legend_top);
    place_panels(st, width, (top, legend_top), panels, aspect);
    Layout {
        header: header_lines,
        legend: placed,
        legend_box: Rect {
            x: 0.0,
            y: legend_top,
            w: width,
            h: legend_h,
        },
    }
}

/// The title (at 1.5× if it fits) and the subtitle parts flowed into lines
/// (each shrunk until it fits), all centred.
fn header_lines(st: &Style, width: f32, header: &Header) -> Vec<TextLine> {
    let (s, ch) = (st.scale, st.ch());
    let mut out = Vec::new();
    let centred = |text: &str, scale: u32, y: f32| TextLine {
        text: text.to_owned(),
        x: ((width - font::text_width(text, scale) as f32) / 2.0).round(),
        y,
        scale,
    };
    let big = s + s / 2;
    let ts = if font::text_width(&header.title, big) as f32 <= width - 2.0 * ch {
        big
    } else {
        s
    };
    out.push(centred(&header.title, ts, (ch * 0.8).floor()));
    let avail = width - ch;
    let mut lines: Vec<String> = Vec::new();
    for part in &header.parts {
        match lines.last_mut() {
            Some(line) if st.text_width(&format!("{line}, {part}")) <= avail => {
                line.push_str(", ");
                line.push_str(part);
            }
            _ => lines.push(part.clone()),
        }
    }
    for (i, line) in lines.iter().enumerate() {
        let mut ss = s;
        while ss > 1 && font::text_width(line, ss) as f32 > avail {
            ss -= 1;
        }
        out.push(centred(line, ss, (ch * (2.9 + 1.2 * i as f32)).floor()));
    }
    out
}

/// Width of one legend entry: sample, gap, label, gap to the next.
fn entry_width(st: &Style, label: &str) -> f32 {
    st.ch() * (SAMPLE + SAMPLE_GAP + ENTRY_GAP) + st.text_width(label)
}

/// The entries' indices flowed into rows that fit the width.
fn legend_rows(st: &Style, width: f32, legend: &Legend) -> Vec<Vec<usize>> {
    let avail = width - 2.0 * st.ch();
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = f32::INFINITY;
    for (i, e) in legend.entries.iter().enumerate() {
        let w = entry_width(st, &e.label);
        if used + w > avail {
            rows.push(Vec::new());
            used = 0.0;
        }
        if let Some(row) = rows.last_mut() {
            row.push(i);
        }
        used += w;
    }
    rows
}

/// Each row centred, from `top` down.
fn place_legend(
    st: &Style,
    width: f32,
    legend: &Legend,
    rows: &[Vec<usize>],
    top: f32,
) -> Vec<Placed> {
    let (s, ch) = (st.scale as f32, st.ch());
    let mut out = Vec::new();
    for (r, row) in rows.iter().enumerate() {
        let label = |i: usize| legend.entries[i].label.as_str();
        let total: f32 =
            row.iter().map(|&i| entry_width(st, label(i))).sum::<f32>() - ch * ENTRY_GAP;
        let mut x = ((width - total) / 2.0).round();
        let ty = (top + r as f32 * ch * ROW).round();
        let mid = ty + font::CAP_HEIGHT as f32 * s / 2.0 + s;
        for &i in row {
            let sample_w = ch * SAMPLE;
            let tx = x + sample_w + ch * SAMPLE_GAP;
            let w = entry_width(st, label(i)) - ch * ENTRY_GAP;
            out.push(Placed {
                entry: i,
                sample: Rect {
                    x,
                    y: mid - ch * 0.5,
                    w: sample_w,
                    h: ch,
                },
                text: (tx, ty),
                bounds: Rect {
                    x,
                    y: ty.min(mid - ch * 0.5),
                    w,
                    h: ch,
                },
            });
            x += entry_width(st, label(i));
        }
    }
    out
}

/// Each panel in its own equal column between `top` and `bottom`, its
/// area inside the margins its axes need.
fn place_panels(
    st: &Style,
    width: f32,
    (top, bottom): (f32, f32),
    panels: &mut [Axes],
    aspect: Aspect,
) {
    if panels.is_empty() {
        return;
    }
    let pad = st.pad();
    let col = (width - 2.0 * pad) / panels.len() as f32;
    let margins: Vec<Margins> = panels.iter().map(|p| p.margins(st)).collect();
    let inner = |k: usize| {
        let m = margins[k];
        (col - m.left - m.right, bottom - top - m.top - m.bottom)
    };
    let height = (0..panels.len())
        .map(|k| inner(k).1)
        .fold(f32::INFINITY, f32::min);
    let side = (0..panels.len())
        .map(|k| inner(k).0)
        .fold(height, f32::min)
        .max(10.0)
        .round();
    for (k, p) in panels.iter_mut().enumerate() {
        let m = margins[k];
        let x0 = pad + k as f32 * col + m.left;
        let (w, h) = match aspect {
            Aspect::Square => (side, side),
            Aspect::Fill => (inner(k).0.max(10.0).round(), height.max(10.0).round()),
        };
        p.area = Rect {
            x: (x0 + (inner(k).0 - w) / 2.0).round(),
            y: (top + m.top).round(),
            w,
            h,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::axis::Scale;

    fn line() -> Line {
        Line {
            color: [0, 0, 0],
            width: 1.0,
            dash: None,
        }
    }

    #[test]
    fn data_maps_to_pixels() {
        let mut a = Axes::new("", Axis::linear(0.0, 2.0, "x"), Axis::log(0.01, 100.0, "y"))
            .with_y2(Axis::linear(0.0, 255.0, ""));
        a.area = Rect {
            x: 100.0,
            y: 50.0,
            w: 400.0,
            h: 200.0,
        };
        assert_eq!(a.px(0.0), Some(100.0));
        assert_eq!(a.px(1.0), Some(300.0));
        assert_eq!(a.px(2.0), Some(500.0));
        assert_eq!(a.px(3.0), Some(700.0)); // outside: beyond the area
                                            // Up is smaller rows; a decade is a quarter of the height.
        assert_eq!(a.py(0.01), Some(250.0));
        assert_eq!(a.py(1.0), Some(150.0));
        assert_eq!(a.py(100.0), Some(50.0));
        assert_eq!(a.py(0.0), None);
        assert_eq!(a.point((1.0, 1.0)), Some((300.0, 150.0)));
        assert_eq!(a.py2(255.0), Some(50.0));
        assert_eq!(
            Axes::new("", Axis::linear(0.0, 1.0, ""), Axis::linear(0.0, 1.0, "")).py2(1.0),
            None
        );
    }

    /// A legend of `n` entries with long labels.
    fn legend(n: usize) -> Legend {
        let mut l = Legend::default();
        for i in 0..n {
            l.push(
                Sample::Line(line()),
                format!("entry number {i} with a long label"),
            );
        }
        l
    }

    #[test]
    fn legend_rows_fit_and_stay_clear_of_the_panels() {
        for (w, h, n) in [(1200.0, 720.0, 5), (640.0, 340.0, 7), (900.0, 900.0, 12)] {
            let st = Style::for_size(w as u32, h as u32);
            let header = Header {
                title: "A title".into(),
                parts: vec!["one part".into(), "another part".into()],
            };
            let mut panels = vec![
                Axes::new(
                    "(a)",
                    Axis::linear(0.0, 1.5, "volts").with_unit("V"),
                    Axis::linear(0.0, 1.0, "I"),
                ),
                Axes::new("(b)", Axis::log(1e-3, 10.0, "t"), Axis::log(1e-6, 1.0, "e"))
                    .with_y2(Axis::linear(0.0, 65535.0, "stored value")),
            ];
            let lay = layout(
                &st,
                (w, h),
                &header,
                &mut panels,
                &legend(n),
                Aspect::Square,
            );
            assert_eq!(lay.legend.len(), n);
            assert!(lay.legend_box.bottom() <= h, "{w}x{h}");
            // More than one row at these widths, each entry inside the
            // figure, no two overlapping.
            assert!(lay.legend.iter().any(|p| p.text.1 > lay.legend[0].text.1));
            for (i, p) in lay.legend.iter().enumerate() {
                assert!(p.bounds.x >= 0.0 && p.bounds.right() <= w, "{p:?}");
                assert!(p.bounds.bottom() <= h + 0.5, "{p:?}");
                for q in &lay.legend[i + 1..] {
                    assert!(!p.bounds.overlaps(&q.bounds), "{p:?} {q:?}");
                }
            }
            for p in &panels {
                // The area, its x tick labels and x label end above the
                // legend; its side labels stay inside the figure.
                let m = p.margins(&st);
                let below = p.area.bottom() + st.ch() * 3.1;
                assert!(
                    below < lay.legend_box.y,
                    "{w}x{h}: {below} {:?}",
                    lay.legend_box
                );
                assert!(
                    p.area.x - m.left >= 0.0 && p.area.right() + m.right <= w,
                    "{p:?}"
                );
                assert!(p.area.y - m.top >= lay.header.last().unwrap().y + st.ch());
                for e in &lay.legend {
                    assert!(!e.bounds.overlaps(&p.area));
                }
            }
            // Square and the same size.
            assert_eq!(panels[0].area.w, panels[0].area.h);
            assert_eq!(panels[0].area.w, panels[1].area.w);
            assert!(panels[0].area.right() < panels[1].area.x);
        }
    }

    #[test]
    fn margins_grow_with_the_tick_labels() {
        let st = Style { scale: 1 };
        let narrow = Axes::new("", Axis::linear(0.0, 1.0, ""), Axis::linear(0.0, 1.0, "y"));
        let wide = Axes::new("", Axis::linear(0.0, 1.0, ""), Axis::log(1e-9, 1.0, "y"));
        assert!(wide.margins(&st).left > narrow.margins(&st).left);
        let right = narrow.clone().with_y2(Axis::linear(0.0, 65535.0, "stored"));
        assert!(right.margins(&st).right > narrow.margins(&st).right + st.cw() * 5.0);
        assert_eq!(Axis::fit(Scale::Linear, &[], "").min, 0.0);
    }

    #[test]
    fn header_flows_parts_into_lines() {
        let st = Style { scale: 1 };
        let header = Header {
            title: "T".into(),
            parts: (0..20).map(|i| format!("part {i}")).collect(),
        };
        let lines = header_lines(&st, 300.0, &header);
        assert!(lines.len() > 2);
        for l in &lines[1..] {
            assert!(st.text_width(&l.text) <= 300.0 - st.ch());
            assert!(l.x >= 0.0);
        }
        let all: Vec<&str> = lines[1..].iter().flat_map(|l| l.text.split(", ")).collect();
        assert_eq!(all.len(), 20);
        assert_eq!(all[19], "part 19");
    }
}
