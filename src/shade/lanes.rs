//! Phong shading four pixels at a time: the illumination model evaluated
//! on lanes of four f64 values (structure of arrays, one lane a pixel), so
//! the compiler turns each operation into packed SIMD (two SSE2 registers
//! on baseline x86-64, NEON on aarch64) without shuffles.
//!
//! **The same bits as one pixel at a time.** Every lane runs exactly the
//! scalar formula of module `light` ([`Lamps::illuminate`] and
//! [`clamp_rgb`]): the same IEEE operations (add, subtract, multiply,
//! divide, square root, compare) in the same order, with the scalar
//! code's branches turned into per-lane selects between values both
//! computed. Nothing here fuses a multiply-add or takes an approximate
//! reciprocal, and no lane depends on another, so a pixel's colour does
//! not depend on which pixels share its batch. Light kinds the lanes do
//! not know (spot, area) and non-integer specular exponents are evaluated
//! per lane by the scalar code itself.
//!
//! What it does not do: interpolate (the span does), depth-test, or the
//! shadow mode's split terms.

use std::array;
use std::ops::{Add, Div, Mul, Sub};

use glam::DVec3;
use wide::{f64x4, CmpGt, CmpLe, CmpLt};

use crate::light::{Coefficients, Emitter, Lamp, Lamps, ShadingLight};

/// Pixels per batch.
pub(crate) const LANES: usize = 4;

/// Four f64 lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct F4(f64x4);

/// A lane mask: all bits set where true, none where false (what packed
/// compares produce, so selects are bitwise and/or).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct M4(f64x4);

macro_rules! lanewise {
    ($tr:ident, $f:ident) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                F4($tr::$f(self.0, o.0))
            }
        }
    };
}
lanewise!(Add, add);
lanewise!(Sub, sub);
lanewise!(Mul, mul);
lanewise!(Div, div);

impl F4 {
    #[inline(always)]
    pub(crate) fn splat(v: f64) -> F4 {
        F4(f64x4::splat(v))
    }

    #[inline(always)]
    fn lane(self, k: usize) -> f64 {
        self.0.to_array()[k]
    }

    #[inline(always)]
    fn sqrt(self) -> F4 {
        F4(self.0.sqrt())
    }

    /// `f64::min` per lane (NaN in one operand gives the other).
    #[inline(always)]
    fn min(self, o: F4) -> F4 {
        F4(self.0.min(o.0))
    }

    /// `f64::max` per lane (NaN in one operand gives the other).
    #[inline(always)]
    fn max(self, o: F4) -> F4 {
        F4(self.0.max(o.0))
    }

    #[inline(always)]
    fn gt(self, o: F4) -> M4 {
        M4(self.0.cmp_gt(o.0))
    }

    #[inline(always)]
    fn le(self, o: F4) -> M4 {
        M4(self.0.cmp_le(o.0))
    }

    #[inline(always)]
    fn lt(self, o: F4) -> M4 {
        M4(self.0.cmp_lt(o.0))
    }

    /// `f(lane)` for each lane, one at a time (the scalar fallbacks).
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F4 {
        F4(f64x4::new(self.0.to_array().map(f)))
    }
}

impl M4 {
    #[inline(always)]
    fn and(self, o: M4) -> M4 {
        M4(self.0 & o.0)
    }

    /// `a` where set, else `b` (bitwise: exactly one of the two values).
    #[inline(always)]
    fn select(self, a: F4, b: F4) -> F4 {
        F4(self.0.blend(a.0, b.0))
    }

    #[inline(always)]
    fn select3(self, a: V4, b: V4) -> V4 {
        V4 {
            x: self.select(a.x, b.x),
            y: self.select(a.y, b.y),
            z: self.select(a.z, b.z),
        }
    }

    #[inline(always)]
    fn any(self) -> bool {
        self.0.any()
    }

    /// Set where unset.
    #[inline(always)]
    fn not(self) -> M4 {
        M4(!self.0)
    }
}

