//! The pipeline: plans and runs the passes a scene needs.
//!
//! ```text
//! Scene ─ validate ─ prepare (tessellate, matrices, coefficients, lights)
//!   │                                                      [prepare]
//!   ├─ vertex stage (per object, vertices split over threads):
//!   │    clip = P·V·M·p and its outcode; inside vertices are divided and
//!   │    snapped once; attributes (Gouraud colours, Phong position and
//!   │    normal) are computed on first use and cached         [vertex]
//!   │
//!   └─ raster stage
//!        pass 1 (fixed chunks of triangles split over threads): trivial
//!          rejection, clipping in homogeneous space, back-face culling by
//!          the snapped area, sorting into bands of BAND_ROWS rows [bin]
//!        pass 2 (each thread a contiguous run of bands of about equal
//!          work, as the bins estimate it): each band's polygons in
//!          scene order: scanline coverage, then for covered ones the
//!          interpolation setup and the spans: depth test (1/w, nearer
//!          wins, ties keep the first) and shading          [fill, span]
//!
//!  (only for a scene with shadow-casting lights:) the shading is split
//!   into a base and per-light terms; each light's depth passes run
//!   through the same raster stage, the masks are looked up per pixel and
//!   the terms resolved                                 [shadow_pass]
//!  (only for a scene with transparent materials, module `transparency`:)
//!   opaque objects in the raster stage as above; then the transparent
//!   ones through the same stage in mode `Fragments`, which appends the
//!   fragments in front of the opaque depth to per-band lists instead of
//!   writing colour; the lists are sorted, and composited per pixel after
//!   the shadow masks
//!  (only when asked for:) the shading layers      [shading_layers]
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

use crate::clock::Instant;

use glam::{DMat4, DVec3};

use crate::camera::{projection_matrix, view_matrix, Rays};
use crate::clip::ClipVolume;
use crate::error::{Error, Location, Result};
use crate::light::ShadingLight;
use crate::scene::{Interpolation, Scene, Shading};
use crate::shade::{clamp_rgb, ShadeContext, MAX_SHADOWED};
use crate::shadow_map::{self, LightPlan};
use crate::transparency::{
    self, Composite, Fragment, FragmentLists, ListBuffers, Optics, Source, Walk,
};

mod bin;
mod casters;
mod cull;
mod fill;
mod footprint;
mod frame;
mod inspect;
mod plan;
mod prepare;
mod shading_layers;
mod shadow_pass;
mod span;
mod supersample;
mod vertex;

use casters::Casting;
use fill::{raster_stage, Mode, Pass, RasterBuffers, Sinks, Targets, Which};
pub use frame::{DepthMap, Frame, LightLayer, LightMask, ShadingLayers, Stats};
pub use inspect::ClippedPolygon;
pub use plan::{Plan, PlanEntry, PlanPass};
use prepare::{prepare, Prepared};
use shadow_pass::{resolve_fragments, world_bounds, ShadowScratch};
use vertex::{vertex_stage, Geometry, Verts};

/// Rows per band of the raster stage's fixed partition.
pub const BAND_ROWS: i32 = 32;

// A light's map is tiled band by band by the raster stage's workers.
const _: () = assert!(BAND_ROWS as usize == crate::shadow_map::TILE_ROWS);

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

/// The plan a render of `scene` runs: every pass and term, whether it
/// runs and why ([`Renderer::plan`] of a renderer prepared for it).
///
/// ```
/// use scanline::PlanPass;
/// let plan = scanline::plan(&scanline::Scene::default_scene()).unwrap();
/// assert!(plan.runs(PlanPass::CameraRaster, None));
/// assert!(!plan.runs(PlanPass::Transparency, None)); // no k_t > 0
/// ```
pub fn plan(scene: &Scene) -> Result<Plan> {
    Ok(Renderer::new(scene)?.plan().clone())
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
    /// Samples per pixel side (`[render] supersample`); `width` and
    /// `height` are the sample image's, n times the frame's.
    supersample: u32,
    /// The sample frame of a supersampled render, kept between frames.
    samples: std::sync::Mutex<Option<Frame>>,
    /// Per entry of `shadows`, what the light has to cast (module
    /// `casters`): its depth passes run only for `Casting::Casters`.
    casting: Vec<Casting>,
    /// Per entry of `shadows`, the (caster, receiver) pairs of objects
    /// where one may shadow the other (module `casters`; `None`: any
    /// pair), for the footprints of module `footprint`.
    pairs: Vec<Option<Vec<casters::Pair>>>,
    /// Per entry of `shadows`, which pixels it surely lights from every
    /// emitter (a light of several emitters with a given map size).
    sure_lit: Vec<Option<footprint::SureLit>>,
    /// Every object's world bounding box (`None` without vertices),
    /// when some light casts shadows.
    boxes: Vec<Option<shadow_map::Bounds>>,
    /// What a render runs and leaves out, from the fields above.
    plan: Plan,
}

