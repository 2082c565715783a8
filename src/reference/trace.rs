//! Tracing one sample: the visible surface, its shading with the exact
//! normal and exact shadow rays, and transparent surfaces followed exactly
//! (Snell's law at every interface).
//!
//! **Visibility.** A camera ray (and every ray continuing from it through
//! glass) sees the nearest surface that is drawn: a front face, or a back
//! face of a two-sided object, whose view depth is within [near, far] (the
//! rasterizer clips there, so clipped surfaces are not seen through glass
//! either). Back faces of one-sided objects are not there at all (culled).
//!
//! **Shading** at a hit: the shading normal N (exact for primitives,
//! interpolated for meshes), flipped on a back face; V the unit vector
//! back along the ray (toward the eye for a camera ray; for a surface seen
//! through glass, back along the refracted path the light takes to the
//! eye: the rasterizer shades every layer with the straight direction to
//! the eye, which is its approximation of this). Then, as in the
//! rasterizer's shadow mode,
//! `I_reflect = clamp(k_a·I_a + Σ_plain term + Σ_shadowed mask·tint·term, 0, 1)`
//! with each term the model's [`contribution`] and each mask by exact
//! shadow rays (module `lights`).
//!
//! **Transparency** (the model of module `transparency`, traced exactly):
//! a surface with k_t > 0 shows I = (1 − k_t)·I_reflect + k_t·I_trans in
//! f64. I_trans is what the transmitted ray sees:
//!
//! - η_i/η_r = medium_ior/ior entering through a front face, ior/medium_ior
//!   leaving through a back face (of a two-sided object); with `thickness`
//!   always medium/ior (both interfaces of the shell are in one surface);
//! - ior = medium_ior: the ray goes straight on, unbent and unshifted;
//! - total internal reflection ((η_i/η_r)·sin θ_i > 1): no transmitted
//!   part, I_trans = I_reflect (the reflected part takes the full weight;
//!   internal reflections are not followed, as in the rasterizer);
//! - otherwise the refracted direction T by Snell's law, from the hit: the
//!   next surface it reaches is refracted again in its turn (a two-sided
//!   solid is a lens: entering at its front, leaving at its back; a
//!   one-sided solid's back faces are culled, so its glass runs on to the
//!   surface behind, as the rasterizer takes it);
//! - `thickness` h: the ray crosses the thin shell along T for
//!   h / cos θ_r and leaves in its original direction, shifted sideways;
//!   if it meets a surface inside the shell, that surface is what it sees
//!   along T;
//! - a ray that meets nothing sees the background.
//!
//! After [`MAX_INTERFACES`] transparent surfaces on one path the rest is
//! treated as total reflection (a bound for pathological scenes; the
//! rasterizer keeps 16 layers a pixel).
//!
//! What it does not do: choose sample positions or average samples
//! (module `reference`).

use glam::DVec3;

use crate::light::contribution;

use super::camera::{PixelRays, Ray};
use super::lights::{ExactLight, Lit};
use super::world::{Body, Hit, World};

/// The most transparent surfaces followed along one path.
pub const MAX_INTERFACES: u32 = 32;