/// Four 3-vectors, component by component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct V4 {
    pub x: F4,
    pub y: F4,
    pub z: F4,
}

impl V4 {
    #[inline(always)]
    pub(crate) fn splat(v: DVec3) -> V4 {
        V4 {
            x: F4::splat(v.x),
            y: F4::splat(v.y),
            z: F4::splat(v.z),
        }
    }

    /// Lane `k` as a vector.
    #[inline(always)]
    pub(crate) fn lane(&self, k: usize) -> DVec3 {
        DVec3::new(self.x.lane(k), self.y.lane(k), self.z.lane(k))
    }

    /// Each lane's vector narrowed to f32 (`DVec3::as_vec3`).
    #[inline(always)]
    fn narrow(self) -> [[f32; 3]; LANES] {
        let (a, b, c) = (
            self.x.0.to_array(),
            self.y.0.to_array(),
            self.z.0.to_array(),
        );
        array::from_fn(|k| [a[k] as f32, b[k] as f32, c[k] as f32])
    }

    /// Four vectors into lanes.
    #[inline(always)]
    fn from_lanes(v: [DVec3; LANES]) -> V4 {
        V4 {
            x: F4(f64x4::new(v.map(|v| v.x))),
            y: F4(f64x4::new(v.map(|v| v.y))),
            z: F4(f64x4::new(v.map(|v| v.z))),
        }
    }

    /// glam's `dot`: (x·x′ + y·y′) + z·z′.
    #[inline(always)]
    fn dot(self, o: V4) -> F4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    fn add(self, o: V4) -> V4 {
        V4 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }

    #[inline(always)]
    fn sub(self, o: V4) -> V4 {
        V4 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }

    /// `-v`: every component's sign flipped (as glam's `Neg`, zeros too).
    #[inline(always)]
    fn neg(self) -> V4 {
        let sign = f64x4::splat(-0.0);
        V4 {
            x: F4(self.x.0 ^ sign),
            y: F4(self.y.0 ^ sign),
            z: F4(self.z.0 ^ sign),
        }
    }

    /// Component-wise product.
    #[inline(always)]
    fn mul(self, o: V4) -> V4 {
        V4 {
            x: self.x * o.x,
            y: self.y * o.y,
            z: self.z * o.z,
        }
    }

    #[inline(always)]
    fn scale(self, f: F4) -> V4 {
        V4 {
            x: self.x * f,
            y: self.y * f,
            z: self.z * f,
        }
    }

    #[inline(always)]
    fn div(self, f: F4) -> V4 {
        V4 {
            x: self.x / f,
            y: self.y / f,
            z: self.z / f,
        }
    }

    /// `light::unit`: v·(1/‖v‖) where ‖v‖² is positive and finite.
    #[inline(always)]
    fn unit(self) -> (V4, M4) {
        let len2 = self.dot(self);
        let ok = len2
            .gt(F4::splat(0.0))
            .and(len2.lt(F4::splat(f64::INFINITY)));
        // Lanes that fail compute garbage that is never selected.
        (self.scale(F4::splat(1.0) / len2.sqrt()), ok)
    }
}

/// The specular exponent as the lanes evaluate it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Power {
    /// s = 0: x^0 = 1.
    One,
    /// An integer 1..=64: exact repeated squaring, as `light::spec_pow`.
    Int(u32),
    /// Anything else: `libm::pow` per lane.
    Real(f64),
}

impl Power {
    fn of(s: f64) -> Power {
        if s == 0.0 {
            Power::One
        } else if s <= 64.0 && f64::from(s as u32) == s {
            Power::Int(s as u32)
        } else {
            Power::Real(s)
        }
    }

