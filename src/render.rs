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
//!
//!  (only for a scene with transparent materials, module `transparency`:)
//!   opaque objects in the raster stage as above; then the transparent
//!   ones through the same stage in mode `Fragments`, which appends the
//!   fragments in front of the opaque depth to per-band lists instead of
//!   writing colour; the lists are sorted, and composited per pixel after
//!   the shadow masks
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

use crate::camera::{projection_matrix, view_matrix, Rays};
use crate::clip::{ClipVertex, ClipVolume, MAX_ATTRS, MAX_POLY};
use crate::error::{Error, Location, Result};
use crate::light::{Coefficients, ShadingLight};
use crate::raster::interp::{Basis, Plane};
use crate::raster::{fill_polygon, first_row, is_front, signed_area2, snap, Point, MAX_VERTICES};
use crate::scene::{tessellate, Interpolation, Mesh, Scene, Shading};
use crate::shade::{clamp_rgb, face_normal, ShadeContext, MAX_SHADOWED};
use crate::shadow::{self, LightPlan, LightView};
use crate::transparency::{self, BandLayers, Composite, Fragment, Layers, Optics, ShadowFragment};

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
    /// Linear RGB per pixel, each channel in [0, 1] (after the display's
    /// exposure, which the renderer applies to the lights).
    pub color: Vec<[f32; 3]>,
    /// 1/w per pixel (larger is nearer) of the nearest opaque surface (the
    /// z-buffer; transparent surfaces do not write it); 0 where no opaque
    /// surface was drawn.
    pub depth: Vec<f32>,
    /// The shadow mask of every light that casts shadows, in scene order.
    pub masks: Vec<LightMask>,
    /// What the render did and how long it took.
    pub stats: Stats,
    /// How the colour is shown and stored: the scene's `[display]`,
    /// checked, with its video lookup table (see [`Frame::to_rgb8`]).
    pub display: crate::display::Display,
    /// The shading split into its terms, when asked for
    /// ([`Renderer::with_layers`]); `None` otherwise.
    pub layers: Option<ShadingLayers>,
}

/// The illumination model's terms per pixel, each a layer over the image:
/// what the renderer adds up into [`Frame::color`]. Where nothing clips
/// (no channel of the sum, nor of a Gouraud vertex colour, beyond 1) and
/// no transparent surface is in front, `ambient + Σ (diffuse + specular)`
/// is the colour. The layers are of the opaque surfaces the z-buffer keeps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShadingLayers {
    /// k_a·I_a per pixel; 0 on the background.
    pub ambient: Vec<[f32; 3]>,
    /// Every light that lights anything, in scene order.
    pub lights: Vec<LightLayer>,
    /// The visible surface's unit normal, facing the viewer, as the
    /// shading used it; 0 on the background.
    pub normal: Vec<[f32; 3]>,
}

/// One light's terms per pixel, its shadow mask (and tint) applied.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LightLayer {
    /// The light's index in the scene's `[[lights]]`.
    pub light: usize,
    /// f(d)·I_L·k_d·(N·L).
    pub diffuse: Vec<[f32; 3]>,
    /// f(d)·I_L·k_s·(N·H)^s.
    pub specular: Vec<[f32; 3]>,
}

/// One light's shadow mask (a pattern array over the image) and, when
/// asked for ([`Renderer::keep_light_depth`]), the depth maps of its passes.
#[derive(Debug, Clone, PartialEq)]
pub struct LightMask {
    /// The light's index in the scene's `[[lights]]`.
    pub light: usize,
    /// Per pixel, how much of the light reaches the visible opaque point: 0
    /// fully shadowed (or facing away, N·L ≤ 0), 1 lit; behind transparent
    /// occluders the product of their k_t. 0 on the background.
    pub mask: Vec<f32>,
    /// Per pixel, the colour transparent occluders filter the light with
    /// (the product of their tints, see `transparency::tint`), multiplied
    /// into the light's term with the mask; 1 where no tinted surface is
    /// in the way. Empty (meaning 1 everywhere) unless the scene has a
    /// transparent material with a coloured diffuse term.
    pub tint: Vec<[f32; 3]>,
    /// Each view's depth map, `size`² values: distance along the view in
    /// [0, 1] of its depth range (0 near, 1 far or empty).
    pub depth_maps: Vec<DepthMap>,
}

/// A light view's depth map, normalised for display, and as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMap {
    /// The view it was rendered from.
    pub view: LightView,
    /// The map as the pass stored it: 1/w (perspective) or 2 − d/far
    /// (orthographic), larger nearer, 0 where nothing was drawn; what
    /// [`LightView::visibility`] reads.
    pub q: Vec<f32>,
    /// Texels per side.
    pub size: u32,
    /// Row-major, top row first: 0 at the near plane, 1 at the far plane or
    /// where nothing was drawn.
    pub depth: Vec<f32>,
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
    /// Milliseconds making shadow masks (light passes and look-ups).
    pub shadow_ms: f64,
    /// Transparent fragments kept in the per-pixel lists (in front of the
    /// opaque depth, at most `transparency::MAX_LAYERS` per pixel).
    pub transparent_fragments: u64,
    /// Milliseconds in the transparency pass (fragment lists, sorting,
    /// refraction and blending; the fragments' shadow look-ups are in
    /// `shadow_ms`).
    pub transparency_ms: f64,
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
    display: crate::display::Display,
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
    /// The shadow-casting lights' plans, in scene order.
    shadows: Vec<LightPlan>,
    /// Camera ray basis for reconstructing visible points.
    rays: Rays,
    keep_depth: bool,
    /// Whether frames carry [`ShadingLayers`].
    layers: bool,
    /// The scene index of each light in `ctx.lights`.
    light_index: Vec<usize>,
    /// Per object, its optical values (k_t = 0: opaque).
    optics: Vec<Optics>,
    /// Whether any object is transparent: only then do the fragment
    /// passes run and fragment lists exist.
    transparent: bool,
    /// Whether a transparent object filters light with a colour: only
    /// then do the masks get a tint layer.
    tinted: bool,
    /// η of the surrounding medium.
    medium_ior: f64,
    /// The camera's far distance.
    far: f64,
}

/// Buffers kept between frames.
#[derive(Default)]
struct Scratch {
    verts: Vec<Verts>,
    bins: Vec<Bins>,
    /// The shadow mode's per-pixel normals and per-light terms.
    normal: Vec<[f32; 3]>,
    terms: Vec<Vec<[f32; 3]>>,
}

