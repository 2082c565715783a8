//! Clipping in homogeneous space, before the perspective divide.
//!
//! Polygons are clipped (Sutherland–Hodgman) against the near and far
//! planes (w = near, w = far, where w = −z_view) and against guard-band
//! side planes |x| ≤ g_x·w, |y| ≤ g_y·w that keep every snapped screen
//! coordinate within ±[`GUARD_BAND_PX`] pixels, so no vertex with w ≤ 0 is
//! ever divided and no fixed-point value overflows. Geometry inside the
//! guard band but off screen is not clipped: the rasterizer discards it
//! per scan line and span, which is cheaper and leaves interpolation exact.
//!
//! Crack-freedom: an edge shared by two triangles is traversed in opposite
//! directions by them. The intersection with a plane is always computed
//! from the end nearer the plane (the inside one on a tie) toward the
//! other, so both triangles get the same bits for the new vertex, and the
//! step is at most half the edge (precise whatever the ends' magnitudes);
//! the new vertex is then put exactly on its plane.
//!
//! [`ClipVolume::clip_observed`] is the same clip with an observer told of
//! each vertex made (its plane, edge and intersection parameter t, measured
//! from the edge's inside end whichever end the interpolation started
//! from) and of each plane's result, for `scanline explain --stage clip`;
//! the renderer's [`ClipVolume::clip`] passes the observer that does
//! nothing.
//!
//! What it does not do: culling, the divide, snapping (module `raster`).

use glam::DVec3;

/// Attributes carried by a vertex through clipping (colours, positions,
/// normals: whatever the shading method interpolates).
pub const MAX_ATTRS: usize = 64;

/// Screen coordinates stay within ±this many pixels of the image.
pub const GUARD_BAND_PX: f64 = 2_097_152.0; // 2^21

/// The largest magnitude of a clip-space coordinate or attribute the
/// clipper takes: 2⁹⁹⁰ (about 1e298). Within it no step of the clip can
/// overflow (the guard-band factor is at most 2²², so a plane distance is
/// below 2¹⁰¹³ and a difference of two below 2¹⁰¹⁴, far from f64's
/// 2¹⁰²⁴), so every new vertex is finite and on its plane. A triangle
/// with a vertex beyond it (only an object scaled by more than about
/// 1e260 has one) is not drawn, like one with a non-finite coordinate:
/// see [`in_range`].
pub const MAX_CLIP_COORD: f64 = 1.0463951242053392e+298; // 2^990

/// Whether the clipper takes `v`: every coordinate and each of its first
/// `n_attrs` attributes finite and within ±[`MAX_CLIP_COORD`] (NaN is not).
#[inline]
#[must_use]
pub fn in_range(v: &ClipVertex, n_attrs: usize) -> bool {
    let ok = |a: f64| a.abs() <= MAX_CLIP_COORD;
    ok(v.pos.x) && ok(v.pos.y) && ok(v.pos.z) && v.attrs[..n_attrs].iter().all(|&a| ok(a))
}

/// The most vertices a clipped triangle can have (3 + one per plane).
pub const MAX_POLY: usize = 3 + 6;

/// A vertex in clip space: (x, y, w) and its attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex {
    /// Clip-space x, y and w (w = distance along the view axis).
    pub pos: DVec3,
    /// Interpolated attributes; only the first `n` are meaningful.
    pub attrs: [f64; MAX_ATTRS],
}

/// The clipping volume: near/far distances and the guard band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVolume {
    /// Near plane distance (> 0).
    pub near: f64,
    /// Far plane distance (> near).
    pub far: f64,
    /// Guard band in x: |x| ≤ gx·w.
    pub gx: f64,
    /// Guard band in y: |y| ≤ gy·w.
    pub gy: f64,
    /// Orthographic: the third coordinate is depth only and the guard band
    /// is |x| ≤ gx, |y| ≤ gy (w = 1).
    pub ortho: bool,
}

/// Outcode bits, one per plane (named for `explain`, feature `overlay`).
#[cfg_attr(not(feature = "overlay"), allow(dead_code))]
pub mod outcode {
    /// Nearer than the near plane.
    pub const NEAR: u8 = 1;
    /// Beyond the far plane.
    pub const FAR: u8 = 2;
    /// Left of the guard band.
    pub const LEFT: u8 = 4;
    /// Right of the guard band.
    pub const RIGHT: u8 = 8;
    /// Below the guard band.
    pub const BOTTOM: u8 = 16;
    /// Above the guard band.
    pub const TOP: u8 = 32;
}

