//! The vertex stage: every vertex to clip space, its outcode, and, for
//! the vertices inside the clip volume, the divide and the snap to the
//! subpixel grid (four vertices side by side); the cached vertex
//! attributes (Gouraud colours, Phong positions and normals), computed on
//! first use or, for Gouraud colours, four at a time for the vertices the
//! binning pass marked.
//!
//! What it does not do: clipping (module `clip`, from the binning pass) or
//! culling.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use glam::{DMat4, DVec3};
use wide::{f64x4, CmpGe};

use crate::clip::{ClipVolume, MAX_ATTRS};
use crate::parallel;
use crate::raster::{snap, Point};
use crate::shade::{gouraud4, ShadeContext, LANES};

use super::prepare::Prepared;

/// Vertices per object below which the vertex stage runs on one thread.
pub(super) const PARALLEL_VERTICES: usize = 8192;

/// Screen mapping and clipping shared by the stages.
pub(super) struct Geometry {
    pub(super) vol: ClipVolume,
    pub(super) half_w: f64,
    pub(super) half_h: f64,
    pub(super) perspective: bool,
    /// For an orthographic view (a directional light's pass), its far
    /// depth: the stored depth is then q = 2 − d/far, linear in d and so
    /// in screen space, larger nearer, in (1, 2].
    pub(super) ortho_far: Option<f64>,
}

/// A vertex divided and snapped.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ScreenVertex {
    pub(super) p: Point,
    /// 1/w.
    pub(super) q: f64,
}

impl Geometry {
    /// Divides a clip-space (x, y, w) inside the clip volume and snaps it.
    /// The one place screen positions are made, for unclipped and clipped
    /// vertices alike.
    #[inline]
    pub(super) fn project(&self, c: DVec3) -> ScreenVertex {
        let (q, s) = match self.ortho_far {
            None => (1.0 / c.z, 1.0 / c.z),
            Some(far) => (2.0 - c.z / far, 1.0),
        };
        let x = (c.x * s + 1.0) * self.half_w;
        let y = (1.0 - c.y * s) * self.half_h;
        ScreenVertex {
            p: Point {
                x: snap(x),
                y: snap(y),
            },
            q,
        }
    }
}

/// The vertex stage's output for one object. Kept between frames by the
/// [`Renderer`](super::Renderer) so that repeated renders do not fault in fresh pages.
///
/// Vertex attributes (Gouraud colours, Phong position and normal) are
/// computed lazily, the first time a polygon that covers a pixel needs
/// them, and cached: vertices of back faces, of clipped-away geometry and
/// of triangles too small to cover a pixel centre are never lit. Gouraud
/// colours without the shadow mode's terms are lit earlier, between the
/// binning pass and the fill, for the vertices of the polygons binned
/// ([`light_needed`]): the same vertices as the fill would light, bar
/// the few of polygons whose bounding box holds a pixel centre their
/// edges leave out, and the same bits. Two
/// threads may compute the same vertex at once; both write the same bits
/// (the computation is a pure function of the vertex), so the cache holds
/// f64 bit patterns in relaxed atomics and a release/acquire flag, which
/// keeps it safe and deterministic.
#[derive(Default)]
pub(super) struct Verts {
    pub(super) screen: Vec<ScreenVertex>,
    pub(super) code: Vec<u8>,
    /// `n_attrs` attribute bit patterns per vertex, valid where `ready`.
    pub(super) attrs: Vec<AtomicU64>,
    pub(super) ready: Vec<AtomicBool>,
    /// Whether the binning pass marks the vertices its polygons use
    /// (`needed`) for [`light_needed`] to light four at a time before the
    /// fill: Gouraud colours without the shadow mode's terms. Off for
    /// every other pass (the lazy path alone).
    pub(super) batch: bool,
    /// Per vertex, set by the binning pass where `batch` is on.
    pub(super) needed: Vec<AtomicBool>,
    pub(super) n_attrs: usize,
    /// Object to clip space, for re-deriving clip coordinates of the few
    /// vertices that need clipping.
    pub(super) mvp: DMat4,
}

