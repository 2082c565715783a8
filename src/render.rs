//! The pipeline: plans and runs the passes a scene needs.
//!
//! ```text
//! Scene ─ validate ─ prepare (tessellate, matrices, coefficients, lights)
//!   │
//!   ├─ vertex stage (per object, vertices split over threads):
//!   │    world = M·p, n = normalise(M⁻ᵀ·n), clip = P·V·world, outcode;
//!   │    inside vertices are divided and snapped once; Gouraud lights here
//!   │
//!   └─ raster stage (rows split into fixed bands of BAND_ROWS, band b owned
//!        by thread b mod T): every thread walks all triangles in scene
//!        order, skips those outside its bands, culls back faces by the
//!        snapped area, clips the rest in homogeneous space, scan-converts
//!        into its bands, depth-tests (1/w, nearer wins, ties keep the
//!        first) and shades the fragments that pass
//! ```
//!
//! Determinism: every pixel's value depends only on the triangles that
//! cover it, in scene order, and on values computed per vertex or per
//! span start, never on which thread or band computed them; so the output
//! is the same bits for every thread count.
//!
//! Depth: the buffer holds q = 1/w in f32 (w the distance along the view
//! axis), larger is nearer, 0 is the background. f32 keeps 24 significant
//! bits at every magnitude, so q resolves depth to a relative 2⁻²⁴ ≈ 6·10⁻⁸
//! of the distance (3·10⁻⁷ units at distance 5) whatever near and far are;
//! plain z/w would lose almost all of it to a small near plane.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

use glam::{DMat3, DMat4, DVec3};

use crate::camera::{projection_matrix, view_matrix};
use crate::clip::{ClipVertex, ClipVolume, MAX_ATTRS, MAX_POLY};
use crate::error::Result;
use crate::light::{Coefficients, ShadingLight};
use crate::raster::interp::{Basis, Plane};
use crate::raster::{fill_polygon, first_row, is_front, signed_area2, snap, Point, MAX_VERTICES};
use crate::scene::{tessellate, Interpolation, Mesh, Scene, Shading};
use crate::shade::{clamp_rgb, face_normal, ShadeContext};

/// Rows per band of the raster stage's fixed partition.
pub const BAND_ROWS: i32 = 32;

/// Vertices per object below which the vertex stage runs on one thread.
const PARALLEL_VERTICES: usize = 8192;

/// A rendered image: linear colour and depth, row-major from the top left.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB per pixel, each channel in [0, 1].
    pub color: Vec<[f32; 3]>,
    /// 1/w per pixel (larger is nearer); 0 where nothing was drawn.
    pub depth: Vec<f32>,
    /// What the render did and how long it took.
    pub stats: Stats,
}

/// Counters and timings of one render. Timings are wall-clock and never
/// reach a pixel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Triangles submitted (after tessellation).
    pub triangles: u64,
    /// Fragments that passed the depth test.
    pub fragments: u64,
    /// Threads used.
    pub threads: usize,
    /// Milliseconds spent tessellating and preparing.
    pub prepare_ms: f64,
    /// Milliseconds in the vertex stage.
    pub vertex_ms: f64,
    /// Milliseconds in the raster stage.
    pub raster_ms: f64,
}

/// Renders a scene.
///
/// ```
/// let scene = scanline::Scene::default_scene();
/// let frame = scanline::render(&scene).unwrap();
/// assert_eq!(frame.color.len(), (frame.width * frame.height) as usize);
/// ```
pub fn render(scene: &Scene) -> Result<Frame> {
    Ok(Renderer::new(scene)?.render())
}

/// A scene prepared for rendering: validated, tessellated, with its
/// matrices, coefficients and lights resolved. Render it as often as
/// needed (benchmarks, animations) without preparing again.
pub struct Renderer {
    objects: Vec<Prepared>,
    ctx: ShadeContext,
    vp: DMat4,
    geo: Geometry,
    threads: usize,
    width: u32,
    height: u32,
    background: [f32; 3],
    prepare_ms: f64,
    scratch: std::sync::Mutex<Scratch>,
}

/// Buffers kept between frames.
#[derive(Default)]
struct Scratch {
    verts: Vec<Verts>,
    bins: Vec<Bins>,
}