impl Renderer {
    /// Validates and prepares a scene.
    pub fn new(scene: &Scene) -> Result<Self> {
        scene.validate()?;
        // The display stage: its exposure scales the lights (so it comes
        // before every clamp), its lookup table is built once here.
        let display = crate::display::Display::new(&scene.display)?;
        let exposed = crate::display::expose(scene);
        let scene = &*exposed;
        let t0 = Instant::now();
        let (w, h) = (scene.image.width, scene.image.height);
        let mut lights = Vec::new();
        let mut light_index = Vec::new();
        let mut shadow_slot = Vec::new();
        let mut casting = Vec::new();
        for (i, l) in scene.lights.iter().enumerate() {
            let Some(resolved) = ShadingLight::resolve(l) else {
                continue;
            };
            lights.push(resolved);
            light_index.push(i);
            if l.shadow.enabled {
                shadow_slot.push(Some(casting.len()));
                casting.push(i);
            } else {
                shadow_slot.push(None);
            }
        }
        if casting.len() > MAX_SHADOWED {
            return Err(Error::input(
                Location::default().field(format!("lights[{}].shadows", casting[MAX_SHADOWED])),
                format!("at most {MAX_SHADOWED} lights may cast shadows"),
            ));
        }
        let ctx = ShadeContext {
            lights,
            eye: scene.camera.eye,
            shading: scene.render.shading,
            shadow_slot,
            shadowed: casting.len(),
        };
        let mut objects = prepare(scene);
        let optics = Optics::ranked(
            scene
                .objects
                .iter()
                .map(|o| {
                    let m = &scene.materials[o.material];
                    Optics {
                        kt: m.kt,
                        ior: m.ior,
                        thickness: m.thickness,
                        tint: transparency::tint(m.diffuse()),
                        rank: 0,
                    }
                })
                .collect(),
        );
        for (o, optic) in objects.iter_mut().zip(&optics) {
            o.rank = optic.rank;
            // Gouraud colours carry no normal: a transparent object's
            // vertices get theirs after the colours, for refraction (the
            // shadow mode's Gouraud attributes start with it anyway).
            if o.transparent && ctx.shading == Shading::Gouraud && ctx.shadowed == 0 {
                o.normal_at = Some(ctx.vertex_attr_count(o.two_sided));
            }
        }
        let transparent = objects.iter().any(|o| o.transparent);
        let tinted = objects
            .iter()
            .zip(&optics)
            .any(|(o, optic)| o.transparent && optic.tint != DVec3::ONE);
        let shadows = if casting.is_empty() {
            Vec::new()
        } else {
            let bounds = world_bounds(&objects);
            casting
                .iter()
                .map(|&i| {
                    shadow::plan(&scene.lights[i], i, &scene.camera, (w, h), bounds).unwrap_or(
                        LightPlan {
                            light: i,
                            pcf: 0,
                            bias: [0.0; 2],
                            emitters: Vec::new(),
                        },
                    )
                })
                .collect()
        };
        let vp = projection_matrix(&scene.camera, w, h) * view_matrix(&scene.camera);
        let geo = Geometry {
            vol: ClipVolume::new(scene.camera.near, scene.camera.far, w, h),
            half_w: f64::from(w) * 0.5,
            half_h: f64::from(h) * 0.5,
            perspective: scene.render.interpolation == Interpolation::Perspective,
            ortho_far: None,
        };
        Ok(Renderer {
            display,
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
            shadows,
            rays: Rays::new(&scene.camera, w, h),
            keep_depth: false,
            layers: false,
            light_index,
            optics,
            transparent,
            tinted,
            medium_ior: scene.render.medium_ior,
            far: scene.camera.far,
        })
    }

    /// Whether frames carry the shading split into layers
    /// ([`Frame::layers`]: ambient, each light's diffuse and specular, the
    /// normals): off by default. It costs one more pass of the raster stage
    /// for the ambient term and the normals and two per light, after the
    /// frame is done; nothing when off.
    #[must_use]
    pub fn with_layers(mut self, on: bool) -> Self {
        self.layers = on;
        self
    }

    /// Whether frames keep each shadow pass's depth map
    /// ([`LightMask::depth_maps`]): off by default, as the maps are large.
    #[must_use]
    pub fn keep_light_depth(mut self, keep: bool) -> Self {
        self.keep_depth = keep;
        self
    }

    /// Renders one frame.
    #[must_use]
    pub fn render(&self) -> Frame {
        let mut frame = Frame {
            width: 0,
            height: 0,
            color: Vec::new(),
            depth: Vec::new(),
            masks: Vec::new(),
            stats: Stats::default(),
            display: self.display.clone(),
            layers: None,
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
        let mut scratch = match self.scratch.lock() {
            Ok(mut g) => std::mem::take(&mut *g),
            Err(_) => Scratch::default(),
        };
        let verts = &mut scratch.verts;
        verts.resize_with(self.objects.len(), Verts::default);
        for (o, v) in self.objects.iter().zip(verts.iter_mut()) {
            let extra = if o.normal_at.is_some() { 3 } else { 0 };
            let na = self.ctx.vertex_attr_count(o.two_sided) + extra;
            vertex_stage(o, na, &self.vp, &self.geo, threads, v);
        }
        let t2 = Instant::now();
        let npix = w as usize * h as usize;
        frame.width = w;
        frame.display = self.display.clone();
        frame.height = h;
        // Sized here, cleared band by band by the raster threads.
        frame.color.resize(npix, self.background);
        frame.depth.resize(npix, 0.0);
        let split = self.ctx.shadowed > 0;
        if split {
            scratch.normal.resize(npix, [0.0; 3]);
            scratch.terms.resize_with(self.ctx.shadowed, Vec::new);
            for t in &mut scratch.terms {
                t.resize(npix, [0.0; 3]);
            }
        }
        let targets = Targets {
            color: &mut frame.color,
            depth: &mut frame.depth,
            normal: if split { &mut scratch.normal } else { &mut [] },
            terms: if split {
                scratch.terms.iter_mut().map(|t| t.as_mut_slice()).collect()
            } else {
                Vec::new()
            },
        };
        let mode = if split { Mode::Split } else { Mode::Color };
        // Transparent objects are left out of the z-buffer: their own pass
        // follows.
        let which = if self.transparent {
            Which::Opaque
        } else {
            Which::All
        };
        let fragments = raster_stage(
            &self.objects,
            &scratch.verts,
            &self.ctx,
            &self.geo,
            threads,
            (w, h),
            mode,
            which,
            targets,
            Sinks::None,
            &mut scratch.bins,
            self.background,
        );
        let t3 = Instant::now();
        let mut layers = self
            .transparent
            .then(|| self.fragment_pass(&mut frame.depth, &scratch.verts, &mut scratch.bins));
        let t4 = Instant::now();
        frame.masks.clear();
        if split {
            let fragment_masks = self.shadow_pass(frame, &scratch.normal, layers.as_ref());
            self.resolve(frame, &scratch.terms);
            if let Some(layers) = &mut layers {
                resolve_fragments(layers, &fragment_masks);
            }
        }
        let t5 = Instant::now();
        if let Some(layers) = &layers {
            let composite = Composite {
                layers,
                optics: &self.optics,
                rays: &self.rays,
                far: self.far,
                medium_ior: self.medium_ior,
                width: w as usize,
                height: h as usize,
            };
            composite.run(&mut frame.color, &frame.depth, threads);
        }
        let t6 = Instant::now();
        if let Ok(mut g) = self.scratch.lock() {
            *g = scratch;
        }
        frame.layers = self.layers.then(|| self.layer_pass(frame));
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
            shadow_ms: if split { ms(t4, t5) } else { 0.0 },
            transparent_fragments: layers.as_ref().map_or(0, |l| l.len() as u64),
            transparency_ms: if self.transparent {
                ms(t3, t4) + ms(t5, t6)
            } else {
                0.0
            },
        };
    }

    /// The transparent objects through the raster stage in mode
    /// `Fragments`: their fragments in front of the opaque `depth`, in
    /// per-pixel lists (module `transparency`).
    fn fragment_pass(
        &self,
        depth: &mut [f32],
        verts: &[Verts],
        bins: &mut Vec<Bins>,
    ) -> Layers<Fragment> {
        let (w, h) = (self.width, self.height);
        let band_px = BAND_ROWS as usize * w as usize;
        let nbands = (h as usize).div_ceil(BAND_ROWS as usize);
        let mut bands: Vec<BandLayers<Fragment>> = (0..nbands)
            .map(|_| BandLayers::new(band_px, self.ctx.shadowed))
            .collect();
        raster_stage(
            &self.objects,
            verts,
            &self.ctx,
            &self.geo,
            self.threads,
            (w, h),
            Mode::Fragments,
            Which::Transparent,
            Targets {
                color: &mut [],
                depth,
                normal: &mut [],
                terms: Vec::new(),
            },
            Sinks::Camera(&mut bands),
            bins,
            self.background,
        );
        Layers::finish(bands, (w as usize, h as usize), self.threads)
    }

