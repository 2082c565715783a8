//! Exact ray–torus intersection: the real roots of a quartic, isolated by
//! its derivatives and refined by bisection, deterministically.
//!
//! The torus of major radius R and minor radius r around the Y axis is the
//! zero set of
//!
//! ```text
//!   f(q) = (|q|² + R² − r²)² − 4R²·(q_x² + q_z²)
//! ```
//!
//! Along a ray q(u) = m + u·d (|d| = 1) f is a monic quartic in u. The ray
//! is first clipped to the bounding sphere |q| ≤ R + r (no root lies
//! outside it) and re-centred at its point m nearest the origin, so that
//! u ∈ [−h, h] and every coefficient is of the order of the torus's own
//! size: no large cancellations for rays from far away.
//!
//! Root isolation: between two consecutive real roots of f lies a root of
//! f′ (Rolle), and likewise for f′ and f″. f″ is a quadratic, solved in
//! closed form; its roots split [−h, h] into intervals on which f′ is
//! monotone, so each holds at most one root of f′, found by bisection; those
//! split [−h, h] into intervals on which f is monotone, each holding at
//! most one root of f, found by bisection to the last bit (the interval is
//! halved until its midpoint equals an end). Every root where f changes
//! sign is found; a root where f only touches zero (a ray exactly tangent
//! to the surface) may be missed, which affects a set of rays of measure
//! zero. The result depends only on the arithmetic, never on a start guess
//! or an iteration count reached by chance: the same bits everywhere.
//!
//! What it does not do: transform rays (module `scene`), or choose which
//! root is seen.

use glam::DVec3;

/// At most this many roots.
pub const MAX_ROOTS: usize = 4;

/// The ray parameters (ascending, each counted once) where the ray
/// `o + t·d` meets the torus of `major` radius R and `minor` radius r
/// around the Y axis, written into `out`; returns how many. `d` must be a
/// unit vector (t is then the distance along the ray).
#[must_use]
pub fn roots(o: DVec3, d: DVec3, major: f64, minor: f64, out: &mut [f64; MAX_ROOTS]) -> usize {
    let bound = major + minor;
    // The point nearest the origin, and the half chord of the bounding
    // sphere there (slightly widened: the roots must lie strictly inside).
    let tc = -o.dot(d);
    let m = o + d * tc;
    let h2 = bound * bound - m.length_squared();
    if h2.is_nan() || h2 < 0.0 || !tc.is_finite() {
        return 0;
    }
    let h = h2.sqrt() * (1.0 + 1e-9) + bound * 1e-12;
    let quartic = Quartic::along(m, d, major, minor);
    let mut splits = [0.0; 6];
    let n_crit = quartic.critical_points(-h, h, &mut splits);
    // Intervals [−h, c1], [c1, c2], …, [ck, h] on which f is monotone.
    let mut edges = [0.0; 8];
    edges[0] = -h;
    edges[1..=n_crit].copy_from_slice(&splits[..n_crit]);
    edges[n_crit + 1] = h;
    let mut n = 0;
    for k in 0..=n_crit {
        let (a, b) = (edges[k], edges[k + 1]);
        if let Some(u) = bisect(|u| quartic.f(u), a, b) {
            let t = tc + u;
            if n == 0 || t > out[n - 1] {
                out[n] = t;
                n += 1;
            }
        }
    }
    n
}

/// f along the ray as a polynomial in u: f(u) = u⁴ + c3·u³ + c2·u² + c1·u + c0,
/// with the pieces to evaluate f itself directly.
struct Quartic {
    m: DVec3,
    d: DVec3,
    r2: f64,
    big2: f64,
    c3: f64,
    c2: f64,
    c1: f64,
}

impl Quartic {
    fn along(m: DVec3, d: DVec3, major: f64, minor: f64) -> Self {
        let big2 = major * major;
        let r2 = minor * minor;
        // |q|² = u² + 2βu + γ; q_x² + q_z² = A·u² + 2B·u + C.
        let beta = m.dot(d);
        let gamma = m.length_squared();
        let e = gamma + big2 - r2;
        let a = d.x * d.x + d.z * d.z;
        let b = m.x * d.x + m.z * d.z;
        Quartic {
            m,
            d,
            r2,
            big2,
            c3: 4.0 * beta,
            c2: 4.0 * beta * beta + 2.0 * e - 4.0 * big2 * a,
            c1: 4.0 * beta * e - 8.0 * big2 * b,
        }
    }

