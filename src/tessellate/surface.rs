//! The parametric primitives as surfaces over a rectangle of the plane:
//! a point of the domain to a point and unit normal of the surface, and
//! the nearest surface point to any point (the true surface a flat
//! triangle is measured against).
//!
//! Domains, in units that are close to the surface's own lengths so that
//! a well-shaped triangle of the domain is a well-shaped one on the
//! surface where it matters (`φ` about +Y from +X as in module
//! `primitives`):
//!
//! * sphere of radius r: `(x, y) = (φ, θ)` over `[0, 2π] × [0, π]`, θ from
//!   the +Y pole; the rows `y = 0` and `y = π` are the poles;
//! * cylinder of radius r and height h (its side): `(x, y) = (r·φ, y + h/2)`
//!   over `[0, 2πr] × [0, h]`, row 0 the bottom rim;
//! * torus of radii R and r: `(x, y) = (R·φ, r·ψ)` over `[0, 2πR] × [0, 2πr]`,
//!   ψ the tube angle from the outer equator towards +Y.
//!
//! The column `x = width` is the column `x = 0` (and for the torus the row
//! `y = height` the row 0): [`Surface::canonical`] maps a domain point to
//! the one that stands for it, so that a seam has one vertex. Sines and
//! cosines go through `libm`. What it does not do: triangulate (module
//! `adaptive`).

use std::f64::consts::{PI, TAU};

use glam::DVec3;

use crate::scene::Shape;

/// A parametric primitive (object space).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Surface {
    /// A sphere centred at the origin.
    Sphere {
        /// Radius.
        r: f64,
    },
    /// The side of a cylinder along Y centred at the origin.
    Cylinder {
        /// Radius.
        r: f64,
        /// Full height.
        h: f64,
    },
    /// A torus around Y.
    Torus {
        /// Major radius.
        big: f64,
        /// Minor radius.
        small: f64,
    },
}

/// Where a domain point lies: its canonical coordinates as bits.
pub(super) type Key = (u64, u64);

impl Surface {
    /// The surface of a primitive and its starting grid (segments, rings;
    /// a cylinder's rings are 1), `None` for any other shape.
    pub(super) fn of(shape: &Shape) -> Option<(Surface, u32, u32)> {
        match *shape {
            Shape::Sphere {
                radius,
                segments,
                rings,
            } => Some((Surface::Sphere { r: radius }, segments.max(3), rings.max(2))),
            Shape::Cylinder {
                radius,
                height,
                segments,
            } => Some((
                Surface::Cylinder {
                    r: radius,
                    h: height,
                },
                segments.max(3),
                1,
            )),
            Shape::Torus {
                major_radius,
                minor_radius,
                segments,
                rings,
            } => Some((
                Surface::Torus {
                    big: major_radius,
                    small: minor_radius,
                },
                segments.max(3),
                rings.max(3),
            )),
            _ => None,
        }
    }

    /// The domain's width and height.
    pub(super) fn domain(&self) -> (f64, f64) {
        match *self {
            Surface::Sphere { .. } => (TAU, PI),
            Surface::Cylinder { r, h } => (TAU * r, h),
            Surface::Torus { big, small } => (TAU * big, TAU * small),
        }
    }

    /// Whether the rows `y = 0` and `y = height` are single points.
    pub(super) fn has_poles(&self) -> bool {
        matches!(self, Surface::Sphere { .. })
    }

    /// Whether the row `y = height` is the row `y = 0`.
    pub(super) fn wraps_y(&self) -> bool {
        matches!(self, Surface::Torus { .. })
    }

    /// Whether a counter-clockwise triangle of the domain is clockwise
    /// seen from outside (so its winding is reversed).
    pub(super) fn flips(&self) -> bool {
        matches!(self, Surface::Sphere { .. })
    }

    /// The domain point that stands for `(x, y)`: the seam column and row
    /// folded onto 0, a pole's row onto its `x = 0`.
    pub(super) fn canonical(&self, x: f64, y: f64) -> (f64, f64) {
        let (w, h) = self.domain();
        let x = if x >= w { 0.0 } else { x };
        if self.has_poles() && (y <= 0.0 || y >= h) {
            return (0.0, if y <= 0.0 { 0.0 } else { h });
        }
        let y = if self.wraps_y() && y >= h { 0.0 } else { y };
        (x + 0.0, y + 0.0)
    }

    /// [`Surface::canonical`] as bits, for ordering and merging.
    pub(super) fn key(&self, x: f64, y: f64) -> Key {
        let (x, y) = self.canonical(x, y);
        (y.to_bits(), x.to_bits())
    }

