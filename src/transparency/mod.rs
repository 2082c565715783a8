//! Transparency and refraction: per-pixel fragment lists, exact
//! back-to-front blending with I = (1 − k_t)·I_reflect + k_t·I_trans,
//! Snell's law with a screen-space displaced look-up, total internal
//! reflection, and transparent occluders in the lights' depth maps.
//!
//! ```text
//!  opaque pass    objects with k_t = 0 → z-buffer and colour (or, with
//!                 shadows, base + per-light terms), exactly as without
//!                 transparency
//!  fragment pass  objects with k_t > 0 through the same rasterizer (mode
//!                 `Fragments`): every fragment in front of the opaque
//!                 depth is appended to its band's list, nothing is
//!                 written to the z-buffer
//!  finish         per band: sort by (pixel, depth, content); keep the
//!                 MAX_FRAGMENTS nearest per pixel; concatenate the bands
//!  shadows        (shadow mode) every fragment is a receiver too: its own
//!                 masks and tints, then I_reflect = clamp(base + Σ m·t·term)
//!  sources        per fragment the composite reads (each pixel's nearest,
//!                 then what those see, in rounds), Snell at its normal and
//!                 a screen-space march: which fragment its transmitted ray
//!                 sees (a fragment strictly behind it, the opaque surface
//!                 of some pixel, or a lens's back face and then one of
//!                 those) or none (total internal reflection)
//!  composite      I = (1 − k_t)·I_reflect + k_t·I_trans per fragment read,
//!                 each after the one it sees; a pixel shows its nearest
//!                 fragment
//! ```
//!
//! **Order and exactness.** A pixel's fragments are sorted nearest first by
//! 1/w (the z-buffer's f32), ties broken by content: a rank of the
//! material's optical values (k_t, η, thickness, tint, ordered by value),
//! the facing, the colour and normal bits; only fragments identical in all
//! of that are ordered by object index, and those blend to the same bits
//! in either order. So the image does not depend on the order of objects in
//! the file nor, as everything is split by fixed bands, on the thread
//! count. Each pixel is resolved exactly, fragment by fragment: objects
//! that interpenetrate are right at every pixel.
//!
//! **Blending.** [`blend`] evaluates (1 − k_t)·R + k_t·T per channel in f64
//! in exactly that form, so k_t = 0 gives R and k_t = 1 gives T bit for
//! bit, and a surface with k_t = 1 and η = `medium_ior` leaves the image
//! unchanged.
//!
//! **Memory.** Fragments are appended to per-band vectors, so memory grows
//! with the number of transparent fragments in front of the opaque depth;
//! finished lists are found by a binary search within their row (one index
//! per row, nothing per pixel). A pathological scene is bounded by
//! [`MAX_FRAGMENTS`]: each pixel keeps its nearest `MAX_FRAGMENTS` fragments (the
//! ones behind them are dropped, so the nearest fragment behind the kept ones
//! is the opaque surface). A band holding 2·`MAX_FRAGMENTS` fragments per
//! pixel on average is compacted to at most `MAX_FRAGMENTS` per pixel while it
//! is filled, so a band never holds more than 2·`MAX_FRAGMENTS`·(its pixels)
//! fragments of 40 bytes (plus 12 per shadow-casting light; about twice as
//! much per kept fragment while they are composited). Which fragments are
//! kept depends only on their depth and content, not on when compaction
//! ran. A light view's lists are bounded the same way per texel (16 bytes
//! a fragment) and live only while that view's masks are made.
//!
//! **Refraction.** At a fragment with unit normal N (interpolated as the
//! shading method does, facing the viewer) and unit V toward the eye, the
//! transmitted direction T is Snell's ([`refract`]) with η = η_i/η_r:
//! η_medium/η_material on a front face (entering), the inverse on a back
//! face of a two-sided object (leaving), which is the sign of N·V for the
//! geometric normal. I_trans is taken not straight behind but where T
//! meets the fragment behind, in screen space: the ray is projected and
//! marched across the image, from each pixel jumping to the depth of the
//! fragment seen there (the nearest fragment of that pixel that sorts after
//! this one and is not of the same object and side, else the opaque
//! surface, or the far plane over the background; the first jump is the
//! refracted ray's offset at the depth of the surface straight behind), at
//! least a pixel and at most 16, until it is at or beyond that depth; the
//! last step is bisected to a quarter pixel, and the fragment there (its
//! composite) or the opaque colour there is I_trans. Three cases:
//!
//! - a one-sided object: the glass is taken to fill the space down to the
//!   fragment behind (exact when looking into a liquid down to its floor);
//! - a front face of a two-sided object, with its own back face straight
//!   behind: a lens. The ray is marched to the object's back surface,
//!   refracted again there with that face's normal (leaving; TIR gives the
//!   back face's reflected part), and marched on: I_trans is
//!   (1 − k_t)·I_reflect(back) + k_t·(what the second ray sees);
//! - a material `thickness` h: a thin parallel-sided shell; the ray runs
//!   h / cos θ_r through it and leaves in its original direction, shifted
//!   sideways by h·sin(θ_i − θ_r)/cos θ_r (exact for a slab; both of its
//!   interfaces are in the one surface, so which face is seen does not
//!   matter). Where the point it leaves at lies at or beyond the surface
//!   behind (seen at the pixel that point projects to), the ray met that
//!   surface inside the shell (a pane standing on a floor, near the floor):
//!   it is then followed from the fragment along the refracted direction,
//!   as through solid glass.
//!
//! Limits of the approximation: only what is on screen can be seen through
//! glass (a ray that leaves the image falls back to the straight look-up,
//! or shows the background if it left over the background; so does a ray
//! that passes under an opaque surface nearer than the glass); the look-up
//! is nearest-pixel, and fragments are known only by the one depth each has
//! per pixel, so the march can pass behind a thin object, or step over
//! one less than 16 pixels wide; apart from a lens's own back, a ray is not
//! bent again by the fragments it reaches (each fragment refracts the straight
//! view ray of its own pixel); internal reflections are not followed; a
//! self-overlapping surface (the far front faces of a torus) is not seen
//! through itself.
//!
//! **Total internal reflection** when (η_i/η_r)·sin θ_i > 1: no transmitted
//! part; I_trans is the fragment's own I_reflect, which so takes the full
//! weight. Nothing is undefined: cos θ_i is clamped to [0, 1] (grazing
//! angles are TIR or bend toward the normal), a very small η_r gives TIR
//! (or the normal itself at normal incidence), and η_i = η_r gives the view
//! ray itself with no displacement.
//!
//! **Shadows through glass.** In a light's depth pass transparent surfaces
//! are not written to the depth map; their fragments in front of it are
//! kept per texel the same way (`ShadowFragment`). A receiver behind them
//! gets the product of their k_t in its (scalar) mask, and the product of
//! their tints ([`tint`]: the diffuse colour scaled to a maximum channel of
//! 1, so grey glass does not tint) in a separate RGB layer: the light term
//! is multiplied by both.
//!
//! What it does not do: reflections of the surroundings or Fresnel
//! weights (k_t is the material's constant), dispersion, absorption along
//! the path, refracted shadow rays or caustics.

mod composite;
mod lists;
mod optics;
#[cfg(test)]
mod tests;

pub(crate) use composite::{Composite, Source, Walk};
pub(crate) use lists::{
    transmittance, BandLists, Fragment, FragmentLists, ListBuffers, ShadowFragment,
};
pub(crate) use optics::Optics;
pub use optics::{blend, refract, tint, Refraction};

/// The most transparent fragments kept per pixel (and per shadow-map texel).
pub const MAX_FRAGMENTS: usize = 16;

/// Bit of [`Fragment::surface`] marking a back face.
const BACK_FACE: u32 = 1 << 31;
