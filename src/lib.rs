//! scanline: a deterministic, CPU-only software scanline rasterizer.
#![doc = "See README.md."]

pub mod camera;
mod error;
pub mod scene;

pub use error::{Error, Location, Result};
pub use scene::{Camera, ImageSettings, Interpolation, Light, LightKind, Material, Mesh, Object, RenderSettings, Scene, Shading, Shape};
