//! The zoomed pixel grid of the fill's frames: the region around the
//! polygon, cell by cell, with what one frame shows drawn on it in
//! layers (the image before the polygon, the fragments filled so far, the
//! current scan lines with their crossings, spans and tested centres, the
//! polygon's edges, and the image coordinates along the border).
//!
//! It only draws what the story already holds: no fill, no depth test
//! and no text panel here (those are the story's and `panels`').

use glam::DVec2;

use super::super::draw::{self, edge_color, AREA, DIM, RULE, SCAN};
use super::super::story::Story;
use super::Ctx;
use crate::error::Result;
use crate::font;
use crate::overlay::project::clip_to_rect;
use crate::overlay::{Canvas, Rgba};
use crate::raster::{Trace, TraceCrossing, TraceLine, ONE};

/// The zoomed region of the image: pixels `x0..x0+cols`, `y0..y0+rows`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Grid {
    pub(super) x0: i64,
    pub(super) y0: i64,
    pub(super) cols: i64,
    pub(super) rows: i64,
    pub(super) cell: f32,
    pub(super) ox: f32,
    pub(super) oy: f32,
    pub(super) cropped: bool,
}

impl Grid {
    pub(super) fn new(story: &Story, width: u32, height: u32) -> Grid {
        let (mut xl, mut xh, mut yl, mut yh) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (p, _, _) in &story.poly {
            let (x, y) = (f64::from(p.x) / ONE as f64, f64::from(p.y) / ONE as f64);
            xl = xl.min(x);
            xh = xh.max(x);
            yl = yl.min(y);
            yh = yh.max(y);
        }
        if story.poly.is_empty() {
            (xl, xh, yl, yh) = (0.0, f64::from(width), 0.0, f64::from(height));
        }
        let (w, h) = (i64::from(width), i64::from(height));
        let mut x0 = ((xl.floor() as i64) - 1).clamp(0, w - 1);
        let mut x1 = ((xh.ceil() as i64) + 1).clamp(x0 + 1, w);
        let mut y0 = ((yl.floor() as i64) - 1).clamp(0, h - 1);
        let mut y1 = ((yh.ceil() as i64) + 1).clamp(y0 + 1, h);
        let (max_c, max_r) = ((AREA.2 / 4.0) as i64, (AREA.3 / 4.0) as i64);
        let mut cropped = false;
        if x1 - x0 > max_c {
            let c = (x0 + x1) / 2;
            x0 = (c - max_c / 2).clamp(0, w - max_c.min(w));
            x1 = (x0 + max_c).min(w);
            cropped = true;
        }
        if y1 - y0 > max_r {
            let c = (y0 + y1) / 2;
            y0 = (c - max_r / 2).clamp(0, h - max_r.min(h));
            y1 = (y0 + max_r).min(h);
            cropped = true;
        }
        let (cols, rows) = (x1 - x0, y1 - y0);
        let place = |left: f32, width: f32| {
            let cell = (width / cols as f32)
                .min(AREA.3 / rows as f32)
                .min(48.0)
                .floor()
                .max(2.0);
            (cell, (left + (width - cell * cols as f32) / 2.0).floor())
        };
        let (mut cell, mut ox) = place(AREA.0, AREA.2);
        // The row labels go left of the grid: when the widest (a large
        // image's five-digit rows) does not fit there, the grid moves
        // right and shrinks rather than have them run into it.
        let label = font::text_width(&format!("{}", y1 - 1), 1) as f32 + 2.0;
        if ox < label {
            (cell, ox) = place(label, AREA.0 + AREA.2 - label);
        }
        let oy = (AREA.1 + (AREA.3 - cell * rows as f32) / 2.0).floor();
        Grid {
            x0,
            y0,
            cols,
            rows,
            cell,
            ox,
            oy,
            cropped,
        }
    }

    /// Image coordinates (pixels) to frame coordinates.
    pub(super) fn at(&self, x: f64, y: f64) -> (f32, f32) {
        (
            self.ox + ((x - self.x0 as f64) as f32) * self.cell,
            self.oy + ((y - self.y0 as f64) as f32) * self.cell,
        )
    }

    /// The frame pixel of the top-left corner of pixel (x, y)'s cell
    /// (whole-pixel cells are written directly: they are most of a frame).
    fn cell_at(&self, x: i64, y: i64) -> (i32, i32) {
        let (fx, fy) = self.at(x as f64, y as f64);
        (fx as i32, fy as i32)
    }

