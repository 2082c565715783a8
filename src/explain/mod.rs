//! Explain mode: the classic algorithms illustrated step by step, as
//! frames for an animation.
//!
//! - [`explain_triangle`]: the scanline fill of one polygon (module
//!   `fill`): projection, clipping and culling, the edge table, then per
//!   scan line the active edge list with its exact crossings, the span,
//!   the pixel centres, the top-left rule, the depth tests and the
//!   interpolated intensity (Gouraud) or normal (Phong).
//! - [`explain_shadows`]: a light's depth pass and how one camera pixel
//!   looks it up (module `shadows`).
//! - [`explain_shade`]: the illumination model at one pixel, term by term,
//!   down to the stored value (module `shade`).
//! - [`explain_clip`]: one triangle through homogeneous clipping, plane by
//!   plane, the divide by w and the snap (module `clip`).
//!
//! Every number shown comes from the renderer's own code: the fill is
//! `raster::trace_polygon` (the fill with an observer, not a copy), the
//! projection the vertex stage's arithmetic, the depth test the one the
//! renderer made against the depth buffer as it stood when the polygon
//! was drawn (module `story`). Frames are deterministic (no time, no
//! randomness; tiny-skia through libm; the bitmap font), each made by
//! one function and collected in order by module `frames`, and are
//! written as PNGs ([`write_frames`]) or one GIF ([`encode_gif`], the
//! image crate's encoder, every frame reduced to at most 256 colours by a
//! deterministic popularity palette, module `gif`).
//!
//! Nothing here runs unless asked for: the renderer knows nothing of it.

mod clip;
mod draw;
mod fill;
mod frames;
mod gif;
mod shade;
mod shadows;
mod story;

use std::path::Path;

use image::RgbaImage;

pub use clip::{
    clip_text, clip_trace, explain_clip, ClipTrace, PlaneCrossing, PlaneStep, ScreenVertex,
    PLANE_NAMES, PLANE_RULES,
};
pub use draw::{FRAME_H, FRAME_W};
pub use fill::MAX_LINE_FRAMES;
pub use gif::{encode_gif, quantize};
pub use shade::{
    explain_shade, shade_text, shade_trace, shade_traces, Channel, Glass, LightTerm, Sample,
    ShadeTrace, Surface,
};
pub use shadows::{explain_shadows, ShadowProbe};
pub use story::{plane_names, story, ClipOutcome, Fragment, Story};

use crate::error::{Error, Result};
use crate::scene::Scene;

/// One frame of an explanation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplainFrame {
    /// The title shown at its top.
    pub title: String,
    /// The text panel's lines, as drawn.
    pub text: Vec<String>,
    /// The picture ([`FRAME_W`]×[`FRAME_H`]), opaque.
    pub image: RgbaImage,
    /// How long an animation shows it, milliseconds.
    pub delay_ms: u32,
}

/// The frames of one explanation.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// In order.
    pub frames: Vec<ExplainFrame>,
}

/// Explains the scanline fill of triangle `triangle` (0-based, in the
/// documented order of the object's triangles after tessellation) of
/// object `object`. `name` labels the scene in the frames. Always at least
/// five frames; a culled, rejected or clipped triangle's frames say why or
/// how.
pub fn explain_triangle(
    scene: &Scene,
    object: usize,
    triangle: usize,
    name: &str,
) -> Result<Explanation> {
    let s = story(scene, object, triangle)?;
    fill::frames(scene, &s, name)
}

/// The file name of frame `k` in [`write_frames`]: `frame-000.png`,
/// `frame-001.png`, … (at least three digits).
#[must_use]
pub fn frame_name(k: usize) -> String {
    format!("frame-{k:03}.png")
}

/// Writes every frame as `frame-000.png`, `frame-001.png`, … into `dir`
/// (created if missing), atomically each; then removes the frames of an
/// earlier, longer run (files named as [`frame_name`] gives for a number
/// past this run's last frame), and nothing else.
pub fn write_frames(ex: &Explanation, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    for (k, f) in ex.frames.iter().enumerate() {
        let path = dir.join(frame_name(k));
        crate::output::save_png(
            f.image.as_raw(),
            f.image.width(),
            f.image.height(),
            image::ExtendedColorType::Rgba8,
            &path,
        )?;
    }
    remove_stale_frames(dir, ex.frames.len())
}

/// Removes the regular files in `dir` named `frame_name(k)` for a
/// `k >= kept`.
fn remove_stale_frames(dir: &Path, kept: usize) -> Result<()> {
    let io = |source: std::io::Error| Error::Io {
        path: dir.to_path_buf(),
        source,
    };
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else {
            continue;
        };
        let number = name
            .strip_prefix("frame-")
            .and_then(|r| r.strip_suffix(".png"))
            .filter(|d| d.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|d| d.parse::<usize>().ok());
        let stale = number.is_some_and(|k| k >= kept && frame_name(k) == name);
        if stale && entry.file_type().map_err(io)?.is_file() {
            std::fs::remove_file(entry.path()).map_err(io)?;
        }
    }
    Ok(())
}