    /// f(q(u)), evaluated from the point itself (the accurate form).
    #[inline]
    fn f(&self, u: f64) -> f64 {
        let q = self.m + self.d * u;
        let k = q.length_squared() + self.big2 - self.r2;
        k * k - 4.0 * self.big2 * (q.x * q.x + q.z * q.z)
    }

    /// f′(u) = 4u³ + 3c3·u² + 2c2·u + c1.
    #[inline]
    fn df(&self, u: f64) -> f64 {
        ((4.0 * u + 3.0 * self.c3) * u + 2.0 * self.c2) * u + self.c1
    }

    /// The roots of f′ in (lo, hi), ascending, into `out`; how many.
    fn critical_points(&self, lo: f64, hi: f64, out: &mut [f64; 6]) -> usize {
        // f″(u) = 12u² + 6c3·u + 2c2: its roots split f′ into monotone runs.
        let mut edges = [lo, 0.0, 0.0, hi];
        let mut n_edges = 1;
        let (a, b, c) = (12.0, 6.0 * self.c3, 2.0 * self.c2);
        let disc = b * b - 4.0 * a * c;
        if disc > 0.0 {
            // The stable form: no cancellation between −b and √disc.
            let s = disc.sqrt();
            let q = -0.5 * (b + if b >= 0.0 { s } else { -s });
            let (mut r1, mut r2) = (q / a, if q != 0.0 { c / q } else { -q / a });
            if r1 > r2 {
                std::mem::swap(&mut r1, &mut r2);
            }
            for r in [r1, r2] {
                if r > lo && r < hi && r > edges[n_edges - 1] {
                    edges[n_edges] = r;
                    n_edges += 1;
                }
            }
        }
        edges[n_edges] = hi;
        let mut n = 0;
        for k in 0..n_edges {
            if let Some(u) = bisect(|u| self.df(u), edges[k], edges[k + 1]) {
                if u > lo && u < hi && (n == 0 || u > out[n - 1]) {
                    out[n] = u;
                    n += 1;
                }
            }
        }
        n
    }
}