/// Snell's law, the same definition as `transparency::refract`: `n` the
/// unit normal on the incident side, `v` the unit vector back toward
/// where the ray came from, `eta` = η_i/η_r. Returns the unit transmitted
/// direction and cos θ_r, or `None` for total internal reflection.
/// cos θ_i = N·V is clamped to [0, 1]; η = 1 gives −V exactly; η not
/// finite or not > 0 passes only normal incidence (along −N).
#[must_use]
pub fn snell(n: DVec3, v: DVec3, eta: f64) -> Option<(DVec3, f64)> {
    let cos_i = n.dot(v).clamp(0.0, 1.0);
    if eta == 1.0 {
        return Some((-v, cos_i));
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    if !(eta > 0.0 && eta.is_finite()) {
        return (sin2_i == 0.0).then_some((-n, 1.0));
    }
    let sin2_t = if sin2_i == 0.0 {
        0.0
    } else {
        eta * eta * sin2_i
    };
    if sin2_t.is_nan() || sin2_t > 1.0 {
        return None; // total internal reflection (or an overflow to ∞)
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let t = n * (eta * cos_i - cos_t) - v * eta;
    Some((t.try_normalize().unwrap_or(-n), cos_t))
}

/// What one sample sees.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Linear colour in [0, 1].
    pub color: DVec3,
    /// 1/w of the nearest opaque surface on the straight camera ray, 0 if
    /// none.
    pub depth: f64,
    /// Per shadow-casting light (scene order): the light reaching that
    /// opaque surface; [`Lit::DARK`] where there is none.
    pub lit: Vec<Lit>,
}

/// Everything a ray needs: the world, the lights, the camera's clipping,
/// the background and the medium.
#[derive(Debug, Clone)]
pub struct Tracer {
    /// The bodies.
    pub world: World,
    /// The lights, in scene order.
    pub lights: Vec<ExactLight>,
    /// The camera's rays.
    pub rays: PixelRays,
    /// The background, clamped to [0, 1].
    pub background: DVec3,
    /// η of the surrounding medium.
    pub medium_ior: f64,
}

impl Tracer {
    /// How many lights cast shadows.
    #[must_use]
    pub fn shadowed(&self) -> usize {
        self.lights.iter().filter(|l| l.casts).count()
    }

    /// The sample at screen position (`sx`, `sy`) in pixels.
    #[must_use]
    pub fn sample(&self, sx: f64, sy: f64) -> Sample {
        let ray = self.rays.ray(sx, sy);
        let mut lit = vec![Lit::DARK; self.shadowed()];
        let Some(hit) = self
            .world
            .first(&ray, 0.0, f64::INFINITY, self.visible(&ray))
        else {
            return Sample {
                color: self.background,
                depth: 0.0,
                lit,
            };
        };
        let body = &self.world.bodies[hit.body];
        if body.kt <= 0.0 {
            let color = self.surface(&ray, &hit, MAX_INTERFACES, Some(&mut lit));
            return Sample {
                color,
                depth: 1.0 / hit.t,
                lit,
            };
        }
        let color = self.surface(&ray, &hit, MAX_INTERFACES, None);
        // The z-buffer holds the nearest opaque surface behind the glass,
        // on the straight ray: the masks are its.
        let visible = self.visible(&ray);
        let opaque = self.world.first(&ray, 0.0, f64::INFINITY, |b, h| {
            b.kt <= 0.0 && visible(b, h)
        });
        let depth = match opaque {
            Some(o) => {
                let (n, front) = facing(&o, ray.dir);
                self.lights_at(&o, n, front, &mut lit);
                1.0 / o.t
            }
            None => 0.0,
        };
        Sample { color, depth, lit }
    }

    /// The filter of what a camera-path ray sees (see the module docs).
    fn visible(&self, ray: &Ray) -> impl Fn(&Body, &Hit) -> bool + '_ {
        let dir = ray.dir;
        move |b: &Body, h: &Hit| {
            (b.two_sided || !h.back(dir)) && self.rays.in_range(self.rays.depth_of(h.point))
        }
    }

    /// What the ray from `origin` along unit `dir` sees beyond `eps`.
    fn radiance(&self, origin: DVec3, dir: DVec3, budget: u32) -> DVec3 {
        let ray = Ray { origin, dir };
        match self
            .world
            .first(&ray, self.world.eps, f64::INFINITY, self.visible(&ray))
        {
            Some(hit) => self.surface(&ray, &hit, budget, None),
            None => self.background,
        }
    }

    /// The colour of a visible hit: I_reflect, blended with what lies
    /// behind for a transparent surface. `lit` receives the shadow-casting
    /// lights' masks at the hit, when asked for.
    fn surface(&self, ray: &Ray, hit: &Hit, budget: u32, lit: Option<&mut [Lit]>) -> DVec3 {
        let body = &self.world.bodies[hit.body];
        let (n, front) = facing(hit, ray.dir);
        let Some(d) = ray.dir.try_normalize() else {
            return self.background;
        };
        let v = -d;
        let reflect = self.reflect(hit, body, n, v, front, lit);
        if body.kt <= 0.0 {
            return reflect;
        }
        let arrival = Arrival { n, d, front };
        let trans = self.transmitted(hit, body, &arrival, reflect, budget);
        reflect * (1.0 - body.kt) + trans * body.kt
    }

    /// I_reflect = clamp(base + Σ mask·tint·term) at a hit with unit
    /// normal `n` (facing the viewer) and view vector `v`.
    fn reflect(
        &self,
        hit: &Hit,
        body: &Body,
        n: DVec3,
        v: DVec3,
        front: bool,
        mut lit: Option<&mut [Lit]>,
    ) -> DVec3 {
        let c = &body.coeffs;
        let p = hit.point;
        let mut sum = c.ambient;
        let mut slot = 0;
        for light in &self.lights {
            let term = if c.has_diffuse || c.has_specular {
                contribution(&light.model, c, p, n, v)
            } else {
                DVec3::ZERO
            };
            if !light.casts {
                sum += term;
                continue;
            }
            let wanted = lit.is_some();
            if term != DVec3::ZERO || wanted {
                let l = light.lit(&self.world, p, n, hit.body, front);
                sum += term * l.mask * l.tint;
                if let Some(out) = lit.as_deref_mut() {
                    out[slot] = l;
                }
            }
            slot += 1;
        }
        sum.clamp(DVec3::ZERO, DVec3::ONE)
    }

    /// Writes the shadow-casting lights' masks at an opaque hit.
    fn lights_at(&self, hit: &Hit, n: DVec3, front: bool, out: &mut [Lit]) {
        let casting = self.lights.iter().filter(|l| l.casts);
        for (slot, light) in out.iter_mut().zip(casting) {
            *slot = light.lit(&self.world, hit.point, n, hit.body, front);
        }
    }

    /// I_trans at a transparent hit (see the module docs), the ray arriving
    /// as `arrival` says.
    fn transmitted(
        &self,
        hit: &Hit,
        body: &Body,
        arrival: &Arrival,
        reflect: DVec3,
        budget: u32,
    ) -> DVec3 {
        let Arrival { n, d, front } = *arrival;
        if budget == 0 {
            return reflect;
        }
        let next = budget - 1;
        let p = hit.point;
        if body.ior == self.medium_ior {
            return self.radiance(p, d, next);
        }
        let eta = if body.thickness.is_none() && !front {
            body.ior / self.medium_ior
        } else {
            self.medium_ior / body.ior
        };
        let Some((t_dir, cos_t)) = snell(n, -d, eta) else {
            return reflect;
        };
        let Some(h) = body.thickness else {
            return self.radiance(p, t_dir, next);
        };
        // The thin shell: across it along T, then on along d, unless a
        // surface is met inside it.
        let across = h / cos_t.max(1e-9);
        let inside = Ray {
            origin: p,
            dir: t_dir,
        };
        if self
            .world
            .first(&inside, self.world.eps, across, self.visible(&inside))
            .is_some()
        {
            return self.radiance(p, t_dir, next);
        }
        self.radiance(inside.at(across), d, next)
    }
}

