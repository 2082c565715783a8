//! The vertex stage: every vertex to clip space, its outcode, and, for
//! the vertices inside the clip volume, the divide and the snap to the
//! subpixel grid; the lazily computed, cached vertex attributes (Gouraud
//! colours, Phong positions and normals).
//!
//! What it does not do: clipping (module `clip`, from the binning pass) or
//! culling.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use glam::{DMat4, DVec3};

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
/// of triangles too small to cover a pixel centre are never lit. Two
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
    let run = |start: usize, screen: &mut [ScreenVertex], code: &mut [u8]| {
        for (k, (s, c)) in screen.iter_mut().zip(code.iter_mut()).enumerate() {
            let c4 = mvp * o.mesh.positions[start + k].extend(1.0);
            let clip = DVec3::new(c4.x, c4.y, c4.w);
            *c = geo.vol.outcode(clip);
            if *c == 0 {
                *s = geo.project(clip);
            }
        }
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
