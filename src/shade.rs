//! Where the illumination model is evaluated: flat, Gouraud and Phong.
//!
//! - **Flat**: once per polygon, with the geometric normal of the original
//!   triangle, at its centroid. No per-vertex attributes.
//! - **Gouraud**: at each vertex with the vertex normal; the colour is
//!   clamped to [0, 1] *at the vertex* (as fixed-function GL and llvmpipe
//!   do) and then interpolated. A two-sided object carries a second colour
//!   lit with the flipped normal, used for its back faces.
//! - **Phong**: world position and normal interpolated; the model is
//!   evaluated per pixel with the renormalised normal and clamped there.
//!
//! A zero vertex normal is never normalised: the renderer replaces it with
//! the mesh's angle-weighted normal before shading, and where the
//! interpolated Phong normal vanishes the face normal is used.
//!
//! What it does not do: coverage, interpolation or depth (modules `raster`
//! and `render`); the model itself (module `light`).

use glam::DVec3;

use crate::light::{illuminate, Coefficients, ShadingLight};
use crate::scene::Shading;

/// What the shading stage needs about the scene.
#[derive(Debug, Clone)]
pub struct ShadeContext {
    /// The lights, resolved.
    pub lights: Vec<ShadingLight>,
    /// The eye position (local viewer).
    pub eye: DVec3,
    /// The shading method.
    pub shading: Shading,
}

/// Unit vector from `p` to the eye, or `fallback` when `p` is the eye.
#[inline]
fn to_eye(eye: DVec3, p: DVec3, fallback: DVec3) -> DVec3 {
    (eye - p).try_normalize().unwrap_or(fallback)
}

/// Clamps a linear intensity to the displayable [0, 1] and narrows it.
#[inline]
#[must_use]
pub fn clamp_rgb(c: DVec3) -> [f32; 3] {
    let c = c.clamp(DVec3::ZERO, DVec3::ONE);
    [c.x as f32, c.y as f32, c.z as f32]
}

impl ShadeContext {
    /// How many attributes each vertex carries for this shading method.
    #[must_use]
    pub fn vertex_attr_count(&self, two_sided: bool) -> usize {
        match self.shading {
            Shading::Flat => 0,
            Shading::Gouraud if two_sided => 6,
            Shading::Gouraud => 3,
            Shading::Phong => 6,
        }
    }

    /// Writes a vertex's attributes: Gouraud colours (front, then back for
    /// two-sided objects), or the Phong position and normal.
    #[inline]
    pub fn vertex_attrs(
        &self,
        c: &Coefficients,
        p: DVec3,
        n: DVec3,
        two_sided: bool,
        out: &mut [f64],
    ) {
        match self.shading {
            Shading::Flat => {}
            Shading::Gouraud => {
                let v = to_eye(self.eye, p, n);
                let f = illuminate(&self.lights, c, p, n, v).clamp(DVec3::ZERO, DVec3::ONE);
                out[..3].copy_from_slice(&f.to_array());
                if two_sided {
                    let b = illuminate(&self.lights, c, p, -n, v).clamp(DVec3::ZERO, DVec3::ONE);
                    out[3..6].copy_from_slice(&b.to_array());
                }
            }
            Shading::Phong => {
                out[..3].copy_from_slice(&p.to_array());
                out[3..6].copy_from_slice(&n.to_array());
            }
        }
    }

    /// The flat colour of a triangle with world vertices `p`, facing the
    /// viewer (`back` flips its normal for a two-sided back face).
    #[must_use]
    pub fn flat_color(&self, c: &Coefficients, face_normal: DVec3, p: [DVec3; 3]) -> [f32; 3] {
        let centroid = (p[0] + p[1] + p[2]) / 3.0;
        let v = to_eye(self.eye, centroid, face_normal);
        clamp_rgb(illuminate(&self.lights, c, centroid, face_normal, v))
    }

    /// The Phong colour at a point with interpolated normal `n` (not unit),
    /// `face_normal` the fallback when `n` vanishes.
    #[inline]
    #[must_use]
    pub fn phong_color(
        &self,
        c: &Coefficients,
        p: DVec3,
        n: DVec3,
        face_normal: DVec3,
    ) -> [f32; 3] {
        let n = n.try_normalize().unwrap_or(face_normal);
        let v = to_eye(self.eye, p, n);
        clamp_rgb(illuminate(&self.lights, c, p, n, v))
    }
}

/// The unit geometric normal of a world-space triangle (counter-clockwise
/// front), or zero for a degenerate one.
#[inline]
#[must_use]
pub fn face_normal(p: [DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
}