    /// `light::spec_pow(x, s)` per lane.
    #[inline(always)]
    fn pow(self, x: F4) -> F4 {
        let positive = x.gt(F4::splat(0.0));
        let v = match self {
            Power::One => return F4::splat(1.0),
            Power::Int(mut n) => {
                let (mut base, mut acc) = (x, F4::splat(1.0));
                while n > 0 {
                    if n & 1 == 1 {
                        acc = acc * base;
                    }
                    base = base * base;
                    n >>= 1;
                }
                acc
            }
            Power::Real(s) => x.map(|v| if v > 0.0 { libm::pow(v, s) } else { 0.0 }),
        };
        positive.select(v, F4::splat(0.0))
    }
}

/// Four pixels to shade: interpolated world positions and normals (the
/// normals already turned to the viewer's side, not unit), gathered one
/// pixel at a time, stored component by component (x of every lane, then
/// y, then z) as the lanes load them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Batch {
    p: [[f64; LANES]; 3],
    n: [[f64; LANES]; 3],
}

/// Colours of four pixels: `ShadeContext::phong_color` per lane, the same
/// bits. `face_normal` stands in where an interpolated normal vanishes.
///
/// `SPECULAR` is the plan's decision for the object (`c.has_specular`,
/// chosen once per span by the caller): the instance without it has no
/// halfway vector, no power and no specular code at all, rather than a
/// branch on the option per batch.
#[inline(always)]
pub(crate) fn phong4<const SPECULAR: bool>(
    lamps: &Lamps,
    lights: &[ShadingLight],
    c: &Coefficients,
    eye: DVec3,
    face_normal: DVec3,
    batch: &Batch,
) -> [[f32; 3]; LANES] {
    debug_assert_eq!(SPECULAR, c.has_specular);
    let i = illuminate4::<SPECULAR>(lamps, lights, c, batch.at_pixels(eye, face_normal));
    // clamp_rgb: clamp to [0, 1], then narrow.
    let (zero, one) = (F4::splat(0.0), F4::splat(1.0));
    let clamp = |x: F4| x.max(zero).min(one);
    V4 {
        x: clamp(i.x),
        y: clamp(i.y),
        z: clamp(i.z),
    }
    .narrow()
}

/// `Lamps::illuminate` per lane at points `p` with unit normals `n` and
/// unit directions to the eye `v`: ambient plus every light's term, in
/// the lights' order, not clamped.
#[inline(always)]
fn illuminate4<const SPECULAR: bool>(
    lamps: &Lamps,
    lights: &[ShadingLight],
    c: &Coefficients,
    pnv: (V4, V4, V4),
) -> V4 {
    let mut i = V4::splat(c.ambient);
    if !(c.has_diffuse || SPECULAR) {
        return i;
    }
    let power = Power::of(c.shininess);
    for k in 0..lamps.lamps().len() {
        i = i.add(term4::<SPECULAR>(lamps, lights, c, power, k, pnv));
    }
    i
}

/// `Lamps::term` per lane: light `k`'s contribution. Spot and area
/// lights (`Lamp::Other`) per lane by the scalar code.
#[inline(always)]
fn term4<const SPECULAR: bool>(
    lamps: &Lamps,
    lights: &[ShadingLight],
    c: &Coefficients,
    power: Power,
    k: usize,
    (p, n, v): (V4, V4, V4),
) -> V4 {
    match lamps.lamps()[k] {
        Lamp::Directional {
            to_light,
            intensity,
        } => {
            let l = V4::splat(to_light);
            reflect4::<SPECULAR>(c, power, l, V4::splat(intensity), n, v, None)
        }
        Lamp::Point {
            position,
            attenuation,
            intensity,
        } => {
            let to = V4::splat(position).sub(p);
            let d = to.dot(to).sqrt();
            let ok = d.gt(F4::splat(0.0)).and(d.lt(F4::splat(f64::INFINITY)));
            let l = to.div(d);
            // No attenuation (f = 1): I_L as it is, the same bits.
            let il = match attenuation {
                Some(a) => {
                    let [a0, a1, a2] = a.map(F4::splat);
                    let denom = a0 + d * (a1 + d * a2);
                    let one = F4::splat(1.0);
                    let f = denom.le(one).select(one, one / denom);
                    V4::splat(intensity).scale(f)
                }
                None => V4::splat(intensity),
            };
            reflect4::<SPECULAR>(c, power, l, il, n, v, Some(ok))
        }
        Lamp::Other(i) => match &lights[i].emitter {
            Emitter::Area {
                emitters,
                attenuation,
                normal,
            } => {
                let il = lights[i].intensity / emitters.len() as f64;
                area4::<SPECULAR>(c, power, (emitters, *attenuation, *normal), il, (p, n, v))
            }
            _ => V4::from_lanes(array::from_fn(|lane| {
                let (pl, nl, vl) = (p.lane(lane), n.lane(lane), v.lane(lane));
                lamps.term(k, lights, c, pl, nl, vl)
            })),
        },
    }
}

