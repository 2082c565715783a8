//! scanline: a deterministic, CPU-only software scanline rasterizer.
#![doc = "See README.md."]

pub mod camera;
pub mod clip;
pub mod compare;
pub mod diff;
pub mod display;
mod error;
pub mod explain;
pub mod font;
pub mod golden;
pub mod light;
mod output;
pub mod overlay;
mod parallel;
pub mod raster;
mod render;
pub mod scene;
pub mod shade;
pub mod shadow;
pub mod transparency;

pub use display::{Display, DisplayImage, DisplaySettings};
pub use error::{Error, Location, Result};
pub use output::{save_gray_png, save_rgb8_png, to_byte, write_atomic};
pub use render::{
    render, DepthMap, Frame, LightLayer, LightMask, Renderer, ShadingLayers, Stats, BAND_ROWS,
};
pub use scene::{
    Camera, CheckRegion, CheckSettings, ImageSettings, Interpolation, Light, LightKind, Material,
    Mesh, Object, RenderSettings, Scene, Shading, Shadow, Shape,
};
