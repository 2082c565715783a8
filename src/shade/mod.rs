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

mod lanes;

use glam::DVec3;

use crate::light::{illuminate, unit, Coefficients, Lamps, ShadingLight};

pub(crate) use lanes::{gouraud4, phong4, split4, Batch, LANES};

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
    /// `lights` flattened for the per-pixel paths.
    pub lamps: Lamps,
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

/// Where the shading attributes sit: in a vertex's attribute array (f64
/// components, as [`ShadeContext::vertex_attrs`] writes them) and in the
/// interpolation planes a polygon's spans read (one side already chosen
/// by the setup). The one place these offsets are written.
///
/// ```text
///  vertex   Gouraud        [RGB front | RGB back (two-sided)]
///           Phong          [position | normal]
///           shadow mode,   [normal | front: base, term 0 … term n−1 |
///            Gouraud                  back: base, term 0 … (two-sided)]
///  planes   Gouraud        [RGB]  (+ [normal] for unshadowed fragments,
///                                  which carry it after all colours)
///           Phong          [position | normal]
///           shadow mode,   [normal | base | term 0 … term n−1]
///            Gouraud
/// ```
pub(crate) struct Attrs;

impl Attrs {
    /// Gouraud: the front face's colour (vertex), the chosen side's (plane).
    pub const RGB: usize = 0;
    /// Gouraud, two-sided: the back face's colour in the vertex array.
    pub const BACK_RGB: usize = 3;
    /// Phong: the world position.
    pub const POSITION: usize = 0;
    /// Phong: the normal (not unit once interpolated).
    pub const NORMAL: usize = 3;
    /// Gouraud fragments without shadows: the normal, after the colour.
    pub const FRAGMENT_NORMAL: usize = 3;
    /// Shadow-mode Gouraud: the normal.
    pub const SPLIT_NORMAL: usize = 0;
    /// Shadow-mode Gouraud: the first side's block (vertex) or the chosen
    /// side's (plane): the base colour, then each light's term.
    pub const SPLIT_BASE: usize = 3;
    /// The most components a plane set holds: normal, base and
    /// [`MAX_SHADOWED`] terms.
    pub const MAX_PLANES: usize = Attrs::SPLIT_BASE + Attrs::split_block(MAX_SHADOWED);

    /// How many plane components a colour or fragment span reads:
    /// `shadowed` lights in the shadow mode (0 for none), `normal` when an
    /// unshadowed Gouraud fragment carries its normal.
    #[must_use]
    pub const fn planes(shading: Shading, shadowed: usize, normal: bool) -> usize {
        match shading {
            Shading::Flat => 0,
            Shading::Gouraud if shadowed > 0 => Attrs::SPLIT_BASE + Attrs::split_block(shadowed),
            Shading::Gouraud if normal => Attrs::FRAGMENT_NORMAL + 3,
            Shading::Gouraud => 3,
            Shading::Phong => 6,
        }
    }

    /// Shadow-mode Gouraud: one side's block, base plus `shadowed` terms.
    #[must_use]
    pub const fn split_block(shadowed: usize) -> usize {
        3 * (shadowed + 1)
    }

    /// Shadow-mode Gouraud: where side 0 (front) or 1 (back) starts in the
    /// vertex array.
    #[must_use]
    pub const fn split_side(side: usize, shadowed: usize) -> usize {
        Attrs::SPLIT_BASE + side * Attrs::split_block(shadowed)
    }

    /// Shadow-mode Gouraud: light `k`'s term within a side's block, as an
    /// offset from the block's start.
    #[must_use]
    pub const fn split_term(k: usize) -> usize {
        3 + 3 * k
    }
}

impl ShadeContext {
    /// A context for `lights` seen from `eye`; `shadow_slot` gives each
    /// light's slot among the `shadowed` shadow-casting ones.
    #[must_use]
    pub fn new(
        lights: Vec<ShadingLight>,
        eye: DVec3,
        shading: Shading,
        shadow_slot: Vec<Option<usize>>,
        shadowed: usize,
    ) -> Self {
        ShadeContext {
            lamps: Lamps::new(&lights),
            lights,
            eye,
            shading,
            shadow_slot,
            shadowed,
        }
    }

    /// How many attributes each vertex carries for this shading method.
    ///
    /// In the shadow mode, Gouraud vertices carry their normal (for the
    /// masks' facing test and bias), then the base colour and one term per
    /// shadow-casting light, then the same for the back face of a two-sided
    /// object. See [`ShadeContext::block`].
    #[must_use]
    pub fn vertex_attr_count(&self, two_sided: bool) -> usize {
        if self.shadowed > 0 && self.shading == Shading::Gouraud {
            return Attrs::split_side(if two_sided { 2 } else { 1 }, self.shadowed);
        }
        match self.shading {
            Shading::Flat => 0,
            Shading::Gouraud if two_sided => 6,
            Shading::Gouraud => 3,
            Shading::Phong => 6,
        }
    }

    /// Whether Gouraud vertices may be lit four at a time ([`gouraud4`]):
    /// Gouraud colours without the shadow mode's split terms.
    #[must_use]
    pub fn batches_gouraud(&self) -> bool {
        self.shading == Shading::Gouraud && self.shadowed == 0
    }

    /// The shadow mode's per-side Gouraud block: base colour plus one RGB
    /// term per shadow-casting light ([`Attrs::split_block`]).
    #[must_use]
    pub fn block(&self) -> usize {
        Attrs::split_block(self.shadowed)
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
            for (k, slot) in self.shadow_slot.iter().enumerate() {
                let term = self.lamps.term(k, &self.lights, c, p, n, v);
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
                put(out, Attrs::RGB, f);
                if two_sided {
                    let b = illuminate(&self.lights, c, p, -n, v).clamp(DVec3::ZERO, DVec3::ONE);
                    put(out, Attrs::BACK_RGB, b);
                }
            }
            Shading::Phong => {
                put(out, Attrs::POSITION, p);
                put(out, Attrs::NORMAL, n);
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
        put(out, Attrs::SPLIT_NORMAL, n);
        let v = to_eye(self.eye, p, n);
        let mut terms = [DVec3::ZERO; MAX_SHADOWED];
        let sides: &[f64] = if two_sided { &[1.0, -1.0] } else { &[1.0] };
        for (k, side) in sides.iter().enumerate() {
            let at = Attrs::split_side(k, self.shadowed);
            let base = self.split_illuminate(c, p, n * *side, v, &mut terms[..self.shadowed]);
            put(out, at, base);
            for (j, t) in terms[..self.shadowed].iter().enumerate() {
                put(out, at + Attrs::split_term(j), *t);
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
        let n = unit(n).unwrap_or(face_normal);
        let v = unit(self.eye - p).unwrap_or(n);
        clamp_rgb(self.lamps.illuminate(&self.lights, c, p, n, v))
    }
}

/// Writes `v` at components `at..at + 3`.
#[inline(always)]
fn put(out: &mut [f64], at: usize, v: DVec3) {
    out[at..at + 3].copy_from_slice(&v.to_array());
}

/// The unit geometric normal of a world-space triangle (counter-clockwise
/// front), or zero for a degenerate one.
#[inline]
#[must_use]
pub fn face_normal(p: [DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
}
