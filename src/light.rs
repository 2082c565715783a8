//! The classic illumination model as pure functions.
//!
//! ```text
//! I = k_a·I_a + Σ_i f(d_i)·I_Li·[ k_d·max(0, N·L_i) + k_s·max(0, N·H_i)^s ]
//! ```
//! with H = (L + V)/‖L + V‖ (local viewer), no specular where N·L ≤ 0, and
//! f(d) = min(1, 1/(a0 + a1·d + a2·d²)) for point lights, 1 for directional
//! ones. Everything is per RGB channel in f64; the coefficients are the
//! effective ones of [`Material`] (colour vectors already multiplied in).
//!
//! What it does not do: decide *where* the model is evaluated (module
//! `shade`), clamp to the displayable range (the caller does), or shadows.
//!
//! Stability: a light exactly on the surface point (d = 0) or exactly
//! opposite the viewer (L + V = 0) has no direction or no halfway vector;
//! such a term is left out rather than normalising a zero vector. Dot
//! products are clamped to [0, 1]. `pow` goes through `libm` (integer
//! exponents up to 64 by exact repeated squaring, which is platform
//! independent too), so results are the same bits on every platform.

use std::sync::Arc;

use glam::DVec3;

use crate::scene::{Light, LightKind, Material};

/// A light resolved for shading: direction normalised once.
#[derive(Debug, Clone, PartialEq)]
pub enum Emitter {
    /// A point source.
    Point {
        /// World position.
        position: DVec3,
        /// a0, a1, a2.
        attenuation: [f64; 3],
    },
    /// A source at infinity; `to_light` is the unit vector toward it.
    Directional {
        /// Unit vector from any surface point toward the light.
        to_light: DVec3,
    },
    /// A spot light (Warn's model).
    Spot {
        /// World position.
        position: DVec3,
        /// a0, a1, a2.
        attenuation: [f64; 3],
        /// Unit axis D the light points along.
        axis: DVec3,
        /// cos θ_c: points with −L·D below it are outside the cone.
        cos_cone: f64,
        /// Exponent p of max(0, −L·D)^p.
        falloff: f64,
    },
    /// A distributed source: point emitters of intensity I_L / count each.
    Area {
        /// The emitters' positions (cell centres).
        emitters: Arc<[DVec3]>,
        /// a0, a1, a2, for each emitter.
        attenuation: [f64; 3],
        /// For a rectangle, the unit normal of the side it emits to.
        normal: Option<DVec3>,
    },
}

/// A light ready for shading.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadingLight {
    /// Where the light is.
    pub emitter: Emitter,
    /// I_L per channel (for an area light, of all its emitters together).
    pub intensity: DVec3,
}

impl ShadingLight {
    /// Resolves a scene light. Returns `None` for a light that cannot light
    /// anything (zero intensity) or has no direction.
    #[must_use]
    pub fn resolve(light: &Light) -> Option<Self> {
        if light.intensity == DVec3::ZERO {
            return None;
        }
        let emitter = match &light.kind {
            LightKind::Point { position } => Emitter::Point {
                position: *position,
                attenuation: light.attenuation,
            },
            LightKind::Directional { direction } => Emitter::Directional {
                to_light: (-*direction).try_normalize()?,
            },
            LightKind::Spot {
                position,
                direction,
                cone,
                falloff,
            } => Emitter::Spot {
                position: *position,
                attenuation: light.attenuation,
                axis: direction.try_normalize()?,
                cos_cone: libm::cos(cone.to_radians()),
                falloff: *falloff,
            },
            LightKind::Area {
                position,
                u,
                v,
                samples,
            } => Emitter::Area {
                emitters: LightKind::area_emitters(*position, *u, *v, *samples).into(),
                attenuation: light.attenuation,
                normal: v.and_then(|v| u.cross(v).try_normalize()),
            },
        };
        Some(ShadingLight {
            emitter,
            intensity: light.intensity,
        })
    }