/// What the shadow pass knows of its casters before any frame: every
/// object's world box, and per shadow-casting light what it has to cast,
/// which object may shadow which, and which pixels it surely lights
/// (modules `casters` and `footprint`).
struct CasterFacts {
    boxes: Vec<Option<shadow_map::Bounds>>,
    casting: Vec<Casting>,
    pairs: Vec<Option<Vec<casters::Pair>>>,
    sure_lit: Vec<Option<footprint::SureLit>>,
}

impl CasterFacts {
    fn new(objects: &[Prepared], shadows: &[LightPlan], eye: DVec3) -> CasterFacts {
        let boxes = if shadows.is_empty() {
            Vec::new()
        } else {
            casters::world_boxes(objects)
        };
        let planes = if shadows.is_empty() {
            Vec::new()
        } else {
            casters::object_planes(objects, &boxes)
        };
        let shapes = (&boxes[..], &planes[..]);
        let casting = shadows
            .iter()
            .map(|p| casters::casting(objects, shapes, p, eye))
            .collect();
        let pairs: Vec<_> = shadows
            .iter()
            .map(|p| casters::cast_pairs(objects, shapes, p, eye))
            .collect();
        let sure_lit = shadows
            .iter()
            .zip(&pairs)
            .map(|(plan, pairs)| {
                let pairs = pairs.as_ref().filter(|_| !plan.sized_to_receivers)?;
                footprint::SureLit::new(&plan.emitters, pairs, &boxes)
            })
            .collect();
        CasterFacts {
            boxes,
            casting,
            pairs,
            sure_lit,
        }
    }
}

/// Buffers kept between frames.
#[derive(Default)]
struct Scratch {
    verts: Vec<Verts>,
    raster: RasterBuffers,
    /// The shadow mode's per-pixel normals and per-light terms.
    normal: Vec<[f32; 3]>,
    terms: Vec<Vec<[f32; 3]>>,
    /// The shadow pass's buffers.
    shadow: ShadowScratch,
    /// The transparency pass's buffers.
    glass: GlassScratch,
}