/// `light::area_contribution` per lane: the sum over the point emitters
/// (each of intensity `il`, I_L over their count) in their order, an
/// emitter adding zero where the scalar code skips it (behind a one-sided
/// rectangle, on the point, or not lighting it), which leaves the sum's
/// bits as they are (the sum starts at +0 and no term is negative).
#[inline(always)]
fn area4<const SPECULAR: bool>(
    c: &Coefficients,
    power: Power,
    (emitters, attenuation, normal): (&[DVec3], [f64; 3], Option<DVec3>),
    il: DVec3,
    (p, n, v): (V4, V4, V4),
) -> V4 {
    let mut sum = V4::splat(DVec3::ZERO);
    let il = V4::splat(il);
    let [a0, a1, a2] = attenuation.map(F4::splat);
    let attenuated = !crate::light::unattenuated(attenuation);
    let (zero, one) = (F4::splat(0.0), F4::splat(1.0));
    for &e in emitters {
        let e = V4::splat(e);
        let to = e.sub(p);
        let d = to.dot(to).sqrt();
        let mut ok = d.gt(zero).and(d.lt(F4::splat(f64::INFINITY)));
        if let Some(nrm) = normal {
            // Skipped where (p − e)·N ≤ 0: behind the emitting side.
            ok = ok.and(p.sub(e).dot(V4::splat(nrm)).le(zero).not());
        }
        if !ok.any() {
            continue;
        }
        let l = to.div(d);
        let li = if attenuated {
            let denom = a0 + d * (a1 + d * a2);
            il.scale(denom.le(one).select(one, one / denom))
        } else {
            il
        };
        sum = sum.add(reflect4::<SPECULAR>(c, power, l, li, n, v, Some(ok)));
    }
    sum
}

/// The shadow mode's Phong pixels, four at a time: per lane the span's
/// unit normal (`face_normal` where the interpolated one vanishes) and
/// view vector, then `ShadeContext::split_illuminate`, the same bits.
/// Returns per lane the base (ambient plus the lights that cast no
/// shadow, not clamped) and the unit normal, narrowed to f32, and writes
/// shadow-casting light j's term into `terms[j]`.
#[inline(always)]
pub(crate) fn split4<const SPECULAR: bool>(
    ctx: &crate::shade::ShadeContext,
    c: &Coefficients,
    face_normal: DVec3,
    batch: &Batch,
    terms: &mut [[[f32; 3]; LANES]],
) -> [[[f32; 3]; LANES]; 2] {
    let (p, n, v) = batch.at_pixels(ctx.eye, face_normal);
    let mut base = V4::splat(c.ambient);
    for t in terms.iter_mut() {
        *t = [[0.0; 3]; LANES];
    }
    if c.has_diffuse || SPECULAR {
        let power = Power::of(c.shininess);
        for (k, slot) in ctx.shadow_slot.iter().enumerate() {
            let term = term4::<SPECULAR>(&ctx.lamps, &ctx.lights, c, power, k, (p, n, v));
            match slot {
                Some(j) => terms[*j] = term.narrow(),
                None => base = base.add(term),
            }
        }
    }
    [base.narrow(), n.narrow()]
}

