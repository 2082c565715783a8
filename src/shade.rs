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

use crate::light::{contribution, illuminate, Coefficients, ShadingLight};

/// The most lights that may cast shadows in one scene.
pub const MAX_SHADOWED: usize = 8;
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
    /// For each of `lights`, its slot among the shadow-casting lights, or
    /// `None` when it casts none.
    pub shadow_slot: Vec<Option<usize>>,
    /// How many lights cast shadows. Zero: colours are final when shaded.
    /// Otherwise shading is split (the deferred shadow mode): the ambient
    /// term plus every light that casts no shadow (the base), and each
    /// shadow-casting light's term apart, combined per pixel with its mask.
    pub shadowed: usize,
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
    ///
    /// In the shadow mode, Gouraud vertices carry their normal (for the
    /// masks' facing test and bias), then the base colour and one term per
    /// shadow-casting light, then the same for the back face of a two-sided
    /// object. See [`ShadeContext::block`].
    #[must_use]
    pub fn vertex_attr_count(&self, two_sided: bool) -> usize {
        if self.shadowed > 0 && self.shading == Shading::Gouraud {
            return 3 + self.block() * if two_sided { 2 } else { 1 };
        }
        match self.shading {
            Shading::Flat => 0,
            Shading::Gouraud if two_sided => 6,
            Shading::Gouraud => 3,
            Shading::Phong => 6,
        }
    }

    /// The shadow mode's per-side Gouraud block: base colour plus one RGB
    /// term per shadow-casting light.
    #[must_use]
    pub fn block(&self) -> usize {
        3 * (self.shadowed + 1)
    }

    /// The model split for the shadow mode: returns the base (ambient plus
    /// the lights that cast no shadow) and writes each shadow-casting
    /// light's term into `terms[slot]`. Not clamped.
    #[inline]
    pub fn split_illuminate(
        &self,
        c: &Coefficients,
        p: DVec3,
        n: DVec3,
        v: DVec3,
        terms: &mut [DVec3],
    ) -> DVec3 {
        let mut base = c.ambient;
        for t in terms.iter_mut() {
            *t = DVec3::ZERO;
        }
        if c.has_diffuse || c.has_specular {
            for (light, slot) in self.lights.iter().zip(&self.shadow_slot) {
                let term = contribution(light, c, p, n, v);
                match slot {
                    Some(k) => terms[*k] = term,
                    None => base += term,
                }
            }
        }
        base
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
        if self.shadowed > 0 && self.shading == Shading::Gouraud {
            self.split_vertex_attrs(c, p, n, two_sided, out);
            return;
        }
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

    /// Shadow-mode Gouraud attributes: normal, then per side the base and
    /// each shadow-casting light's term, unclamped (the sum is clamped per
    /// pixel after the masks are applied).
    fn split_vertex_attrs(
        &self,
        c: &Coefficients,
        p: DVec3,
        n: DVec3,
        two_sided: bool,
        out: &mut [f64],
    ) {
        out[..3].copy_from_slice(&n.to_array());
        let v = to_eye(self.eye, p, n);
        let mut terms = [DVec3::ZERO; MAX_SHADOWED];
        let sides: &[f64] = if two_sided { &[1.0, -1.0] } else { &[1.0] };
        for (k, side) in sides.iter().enumerate() {
            let at = 3 + k * self.block();
            let base = self.split_illuminate(c, p, n * *side, v, &mut terms[..self.shadowed]);
            out[at..at + 3].copy_from_slice(&base.to_array());
            for (j, t) in terms[..self.shadowed].iter().enumerate() {
                out[at + 3 + 3 * j..at + 6 + 3 * j].copy_from_slice(&t.to_array());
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
