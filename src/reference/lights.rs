//! The lights for the reference: the model's lights (module `light`), an
//! area light as a dense grid of point emitters, and exact shadow rays for
//! the lights that cast shadows.
//!
//! The illumination terms are the model's own pure functions
//! ([`contribution`](crate::light::contribution) with
//! [`ShadingLight`]): Lambert, halfway-vector specular, attenuation
//! clamped at 1, Warn's spot factor. An area light is resolved with
//! `samples` replaced by the reference's grid (`area_grid` × `area_grid`
//! cell centres of the rectangle, or `area_grid` along a segment; at least
//! 32), each emitter of intensity I_L / count, exactly as the rasterizer
//! splits its own (coarser) grid: the light's `samples` are ignored.
//!
//! **Masks** follow the rasterizer's definition (module `shadow`), with
//! exact visibility in place of depth-map look-ups: for one emitter, the
//! fraction of light reaching the point p with unit shading normal N
//! (turned to face the viewer) is 0 where the emitter cannot light p (no
//! direction to it, N·L ≤ 0, outside a spot's cone −L·D < cos θ_c, behind a
//! one-sided rectangle), else the product of k_t over the transparent
//! surfaces the straight segment from p to the emitter crosses (0 if it
//! crosses an opaque one; for a directional light the ray to infinity).
//! A light's mask is the mean over its emitters; its tint is
//! Σ(k_t·tint products) / Σ(k_t products), 1 where no light gets through.
//! Shadow rays are not refracted. Bias, PCF, map sizes and the light
//! views' fitting do not exist here.
//!
//! What it does not do: combine masks with terms (module `trace`).

use std::sync::Arc;

use glam::DVec3;

use crate::light::{Emitter, ShadingLight};
use crate::scene::{Light, LightKind};

use super::world::World;

/// Where a light's shadow rays go.
#[derive(Debug, Clone, PartialEq)]
enum Source {
    Point(DVec3),
    Directional(DVec3),
    Spot {
        position: DVec3,
        axis: DVec3,
        cos_cone: f64,
    },
    Area {
        points: Arc<[DVec3]>,
        normal: Option<DVec3>,
    },
}

/// A scene light for the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactLight {
    /// Its index in the scene's `[[lights]]`.
    pub index: usize,
    /// The model's light (an area light with the reference's grid).
    pub model: ShadingLight,
    /// Whether it casts shadows.
    pub casts: bool,
    source: Source,
}

/// How much of a light reaches a point: the mask and the tint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lit {
    /// Fraction in [0, 1].
    pub mask: f64,
    /// The colour the light arrives with (1 without tinted glass).
    pub tint: DVec3,
}

impl Lit {
    /// Nothing arrives (and nothing tints).
    pub const DARK: Lit = Lit {
        mask: 0.0,
        tint: DVec3::ONE,
    };
}

/// The reference's lights of a (validated, exposed) scene: every light
/// that can light anything, in scene order, area lights with `grid` per
/// side.
#[must_use]
pub fn resolve(lights: &[Light], grid: u32) -> Vec<ExactLight> {
    lights
        .iter()
        .enumerate()
        .filter_map(|(index, light)| {
            let mut dense = light.clone();
            if let LightKind::Area { v, samples, .. } = &mut dense.kind {
                *samples = [grid, if v.is_some() { grid } else { 1 }];
            }
            let model = ShadingLight::resolve(&dense)?;
            let source = match &model.emitter {
                Emitter::Point { position, .. } => Source::Point(*position),
                Emitter::Directional { to_light } => Source::Directional(*to_light),
                Emitter::Spot {
                    position,
                    axis,
                    cos_cone,
                    ..
                } => Source::Spot {
                    position: *position,
                    axis: *axis,
                    cos_cone: *cos_cone,
                },
                Emitter::Area {
                    emitters, normal, ..
                } => Source::Area {
                    points: emitters.clone(),
                    normal: *normal,
                },
            };
            Some(ExactLight {
                index,
                model,
                casts: light.shadow.enabled,
                source,
            })
        })
        .collect()
}

impl ExactLight {
    /// The light reaching `p` (unit shading normal `n`, facing the
    /// viewer) on body `body` (`front` when seen from outside), by exact
    /// shadow rays.
    #[must_use]
    pub fn lit(&self, world: &World, p: DVec3, n: DVec3, body: usize, front: bool) -> Lit {
        let skip = (body, front);
        let (t, rgb) = match &self.source {
            Source::Point(e) => toward(world, p, n, *e, None, None, skip),
            Source::Spot {
                position,
                axis,
                cos_cone,
            } => toward(world, p, n, *position, None, Some((*axis, *cos_cone)), skip),
            Source::Directional(l) => {
                if n.dot(*l) <= 0.0 {
                    (0.0, DVec3::ZERO)
                } else {
                    world.transmission(p, *l, f64::INFINITY, skip)
                }
            }
            Source::Area { points, normal } => {
                let w = 1.0 / points.len().max(1) as f64;
                let (mut t, mut rgb) = (0.0, DVec3::ZERO);
                for e in points.iter() {
                    let (te, ce) = toward(world, p, n, *e, *normal, None, skip);
                    t += w * te;
                    rgb += ce * w;
                }
                (t, rgb)
            }
        };
        Lit {
            mask: t.clamp(0.0, 1.0),
            tint: if t > 0.0 {
                (rgb / t).clamp(DVec3::ZERO, DVec3::ONE)
            } else {
                DVec3::ONE
            },
        }
    }
}

