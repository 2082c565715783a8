//! The optics of a transparent surface: Snell's law with total internal
//! reflection ([`refract`]), the blend I = (1 − k_t)·I_reflect + k_t·I_trans
//! ([`blend`]), the tint a surface filters light with ([`tint`]), and each
//! object's optical values resolved once ([`Optics`]).
//!
//! What it does not do: keep fragments (module `lists`) or trace rays across
//! the image (module `composite`).

use glam::DVec3;

/// The outcome of Snell's law at a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Refraction {
    /// A transmitted ray.
    Transmitted {
        /// Unit direction of travel, away from the viewer.
        dir: DVec3,
        /// cos θ_r, the angle between `dir` and −N, in [0, 1].
        cos_t: f64,
    },
    /// Total internal reflection: no transmitted ray.
    Total,
}

/// Refracts the view ray by Snell's law: `n` the unit normal on the
/// viewer's side, `v` the unit vector toward the viewer, `eta` = η_i/η_r
/// (incident over refracting index).
///
/// T = (η·cos θ_i − cos θ_r)·N − η·V with cos θ_i = N·V clamped to [0, 1]
/// and sin² θ_r = η²·sin² θ_i; [`Refraction::Total`] when that exceeds 1.
/// η = 1 gives −V exactly; η not finite or not > 0 is read as "only the
/// normal direction passes" (normal incidence) and TIR elsewhere, so no
/// input gives NaN.
///
/// ```
/// use glam::DVec3;
/// use scanline::internals::{refract, Refraction};
/// // Air into glass at 45°.
/// let v = DVec3::new(-1.0, 1.0, 0.0).normalize();
/// let Refraction::Transmitted { dir, .. } = refract(DVec3::Y, v, 1.0 / 1.5) else { panic!() };
/// let sin_r = dir.x;
/// assert!((sin_r - (45f64.to_radians().sin() / 1.5)).abs() < 1e-12);
/// // Glass into air beyond the critical angle (41.8°): total reflection.
/// let v = DVec3::new(-0.8, 0.6, 0.0);
/// assert_eq!(refract(DVec3::Y, v, 1.5), Refraction::Total);
/// ```
#[must_use]
pub fn refract(n: DVec3, v: DVec3, eta: f64) -> Refraction {
    let cos_i = n.dot(v).clamp(0.0, 1.0);
    if eta == 1.0 {
        return Refraction::Transmitted {
            dir: -v,
            cos_t: cos_i,
        };
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    if !(eta > 0.0 && eta.is_finite()) {
        return if sin2_i == 0.0 {
            Refraction::Transmitted {
                dir: -n,
                cos_t: 1.0,
            }
        } else {
            Refraction::Total
        };
    }
    // η² may overflow to infinity: then TIR unless at normal incidence.
    let sin2_t = if sin2_i == 0.0 {
        0.0
    } else {
        eta * eta * sin2_i
    };
    if sin2_t.is_nan() || sin2_t > 1.0 {
        return Refraction::Total;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let t = n * (eta * cos_i - cos_t) - v * eta;
    match t.try_normalize() {
        Some(dir) => Refraction::Transmitted { dir, cos_t },
        None => Refraction::Transmitted { dir: -n, cos_t },
    }
}

/// I = (1 − k_t)·I_reflect + k_t·I_trans per channel, in f64, in exactly
/// that form: for colours in [0, 1], k_t = 0 returns `reflect` and k_t = 1
/// returns `trans`, bit for bit.
///
/// ```
/// use scanline::internals::blend;
/// let (r, t) = ([0.2, 0.4, 0.6], [1.0, 0.5, 0.0]);
/// assert_eq!(blend(r, 0.0, t), r);
/// assert_eq!(blend(r, 1.0, t), t);
/// assert_eq!(blend(r, 0.5, t), [0.6, 0.45, 0.3]);
/// ```
#[inline]
#[must_use]
pub fn blend(reflect: [f32; 3], kt: f64, trans: [f32; 3]) -> [f32; 3] {
    std::array::from_fn(|k| ((1.0 - kt) * f64::from(reflect[k]) + kt * f64::from(trans[k])) as f32)
}

/// The colour a transparent surface filters light with: its effective
/// diffuse colour (k_d·S_d) scaled so its largest channel is 1; white for
/// a surface without diffuse colour. A grey pane does not tint (its k_t
/// alone dims the light); a red one passes red and cuts green and blue.
///
/// ```
/// use glam::DVec3;
/// use scanline::internals::tint;
/// assert_eq!(tint(DVec3::new(0.8, 0.4, 0.2)), DVec3::new(1.0, 0.5, 0.25));
/// assert_eq!(tint(DVec3::splat(0.3)), DVec3::ONE);
/// assert_eq!(tint(DVec3::ZERO), DVec3::ONE);
/// ```
#[must_use]
pub fn tint(diffuse: DVec3) -> DVec3 {
    let m = diffuse.max_element();
    if m > 0.0 && m.is_finite() {
        (diffuse / m).clamp(DVec3::ZERO, DVec3::ONE)
    } else {
        DVec3::ONE
    }
}

/// A transparent object's optical values, resolved once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Optics {
    /// k_t in (0, 1] (0 for opaque objects, which never make fragments).
    pub kt: f64,
    /// η of the material.
    pub ior: f64,
    /// Thin-shell thickness.
    pub thickness: Option<f64>,
    /// [`tint`] of its diffuse colour.
    pub tint: DVec3,
    /// The rank of (k_t, η, thickness, tint) among the scene's objects,
    /// ordered by value: the content tie-break of the sort.
    pub rank: u32,
}

impl Optics {
    /// The optics of each object, ranked by value (see [`Optics::rank`]).
    pub fn ranked(mut optics: Vec<Optics>) -> Vec<Optics> {
        let key = |o: &Optics| {
            [
                o.kt.to_bits(),
                o.ior.to_bits(),
                o.thickness.map_or(0, |t| t.to_bits() | 1 << 63),
                o.tint.x.to_bits(),
                o.tint.y.to_bits(),
                o.tint.z.to_bits(),
            ]
        };
        let mut keys: Vec<_> = optics.iter().map(key).collect();
        keys.sort_unstable();
        keys.dedup();
        for o in &mut optics {
            o.rank = keys.binary_search(&key(o)).unwrap_or(0) as u32;
        }
        optics
    }
}