impl Verts {
    /// Clip-space (x, y, w) of vertex `i`.
    #[inline]
    pub(super) fn clip(&self, o: &Prepared, i: usize) -> DVec3 {
        let c = self.mvp * o.mesh.positions[i].extend(1.0);
        DVec3::new(c.x, c.y, c.w)
    }

    /// World position of vertex `i`.
    #[inline]
    pub(super) fn world(o: &Prepared, i: usize) -> DVec3 {
        o.model.transform_point3(o.mesh.positions[i])
    }

    /// The attributes of vertex `i`, computed on first use.
    #[inline]
    pub(super) fn attrs_of(&self, o: &Prepared, ctx: &ShadeContext, i: usize) -> [f64; MAX_ATTRS] {
        let mut out = [0.0; MAX_ATTRS];
        self.attrs_into(o, ctx, i, &mut out[..self.n_attrs]);
        out
    }

    /// Writes the attributes of vertex `i` (all `n_attrs` of them) into
    /// `out`, computing and caching them on first use.
    #[inline(always)]
    pub(super) fn attrs_into(&self, o: &Prepared, ctx: &ShadeContext, i: usize, out: &mut [f64]) {
        let na = self.n_attrs;
        if na == 0 {
            return;
        }
        let slot = &self.attrs[i * na..(i + 1) * na];
        if self.ready[i].load(Ordering::Acquire) {
            // Three attributes (a Gouraud colour) are the common case: a
            // fixed-length copy.
            if let (Ok(o3), Ok(s3)) = (
                <&mut [f64; 3]>::try_from(&mut *out),
                <&[AtomicU64; 3]>::try_from(slot),
            ) {
                *o3 = s3
                    .each_ref()
                    .map(|a| f64::from_bits(a.load(Ordering::Relaxed)));
                return;
            }
            for (o, a) in out.iter_mut().zip(slot) {
                *o = f64::from_bits(a.load(Ordering::Relaxed));
            }
        } else {
            self.light_vertex(o, ctx, i, out);
        }
    }

    /// The first use of vertex `i`: computes its attributes into `out` and
    /// caches them. Kept out of line so that the cached path inlines small.
    #[inline(never)]
    pub(super) fn light_vertex(&self, o: &Prepared, ctx: &ShadeContext, i: usize, out: &mut [f64]) {
        let na = self.n_attrs;
        let slot = &self.attrs[i * na..(i + 1) * na];
        let n = (o.normal_matrix * o.mesh.normals[i]).normalize_or_zero();
        ctx.vertex_attrs(&o.coeffs, Self::world(o, i), n, o.two_sided, out);
        if let Some(k) = o.normal_at {
            out[k..k + 3].copy_from_slice(&n.to_array());
        }
        for (v, a) in out.iter().zip(slot) {
            a.store(v.to_bits(), Ordering::Relaxed);
        }
        self.ready[i].store(true, Ordering::Release);
    }
}

impl Verts {
    /// Turns on the batched lighting of [`light_needed`] for this pass
    /// (after [`vertex_stage`], which turns it off): every mark cleared.
    pub(super) fn batch_lighting(&mut self) {
        let nv = self.ready.len();
        if self.needed.len() != nv {
            self.needed = (0..nv).map(|_| AtomicBool::new(false)).collect();
        }
        for m in &mut self.needed {
            *m.get_mut() = false;
        }
        self.batch = true;
    }

    /// Marks vertices `tri` as used by a polygon that is filled (the
    /// binning pass), where batched lighting is on.
    #[inline(always)]
    pub(super) fn mark(&self, tri: [usize; 3]) {
        if self.batch {
            for i in tri {
                self.needed[i].store(true, Ordering::Relaxed);
            }
        }
    }