    /// Makes every shadow-casting light's mask: the light's depth passes,
    /// then a look-up per visible pixel, and per transparent fragment of
    /// `layers` (returned, in the same order as `frame.masks`).
    fn shadow_pass(
        &self,
        frame: &mut Frame,
        normal: &[[f32; 3]],
        layers: Option<&Layers<Fragment>>,
    ) -> Vec<FragmentMask> {
        let (w, h) = (self.width as usize, self.height as usize);
        // The visible point and normal of every covered pixel, once.
        let points: Vec<Option<(DVec3, DVec3)>> = (0..w * h)
            .map(|i| {
                let q = frame.depth[i];
                (q > 0.0).then(|| {
                    let p = self.rays.point(i % w, i / w, q);
                    (p, DVec3::from(normal[i].map(f64::from)))
                })
            })
            .collect();
        // The transparent fragments are receivers too.
        let frag_points: Vec<(DVec3, DVec3)> = layers.map_or_else(Vec::new, |l| {
            l.fragments()
                .iter()
                .map(|f| {
                    let i = f.pixel as usize;
                    (
                        self.rays.point(i % w, i / w, f.q),
                        DVec3::from(f.normal.map(f64::from)),
                    )
                })
                .collect()
        });
        let nf = frag_points.len();
        let mut face = vec![0u8; w * h];
        let mut frag_face = vec![0u8; nf];
        let mut fragment_masks = Vec::new();
        for plan in &self.shadows {
            let mut mask = vec![0.0f32; w * h];
            let mut depth_maps = Vec::new();
            // Tinted scenes: Σ weight·(light through) and Σ weight·(RGB
            // through), per pixel and per fragment; the tint is the ratio.
            let mut light = Light::new(if self.tinted { w * h } else { 0 });
            let mut frag_mask = vec![0.0f32; nf];
            let mut frag_light = Light::new(if self.tinted { nf } else { 0 });
            let weight = 1.0 / plan.emitters.len().max(1) as f32;
            for emitter in &plan.emitters {
                // Which view each pixel is looked up in, and N·L there
                // (0 where the emitter cannot light the point).
                let mut ndotl = vec![0.0f64; w * h];
                for (i, pn) in points.iter().enumerate() {
                    let Some((p, n)) = pn else { continue };
                    if let Some(l) = emitter.toward(*p) {
                        ndotl[i] = n.dot(l);
                        face[i] = emitter.view_for(*p) as u8;
                    }
                }
                let mut frag_ndotl = vec![0.0f64; nf];
                for (i, (p, n)) in frag_points.iter().enumerate() {
                    if let Some(l) = emitter.toward(*p) {
                        frag_ndotl[i] = n.dot(l);
                        frag_face[i] = emitter.view_for(*p) as u8;
                    }
                }
                for (vi, view) in emitter.views.iter().enumerate() {
                    let (map, deep) =
                        depth_pass(&self.objects, view, self.threads, self.transparent);
                    let deep = deep.filter(|d| !d.is_empty());
                    // Light through at p: the scalar and the RGB fraction.
                    let look = |p: DVec3, ndotl: f64| -> (f64, DVec3) {
                        match &deep {
                            Some(deep) => view.transmission(
                                &map,
                                p,
                                ndotl,
                                plan.pcf,
                                plan.bias,
                                |texel, d, b| {
                                    transparency::transmittance(
                                        deep,
                                        &self.optics,
                                        view,
                                        texel,
                                        d,
                                        b,
                                    )
                                },
                            ),
                            None => {
                                let v =
                                    f64::from(view.visibility(&map, p, ndotl, plan.pcf, plan.bias));
                                (v, DVec3::splat(v))
                            }
                        }
                    };
                    if deep.is_none() && !self.tinted {
                        // Nothing transparent in this view: the plain masks.
                        let rows = |y0: usize, out: &mut [f32]| {
                            for (k, m) in out.iter_mut().enumerate() {
                                let i = y0 * w + k;
                                let (Some((p, _)), true) = (points[i], ndotl[i] > 0.0) else {
                                    continue;
                                };
                                if usize::from(face[i]) == vi {
                                    *m += weight
                                        * view.visibility(&map, p, ndotl[i], plan.pcf, plan.bias);
                                }
                            }
                        };
                        parallel_rows(&mut mask, w, self.threads, rows);
                    } else {
                        let mut got = vec![(0.0f64, DVec3::ZERO); w * h];
                        let rows = |y0: usize, out: &mut [(f64, DVec3)]| {
                            for (k, g) in out.iter_mut().enumerate() {
                                let i = y0 * w + k;
                                let (Some((p, _)), true) = (points[i], ndotl[i] > 0.0) else {
                                    continue;
                                };
                                if usize::from(face[i]) == vi {
                                    *g = look(p, ndotl[i]);
                                }
                            }
                        };
                        parallel_rows(&mut got, w, self.threads, rows);
                        light.add(&mut mask, &got, weight);
                    }
                    if nf > 0 {
                        let mut got = vec![(0.0f64, DVec3::ZERO); nf];
                        let each = |start: usize, out: &mut [(f64, DVec3)]| {
                            for (k, g) in out.iter_mut().enumerate() {
                                let i = start + k;
                                if frag_ndotl[i] > 0.0 && usize::from(frag_face[i]) == vi {
                                    *g = look(frag_points[i].0, frag_ndotl[i]);
                                }
                            }
                        };
                        parallel_rows(&mut got, 1, self.threads, each);
                        frag_light.add(&mut frag_mask, &got, weight);
                    }
                    if self.keep_depth {
                        depth_maps.push(display_depth(view, &map));
                    }
                }
            }
            frame.masks.push(LightMask {
                light: plan.light,
                mask,
                depth_maps,
                tint: light.tint(),
            });
            fragment_masks.push(FragmentMask {
                mask: frag_mask,
                tint: frag_light.tint(),
            });
        }
        fragment_masks
    }

    /// colour = clamp(base + Σ mask · tint · term) per pixel.
    fn resolve(&self, frame: &mut Frame, terms: &[Vec<[f32; 3]>]) {
        for (i, c) in frame.color.iter_mut().enumerate() {
            if frame.depth[i] <= 0.0 {
                continue;
            }
            let mut sum = DVec3::from(c.map(f64::from));
            for (m, t) in frame.masks.iter().zip(terms) {
                let term = DVec3::from(t[i].map(f64::from)) * f64::from(m.mask[i]);
                sum += match m.tint.get(i) {
                    Some(tint) => term * DVec3::from(tint.map(f64::from)),
                    None => term,
                };
            }
            *c = clamp_rgb(sum);
        }
    }
}

/// One shadow-casting light's mask and tint over the transparent
/// fragments (in the order of their lists).
struct FragmentMask {
    mask: Vec<f32>,
    /// Empty when the scene has no tinted transparency.
    tint: Vec<[f32; 3]>,
}

/// The accumulated light through transparent occluders of a tinted scene:
/// Σ weight·(scalar) and Σ weight·(RGB) per receiver. Empty otherwise.
struct Light {
    plain: Vec<f64>,
    rgb: Vec<DVec3>,
}

impl Light {
    fn new(n: usize) -> Self {
        Light {
            plain: vec![0.0; n],
            rgb: vec![DVec3::ZERO; n],
        }
    }

    /// Adds one view's look-ups `got` with `weight` to `mask` (rounded as
    /// the plain masks are) and, when tinted, to the sums.
    fn add(&mut self, mask: &mut [f32], got: &[(f64, DVec3)], weight: f32) {
        let w64 = f64::from(weight);
        for (i, (m, (t, rgb))) in mask.iter_mut().zip(got).enumerate() {
            *m += weight * (*t as f32);
            if let (Some(p), Some(c)) = (self.plain.get_mut(i), self.rgb.get_mut(i)) {
                *p += w64 * t;
                *c += *rgb * w64;
            }
        }
    }