/// One point emitter at `e` seen from `p` with normal `n`: (k_t product,
/// k_t·tint product) along the segment, or (0, 0) where it cannot light p.
fn toward(
    world: &World,
    p: DVec3,
    n: DVec3,
    e: DVec3,
    one_sided: Option<DVec3>,
    spot: Option<(DVec3, f64)>,
    skip: (usize, bool),
) -> (f64, DVec3) {
    let to = e - p;
    let d = to.length();
    let Some(l) = to.try_normalize() else {
        return (0.0, DVec3::ZERO); // the light is at p: no direction
    };
    if one_sided.is_some_and(|nr| l.dot(nr) >= 0.0) {
        return (0.0, DVec3::ZERO); // behind the emitting side
    }
    if spot.is_some_and(|(axis, cos_cone)| -l.dot(axis) < cos_cone) {
        return (0.0, DVec3::ZERO); // outside the cone
    }
    if n.dot(l) <= 0.0 {
        return (0.0, DVec3::ZERO); // facing away
    }
    world.transmission(p, l, d - world.eps, skip)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, Object, Scene, Shape};

    fn floor_and_blocker() -> World {
        let mut scene = Scene::default_scene();
        scene.materials = vec![Material::new("m")];
        let floor = Object::new(Shape::Plane { size: [10.0, 10.0] }, 0);
        // A half plane over x < 0 at height 1.
        let mut blocker = Object::new(Shape::Plane { size: [4.0, 4.0] }, 0);
        blocker.translate = DVec3::new(-2.0, 1.0, 0.0);
        scene.objects = vec![floor, blocker];
        World::new(&scene)
    }

    fn area(samples: [u32; 2]) -> Light {
        let mut l = Light::point(DVec3::ZERO);
        l.kind = LightKind::Area {
            position: DVec3::new(0.0, 2.0, 0.0),
            u: DVec3::new(1.0, 0.0, 0.0),
            v: Some(DVec3::new(0.0, 0.0, -1.0)),
            samples,
        };
        l.shadow.enabled = true;
        l
    }

    #[test]
    fn area_grid_replaces_samples() {
        let lights = resolve(&[area([2, 3])], 32);
        let Emitter::Area {
            emitters, normal, ..
        } = &lights[0].model.emitter
        else {
            panic!("not an area light");
        };
        assert_eq!(emitters.len(), 32 * 32);
        // u × v = X × −Z = +Y... emitting upward; the tests below flip it.
        assert!(normal.unwrap().distance(DVec3::Y) < 1e-15);
    }

    #[test]
    fn penumbra_centre_sees_half_the_light() {
        // Rectangle at y = 2 over x ∈ [−½, ½], emitting down (u × v = −Y);
        // the blocker at y = 1 covers x < 0: from (0, 0, 0) the segment to an
        // emitter at x = e crosses y = 1 at x = e/2, blocked iff e < 0: half
        // of the grid, which has no emitter at e = 0.
        let mut l = area([1, 1]);
        if let LightKind::Area { v, .. } = &mut l.kind {
            *v = Some(DVec3::new(0.0, 0.0, 1.0));
        }
        let lights = resolve(&[l], 32);
        let world = floor_and_blocker();
        let lit = lights[0].lit(&world, DVec3::ZERO, DVec3::Y, 0, true);
        assert_eq!(lit.mask, 0.5);
        assert_eq!(lit.tint, DVec3::ONE);
        // Far to the right: fully lit; far to the left: fully shadowed.
        assert_eq!(
            lights[0]
                .lit(&world, DVec3::new(3.0, 0.0, 0.0), DVec3::Y, 0, true)
                .mask,
            1.0
        );
        assert_eq!(
            lights[0]
                .lit(&world, DVec3::new(-1.0, 0.0, 0.0), DVec3::Y, 0, true)
                .mask,
            0.0
        );
        // Facing away: 0 whatever the geometry.
        assert_eq!(
            lights[0]
                .lit(&world, DVec3::new(3.0, 0.0, 0.0), DVec3::NEG_Y, 0, true)
                .mask,
            0.0
        );
    }

    #[test]
    fn a_rectangle_does_not_light_behind_itself() {
        // The upward-emitting rectangle cannot light the floor below it.
        let lights = resolve(&[area([1, 1])], 32);
        let world = floor_and_blocker();
        assert_eq!(
            lights[0].lit(&world, DVec3::new(3.0, 0.0, 0.0), DVec3::Y, 0, true),
            Lit::DARK
        );
    }

    #[test]
    fn spot_cone_and_light_on_the_surface() {
        let mut l = Light::point(DVec3::ZERO);
        l.kind = LightKind::Spot {
            position: DVec3::new(5.0, 2.0, 0.0),
            direction: DVec3::NEG_Y,
            cone: 45.0,
            falloff: 1.0,
        };
        let lights = resolve(&[l, Light::point(DVec3::new(3.0, 0.0, 0.0))], 32);
        let world = floor_and_blocker();
        // 45° cone from height 2: lit within radius 2 of (5, 0, 0).
        let at =
            |x: f64, k: usize| lights[k].lit(&world, DVec3::new(x, 0.0, 0.0), DVec3::Y, 0, true);
        assert_eq!(at(6.9, 0).mask, 1.0);
        assert_eq!(at(7.1, 0).mask, 0.0);
        // A point light exactly on the receiver: no direction, dark, no NaN.
        assert_eq!(at(3.0, 1), Lit::DARK);
    }
}
