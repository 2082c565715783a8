//! The exact reference renderer: an f64 ray caster that is the limit of
//! the rasterizer's approximations, to measure them against.
//!
//! ```text
//!  Scene ─ validate ─ expose (the display's exposure, as the rasterizer)
//!    │
//!    ├─ world   every object as its exact surface: analytic primitives in
//!    │          closed form (the torus by robust quartic roots), meshes
//!    │          triangle by triangle with interpolated normals     [world,
//!    │                                                    torus, mesh]
//!    ├─ lights  the model's lights; area lights as ≥ 32×32 emitters [lights]
//!    │
//!    └─ per sample (n×n per pixel, at ((i + ½)/n, (j + ½)/n); n = 1 the
//!       pixel centre, where the rasterizer samples)              [camera]
//!         the camera ray → nearest drawn surface → the illumination
//!         model with the exact normal and exact shadow rays → through
//!         glass, Snell at every interface, blended back to front  [trace]
//!    │
//!  Frame: the samples' mean colour (each in [0, 1]), 1/w, masks; the
//!  scene's display stage, the same code as the rasterizer's.
//! ```
//!
//! **The same model, exactly.** Every term is the rasterizer's definition
//! (module `light`: ambient, Lambert, halfway-vector specular with a local
//! viewer, attenuation clamped at 1, Warn spots; `transparency`: k_t,
//! ior against `medium_ior`, `thickness`, one- and two-sided glass, total
//! internal reflection, tinted transparent occluders; `shadow`: what casts
//! and what a mask is), evaluated where the rasterizer approximates:
//!
//! - geometry: the primitive itself, not its tessellation (`segments` and
//!   `rings` are ignored); an OBJ mesh is its triangles, shaded with the
//!   barycentric interpolation of its vertex normals;
//! - shading: the model per sample with the exact normal (so `shading` and
//!   `interpolation` are ignored: every method's limit is this);
//! - shadows: exact shadow rays from the visible point for each light with
//!   `shadows = true` (so `shadow_map`, `pcf` and `shadow_bias` are
//!   ignored); an area light is integrated over a dense stratified grid
//!   (`area_grid`² cell centres, default 32 × 32, or `area_grid` along a
//!   segment), so its `samples` are ignored;
//! - transparency: the refracted path is traced exactly through every
//!   surface instead of the screen-space march;
//! - near and far still clip, exactly at the view depths near and far.
//!
//! **Choices where the rasterizer's model leaves room**, each following its
//! module docs:
//!
//! - a light's colour term is I = base + Σ_K mask_K·tint_K·term_K with the
//!   mask the mean visibility over the light's emitters and the term the
//!   unshadowed sum over them (the rasterizer's shadow mode, module
//!   `shadow`). For an area light this is the separable form: the mask
//!   also counts, as 0, emitters the point faces away from, which the term
//!   already leaves out, so near a terminator the light is dimmed twice;
//!   the reference keeps that definition, so that it is the limit of the
//!   rasterizer as its emitter count and map size grow;
//! - the view vector at a surface seen through glass is the direction back
//!   along the refracted path (the rasterizer uses the straight line to the
//!   eye, its approximation);
//! - with supersampling, a pixel's depth is the nearest 1/w among its
//!   samples and its masks the mean of its samples' (0 for samples that
//!   see no opaque surface); at n = 1 both are the pixel centre's.
//!
//! **Robustness.** No normalisation of a possibly zero vector (a defined
//! fallback everywhere); rays parallel to planes, grazing and tangent rays,
//! lights on surfaces and degenerate triangles give no NaN and no panic;
//! self-shadowing by the receiver's own surface is excluded geometrically
//! where it is impossible and by a scene-relative ε elsewhere (module
//! `world`).
//!
//! **Determinism.** Everything is f64 with `libm` transcendentals; each
//! sample depends only on its position; rows are split over threads in a
//! fixed partition, so the frame is the same bits for every thread count.
//!
//! It is slow (one ray per sample, plus a shadow ray per light per
//! surface, a thousand per area light) and that is fine: it must be right.
//!
//! What it does not do: the rasterizer's approximations, shading layers
//! ([`Frame::layers`] is `None`), light depth maps, reflections beyond the
//! model (mirrors, Fresnel weights, internal reflections, caustics).

mod camera;
mod lights;
mod mesh;
mod torus;
mod trace;
mod world;