impl ClipVolume {
    /// The volume for an image of `width`×`height` pixels: the guard band
    /// is ±[`GUARD_BAND_PX`] pixels around the image centre in NDC units.
    #[must_use]
    pub fn new(near: f64, far: f64, width: u32, height: u32) -> Self {
        ClipVolume {
            near,
            far,
            gx: GUARD_BAND_PX / (f64::from(width) * 0.5),
            gy: GUARD_BAND_PX / (f64::from(height) * 0.5),
            ortho: false,
        }
    }

    /// Signed distances of `p` to the six planes (≥ 0 inside), in outcode
    /// bit order.
    #[inline]
    #[must_use]
    pub fn distances(&self, p: DVec3) -> [f64; 6] {
        let w = if self.ortho { 1.0 } else { p.z };
        [
            p.z - self.near,
            self.far - p.z,
            p.x + self.gx * w,
            self.gx * w - p.x,
            p.y + self.gy * w,
            self.gy * w - p.y,
        ]
    }

    /// The outcode of `p`: one bit per plane it is outside of. A NaN
    /// coordinate is outside of everything.
    #[inline]
    #[must_use]
    pub fn outcode(&self, p: DVec3) -> u8 {
        // Almost every vertex is inside: one combined test of the same
        // distances first (NaN fails it), the per-plane bits only if it
        // fails.
        let d = self.distances(p);
        let inside = (d[0] >= 0.0)
            & (d[1] >= 0.0)
            & (d[2] >= 0.0)
            & (d[3] >= 0.0)
            & (d[4] >= 0.0)
            & (d[5] >= 0.0);
        if inside {
            return 0;
        }
        let mut code = 0;
        for (i, di) in d.iter().enumerate() {
            // NaN counts as outside: only a distance known to be ≥ 0 is in.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let out = !(*di >= 0.0);
            code |= u8::from(out) << i;
        }
        code
    }

    /// Clips a convex polygon against the planes whose bits are set in
    /// `planes`. `n_attrs` attributes are interpolated. Returns the number
    /// of vertices written to `out` (0 when nothing is left, else ≥ 3).
    pub fn clip(
        &self,
        input: &[ClipVertex],
        planes: u8,
        n_attrs: usize,
        out: &mut [ClipVertex; MAX_POLY],
    ) -> usize {
        self.clip_observed(input, planes, n_attrs, out, &mut ())
    }

    /// [`Self::clip`] with an observer told of every vertex made and of
    /// every plane's result: the same code (the renderer's clip is this
    /// with the observer that does nothing, which compiles away), for
    /// `scanline explain --stage clip` and tests.
    pub fn clip_observed(
        &self,
        input: &[ClipVertex],
        planes: u8,
        n_attrs: usize,
        out: &mut [ClipVertex; MAX_POLY],
        obs: &mut impl ClipObserver,
    ) -> usize {
        let mut a = [input[0]; MAX_POLY];
        let mut n = input.len().min(MAX_POLY);
        a[..n].copy_from_slice(&input[..n]);
        let mut b = [input[0]; MAX_POLY];
        for plane in 0..6 {
            if planes & (1 << plane) == 0 {
                continue;
            }
            let m = clip_plane(self, &a[..n], plane, n_attrs, &mut b, obs);
            obs.plane(plane, &a[..n], &b[..m]);
            n = m;
            if n < 3 {
                return 0;
            }
            a[..n].copy_from_slice(&b[..n]);
        }
        out[..n].copy_from_slice(&a[..n]);
        n
    }
}

/// A vertex made by clipping an edge against a plane: on the edge from the
/// inside vertex toward the outside one, at `inside + t·(outside − inside)`
/// with t = d_in / (d_in − d_out) ∈ [0, 1], d the signed distances to the
/// plane (≥ 0 inside). The clip computes it from the end nearer the plane
/// (from the outside end with 1 − t when that one is nearer) and then puts
/// it exactly on the plane, so `inside + t·(outside − inside)` reproduces
/// it to rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// The plane, by outcode bit index (0 near, 1 far, 2 left, 3 right,
    /// 4 bottom, 5 top).
    pub plane: usize,
    /// Where the new vertex is in the plane's output polygon.
    pub at: usize,
    /// The edge's inside and outside vertices, by index in the plane's
    /// input polygon.
    pub inside: usize,
    /// See `inside`.
    pub outside: usize,
    /// d_in, the inside vertex's distance to the plane (≥ 0).
    pub d_in: f64,
    /// d_out, the outside vertex's (< 0).
    pub d_out: f64,
    /// The intersection parameter t = d_in / (d_in − d_out).
    pub t: f64,
}