impl Renderer {
    /// Validates and prepares a scene.
    pub fn new(scene: &Scene) -> Result<Self> {
        scene.validate()?;
        let t0 = Instant::now();
        let (w, h) = (scene.image.width, scene.image.height);
        let ctx = ShadeContext {
            lights: scene
                .lights
                .iter()
                .filter_map(ShadingLight::resolve)
                .collect(),
            eye: scene.camera.eye,
            shading: scene.render.shading,
        };
        let objects = prepare(scene);
        let vp = projection_matrix(&scene.camera, w, h) * view_matrix(&scene.camera);
        let geo = Geometry {
            vol: ClipVolume::new(scene.camera.near, scene.camera.far, w, h),
            half_w: f64::from(w) * 0.5,
            half_h: f64::from(h) * 0.5,
            perspective: scene.render.interpolation == Interpolation::Perspective,
        };
        Ok(Renderer {
            objects,
            ctx,
            vp,
            geo,
            threads: resolve_threads(scene.render.threads),
            width: w,
            height: h,
            background: clamp_rgb(scene.image.background),
            prepare_ms: (Instant::now() - t0).as_secs_f64() * 1e3,
            scratch: std::sync::Mutex::new(Scratch::default()),
        })
    }

    /// Renders one frame.
    #[must_use]
    pub fn render(&self) -> Frame {
        let mut frame = Frame {
            width: 0,
            height: 0,
            color: Vec::new(),
            depth: Vec::new(),
            stats: Stats::default(),
        };
        self.render_into(&mut frame);
        frame
    }

    /// Renders one frame into `frame`, reusing its buffers (and the
    /// renderer's own per-vertex buffers) from earlier frames.
    pub fn render_into(&self, frame: &mut Frame) {
        let (w, h) = (self.width, self.height);
        let threads = self.threads;
        let t1 = Instant::now();
        let Scratch {
            mut verts,
            mut bins,
        } = match self.scratch.lock() {
            Ok(mut g) => std::mem::take(&mut *g),
            Err(_) => Scratch::default(),
        };
        verts.resize_with(self.objects.len(), Verts::default);
        for (o, v) in self.objects.iter().zip(verts.iter_mut()) {
            vertex_stage(o, &self.ctx, &self.vp, &self.geo, threads, v);
        }
        let t2 = Instant::now();
        let npix = w as usize * h as usize;
        frame.width = w;
        frame.height = h;
        // Sized here, cleared band by band by the raster threads.
        frame.color.resize(npix, self.background);
        frame.depth.resize(npix, 0.0);
        let fragments = raster_stage(
            &self.objects,
            &verts,
            &self.ctx,
            &self.geo,
            threads,
            w,
            h,
            &mut frame.color,
            &mut frame.depth,
            &mut bins,
            self.background,
        );
        let t3 = Instant::now();
        if let Ok(mut g) = self.scratch.lock() {
            *g = Scratch { verts, bins };
        }
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        frame.stats = Stats {
            triangles: self
                .objects
                .iter()
                .map(|o| o.mesh.triangles.len() as u64)
                .sum(),
            fragments,
            threads,
            prepare_ms: self.prepare_ms,
            vertex_ms: ms(t1, t2),
            raster_ms: ms(t2, t3),
        };
    }
}

fn resolve_threads(n: usize) -> usize {
    if n > 0 {
        n
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }
}

/// An object ready for the pipeline.
struct Prepared {
    mesh: Arc<Mesh>,
    model: DMat4,
    normal_matrix: DMat3,
    coeffs: Coefficients,
    two_sided: bool,
    /// The model matrix mirrors (negative determinant): winding flips.
    mirrored: bool,
}

fn prepare(scene: &Scene) -> Vec<Prepared> {
    scene
        .objects
        .iter()
        .map(|o| {
            let mut mesh = tessellate(&o.shape);
            if mesh.normals.len() != mesh.positions.len() || mesh.normals.contains(&DVec3::ZERO) {
                mesh = Arc::new(repair_normals(&mesh));
            }
            let model = o.model_matrix();
            let m3 = DMat3::from_mat4(model);
            Prepared {
                mesh,
                model,
                normal_matrix: m3.inverse().transpose(),
                coeffs: Coefficients::new(&scene.materials[o.material], scene.ambient),
                two_sided: o.two_sided,
                mirrored: m3.determinant() < 0.0,
            }
        })
        .collect()
}