use crate::clock::Instant;

use glam::DVec3;

pub use camera::{sample_position, PixelRays, Ray};
pub use lights::Lit;
pub use trace::{snell, Sample, MAX_INTERFACES};

use crate::error::{Error, Location, Result};
use crate::render::{Frame, LightMask, Stats};
use crate::scene::Scene;

/// The smallest area-light grid per side.
pub const MIN_AREA_GRID: u32 = 32;

/// The largest area-light grid per side.
pub const MAX_AREA_GRID: u32 = 256;

/// The largest supersampling factor (n × n samples a pixel).
pub const MAX_SUPERSAMPLE: u32 = 16;

/// How the reference samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct Options {
    /// Samples per pixel side, n × n on an ordered grid at
    /// ((i + ½)/n, (j + ½)/n), in 1..=[`MAX_SUPERSAMPLE`]. Default 1 (the
    /// pixel centre).
    pub supersample: u32,
    /// Emitters per side of an area light's grid (a segment's count), in
    /// [`MIN_AREA_GRID`]..=[`MAX_AREA_GRID`]. Default 32.
    pub area_grid: u32,
}

impl Options {
    /// One sample a pixel, 32 × 32 area-light emitters.
    pub const DEFAULT: Options = Options {
        supersample: 1,
        area_grid: MIN_AREA_GRID,
    };

    /// These options with `n` × `n` samples a pixel.
    #[must_use]
    pub const fn with_supersample(mut self, n: u32) -> Self {
        self.supersample = n;
        self
    }

    /// These options with `n` × `n` area-light emitters.
    #[must_use]
    pub const fn with_area_grid(mut self, n: u32) -> Self {
        self.area_grid = n;
        self
    }

    fn validate(&self) -> Result<()> {
        let bad =
            |field: &str, msg: String| Err(Error::input(Location::default().field(field), msg));
        if !(1..=MAX_SUPERSAMPLE).contains(&self.supersample) {
            return bad(
                "render.supersample",
                format!("must be in 1..={MAX_SUPERSAMPLE}, got {}", self.supersample),
            );
        }
        if !(MIN_AREA_GRID..=MAX_AREA_GRID).contains(&self.area_grid) {
            return bad(
                "reference.area_grid",
                format!(
                    "must be in {MIN_AREA_GRID}..={MAX_AREA_GRID}, got {}",
                    self.area_grid
                ),
            );
        }
        Ok(())
    }
}

impl Default for Options {
    fn default() -> Self {
        Options::DEFAULT
    }
}

/// Renders the exact reference of a scene with `supersample` ×
/// `supersample` samples a pixel (1: the pixel centres).
///
/// ```
/// let mut scene = scanline::Scene::default_scene();
/// scene.image.width = 16;
/// scene.image.height = 12;
/// let frame = scanline::reference::render_exact(&scene, 1).unwrap();
/// assert_eq!(frame.color.len(), 16 * 12);
/// ```
pub fn render_exact(scene: &Scene, supersample: u32) -> Result<Frame> {
    Ok(Reference::new(scene, Options::DEFAULT.with_supersample(supersample))?.render())
}

/// A scene prepared for the exact reference.
#[derive(Debug, Clone)]
pub struct Reference {
    tracer: trace::Tracer,
    display: crate::display::Display,
    options: Options,
    width: u32,
    height: u32,
    threads: usize,
    prepare_ms: f64,
}