/// Told what [`ClipVolume::clip_observed`] does, in order: each crossing
/// of a plane as it is made, then that plane's input and output polygons.
/// Both methods do nothing by default; `()` is the observer that does
/// nothing.
pub trait ClipObserver {
    /// A vertex made by clipping an edge.
    #[inline(always)]
    fn crossing(&mut self, c: Crossing) {
        let _ = c;
    }
    /// The polygon before and after clipping against `plane`.
    #[inline(always)]
    fn plane(&mut self, plane: usize, input: &[ClipVertex], output: &[ClipVertex]) {
        let _ = (plane, input, output);
    }
}

impl ClipObserver for () {}

fn clip_plane(
    vol: &ClipVolume,
    poly: &[ClipVertex],
    plane: usize,
    n_attrs: usize,
    out: &mut [ClipVertex; MAX_POLY],
    obs: &mut impl ClipObserver,
) -> usize {
    let mut n = 0;
    let dist = |v: &ClipVertex| vol.distances(v.pos)[plane];
    for i in 0..poly.len() {
        let cur = &poly[i];
        let j = (i + 1) % poly.len();
        let next = &poly[j];
        let (dc, dn) = (dist(cur), dist(next));
        let (cin, nin) = (dc >= 0.0, dn >= 0.0);
        if cin && n < MAX_POLY {
            out[n] = *cur;
            n += 1;
        }
        if cin != nin && n < MAX_POLY {
            let cut = intersect(cur, next, dc, dn, n_attrs);
            out[n] = on_plane(vol, cut, plane);
            // Told as the edge from its inside vertex toward its outside one.
            let (ii, oi, din, dout) = if cin { (i, j, dc, dn) } else { (j, i, dn, dc) };
            obs.crossing(Crossing {
                plane,
                at: n,
                inside: ii,
                outside: oi,
                d_in: din,
                d_out: dout,
                t: din / (din - dout),
            });
            n += 1;
        }
    }
    n
}

/// Where the edge from `a` to `b` (signed distances `da`, `db` of
/// opposite signs) meets the plane: interpolated from the end nearer the
/// plane (the inside one on a tie), whichever way the edge is traversed,
/// so both triangles sharing it get the same bits. From the nearer end the
/// step t is at most ½ and the rounding is of the size of the nearer
/// end's coordinates; from the far end of an edge whose ends differ by
/// more than 2⁵³ (a vertex at 6e288 and one at 3), t rounds to 1 and the
/// point lands anywhere along the edge.
fn intersect(a: &ClipVertex, b: &ClipVertex, da: f64, db: f64, n_attrs: usize) -> ClipVertex {
    let a_first = if da.abs() == db.abs() {
        da >= 0.0
    } else {
        da.abs() < db.abs()
    };
    let (from, to, df, dt) = if a_first {
        (a, b, da, db)
    } else {
        (b, a, db, da)
    };
    lerp(from, to, df / (df - dt), n_attrs)
}

/// The intersection `v` with `plane` put exactly on the plane. The lerp
/// leaves it off the plane by the rounding of the coordinates' own
/// magnitude, which for a triangle far larger than the guard band (or a
/// field of view of 1e-25 degrees) is many times the whole guard band:
/// the polygon came out of the clip wrong (a quarter of the image for a
/// surface that fills it). The plane's coordinate is a function of the
/// lerp's bits, so a shared edge still clips to the same bits.
fn on_plane(vol: &ClipVolume, mut v: ClipVertex, plane: usize) -> ClipVertex {
    let w = if vol.ortho { 1.0 } else { v.pos.z };
    match plane {
        0 => v.pos.z = vol.near,
        1 => v.pos.z = vol.far,
        2 => v.pos.x = -vol.gx * w,
        3 => v.pos.x = vol.gx * w,
        4 => v.pos.y = -vol.gy * w,
        _ => v.pos.y = vol.gy * w,
    }
    v
}