/// The transparency pass's buffers kept between frames: the camera's
/// fragment lists, the composite's keys and sources and its walk.
#[derive(Default)]
struct GlassScratch {
    lists: ListBuffers<Fragment>,
    keys: Vec<(f32, u32)>,
    sources: Vec<Source>,
    walk: Walk,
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
        // Every pass runs on the sample image: n times the frame each way.
        let n = scene.render.supersample.max(1);
        let (w, h) = (scene.image.width * n, scene.image.height * n);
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
        let ctx = ShadeContext::new(
            lights,
            scene.camera.eye,
            scene.render.shading,
            shadow_slot,
            casting.len(),
        );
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
                    shadow_map::plan(&scene.lights[i], i, &scene.camera, (w, h), bounds).unwrap_or(
                        LightPlan {
                            light: i,
                            pcf: 0,
                            bias: [0.0; 2],
                            emitters: Vec::new(),
                            sized_to_receivers: false,
                        },
                    )
                })
                .collect()
        };
        let vp = projection_matrix(&scene.camera, w, h) * view_matrix(&scene.camera);
        cull::mark(
            &mut objects,
            &vp,
            (w, h),
            (scene.camera.near, scene.camera.far),
        );
        let CasterFacts {
            boxes,
            casting,
            pairs,
            sure_lit,
        } = CasterFacts::new(&objects, &shadows, scene.camera.eye);
        let geo = Geometry {
            vol: ClipVolume::new(scene.camera.near, scene.camera.far, w, h),
            half_w: f64::from(w) * 0.5,
            half_h: f64::from(h) * 0.5,
            perspective: scene.render.interpolation == Interpolation::Perspective,
            ortho_far: None,
        };
        let mut renderer = Renderer {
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
            supersample: n,
            samples: std::sync::Mutex::new(None),
            casting,
            pairs,
            sure_lit,
            boxes,
            plan: Plan::default(),
        };
        renderer.plan = plan::build(scene, &renderer);
        Ok(renderer)
    }

    /// What a render runs and leaves out, and why: the renderer's own
    /// decisions as plain data (`scanline plan` prints them).
    #[must_use]
    pub fn plan(&self) -> &Plan {
        &self.plan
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
        let mut frame = Frame::empty(self.display.clone());
        self.render_into(&mut frame);
        frame
    }

    /// Renders one frame into `frame`, reusing its buffers (and the
    /// renderer's own per-vertex buffers) from earlier frames.
    pub fn render_into(&self, frame: &mut Frame) {
        if self.supersample == 1 {
            self.render_samples(frame);
            return;
        }
        let kept = self.samples.lock().ok().and_then(|mut g| g.take());
        let mut samples = kept.unwrap_or_else(|| Frame::empty(self.display.clone()));
        self.render_samples(&mut samples);
        let t = Instant::now();
        supersample::resolve(&mut samples, self.supersample, frame, self.threads);
        frame.stats.supersample_ms = t.elapsed().as_secs_f64() * 1e3;
        if let Ok(mut g) = self.samples.lock() {
            *g = Some(samples);
        }
    }

    /// Renders every sample of the frame into `frame` (the sample image,
    /// n·W × n·H).
    fn render_samples(&self, frame: &mut Frame) {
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
            if o.culled {
                continue; // wholly outside the view: no camera pass reads it
            }
            let extra = if o.normal_at.is_some() { 3 } else { 0 };
            let na = self.ctx.vertex_attr_count(o.two_sided) + extra;
            vertex_stage(o, na, &self.vp, &self.geo, threads, v);
            if self.ctx.batches_gouraud() && o.normal_at.is_none() {
                v.batch_lighting();
            }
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
            &Pass {
                objects: &self.objects,
                verts: &scratch.verts,
                ctx: &self.ctx,
                geo: &self.geo,
                threads,
                size: (w, h),
                mode,
                which,
                background: self.background,
                tile_depth: false,
                limits: None,
            },
            targets,
            Sinks::None,
            &mut scratch.raster,
        );
        let t3 = Instant::now();
        let mut lists = self.transparent.then(|| {
            let buffers = &mut scratch.glass.lists;
            self.fragment_pass(
                &mut frame.depth,
                &scratch.verts,
                &mut scratch.raster,
                buffers,
            )
        });
        let t4 = Instant::now();
        // The previous frame's mask buffers are reused by the shadow pass.
        scratch.shadow.spare_masks.clear();
        scratch.shadow.spare_tints.clear();
        for m in frame.masks.drain(..) {
            scratch.shadow.spare_masks.push(m.mask);
            scratch.shadow.spare_tints.push(m.tint);
        }
        let mut light_ms = Vec::new();
        let mut light_sides = Vec::new();
        if split {
            self.shadow_pass(
                frame,
                &scratch.normal,
                lists.as_ref(),
                &mut scratch.shadow,
                (&mut light_ms, &mut light_sides),
            );
            self.resolve(frame, &scratch.terms);
            if let Some(lists) = &mut lists {
                resolve_fragments(lists, &scratch.shadow.fragment_masks);
            }
        }
        let t5 = Instant::now();
        let (transparent_fragments, composite_ms) =
            self.composite_and_layers(frame, lists, &mut scratch.glass);
        if let Ok(mut g) = self.scratch.lock() {
            *g = scratch;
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
            shadow_ms: if split { ms(t4, t5) } else { 0.0 },
            shadow_light_ms: light_ms,
            shadow_map_sides: light_sides,
            supersample_ms: 0.0,
            transparent_fragments,
            transparency_ms: if self.transparent {
                ms(t3, t4) + composite_ms
            } else {
                0.0
            },
        };
    }

    /// The glass's composite over `frame.color` (where `lists` has
    /// fragments), then the shading layers if they are on (through the
    /// same composite); the lists and the composite's buffers go back to
    /// `buffers` for the next frame. Returns the number of transparent
    /// fragments and the composite's time in ms.
    fn composite_and_layers(
        &self,
        frame: &mut Frame,
        lists: Option<FragmentLists<Fragment>>,
        buffers: &mut GlassScratch,
    ) -> (u64, f64) {
        let t0 = Instant::now();
        let composite = lists.as_ref().map(|lists| Composite {
            lists,
            optics: &self.optics,
            rays: &self.rays,
            far: self.far,
            medium_ior: self.medium_ior,
            width: self.width as usize,
            height: self.height as usize,
            keys: Composite::keys_of(lists, std::mem::take(&mut buffers.keys)),
        });
        // The composite's sources are kept for the shading layers, which
        // go through the same composite.
        let glass = composite.as_ref().filter(|c| !c.lists.is_empty()).map(|c| {
            let kept = std::mem::take(&mut buffers.sources);
            let sources = c.sources(&frame.depth, self.threads, kept, &mut buffers.walk);
            #[cfg(test)]
            c.check_lazy_sources(&sources, &frame.depth, &frame.color);
            c.apply(&sources, &mut frame.color, |f| f.color, &mut buffers.walk);
            (c, sources)
        });
        let composite_ms = t0.elapsed().as_secs_f64() * 1e3;
        frame.layers = self.layers.then(|| {
            let glass = glass.as_ref().map(|(c, s)| (*c, s.as_slice()));
            self.layer_pass(frame, glass)
        });
        let fragments = lists.as_ref().map_or(0, |l| l.len() as u64);
        if let Some((_, sources)) = glass {
            buffers.sources = sources;
        }
        if let Some(c) = composite {
            buffers.keys = c.keys;
        }
        if let Some(lists) = lists {
            buffers.lists.recycle(lists);
        }
        (fragments, composite_ms)
    }

    /// The transparent objects through the raster stage in mode
    /// `Fragments`: their fragments in front of the opaque `depth`, in
    /// per-pixel lists (module `transparency`).
    fn fragment_pass(
        &self,
        depth: &mut [f32],
        verts: &[Verts],
        raster: &mut RasterBuffers,
        buffers: &mut ListBuffers<Fragment>,
    ) -> FragmentLists<Fragment> {
        let (w, h) = (self.width, self.height);
        let band_px = BAND_ROWS as usize * w as usize;
        let nbands = (h as usize).div_ceil(BAND_ROWS as usize);
        let bands = buffers.bands(nbands, band_px, self.ctx.shadowed);
        raster_stage(
            &Pass {
                objects: &self.objects,
                verts,
                ctx: &self.ctx,
                geo: &self.geo,
                threads: self.threads,
                size: (w, h),
                mode: Mode::Fragments,
                which: Which::Transparent,
                background: self.background,
                tile_depth: false,
                limits: None,
            },
            Targets {
                color: &mut [],
                depth,
                normal: &mut [],
                terms: Vec::new(),
            },
            Sinks::Camera(bands),
            raster,
        );
        buffers.finish((w as usize, h as usize), self.threads)
    }
}

fn resolve_threads(n: usize) -> usize {
    if n > 0 {
        n
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glass_example_scenes_compute_every_source_their_composite_reads() {
        // The composite computes the sources of the fragments it reads
        // alone (each pixel's nearest and what those see, in rounds);
        // `check_lazy_sources`, run on every frame with glass in the
        // crate's tests, compares that with every fragment's source.
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
        for name in ["glass-sphere.toml", "glass-panes.toml"] {
            let mut scene = Scene::from_file(dir.join(name)).expect("an example scene");
            (scene.image.width, scene.image.height) = (240, 135);
            for threads in [1, 2] {
                scene.render.threads = threads;
                let frame = Renderer::new(&scene).expect("valid").render();
                assert!(frame.stats.transparent_fragments > 1000, "{name}");
            }
        }
    }
}