    /// The tint layer: RGB over scalar (1 where no light got through);
    /// exactly 1 wherever no tinted surface was in the way.
    fn tint(&self) -> Vec<[f32; 3]> {
        self.plain
            .iter()
            .zip(&self.rgb)
            .map(|(p, c)| {
                if *p > 0.0 {
                    (*c / *p)
                        .clamp(DVec3::ZERO, DVec3::ONE)
                        .as_vec3()
                        .to_array()
                } else {
                    [1.0; 3]
                }
            })
            .collect()
    }
}

/// The shadow mode's I_reflect of every transparent fragment:
/// clamp(base + Σ mask · tint · term), replacing the stored base.
fn resolve_fragments(layers: &mut Layers<Fragment>, masks: &[FragmentMask]) {
    for i in 0..layers.len() {
        let mut sum = DVec3::from(layers.fragments()[i].color.map(f64::from));
        for (m, t) in masks.iter().zip(layers.extra(i)) {
            let term = DVec3::from(t.map(f64::from)) * f64::from(m.mask[i]);
            sum += match m.tint.get(i) {
                Some(tint) => term * DVec3::from(tint.map(f64::from)),
                None => term,
            };
        }
        layers.fragments_mut()[i].color = clamp_rgb(sum);
    }
}

/// A layer pass's base colour, normals and term.
type PassOut = (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<[f32; 3]>);

/// Which of a material's terms a layer pass keeps.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Part {
    Ambient,
    Diffuse,
    Specular,
}

impl Renderer {
    /// The shading split into layers: the raster stage once more in the
    /// shadow mode's split form (a base and one deferred term) per layer,
    /// with the materials cut down to that term: the ambient base and the
    /// normals first, then each light's diffuse and specular. The same
    /// triangles in the same order win the same depth tests, so every
    /// layer is of the surface the frame shows; the masks (and tints) are
    /// applied as the frame's own resolve applies them.
    fn layer_pass(&self, frame: &Frame) -> ShadingLayers {
        let (w, h) = (self.width, self.height);
        let npix = w as usize * h as usize;
        let which = if self.transparent {
            Which::Opaque
        } else {
            Which::All
        };
        let mut bins = Vec::new();
        let mut pass = |part: Part, light: Option<&ShadingLight>| -> PassOut {
            let objects: Vec<Prepared> = self
                .objects
                .iter()
                .map(|o| {
                    let mut o = o.clone();
                    o.normal_at = None;
                    let c = &mut o.coeffs;
                    if part != Part::Ambient {
                        c.ambient = DVec3::ZERO;
                    }
                    if part != Part::Diffuse {
                        c.diffuse = DVec3::ZERO;
                        c.has_diffuse = false;
                    }
                    if part != Part::Specular {
                        c.specular = DVec3::ZERO;
                        c.has_specular = false;
                    }
                    o
                })
                .collect();
            let ctx = ShadeContext {
                lights: light.into_iter().cloned().collect(),
                eye: self.ctx.eye,
                shading: self.ctx.shading,
                shadow_slot: light.map_or_else(Vec::new, |_| vec![Some(0)]),
                shadowed: 1,
            };
            let mut verts: Vec<Verts> = objects.iter().map(|_| Verts::default()).collect();
            for (o, v) in objects.iter().zip(verts.iter_mut()) {
                vertex_stage(
                    o,
                    ctx.vertex_attr_count(o.two_sided),
                    &self.vp,
                    &self.geo,
                    self.threads,
                    v,
                );
            }
            let mut base = vec![[0.0f32; 3]; npix];
            let mut depth = vec![0.0f32; npix];
            let mut normal = vec![[0.0f32; 3]; npix];
            let mut term = vec![[0.0f32; 3]; npix];
            raster_stage(
                &objects,
                &verts,
                &ctx,
                &self.geo,
                self.threads,
                (w, h),
                Mode::Split,
                which,
                Targets {
                    color: &mut base,
                    depth: &mut depth,
                    normal: &mut normal,
                    terms: vec![&mut term],
                },
                Sinks::None,
                &mut bins,
                [0.0; 3],
            );
            (base, normal, term)
        };
        let (ambient, normal, _) = pass(Part::Ambient, None);
        let mut lights = Vec::new();
        for (k, light) in self.ctx.lights.iter().enumerate() {
            let mask = self.ctx.shadow_slot[k].and_then(|slot| frame.masks.get(slot));
            let shadowed = |mut t: Vec<[f32; 3]>| {
                if let Some(m) = mask {
                    for (i, v) in t.iter_mut().enumerate() {
                        let f = f64::from(m.mask[i]);
                        let tint = m.tint.get(i).copied().unwrap_or([1.0; 3]);
                        for (c, t) in v.iter_mut().zip(tint) {
                            *c = (f64::from(*c) * f * f64::from(t)) as f32;
                        }
                    }
                }
                t
            };
            let (_, _, diffuse) = pass(Part::Diffuse, Some(light));
            let (_, _, specular) = pass(Part::Specular, Some(light));
            lights.push(LightLayer {
                light: self.light_index[k],
                diffuse: shadowed(diffuse),
                specular: shadowed(specular),
            });
        }
        ShadingLayers {
            ambient,
            lights,
            normal,
        }
    }
}

/// Runs `f(first_row, rows)` over `buf` (rows of `width`) split into
/// contiguous runs of rows, one per thread. Each element's value depends
/// only on its own inputs, so the split never changes a result.
fn parallel_rows<T: Send>(
    buf: &mut [T],
    width: usize,
    threads: usize,
    f: impl Fn(usize, &mut [T]) + Sync,
) {
    let rows = buf.len() / width.max(1);
    let t = threads.clamp(1, rows.max(1));
    let per = rows.div_ceil(t).max(1) * width;
    if t == 1 {
        f(0, buf);
        return;
    }
    std::thread::scope(|s| {
        for (k, chunk) in buf.chunks_mut(per).enumerate() {
            let f = &f;
            s.spawn(move || f(k * per / width, chunk));
        }
    });
}

/// A light view's depth map with depths as 0 (near) .. 1 (far or empty).
fn display_depth(view: &LightView, map: &[f32]) -> DepthMap {
    let depth = map
        .iter()
        .map(|&q| {
            if q <= 0.0 {
                return 1.0;
            }
            let d = match view.ortho_far {
                Some(far) => (2.0 - f64::from(q)) * far,
                None => 1.0 / f64::from(q),
            };
            ((d - view.near) / (view.far - view.near)).clamp(0.0, 1.0) as f32
        })
        .collect();
    DepthMap {
        view: view.clone(),
        q: map.to_vec(),
        size: view.size,
        depth,
    }
}