/// Four vertices' Gouraud colours: `ShadeContext::vertex_attrs` in the
/// colour mode per lane, the same bits. `p` are world positions, `n` the
/// transformed normals (not unit; a vanishing one lights as zero, as
/// `normalize_or_zero`). Returns the front colours, clamped to [0, 1],
/// and for a two-sided object the back face's (the normal negated, the
/// direction to the eye kept).
#[inline]
pub(crate) fn gouraud4(
    lamps: &Lamps,
    lights: &[ShadingLight],
    c: &Coefficients,
    eye: DVec3,
    (p, n): ([DVec3; LANES], [DVec3; LANES]),
    two_sided: bool,
) -> [[[f64; 3]; LANES]; 2] {
    let p = V4::from_lanes(p);
    let zero = V4::splat(DVec3::ZERO);
    let (nu, ok) = V4::from_lanes(n).unit();
    let n = ok.select3(nu, zero);
    let (vu, ok) = V4::splat(eye).sub(p).unit();
    let v = ok.select3(vu, n);
    let side = |n: V4| {
        let i = if c.has_specular {
            illuminate4::<true>(lamps, lights, c, (p, n, v))
        } else {
            illuminate4::<false>(lamps, lights, c, (p, n, v))
        };
        // glam's `clamp(ZERO, ONE)`: max with 0, then min with 1.
        let (lo, hi) = (F4::splat(0.0), F4::splat(1.0));
        let [r, g, b] = [i.x, i.y, i.z].map(|x| x.max(lo).min(hi).0.to_array());
        array::from_fn(|k| [r[k], g[k], b[k]])
    };
    let front = side(n);
    let back = if two_sided { side(n.neg()) } else { front };
    [front, back]
}

/// `light::reflect` per lane: k_d·max(0, N·L) + k_s·max(0, N·H)^s, times
/// the incident intensity; 0 where N·L ≤ [`crate::light::GRAZING`] or
/// `valid` is unset. The specular half only in the `SPECULAR` instance.
#[inline(always)]
fn reflect4<const SPECULAR: bool>(
    c: &Coefficients,
    power: Power,
    l: V4,
    il: V4,
    n: V4,
    v: V4,
    valid: Option<M4>,
) -> V4 {
    let ndotl = n.dot(l);
    let mut lit = ndotl.gt(F4::splat(crate::light::GRAZING));
    if let Some(ok) = valid {
        lit = lit.and(ok);
    }
    let zero = V4::splat(DVec3::ZERO);
    if !lit.any() {
        return zero;
    }
    let mut term = zero;
    if c.has_diffuse {
        let m = ndotl.min(F4::splat(1.0));
        term = term.add(V4::splat(c.diffuse).scale(m));
    }
    if SPECULAR {
        let (h, ok) = l.add(v).unit();
        let ndoth = n.dot(h).max(F4::splat(0.0)).min(F4::splat(1.0));
        let spec = V4::splat(c.specular).scale(power.pow(ndoth));
        term = ok.select3(term.add(spec), term);
    }
    lit.select3(il.mul(term), zero)
}

impl Batch {
    /// The batch in lanes as a Phong pixel sees it: its points, unit
    /// normals (`face_normal` where the interpolated one vanishes) and
    /// unit directions to the eye (the normal where the point is the eye),
    /// as `ShadeContext::phong_color` makes them.
    #[inline(always)]
    fn at_pixels(&self, eye: DVec3, face_normal: DVec3) -> (V4, V4, V4) {
        let lanes = |c: &[[f64; LANES]; 3]| V4 {
            x: F4(f64x4::new(c[0])),
            y: F4(f64x4::new(c[1])),
            z: F4(f64x4::new(c[2])),
        };
        let p = lanes(&self.p);
        let (nu, ok) = lanes(&self.n).unit();
        let n = ok.select3(nu, V4::splat(face_normal));
        let (vu, ok) = V4::splat(eye).sub(p).unit();
        (p, n, ok.select3(vu, n))
    }

