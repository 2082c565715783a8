//! Interpolation across a polygon: plane equations in screen space.
//!
//! A quantity that is linear in screen space over a polygon (1/w, and
//! attribute/w for perspective-correct interpolation; the attribute itself
//! for the classic screen-linear mode) is a plane
//! `v(x, y) = v0 + gx·(x − x0) + gy·(y − y0)`, fitted through three of the
//! polygon's snapped vertices (the fan triangle of largest area, for
//! conditioning). Evaluated at pixel centres (x + ½, y + ½), in f64.
//!
//! Stepping along a span is the classic incremental form: the value at the
//! span's first pixel is evaluated from the plane, then each pixel adds
//! `gx`. The start of every span is computed directly, so a value never
//! depends on which band of rows a thread started at.
//!
//! What it does not do: coverage (module `raster`), the perspective divide
//! of attributes (the caller divides by the interpolated 1/w).

use super::{Point, ONE};

/// A plane over the screen: `v0 + gx·(x − x0) + gy·(y − y0)` (pixels).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Plane {
    /// Value at the reference point.
    pub v0: f64,
    /// d/dx per pixel.
    pub gx: f64,
    /// d/dy per pixel.
    pub gy: f64,
}

/// The reference point and inverse determinant of a fitted triangle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Basis {
    /// Index of the reference vertex and the two others.
    pub idx: [usize; 3],
    /// Reference point in pixels.
    pub x0: f64,
    /// Reference point in pixels.
    pub y0: f64,
    e1: (f64, f64),
    e2: (f64, f64),
    inv_det: f64,
}

impl Basis {
    /// Chooses the best-conditioned fan triangle (0, i, i+1) of a polygon.
    /// `None` when the polygon has no area.
    #[inline]
    #[must_use]
    pub fn new(pts: &[Point]) -> Option<Self> {
        if let [a, b, c] = *pts {
            return Self::triangle(a, b, c);
        }
        let f = |p: Point| (f64::from(p.x) / ONE as f64, f64::from(p.y) / ONE as f64);
        let p0 = f(pts[0]);
        let mut best: Option<(f64, usize)> = None;
        for i in 1..pts.len().saturating_sub(1) {
            let (a, b) = (f(pts[i]), f(pts[i + 1]));
            let det = (a.0 - p0.0) * (b.1 - p0.1) - (b.0 - p0.0) * (a.1 - p0.1);
            if best.is_none_or(|(d, _)| det.abs() > d.abs()) {
                best = Some((det, i));
            }
        }
        let (det, i) = best?;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let (a, b) = (f(pts[i]), f(pts[i + 1]));
        Some(Basis {
            idx: [0, i, i + 1],
            x0: p0.0,
            y0: p0.1,
            e1: (a.0 - p0.0, a.1 - p0.1),
            e2: (b.0 - p0.0, b.1 - p0.1),
            inv_det: 1.0 / det,
        })
    }

    /// [`Basis::new`] for a triangle: the same values, without the search.
    #[inline]
    fn triangle(p0: Point, a: Point, b: Point) -> Option<Self> {
        let f = |p: Point| (f64::from(p.x) / ONE as f64, f64::from(p.y) / ONE as f64);
        let (p0, a, b) = (f(p0), f(a), f(b));
        let det = (a.0 - p0.0) * (b.1 - p0.1) - (b.0 - p0.0) * (a.1 - p0.1);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        Some(Basis {
            idx: [0, 1, 2],
            x0: p0.0,
            y0: p0.1,
            e1: (a.0 - p0.0, a.1 - p0.1),
            e2: (b.0 - p0.0, b.1 - p0.1),
            inv_det: 1.0 / det,
        })
    }

    /// The plane through values `v[idx[0]], v[idx[1]], v[idx[2]]`.
    #[inline]
    #[must_use]
    pub fn plane(&self, v0: f64, v1: f64, v2: f64) -> Plane {
        let (d1, d2) = (v1 - v0, v2 - v0);
        Plane {
            v0,
            gx: (d1 * self.e2.1 - d2 * self.e1.1) * self.inv_det,
            gy: (d2 * self.e1.0 - d1 * self.e2.0) * self.inv_det,
        }
    }

    /// The value of `plane` at the centre of pixel (x, y).
    #[inline]
    #[must_use]
    pub fn at(&self, plane: &Plane, x: i32, y: i32) -> f64 {
        let dx = f64::from(x) + 0.5 - self.x0;
        let dy = f64::from(y) + 0.5 - self.y0;
        plane.v0 + plane.gx * dx + plane.gy * dy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::snap;

    #[test]
    fn plane_reproduces_vertex_values() {
        let pts = [
            Point {
                x: snap(1.5),
                y: snap(2.5),
            },
            Point {
                x: snap(10.5),
                y: snap(3.5),
            },
            Point {
                x: snap(4.5),
                y: snap(12.5),
            },
        ];
        let b = Basis::new(&pts).unwrap();
        let pl = b.plane(1.0, 2.0, 3.0);
        assert!((b.at(&pl, 1, 2) - 1.0).abs() < 1e-12);
        assert!((b.at(&pl, 10, 3) - 2.0).abs() < 1e-12);
        assert!((b.at(&pl, 4, 12) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn degenerate_has_no_basis() {
        let p = Point { x: 5, y: 5 };
        assert!(Basis::new(&[p, p, p]).is_none());
    }
}
