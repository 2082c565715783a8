//! What a click explains: the fill of the clicked triangle, and the
//! shading at the clicked pixel.
//!
//! [`triangle`] picks the triangle under the pixel (module `pick`) and
//! returns `scanline::explain::explain_triangle`'s frames. [`pixel`]
//! explains the shading of the clicked pixel (`explain_shade`: the
//! illumination model to the stored value), [`shadow`] its shadow look-up
//! (`explain_shadows`, for the first light that casts shadows).
//!
//! What it does not do: draw frames (the library does), or keep them.

use scanline::explain::{
    explain_shade, explain_shadows, explain_triangle, Explanation, ShadowProbe,
};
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

/// The shading at pixel (`x`, `y`) (`scanline explain --stage shade
/// --pixel X,Y`).
pub fn pixel(scene: &Scene, x: u32, y: u32, name: &str) -> Result<Explanation, Error> {
    explain_shade(scene, (x, y), name)
}

/// The shadow look-up at pixel (`x`, `y`) of the first light that casts
/// shadows (`scanline explain --stage shadows --pixel X,Y`).
pub fn shadow(scene: &Scene, x: u32, y: u32, name: &str) -> Result<Explanation, Error> {
    let probe = ShadowProbe {
        light: None,
        pixel: Some((x, y)),
    };
    explain_shadows(scene, &probe, name)
}
