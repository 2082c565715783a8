//! The frames of the clip explanation, one function each, in the order
//! `explain_clip` makes them: the triangle in homogeneous coordinates,
//! one frame per plane clipped against, the divide and the snap.
//!
//! The pictures are two views of clip space, w (the distance along the
//! view) across and x (above) or y (below) up, with the planes as lines:
//! near and far are w = const, the guard band x = ±g_x·w. They show what
//! module `clip` traced: nothing here clips or projects.

use glam::{DVec2, DVec3};

use super::super::draw::{self, num, Panel, AREA, DIM, FAIL, HEAD, PASS, RULE, SCAN, STRIP};
use super::super::frames::Frames;
use super::super::story::{plane_names, ClipOutcome};
use super::{ClipTrace, PLANE_NAMES, PLANE_RULES};
use crate::error::Result;
use crate::overlay::project::clip_to_rect;
use crate::overlay::{Canvas, Rgba};
use crate::raster::ONE;

/// Everything the frames draw from.
pub(super) struct Shown<'a> {
    pub(super) t: &'a ClipTrace,
    pub(super) name: &'a str,
    /// The finished image.
    pub(super) image: &'a image::RgbImage,
}

/// The whole left side: picture area and strip.
const BIG: (f32, f32, f32, f32) = (AREA.0, AREA.1, AREA.2, STRIP.1 + STRIP.3 - AREA.1);

/// The polygon before a step.
const BEFORE: Rgba = [150, 155, 165, 255];
/// The polygon after a step.
const AFTER: Rgba = [120, 200, 255, 255];
/// A plane.
const PLANE: Rgba = [255, 120, 90, 255];

/// One view of clip space: w across, x or y (`axis` 0 or 1) up, fitted to
/// `points`, in `rect`.
struct View {
    rect: (f32, f32, f32, f32),
    axis: usize,
    /// The guard band's slope on this axis (g_x or g_y).
    g: f64,
    lo: DVec2,
    hi: DVec2,
}

impl View {
    fn new(rect: (f32, f32, f32, f32), axis: usize, points: &[DVec3], t: &ClipTrace) -> View {
        let up = |p: &DVec3| if axis == 0 { p.x } else { p.y };
        let mut lo = DVec2::new(0.0f64.min(t.near), 0.0);
        let mut hi = DVec2::new(t.near, 0.0);
        for p in points {
            lo = lo.min(DVec2::new(p.z, up(p)));
            hi = hi.max(DVec2::new(p.z, up(p)));
        }
        // Far: shown when it is not far beyond the geometry.
        if t.far <= hi.x * 1.5 {
            hi.x = hi.x.max(t.far);
        }
        let pad = (hi - lo).max(DVec2::splat(1e-9)) * 0.08;
        View {
            rect,
            axis,
            g: if axis == 0 { t.guard.0 } else { t.guard.1 },
            lo: lo - pad,
            hi: hi + pad,
        }
    }

    /// The frame position of clip-space `p`.
    fn at(&self, p: DVec3) -> (f32, f32) {
        let up = if self.axis == 0 { p.x } else { p.y };
        self.at2(DVec2::new(p.z, up))
    }

    fn at2(&self, q: DVec2) -> (f32, f32) {
        let (x, y, w, h) = self.rect;
        let u = (q - self.lo) / (self.hi - self.lo);
        (x + (u.x as f32) * w, y + h - (u.y as f32) * h)
    }

    /// The segment a–b (in (w, x or y)) within the view, if any.
    fn segment(&self, c: &mut Canvas, a: DVec2, b: DVec2, col: Rgba, width: f32) {
        if let Some((t0, t1)) = clip_to_rect(a, b, self.lo, self.hi) {
            let (p, q) = (a + (b - a) * t0, a + (b - a) * t1);
            c.segments(&[(self.at2(p), self.at2(q))], col, width, None);
        }
    }

