//! The frames of `scanline explain --object N --triangle M`: a zoomed
//! pixel grid showing the scanline fill of one polygon step by step.
//!
//! ```text
//!  1 the scene          the triangle outlined in the finished image
//!  2 projection         snapped vertices, outcodes, clipping, the area
//!                       sign and the culling decision
//!  3 edge table         the edges, their scan-line ranges, the path the
//!                       fill takes (walk or division-free small path)
//!  4 … scan lines       per scan line: the active edge list with each
//!                       exact crossing q + r/d, the span, the pixel
//!                       centres tested, the top-left rule where a centre
//!                       lies on an edge, depth tests, interpolated values
//!  n summary            every fragment, passed or failed
//! ```
//!
//! A culled, degenerate, rejected or empty polygon gets frames saying why
//! (and, for a culled one, what the fill would have covered). Long fills
//! show several scan lines per frame, so an explanation has at most
//! [`MAX_LINE_FRAMES`] scan-line frames; every scan line is still listed.

use glam::DVec2;

use super::draw::{
    self, edge_color, fixed, num, Panel, AREA, DIM, FAIL, HEAD, PASS, RULE, SCAN, STRIP, TEXT,
};
use super::story::{plane_names, ClipOutcome, Fragment, Story};
use super::{ExplainFrame, Explanation};
use crate::error::Result;
use crate::font;
use crate::overlay::project::clip_to_rect;
use crate::overlay::{Canvas, Rgba};
use crate::raster::{first_row, FillPath, Skip, Trace, TraceLine, ONE};
use crate::scene::{Scene, Shading, Shape};

/// The most frames of scan lines; longer fills group lines.
pub const MAX_LINE_FRAMES: usize = 32;

/// The zoomed region of the image: pixels `x0..x0+cols`, `y0..y0+rows`.
#[derive(Debug, Clone, Copy)]
struct Grid {
    x0: i64,
    y0: i64,
    cols: i64,
    rows: i64,
    cell: f32,
    ox: f32,
    oy: f32,
    cropped: bool,
}

impl Grid {
    fn new(story: &Story, width: u32, height: u32) -> Grid {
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
        let cell = (AREA.2 / cols as f32)
            .min(AREA.3 / rows as f32)
            .min(48.0)
            .floor()
            .max(2.0);
        let ox = (AREA.0 + (AREA.2 - cell * cols as f32) / 2.0).floor();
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
    fn at(&self, x: f64, y: f64) -> (f32, f32) {
        (
            self.ox + ((x - self.x0 as f64) as f32) * self.cell,
            self.oy + ((y - self.y0 as f64) as f32) * self.cell,
        )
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
struct State<'a> {
    /// How many of the story's fragments are shown as filled.
    filled: usize,
    /// The current scan lines (highlighted), if any.
    lines: &'a [TraceLine],
    /// Show the would-be spans of a culled polygon.
    ghost: bool,
    /// Label the edges.
    edges: bool,
}

struct Ctx<'a> {
    s: &'a Story,
    grid: Grid,
    before: image::RgbImage,
    after: image::RgbImage,
    /// Fragment colours through the display stage.
    frag_rgb: Vec<[u8; 3]>,
    name: String,
    total: usize,
}

fn px(p: crate::raster::Point) -> DVec2 {
    DVec2::new(f64::from(p.x) / ONE as f64, f64::from(p.y) / ONE as f64)
}

fn shape_name(shape: &Shape) -> &'static str {
    match shape {
        Shape::Mesh(_) => "mesh",
        Shape::Sphere { .. } => "sphere",
        Shape::Plane { .. } => "plane",
        Shape::Cube { .. } => "cube",
        Shape::Cylinder { .. } => "cylinder",
        Shape::Torus { .. } => "torus",
        Shape::Adaptive(a) => shape_name(&a.surface),
        Shape::Terrain { .. } => "terrain",
        Shape::Polygon { .. } => "polygon",
    }
}

fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::Gouraud => "Gouraud",
        Shading::Phong => "Phong",
    }
}

/// The edge's crossing with a scan line's centre line, in pixels: the
/// DDA's exact value where the fill kept it, else from the edge itself.
fn crossing_x(trace: &Trace, c: &crate::raster::TraceCrossing, row: i64) -> f64 {
    if let Some(e) = c.exact {
        return e.x();
    }
    let e = trace.edges[c.edge];
    let (t, b) = (px(e.top), px(e.bottom));
    let yc = row as f64 + 0.5;
    t.x + (yc - t.y) * (b.x - t.x) / (b.y - t.y)
}

