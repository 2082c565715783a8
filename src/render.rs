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

use std::sync::Arc;
use std::time::Instant;

use glam::{DMat3, DMat4, DVec3};

use crate::camera::{projection_matrix, view_matrix};
use crate::clip::{ClipVertex, ClipVolume, MAX_ATTRS, MAX_POLY};
use crate::error::Result;
use crate::light::{Coefficients, ShadingLight};
use crate::raster::interp::{Basis, Plane};
use crate::raster::{fill_polygon, first_row, is_front, signed_area2, snap, Point};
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
}

impl Renderer {
    /// Validates and prepares a scene.
    pub fn new(scene: &Scene) -> Result<Self> {
        scene.validate()?;
        let t0 = Instant::now();
        let (w, h) = (scene.image.width, scene.image.height);
        let ctx = ShadeContext {
            lights: scene.lights.iter().filter_map(ShadingLight::resolve).collect(),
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
        })
    }

    /// Renders one frame.
    #[must_use]
    pub fn render(&self) -> Frame {
        let (w, h) = (self.width, self.height);
        let threads = self.threads;
        let t1 = Instant::now();
        let verts: Vec<Verts> = self.objects.iter().map(|o| vertex_stage(o, &self.ctx, &self.vp, &self.geo, threads)).collect();
        let t2 = Instant::now();
        let npix = w as usize * h as usize;
        let mut color = vec![self.background; npix];
        let mut depth = vec![0.0f32; npix];
        let fragments = raster_stage(&self.objects, &verts, &self.ctx, &self.geo, threads, w, h, &mut color, &mut depth);
        let t3 = Instant::now();
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        Frame {
            width: w,
            height: h,
            color,
            depth,
            stats: Stats {
                triangles: self.objects.iter().map(|o| o.mesh.triangles.len() as u64).sum(),
                fragments,
                threads,
                prepare_ms: self.prepare_ms,
                vertex_ms: ms(t1, t2),
                raster_ms: ms(t2, t3),
            },
        }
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
            if mesh.normals.len() != mesh.positions.len() || mesh.normals.iter().any(|n| *n == DVec3::ZERO) {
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
            p: Point { x: snap(x), y: snap(y) },
            q,
        }
    }
}

/// The vertex stage's output for one object.
struct Verts {
    screen: Vec<ScreenVertex>,
    clip: Vec<DVec3>,
    code: Vec<u8>,
    /// `n_attrs` attributes per vertex.
    attrs: Vec<f64>,
    n_attrs: usize,
    /// World positions (flat shading only).
    world: Vec<DVec3>,
}

fn vertex_stage(o: &Prepared, ctx: &ShadeContext, vp: &DMat4, geo: &Geometry, threads: usize) -> Verts {
    let nv = o.mesh.positions.len();
    let na = ctx.vertex_attr_count(o.two_sided);
    let keep_world = ctx.shading == Shading::Flat;
    let mut v = Verts {
        screen: vec![ScreenVertex::default(); nv],
        clip: vec![DVec3::ZERO; nv],
        code: vec![0; nv],
        attrs: vec![0.0; nv * na],
        n_attrs: na,
        world: if keep_world { vec![DVec3::ZERO; nv] } else { Vec::new() },
    };
    let mvp = *vp * o.model;
    let run = |start: usize, screen: &mut [ScreenVertex], clip: &mut [DVec3], code: &mut [u8], attrs: &mut [f64], world: &mut [DVec3]| {
        for k in 0..screen.len() {
            let i = start + k;
            let p = o.mesh.positions[i];
            let c4 = mvp * p.extend(1.0);
            let c = DVec3::new(c4.x, c4.y, c4.w);
            clip[k] = c;
            let oc = geo.vol.outcode(c);
            code[k] = oc;
            if oc == 0 {
                screen[k] = geo.project(c);
            }
            if na > 0 || !world.is_empty() {
                let wp = o.model.transform_point3(p);
                if !world.is_empty() {
                    world[k] = wp;
                }
                if na > 0 {
                    let n = (o.normal_matrix * o.mesh.normals[i]).normalize_or_zero();
                    ctx.vertex_attrs(&o.coeffs, wp, n, o.two_sided, &mut attrs[k * na..(k + 1) * na]);
                }
            }
        }
    };
    let t = if nv < PARALLEL_VERTICES { 1 } else { threads.max(1) };
    if t == 1 {
        run(0, &mut v.screen, &mut v.clip, &mut v.code, &mut v.attrs, &mut v.world);
        return v;
    }
    let chunk = nv.div_ceil(t);
    std::thread::scope(|s| {
        let mut screen = v.screen.chunks_mut(chunk);
        let mut clip = v.clip.chunks_mut(chunk);
        let mut code = v.code.chunks_mut(chunk);
        let mut attrs = v.attrs.chunks_mut((chunk * na).max(1));
        let mut world = v.world.chunks_mut(chunk);
        for k in 0..t {
            let (Some(sc), Some(cl), Some(co)) = (screen.next(), clip.next(), code.next()) else {
                break;
            };
            let at: &mut [f64] = if na > 0 { attrs.next().unwrap_or_default() } else { &mut [] };
            let wo: &mut [DVec3] = if keep_world { world.next().unwrap_or_default() } else { &mut [] };
            let run = &run;
            s.spawn(move || run(k * chunk, sc, cl, co, at, wo));
        }
    });
    v
}