fn lerp(a: &ClipVertex, b: &ClipVertex, t: f64, n_attrs: usize) -> ClipVertex {
    let mut v = *a;
    v.pos = a.pos + (b.pos - a.pos) * t;
    for k in 0..n_attrs {
        v.attrs[k] = a.attrs[k] + (b.attrs[k] - a.attrs[k]) * t;
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, w: f64, a: f64) -> ClipVertex {
        let mut attrs = [0.0; MAX_ATTRS];
        attrs[0] = a;
        ClipVertex {
            pos: DVec3::new(x, y, w),
            attrs,
        }
    }

    #[test]
    fn the_range_bound_is_two_to_the_990_and_rejects_nan() {
        assert_eq!(MAX_CLIP_COORD, 2f64.powi(990));
        assert!(in_range(&v(MAX_CLIP_COORD, -MAX_CLIP_COORD, 1.0, 0.0), 1));
        assert!(!in_range(&v(f64::MAX, 0.0, 1.0, 0.0), 1));
        assert!(!in_range(&v(0.0, f64::NAN, 1.0, 0.0), 1));
        assert!(!in_range(&v(0.0, 0.0, 1.0, 1e300), 1));
        // An attribute past the ones in use is not looked at.
        assert!(in_range(&v(0.0, 0.0, 1.0, 1e300), 0));
    }

    #[test]
    fn clipping_at_the_range_bound_gives_finite_vertices_on_the_planes() {
        // The largest coordinates the bound admits, on both sides of every
        // plane: each new vertex is finite and inside the volume.
        let vol = ClipVolume::new(1e-6, 1e6, 1, 1);
        let m = MAX_CLIP_COORD;
        let tri = [v(-m, m, -m, m), v(m, -m, m, -m), v(1e-3, 0.0, 1.0, 0.0)];
        let planes = tri.iter().fold(0, |a, t| a | vol.outcode(t.pos));
        let mut out = [tri[0]; MAX_POLY];
        let n = vol.clip(&tri, planes, 1, &mut out);
        assert!(n >= 3, "{n}");
        for c in &out[..n] {
            assert!(c.pos.is_finite() && c.attrs[0].is_finite(), "{c:?}");
            assert_eq!(vol.outcode(c.pos), 0, "{:?}", c.pos);
        }
    }

    fn vol() -> ClipVolume {
        ClipVolume::new(0.1, 100.0, 100, 100)
    }

    #[test]
    fn triangle_crossing_near_plane_becomes_quad() {
        let tri = [
            v(0.0, 0.0, 1.0, 1.0),
            v(1.0, 0.0, -1.0, 3.0),
            v(0.0, 1.0, -1.0, 3.0),
        ];
        let mut out = [tri[0]; MAX_POLY];
        let n = vol().clip(&tri, outcode::NEAR, 1, &mut out);
        assert_eq!(n, 3);
        for p in &out[..n] {
            assert!(p.pos.z >= 0.1 - 1e-12, "w = {}", p.pos.z);
        }
        // The intersection at w = 0.1 is t = 0.9/2 along each edge.
        let t = 0.45;
        assert!((out[1].attrs[0] - (1.0 + 2.0 * t)).abs() < 1e-12);
        let tri2 = [
            v(0.0, 0.0, 1.0, 0.0),
            v(1.0, 0.0, 1.0, 0.0),
            v(0.0, 1.0, -1.0, 0.0),
        ];
        assert_eq!(vol().clip(&tri2, outcode::NEAR, 1, &mut out), 4);
    }

    #[test]
    fn triangle_wholly_behind_the_eye_vanishes() {
        let tri = [
            v(0.0, 0.0, -1.0, 0.0),
            v(1.0, 0.0, -2.0, 0.0),
            v(0.0, 1.0, -0.5, 0.0),
        ];
        assert_eq!(
            tri.iter().fold(0xff, |c, p| c & vol().outcode(p.pos)) & outcode::NEAR,
            outcode::NEAR
        );
        let mut out = [tri[0]; MAX_POLY];
        assert_eq!(vol().clip(&tri, outcode::NEAR, 0, &mut out), 0);
    }

    #[test]
    fn shared_edge_clips_to_identical_bits() {
        let a = v(0.3, 0.7, 2.0, 0.25);
        let b = v(-0.9, 0.1, -3.0, 0.75);
        let c = v(1.0, -1.0, 1.0, 0.0);
        let d = v(-1.0, 1.0, 4.0, 0.0);
        let mut o1 = [a; MAX_POLY];
        let mut o2 = [a; MAX_POLY];
        let n1 = vol().clip(&[a, b, c], outcode::NEAR, 1, &mut o1);
        let n2 = vol().clip(&[b, a, d], outcode::NEAR, 1, &mut o2);
        let on_plane = |o: &[ClipVertex]| {
            o.iter()
                .filter(|p| p.pos.z == 0.1 || (p.pos.z - 0.1).abs() < 1e-12)
                .map(|p| p.pos)
                .collect::<Vec<_>>()
        };
        let p1 = on_plane(&o1[..n1]);
        let p2 = on_plane(&o2[..n2]);
        assert!(p1.iter().any(|p| p2.contains(p)), "{p1:?} vs {p2:?}");
    }

    #[test]
    fn a_triangle_far_beyond_the_guard_band_clips_onto_it_exactly() {
        // A surface 1e27 clip units across around the view axis (what a
        // field of view of 1e-25 degrees makes of a unit square): clipped,
        // it is the guard band's square, every vertex exactly on or inside
        // it. Before the intersections were put on their planes, the
        // rounding of 1e27-sized coordinates (~1e11) left them far outside
        // the ±2^21-pixel band, and the fill drew a quarter of the image.
        let vol = ClipVolume::new(0.1, 100.0, 32, 24);
        let s = 2.3e27;
        for tri in [
            [
                v(-1.1 * s, -1.2 * s, 4.0, 0.0),
                v(3.0 * s, -1.2 * s, 4.0, 0.0),
                v(-1.1 * s, 2.0 * s, 4.0, 0.0),
            ],
            [
                v(-1.1 * s, -1.2 * s, 4.0, 0.0),
                v(0.9 * s, 0.8 * s, 4.0, 0.0),
                v(-1.1 * s, 0.8 * s, 4.0, 0.0),
            ],
        ] {
            let planes = tri.iter().fold(0, |c, p| c | vol.outcode(p.pos));
            let mut out = [tri[0]; MAX_POLY];
            let n = vol.clip(&tri, planes, 0, &mut out);
            assert!(n >= 3);
            for p in &out[..n] {
                assert_eq!(vol.outcode(p.pos), 0, "{:?} outside", p.pos);
            }
            // Both cover the band's centre: the clipped polygon is the
            // band's square, its four corners exactly.
            let corners = out[..n]
                .iter()
                .filter(|p| p.pos.x.abs() == vol.gx * 4.0 && p.pos.y.abs() == vol.gy * 4.0)
                .count();
            assert_eq!((n, corners), (4, 4), "{:?}", &out[..n]);
        }
        // Near: exactly at w = near.
        let tri = [
            v(0.0, 0.0, -1e30, 0.0),
            v(1.0, 0.0, 5.0, 0.0),
            v(0.0, 1.0, 5.0, 0.0),
        ];
        let mut out = [tri[0]; MAX_POLY];
        let n = vol.clip(&tri, outcode::NEAR, 0, &mut out);
        assert!(out[..n].iter().all(|p| p.pos.z >= 0.1), "{:?}", &out[..n]);
    }

    #[test]
    fn an_edge_to_a_vertex_beyond_2_pow_53_times_farther_clips_where_it_should() {
        // Found by the raster fuzz target: interpolated from the inside
        // end at w = 6.2e288, t rounded to 1 and the near-plane point came
        // out at x = 0 instead of x ≈ 2.84 (a concave polygon). From the
        // nearer end it is right, and the same bits either way round.
        let a = v(
            2.844_718_229_597_53,
            -2.148_533_534_315_902,
            -0.688_956_750_488_642_7,
            0.0,
        );
        let c = v(
            -3.709_161_983_752_511e183,
            4.885e-284,
            6.216_266_043_454_941e288,
            0.0,
        );
        let vol = ClipVolume::new(2.589_574_799_257_06, 1e300, 12, 18);
        let cut = |p: &ClipVertex, q: &ClipVertex| {
            let d = |x: &ClipVertex| vol.distances(x.pos)[0];
            on_plane(&vol, intersect(p, q, d(p), d(q), 0), 0).pos
        };
        let (ac, ca) = (cut(&a, &c), cut(&c, &a));
        assert_eq!(ac, ca);
        assert!(
            (ac.x - 2.844_718).abs() < 1e-5 && (ac.y + 2.148_533).abs() < 1e-5,
            "{ac:?}"
        );
        assert_eq!(ac.z, vol.near);
    }

    #[test]
    fn nan_is_outside() {
        assert_eq!(
            vol().outcode(DVec3::new(f64::NAN, 0.0, 1.0)) & (outcode::LEFT | outcode::RIGHT),
            outcode::LEFT | outcode::RIGHT
        );
    }
}