/// How a ray arrives at a surface.
#[derive(Debug, Clone, Copy)]
struct Arrival {
    /// The unit shading normal facing the ray.
    n: DVec3,
    /// The ray's unit direction.
    d: DVec3,
    /// Whether it meets the front face.
    front: bool,
}

/// The hit's shading normal turned to face the ray (flipped on a back
/// face), and whether it is a front hit.
fn facing(hit: &Hit, dir: DVec3) -> (DVec3, bool) {
    if hit.back(dir) {
        (-hit.normal, false)
    } else {
        (hit.normal, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transparency::{refract, Refraction};

    #[test]
    fn snell_agrees_with_the_rasterizers_definition() {
        let mut s = 0x5851_f42d_4c95_7f2du64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let etas = [
            1.0,
            1.0 / 1.5,
            1.5,
            1.33,
            0.5,
            2.4,
            0.0,
            f64::INFINITY,
            f64::NAN,
            1e300,
        ];
        for k in 0..5000 {
            let theta = rnd() * std::f64::consts::FRAC_PI_2 * 1.05;
            let phi = rnd() * std::f64::consts::TAU;
            let v = DVec3::new(
                libm::sin(theta) * libm::cos(phi),
                libm::cos(theta),
                libm::sin(theta) * libm::sin(phi),
            );
            let eta = etas[k % etas.len()];
            let mine = snell(DVec3::Y, v, eta);
            match refract(DVec3::Y, v, eta) {
                Refraction::Total => assert!(mine.is_none(), "θ {theta} η {eta}"),
                Refraction::Transmitted { dir, cos_t } => {
                    let (d, c) = mine.expect("transmitted");
                    assert!(d.distance(dir) < 1e-12 && (c - cos_t).abs() < 1e-12);
                    // Snell: the tangential parts keep η_i·sin θ_i = η_r·sin θ_r.
                    if eta.is_finite() && eta > 0.0 {
                        let sin_i = (1.0 - v.y * v.y).max(0.0).sqrt();
                        let sin_t = (1.0 - d.y * d.y).max(0.0).sqrt();
                        if v.y >= 0.0 {
                            assert!((eta * sin_i - sin_t).abs() < 1e-9, "θ {theta} η {eta}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn snell_critical_angle() {
        let at = |deg: f64| {
            let r = deg.to_radians();
            DVec3::new(-libm::sin(r), libm::cos(r), 0.0)
        };
        let critical = libm::asin(1.0 / 1.5).to_degrees();
        assert!(snell(DVec3::Y, at(critical - 1e-6), 1.5).is_some());
        assert!(snell(DVec3::Y, at(critical + 1e-6), 1.5).is_none());
        assert_eq!(snell(DVec3::Y, DVec3::Y, 1.5), Some((DVec3::NEG_Y, 1.0)));
    }
}