/// Replaces missing or zero vertex normals by angle-weighted ones.
fn repair_normals(mesh: &Mesh) -> Mesh {
    let mut computed = Mesh {
        positions: mesh.positions.clone(),
        normals: Vec::new(),
        triangles: mesh.triangles.clone(),
    };
    computed.compute_normals();
    let mut out = computed.clone();
    for (i, n) in out.normals.iter_mut().enumerate() {
        if let Some(given) = mesh.normals.get(i) {
            if *given != DVec3::ZERO {
                *n = *given;
            }
        }
    }
    out
}

/// Screen mapping and clipping shared by the stages.
struct Geometry {
    vol: ClipVolume,
    half_w: f64,
    half_h: f64,
    perspective: bool,
}

/// A vertex divided and snapped.
#[derive(Debug, Clone, Copy, Default)]
struct ScreenVertex {
    p: Point,
    /// 1/w.
    q: f64,
}

impl Geometry {
    /// Divides a clip-space (x, y, w) inside the clip volume and snaps it.
    /// The one place screen positions are made, for unclipped and clipped
    /// vertices alike.
    #[inline]
    fn project(&self, c: DVec3) -> ScreenVertex {
        let q = 1.0 / c.z;
        let x = (c.x * q + 1.0) * self.half_w;
        let y = (1.0 - c.y * q) * self.half_h;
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
/// [`Renderer`] so that repeated renders do not fault in fresh pages.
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
struct Verts {
    screen: Vec<ScreenVertex>,
    code: Vec<u8>,
    /// `n_attrs` attribute bit patterns per vertex, valid where `ready`.
    attrs: Vec<AtomicU64>,
    ready: Vec<AtomicBool>,
    n_attrs: usize,
    /// Object to clip space, for re-deriving clip coordinates of the few
    /// vertices that need clipping.
    mvp: DMat4,
}

impl Verts {
    /// Clip-space (x, y, w) of vertex `i`.
    #[inline]
    fn clip(&self, o: &Prepared, i: usize) -> DVec3 {
        let c = self.mvp * o.mesh.positions[i].extend(1.0);
        DVec3::new(c.x, c.y, c.w)
    }

    /// World position of vertex `i`.
    #[inline]
    fn world(o: &Prepared, i: usize) -> DVec3 {
        o.model.transform_point3(o.mesh.positions[i])
    }

    /// The attributes of vertex `i`, computed on first use.
    #[inline]
    fn attrs_of(&self, o: &Prepared, ctx: &ShadeContext, i: usize) -> [f64; MAX_ATTRS] {
        let mut out = [0.0; MAX_ATTRS];
        self.attrs_into(o, ctx, i, &mut out[..self.n_attrs]);
        out
    }

    /// Writes the attributes of vertex `i` (all `n_attrs` of them) into
    /// `out`, computing and caching them on first use.
    #[inline]
    fn attrs_into(&self, o: &Prepared, ctx: &ShadeContext, i: usize, out: &mut [f64]) {
        let na = self.n_attrs;
        if na == 0 {
            return;
        }
        let slot = &self.attrs[i * na..(i + 1) * na];
        if self.ready[i].load(Ordering::Acquire) {
            for (o, a) in out.iter_mut().zip(slot) {
                *o = f64::from_bits(a.load(Ordering::Relaxed));
            }
        } else {
            let n = (o.normal_matrix * o.mesh.normals[i]).normalize_or_zero();
            ctx.vertex_attrs(&o.coeffs, Self::world(o, i), n, o.two_sided, out);
            for (v, a) in out.iter().zip(slot) {
                a.store(v.to_bits(), Ordering::Relaxed);
            }
            self.ready[i].store(true, Ordering::Release);
        }
    }
}

fn vertex_stage(
    o: &Prepared,
    ctx: &ShadeContext,
    vp: &DMat4,
    geo: &Geometry,
    threads: usize,
    v: &mut Verts,
) {
    let nv = o.mesh.positions.len();
    let na = ctx.vertex_attr_count(o.two_sided);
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

/// Triangles per chunk of the binning pass. Fixed, so the partition never
/// depends on the thread count.
const CHUNK_TRIS: usize = 8192;

/// Bin entry flag: the polygon is a back face (of a two-sided object).
const BACK: u32 = 1 << 31;
/// Bin entry flag: the entry indexes the chunk's clipped polygons.
const CLIPPED: u32 = 1 << 30;
const INDEX_MASK: u32 = CLIPPED - 1;

/// A run of one object's triangles, binned together.
#[derive(Debug, Clone, Copy)]
struct Chunk {
    object: usize,
    start: usize,
    end: usize,
}

/// A chunk's polygons sorted into bands: entries are triangle indices (or
/// clipped-polygon indices) with flags, in scene order within each band.
#[derive(Default)]
struct Bins {
    per_band: Vec<Vec<u32>>,
    clipped: Vec<(Poly, [u32; 3])>,
}

/// A polygon ready to fill: snapped points, 1/w and raw attributes.
#[derive(Clone, Copy)]
struct Poly {
    n: usize,
    pts: [Point; MAX_POLY],
    q: [f64; MAX_POLY],
    attrs: [[f64; MAX_ATTRS]; MAX_POLY],
}

/// Per-polygon interpolation and shading state, made on its first span.
#[derive(Default)]
struct Setup {
    basis: Basis,
    q: Plane,
    attrs: [Plane; 6],
    flat: [f32; 3],
    face_normal: DVec3,
    back: bool,
}

/// One band of rows of the frame, with its thread's span buffer.
struct Band<'a> {
    y0: i32,
    y1: i32,
    color: &'a mut [[f32; 3]],
    depth: &'a mut [f32],
    spans: &'a mut [(i32, i32, i32); SPAN_BUFFER],
    setup: &'a mut Setup,
}

/// The pixels a polygon is shaded into.
struct Target<'a> {
    y0: i32,
    color: &'a mut [[f32; 3]],
    depth: &'a mut [f32],
}

/// What the raster stage reads, shared by all threads.
struct Stage<'g> {
    objects: &'g [Prepared],
    verts: &'g [Verts],
    ctx: &'g ShadeContext,
    geo: &'g Geometry,
    width: i32,
    height: i32,
    nbands: usize,
}