    /// Unit vector from `p` toward the light and the factor f(d)·I_L (times
    /// the spot factor), or `None` where the light has no direction at `p`
    /// (a point light at p) or does not reach it (outside a spot's cone).
    /// For an area light, `None`: use [`contribution`], which sums its
    /// emitters.
    #[inline(always)]
    #[must_use]
    pub fn incidence(&self, p: DVec3) -> Option<(DVec3, DVec3)> {
        match &self.emitter {
            Emitter::Point {
                position,
                attenuation,
            } => point_incidence(*position, *attenuation, self.intensity, p),
            Emitter::Directional { to_light } => Some((*to_light, self.intensity)),
            Emitter::Spot {
                position,
                attenuation,
                axis,
                cos_cone,
                falloff,
            } => {
                let (l, il) = point_incidence(*position, *attenuation, self.intensity, p)?;
                let s = -l.dot(*axis);
                if s < *cos_cone || s <= 0.0 {
                    return None;
                }
                Some((l, il * spec_pow(s.min(1.0), *falloff)))
            }
            Emitter::Area { .. } => None,
        }
    }
}

#[inline(always)]
fn point_incidence(
    position: DVec3,
    attenuation: [f64; 3],
    intensity: DVec3,
    p: DVec3,
) -> Option<(DVec3, DVec3)> {
    let to = position - p;
    let d = to.length();
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    if unattenuated(attenuation) {
        // f(d) = 1 exactly: I_L·1 is I_L, the same bits without the
        // polynomial.
        return Some((to / d, intensity));
    }
    Some((to / d, intensity * attenuate(attenuation, d)))
}

/// Whether f(d) = 1 at every finite distance, so that attenuation can be
/// left out: a1 = a2 = 0 and a0 ≤ 1 (then a0 + a1·d + a2·d² = a0 ≤ 1 and
/// [`attenuate`] gives exactly 1). The renderer and its plan both decide
/// with this.
///
/// ```
/// use scanline::internals::unattenuated;
/// assert!(unattenuated([1.0, 0.0, 0.0]));
/// assert!(!unattenuated([1.0, 0.0, 0.01]));
/// assert!(!unattenuated([2.0, 0.0, 0.0])); // a constant 1/2
/// ```
#[inline]
#[must_use]
pub fn unattenuated(a: [f64; 3]) -> bool {
    a[1] == 0.0 && a[2] == 0.0 && a[0] <= 1.0
}

/// f(d) = min(1, 1/(a0 + a1·d + a2·d²)). A zero denominator (possible only
/// at d = 0 with a0 = 0) gives 1.
///
/// ```
/// use scanline::internals::attenuate;
/// assert!((attenuate([1.0, 0.0, 1.0], 3.0) - 0.1).abs() < 1e-15);
/// assert_eq!(attenuate([0.0, 0.0, 1.0], 0.5), 1.0);
/// ```
#[inline]
#[must_use]
pub fn attenuate(a: [f64; 3], d: f64) -> f64 {
    let denom = a[0] + d * (a[1] + d * a[2]);
    if denom <= 1.0 {
        1.0
    } else {
        1.0 / denom
    }
}

/// x^s for x in [0, 1], s ≥ 0: exact repeated squaring for integer s ≤ 64,
/// `libm::pow` otherwise. 0^0 = 1.
#[inline]
#[must_use]
pub fn spec_pow(x: f64, s: f64) -> f64 {
    if s == 0.0 {
        return 1.0;
    }
    if x <= 0.0 {
        return 0.0;
    }
    // 0 < s ≤ 64 here, so the cast is exact exactly when s is an integer
    // (no call to `trunc`, which is a library call on baseline x86-64).
    if s <= 64.0 && f64::from(s as u32) == s {
        let mut n = s as u32;
        let mut base = x;
        let mut acc = 1.0;
        while n > 0 {
            if n & 1 == 1 {
                acc *= base;
            }
            base *= base;
            n >>= 1;
        }
        acc
    } else {
        libm::pow(x, s)
    }
}

/// A material's effective coefficients, with what can be left out decided
/// once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// k_a·S_d·I_a: the ambient term, the same everywhere.
    pub ambient: DVec3,
    /// k_d·S_d.
    pub diffuse: DVec3,
    /// k_s·S_s.
    pub specular: DVec3,
    /// s.
    pub shininess: f64,
    /// Whether the specular term is evaluated at all (k_s ≠ 0).
    pub has_specular: bool,
    /// Whether the diffuse term is evaluated at all (k_d ≠ 0).
    pub has_diffuse: bool,
}