    /// An empty batch.
    pub(crate) fn new() -> Batch {
        Batch {
            p: [[0.0; LANES]; 3],
            n: [[0.0; LANES]; 3],
        }
    }

    /// Puts pixel `k`'s position and normal.
    #[inline(always)]
    pub(crate) fn set(&mut self, k: usize, p: DVec3, n: DVec3) {
        for (c, (pc, nc)) in p.to_array().into_iter().zip(n.to_array()).enumerate() {
            self.p[c][k] = pc;
            self.n[c][k] = nc;
        }
    }

    /// Fills lanes `from..` with lane 0 (a partial batch's unused lanes).
    #[inline(always)]
    pub(crate) fn pad(&mut self, from: usize) {
        for k in from..LANES {
            for c in 0..3 {
                self.p[c][k] = self.p[c][0];
                self.n[c][k] = self.n[c][0];
            }
        }
    }

    /// Pixel `k`'s position.
    #[cfg(test)]
    fn p(&self, k: usize) -> DVec3 {
        DVec3::new(self.p[0][k], self.p[1][k], self.p[2][k])
    }

    /// Pixel `k`'s normal.
    #[cfg(test)]
    fn n(&self, k: usize) -> DVec3 {
        DVec3::new(self.n[0][k], self.n[1][k], self.n[2][k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::{Emitter, ShadingLight};
    use crate::scene::Material;
    use crate::shade::ShadeContext;

    use crate::testing::xorshift_star as rng;

    /// The lights the lane tests shade with: an attenuated point light,
    /// a directional light, a spot light, a one-sided attenuated
    /// rectangle just above the points (some of them behind it), an
    /// unattenuated segment and an unattenuated point light among the
    /// points.
    fn test_lights() -> Vec<ShadingLight> {
        vec![
            ShadingLight {
                emitter: Emitter::Point {
                    position: DVec3::new(3.0, 5.0, 4.0),
                    attenuation: [1.0, 0.1, 0.01],
                },
                intensity: DVec3::new(1.0, 0.95, 0.9),
            },
            ShadingLight {
                emitter: Emitter::Directional {
                    to_light: DVec3::new(-1.0, 0.6, 0.4).normalize(),
                },
                intensity: DVec3::new(0.25, 0.3, 0.45),
            },
            ShadingLight::resolve(&crate::scene::Light {
                kind: crate::scene::LightKind::Spot {
                    position: DVec3::new(0.0, 4.0, 0.0),
                    direction: DVec3::new(0.0, -1.0, 0.0),
                    cone: 40.0,
                    falloff: 2.0,
                },
                ..crate::scene::Light::point(DVec3::ZERO)
            })
            .unwrap(),
            // Area lights: a one-sided, attenuated rectangle just above
            // the points (some of them behind it) and an unattenuated
            // segment.
            ShadingLight::resolve(&crate::scene::Light {
                kind: crate::scene::LightKind::Area {
                    position: DVec3::new(0.5, 0.6, 0.0),
                    u: DVec3::new(1.5, 0.0, 0.0),
                    v: Some(DVec3::new(0.0, 0.0, -1.0)),
                    samples: [3, 2],
                },
                attenuation: [1.0, 0.3, 0.2],
                ..crate::scene::Light::point(DVec3::ZERO)
            })
            .unwrap(),
            ShadingLight::resolve(&crate::scene::Light {
                kind: crate::scene::LightKind::Area {
                    position: DVec3::new(-1.0, 2.0, 1.0),
                    u: DVec3::new(0.0, 0.0, 2.0),
                    v: None,
                    samples: [4, 1],
                },
                ..crate::scene::Light::point(DVec3::ZERO)
            })
            .unwrap(),
            // Unattenuated (f = 1): a point on it is lit by nothing.
            ShadingLight {
                emitter: Emitter::Point {
                    position: DVec3::new(1.0, 0.5, 0.0),
                    attenuation: [1.0, 0.0, 0.0],
                },
                intensity: DVec3::splat(0.5),
            },
        ]
    }

    #[test]
    fn four_lanes_give_the_scalar_bits() {
        let lights = test_lights();
        let eye = DVec3::new(0.0, 2.0, 6.0);
        let ctx = ShadeContext::new(
            lights.clone(),
            eye,
            crate::scene::Shading::Phong,
            vec![None; 6],
            0,
        );
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for shininess in [0.0, 1.0, 24.0, 48.0, 64.0, 7.5, 200.0] {
            let mut m = Material::new("m");
            m.ka = DVec3::splat(0.3);
            m.kd = DVec3::new(0.8, 0.12, 0.1);
            m.ks = DVec3::splat(0.6);
            m.shininess = shininess;
            let c = Coefficients::new(&m, DVec3::splat(0.25));
            for _ in 0..500 {
                let mut b = Batch::new();
                for lane in 0..LANES {
                    let p = DVec3::new(
                        rng(&mut state) * 4.0 - 2.0,
                        rng(&mut state),
                        rng(&mut state) * 2.0 - 1.0,
                    );
                    // Some normals vanish (the face normal stands in),
                    // some point away from every light.
                    let n = if lane == 3 && rng(&mut state) < 0.2 {
                        DVec3::ZERO
                    } else {
                        DVec3::new(
                            rng(&mut state) - 0.5,
                            rng(&mut state) - 0.3,
                            rng(&mut state) - 0.5,
                        ) * 3.0
                    };
                    b.set(lane, p, n);
                }
                let face = DVec3::Y;
                let got = if c.has_specular {
                    phong4::<true>(&ctx.lamps, &ctx.lights, &c, eye, face, &b)
                } else {
                    phong4::<false>(&ctx.lamps, &ctx.lights, &c, eye, face, &b)
                };
                for (lane, got) in got.iter().enumerate() {
                    let want = ctx.phong_color(&c, b.p(lane), b.n(lane), face);
                    assert_eq!(
                        got.map(f32::to_bits),
                        want.map(f32::to_bits),
                        "s = {shininess}, lane {lane}"
                    );
                }
            }
        }
    }

    #[test]
    fn four_vertices_give_the_scalar_gouraud_bits() {
        let lights = test_lights();
        let eye = DVec3::new(0.5, 1.5, 5.0);
        let ctx = ShadeContext::new(
            lights,
            eye,
            crate::scene::Shading::Gouraud,
            vec![None; 6],
            0,
        );
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        for (shininess, ks, kd) in [
            (32.0, 0.7, 0.8),
            (5.0, 0.0, 0.6),
            (9.5, 0.4, 0.0),
            (1.0, 2.0, 3.0),
        ] {
            let mut m = Material::new("m");
            m.ka = DVec3::splat(0.2);
            m.kd = DVec3::new(kd, kd * 0.5, kd * 0.25);
            m.ks = DVec3::splat(ks);
            m.shininess = shininess;
            let c = Coefficients::new(&m, DVec3::splat(0.3));
            for two_sided in [false, true] {
                for round in 0..400 {
                    let mut p = [DVec3::ZERO; LANES];
                    let mut n = [DVec3::ZERO; LANES];
                    for lane in 0..LANES {
                        p[lane] = DVec3::new(
                            rng(&mut state) * 4.0 - 2.0,
                            rng(&mut state) * 2.0,
                            rng(&mut state) * 2.0 - 1.0,
                        );
                        // Some normals vanish, some points sit on the eye
                        // or a light, some normals are tiny or huge.
                        let u = rng(&mut state);
                        n[lane] = DVec3::new(
                            rng(&mut state) - 0.5,
                            rng(&mut state) - 0.5,
                            rng(&mut state) - 0.5,
                        ) * if u < 0.5 { 3.0 } else { 1e-160 };
                        if u < 0.05 {
                            n[lane] = DVec3::ZERO;
                        } else if u < 0.08 {
                            p[lane] = eye;
                        } else if u < 0.1 {
                            p[lane] = DVec3::new(1.0, 0.5, 0.0);
                        }
                    }
                    let got = gouraud4(&ctx.lamps, &ctx.lights, &c, eye, (p, n), two_sided);
                    for lane in 0..LANES {
                        let mut want = [0.0; 6];
                        let unit_n = n[lane].normalize_or_zero();
                        let na = ctx.vertex_attr_count(two_sided);
                        ctx.vertex_attrs(&c, p[lane], unit_n, two_sided, &mut want[..na]);
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(
                            bits(&got[0][lane]),
                            bits(&want[..3]),
                            "front, round {round} lane {lane}"
                        );
                        if two_sided {
                            assert_eq!(
                                bits(&got[1][lane]),
                                bits(&want[3..]),
                                "back, round {round} lane {lane}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn four_split_pixels_give_the_scalar_bits() {
        let lights = test_lights();
        let eye = DVec3::new(0.0, 2.0, 6.0);
        // The point light, the spot light and the rectangle cast shadows
        // (slots 1, 0 and 2); the directional light, the segment and the
        // unattenuated point light go into the base.
        let ctx = ShadeContext::new(
            lights,
            eye,
            crate::scene::Shading::Phong,
            vec![Some(1), None, Some(0), Some(2), None, None],
            3,
        );
        let mut state = 0x51_7CC1_B727_220Au64;
        for (shininess, ks) in [(24.0, 0.6), (7.5, 0.6), (16.0, 0.0)] {
            let mut m = Material::new("m");
            m.ka = DVec3::splat(0.3);
            m.kd = DVec3::new(0.8, 0.12, 0.1);
            m.ks = DVec3::splat(ks);
            m.shininess = shininess;
            let c = Coefficients::new(&m, DVec3::splat(0.25));
            for _ in 0..500 {
                let mut b = Batch::new();
                for lane in 0..LANES {
                    let p = DVec3::new(
                        rng(&mut state) * 4.0 - 2.0,
                        rng(&mut state),
                        rng(&mut state) * 2.0 - 1.0,
                    );
                    let p = if rng(&mut state) < 0.05 { eye } else { p };
                    let n = if rng(&mut state) < 0.1 {
                        DVec3::ZERO
                    } else {
                        DVec3::new(
                            rng(&mut state) - 0.5,
                            rng(&mut state) - 0.3,
                            rng(&mut state) - 0.5,
                        ) * 3.0
                    };
                    b.set(lane, p, n);
                }
                let face = DVec3::Y;
                let mut terms = [[[0.0f32; 3]; LANES]; 3];
                let [base, normal] = if c.has_specular {
                    split4::<true>(&ctx, &c, face, &b, &mut terms)
                } else {
                    split4::<false>(&ctx, &c, face, &b, &mut terms)
                };
                for lane in 0..LANES {
                    let n = b.n(lane).try_normalize().unwrap_or(face);
                    let v = (eye - b.p(lane)).try_normalize().unwrap_or(n);
                    let mut want = [DVec3::ZERO; 3];
                    let want_base = ctx.split_illuminate(&c, b.p(lane), n, v, &mut want);
                    let bits = |v: DVec3| v.as_vec3().to_array().map(f32::to_bits);
                    let got = |v: [f32; 3]| v.map(f32::to_bits);
                    assert_eq!(got(base[lane]), bits(want_base), "base, lane {lane}");
                    assert_eq!(got(normal[lane]), bits(n), "normal, lane {lane}");
                    for j in 0..3 {
                        assert_eq!(got(terms[j][lane]), bits(want[j]), "term {j}, lane {lane}");
                    }
                }
            }
        }
    }
}
