//! The small flat tables: `[image]`, `[render]` and `[ambient]`
//! (`[check]` is module `check`).
//!
//! Each key is read with its type and range at its line and column.
//! What it does not do: the camera (module `camera`), or anything the
//! renderer or `scanline check` does with the values.

use glam::DVec3;

use super::located::Table;
use crate::error::Result;
use crate::scene::spectrum::Role;
use crate::scene::{rules, ImageSettings, Interpolation, RenderSettings, Shading};

/// The keys of `[image]`.
pub(super) const IMAGE_KEYS: &[&str] = &["width", "height", "background"];

/// The keys of `[render]`.
pub(super) const RENDER_KEYS: &[&str] = &[
    "shading",
    "interpolation",
    "threads",
    "medium_ior",
    "supersample",
];

/// `[image]`.
pub(super) fn decode_image(t: &Table<'_, '_>) -> Result<ImageSettings> {
    t.allow(IMAGE_KEYS)?;
    let size = |key: &str| -> Result<u32> {
        let v = t.require(key)?.integer_where(rules::image_size)?;
        Ok(u32::try_from(v).unwrap_or(u32::MAX))
    };
    Ok(ImageSettings {
        width: size("width")?,
        height: size("height")?,
        background: t.color_or("background", Role::Emitter, DVec3::ZERO)?,
    })
}

/// The `[render]` defaults.
pub(super) fn default_render() -> RenderSettings {
    RenderSettings::default()
}

/// `[render]`, for an image of `image`'s size (the supersampling bound).
pub(super) fn decode_render(t: &Table<'_, '_>, image: &ImageSettings) -> Result<RenderSettings> {
    t.allow(RENDER_KEYS)?;
    let mut render = default_render();
    if let Some(f) = t.get("shading") {
        let options = [
            ("flat", Shading::Flat),
            ("gouraud", Shading::Gouraud),
            ("phong", Shading::Phong),
        ];
        render.shading = f.choice(&options, "shading")?;
    }
    if let Some(f) = t.get("interpolation") {
        let options = [
            ("perspective", Interpolation::Perspective),
            ("screen", Interpolation::Screen),
        ];
        render.interpolation = f.choice(&options, "interpolation")?;
    }
    if let Some(f) = t.get("threads") {
        render.threads = usize::try_from(f.count(0)?).unwrap_or(usize::MAX);
    }
    if let Some(f) = t.get("medium_ior") {
        render.medium_ior = f.number_where(rules::positive)?;
    }
    if let Some(f) = t.get("supersample") {
        let n = f.integer()?;
        f.check(rules::supersample(n, image.width, image.height))?;
        render.supersample = u32::try_from(n).unwrap_or(1);
    }
    Ok(render)
}

/// `[ambient]`.
pub(super) fn decode_ambient(t: &Table<'_, '_>) -> Result<DVec3> {
    t.allow(&["intensity"])?;
    t.color_or("intensity", Role::Emitter, DVec3::ZERO)
}