/// One band of rows owned by a thread.
struct Band<'a> {
    y0: i32,
    y1: i32,
    color: &'a mut [[f32; 3]],
    depth: &'a mut [f32],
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
) -> u64 {
    let wu = w as usize;
    let band_px = BAND_ROWS as usize * wu;
    let nbands = (h as usize).div_ceil(BAND_ROWS as usize);
    let t = threads.clamp(1, nbands.max(1));
    let mut per_thread: Vec<Vec<Band<'_>>> = (0..t).map(|_| Vec::new()).collect();
    for (b, (c, d)) in color.chunks_mut(band_px).zip(depth.chunks_mut(band_px)).enumerate() {
        let y0 = b as i32 * BAND_ROWS;
        per_thread[b % t].push(Band {
            y0,
            y1: (y0 + BAND_ROWS).min(h as i32),
            color: c,
            depth: d,
        });
    }
    let work = |bands: Vec<Band<'_>>| {
        let mut r = Rasterizer {
            bands,
            threads: t as i32,
            width: w as i32,
            geo,
            ctx,
            fragments: 0,
        };
        for (o, v) in objects.iter().zip(verts) {
            r.draw_object(o, v);
        }
        r.fragments
    };
    if t == 1 {
        return per_thread.into_iter().map(work).sum();
    }
    std::thread::scope(|s| {
        let handles: Vec<_> = per_thread.into_iter().map(|b| s.spawn(|| work(b))).collect();
        handles.into_iter().map(|h| h.join().unwrap_or(0)).sum()
    })
}

/// Per-polygon interpolation and shading state, made on its first span.
struct Setup {
    basis: Basis,
    q: Plane,
    attrs: [Plane; 6],
    flat: [f32; 3],
    face_normal: DVec3,
    back: bool,
}

/// A polygon ready to fill: snapped points, 1/w and raw attributes.
struct Poly {
    n: usize,
    pts: [Point; MAX_POLY],
    q: [f64; MAX_POLY],
    attrs: [[f64; MAX_ATTRS]; MAX_POLY],
}

struct Rasterizer<'a, 'g> {
    bands: Vec<Band<'a>>,
    threads: i32,
    width: i32,
    geo: &'g Geometry,
    ctx: &'g ShadeContext,
    fragments: u64,
}

impl Rasterizer<'_, '_> {
    /// Whether any of this thread's bands meets rows `lo..hi`.
    #[inline]
    fn owns_any(&self, lo: i64, hi: i64) -> bool {
        if lo >= hi {
            return false;
        }
        let (b0, b1) = (lo / i64::from(BAND_ROWS), (hi - 1) / i64::from(BAND_ROWS));
        // Bands b0..=b1; ours are those ≡ bands[0] index mod threads.
        if b1 - b0 + 1 >= i64::from(self.threads) {
            return !self.bands.is_empty();
        }
        let Some(first) = self.bands.first() else {
            return false;
        };
        let mine = i64::from(first.y0 / BAND_ROWS);
        (b0..=b1).any(|b| b.rem_euclid(i64::from(self.threads)) == mine)
    }