    fn contains(&self, x: i64, y: i64) -> bool {
        x >= self.x0 && x < self.x0 + self.cols && y >= self.y0 && y < self.y0 + self.rows
    }

    fn clip_rect(&self) -> (f32, f32, f32, f32) {
        (
            self.ox,
            self.oy,
            self.cell * self.cols as f32,
            self.cell * self.rows as f32,
        )
    }
}

/// What is on the grid in one frame.
pub(super) struct State<'a> {
    /// How many of the story's fragments are shown as filled.
    pub(super) filled: usize,
    /// The current scan lines (highlighted), if any.
    pub(super) lines: &'a [TraceLine],
    /// Show the would-be spans of a culled polygon.
    pub(super) ghost: bool,
    /// Label the edges.
    pub(super) edges: bool,
}

impl State<'_> {
    /// Nothing filled, no scan line, no hatching; edges labelled or not.
    pub(super) fn plain(edges: bool) -> State<'static> {
        State {
            filled: 0,
            lines: &[],
            ghost: false,
            edges,
        }
    }
}

/// A fixed-point point in pixels.
pub(super) fn px(p: crate::raster::Point) -> DVec2 {
    DVec2::new(f64::from(p.x) / ONE as f64, f64::from(p.y) / ONE as f64)
}

/// The edge's crossing with a scan line's centre line, in pixels: the
/// DDA's exact value where the fill kept it, else from the edge itself.
pub(super) fn crossing_x(trace: &Trace, c: &TraceCrossing, row: i64) -> f64 {
    if let Some(e) = c.exact {
        return e.x();
    }
    let e = trace.edges[c.edge];
    let (t, b) = (px(e.top), px(e.bottom));
    let yc = row as f64 + 0.5;
    t.x + (yc - t.y) * (b.x - t.x) / (b.y - t.y)
}

/// A diagonal across the cell of `ci` pixels at (fx, fy), and the other
/// one too when `both`.
fn diagonal(c: &mut Canvas, ci: i32, fx: i32, fy: i32, col: Rgba, both: bool) {
    let m = ci / 5;
    let t = if ci >= 16 { 2 } else { 1 };
    for k in m..ci - m - t + 1 {
        c.blend_px(fx + k, fy + k, t, t, col);
        if both {
            c.blend_px(fx + ci - 1 - k - (t - 1), fy + k, t, t, col);
        }
    }
}