/// A light's hidden-surface pass: the scene rasterized from `view` into a
/// depth map with the camera pass's rasterizer (depth only, both faces).
/// With `transparent` objects in the scene, only the opaque ones are
/// written to the map; the transparent ones' fragments in front of it are
/// returned as per-texel lists.
fn depth_pass(
    objects: &[Prepared],
    view: &LightView,
    threads: usize,
    transparent: bool,
) -> (Vec<f32>, Option<Layers<ShadowFragment>>) {
    let size = view.size;
    let mut vol = ClipVolume::new(view.near, view.far, size, size);
    vol.ortho = view.ortho_far.is_some();
    let geo = Geometry {
        vol,
        half_w: f64::from(size) * 0.5,
        half_h: f64::from(size) * 0.5,
        perspective: true,
        ortho_far: view.ortho_far,
    };
    let ctx = ShadeContext {
        lights: Vec::new(),
        eye: DVec3::ZERO,
        shading: Shading::Flat,
        shadow_slot: Vec::new(),
        shadowed: 0,
    };
    let mut verts: Vec<Verts> = objects.iter().map(|_| Verts::default()).collect();
    for (o, v) in objects.iter().zip(verts.iter_mut()) {
        vertex_stage(o, 0, &view.matrix, &geo, threads, v);
    }
    let mut map = vec![0.0f32; size as usize * size as usize];
    let mut bins = Vec::new();
    raster_stage(
        objects,
        &verts,
        &ctx,
        &geo,
        threads,
        (size, size),
        Mode::Depth,
        if transparent {
            Which::Opaque
        } else {
            Which::All
        },
        Targets {
            color: &mut [],
            depth: &mut map,
            normal: &mut [],
            terms: Vec::new(),
        },
        Sinks::None,
        &mut bins,
        [0.0; 3],
    );
    if !transparent {
        return (map, None);
    }
    let band_px = BAND_ROWS as usize * size as usize;
    let mut bands: Vec<BandLayers<ShadowFragment>> = (0..(size as usize)
        .div_ceil(BAND_ROWS as usize))
        .map(|_| BandLayers::new(band_px, 0))
        .collect();
    raster_stage(
        objects,
        &verts,
        &ctx,
        &geo,
        threads,
        (size, size),
        Mode::DepthFragments,
        Which::Transparent,
        Targets {
            color: &mut [],
            depth: &mut map,
            normal: &mut [],
            terms: Vec::new(),
        },
        Sinks::Light(&mut bands),
        &mut bins,
        [0.0; 3],
    );
    (
        map,
        Some(Layers::finish(
            bands,
            (size as usize, size as usize),
            threads,
        )),
    )
}