    fn draw_object(&mut self, o: &Prepared, v: &Verts) {
        for tri in &o.mesh.triangles {
            let [a, b, c] = tri.map(|i| i as usize);
            let (ca, cb, cc) = (v.code[a], v.code[b], v.code[c]);
            if ca | cb | cc == 0 {
                let s = [v.screen[a], v.screen[b], v.screen[c]];
                let pts = [s[0].p, s[1].p, s[2].p];
                let ymin = pts[0].y.min(pts[1].y).min(pts[2].y);
                let ymax = pts[0].y.max(pts[1].y).max(pts[2].y);
                let (lo, hi) = (first_row(ymin), first_row(ymax));
                if !self.owns_any(lo, hi) {
                    continue;
                }
                let area = signed_area2(&pts);
                if area == 0 {
                    continue;
                }
                let back = is_front(area) == o.mirrored;
                if back && !o.two_sided {
                    continue;
                }
                self.fill(o, v, *tri, back, (lo, hi), &pts, Source::Tri { idx: [a, b, c], s });
            } else if ca & cb & cc == 0 {
                self.draw_clipped(o, v, *tri, ca | cb | cc);
            }
        }
    }

    fn draw_clipped(&mut self, o: &Prepared, v: &Verts, tri: [u32; 3], planes: u8) {
        let na = v.n_attrs;
        let input = tri.map(|i| {
            let i = i as usize;
            let mut attrs = [0.0; MAX_ATTRS];
            attrs[..na].copy_from_slice(&v.attrs[i * na..(i + 1) * na]);
            ClipVertex { pos: v.clip[i], attrs }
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
        for k in 0..n {
            let s = self.geo.project(out[k].pos);
            poly.pts[k] = s.p;
            poly.q[k] = s.q;
            poly.attrs[k] = out[k].attrs;
        }
        let pts = &poly.pts[..n];
        let ymin = pts.iter().map(|p| p.y).min().unwrap_or(0);
        let ymax = pts.iter().map(|p| p.y).max().unwrap_or(0);
        let (lo, hi) = (first_row(ymin), first_row(ymax));
        if !self.owns_any(lo, hi) {
            return;
        }
        let area = signed_area2(pts);
        if area == 0 {
            return;
        }
        let back = is_front(area) == o.mirrored;
        if back && !o.two_sided {
            return;
        }
        self.fill(o, v, tri, back, (lo, hi), &poly.pts[..n], Source::Poly(&poly));
    }

    /// Scan-converts a polygon into this thread's bands. The interpolation
    /// setup runs only once some pixel is covered.
    #[allow(clippy::too_many_arguments)]
    fn fill(&mut self, o: &Prepared, v: &Verts, tri: [u32; 3], back: bool, rows: (i64, i64), pts: &[Point], src: Source<'_>) {
        let mut setup: Option<Option<Setup>> = None;
        let width = self.width;
        let threads = i64::from(self.threads);
        let geo = self.geo;
        let ctx = self.ctx;
        let shading = ctx.shading;
        let mut fragments = 0u64;
        let (b0, b1) = (rows.0 / i64::from(BAND_ROWS), (rows.1 - 1) / i64::from(BAND_ROWS));
        for band in self.bands.iter_mut() {
            let bi = i64::from(band.y0 / BAND_ROWS);
            if bi < b0 || bi > b1 {
                continue;
            }
            debug_assert!(bi % threads == bi.rem_euclid(threads));
            let (y0, y1) = (band.y0, band.y1);
            let depth = &mut *band.depth;
            let color = &mut *band.color;
            fill_polygon(pts, (y0, y1), width, |row, x0, x1| {
                let s = setup.get_or_insert_with(|| make_setup(&src, o, v, tri, back, geo, ctx));
                let Some(s) = s else { return };
                let base = ((row - y0) * width) as usize;
                let mut q = s.basis.at(&s.q, x0, row);
                // Attribute interpolants at the span start.
                let mut start = [0.0; 6];
                let na = match shading {
                    Shading::Flat => 0,
                    Shading::Gouraud => 3,
                    Shading::Phong => 6,
                };
                for k in 0..na {
                    start[k] = s.basis.at(&s.attrs[k], x0, row);
                }
                for x in x0..x1 {
                    let idx = base + x as usize;
                    let qf = q as f32;
                    if qf > depth[idx] {
                        depth[idx] = qf;
                        fragments += 1;
                        let i = f64::from(x - x0);
                        let inv = if geo.perspective { 1.0 / q } else { 1.0 };
                        let at = |k: usize| (start[k] + s.attrs[k].gx * i) * inv;
                        color[idx] = match shading {
                            Shading::Flat => s.flat,
                            Shading::Gouraud => clamp_rgb(DVec3::new(at(0), at(1), at(2))),
                            Shading::Phong => {
                                let p = DVec3::new(at(0), at(1), at(2));
                                let mut nrm = DVec3::new(at(3), at(4), at(5));
                                if s.back {
                                    nrm = -nrm;
                                }
                                ctx.phong_color(&o.coeffs, p, nrm, s.face_normal)
                            }
                        };
                    }
                    q += s.q.gx;
                }
            });
        }
        self.fragments += fragments;
    }
}

/// Where a polygon's vertices come from: an unclipped triangle of the
/// vertex stage's output, or a clipped polygon.
enum Source<'p> {
    Tri { idx: [usize; 3], s: [ScreenVertex; 3] },
    Poly(&'p Poly),
}

impl Source<'_> {
    fn pts(&self) -> &[Point] {
        match self {
            Source::Tri { .. } => &[],
            Source::Poly(p) => &p.pts[..p.n],
        }
    }

    #[inline]
    fn q(&self, k: usize) -> f64 {
        match self {
            Source::Tri { s, .. } => s[k].q,
            Source::Poly(p) => p.q[k],
        }
    }

    #[inline]
    fn attr(&self, v: &Verts, k: usize, a: usize) -> f64 {
        match self {
            Source::Tri { idx, .. } => v.attrs[idx[k] * v.n_attrs + a],
            Source::Poly(p) => p.attrs[k][a],
        }
    }
}

/// Interpolation planes and per-polygon shading for a polygon.
fn make_setup(src: &Source<'_>, o: &Prepared, v: &Verts, tri: [u32; 3], back: bool, geo: &Geometry, ctx: &ShadeContext) -> Option<Setup> {
    let basis = match src {
        Source::Tri { s, .. } => Basis::new(&[s[0].p, s[1].p, s[2].p])?,
        Source::Poly(_) => Basis::new(src.pts())?,
    };
    let [i0, i1, i2] = basis.idx;
    let plane = |f: &dyn Fn(usize) -> f64| basis.plane(f(i0), f(i1), f(i2));
    let q = plane(&|i| src.q(i));
    let mut attrs = [Plane::default(); 6];
    let (offset, count) = match ctx.shading {
        Shading::Flat => (0, 0),
        Shading::Gouraud => (if back && o.two_sided { 3 } else { 0 }, 3),
        Shading::Phong => (0, 6),
    };
    for (k, a) in attrs.iter_mut().enumerate().take(count) {
        let idx = offset + k;
        *a = if geo.perspective {
            plane(&|i| src.attr(v, i, idx) * src.q(i))
        } else {
            plane(&|i| src.attr(v, i, idx))
        };
    }
    let world = |i: u32| -> DVec3 {
        let i = i as usize;
        match ctx.shading {
            Shading::Flat => v.world[i],
            Shading::Phong => DVec3::new(v.attrs[i * v.n_attrs], v.attrs[i * v.n_attrs + 1], v.attrs[i * v.n_attrs + 2]),
            Shading::Gouraud => DVec3::ZERO,
        }
    };
    let (mut fnrm, mut flat) = (DVec3::ZERO, [0.0; 3]);
    if ctx.shading != Shading::Gouraud {
        let p = tri.map(world);
        fnrm = face_normal(p);
        if o.mirrored {
            fnrm = -fnrm;
        }
        if back {
            fnrm = -fnrm;
        }
        if ctx.shading == Shading::Flat {
            flat = ctx.flat_color(&o.coeffs, fnrm, p);
        }
    }
    Some(Setup {
        basis,
        q,
        attrs,
        flat,
        face_normal: fnrm,
        back,
    })
}