impl Coefficients {
    /// The coefficients of `material` under ambient light `ambient`.
    #[must_use]
    pub fn new(material: &Material, ambient: DVec3) -> Self {
        let specular = material.specular();
        let diffuse = material.diffuse();
        Coefficients {
            ambient: material.ambient() * ambient,
            diffuse,
            specular,
            shininess: material.shininess,
            has_specular: specular != DVec3::ZERO,
            has_diffuse: diffuse != DVec3::ZERO,
        }
    }
}

/// One light's diffuse and specular contribution at a point, before any
/// shadow factor: f(d)·I_L·[k_d·max(0, N·L) + k_s·max(0, N·H)^s].
///
/// `n` and `v` are unit vectors (normal, toward the eye).
#[inline(always)]
#[must_use]
pub fn contribution(light: &ShadingLight, c: &Coefficients, p: DVec3, n: DVec3, v: DVec3) -> DVec3 {
    if let Emitter::Area {
        emitters,
        attenuation,
        normal,
    } = &light.emitter
    {
        return area_contribution(light.intensity, emitters, *attenuation, *normal, c, p, n, v);
    }
    match light.incidence(p) {
        Some((l, il)) => reflect(c, l, il, n, v),
        None => DVec3::ZERO,
    }
}

/// N·L at or below which a surface is unlit: 0 up to the rounding of a
/// light lying in the surface's plane. A wall rotated into place has
/// normals and positions off by ~1e-16 (`cos 90°` in f64), so a light in
/// its plane gave N·L of ±1e-16 and, where positive, a full specular
/// highlight (N·H need not be small when N·L is); 1e-9 is far above that
/// rounding and far below anything visible (a diffuse term of 1e-9).
pub const GRAZING: f64 = 1e-9;

/// An area light's contribution: the sum over its point emitters, each of
/// intensity I_L / count (out of line: it is a loop of its own).
#[inline(never)]
#[expect(
    clippy::too_many_arguments,
    reason = "the area light's fields and the shading point, passed apart so the common light kinds stay inline"
)]
fn area_contribution(
    intensity: DVec3,
    emitters: &[DVec3],
    attenuation: [f64; 3],
    normal: Option<DVec3>,
    c: &Coefficients,
    p: DVec3,
    n: DVec3,
    v: DVec3,
) -> DVec3 {
    let il = intensity / emitters.len() as f64;
    let mut sum = DVec3::ZERO;
    for e in emitters {
        if normal.is_some_and(|nrm| (p - *e).dot(nrm) <= 0.0) {
            continue; // behind a one-sided rectangle
        }
        if let Some((l, i)) = point_incidence(*e, attenuation, il, p) {
            sum += reflect(c, l, i, n, v);
        }
    }
    sum
}

/// k_d·max(0, N·L) + k_s·max(0, N·H)^s, times the incident intensity;
/// nothing where N·L ≤ [`GRAZING`].
#[inline(always)]
fn reflect(c: &Coefficients, l: DVec3, il: DVec3, n: DVec3, v: DVec3) -> DVec3 {
    let ndotl = n.dot(l);
    if ndotl <= GRAZING {
        return DVec3::ZERO;
    }
    let mut term = DVec3::ZERO;
    if c.has_diffuse {
        term += c.diffuse * ndotl.min(1.0);
    }
    if c.has_specular {
        if let Some(h) = unit(l + v) {
            let ndoth = n.dot(h).clamp(0.0, 1.0);
            term += c.specular * spec_pow(ndoth, c.shininess);
        }
    }
    il * term
}

/// Unit `v`, or `None` where it has no direction (zero, not finite):
/// `v · (1/‖v‖)`, the same bits as glam's `try_normalize`, with its
/// validity tested on ‖v‖² directly.
#[inline(always)]
#[must_use]
pub(crate) fn unit(v: DVec3) -> Option<DVec3> {
    let len2 = v.dot(v);
    if len2 > 0.0 && len2 < f64::INFINITY {
        Some(v * (1.0 / len2.sqrt()))
    } else {
        None
    }
}

