//! scanline: a deterministic, CPU-only software scanline rasterizer.
#![doc = "See README.md."]

pub mod camera;
pub mod clip;
mod error;
pub mod light;
mod output;
pub mod raster;
mod render;
pub mod scene;
pub mod shade;

pub use error::{Error, Location, Result};
pub use output::{save_rgb8_png, to_byte, write_atomic};
pub use render::{render, Frame, Renderer, Stats, BAND_ROWS};
pub use scene::{
    Camera, ImageSettings, Interpolation, Light, LightKind, Material, Mesh, Object, RenderSettings,
    Scene, Shading, Shape,
};