    /// Lights the marked vertices `start..end` not yet lit, four at a
    /// time ([`gouraud4`]: the same bits as [`Verts::light_vertex`]).
    fn light_run(&self, o: &Prepared, ctx: &ShadeContext, (start, end): (usize, usize)) {
        let mut idx = [0usize; LANES];
        let mut k = 0;
        for i in start..end {
            if self.needed[i].load(Ordering::Relaxed) && !self.ready[i].load(Ordering::Acquire) {
                idx[k] = i;
                k += 1;
                if k == LANES {
                    self.light_four(o, ctx, &idx, LANES);
                    k = 0;
                }
            }
        }
        if k > 0 {
            for j in k..LANES {
                idx[j] = idx[0]; // padding: lit again, not stored again
            }
            self.light_four(o, ctx, &idx, k);
        }
    }

    /// Lights vertices `idx` and caches the first `count` of them.
    #[inline(always)]
    fn light_four(&self, o: &Prepared, ctx: &ShadeContext, idx: &[usize; LANES], count: usize) {
        let p = idx.map(|i| Self::world(o, i));
        let n = idx.map(|i| o.normal_matrix * o.mesh.normals[i]);
        let sides = gouraud4(
            &ctx.lamps,
            &ctx.lights,
            &o.coeffs,
            ctx.eye,
            (p, n),
            o.two_sided,
        );
        let na = self.n_attrs;
        for (lane, &i) in idx.iter().enumerate().take(count) {
            let slot = &self.attrs[i * na..(i + 1) * na];
            let front = sides[0][lane].iter();
            let back = sides[1][lane].iter();
            for (a, v) in slot.iter().zip(front.chain(back)) {
                a.store(v.to_bits(), Ordering::Relaxed);
            }
            self.ready[i].store(true, Ordering::Release);
        }
    }
}

/// Vertices per run of [`light_needed`]: a fixed partition.
const LIGHT_RUN: usize = 8192;

/// Lights every vertex the binning pass marked, in fixed runs of
/// [`LIGHT_RUN`] vertices over `threads`, before the fill reads them:
/// four vertices' square roots and divisions go side by side where the
/// fill's first use would take them one at a time. Objects without
/// batched lighting are left to the lazy path.
pub(super) fn light_needed(
    objects: &[Prepared],
    verts: &[Verts],
    ctx: &ShadeContext,
    threads: usize,
) {
    let mut runs = Vec::new();
    for (k, v) in verts.iter().enumerate() {
        if v.batch {
            let nv = v.needed.len();
            runs.extend(
                (0..nv)
                    .step_by(LIGHT_RUN)
                    .map(|s| (k, s, (s + LIGHT_RUN).min(nv))),
            );
        }
    }
    parallel::for_each(&mut runs, threads, |&mut (k, s, e)| {
        verts[k].light_run(&objects[k], ctx, (s, e));
    });
}

pub(super) fn vertex_stage(
    o: &Prepared,
    na: usize,
    vp: &DMat4,
    geo: &Geometry,
    threads: usize,
    v: &mut Verts,
) {
    let nv = o.mesh.positions.len();
    v.screen.resize(nv, ScreenVertex::default());
    v.code.resize(nv, 0);
    if v.attrs.len() != nv * na {
        v.attrs = (0..nv * na).map(|_| AtomicU64::new(0)).collect();
    }
    if v.ready.len() != nv {
        v.ready = (0..nv).map(|_| AtomicBool::new(false)).collect();
    }
    for r in &mut v.ready {
        *r.get_mut() = false;
    }
    v.batch = false;
    v.n_attrs = na;
    v.mvp = *vp * o.model;
    let mvp = v.mvp;
    let positions = &o.mesh.positions[..];
    let run = |start: usize, screen: &mut [ScreenVertex], code: &mut [u8]| {
        let end = start + screen.len();
        project_run(&mvp, geo, &positions[start..end], screen, code);
    };
    let t = if nv < PARALLEL_VERTICES {
        1
    } else {
        threads.max(1)
    };
    if t == 1 {
        run(0, &mut v.screen, &mut v.code);
        return;
    }
    let chunk = nv.div_ceil(t);
    std::thread::scope(|s| {
        for (k, (sc, co)) in v
            .screen
            .chunks_mut(chunk)
            .zip(v.code.chunks_mut(chunk))
            .enumerate()
        {
            let run = &run;
            s.spawn(move || run(k * chunk, sc, co));
        }
    });
}