    /// Axes, the eye, the region behind the near plane, and the planes.
    fn draw_frame(&self, c: &mut Canvas, t: &ClipTrace, highlight: Option<usize>) {
        let (x, y, w, h) = self.rect;
        c.stroke_rect(x, y, w, h, [60, 64, 72, 255], 1.0);
        let (lo, hi) = (self.lo, self.hi);
        // Behind the near plane: tinted.
        let (n0, _) = self.at2(DVec2::new(t.near.max(lo.x), 0.0));
        if t.near > lo.x {
            c.fill_rect(x, y, (n0 - x).max(0.0), h, [90, 30, 30, 70]);
        }
        self.segment(
            c,
            DVec2::new(lo.x, 0.0),
            DVec2::new(hi.x, 0.0),
            [70, 74, 82, 255],
            1.0,
        );
        let planes: [(usize, DVec2, DVec2); 4] = [
            (0, DVec2::new(t.near, lo.y), DVec2::new(t.near, hi.y)),
            (1, DVec2::new(t.far, lo.y), DVec2::new(t.far, hi.y)),
            (
                2 + 2 * self.axis,
                DVec2::ZERO,
                DVec2::new(hi.x, -self.g * hi.x),
            ),
            (
                3 + 2 * self.axis,
                DVec2::ZERO,
                DVec2::new(hi.x, self.g * hi.x),
            ),
        ];
        for (bit, a, b) in planes {
            let on = highlight == Some(bit);
            let col = if on { RULE } else { PLANE };
            self.segment(c, a, b, col, if on { 3.0 } else { 1.5 });
        }
        let eye = self.at2(DVec2::ZERO);
        c.circle(eye.0, eye.1, 4.0, Some([240, 240, 240, 255]), None);
        c.label(
            eye.0 as i32 + 6,
            eye.1 as i32 + 4,
            1,
            "eye",
            [240, 240, 240],
        );
        let near = self.at2(DVec2::new(t.near, hi.y));
        c.label(
            near.0 as i32 + 4,
            near.1 as i32 + 4,
            1,
            "near",
            [255, 150, 120],
        );
        let label = if self.axis == 0 {
            "top view: w across, x up"
        } else {
            "side view: w across, y up"
        };
        c.text(x as i32 + 6, (y + h) as i32 - 14, 1, label, DIM);
    }

    /// A polygon (closed), its vertices marked and named.
    fn polygon(
        &self,
        c: &mut Canvas,
        poly: &[(String, DVec3)],
        col: Rgba,
        width: f32,
        names: bool,
    ) {
        if poly.is_empty() {
            return;
        }
        let mut pts: Vec<(f32, f32)> = poly.iter().map(|(_, p)| self.at(*p)).collect();
        pts.push(pts[0]);
        c.polyline(&pts, col, width, None);
        if names {
            for (name, p) in poly {
                let (px, py) = self.at(*p);
                c.circle(px, py, 3.5, Some(col), None);
                c.label(
                    px as i32 + 5,
                    py as i32 - 12,
                    1,
                    name,
                    [col[0], col[1], col[2]],
                );
            }
        }
    }
}

/// Both views of `polys` in the picture area: top (x) above, side (y)
/// below; `names`: label the last polygon's vertices.
fn views(c: &mut Canvas, t: &ClipTrace, polys: &[(&[(String, DVec3)], Rgba)], hl: Option<usize>) {
    let pts: Vec<DVec3> = polys
        .iter()
        .flat_map(|(p, _)| p.iter().map(|(_, q)| *q))
        .collect();
    let (x, y, w, h) = BIG;
    let half = (h - 12.0) / 2.0;
    for (axis, top) in [(0, y), (1, y + half + 12.0)] {
        let v = View::new((x, top, w, half), axis, &pts, t);
        v.draw_frame(c, t, hl);
        for (k, (poly, col)) in polys.iter().enumerate() {
            let last = k + 1 == polys.len();
            v.polygon(c, poly, *col, if last { 2.5 } else { 1.5 }, last);
        }
    }
}

fn xyw(p: DVec3) -> String {
    format!("({}, {}, {})", num(p.x), num(p.y), num(p.z))
}