    /// The surface point and unit outward normal at a domain point.
    pub(super) fn eval(&self, x: f64, y: f64) -> (DVec3, DVec3) {
        let (x, y) = self.canonical(x, y);
        match *self {
            Surface::Sphere { r } => {
                if y == 0.0 {
                    return (DVec3::new(0.0, r, 0.0), DVec3::Y);
                }
                if y >= PI {
                    return (DVec3::new(0.0, -r, 0.0), DVec3::NEG_Y);
                }
                let (st, ct) = (libm::sin(y), libm::cos(y));
                let (sp, cp) = (libm::sin(x), libm::cos(x));
                let n = DVec3::new(st * cp, ct, -st * sp);
                (n * r, n)
            }
            Surface::Cylinder { r, h } => {
                let phi = x / r;
                let (sp, cp) = (libm::sin(phi), libm::cos(phi));
                let n = DVec3::new(cp, 0.0, -sp);
                let y = if y >= h { h / 2.0 } else { y - h / 2.0 };
                (DVec3::new(r * cp, y, -r * sp), n)
            }
            Surface::Torus { big, small } => {
                let (phi, psi) = (x / big, y / small);
                let (sp, cp) = (libm::sin(phi), libm::cos(phi));
                let (sq, cq) = (libm::sin(psi), libm::cos(psi));
                let n = DVec3::new(cq * cp, sq, -cq * sp);
                (DVec3::new(big * cp, 0.0, -big * sp) + n * small, n)
            }
        }
    }

    /// The point of the surface nearest `p` and its unit outward normal
    /// (a defined choice where `p` is on an axis or the tube's centre line).
    pub(super) fn closest(&self, p: DVec3) -> (DVec3, DVec3) {
        let radial = || {
            DVec3::new(p.x, 0.0, p.z)
                .try_normalize()
                .unwrap_or(DVec3::X)
        };
        match *self {
            Surface::Sphere { r } => {
                let n = p.try_normalize().unwrap_or(DVec3::Y);
                (n * r, n)
            }
            Surface::Cylinder { r, .. } => {
                let n = radial();
                (n * r + DVec3::new(0.0, p.y, 0.0), n)
            }
            Surface::Torus { big, small } => {
                let c = radial() * big;
                let n = (p - c).try_normalize().unwrap_or_else(radial);
                (c + n * small, n)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SURFACES: [Surface; 3] = [
        Surface::Sphere { r: 1.5 },
        Surface::Cylinder { r: 0.7, h: 2.0 },
        Surface::Torus {
            big: 2.0,
            small: 0.5,
        },
    ];

    #[test]
    fn points_are_on_the_surface_and_closest_finds_them() {
        for s in SURFACES {
            let (w, h) = s.domain();
            for (i, j) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.7), (0.3, 0.95)] {
                let (p, n) = s.eval(w * i, h * j);
                assert!((n.length() - 1.0).abs() < 1e-12);
                let (q, m) = s.closest(p + n * 0.01);
                assert!((q - p).length() < 1e-12, "{s:?}");
                assert!((m - n).length() < 1e-12, "{s:?}");
            }
        }
    }

    #[test]
    fn seams_and_poles_are_one_point() {
        for s in SURFACES {
            let (w, h) = s.domain();
            assert_eq!(s.eval(w, 0.3 * h), s.eval(0.0, 0.3 * h));
            assert_eq!(s.key(w, 0.3 * h), s.key(0.0, 0.3 * h));
        }
        let s = SURFACES[0];
        assert_eq!(s.key(1.0, 0.0), s.key(0.0, 0.0));
        assert_eq!(s.eval(2.0, PI).0, DVec3::new(0.0, -1.5, 0.0));
        let t = SURFACES[2];
        let (w, h) = t.domain();
        assert_eq!(t.key(w, h), t.key(0.0, 0.0));
    }

    #[test]
    fn counter_clockwise_domain_triangles_face_out_unless_flipped() {
        for s in SURFACES {
            let (w, h) = s.domain();
            let (x, y, d) = (0.3 * w, 0.4 * h, 1e-4);
            let (a, n) = s.eval(x, y);
            let (b, _) = s.eval(x + d, y);
            let (c, _) = s.eval(x, y + d);
            let out = (b - a).cross(c - a).dot(n) > 0.0;
            assert_eq!(out, !s.flips(), "{s:?}");
        }
    }
}