/// Vertex `p` to clip space, its outcode, and inside the clip volume its
/// screen position: one vertex of the stage.
#[inline(always)]
fn project_one(mvp: &DMat4, geo: &Geometry, p: DVec3, s: &mut ScreenVertex, c: &mut u8) {
    let c4 = *mvp * p.extend(1.0);
    let clip = DVec3::new(c4.x, c4.y, c4.w);
    *c = geo.vol.outcode(clip);
    if *c == 0 {
        *s = geo.project(clip);
    }
}

/// [`project_one`] over a run of vertices, four at a time: each lane runs
/// the same IEEE operations in the same order (glam's matrix product with
/// w = 1, the clip distances, the divide and the viewport mapping), so the
/// bits are those of one vertex at a time; a group with a vertex outside
/// the clip volume takes the scalar path for each of its four.
fn project_run(
    mvp: &DMat4,
    geo: &Geometry,
    positions: &[DVec3],
    screen: &mut [ScreenVertex],
    code: &mut [u8],
) {
    let mut p4 = positions.chunks_exact(4);
    let mut s4 = screen.chunks_exact_mut(4);
    let mut c4 = code.chunks_exact_mut(4);
    for ((p, s), c) in p4.by_ref().zip(s4.by_ref()).zip(c4.by_ref()) {
        if let (Ok(p), Ok(s), Ok(c)) = (p.try_into(), s.try_into(), c.try_into()) {
            project_four(mvp, geo, p, s, c);
        }
    }
    let tails = p4
        .remainder()
        .iter()
        .zip(s4.into_remainder())
        .zip(c4.into_remainder());
    for ((&p, s), c) in tails {
        project_one(mvp, geo, p, s, c);
    }
}