impl Reference {
    /// Validates a scene and prepares it (world, lights, display).
    pub fn new(scene: &Scene, options: Options) -> Result<Self> {
        let t0 = Instant::now();
        scene.validate()?;
        options.validate()?;
        let display = crate::display::Display::new(&scene.display)?;
        let exposed = crate::display::expose(scene);
        let scene = &*exposed;
        let (w, h) = (scene.image.width, scene.image.height);
        let tracer = trace::Tracer {
            world: world::World::new(scene),
            lights: lights::resolve(&scene.lights, options.area_grid),
            rays: PixelRays::new(&scene.camera, w, h),
            background: scene.image.background.clamp(DVec3::ZERO, DVec3::ONE),
            medium_ior: scene.render.medium_ior,
        };
        let threads = match scene.render.threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        };
        Ok(Reference {
            tracer,
            display,
            options,
            width: w,
            height: h,
            threads,
            prepare_ms: t0.elapsed().as_secs_f64() * 1e3,
        })
    }

    /// The same reference rendered on `threads` threads (0 = all cores);
    /// the frame is the same bits for every value.
    #[must_use]
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = match threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        };
        self
    }

    /// What one camera ray at screen position (`sx`, `sy`) sees (pixels
    /// from the top-left corner, y down; pixel (x, y)'s centre is
    /// (x + ½, y + ½)).
    #[must_use]
    pub fn sample(&self, sx: f64, sy: f64) -> Sample {
        self.tracer.sample(sx, sy)
    }

    /// Renders the frame: per pixel the mean of its samples' colours (each
    /// in [0, 1] after the exposure), the nearest opaque 1/w among them,
    /// and the mean of their masks (and tints) per shadow-casting light.
    /// Of the [`Stats`], `threads`, `prepare_ms` (world and lights) and
    /// `raster_ms` (all the tracing) are set; the rasterizer's counters
    /// are 0.
    #[must_use]
    pub fn render(&self) -> Frame {
        let t0 = Instant::now();
        let (w, h) = (self.width as usize, self.height as usize);
        let shadowed = self.tracer.shadowed();
        let mut rows: Vec<Row> = (0..h).map(|y| Row::new(y, w, shadowed)).collect();
        crate::parallel::for_each(&mut rows, self.threads, |row| self.render_row(row));
        let mut color = Vec::with_capacity(w * h);
        let mut depth = Vec::with_capacity(w * h);
        for r in &rows {
            color.extend_from_slice(&r.color);
            depth.extend_from_slice(&r.depth);
        }
        let tinted = self
            .tracer
            .world
            .bodies
            .iter()
            .any(|b| b.kt > 0.0 && b.tint != DVec3::ONE);
        let casting = self.tracer.lights.iter().filter(|l| l.casts);
        let masks = casting
            .enumerate()
            .map(|(k, l)| LightMask {
                light: l.index,
                mask: rows
                    .iter()
                    .flat_map(|r| r.mask[k].iter().copied())
                    .collect(),
                tint: if tinted {
                    rows.iter()
                        .flat_map(|r| r.tint[k].iter().copied())
                        .collect()
                } else {
                    Vec::new()
                },
                depth_maps: Vec::new(),
            })
            .collect();
        Frame {
            width: self.width,
            height: self.height,
            color,
            depth,
            masks,
            stats: Stats {
                threads: self.threads,
                prepare_ms: self.prepare_ms,
                raster_ms: t0.elapsed().as_secs_f64() * 1e3,
                ..Stats::default()
            },
            display: self.display.clone(),
            layers: None,
        }
    }

    fn render_row(&self, row: &mut Row) {
        let n = self.options.supersample.max(1);
        let count = f64::from(n * n);
        let y = row.y as u32;
        for x in 0..row.color.len() {
            let (mut color, mut q) = (DVec3::ZERO, 0.0f64);
            let k = row.mask.len();
            let mut mask = vec![0.0f64; k];
            let mut tint = vec![DVec3::ZERO; k];
            for j in 0..n {
                for i in 0..n {
                    let (sx, sy) = sample_position(x as u32, y, i, j, n);
                    let s = self.tracer.sample(sx, sy);
                    color += s.color;
                    q = q.max(s.depth);
                    for (slot, lit) in s.lit.iter().enumerate() {
                        mask[slot] += lit.mask;
                        tint[slot] += lit.tint;
                    }
                }
            }
            row.color[x] = (color / count).as_vec3().to_array();
            row.depth[x] = q as f32;
            for slot in 0..k {
                row.mask[slot][x] = (mask[slot] / count) as f32;
                row.tint[slot][x] = (tint[slot] / count).as_vec3().to_array();
            }
        }
    }
}

/// One image row's results.
struct Row {
    y: usize,
    color: Vec<[f32; 3]>,
    depth: Vec<f32>,
    mask: Vec<Vec<f32>>,
    tint: Vec<Vec<[f32; 3]>>,
}

impl Row {
    fn new(y: usize, width: usize, shadowed: usize) -> Self {
        Row {
            y,
            color: vec![[0.0; 3]; width],
            depth: vec![0.0; width],
            mask: vec![vec![0.0; width]; shadowed],
            tint: vec![vec![[1.0; 3]; width]; shadowed],
        }
    }
}
