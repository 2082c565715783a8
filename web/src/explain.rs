//! What a click explains: the fill of the clicked triangle, and the
//! shading at the clicked pixel.
//!
//! [`triangle`] picks the triangle under the pixel (module `pick`) and
//! returns `scanline::explain::explain_triangle`'s frames. [`pixel`] is the
//! one place the pixel click is resolved: today it explains the shadow
//! look-up of that pixel (`explain_shadows`, for the first light that
//! casts shadows); when the library has a per-pixel shade stage, this
//! function is the one to point at it.
//!
//! What it does not do: draw frames (the library does), or keep them.

use scanline::explain::{explain_shadows, explain_triangle, Explanation, ShadowProbe};
use scanline::{Error, Location, Scene};

use crate::pick::triangle_at;

/// The scanline fill of the triangle under pixel (`x`, `y`).
pub fn triangle(scene: &Scene, x: u32, y: u32, name: &str) -> Result<Explanation, Error> {
    let picked = triangle_at(scene, x, y).ok_or_else(|| {
        Error::input(
            Location::default().field("pixel"),
            format!("no triangle covers pixel ({x}, {y})"),
        )
    })?;
    explain_triangle(scene, picked.object, picked.triangle, name)
}

/// The shading at pixel (`x`, `y`): for now the shadow look-up of the
/// first light that casts shadows (`scanline explain --stage shadows
/// --pixel X,Y`). The shade stage, once the library has it, goes here.
pub fn pixel(scene: &Scene, x: u32, y: u32, name: &str) -> Result<Explanation, Error> {
    let probe = ShadowProbe {
        light: None,
        pixel: Some((x, y)),
    };
    explain_shadows(scene, &probe, name)
}