/// A light as the per-pixel paths evaluate it: the two common kinds
/// flattened (no `Arc`, no option), every other kind by its index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Lamp {
    /// A directional light: the unit vector toward it and I_L.
    Directional { to_light: DVec3, intensity: DVec3 },
    /// A point light: position, a0, a1, a2 (`None` where f(d) = 1 at
    /// every distance, [`unattenuated`]) and I_L.
    Point {
        position: DVec3,
        attenuation: Option<[f64; 3]>,
        intensity: DVec3,
    },
    /// Any other kind: its index among the lights.
    Other(usize),
}

/// The lights of a scene flattened for the per-pixel paths (Phong, the
/// shadow mode's terms): the same model, term for term and operation for
/// operation, as [`contribution`], with the common point and directional
/// lights inline.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Lamps {
    lamps: Vec<Lamp>,
}

impl Lamps {
    /// The lamps of `lights`, in the same order.
    #[must_use]
    pub fn new(lights: &[ShadingLight]) -> Self {
        let lamps = lights
            .iter()
            .enumerate()
            .map(|(k, l)| match l.emitter {
                Emitter::Directional { to_light } => Lamp::Directional {
                    to_light,
                    intensity: l.intensity,
                },
                Emitter::Point {
                    position,
                    attenuation,
                } => Lamp::Point {
                    position,
                    attenuation: (!unattenuated(attenuation)).then_some(attenuation),
                    intensity: l.intensity,
                },
                _ => Lamp::Other(k),
            })
            .collect();
        Lamps { lamps }
    }

    /// The lamps, in the lights' order.
    #[must_use]
    pub(crate) fn lamps(&self) -> &[Lamp] {
        &self.lamps
    }

    /// Light `k`'s contribution at `p` ([`contribution`] of `lights[k]`,
    /// the same bits).
    #[inline(always)]
    #[must_use]
    pub fn term(
        &self,
        k: usize,
        lights: &[ShadingLight],
        c: &Coefficients,
        p: DVec3,
        n: DVec3,
        v: DVec3,
    ) -> DVec3 {
        match self.lamps[k] {
            Lamp::Directional {
                to_light,
                intensity,
            } => reflect(c, to_light, intensity, n, v),
            Lamp::Point {
                position,
                attenuation,
                intensity,
            } => {
                let to = position - p;
                let d = to.length();
                if d > 0.0 && d < f64::INFINITY {
                    let il = match attenuation {
                        Some(a) => intensity * attenuate(a, d),
                        None => intensity,
                    };
                    reflect(c, to / d, il, n, v)
                } else {
                    DVec3::ZERO
                }
            }
            Lamp::Other(k) => contribution(&lights[k], c, p, n, v),
        }
    }

    /// The full model at a point, as [`illuminate`] (the same bits).
    #[inline(always)]
    #[must_use]
    pub fn illuminate(
        &self,
        lights: &[ShadingLight],
        c: &Coefficients,
        p: DVec3,
        n: DVec3,
        v: DVec3,
    ) -> DVec3 {
        let mut i = c.ambient;
        if c.has_diffuse || c.has_specular {
            for k in 0..self.lamps.len() {
                i += self.term(k, lights, c, p, n, v);
            }
        }
        i
    }
}