fn chunks_of(objects: &[Prepared]) -> Vec<Chunk> {
    let mut chunks = Vec::new();
    for (object, o) in objects.iter().enumerate() {
        let n = o.mesh.triangles.len();
        let mut start = 0;
        while start < n {
            let end = (start + CHUNK_TRIS).min(n);
            chunks.push(Chunk { object, start, end });
            start = end;
        }
    }
    chunks
}

/// Runs `f` on every item, the items split into `threads` contiguous runs
/// (each item's result depends only on the item).
fn parallel_for<T: Send>(items: &mut [T], threads: usize, f: impl Fn(&mut T) + Sync) {
    if threads <= 1 || items.len() <= 1 {
        items.iter_mut().for_each(f);
        return;
    }
    let per = items.len().div_ceil(threads);
    std::thread::scope(|s| {
        for run in items.chunks_mut(per) {
            let f = &f;
            s.spawn(move || run.iter_mut().for_each(f));
        }
    });
}

#[allow(clippy::too_many_arguments)]
fn raster_stage(
    objects: &[Prepared],
    verts: &[Verts],
    ctx: &ShadeContext,
    geo: &Geometry,
    threads: usize,
    w: u32,
    h: u32,
    color: &mut [[f32; 3]],
    depth: &mut [f32],
    bins: &mut Vec<Bins>,
    background: [f32; 3],
) -> u64 {
    let nbands = (h as usize).div_ceil(BAND_ROWS as usize);
    let stage = Stage {
        objects,
        verts,
        ctx,
        geo,
        width: w as i32,
        height: h as i32,
        nbands,
    };
    // Pass 1: cull, clip and bin every chunk of triangles.
    let chunks = chunks_of(objects);
    bins.resize_with(chunks.len(), Bins::default);
    bins.truncate(chunks.len());
    let mut work: Vec<(Chunk, &mut Bins)> = chunks.iter().copied().zip(bins.iter_mut()).collect();
    parallel_for(&mut work, threads, |(chunk, b)| stage.bin(*chunk, b));
    drop(work);
    // Pass 2: every thread fills its bands, chunk by chunk in scene order.
    let t = threads.clamp(1, nbands.max(1));
    let band_px = BAND_ROWS as usize * w as usize;
    let mut per_thread: Vec<Vec<(usize, Band<'_>)>> = (0..t).map(|_| Vec::new()).collect();
    let mut span_buffers: Vec<[(i32, i32, i32); SPAN_BUFFER]> =
        vec![[(0, 0, 0); SPAN_BUFFER]; nbands];
    let mut setups: Vec<Setup> = (0..nbands).map(|_| Setup::default()).collect();
    let bands = color
        .chunks_mut(band_px)
        .zip(depth.chunks_mut(band_px))
        .zip(span_buffers.iter_mut())
        .zip(setups.iter_mut());
    for (b, (((c, d), spans), setup)) in bands.enumerate() {
        let y0 = b as i32 * BAND_ROWS;
        let band = Band {
            y0,
            y1: (y0 + BAND_ROWS).min(h as i32),
            color: c,
            depth: d,
            spans,
            setup,
        };
        per_thread[b % t].push((b, band));
    }
    let bins = &*bins;
    let chunks = &chunks;
    let stage = &stage;
    let work = |mut bands: Vec<(usize, Band<'_>)>| -> u64 {
        let mut fragments = 0;
        for (b, band) in &mut bands {
            band.color.fill(background);
            band.depth.fill(0.0);
            for (chunk, cb) in chunks.iter().zip(bins) {
                fragments += stage.fill_band_from(*chunk, cb, *b, band);
            }
        }
        fragments
    };
    if t == 1 {
        return per_thread.into_iter().map(work).sum();
    }
    std::thread::scope(|s| {
        let handles: Vec<_> = per_thread
            .into_iter()
            .map(|b| s.spawn(move || work(b)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap_or(0)).sum()
    })
}

impl Stage<'_> {
    /// Bands `b0..=b1` covered by rows `lo..hi` and columns `cl..ch`
    /// clamped to the image, or `None` when no pixel centre can be covered.
    #[inline]
    fn bands_of(&self, pts: &[Point]) -> Option<(usize, usize)> {
        let (mut x0, mut x1, mut y0, mut y1) = (pts[0].x, pts[0].x, pts[0].y, pts[0].y);
        for p in &pts[1..] {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        let lo = first_row(y0).max(0);
        let hi = first_row(y1).min(i64::from(self.height));
        if lo >= hi || first_row(x0).max(0) >= first_row(x1).min(i64::from(self.width)) {
            return None;
        }
        Some((
            (lo / i64::from(BAND_ROWS)) as usize,
            ((hi - 1) / i64::from(BAND_ROWS)) as usize,
        ))
    }

    /// Pass 1 for one chunk: trivial rejection, clipping, back-face culling
    /// and binning.
    fn bin(&self, chunk: Chunk, bins: &mut Bins) {
        bins.per_band.resize_with(self.nbands, Vec::new);
        for b in &mut bins.per_band {
            b.clear();
        }
        bins.clipped.clear();
        let o = &self.objects[chunk.object];
        let v = &self.verts[chunk.object];
        for ti in chunk.start..chunk.end {
            let tri = o.mesh.triangles[ti];
            let [a, b, c] = tri.map(|i| i as usize);
            let (ca, cb, cc) = (v.code[a], v.code[b], v.code[c]);
            if ca | cb | cc == 0 {
                let pts = [v.screen[a].p, v.screen[b].p, v.screen[c].p];
                let Some(back) = facing(o, signed_area2(&pts)) else {
                    continue;
                };
                let Some((b0, b1)) = self.bands_of(&pts) else {
                    continue;
                };
                let entry = ti as u32 | if back { BACK } else { 0 };
                if b0 == b1 {
                    bins.per_band[b0].push(entry);
                } else {
                    for band in &mut bins.per_band[b0..=b1] {
                        band.push(entry);
                    }
                }
            } else if ca & cb & cc == 0 {
                self.bin_clipped(o, v, tri, ca | cb | cc, bins);
            }
        }
    }

    fn bin_clipped(&self, o: &Prepared, v: &Verts, tri: [u32; 3], planes: u8, bins: &mut Bins) {
        let na = v.n_attrs;
        let input = tri.map(|i| {
            let i = i as usize;
            ClipVertex {
                pos: v.clip(o, i),
                attrs: v.attrs_of(o, self.ctx, i),
            }
        });
        if input.iter().any(|c| !c.pos.is_finite()) {
            return;
        }
        let mut out = [input[0]; MAX_POLY];
        let n = self.geo.vol.clip(&input, planes, na, &mut out);
        if n < 3 {
            return;
        }
        let mut poly = Poly {
            n,
            pts: [Point::default(); MAX_POLY],
            q: [0.0; MAX_POLY],
            attrs: [[0.0; MAX_ATTRS]; MAX_POLY],
        };
        for (k, v) in out[..n].iter().enumerate() {
            let s = self.geo.project(v.pos);
            poly.pts[k] = s.p;
            poly.q[k] = s.q;
            poly.attrs[k] = v.attrs;
        }
        let Some(back) = facing(o, signed_area2(&poly.pts[..n])) else {
            return;
        };
        let Some((b0, b1)) = self.bands_of(&poly.pts[..n]) else {
            return;
        };
        let entry = bins.clipped.len() as u32 | CLIPPED | if back { BACK } else { 0 };
        bins.clipped.push((poly, tri));
        for band in &mut bins.per_band[b0..=b1] {
            band.push(entry);
        }
    }

    /// Pass 2: fills one chunk's polygons binned into band `b`.
    fn fill_band_from(&self, chunk: Chunk, bins: &Bins, b: usize, band: &mut Band<'_>) -> u64 {
        let Some(entries) = bins.per_band.get(b) else {
            return 0;
        };
        let o = &self.objects[chunk.object];
        let v = &self.verts[chunk.object];
        let mut fragments = 0;
        for &e in entries {
            let back = e & BACK != 0;
            let index = (e & INDEX_MASK) as usize;
            if e & CLIPPED != 0 {
                let (poly, tri) = &bins.clipped[index];
                fragments += self.fill(
                    band,
                    o,
                    v,
                    *tri,
                    back,
                    &poly.pts[..poly.n],
                    Source::Poly(poly),
                );
            } else {
                let tri = o.mesh.triangles[index];
                let idx = tri.map(|i| i as usize);
                let s = idx.map(|i| v.screen[i]);
                let pts = [s[0].p, s[1].p, s[2].p];
                fragments += self.fill(band, o, v, tri, back, &pts, Source::Tri { idx, s });
            }
        }
        fragments
    }

    /// Scan-converts a polygon into one band: coverage first, into a small
    /// span buffer; the interpolation setup runs only if a pixel is covered.
    #[allow(clippy::too_many_arguments)]
    fn fill(
        &self,
        band: &mut Band<'_>,
        o: &Prepared,
        v: &Verts,
        tri: [u32; 3],
        back: bool,
        pts: &[Point],
        src: Source<'_>,
    ) -> u64 {
        let spans = &mut *band.spans;
        let mut n = 0;
        fill_polygon(pts, (band.y0, band.y1), self.width, |row, x0, x1| {
            // A convex polygon has at most one span per scan line of the
            // band; the even-odd rule at most MAX_VERTICES / 2.
            if n < SPAN_BUFFER {
                spans[n] = (row, x0, x1);
                n += 1;
            }
        });
        if n == 0 {
            return 0;
        }
        let setup = &mut *band.setup;
        if !make_setup(&src, o, v, tri, back, self.geo, self.ctx, setup) {
            return 0;
        }
        let mut target = Target {
            y0: band.y0,
            color: &mut *band.color,
            depth: &mut *band.depth,
        };
        let mut fragments = 0;
        for &(row, x0, x1) in &spans[..n] {
            fragments += self.span(&mut target, o, setup, row, x0, x1);
        }
        fragments
    }

    /// Depth-tests and shades the pixels `x0..x1` of scan line `row`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn span(
        &self,
        band: &mut Target<'_>,
        o: &Prepared,
        s: &Setup,
        row: i32,
        x0: i32,
        x1: i32,
    ) -> u64 {
        let width = self.width;
        let base = ((row - band.y0) * width) as usize;
        let mut q = s.basis.at(&s.q, x0, row);
        let shading = self.ctx.shading;
        let na = match shading {
            Shading::Flat => 0,
            Shading::Gouraud => 3,
            Shading::Phong => 6,
        };
        // Attribute interpolants at the span start.
        let mut start = [0.0; 6];
        for (st, plane) in start.iter_mut().zip(&s.attrs).take(na) {
            *st = s.basis.at(plane, x0, row);
        }
        let perspective = self.geo.perspective;
        let depth = &mut band.depth[base + x0 as usize..base + x1 as usize];
        let color = &mut band.color[base + x0 as usize..base + x1 as usize];
        let mut fragments = 0;
        for (i, (d, c)) in depth.iter_mut().zip(color.iter_mut()).enumerate() {
            let qf = q as f32;
            if qf > *d {
                *d = qf;
                fragments += 1;
                let fi = i as f64;
                let inv = if perspective { 1.0 / q } else { 1.0 };
                let at = |k: usize| (start[k] + s.attrs[k].gx * fi) * inv;
                *c = match shading {
                    Shading::Flat => s.flat,
                    Shading::Gouraud => clamp_rgb(DVec3::new(at(0), at(1), at(2))),
                    Shading::Phong => {
                        let p = DVec3::new(at(0), at(1), at(2));
                        let mut nrm = DVec3::new(at(3), at(4), at(5));
                        if s.back {
                            nrm = -nrm;
                        }
                        self.ctx.phong_color(&o.coeffs, p, nrm, s.face_normal)
                    }
                };
            }
            q += s.q.gx;
        }
        fragments
    }
}

/// Spans buffered per polygon and band before shading: one per scan line
/// of a band for the convex polygons the pipeline makes, and room for the
/// even-odd rule's worst case.
const SPAN_BUFFER: usize = BAND_ROWS as usize * MAX_VERTICES / 2;

/// Whether a polygon of snapped signed area `area2` is drawn, and if so
/// whether as a back face: `None` for degenerate polygons and culled back
/// faces.
#[inline]
fn facing(o: &Prepared, area2: i128) -> Option<bool> {
    if area2 == 0 {
        return None;
    }
    let back = is_front(area2) == o.mirrored;
    if back && !o.two_sided {
        None
    } else {
        Some(back)
    }
}

/// Where a polygon's vertices come from: an unclipped triangle of the
/// vertex stage's output, or a clipped polygon.
enum Source<'p> {
    Tri {
        idx: [usize; 3],
        s: [ScreenVertex; 3],
    },
    Poly(&'p Poly),
}

/// Interpolation planes and per-polygon shading for a polygon.
fn make_setup(
    src: &Source<'_>,
    o: &Prepared,
    v: &Verts,
    tri: [u32; 3],
    back: bool,
    geo: &Geometry,
    ctx: &ShadeContext,
    out: &mut Setup,
) -> bool {
    let (offset, count) = match ctx.shading {
        Shading::Flat => (0, 0),
        Shading::Gouraud => (if back && o.two_sided { 3 } else { 0 }, 3),
        Shading::Phong => (0, 6),
    };
    // The three vertices the planes are fitted through: 1/w and the
    // attributes in use.
    let mut q3 = [0.0; 3];
    let mut a3 = [[0.0; 6]; 3];
    let basis = match src {
        Source::Tri { idx, s } => {
            let Some(basis) = Basis::new(&[s[0].p, s[1].p, s[2].p]) else {
                return false;
            };
            for k in 0..3 {
                q3[k] = s[k].q;
                if count > 0 {
                    let mut a = [0.0; 6];
                    v.attrs_into(o, ctx, idx[k], &mut a[..v.n_attrs]);
                    a3[k][..count].copy_from_slice(&a[offset..offset + count]);
                }
            }
            basis
        }
        Source::Poly(p) => {
            let Some(basis) = Basis::new(&p.pts[..p.n]) else {
                return false;
            };
            for (k, &i) in basis.idx.iter().enumerate() {
                q3[k] = p.q[i];
                a3[k][..count].copy_from_slice(&p.attrs[i][offset..offset + count]);
            }
            basis
        }
    };
    out.q = basis.plane(q3[0], q3[1], q3[2]);
    let w = if geo.perspective { q3 } else { [1.0; 3] };
    for (k, plane) in out.attrs.iter_mut().enumerate().take(count) {
        *plane = basis.plane(a3[0][k] * w[0], a3[1][k] * w[1], a3[2][k] * w[2]);
    }
    out.basis = basis;
    out.back = back;
    let (mut fnrm, mut flat) = (DVec3::ZERO, [0.0; 3]);
    if ctx.shading != Shading::Gouraud {
        let p = tri.map(|i| Verts::world(o, i as usize));
        fnrm = face_normal(p);
        if o.mirrored != back {
            fnrm = -fnrm;
        }
        if ctx.shading == Shading::Flat {
            flat = ctx.flat_color(&o.coeffs, fnrm, p);
        }
    }
    out.flat = flat;
    out.face_normal = fnrm;
    true
}