impl Ctx<'_> {
    /// A new frame titled `title` with the grid as `state` has it.
    pub(super) fn grid_frame(&self, title: &str, state: &State<'_>) -> Result<Canvas> {
        let mut c = draw::frame(title)?;
        self.draw_grid(&mut c, state);
        Ok(c)
    }

    /// The grid's layers, bottom first.
    fn draw_grid(&self, c: &mut Canvas, st: &State<'_>) {
        self.draw_cells(c);
        self.draw_fragments(c, st.filled);
        if st.ghost {
            self.draw_ghost(c);
        }
        self.draw_lattice(c);
        if let Some(t) = &self.s.trace {
            for line in st.lines {
                self.draw_scan_line(c, t, line);
            }
        }
        self.draw_polygon(c, st.edges);
        self.draw_coordinates(c);
    }

    /// Cells: the image before the triangle, dimmed.
    fn draw_cells(&self, c: &mut Canvas) {
        let g = &self.grid;
        let ci = g.cell as i32;
        for j in 0..g.rows {
            for i in 0..g.cols {
                let (x, y) = ((g.x0 + i) as u32, (g.y0 + j) as u32);
                let p = self.before.get_pixel(x, y).0;
                let d = |v: u8| ((u32::from(v) * 45 + 60 * 55) / 100) as u8;
                let (fx, fy) = g.cell_at(g.x0 + i, g.y0 + j);
                c.fill_px(fx, fy, ci, ci, [d(p[0]), d(p[1]), d(p[2])]);
            }
        }
    }

    /// The first `filled` fragments: their colour if they passed the
    /// depth test, else the old pixel crossed out.
    fn draw_fragments(&self, c: &mut Canvas, filled: usize) {
        let g = &self.grid;
        let ci = g.cell as i32;
        for (k, f) in self.s.fragments[..filled].iter().enumerate() {
            if !g.contains(i64::from(f.x), i64::from(f.row)) {
                continue;
            }
            let (fx, fy) = g.cell_at(i64::from(f.x), i64::from(f.row));
            if f.pass {
                c.fill_px(fx, fy, ci, ci, self.frag_rgb[k]);
            } else {
                let p = self.before.get_pixel(f.x as u32, f.row as u32).0;
                c.fill_px(fx, fy, ci, ci, p);
                diagonal(c, ci, fx, fy, [255, 255, 255, 235], true);
            }
        }
    }

    /// The would-be spans of a culled polygon: hatched.
    fn draw_ghost(&self, c: &mut Canvas) {
        let g = &self.grid;
        let ci = g.cell as i32;
        if let Some(t) = &self.s.trace {
            for (row, x0, x1) in t.spans() {
                for x in x0..x1 {
                    if g.contains(i64::from(x), i64::from(row)) {
                        let (fx, fy) = g.cell_at(i64::from(x), i64::from(row));
                        diagonal(c, ci, fx, fy, [255, 120, 120, 210], false);
                    }
                }
            }
        }
    }

    /// Cell borders and pixel centres, when the cells are large enough.
    fn draw_lattice(&self, c: &mut Canvas) {
        let g = &self.grid;
        let cell = g.cell;
        let ci = cell as i32;
        if cell >= 6.0 {
            let (x, y, w, h) = g.clip_rect();
            let (x, y, w, h) = (x as i32, y as i32, w as i32, h as i32);
            for i in 0..=g.cols as i32 {
                c.blend_px(x + i * ci, y, 1, h, [0, 0, 0, 110]);
            }
            for j in 0..=g.rows as i32 {
                c.blend_px(x, y + j * ci, w, 1, [0, 0, 0, 110]);
            }
        }
        if cell >= 8.0 {
            for j in 0..g.rows {
                for i in 0..g.cols {
                    let (fx, fy) = g.cell_at(g.x0 + i, g.y0 + j);
                    c.blend_px(fx + ci / 2 - 1, fy + ci / 2 - 1, 2, 2, [200, 200, 200, 150]);
                }
            }
        }
    }

    /// One current scan line: highlighted, the centres tested on it, its
    /// spans outlined, its crossings, and centres exactly on an edge.
    fn draw_scan_line(&self, c: &mut Canvas, t: &Trace, line: &TraceLine) {
        let g = &self.grid;
        let cell = g.cell;
        let ci = cell as i32;
        let row = line.row;
        if row < g.y0 || row >= g.y0 + g.rows {
            return;
        }
        let (lx, ly) = g.at(g.x0 as f64, row as f64 + 0.5);
        let rx = lx + g.cols as f32 * cell;
        c.blend_px(
            lx as i32,
            (ly - cell / 2.0) as i32,
            (rx - lx) as i32,
            ci,
            [70, 230, 255, 28],
        );
        c.segments(
            &[((lx, ly), (rx, ly))],
            [SCAN[0], SCAN[1], SCAN[2], 160],
            1.0,
            None,
        );
        // Centres tested on this line: within the box's columns.
        if cell >= 6.0 {
            let r = (cell / 6.0).clamp(1.5, 5.0);
            for x in t.cols.0..t.cols.1 {
                if !g.contains(x, row) {
                    continue;
                }
                let inside = line
                    .spans
                    .iter()
                    .any(|&(a, b)| x >= i64::from(a) && x < i64::from(b));
                let (fx, fy) = g.at(x as f64 + 0.5, row as f64 + 0.5);
                if inside {
                    c.circle(
                        fx,
                        fy,
                        r,
                        Some([255, 255, 255, 255]),
                        Some(([0, 0, 0, 255], 1.0)),
                    );
                } else {
                    c.circle(fx, fy, r, None, Some(([230, 230, 230, 220], 1.0)));
                }
            }
        }
        // Span outlines.
        for &(a, b) in &line.spans {
            let (a, b) = (i64::from(a).max(g.x0), i64::from(b).min(g.x0 + g.cols));
            if a < b {
                let (fx, fy) = g.at(a as f64, row as f64);
                c.stroke_rect(
                    fx,
                    fy,
                    (b - a) as f32 * cell,
                    cell,
                    [255, 255, 255, 255],
                    2.0,
                );
            }
        }
        // Crossings, and centres exactly on an edge.
        for cr in &line.active {
            let x = crossing_x(t, cr, row);
            if x < g.x0 as f64 || x > (g.x0 + g.cols) as f64 {
                continue;
            }
            let (fx, fy) = g.at(x, row as f64 + 0.5);
            let col = edge_color(cr.edge);
            let d = (cell / 5.0).clamp(3.0, 7.0);
            c.fill_polygon(
                &[(fx, fy - d), (fx + d, fy), (fx, fy + d), (fx - d, fy)],
                col,
            );
            if cr.on_centre() && g.contains(cr.x, row) {
                let (cx, cy) = g.at(cr.x as f64 + 0.5, row as f64 + 0.5);
                let ring = (cell / 3.0).clamp(3.0, 12.0);
                c.circle(cx, cy, ring, None, Some((RULE, 2.0)));
            }
        }
    }

    /// The polygon, its edges coloured as in the edge table (labelled when
    /// `edges`), and its named vertices.
    fn draw_polygon(&self, c: &mut Canvas, edges: bool) {
        let g = &self.grid;
        let s = self.s;
        if s.poly.is_empty() {
            return;
        }
        let n = s.poly.len();
        let lo = DVec2::new(g.x0 as f64, g.y0 as f64);
        let hi = DVec2::new((g.x0 + g.cols) as f64, (g.y0 + g.rows) as f64);
        let edge_of = |from: usize| {
            s.trace
                .as_ref()
                .and_then(|t| t.edges.iter().position(|e| e.from == from))
        };
        for k in 0..n {
            let (a, b) = (px(s.poly[k].0), px(s.poly[(k + 1) % n].0));
            let col = match edge_of(k) {
                Some(e) => edge_color(e),
                None => [170, 170, 170, 255],
            };
            let dash = if edge_of(k).is_none() {
                Some(4.0)
            } else {
                None
            };
            // Only the part inside the zoomed region.
            let Some((t0, t1)) = clip_to_rect(a, b, lo, hi) else {
                continue;
            };
            let (a, b) = (a + (b - a) * t0, a + (b - a) * t1);
            c.segments(&[(g.at(a.x, a.y), g.at(b.x, b.y))], col, 2.0, dash);
            if edges {
                if let Some(e) = edge_of(k) {
                    let m = (a + b) * 0.5;
                    let (fx, fy) = g.at(m.x, m.y);
                    c.label(
                        fx as i32 + 4,
                        fy as i32 - 4,
                        1,
                        &format!("e{e}"),
                        [col[0], col[1], col[2]],
                    );
                }
            }
        }
        let centre = s.poly.iter().map(|p| px(p.0)).sum::<DVec2>() / n as f64;
        for (p, _, name) in &s.poly {
            let v = px(*p);
            if v.x < lo.x || v.y < lo.y || v.x > hi.x || v.y > hi.y {
                continue;
            }
            let (fx, fy) = g.at(v.x, v.y);
            c.circle(
                fx,
                fy,
                4.0,
                Some([255, 255, 255, 255]),
                Some(([0, 0, 0, 255], 1.0)),
            );
            let out = (v - centre).try_normalize().unwrap_or(DVec2::X);
            let lx = fx + out.x as f32 * 14.0 - 6.0;
            let ly = fy + out.y as f32 * 14.0 - 5.0;
            c.label(lx as i32, ly as i32, 1, name, [255, 255, 255]);
        }
    }

    /// Image coordinates along the grid's edges.
    fn draw_coordinates(&self, c: &mut Canvas) {
        let g = &self.grid;
        // Column labels one widest label (and a gap) apart, so that
        // five-digit coordinates of a large image never run together;
        // row labels a text height apart at least.
        let widest = font::text_width(&format!("{}", g.x0 + g.cols - 1), 1) as f32 + 6.0;
        let step = ((widest.max(24.0) / g.cell).ceil() as i64).max(1);
        for i in (0..g.cols).step_by(step as usize) {
            let (fx, _) = g.at((g.x0 + i) as f64, 0.0);
            let t = format!("{}", g.x0 + i);
            c.text(fx as i32 + 1, (g.oy - 11.0) as i32, 1, &t, DIM);
        }
        let tall = font::CELL_HEIGHT as f32 + 4.0;
        let step = ((tall.max(24.0) / g.cell).ceil() as i64).max(1);
        for j in (0..g.rows).step_by(step as usize) {
            let (_, fy) = g.at(0.0, (g.y0 + j) as f64);
            let t = format!("{}", g.y0 + j);
            let w = font::text_width(&t, 1) as f32;
            c.text((g.ox - w - 2.0).max(0.0) as i32, fy as i32 + 1, 1, &t, DIM);
        }
    }
}