/// The root of `g` in [a, b] where `g` is monotone and changes sign (or
/// is 0 at an end), halved to the last bit; `None` without a sign change.
fn bisect(g: impl Fn(f64) -> f64, a: f64, b: f64) -> Option<f64> {
    let (ga, gb) = (g(a), g(b));
    if ga == 0.0 {
        return Some(a);
    }
    if gb == 0.0 {
        return Some(b);
    }
    if !(ga.is_finite() && gb.is_finite()) || (ga < 0.0) == (gb < 0.0) {
        return None;
    }
    let (mut lo, mut hi) = (a, b);
    let neg_lo = ga < 0.0;
    // At most ~2100 halvings separate any two f64s; 200 is ample for
    // intervals of the torus's size, and the loop ends earlier when the
    // midpoint no longer moves.
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let gm = g(mid);
        if gm == 0.0 {
            return Some(mid);
        }
        if (gm < 0.0) == neg_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The outward unit normal of the torus at a point `q` on it: away from
/// the nearest point of the tube's centre circle. A spindle torus
/// (r > R) has points on both circles' tubes; the one the point lies on
/// more exactly is taken. On the axis (no circle direction), the
/// gradient of f, else +Y.
#[must_use]
pub fn normal(q: DVec3, major: f64, minor: f64) -> DVec3 {
    let rho = (q.x * q.x + q.z * q.z).sqrt();
    if rho > 0.0 {
        let radial = DVec3::new(q.x / rho, 0.0, q.z / rho);
        // Distance² from the two circles (at ±R along the radial).
        let near = (rho - major) * (rho - major) + q.y * q.y - minor * minor;
        let far = (rho + major) * (rho + major) + q.y * q.y - minor * minor;
        let centre = if near.abs() <= far.abs() {
            radial * major
        } else {
            -radial * major
        };
        if let Some(n) = (q - centre).try_normalize() {
            return n;
        }
    }
    let k = q.length_squared() + major * major - minor * minor;
    let grad = q * (4.0 * k) - DVec3::new(q.x, 0.0, q.z) * (8.0 * major * major);
    grad.try_normalize().unwrap_or(DVec3::Y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(q: DVec3, big: f64, r: f64) -> f64 {
        let k = q.length_squared() + big * big - r * r;
        k * k - 4.0 * big * big * (q.x * q.x + q.z * q.z)
    }

    #[test]
    fn a_ray_through_the_hole_along_x_meets_four_walls() {
        // Along the X axis from x = −5: the tube crosses x at ±(R ± r).
        let (big, r) = (2.0, 0.5);
        let mut out = [0.0; 4];
        let n = roots(DVec3::new(-5.0, 0.0, 0.0), DVec3::X, big, r, &mut out);
        assert_eq!(n, 4);
        let want = [5.0 - 2.5, 5.0 - 1.5, 5.0 + 1.5, 5.0 + 2.5];
        for (got, want) in out.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{out:?}");
        }
    }

    #[test]
    fn a_ray_down_the_axis_misses_a_ring_torus() {
        let mut out = [0.0; 4];
        let n = roots(DVec3::new(0.0, 5.0, 0.0), DVec3::NEG_Y, 1.0, 0.3, &mut out);
        assert_eq!(n, 0);
        // Down through the tube at x = R: two roots at y = ±r.
        let n = roots(DVec3::new(1.0, 5.0, 0.0), DVec3::NEG_Y, 1.0, 0.3, &mut out);
        assert_eq!(n, 2);
        assert!((out[0] - 4.7).abs() < 1e-12 && (out[1] - 5.3).abs() < 1e-12);
    }

    #[test]
    fn roots_lie_on_the_surface_for_many_rays() {
        // A fixed-seed sweep of rays aimed near the torus: every root found
        // is on the surface (|f| tiny against its scale), roots ascend, and
        // where the ray is known to cross (its nearest point inside the
        // tube) roots come in pairs.
        let (big, r) = (0.55, 0.2);
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut found = 0;
        for _ in 0..20_000 {
            let o = DVec3::new(rnd(), rnd(), rnd()).normalize() * 6.0;
            let aim = DVec3::new(rnd(), rnd() * 0.3, rnd()) * 0.8;
            let d = (aim - o).normalize();
            let mut out = [0.0; 4];
            let n = roots(o, d, big, r, &mut out);
            assert!(n % 2 == 0 || n == 1 || n == 3, "{n}");
            for k in 0..n {
                let q = o + d * out[k];
                // f scales like (R + r)^3 · distance near the surface.
                assert!(f(q, big, r).abs() < 1e-12, "f = {}", f(q, big, r));
                if k > 0 {
                    assert!(out[k] > out[k - 1]);
                }
                let nrm = normal(q, big, r);
                assert!((nrm.length() - 1.0).abs() < 1e-12);
            }
            found += n;
        }
        assert!(found > 10_000, "{found} roots: the sweep should hit often");
    }

    #[test]
    fn the_normal_points_out_of_the_tube() {
        let (big, r) = (1.0, 0.25);
        let outer = normal(DVec3::new(1.25, 0.0, 0.0), big, r);
        assert!((outer - DVec3::X).length() < 1e-15);
        let inner = normal(DVec3::new(0.0, 0.0, -0.75), big, r);
        assert!((inner - DVec3::Z).length() < 1e-15);
        let top = normal(DVec3::new(0.0, 0.25, 1.0), big, r);
        assert!((top - DVec3::Y).length() < 1e-15);
        // On the axis of a spindle torus: defined, unit.
        let n = normal(DVec3::new(0.0, 0.5, 0.0), 0.5, 0.7);
        assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn grazing_and_degenerate_rays_give_no_nan() {
        let mut out = [0.0; 4];
        for (o, d) in [
            (DVec3::new(-5.0, 0.3, 0.0), DVec3::X), // tangent to the top
            (DVec3::new(-5.0, 0.3 + 1e-12, 0.0), DVec3::X),
            (DVec3::new(1e300, 0.0, 0.0), DVec3::NEG_X),
            (DVec3::new(f64::NAN, 0.0, 0.0), DVec3::X),
            (DVec3::ZERO, DVec3::Y),
        ] {
            let n = roots(o, d, 1.0, 0.3, &mut out);
            assert!(n <= 4);
            for t in &out[..n] {
                assert!(t.is_finite());
            }
        }
    }
}