impl Shown<'_> {
    fn original(&self) -> Vec<(String, DVec3)> {
        (0..3).map(|k| (format!("v{k}"), self.t.clip[k])).collect()
    }

    /// Frame 1: the triangle in homogeneous coordinates, its distances to
    /// the planes and outcodes, and what clipping will do.
    pub(super) fn homogeneous_frame(&self, out: &mut Frames) -> Result<()> {
        let t = self.t;
        let title = format!(
            "clipping: object {}, triangle {} in homogeneous coordinates",
            t.object, t.triangle
        );
        let mut c = draw::frame(&title)?;
        let tri = self.original();
        views(&mut c, t, &[(&tri, AFTER)], None);
        let mut p = Panel::default();
        p.head(format!("scanline explain: clipping ({})", self.name));
        p.text("clip = P·V·M·p, kept as (x, y, w), w the distance along the view: the planes are tested before the divide, so no w ≤ 0 is ever divided");
        p.dim(format!(
            "inside: {}; near {}, far {}, guard band g_x {}, g_y {}",
            PLANE_RULES.join(", "),
            num(t.near),
            num(t.far),
            num(t.guard.0),
            num(t.guard.1)
        ));
        for k in 0..3 {
            p.head(format!("v{k}: {}", xyw(t.clip[k])));
            let out_of = plane_names(t.codes[k]);
            p.text(format!(
                "d near {}, far {}; outcode {:06b}{}",
                num(t.distances[k][0]),
                num(t.distances[k][1]),
                t.codes[k],
                if out_of.is_empty() {
                    String::from(" (inside)")
                } else {
                    format!(" (outside: {})", out_of.join(", "))
                }
            ));
        }
        p.head("what clipping does");
        match &t.outcome {
            ClipOutcome::Inside => p.push(
                "every outcode is 0: the triangle is inside every plane and needs no clipping",
                PASS,
            ),
            ClipOutcome::Rejected { planes } => p.push(
                format!(
                    "the outcodes' AND is {:06b}: every vertex is outside {}; rejected without clipping",
                    planes,
                    plane_names(*planes).join(", ")
                ),
                FAIL,
            ),
            ClipOutcome::Clipped { planes, .. } => p.text(format!(
                "the outcodes' OR is {:06b}: Sutherland–Hodgman against {}, one plane at a time",
                planes,
                plane_names(*planes).join(", ")
            )),
        }
        out.push(c, p, 3500, &title);
        Ok(())
    }

    /// One frame per plane: the polygon before and after, the new
    /// vertices with their t.
    pub(super) fn plane_frame(&self, out: &mut Frames, k: usize) -> Result<()> {
        let t = self.t;
        let st = &t.steps[k];
        let title = format!("clipping against the {} plane", PLANE_NAMES[st.plane]);
        let mut c = draw::frame(&title)?;
        views(
            &mut c,
            t,
            &[(&st.input, BEFORE), (&st.output, AFTER)],
            Some(st.plane),
        );
        let mut p = Panel::default();
        p.head(format!(
            "plane {} of {}: {} ({})",
            k + 1,
            t.steps.len(),
            PLANE_NAMES[st.plane],
            PLANE_RULES[st.plane]
        ));
        p.dim("Sutherland–Hodgman: walk the polygon's edges; keep each vertex inside, and where an edge crosses the plane add the crossing, computed from the inside end toward the outside one (so two triangles sharing the edge get the same bits)");
        for ((name, _), d) in st.input.iter().zip(&st.distances) {
            let inside = *d >= 0.0;
            p.push(
                format!(
                    "{name}: d = {} {}",
                    num(*d),
                    if inside {
                        "inside, kept"
                    } else {
                        "outside, dropped"
                    }
                ),
                if inside { PASS } else { FAIL },
            );
        }
        for cr in &st.crossings {
            p.push(
                format!(
                    "{} on {}→{}: t = {}/({} − ({})) = {}",
                    cr.name,
                    cr.inside,
                    cr.outside,
                    num(cr.d_in),
                    num(cr.d_in),
                    num(cr.d_out),
                    num(cr.t)
                ),
                HEAD,
            );
            p.text(format!(
                "   = {} + t·({} − {}) = {}",
                cr.inside,
                cr.outside,
                cr.inside,
                xyw(cr.pos)
            ));
        }
        let names: Vec<&str> = st.output.iter().map(|(n, _)| n.as_str()).collect();
        if st.output.len() < 3 {
            p.push("fewer than 3 vertices left: nothing to draw", FAIL);
        } else {
            p.text(format!(
                "after: {} ({} vertices)",
                names.join(" "),
                names.len()
            ));
        }
        p.dim("grey: before, blue: after; red lines: the planes (this one yellow); shaded: behind the near plane");
        out.push(c, p, 3500, &title);
        Ok(())
    }

    /// The last frame: the divide by w and the snap, the polygon on the
    /// image.
    pub(super) fn divide_frame(&self, out: &mut Frames) -> Result<()> {
        let t = self.t;
        let title = "divide by w, snap to 1/256 pixel".to_string();
        let mut c = draw::frame(&title)?;
        self.draw_on_image(&mut c);
        let mut p = Panel::default();
        p.head("the divide and the snap");
        p.text("x_s = (x/w + 1)·W/2, y_s = (1 − y/w)·H/2, rounded to the nearest 1/256 pixel; 1/w is kept for depth and perspective-correct interpolation");
        if t.supersample > 1 {
            p.dim(format!(
                "on the sample grid {}×{} ({}×{} samples a pixel), as the renderer rasterizes",
                t.grid.0, t.grid.1, t.supersample, t.supersample
            ));
        }
        if t.polygon.is_empty() {
            p.push("nothing reaches the divide", FAIL);
        }
        for v in &t.polygon {
            p.text(format!(
                "{}: ({}, {}) → ({}, {}) px → ({}, {})/256",
                v.name,
                num(v.ndc.x),
                num(v.ndc.y),
                num(v.screen.x),
                num(v.screen.y),
                v.snapped.x,
                v.snapped.y
            ));
        }
        if !t.polygon.is_empty() {
            p.dim(format!("twice the snapped signed area: {}", t.area2));
        }
        match t.dropped {
            Some(why) => p.push(format!("not filled: {why}"), FAIL),
            None => p.push(
                format!(
                    "to the scanline fill: a polygon of {} vertices (explain --stage fill shows it)",
                    t.polygon.len()
                ),
                PASS,
            ),
        }
        out.push(c, p, 4000, &title);
        Ok(())
    }

    /// The image with the polygon outlined, in a view that holds both.
    fn draw_on_image(&self, c: &mut Canvas) {
        let t = self.t;
        let n = f64::from(t.supersample);
        let (iw, ih) = (
            f64::from(self.image.width()),
            f64::from(self.image.height()),
        );
        let pts: Vec<DVec2> = t
            .polygon
            .iter()
            .map(|v| DVec2::new(f64::from(v.snapped.x), f64::from(v.snapped.y)) / (ONE as f64 * n))
            .collect();
        let mut lo = DVec2::ZERO;
        let mut hi = DVec2::new(iw, ih);
        for q in &pts {
            lo = lo.min(*q);
            hi = hi.max(*q);
        }
        let (ax, ay, aw, ah) = BIG;
        let span = hi - lo;
        let s = (f64::from(aw) / span.x).min(f64::from(ah) / span.y);
        let ox = f64::from(ax) + (f64::from(aw) - span.x * s) / 2.0 - lo.x * s;
        let oy = f64::from(ay) + (f64::from(ah) - span.y * s) / 2.0 - lo.y * s;
        let at = |q: DVec2| ((ox + q.x * s) as f32, (oy + q.y * s) as f32);
        let (x0, y0) = at(DVec2::ZERO);
        let (x1, y1) = at(DVec2::new(iw, ih));
        c.blit_scaled(
            self.image,
            x0 as i32,
            y0 as i32,
            (x1 - x0).max(1.0) as i32,
            (y1 - y0).max(1.0) as i32,
        );
        c.stroke_rect(x0, y0, x1 - x0, y1 - y0, [90, 95, 105, 255], 1.0);
        if pts.is_empty() {
            return;
        }
        let mut ring: Vec<(f32, f32)> = pts.iter().map(|q| at(*q)).collect();
        ring.push(ring[0]);
        c.polyline(&ring, SCAN, 2.0, None);
        for (v, q) in t.polygon.iter().zip(&pts) {
            let (px, py) = at(*q);
            let made = v.name.starts_with('c');
            let col = if made { RULE } else { AFTER };
            c.circle(px, py, 4.0, Some(col), None);
            c.label(
                px as i32 + 6,
                py as i32 - 12,
                1,
                &v.name,
                [col[0], col[1], col[2]],
            );
        }
    }
}