/// The full model at a point: ambient plus every light's contribution.
/// Not clamped.
///
/// ```
/// use glam::DVec3;
/// use scanline::internals::{illuminate, Coefficients, ShadingLight, Emitter};
/// use scanline::Material;
/// let mut m = Material::new("m");
/// m.kd = DVec3::splat(0.8);
/// let c = Coefficients::new(&m, DVec3::ZERO);
/// let light = ShadingLight { emitter: Emitter::Directional { to_light: DVec3::Y }, intensity: DVec3::ONE };
/// let i = illuminate(&[light], &c, DVec3::ZERO, DVec3::Y, DVec3::Y);
/// assert_eq!(i, DVec3::splat(0.8));
/// ```
#[inline]
#[must_use]
pub fn illuminate(
    lights: &[ShadingLight],
    c: &Coefficients,
    p: DVec3,
    n: DVec3,
    v: DVec3,
) -> DVec3 {
    let mut i = c.ambient;
    if c.has_diffuse || c.has_specular {
        for light in lights {
            i += contribution(light, c, p, n, v);
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coeffs(kd: f64, ks: f64, s: f64) -> Coefficients {
        let mut m = Material::new("t");
        m.kd = DVec3::splat(kd);
        m.ks = DVec3::splat(ks);
        m.shininess = s;
        Coefficients::new(&m, DVec3::ZERO)
    }

    fn dir_light(to: DVec3) -> ShadingLight {
        ShadingLight {
            emitter: Emitter::Directional {
                to_light: to.normalize(),
            },
            intensity: DVec3::ONE,
        }
    }

    #[test]
    fn lambert_normal_incidence() {
        let c = coeffs(0.8, 0.0, 1.0);
        let i = illuminate(&[dir_light(DVec3::Y)], &c, DVec3::ZERO, DVec3::Y, DVec3::Y);
        assert_eq!(i, DVec3::splat(0.8));
    }

    #[test]
    fn lambert_sixty_degrees() {
        let c = coeffs(0.8, 0.0, 1.0);
        let l = DVec3::new(libm::sin(60f64.to_radians()), 0.5, 0.0);
        let i = illuminate(&[dir_light(l)], &c, DVec3::ZERO, DVec3::Y, DVec3::Y);
        assert!((i.x - 0.4).abs() < 1e-15, "{i}");
    }

    #[test]
    fn attenuation_numbers() {
        assert!((attenuate([1.0, 0.0, 1.0], 3.0) - 0.1).abs() < 1e-16);
        assert_eq!(attenuate([0.0, 0.0, 1.0], 0.5), 1.0);
        assert_eq!(attenuate([0.0, 0.0, 1.0], 0.0), 1.0);
    }

    #[test]
    fn specular_at_halfway_is_ks_for_any_exponent() {
        for s in [0.0, 1.0, 7.0, 32.0, 100.5, 1e6] {
            let c = coeffs(0.0, 0.5, s);
            // L = V = N → H = N.
            let i = illuminate(&[dir_light(DVec3::Y)], &c, DVec3::ZERO, DVec3::Y, DVec3::Y);
            assert_eq!(i, DVec3::splat(0.5), "s = {s}");
        }
    }

    #[test]
    fn no_specular_behind_surface() {
        let c = coeffs(0.0, 1.0, 1.0);
        let i = illuminate(
            &[dir_light(-DVec3::Y)],
            &c,
            DVec3::ZERO,
            DVec3::Y,
            -DVec3::Y,
        );
        assert_eq!(i, DVec3::ZERO);
    }

    #[test]
    fn light_on_the_surface_is_defined() {
        let c = coeffs(1.0, 1.0, 10.0);
        let light = ShadingLight {
            emitter: Emitter::Point {
                position: DVec3::ZERO,
                attenuation: [0.0, 0.0, 1.0],
            },
            intensity: DVec3::ONE,
        };
        let i = illuminate(&[light], &c, DVec3::ZERO, DVec3::Y, DVec3::Y);
        assert!(i.is_finite());
        assert_eq!(i, DVec3::ZERO);
    }

    #[test]
    fn light_opposite_viewer_has_no_halfway_vector() {
        let c = coeffs(0.0, 1.0, 1.0);
        let l = DVec3::new(1.0, 0.0, 0.0);
        let i = illuminate(
            &[dir_light(l)],
            &c,
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 0.0),
            -l,
        );
        assert!(i.is_finite());
    }

    #[test]
    fn spec_pow_matches_libm() {
        for s in [1.0, 2.0, 3.0, 16.0, 33.0, 64.0] {
            for x in [0.1, 0.5, 0.9, 0.999] {
                let a = spec_pow(x, s);
                let b = libm::pow(x, s);
                assert!(
                    (a - b).abs() <= 1e-14 * b.max(1e-300),
                    "{x}^{s}: {a} vs {b}"
                );
            }
        }
        assert_eq!(spec_pow(0.0, 0.0), 1.0);
        assert_eq!(spec_pow(0.0, 5.0), 0.0);
    }
}