/// The world-space bounds of every object's vertices.
fn world_bounds(objects: &[Prepared]) -> shadow::Bounds {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for o in objects {
        for p in &o.mesh.positions {
            let w = o.model.transform_point3(*p);
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    if lo.x > hi.x {
        (DVec3::ZERO, DVec3::ZERO)
    } else {
        (lo, hi)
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
#[derive(Clone)]
struct Prepared {
    mesh: Arc<Mesh>,
    model: DMat4,
    normal_matrix: DMat3,
    coeffs: Coefficients,
    two_sided: bool,
    /// The model matrix mirrors (negative determinant): winding flips.
    mirrored: bool,
    /// Its index in the scene.
    id: usize,
    /// Its material has k_t > 0: drawn by the fragment passes only.
    transparent: bool,
    /// `transparency::Optics::rank` of its material.
    rank: u32,
    /// For a transparent Gouraud object outside the shadow mode, where its
    /// vertex normal follows the colours among the vertex attributes.
    normal_at: Option<usize>,
}

fn prepare(scene: &Scene) -> Vec<Prepared> {
    scene
        .objects
        .iter()
        .enumerate()
        .map(|(id, o)| {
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
                id,
                transparent: scene.materials[o.material].is_transparent(),
                rank: 0,
                normal_at: None,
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
    /// For an orthographic view (a directional light's pass), its far
    /// depth: the stored depth is then q = 2 − d/far, linear in d and so
    /// in screen space, larger nearer, in (1, 2].
    ortho_far: Option<f64>,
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
    #[inline(always)]
    fn attrs_into(&self, o: &Prepared, ctx: &ShadeContext, i: usize, out: &mut [f64]) {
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
    fn light_vertex(&self, o: &Prepared, ctx: &ShadeContext, i: usize, out: &mut [f64]) {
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

fn vertex_stage(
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

/// Planes a setup holds: Phong's 6, or in the shadow mode the normal plus
/// the base colour and one term per shadow-casting light.
const MAX_PLANES: usize = 3 + 3 * (MAX_SHADOWED + 1);

/// Per-polygon interpolation and shading state, made on its first span.
/// One per band, reused: nothing here is cleared per polygon.
struct Setup {
    basis: Basis,
    q: Plane,
    attrs: [Plane; MAX_PLANES],
    flat: [f32; 3],
    face_normal: DVec3,
    back: bool,
    /// Flat shading in the shadow mode: the base and the terms.
    flat_split: [DVec3; MAX_SHADOWED + 1],
    /// Scratch: the fitted vertices' attributes.
    a3: [[f64; MAX_PLANES]; 3],
    /// Scratch: one vertex's attributes.
    gather: [f64; MAX_ATTRS],
}

impl Default for Setup {
    fn default() -> Self {
        Setup {
            basis: Basis::default(),
            q: Plane::default(),
            attrs: [Plane::default(); MAX_PLANES],
            flat: [0.0; 3],
            face_normal: DVec3::ZERO,
            back: false,
            flat_split: [DVec3::ZERO; MAX_SHADOWED + 1],
            a3: [[0.0; MAX_PLANES]; 3],
            gather: [0.0; MAX_ATTRS],
        }
    }
}

/// The pixels of one band a polygon is shaded into.
struct Target<'b, 'a> {
    y0: i32,
    color: &'b mut [[f32; 3]],
    depth: &'b mut [f32],
    normal: &'b mut [[f32; 3]],
    terms: &'b mut Vec<&'a mut [[f32; 3]]>,
}

/// What a raster pass writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Final colours.
    Color,
    /// The shadow mode: base colour, normal and per-light terms.
    Split,
    /// Depth only (a light's hidden-surface pass): no shading, no culling.
    Depth,
    /// A light's transparency pass: fragments in front of the depth map
    /// are appended to the band's list; no shading, no culling.
    DepthFragments,
    /// The camera's transparency pass: fragments in front of the depth
    /// are shaded (as `Color`, or as `Split` in the shadow mode) and
    /// appended to the band's fragment list; the frame is not written.
    Fragments,
}

impl Mode {
    /// Whether the mode appends to fragment lists rather than writing the
    /// frame (which it then only reads the depth of).
    fn appends(self) -> bool {
        matches!(self, Mode::Fragments | Mode::DepthFragments)
    }

    /// Whether both faces are drawn whatever the object says.
    fn all_faces(self) -> bool {
        matches!(self, Mode::Depth | Mode::DepthFragments)
    }
}

/// Which objects a raster pass draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Which {
    /// Every object (a scene without transparency).
    All,
    /// Those with k_t = 0.
    Opaque,
    /// Those with k_t > 0.
    Transparent,
}

impl Which {
    fn takes(self, o: &Prepared) -> bool {
        match self {
            Which::All => true,
            Which::Opaque => !o.transparent,
            Which::Transparent => o.transparent,
        }
    }
}

/// Where the fragment modes append: one list per band.
enum Sinks<'s> {
    None,
    Camera(&'s mut [BandLayers<Fragment>]),
    Light(&'s mut [BandLayers<ShadowFragment>]),
}

impl<'s> Sinks<'s> {
    /// One [`Sink`] per band, in band order.
    fn per_band(self) -> Box<dyn Iterator<Item = Sink<'s>> + 's> {
        match self {
            Sinks::None => Box::new(std::iter::repeat_with(|| Sink::None)),
            Sinks::Camera(b) => Box::new(b.iter_mut().map(Sink::Camera)),
            Sinks::Light(b) => Box::new(b.iter_mut().map(Sink::Light)),
        }
    }
}

/// A band's fragment list, if the pass makes fragments.
enum Sink<'a> {
    None,
    Camera(&'a mut BandLayers<Fragment>),
    Light(&'a mut BandLayers<ShadowFragment>),
}

/// The buffers a raster pass writes, each `width × height` (or empty when
/// the mode does not write it).
pub(crate) struct Targets<'f> {
    pub color: &'f mut [[f32; 3]],
    pub depth: &'f mut [f32],
    pub normal: &'f mut [[f32; 3]],
    pub terms: Vec<&'f mut [[f32; 3]]>,
}

/// One band of rows of the frame, with its thread's span buffer.
struct Band<'a> {
    y0: i32,
    y1: i32,
    color: &'a mut [[f32; 3]],
    depth: &'a mut [f32],
    normal: &'a mut [[f32; 3]],
    terms: Vec<&'a mut [[f32; 3]]>,
    sink: Sink<'a>,
    spans: &'a mut [(i32, i32, i32); SPAN_BUFFER],
    setup: &'a mut Setup,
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
    mode: Mode,
}

fn chunks_of(objects: &[Prepared], which: Which) -> Vec<Chunk> {
    let mut chunks = Vec::new();
    for (object, o) in objects.iter().enumerate() {
        if !which.takes(o) {
            continue;
        }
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

/// Rasterizes the objects `which` selects into `targets` (or, in the
/// fragment modes, into `sinks`, reading the targets' depth): bins in
/// parallel, then fills the bands. Returns the number of fragments that
/// passed the depth test.
#[allow(clippy::too_many_arguments)]
fn raster_stage(
    objects: &[Prepared],
    verts: &[Verts],
    ctx: &ShadeContext,
    geo: &Geometry,
    threads: usize,
    (w, h): (u32, u32),
    mode: Mode,
    which: Which,
    targets: Targets<'_>,
    sinks: Sinks<'_>,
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
        mode,
    };
    // Pass 1: cull, clip and bin every chunk of triangles.
    let chunks = chunks_of(objects, which);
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
    let Targets {
        color,
        depth,
        normal,
        terms,
    } = targets;
    let mut color = color.chunks_mut(band_px);
    let mut normal = normal.chunks_mut(band_px);
    let mut terms: Vec<_> = terms.into_iter().map(|t| t.chunks_mut(band_px)).collect();
    let mut sinks = sinks.per_band();
    let bands = depth
        .chunks_mut(band_px)
        .zip(span_buffers.iter_mut())
        .zip(setups.iter_mut());
    for (b, ((d, spans), setup)) in bands.enumerate() {
        let y0 = b as i32 * BAND_ROWS;
        let band = Band {
            y0,
            y1: (y0 + BAND_ROWS).min(h as i32),
            color: color.next().unwrap_or_default(),
            depth: d,
            normal: normal.next().unwrap_or_default(),
            terms: terms
                .iter_mut()
                .map(|t| t.next().unwrap_or_default())
                .collect(),
            sink: sinks.next().unwrap_or(Sink::None),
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
            // The fragment modes read the depth of an earlier pass.
            if !stage.mode.appends() {
                clear_rows(band.color, w as usize, background);
                band.depth.fill(0.0);
                clear_rows(band.normal, w as usize, [0.0; 3]);
                for t in &mut band.terms {
                    clear_rows(t, w as usize, [0.0; 3]);
                }
            }
            for (chunk, cb) in chunks.iter().zip(bins) {
                fragments += if stage.mode.appends() {
                    stage.fill_band_from::<true>(*chunk, cb, *b, band)
                } else {
                    stage.fill_band_from::<false>(*chunk, cb, *b, band)
                };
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

/// Sets every pixel of a band of rows `width` wide to `value`: the first
/// row element by element, the others copied from it (a block copy, several
/// times faster than storing 12-byte pixels one by one).
fn clear_rows(buf: &mut [[f32; 3]], width: usize, value: [f32; 3]) {
    if width == 0 || buf.is_empty() {
        return;
    }
    let (first, rest) = buf.split_at_mut(width.min(buf.len()));
    first.fill(value);
    for row in rest.chunks_mut(width) {
        row.copy_from_slice(&first[..row.len()]);
    }
}

impl Stage<'_> {
    /// The shadow mode's span: depth test, then the base colour (unclamped),
    /// the unit normal facing the viewer and each shadow-casting light's
    /// term, for the masks to be applied later.
    #[allow(clippy::too_many_arguments)]
    fn span_split(
        &self,
        t: &mut Target<'_, '_>,
        o: &Prepared,
        s: &Setup,
        row: i32,
        x0: i32,
        x1: i32,
    ) -> u64 {
        let width = self.width;
        let ctx = self.ctx;
        let ns = ctx.shadowed;
        let base_idx = ((row - t.y0) * width) as usize;
        let mut q = s.basis.at(&s.q, x0, row);
        let np = match ctx.shading {
            Shading::Flat => 0,
            Shading::Gouraud => 3 + ctx.block(),
            Shading::Phong => 6,
        };
        let mut start = [0.0; MAX_PLANES];
        for (st, plane) in start.iter_mut().zip(&s.attrs).take(np) {
            *st = s.basis.at(plane, x0, row);
        }
        let perspective = self.geo.perspective;
        let mut terms = [DVec3::ZERO; MAX_SHADOWED];
        let mut fragments = 0;
        for (i, x) in (x0..x1).enumerate() {
            let idx = base_idx + x as usize;
            let qf = q as f32;
            if qf > t.depth[idx] {
                t.depth[idx] = qf;
                fragments += 1;
                let fi = i as f64;
                let inv = if perspective { 1.0 / q } else { 1.0 };
                let at = |k: usize| (start[k] + s.attrs[k].gx * fi) * inv;
                let v3 = |k: usize| DVec3::new(at(k), at(k + 1), at(k + 2));
                let (base, nrm) = match ctx.shading {
                    Shading::Flat => {
                        terms[..ns].copy_from_slice(&s.flat_split[1..=ns]);
                        (s.flat_split[0], s.face_normal)
                    }
                    Shading::Gouraud => {
                        for (k, term) in terms[..ns].iter_mut().enumerate() {
                            *term = v3(6 + 3 * k);
                        }
                        let n = v3(0).try_normalize().unwrap_or(s.face_normal);
                        (v3(3), if s.back { -n } else { n })
                    }
                    Shading::Phong => {
                        let p = v3(0);
                        let n = if s.back { -v3(3) } else { v3(3) };
                        let n = n.try_normalize().unwrap_or(s.face_normal);
                        let view = (ctx.eye - p).try_normalize().unwrap_or(n);
                        (
                            ctx.split_illuminate(&o.coeffs, p, n, view, &mut terms[..ns]),
                            n,
                        )
                    }
                };
                t.color[idx] = base.as_vec3().to_array();
                t.normal[idx] = nrm.as_vec3().to_array();
                for (buf, term) in t.terms.iter_mut().zip(&terms[..ns]) {
                    buf[idx] = term.as_vec3().to_array();
                }
            }
            q += s.q.gx;
        }
        fragments
    }

    /// The camera's transparency span: every pixel in front of the opaque
    /// depth is shaded (its colour, or in the shadow mode its base and
    /// per-light terms) and appended to the band's fragment list with its
    /// unit normal facing the viewer; the frame is not written.
    #[allow(clippy::too_many_arguments)]
    fn span_fragments(
        &self,
        y0: i32,
        depth: &[f32],
        list: &mut BandLayers<Fragment>,
        o: &Prepared,
        s: &Setup,
        row: i32,
        x0: i32,
        x1: i32,
    ) -> u64 {
        let width = self.width;
        let ctx = self.ctx;
        let ns = ctx.shadowed;
        let split = ns > 0;
        let base_idx = ((row - y0) * width) as usize;
        let first_pixel = (y0 as usize) * (width as usize);
        let mut q = s.basis.at(&s.q, x0, row);
        let np = match ctx.shading {
            Shading::Flat => 0,
            Shading::Gouraud if split => 3 + ctx.block(),
            Shading::Gouraud | Shading::Phong => 6,
        };
        let mut start = [0.0; MAX_PLANES];
        for (st, plane) in start.iter_mut().zip(&s.attrs).take(np) {
            *st = s.basis.at(plane, x0, row);
        }
        let perspective = self.geo.perspective;
        let mut terms = [DVec3::ZERO; MAX_SHADOWED];
        let mut terms32 = [[0.0f32; 3]; MAX_SHADOWED];
        // An interpolated normal, facing the viewer, unit (the face normal
        // where it vanishes).
        let facing = |n: DVec3| {
            let n = if s.back { -n } else { n };
            n.try_normalize().unwrap_or(s.face_normal)
        };
        let mut fragments = 0;
        for (i, x) in (x0..x1).enumerate() {
            let idx = base_idx + x as usize;
            let qf = q as f32;
            if qf > depth[idx] {
                fragments += 1;
                let fi = i as f64;
                let inv = if perspective { 1.0 / q } else { 1.0 };
                let at = |k: usize| (start[k] + s.attrs[k].gx * fi) * inv;
                let v3 = |k: usize| DVec3::new(at(k), at(k + 1), at(k + 2));
                let (color, nrm) = match (ctx.shading, split) {
                    (Shading::Flat, false) => (s.flat, s.face_normal),
                    (Shading::Flat, true) => {
                        terms[..ns].copy_from_slice(&s.flat_split[1..=ns]);
                        (s.flat_split[0].as_vec3().to_array(), s.face_normal)
                    }
                    (Shading::Gouraud, false) => (clamp_rgb(v3(0)), facing(v3(3))),
                    (Shading::Gouraud, true) => {
                        for (k, term) in terms[..ns].iter_mut().enumerate() {
                            *term = v3(6 + 3 * k);
                        }
                        (v3(3).as_vec3().to_array(), facing(v3(0)))
                    }
                    (Shading::Phong, false) => {
                        let n = facing(v3(3));
                        (ctx.phong_color(&o.coeffs, v3(0), n, s.face_normal), n)
                    }
                    (Shading::Phong, true) => {
                        let (p, n) = (v3(0), facing(v3(3)));
                        let view = (ctx.eye - p).try_normalize().unwrap_or(n);
                        let base = ctx.split_illuminate(&o.coeffs, p, n, view, &mut terms[..ns]);
                        (base.as_vec3().to_array(), n)
                    }
                };
                for (out, term) in terms32[..ns].iter_mut().zip(&terms[..ns]) {
                    *out = term.as_vec3().to_array();
                }
                let f = Fragment::new(
                    first_pixel + idx,
                    qf,
                    o.id,
                    s.back,
                    o.rank,
                    color,
                    nrm.as_vec3().to_array(),
                );
                list.push(f, &terms32[..ns]);
            }
            q += s.q.gx;
        }
        fragments
    }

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
        let (code, screen) = (&v.code[..], &v.screen[..]);
        let tris = &o.mesh.triangles[chunk.start..chunk.end];
        for (ti, &tri) in (chunk.start..).zip(tris) {
            let [a, b, c] = tri.map(|i| i as usize);
            let (ca, cb, cc) = (code[a], code[b], code[c]);
            if ca | cb | cc == 0 {
                let pts = [screen[a].p, screen[b].p, screen[c].p];
                let Some(back) = facing(o, signed_area2(&pts), self.mode) else {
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
        let Some(back) = facing(o, signed_area2(&poly.pts[..n]), self.mode) else {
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

    /// Pass 2: fills one chunk's polygons binned into band `b` (`FRAGMENTS`:
    /// in a fragment mode, appending to the band's list).
    fn fill_band_from<const FRAGMENTS: bool>(
        &self,
        chunk: Chunk,
        bins: &Bins,
        b: usize,
        band: &mut Band<'_>,
    ) -> u64 {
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
                let (pts, src) = (&poly.pts[..poly.n], Source::Poly(poly));
                fragments += if FRAGMENTS {
                    self.fill_fragments(band, o, v, *tri, back, pts, src)
                } else {
                    self.fill(band, o, v, *tri, back, pts, src)
                };
            } else {
                let tri = o.mesh.triangles[index];
                let idx = tri.map(|i| i as usize);
                let s = idx.map(|i| v.screen[i]);
                let pts = [s[0].p, s[1].p, s[2].p];
                let src = Source::Tri { idx, s };
                fragments += if FRAGMENTS {
                    self.fill_fragments(band, o, v, tri, back, &pts, src)
                } else {
                    self.fill(band, o, v, tri, back, &pts, src)
                };
            }
        }
        fragments
    }

    /// Scan-converts a polygon into one band: coverage first, into a small
    /// span buffer (inlined into the loop over the band's polygons: most
    /// polygons of a fine mesh cover nothing); the interpolation setup and
    /// shading run only if a pixel is covered.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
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
        self.shade_spans(band, n, o, v, tri, back, src)
    }

    /// The second half of [`Stage::fill`]: the setup and the `n` buffered
    /// spans.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn shade_spans(
        &self,
        band: &mut Band<'_>,
        n: usize,
        o: &Prepared,
        v: &Verts,
        tri: [u32; 3],
        back: bool,
        src: Source<'_>,
    ) -> u64 {
        let Band {
            y0,
            color,
            depth,
            normal,
            terms,
            spans,
            setup,
            ..
        } = band;
        if !make_setup(&src, o, v, tri, back, self.geo, self.ctx, self.mode, setup) {
            return 0;
        }
        let mut target = Target {
            y0: *y0,
            color,
            depth,
            normal,
            terms,
        };
        let mut fragments = 0;
        for &(row, x0, x1) in &spans[..n] {
            fragments += match (self.mode, self.ctx.shading) {
                (Mode::Color, Shading::Flat) => {
                    self.span::<FLAT>(&mut target, o, setup, row, x0, x1)
                }
                (Mode::Color, Shading::Gouraud) => {
                    self.span::<GOURAUD>(&mut target, o, setup, row, x0, x1)
                }
                (Mode::Color, Shading::Phong) => {
                    self.span::<PHONG>(&mut target, o, setup, row, x0, x1)
                }
                (Mode::Split, _) => self.span_split(&mut target, o, setup, row, x0, x1),
                (Mode::Depth, _) => span_depth(&mut target, setup, self.width, row, x0, x1),
                (Mode::Fragments | Mode::DepthFragments, _) => 0,
            };
        }
        fragments
    }

    /// [`Stage::fill`] for the fragment modes: the same coverage and setup,
    /// the fragments appended to the band's list instead of written.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn fill_fragments(
        &self,
        band: &mut Band<'_>,
        o: &Prepared,
        v: &Verts,
        tri: [u32; 3],
        back: bool,
        pts: &[Point],
        src: Source<'_>,
    ) -> u64 {
        // A closure of its own that also counts the covered pixels, so
        // that it is not folded into the opaque fill's (which then stays
        // inlined where it was).
        let spans = &mut *band.spans;
        let (mut n, mut covered) = (0, 0);
        fill_polygon(pts, (band.y0, band.y1), self.width, |row, x0, x1| {
            if n < SPAN_BUFFER {
                spans[n] = (row, x0, x1);
                n += 1;
                covered += x1 - x0;
            }
        });
        if covered == 0 {
            return 0;
        }
        let Band {
            y0,
            depth,
            sink,
            spans,
            setup,
            ..
        } = band;
        if !make_setup(&src, o, v, tri, back, self.geo, self.ctx, self.mode, setup) {
            return 0;
        }
        let mut fragments = 0;
        for &(row, x0, x1) in &spans[..n] {
            fragments += match sink {
                Sink::Camera(list) => self.span_fragments(*y0, depth, list, o, setup, row, x0, x1),
                Sink::Light(list) => {
                    span_depth_fragments(*y0, depth, list, o, setup, self.width, row, x0, x1)
                }
                Sink::None => 0,
            };
        }
        fragments
    }

    /// Depth-tests and shades the pixels `x0..x1` of scan line `row`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn span<const SHADING: u8>(
        &self,
        band: &mut Target<'_, '_>,
        o: &Prepared,
        s: &Setup,
        row: i32,
        x0: i32,
        x1: i32,
    ) -> u64 {
        let width = self.width;
        let base = ((row - band.y0) * width) as usize;
        let mut q = s.basis.at(&s.q, x0, row);
        let shading = shading_of(SHADING);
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

/// [`Shading`] as a const generic parameter of [`Stage::span`], so that
/// each method's span loop is compiled on its own.
const FLAT: u8 = 0;
const GOURAUD: u8 = 1;
const PHONG: u8 = 2;

#[inline(always)]
fn shading_of(k: u8) -> Shading {
    match k {
        FLAT => Shading::Flat,
        GOURAUD => Shading::Gouraud,
        _ => Shading::Phong,
    }
}

/// Depth only: the light passes.
fn span_depth(t: &mut Target<'_, '_>, s: &Setup, width: i32, row: i32, x0: i32, x1: i32) -> u64 {
    let base = ((row - t.y0) * width) as usize;
    let mut q = s.basis.at(&s.q, x0, row);
    let mut fragments = 0;
    for d in &mut t.depth[base + x0 as usize..base + x1 as usize] {
        let qf = q as f32;
        if qf > *d {
            *d = qf;
            fragments += 1;
        }
        q += s.q.gx;
    }
    fragments
}

/// A light's transparency span: texels in front of the depth map are
/// appended to the band's list.
#[allow(clippy::too_many_arguments)]
fn span_depth_fragments(
    y0: i32,
    depth: &[f32],
    list: &mut BandLayers<ShadowFragment>,
    o: &Prepared,
    s: &Setup,
    width: i32,
    row: i32,
    x0: i32,
    x1: i32,
) -> u64 {
    let base = ((row - y0) * width) as usize;
    let first = (y0 as usize) * (width as usize) + base;
    let mut q = s.basis.at(&s.q, x0, row);
    let mut fragments = 0;
    for x in x0 as usize..x1 as usize {
        let qf = q as f32;
        if qf > depth[base + x] {
            let f = ShadowFragment {
                texel: (first + x) as u32,
                q: qf,
                rank: o.rank,
                object: o.id as u32,
            };
            list.push(f, &[]);
            fragments += 1;
        }
        q += s.q.gx;
    }
    fragments
}

/// Spans buffered per polygon and band before shading: one per scan line
/// of a band for the convex polygons the pipeline makes, and room for the
/// even-odd rule's worst case.
const SPAN_BUFFER: usize = BAND_ROWS as usize * MAX_VERTICES / 2;

/// Whether a polygon of snapped signed area `area2` is drawn, and if so
/// whether as a back face: `None` for degenerate polygons and culled back
/// faces.
#[inline]
fn facing(o: &Prepared, area2: i128, mode: Mode) -> Option<bool> {
    if area2 == 0 {
        return None;
    }
    let back = is_front(area2) == o.mirrored;
    // A light's pass keeps both faces: a one-sided surface still casts a
    // shadow from behind.
    if back && !o.two_sided && !mode.all_faces() {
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

/// The attribute indices a setup interpolates, as (first, count) runs.
fn setup_runs(ctx: &ShadeContext, mode: Mode, o: &Prepared, back: bool) -> [(usize, usize); 2] {
    let flip = back && o.two_sided;
    match (mode, ctx.shading) {
        (Mode::Depth | Mode::DepthFragments, _) | (_, Shading::Flat) => [(0, 0), (0, 0)],
        (_, Shading::Phong) => [(0, 6), (0, 0)],
        (Mode::Color, Shading::Gouraud) => [(if flip { 3 } else { 0 }, 3), (0, 0)],
        // The colour, then the normal after all colours.
        (Mode::Fragments, Shading::Gouraud) if ctx.shadowed == 0 => {
            [(if flip { 3 } else { 0 }, 3), (o.normal_at.unwrap_or(0), 3)]
        }
        (Mode::Split | Mode::Fragments, Shading::Gouraud) => {
            let b = ctx.block();
            [(0, 3), (if flip { 3 + b } else { 3 }, b)]
        }
    }
}

/// Interpolation planes and per-polygon shading for a polygon, made in
/// place. `false` for a polygon with no area. Inlined into each fill, as
/// when it had one caller.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn make_setup(
    src: &Source<'_>,
    o: &Prepared,
    v: &Verts,
    tri: [u32; 3],
    back: bool,
    geo: &Geometry,
    ctx: &ShadeContext,
    mode: Mode,
    out: &mut Setup,
) -> bool {
    let runs = setup_runs(ctx, mode, o, back);
    let count = runs[0].1 + runs[1].1;
    // The three vertices the planes are fitted through: 1/w and the
    // attributes in use.
    let mut q3 = [0.0; 3];
    let basis = match src {
        Source::Tri { idx, s } => {
            let Some(basis) = Basis::new(&[s[0].p, s[1].p, s[2].p]) else {
                return false;
            };
            let na = v.n_attrs;
            // The common case (Gouraud colour of a one-sided object, Phong):
            // every attribute in order, written straight into place.
            let whole = runs[0] == (0, na) && runs[1].1 == 0 && na <= MAX_PLANES;
            for k in 0..3 {
                q3[k] = s[k].q;
                if whole {
                    v.attrs_into(o, ctx, idx[k], &mut out.a3[k][..na]);
                } else if count > 0 {
                    v.attrs_into(o, ctx, idx[k], &mut out.gather[..v.n_attrs]);
                    let mut at = 0;
                    for &(first, len) in &runs {
                        out.a3[k][at..at + len].copy_from_slice(&out.gather[first..first + len]);
                        at += len;
                    }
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
                let mut at = 0;
                for &(first, len) in &runs {
                    out.a3[k][at..at + len].copy_from_slice(&p.attrs[i][first..first + len]);
                    at += len;
                }
            }
            basis
        }
    };
    out.q = basis.plane(q3[0], q3[1], q3[2]);
    let w = if geo.perspective { q3 } else { [1.0; 3] };
    let a3 = &out.a3;
    let fit = |k: usize| basis.plane(a3[0][k] * w[0], a3[1][k] * w[1], a3[2][k] * w[2]);
    if count == 3 {
        // A colour (the common case), unrolled.
        out.attrs[..3].copy_from_slice(&[fit(0), fit(1), fit(2)]);
    } else {
        for (k, plane) in out.attrs.iter_mut().enumerate().take(count) {
            *plane = fit(k);
        }
    }
    out.basis = basis;
    out.back = back;
    if mode.all_faces() || (mode == Mode::Color && ctx.shading == Shading::Gouraud) {
        return true;
    }
    let p = tri.map(|i| Verts::world(o, i as usize));
    let mut fnrm = face_normal(p);
    if o.mirrored != back {
        fnrm = -fnrm;
    }
    out.face_normal = fnrm;
    if ctx.shading == Shading::Flat {
        if mode == Mode::Split || (mode == Mode::Fragments && ctx.shadowed > 0) {
            let centroid = (p[0] + p[1] + p[2]) / 3.0;
            let view = (ctx.eye - centroid).try_normalize().unwrap_or(fnrm);
            let (head, tail) = out.flat_split.split_at_mut(1);
            head[0] =
                ctx.split_illuminate(&o.coeffs, centroid, fnrm, view, &mut tail[..ctx.shadowed]);
        } else {
            out.flat = ctx.flat_color(&o.coeffs, fnrm, p);
        }
    }
    true
}
