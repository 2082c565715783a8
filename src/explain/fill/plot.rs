//! The plot strip under the fill's grid: the interpolated values (the
//! Gouraud colour, the Phong normal, or the flat colour) and the depth
//! test (1/w against the stored depth) of a run of fragments, aligned
//! with the grid's columns.
//!
//! It plots the story's numbers as they are: it computes none of them.

use super::super::draw::{num, DIM, FAIL, PASS, STRIP};
use super::super::story::Fragment;
use super::Ctx;
use crate::overlay::Canvas;
use crate::scene::Shading;

/// Plotted series: a colour and one value per fragment.
type Series = Vec<([u8; 3], Vec<f64>)>;

/// The colours of the x, y and z (or r, g and b) series.
const XYZ: [[u8; 3]; 3] = [[255, 90, 80], [90, 220, 100], [100, 150, 255]];

/// What the value plot shows, and its series.
fn series_of(shading: Shading, frags: &[Fragment]) -> (&'static str, Series) {
    match shading {
        Shading::Gouraud => (
            "Gouraud: colour interpolated along the span (before the clamp)",
            (0..3)
                .map(|k| (XYZ[k], frags.iter().map(|f| f.value[k]).collect()))
                .collect(),
        ),
        Shading::Phong => (
            "Phong: the interpolated normal, renormalised (x, y, z)",
            (0..3)
                .map(|k| {
                    (
                        XYZ[k],
                        frags
                            .iter()
                            .map(|f| f.value.try_normalize().map_or(0.0, |n| n[k]))
                            .collect(),
                    )
                })
                .collect(),
        ),
        Shading::Flat => ("flat: one colour for the whole polygon", Vec::new()),
    }
}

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

impl Ctx<'_> {
    /// The value plot and the depth plot for the given fragments, aligned
    /// with the grid's columns.
    pub(super) fn strip(&self, c: &mut Canvas, range: std::ops::Range<usize>) {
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
        let (sx, sy, _, sh) = STRIP;
        let half = sh / 2.0;
        let (what, series) = series_of(self.s.shading, frags);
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
        let runs = runs_of(frags);
        self.value_plot(c, frags, flat_rgb, &series, &runs);
        self.depth_plot(c, frags, &runs);
    }

    /// The upper half: the series, one polyline per span, or the flat
    /// colour as a bar.
    fn value_plot(
        &self,
        c: &mut Canvas,
        frags: &[Fragment],
        flat_rgb: Option<[u8; 3]>,
        series: &Series,
        runs: &[std::ops::Range<usize>],
    ) {
        let g = &self.grid;
        let (sx, sy, sw, sh) = STRIP;
        let half = sh / 2.0;
        let s = self.s;
        let xs = |x: f64| g.at(x, 0.0).0;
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
        for (col, vals) in series {
            for r in runs {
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
    }

    /// The lower half: this polygon's 1/w along each span (a line) and
    /// the depth stored before it (dots, green passed, red failed).
    fn depth_plot(&self, c: &mut Canvas, frags: &[Fragment], runs: &[std::ops::Range<usize>]) {
        let g = &self.grid;
        let (_, sy, _, sh) = STRIP;
        let half = sh / 2.0;
        let xs = |x: f64| g.at(x, 0.0).0;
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
        for r in runs {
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