/// Four vertices of [`project_run`].
#[inline(always)]
fn project_four(
    mvp: &DMat4,
    geo: &Geometry,
    p: &[DVec3; 4],
    s: &mut [ScreenVertex; 4],
    c: &mut [u8; 4],
) {
    let lanes = |f: fn(&DVec3) -> f64| f64x4::new([f(&p[0]), f(&p[1]), f(&p[2]), f(&p[3])]);
    let (px, py, pz) = (lanes(|v| v.x), lanes(|v| v.y), lanes(|v| v.z));
    let m = mvp;
    // glam's `mul_vec4`: ((x·px + y·py) + z·pz) + w·1, per output row.
    let row = |x: f64, y: f64, z: f64, w: f64| {
        let sp = f64x4::splat;
        ((sp(x) * px + sp(y) * py) + sp(z) * pz) + sp(w) * sp(1.0)
    };
    let cx = row(m.x_axis.x, m.y_axis.x, m.z_axis.x, m.w_axis.x);
    let cy = row(m.x_axis.y, m.y_axis.y, m.z_axis.y, m.w_axis.y);
    let cw = row(m.x_axis.w, m.y_axis.w, m.z_axis.w, m.w_axis.w);
    // `ClipVolume::distances`, all ≥ 0 (NaN fails) in every lane.
    let vol = &geo.vol;
    let sp = f64x4::splat;
    let w = if vol.ortho { sp(1.0) } else { cw };
    let (gx, gy) = (sp(vol.gx) * w, sp(vol.gy) * w);
    let zero = sp(0.0);
    let inside = (cw - sp(vol.near)).cmp_ge(zero)
        & (sp(vol.far) - cw).cmp_ge(zero)
        & (cx + gx).cmp_ge(zero)
        & (gx - cx).cmp_ge(zero)
        & (cy + gy).cmp_ge(zero)
        & (gy - cy).cmp_ge(zero);
    if !inside.all() {
        for k in 0..4 {
            project_one(mvp, geo, p[k], &mut s[k], &mut c[k]);
        }
        return;
    }
    // `Geometry::project`.
    let (q, scale) = match geo.ortho_far {
        None => {
            let q = sp(1.0) / cw;
            (q, q)
        }
        Some(far) => (sp(2.0) - cw / sp(far), sp(1.0)),
    };
    let x = ((cx * scale + sp(1.0)) * sp(geo.half_w)).to_array();
    let y = ((sp(1.0) - cy * scale) * sp(geo.half_h)).to_array();
    let q = q.to_array();
    for k in 0..4 {
        c[k] = 0;
        s[k] = ScreenVertex {
            p: Point {
                x: snap(x[k]),
                y: snap(y[k]),
            },
            q: q[k],
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::testing::xorshift_star as rng;

    #[test]
    fn four_vertices_project_as_one_at_a_time() {
        // Any matrices do: a perspective one whose w is positive for most
        // of the points (w = 4 − z and a little of x and y), and one whose
        // w row is the identity's (an orthographic view).
        let persp = DMat4::from_cols_array(&[
            1.3, 0.1, 0.05, 0.02, //
            -0.2, 1.7, -0.1, 0.03, //
            0.3, 0.2, -1.01, -1.0, //
            0.1, -0.3, 3.8, 4.0,
        ]);
        let ortho = DMat4::from_cols_array(&[
            0.31, 0.02, 0.0, 0.0, //
            -0.05, 0.45, 0.0, 0.0, //
            0.1, 0.07, -0.1, 0.0, //
            0.2, -0.1, 0.5, 1.0,
        ]);
        let views = [(persp, None), (ortho, Some(20.0))];
        let mut state = 0x1234_5678_9ABC_DEF1u64;
        for (m, ortho_far) in views {
            let mut vol = ClipVolume::new(0.1, 50.0, 640, 480);
            vol.ortho = ortho_far.is_some();
            let geo = Geometry {
                vol,
                half_w: 320.0,
                half_h: 240.0,
                perspective: true,
                ortho_far,
            };
            // Mostly inside, some behind the eye or far off to the side,
            // a few NaN; 4001 of them, so the run has a scalar tail.
            let positions: Vec<DVec3> = (0..4001)
                .map(|_| {
                    let u = rng(&mut state);
                    // The guard band is ±2^21 pixels: spreads of 10² to
                    // 10⁸ (evenly in the logarithm) cross it at every
                    // distance.
                    let spread = if u < 0.8 {
                        2.0
                    } else {
                        libm::pow(10.0, 2.0 + 6.0 * rng(&mut state))
                    };
                    let mut p = DVec3::new(
                        (rng(&mut state) - 0.5) * spread,
                        (rng(&mut state) - 0.5) * spread,
                        (rng(&mut state) - 0.5) * spread,
                    );
                    if u > 0.995 {
                        p.y = f64::NAN;
                    }
                    p
                })
                .collect();
            let n = positions.len();
            let (mut s4, mut c4) = (vec![ScreenVertex::default(); n], vec![0u8; n]);
            project_run(&m, &geo, &positions, &mut s4, &mut c4);
            let mut inside = 0;
            for (k, &p) in positions.iter().enumerate() {
                let (mut s, mut c) = (ScreenVertex::default(), 0u8);
                project_one(&m, &geo, p, &mut s, &mut c);
                assert_eq!(c, c4[k], "outcode of vertex {k}");
                if c == 0 {
                    inside += 1;
                    assert_eq!(s.p, s4[k].p, "vertex {k}");
                    assert_eq!(s.q.to_bits(), s4[k].q.to_bits(), "vertex {k}");
                }
            }
            assert!(inside > n / 2 && inside < n, "{inside} of {n} inside");
        }
    }
}
