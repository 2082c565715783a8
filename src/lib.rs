//! scanline: a deterministic, CPU-only software scanline rasterizer.
//!
//! Meshes (OBJ files and built-in primitives) are projected in perspective,
//! clipped in homogeneous space, snapped to a 1/256-pixel grid and
//! scanline-filled (edge table, active edge list, top-left rule) into a 1/w
//! depth buffer, then shaded flat, Gouraud or Phong with the classic
//! illumination model: ambient, Lambert diffuse, halfway-vector specular,
//! inverse-quadratic attenuation, RGB coefficients and colour vectors; point,
//! directional, spot and area lights; shadows from a hidden-surface pass per
//! light; transparency with Snell refraction; logarithmic intensity levels
//! and a gamma-correcting video lookup table on the way to the file.
//!
//! The same scene gives the same bytes on every run, thread count and
//! platform.
//!
//! ```
//! use scanline::glam::DVec3;
//! use scanline::{Camera, Light, Material, Object, Scene, Shape};
//!
//! let mut scene = Scene::default();
//! scene.image.width = 160;
//! scene.image.height = 120;
//! scene.camera = Camera::looking_at(DVec3::new(0.0, 1.0, 4.0), DVec3::ZERO, 40.0);
//! scene.ambient = DVec3::splat(0.1);
//! scene.lights.push(Light::point(DVec3::new(2.0, 3.0, 3.0)));
//! scene.materials.push(Material::new("red").with_diffuse(DVec3::new(0.8, 0.1, 0.1)));
//! scene.objects.push(Object::new(Shape::sphere(1.0), 0));
//!
//! let frame = scanline::render(&scene)?; // linear f32 colour + 1/w depth
//! assert_eq!(frame.color.len(), 160 * 120);
//! let centre = frame.color[60 * 160 + 80];
//! assert!(centre[0] > centre[1]); // a red sphere
//! # Ok::<(), scanline::Error>(())
//! ```
//!
//! A scene comes from a TOML file ([`Scene::from_file`]; the format is in
//! the README) or is built in code as above. [`render`] renders it once;
//! [`Renderer::new`] prepares it (tessellation, matrices, lights) for
//! repeated [`Renderer::render_into`] calls. A [`Frame`] holds linear colour
//! and depth; [`Frame::save_png`] stores it through the scene's display
//! stage ([`display`]).
//!
//! Beyond rendering: [`diff`] and [`golden`] compare images (a
//! pixelmatch-compatible count, RMSE, PSNR, SSIM) and run golden-image
//! suites; [`overlay`], [`compare`], [`explain`] and [`plot`] are for
//! teaching (wireframes and gizmos over a frame, contact sheets of a varied
//! key, the scanline fill and a light's shadow pass step by step, figures
//! such as the display's lookup table).
//!
//! Every scene field is a [`glam`] type (`DVec3`), re-exported here.
//!
//! Before it renders, a [`Renderer`] plans the passes the scene needs and
//! runs exactly that [`Plan`] ([`Renderer::plan`], [`plan`]): what runs,
//! what is left out, and why (`scanline plan SCENE` prints it).
//!
//! Cargo features, all on by default: `obj` (OBJ/MTL loading through
//! tobj), `png` (PNG files through `image`: [`Frame::save_png`], PNG
//! comparison and golden suites), `overlay` (tiny-skia drawing: overlays,
//! `compare`, `explain`, `plot`, `study`, diff images; needs `png`),
//! `triangulate` (spade: adaptive tessellation, terrains, polygons with
//! holes; module [`tessellate`]) and `cli` (the `scanline` command; needs
//! `png` and `overlay`). Without any, the library reads scenes, renders
//! and maps the frame through its display stage into stored values
//! ([`Frame::stored_values`]).

pub use glam;

mod camera;
mod clip;
mod clock;
#[cfg(feature = "overlay")]
pub mod compare;
pub mod diff;
pub mod display;
mod error;
#[cfg(feature = "overlay")]
pub mod explain;
#[cfg(feature = "overlay")]
mod font;
#[cfg(feature = "png")]
pub mod golden;
pub mod input;
mod light;
mod output;
#[cfg(feature = "overlay")]
pub mod overlay;
mod parallel;
#[cfg(feature = "overlay")]
pub mod plot;
#[cfg(feature = "overlay")]
mod ramp;
mod raster;
pub mod reference;
mod render;
pub mod scene;
mod shade;
mod shadow_map;
#[cfg(feature = "overlay")]
pub mod study;
pub mod tessellate;
#[cfg(test)]
mod testing;
mod transparency;

#[cfg(feature = "png")]
pub use display::DisplayImage;
pub use display::{Display, DisplaySettings};
pub use error::{Error, Location, Result};
pub use output::{
    check_outputs, png_compression, set_png_compression, to_byte, write_atomic, Output,
    PngCompression,
};
#[cfg(feature = "png")]
pub use output::{save_gray_png, save_rgb8_png};
pub use render::{
    plan, render, DepthMap, Frame, LightLayer, LightMask, Plan, PlanEntry, PlanPass, Renderer,
    ShadingLayers, Stats, BAND_ROWS,
};
pub use scene::{
    Camera, CheckRegion, CheckSettings, ImageSettings, Interpolation, Light, LightKind, Material,
    Mesh, Object, RenderSettings, Scene, Shading, Shadow, Shape,
};
pub use shadow_map::LightView;

/// The renderer's internal pieces, for the crate's own integration tests,
/// benchmarks and fuzz targets. Not a stable API: it changes with the code.
#[doc(hidden)]
pub mod internals {
    pub use crate::clip::{
        in_range, outcode, ClipVertex, ClipVolume, MAX_ATTRS, MAX_CLIP_COORD, MAX_POLY,
    };
    pub use crate::light::{
        attenuate, contribution, illuminate, spec_pow, unattenuated, Coefficients, Emitter,
        ShadingLight,
    };
    pub use crate::raster::{
        fill_polygon, first_row, signed_area2, snap, trace_polygon, Exact, FillPath, Point, Skip,
        Trace, TraceCrossing, TraceEdge, TraceLine,
    };
    pub use crate::render::ClippedPolygon;
    pub use crate::transparency::{blend, refract, tint, Refraction, MAX_FRAGMENTS};
}