impl Ctx<'_> {
    fn grid_frame(&self, title: &str, state: &State<'_>) -> Result<Canvas> {
        let mut c = draw::frame(title)?;
        self.draw_grid(&mut c, state);
        Ok(c)
    }

    fn draw_grid(&self, c: &mut Canvas, st: &State<'_>) {
        let g = &self.grid;
        let s = self.s;
        let cell = g.cell;
        let ci = cell as i32;
        // Whole-pixel cells, written directly (they are most of a frame).
        let cell_at = |x: i64, y: i64| -> (i32, i32) {
            let (fx, fy) = g.at(x as f64, y as f64);
            (fx as i32, fy as i32)
        };
        // Cells: the image before the triangle, dimmed.
        for j in 0..g.rows {
            for i in 0..g.cols {
                let (x, y) = ((g.x0 + i) as u32, (g.y0 + j) as u32);
                let p = self.before.get_pixel(x, y).0;
                let d = |v: u8| ((u32::from(v) * 45 + 60 * 55) / 100) as u8;
                let (fx, fy) = cell_at(g.x0 + i, g.y0 + j);
                c.fill_px(fx, fy, ci, ci, [d(p[0]), d(p[1]), d(p[2])]);
            }
        }
        let diagonal = |c: &mut Canvas, fx: i32, fy: i32, col: Rgba, both: bool| {
            let m = ci / 5;
            let t = if ci >= 16 { 2 } else { 1 };
            for k in m..ci - m - t + 1 {
                c.blend_px(fx + k, fy + k, t, t, col);
                if both {
                    c.blend_px(fx + ci - 1 - k - (t - 1), fy + k, t, t, col);
                }
            }
        };
        // Filled fragments.
        for (k, f) in s.fragments[..st.filled].iter().enumerate() {
            if !g.contains(i64::from(f.x), i64::from(f.row)) {
                continue;
            }
            let (fx, fy) = cell_at(i64::from(f.x), i64::from(f.row));
            if f.pass {
                c.fill_px(fx, fy, ci, ci, self.frag_rgb[k]);
            } else {
                let p = self.before.get_pixel(f.x as u32, f.row as u32).0;
                c.fill_px(fx, fy, ci, ci, p);
                diagonal(c, fx, fy, [255, 255, 255, 235], true);
            }
        }
        // The would-be spans of a culled polygon: hatched.
        if st.ghost {
            if let Some(t) = &s.trace {
                for (row, x0, x1) in t.spans() {
                    for x in x0..x1 {
                        if g.contains(i64::from(x), i64::from(row)) {
                            let (fx, fy) = cell_at(i64::from(x), i64::from(row));
                            diagonal(c, fx, fy, [255, 120, 120, 210], false);
                        }
                    }
                }
            }
        }
        // Cell borders when the cells are large enough.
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
        // Pixel centres.
        if cell >= 8.0 {
            for j in 0..g.rows {
                for i in 0..g.cols {
                    let (fx, fy) = cell_at(g.x0 + i, g.y0 + j);
                    c.blend_px(fx + ci / 2 - 1, fy + ci / 2 - 1, 2, 2, [200, 200, 200, 150]);
                }
            }
        }
        // The current scan lines.
        if let Some(t) = &s.trace {
            for line in st.lines {
                let row = line.row;
                if row < g.y0 || row >= g.y0 + g.rows {
                    continue;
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
        }
        // The polygon, its edges coloured as in the edge table.
        if !s.poly.is_empty() {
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
                if st.edges {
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
        // Image coordinates along the grid's edges.
        let step = ((24.0 / cell).ceil() as i64).max(1);
        for i in (0..g.cols).step_by(step as usize) {
            let (fx, _) = g.at((g.x0 + i) as f64, 0.0);
            let t = format!("{}", g.x0 + i);
            c.text(fx as i32 + 1, (g.oy - 11.0) as i32, 1, &t, DIM);
        }
        for j in (0..g.rows).step_by(step as usize) {
            let (_, fy) = g.at(0.0, (g.y0 + j) as f64);
            let t = format!("{}", g.y0 + j);
            let w = font::text_width(&t, 1) as f32;
            c.text((g.ox - w - 2.0).max(0.0) as i32, fy as i32 + 1, 1, &t, DIM);
        }
    }

    /// The value plot and the depth plot for the given fragments, aligned
    /// with the grid's columns.
    fn strip(&self, c: &mut Canvas, range: std::ops::Range<usize>) {
        let g = &self.grid;
        // Only what is under the zoomed region's columns.
        let first = range.start;
        let all = &self.s.fragments[range];
        let frags: Vec<Fragment> = all
            .iter()
            .filter(|f| i64::from(f.x) >= g.x0 && i64::from(f.x) < g.x0 + g.cols)
            .copied()
            .collect();
        let frags = &frags[..];
        let flat_rgb = all
            .iter()
            .position(|f| i64::from(f.x) >= g.x0 && i64::from(f.x) < g.x0 + g.cols)
            .map(|k| self.frag_rgb[first + k]);
        let (sx, sy, sw, sh) = STRIP;
        let half = sh / 2.0;
        let s = self.s;
        let xs = |x: f64| g.at(x, 0.0).0;
        let (what, series): (&str, Series) = match s.shading {
            Shading::Gouraud => (
                "Gouraud: colour interpolated along the span (before the clamp)",
                (0..3)
                    .map(|k| {
                        (
                            [[255, 90, 80], [90, 220, 100], [100, 150, 255]][k],
                            frags.iter().map(|f| f.value[k]).collect(),
                        )
                    })
                    .collect(),
            ),
            Shading::Phong => (
                "Phong: the interpolated normal, renormalised (x, y, z)",
                (0..3)
                    .map(|k| {
                        (
                            [[255, 90, 80], [90, 220, 100], [100, 150, 255]][k],
                            frags
                                .iter()
                                .map(|f| f.value.try_normalize().map_or(0.0, |n| n[k]))
                                .collect(),
                        )
                    })
                    .collect(),
            ),
            Shading::Flat => ("flat: one colour for the whole polygon", Vec::new()),
        };
        c.text(sx as i32 + 4, sy as i32 + 3, 1, what, DIM);
        c.text(
            sx as i32 + 4,
            (sy + half) as i32 + 3,
            1,
            "depth 1/w: this polygon (line) vs stored (dots); larger is nearer",
            DIM,
        );
        if frags.is_empty() {
            return;
        }
        let (lo, hi) = match s.shading {
            Shading::Phong => (-1.0, 1.0),
            _ => {
                // The values' own range, at least 0.05 tall.
                let (a, b) = series
                    .iter()
                    .flat_map(|(_, v)| v.iter().copied())
                    .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
                let (a, b) = if a > b { (0.0, 1.0) } else { (a, b) };
                let m = ((0.05 - (b - a)) / 2.0).max(0.0);
                (a - m - 0.005, b + m + 0.005)
            }
        };
        let top = sy + 16.0;
        let bot = sy + half - 4.0;
        let ys = |v: f64| bot - ((v - lo) / (hi - lo).max(1e-12)) as f32 * (bot - top);
        if s.shading != Shading::Flat {
            c.text(sx as i32 + 4, top as i32 - 2, 1, &num(hi), DIM);
            c.text(sx as i32 + 4, bot as i32 - 8, 1, &num(lo), DIM);
        }
        if s.shading == Shading::Gouraud && hi > 1.0 && lo < 1.0 {
            c.segments(
                &[((sx, ys(1.0)), (sx + sw, ys(1.0)))],
                [200, 200, 200, 120],
                1.0,
                Some(3.0),
            );
        }
        if s.shading == Shading::Phong {
            c.segments(
                &[((sx, ys(0.0)), (sx + sw, ys(0.0)))],
                [200, 200, 200, 90],
                1.0,
                Some(3.0),
            );
        }
        if s.shading == Shading::Flat {
            let rgb = flat_rgb.unwrap_or([0; 3]);
            let x0 = xs(f64::from(frags[0].x));
            let x1 = xs(f64::from(frags[frags.len() - 1].x + 1));
            c.fill_rect(
                x0,
                top + 4.0,
                x1 - x0,
                bot - top - 8.0,
                [rgb[0], rgb[1], rgb[2], 255],
            );
        }
        // One polyline per span and series.
        let runs = runs_of(frags);
        for (col, vals) in &series {
            for r in &runs {
                let pts: Vec<(f32, f32)> = r
                    .clone()
                    .map(|i| (xs(f64::from(frags[i].x) + 0.5), ys(vals[i])))
                    .collect();
                c.polyline(&pts, [col[0], col[1], col[2], 255], 1.5, None);
                for p in &pts {
                    c.circle(p.0, p.1, 2.0, Some([col[0], col[1], col[2], 255]), None);
                }
            }
        }
        // Depth.
        let (qlo, qhi) = frags.iter().fold((f64::MAX, f64::MIN), |(a, b), f| {
            let st = f64::from(f.stored);
            let (mut a, mut b) = (a.min(f.q), b.max(f.q));
            if st > 0.0 {
                a = a.min(st);
                b = b.max(st);
            }
            (a, b)
        });
        let pad = ((qhi - qlo) * 0.1).max(qhi.abs() * 1e-4);
        let (qlo, qhi) = (qlo - pad, qhi + pad);
        let dtop = sy + half + 16.0;
        let dbot = sy + sh - 4.0;
        let yq = |v: f64| dbot - ((v - qlo) / (qhi - qlo)) as f32 * (dbot - dtop);
        for r in &runs {
            let pts: Vec<(f32, f32)> = r
                .clone()
                .map(|i| (xs(f64::from(frags[i].x) + 0.5), yq(frags[i].q)))
                .collect();
            c.polyline(&pts, [230, 230, 230, 255], 1.5, None);
        }
        for f in frags {
            let x = xs(f64::from(f.x) + 0.5);
            let col = if f.pass { PASS } else { FAIL };
            if f.stored > 0.0 {
                c.circle(
                    x,
                    yq(f64::from(f.stored)),
                    2.5,
                    Some([col[0], col[1], col[2], 255]),
                    None,
                );
            } else {
                c.circle(
                    x,
                    dbot - 2.0,
                    2.5,
                    None,
                    Some(([col[0], col[1], col[2], 255], 1.0)),
                );
            }
        }
    }
}

/// Plotted series: a colour and one value per fragment.
type Series = Vec<([u8; 3], Vec<f64>)>;

/// Index ranges of consecutive fragments on one scan line.
fn runs_of(frags: &[Fragment]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=frags.len() {
        if i == frags.len() || frags[i].row != frags[i - 1].row || frags[i].x != frags[i - 1].x + 1
        {
            if i > start {
                out.push(start..i);
            }
            start = i;
        }
    }
    out
}

fn intro_panel(p: &mut Panel, scene: &Scene, s: &Story, name: &str) {
    let o = &scene.objects[s.object];
    p.head("scanline explain: the scanline fill of one polygon");
    p.text(format!(
        "scene {name}: {}x{}, {} shading, {} interpolation",
        scene.image.width,
        scene.image.height,
        shading_name(s.shading),
        if s.perspective {
            "perspective-correct"
        } else {
            "screen-linear"
        }
    ));
    p.text(format!(
        "object {}: {}, material {:?}, {}",
        s.object,
        shape_name(&o.shape),
        scene.materials[o.material].name,
        if o.two_sided {
            "two-sided"
        } else {
            "one-sided"
        }
    ));
    p.text(format!(
        "triangle {}: vertices [{}, {}, {}]",
        s.triangle, s.tri[0], s.tri[1], s.tri[2]
    ));
    for k in 0..3 {
        let w = s.world[k];
        p.dim(format!(
            "  v{k} world ({}, {}, {})",
            num(w.x),
            num(w.y),
            num(w.z)
        ));
    }
}

/// Makes the frames.
pub fn frames(scene: &Scene, s: &Story, name: &str) -> Result<Explanation> {
    let (w, h) = (scene.image.width, scene.image.height);
    let grid = Grid::new(s, w, h);
    let colors: Vec<[f32; 3]> = s.fragments.iter().map(|f| f.color).collect();
    let frag_rgb = if colors.is_empty() {
        Vec::new()
    } else {
        s.after
            .display
            .apply(colors.len() as u32, 1, &colors)
            .to_rgb8()
            .pixels()
            .map(|p| p.0)
            .collect()
    };
    let ctx = Ctx {
        s,
        grid,
        before: s.before.to_rgb8(),
        after: s.after.to_rgb8(),
        frag_rgb,
        name: name.to_string(),
        total: 0,
    };
    let mut out: Vec<ExplainFrame> = Vec::new();
    let mut push = |c: Canvas, p: Panel, delay: u32, title: &str| {
        let mut c = c;
        draw::draw_panel(&mut c, &p);
        out.push(ExplainFrame {
            title: title.to_string(),
            text: p.lines.iter().map(|l| l.text.clone()).collect(),
            image: c.into_opaque_rgba(),
            delay_ms: delay,
        });
    };
    let _ = ctx.total;

    // 1. The scene.
    {
        let title = format!("the scene: object {}, triangle {}", s.object, s.triangle);
        let mut c = draw::frame(&title)?;
        let area = (
            AREA.0,
            AREA.1,
            AREA.2,
            AREA.3 + STRIP.3 + (STRIP.1 - AREA.1 - AREA.3),
        );
        let (ix, iy, k) = draw::draw_image(&mut c, &ctx.after, area)?;
        let to = |v: DVec2| (ix + v.x as f32 * k, iy + v.y as f32 * k);
        if !s.poly.is_empty() {
            let mut pts: Vec<(f32, f32)> = s.poly.iter().map(|p| to(px(p.0))).collect();
            pts.push(pts[0]);
            c.polyline(&pts, [255, 60, 200, 255], 2.0, None);
            let g = &ctx.grid;
            let (a, b) = (
                to(DVec2::new(g.x0 as f64, g.y0 as f64)),
                to(DVec2::new((g.x0 + g.cols) as f64, (g.y0 + g.rows) as f64)),
            );
            c.stroke_rect(
                a.0 - 2.0,
                a.1 - 2.0,
                b.0 - a.0 + 4.0,
                b.1 - a.1 + 4.0,
                SCAN,
                1.0,
            );
        }
        let mut p = Panel::default();
        intro_panel(&mut p, scene, s, &ctx.name);
        p.head("what follows");
        p.text("projection and snapping to the 1/256-pixel grid; clipping and back-face culling; the edge table; then the fill, scan line by scan line: the active edge list, the span, the pixel centres, the top-left rule, the depth test and the interpolated values; last, every pixel the polygon produced.");
        if !s.poly.is_empty() {
            p.dim("magenta: the polygon; cyan: the zoomed region");
        }
        push(c, p, 2500, &title);
    }

    // 2. Projection, clipping, culling.
    {
        let title = "projection, clipping and culling".to_string();
        let mut c = if s.poly.is_empty() {
            let mut c = draw::frame(&title)?;
            draw::draw_image(&mut c, &ctx.after, AREA)?;
            c
        } else {
            ctx.grid_frame(
                &title,
                &State {
                    filled: 0,
                    lines: &[],
                    ghost: false,
                    edges: false,
                },
            )?
        };
        let mut p = Panel::default();
        p.head("clip space: (x, y, w) = P·V·M·p, w the distance");
        for k in 0..3 {
            let cl = s.clip[k];
            let code = s.codes[k];
            let outside = match code {
                0 => "inside".to_string(),
                _ if cl.z < 0.0 => format!(
                    "behind the eye (w < 0): outside {}",
                    plane_names(code).join(", ")
                ),
                _ => format!("outside {}", plane_names(code).join(", ")),
            };
            p.text(format!(
                "v{k} ({}, {}, {})  {outside}",
                num(cl.x),
                num(cl.y),
                num(cl.z)
            ));
        }
        match &s.clipping {
            ClipOutcome::Inside => p.text("every vertex inside: no clipping"),
            ClipOutcome::Rejected { planes } => {
                let names = plane_names(*planes);
                let more = if names.len() > 1 {
                    format!(" (and the {} planes too)", names[1..].join(", "))
                } else {
                    String::new()
                };
                p.push(
                    format!("all three vertices are outside the {} plane{more}: the triangle is rejected without clipping and never reaches the fill", names[0]),
                    FAIL,
                );
            }
            ClipOutcome::Clipped { planes, n } => {
                p.text(format!(
                    "clipped in homogeneous space (before the divide) against {}: 3 → {n} vertices{}",
                    plane_names(*planes).join(", "),
                    if *n < 3 { ", nothing left" } else { "" }
                ));
                p.dim("new vertices (c…) are interpolated from the inside end toward the outside one, so a shared edge clips to the same bits");
            }
        }
        if !s.poly.is_empty() {
            p.head("screen: x = (x/w + 1)·W/2, y = (1 − y/w)·H/2, snapped");
            for (pt, q, name) in &s.poly {
                p.text(format!("{name} x {}", fixed(pt.x)));
                p.text(format!("   y {}   1/w {}", fixed(pt.y), num(*q)));
            }
            p.head("facing: twice the signed area of the snapped polygon");
            p.text(format!("2A = {} (1/256 px)²", s.area2));
            let verdict = if s.area2 == 0 {
                "zero: no area".to_string()
            } else if s.area2 < 0 {
                "negative: counter-clockwise in world terms, a front face".into()
            } else {
                "positive: a back face".into()
            };
            p.text(verdict);
            if s.mirrored {
                p.dim("the model matrix mirrors, so the winding is reversed");
            }
            match s.culled {
                Some(why) => p.push(format!("→ {why}"), FAIL),
                None if s.back => p.push(
                    "→ a back face of a two-sided object: drawn with its normal flipped",
                    PASS,
                ),
                None => p.push("→ drawn", PASS),
            }
        }
        if s.poly.is_empty() {
            c.label(
                AREA.0 as i32 + 8,
                AREA.1 as i32 + 8,
                1,
                "nothing of the triangle reaches the screen",
                [255, 120, 110],
            );
        }
        push(c, p, 3000, &title);
    }

    let Some(trace) = &s.trace else {
        // Rejected (or nothing left after clipping): two more frames.
        let mut p = Panel::default();
        p.head("the clip volume");
        p.text("near: w ≥ near, far: w ≤ far (w the distance along the view axis)");
        p.text("guard band: |x| ≤ g·w and |y| ≤ g·w keep every snapped coordinate within ±2^21 pixels, so no vertex with w ≤ 0 is divided and nothing overflows");
        p.text("geometry inside the guard band but off screen is not clipped: the fill discards it per scan line and span");
        let mut c = draw::frame("the clip volume")?;
        draw::draw_image(&mut c, &ctx.after, AREA)?;
        push(c, p, 3000, "the clip volume");
        let mut p = Panel::default();
        p.head("the fill");
        p.text("no polygon: no edge table, no scan line, no pixel");
        let mut c = draw::frame("the fill: nothing to do")?;
        draw::draw_image(&mut c, &ctx.after, AREA)?;
        push(c, p, 2000, "the fill: nothing to do");
        let mut p = Panel::default();
        intro_panel(&mut p, scene, s, &ctx.name);
        p.head("summary");
        p.push("rejected by clipping: 0 pixels", FAIL);
        let mut c = draw::frame("summary")?;
        draw::draw_image(&mut c, &ctx.after, AREA)?;
        push(c, p, 4000, "summary");
        return Ok(Explanation { frames: out });
    };

    // 3. The edge table.
    {
        let title = "the edge table".to_string();
        let c = ctx.grid_frame(
            &title,
            &State {
                filled: 0,
                lines: &[],
                ghost: false,
                edges: true,
            },
        )?;
        let mut p = Panel::default();
        edge_table_panel(&mut p, s, trace, ctx.grid.cropped);
        push(c, p, 3500, &title);
    }

    if let Some(why) = s.culled {
        let title = "what the fill would have covered".to_string();
        let c = ctx.grid_frame(
            &title,
            &State {
                filled: 0,
                lines: &[],
                ghost: true,
                edges: true,
            },
        )?;
        let mut p = Panel::default();
        p.head("not filled");
        p.push(format!("the polygon is {why}"), FAIL);
        p.text(format!(
            "had it been drawn, the fill would have covered {} pixels (hatched) on {} scan lines",
            trace
                .spans()
                .iter()
                .map(|(_, a, b)| (b - a) as usize)
                .sum::<usize>(),
            trace.lines.len()
        ));
        if s.area2 > 0 {
            p.dim("a one-sided object's back faces cannot be seen from outside a closed surface: culling them halves the work");
        }
        push(c, p, 3500, &title);
        let mut p = Panel::default();
        intro_panel(&mut p, scene, s, &ctx.name);
        p.head("summary");
        p.push("culled: 0 pixels written", FAIL);
        let c = ctx.grid_frame(
            "summary",
            &State {
                filled: 0,
                lines: &[],
                ghost: false,
                edges: false,
            },
        )?;
        push(c, p, 4000, "summary");
        return Ok(Explanation { frames: out });
    }

    // 4. Scan lines.
    let lines = &trace.lines;
    if lines.is_empty() {
        let title = "the fill: no scan line".to_string();
        let c = ctx.grid_frame(
            &title,
            &State {
                filled: 0,
                lines: &[],
                ghost: false,
                edges: true,
            },
        )?;
        let mut p = Panel::default();
        p.head("no pixel centre inside");
        p.text(format!(
            "scan lines {}..{}, columns {}..{}: the bounding box holds no pixel centre, so the fill returns at once (most triangles of a finely tessellated mesh end here)",
            trace.rows.0, trace.rows.1, trace.cols.0, trace.cols.1
        ));
        push(c, p, 3000, &title);
    } else {
        let per = lines.len().div_ceil(MAX_LINE_FRAMES);
        let groups: Vec<&[TraceLine]> = lines.chunks(per).collect();
        let mut shown = 0;
        for (gi, group) in groups.iter().enumerate() {
            let last = group[group.len() - 1].row;
            let done = s
                .fragments
                .iter()
                .take_while(|f| i64::from(f.row) <= last)
                .count();
            let now = &s.fragments[shown..done];
            let title = if group.len() == 1 {
                format!("scan line {} ({}/{})", group[0].row, gi + 1, groups.len())
            } else {
                format!(
                    "scan lines {}..={} ({}/{})",
                    group[0].row,
                    last,
                    gi + 1,
                    groups.len()
                )
            };
            let mut c = ctx.grid_frame(
                &title,
                &State {
                    filled: done,
                    lines: group,
                    ghost: false,
                    edges: false,
                },
            )?;
            ctx.strip(&mut c, shown..done);
            let mut p = Panel::default();
            line_panel(&mut p, s, trace, group, now);
            push(c, p, if group.len() == 1 { 900 } else { 1100 }, &title);
            shown = done;
        }
    }

    // 5. Summary.
    {
        let title = "summary".to_string();
        let mut c = ctx.grid_frame(
            &title,
            &State {
                filled: s.fragments.len(),
                lines: &[],
                ghost: false,
                edges: false,
            },
        )?;
        ctx.strip(&mut c, 0..s.fragments.len());
        let mut p = Panel::default();
        intro_panel(&mut p, scene, s, &ctx.name);
        summary_panel(&mut p, s, trace, &ctx);
        push(c, p, 4000, &title);
    }
    Ok(Explanation { frames: out })
}

fn path_text(trace: &Trace) -> String {
    let (cw, rh) = (trace.cols.1 - trace.cols.0, trace.rows.1 - trace.rows.0);
    match trace.path {
        FillPath::Empty => "no pixel centre in the bounding box: nothing to fill".into(),
        FillPath::Small => format!("the small path: the box holds {cw}×{rh} centres (at most 6×4), so no edge table is built; each edge's crossing is found by testing the box's columns, E(x) = (256x + 128 − x0)·dy − (yc − y0)·dx ≥ 0, without a division"),
        FillPath::Walk => format!("the walk: {cw}×{rh} centres in the box; edge table, active edge list and an exact integer DDA"),
    }
}

fn edge_table_panel(p: &mut Panel, s: &Story, trace: &Trace, cropped: bool) {
    p.head(match trace.path {
        FillPath::Walk => "edge table: non-horizontal edges by first scan line",
        _ => "the polygon's edges",
    });
    let name = |k: usize| s.poly.get(k).map_or("?".to_string(), |v| v.2.clone());
    let n = s.poly.len();
    for (k, e) in trace.edges.iter().enumerate() {
        let (t, b) = (px(e.top), px(e.bottom));
        let dxdy = (b.x - t.x) / (b.y - t.y);
        p.push(
            format!(
                "e{k} {}→{}  rows {}..{}  dx/dy {}",
                name(e.from),
                name((e.from + 1) % n),
                e.start,
                e.end,
                num(dxdy)
            ),
            {
                let c = edge_color(k);
                [c[0], c[1], c[2]]
            },
        );
        p.dim(format!(
            "   top ({}, {})  bottom ({}, {})",
            num(t.x),
            num(t.y),
            num(b.x),
            num(b.y)
        ));
    }
    for (from, why) in &trace.skipped {
        let edge = format!("{}→{}", name(*from), name((from + 1) % n));
        match why {
            Skip::Horizontal => {
                let y = s.poly[*from].0.y;
                p.text(format!(
                    "{edge}: horizontal at y = {}, left out",
                    num(f64::from(y) / 256.0)
                ));
                if (i64::from(y) - 128) % 256 == 0 {
                    let row = first_row(y);
                    let top = s.poly.iter().all(|v| v.0.y >= y);
                    p.push(
                        if top {
                            format!("   it runs through the centres of row {row}: a top edge, so they are in (rows start at the first centre ≥ y_top)")
                        } else {
                            format!("   it runs through the centres of row {row}: a bottom edge, so they are out (rows stop before y_bottom)")
                        },
                        [RULE[0], RULE[1], RULE[2]],
                    );
                } else {
                    p.dim(
                        "   the half-open row ranges of its neighbours decide the rows it bounds",
                    );
                }
            }
            Skip::NoScanLine => p.text(format!("{edge}: crosses no scan line's centre, left out")),
        }
    }
    p.head("how it is filled");
    p.text(path_text(trace));
    p.text(format!(
        "scan lines {}..{} (centres at y = row + 0.5), columns {}..{}",
        trace.rows.0, trace.rows.1, trace.cols.0, trace.cols.1
    ));
    p.dim("fill rule: a pixel is in when its centre is; a centre exactly on an edge is in only for a left edge or a top edge (the top-left rule), so polygons sharing an edge cover each pixel once");
    if cropped {
        p.dim("(the polygon is large: the grid shows a crop of it)");
    }
}

fn crossing_text(s: &Story, trace: &Trace, c: &crate::raster::TraceCrossing, row: i64) -> String {
    let n = s.poly.len();
    let e = trace.edges[c.edge];
    let name = |k: usize| s.poly.get(k).map_or("?".to_string(), |v| v.2.clone());
    let edge = format!("e{} {}→{}", c.edge, name(e.from), name((e.from + 1) % n));
    match c.exact {
        Some(x) => format!(
            "{edge}: x = {} + {}/{} + 0.5 = {} → first centre {}{}",
            x.q,
            x.r,
            x.d,
            num(x.x()),
            c.x,
            if x.r == 0 { " (on it)" } else { "" }
        ),
        None => format!(
            "{edge}: x ≈ {} → first centre {} (by testing columns)",
            num(crossing_x(trace, c, row)),
            c.x
        ),
    }
}

fn line_panel(p: &mut Panel, s: &Story, trace: &Trace, group: &[TraceLine], now: &[Fragment]) {
    let line = &group[group.len() - 1];
    if group.len() > 1 {
        p.head(format!("scan lines {}..={}", group[0].row, line.row));
        for l in &group[..group.len() - 1] {
            let act: Vec<String> = l
                .active
                .iter()
                .map(|c| format!("e{} {}", c.edge, num(crossing_x(trace, c, l.row))))
                .collect();
            let spans: Vec<String> = l.spans.iter().map(|(a, b)| format!("[{a}, {b})")).collect();
            p.dim(format!(
                "row {}: {} → span {}",
                l.row,
                act.join(" | "),
                if spans.is_empty() {
                    "none".into()
                } else {
                    spans.join(" ")
                }
            ));
        }
    }
    p.head(format!(
        "scan line {}: centres at y = {}.5",
        line.row, line.row
    ));
    let entering: Vec<String> = trace
        .edges
        .iter()
        .enumerate()
        .filter(|(_, e)| e.start == line.row)
        .map(|(k, _)| format!("e{k}"))
        .collect();
    let leaving: Vec<String> = trace
        .edges
        .iter()
        .enumerate()
        .filter(|(_, e)| e.end == line.row)
        .map(|(k, _)| format!("e{k}"))
        .collect();
    if trace.path == FillPath::Walk {
        if !entering.is_empty() {
            p.dim(format!(
                "added from the edge table: {}",
                entering.join(", ")
            ));
        }
        if !leaving.is_empty() {
            p.dim(format!("dropped (ended): {}", leaving.join(", ")));
        }
    }
    p.text(if trace.path == FillPath::Walk {
        "active edge list, sorted by crossing:"
    } else {
        "crossings (small path):"
    });
    for c in &line.active {
        let col = edge_color(c.edge);
        p.push(
            format!("  {}", crossing_text(s, trace, c, line.row)),
            [col[0], col[1], col[2]],
        );
    }
    if line.spans.is_empty() {
        p.text("no span: the crossings enclose no centre");
    }
    for &(a, b) in &line.spans {
        p.text(format!(
            "span [{a}, {b}): {} pixel{}, centres x + 0.5 in [{a}.5, {b})",
            b - a,
            if b - a == 1 { "" } else { "s" }
        ));
    }
    if line
        .active
        .iter()
        .any(|c| c.x < 0 || c.x > i64::from(s.after.width))
    {
        p.dim(format!(
            "(crossings beyond the image are clamped to its columns 0..{})",
            s.after.width
        ));
    }
    // The top-left rule where a centre is exactly on an edge.
    for (k, c) in line.active.iter().enumerate() {
        if c.on_centre() {
            let left = k % 2 == 0;
            p.push(
                format!(
                    "top-left rule: centre ({}, {}) lies on e{}: a {} edge, so it is {}",
                    c.x,
                    line.row,
                    c.edge,
                    if left { "left" } else { "right" },
                    if left { "in" } else { "out" }
                ),
                [RULE[0], RULE[1], RULE[2]],
            );
        }
    }
    if line.row == trace.rows.0
        && trace.skipped.iter().any(|(f, w)| {
            *w == Skip::Horizontal
                && (i64::from(s.poly[*f].0.y) - 128) % 256 == 0
                && first_row(s.poly[*f].0.y) == line.row
        })
    {
        p.push(
            "top-left rule: this row's centres lie on the horizontal top edge: in",
            [RULE[0], RULE[1], RULE[2]],
        );
    }
    let on_line: Vec<&Fragment> = now
        .iter()
        .filter(|f| i64::from(f.row) == line.row)
        .collect();
    if !on_line.is_empty() {
        p.text("depth test (1/w as f32 > stored; larger is nearer):");
        let show = |f: &Fragment| {
            let stored = if f.stored > 0.0 {
                num(f64::from(f.stored))
            } else {
                "0 (empty)".into()
            };
            let (op, verdict) = if f.pass {
                (">", "pass")
            } else {
                ("≤", "fail")
            };
            let value = match s.shading {
                Shading::Gouraud => format!(
                    "  I ({}, {}, {})",
                    num(f.value.x),
                    num(f.value.y),
                    num(f.value.z)
                ),
                Shading::Phong => {
                    let n = f.value.try_normalize().unwrap_or_default();
                    format!("  N ({}, {}, {})", num(n.x), num(n.y), num(n.z))
                }
                Shading::Flat => String::new(),
            };
            (
                format!("  x {}: {} {op} {stored} {verdict}{value}", f.x, num(f.q),),
                if f.pass { PASS } else { FAIL },
            )
        };
        let n = on_line.len();
        for (i, f) in on_line.iter().enumerate() {
            if n > 12 && i == 5 {
                p.dim(format!("  … {} more …", n - 10));
            }
            if n > 12 && (5..n - 5).contains(&i) {
                continue;
            }
            let (t, col) = show(f);
            p.push(t, col);
        }
        let pass = on_line.iter().filter(|f| f.pass).count();
        p.dim(format!("{pass} passed, {} failed", n - pass));
    }
    match s.shading {
        Shading::Gouraud => p.dim(format!(
            "Gouraud: colours lit at the vertices, interpolated {}",
            if s.perspective {
                "perspective-correct (I/w stepped, divided by 1/w)"
            } else {
                "linearly in screen space"
            }
        )),
        Shading::Phong => {
            p.dim("Phong: position and normal interpolated, the model evaluated per pixel")
        }
        Shading::Flat => p.dim("flat: the polygon's one colour (face normal, centroid)"),
    }
}

fn summary_panel(p: &mut Panel, s: &Story, trace: &Trace, ctx: &Ctx<'_>) {
    p.head("summary");
    let n = s.fragments.len();
    let pass = s.fragments.iter().filter(|f| f.pass).count();
    p.text(format!(
        "{} scan lines, {} spans, {n} pixels covered",
        trace.lines.len(),
        trace.spans().len()
    ));
    p.push(
        format!("{pass} passed the depth test and were written"),
        PASS,
    );
    if n > pass {
        p.push(
            format!("{} failed: something nearer was already there", n - pass),
            FAIL,
        );
    }
    let w = s.after.width as usize;
    let visible = s
        .fragments
        .iter()
        .filter(|f| f.pass && s.after.depth[f.row as usize * w + f.x as usize] == f.q as f32)
        .count();
    p.text(format!(
        "{visible} of them are still visible in the finished image"
    ));
    if visible < pass {
        p.dim("(later polygons nearer to the eye covered the rest)");
    }
    if s.shading != Shading::Flat {
        p.dim("the plots: the interpolated values and the depth along every span");
    }
    let _ = &ctx.after;
    p.dim("shadow masks, if any, are applied after the fill: see --stage shadows");
    let _ = (TEXT, HEAD);
}
