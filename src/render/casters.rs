//! Whether a shadow-casting light has anything to cast: before the shadow
//! pass, each light's receivers (the objects the camera may see that the
//! light reaches) and its possible casters are compared, conservatively.
//! When no object can cast a shadow on what the light lights, its depth
//! passes are left out and every look-up reads an empty map, which is lit
//! (exactly what the full pass would have found).
//!
//! Object A can shadow receiver B only if A meets the region between the
//! light and B: the convex hull of the light's emitters and B's bounding
//! box (for a directional light, B's box swept toward the light), the box
//! widened by the look-up's reach (the PCF kernel, a texel of rounding
//! and the largest depth bias, in world units at B). A plane separating
//! A's box from that hull (tried along the box axes, the light's
//! directions and their cross products) proves A casts nothing on B. An
//! object shadows itself unless it is planar (every vertex on one plane,
//! every normal along it) with the slope bias covering its PCF kernel
//! (`shadow_bias` at least [0.5, 1]) and lit no more grazingly than the
//! bias's cap on tan θ (cos θ ≥ 0.05 everywhere): then its own texels
//! never shadow it, as module `shadow_map` argues.
//!
//! What it does not do: leave single objects out of a pass that runs, or
//! look at pixels: it decides from bounding boxes, once per renderer.

use glam::DVec3;

use crate::shadow_map::{Bounds, EmitterPlan, LightPlan};

use super::cull::corners;
use super::prepare::Prepared;

/// Above this many objects the pairs are not examined: every light is
/// taken to have casters.
const MAX_OBJECTS: usize = 256;

/// The lowest cos θ at which the look-up's slope bias still covers a
/// plane (its tan θ is capped at 20, cos θ = 1/√401 ≈ 0.0499).
const MIN_COS: f64 = 0.05;

/// What one shadow-casting light has to cast.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Casting {
    /// Some object may shadow a visible object the light reaches: the
    /// light's depth passes run.
    Casters,
    /// The light reaches no object the camera may see.
    NothingLit,
    /// It lights visible objects, none of which anything can shadow.
    NoCasters,
}

/// The world-space bounding box of every object's vertices, in order
/// (`None` for an object without vertices).
pub(super) fn world_boxes(objects: &[Prepared]) -> Vec<Option<Bounds>> {
    objects
        .iter()
        .map(|o| {
            let mut it = o
                .mesh
                .positions
                .iter()
                .map(|p| o.model.transform_point3(*p));
            let first = it.next()?;
            Some(it.fold((first, first), |(lo, hi), w| (lo.min(w), hi.max(w))))
        })
        .collect()
}

/// What light `plan` has to cast among `objects` (with their `boxes`).
pub(super) fn casting(objects: &[Prepared], boxes: &[Option<Bounds>], plan: &LightPlan) -> Casting {
    if objects.len() > MAX_OBJECTS || plan.emitters.is_empty() {
        return Casting::Casters;
    }
    let mut lit_any = false;
    for (b, (ob, bb)) in objects.iter().zip(boxes).enumerate() {
        let Some(bb) = *bb else { continue };
        if ob.culled || !plan.emitters.iter().any(|e| reaches(e, bb)) {
            continue;
        }
        lit_any = true;
        if !self_shadow_free(ob, bb, plan) {
            return Casting::Casters;
        }
        let widened = widen(bb, reach(plan, bb));
        for (a, ab) in boxes.iter().enumerate() {
            let Some(ab) = *ab else { continue };
            if a != b && !plan.emitters.iter().all(|e| separated(ab, widened, e)) {
                return Casting::Casters;
            }
        }
    }
    if lit_any {
        Casting::NoCasters
    } else {
        Casting::NothingLit
    }
}

/// Whether emitter `e` can light any point of box `b` (inside a spot's
/// cone, in front of a one-sided rectangle). Conservative.
fn reaches(e: &EmitterPlan, b: Bounds) -> bool {
    let (Some(pos), c) = (e.position, corners(b)) else {
        return true; // directional: everywhere
    };
    if let Some(n) = e.one_sided {
        if !c.iter().any(|x| (*x - pos).dot(n) > 0.0) {
            return false;
        }
    }
    if let Some((axis, cos_cone)) = e.spot {
        let centre = (b.0 + b.1) * 0.5;
        let radius = (b.1 - b.0).length() * 0.5;
        let to = centre - pos;
        let dist = to.length();
        if dist > radius && dist.is_finite() {
            // The cone against the box's bounding sphere: its axis angle
            // less the sphere's angular radius.
            let off = libm::acos((to.dot(axis) / dist).clamp(-1.0, 1.0));
            let half = libm::asin((radius / dist).min(1.0));
            let cone = libm::acos(cos_cone.clamp(-1.0, 1.0));
            return off - half <= cone + 1e-9;
        }
    }
    true
}

/// How far (world units) a look-up at a point of `b` reads around it: the
/// PCF kernel, a texel of rounding and its largest bias, doubled.
fn reach(plan: &LightPlan, b: Bounds) -> f64 {
    let mut texel: f64 = 0.0;
    for e in &plan.emitters {
        let far = e.position.map_or(1.0, |p| {
            corners(b)
                .iter()
                .map(|c| (*c - p).length())
                .fold(0.0, f64::max)
        });
        for v in &e.views {
            let t = if v.ortho_far.is_some() {
                v.texel
            } else {
                v.texel * far
            };
            texel = texel.max(t);
        }
    }
    let pcf = f64::from(plan.pcf);
    let bias = plan.bias[0].abs() + plan.bias[1].abs() * (pcf + 1.0) * 20.0;
    2.0 * texel * (pcf + 2.0 + bias)
}

fn widen((lo, hi): Bounds, r: f64) -> Bounds {
    (lo - DVec3::splat(r), hi + DVec3::splat(r))
}

/// Whether a plane separates box `a` from the region between emitter `e`
/// and box `b`. `false` when none of the tried planes does.
fn separated(a: Bounds, b: Bounds, e: &EmitterPlan) -> bool {
    let (ca, cb) = (corners(a), corners(b));
    let centre = |c: Bounds| (c.0 + c.1) * 0.5;
    let dirs: Vec<DVec3> = match (e.position, e.to_light) {
        (Some(p), _) => vec![centre(b) - p, centre(a) - p],
        (None, Some(l)) => vec![l],
        (None, None) => return false,
    };
    let mut axes = vec![DVec3::X, DVec3::Y, DVec3::Z];
    for d in &dirs {
        axes.extend([*d, d.cross(DVec3::X), d.cross(DVec3::Y), d.cross(DVec3::Z)]);
    }
    if let [d0, d1] = dirs[..] {
        axes.push(d0.cross(d1));
    }
    let span = |pts: &[DVec3], n: DVec3| {
        pts.iter()
            .map(|p| p.dot(n))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
    };
    axes.iter()
        .filter(|n| n.length_squared() > 1e-24 && n.is_finite())
        .any(|&n| {
            let (alo, ahi) = span(&ca, n);
            let (mut hlo, mut hhi) = span(&cb, n);
            match (e.position, e.to_light) {
                (Some(p), _) => {
                    hlo = hlo.min(p.dot(n));
                    hhi = hhi.max(p.dot(n));
                }
                (None, Some(l)) => {
                    // The box swept toward the light, without end.
                    let s = l.dot(n);
                    if s > 0.0 {
                        hhi = f64::INFINITY;
                    } else if s < 0.0 {
                        hlo = f64::NEG_INFINITY;
                    }
                }
                (None, None) => {}
            }
            ahi < hlo || alo > hhi
        })
}

/// Whether object `o` (with box `b`) can never shadow itself from this
/// light: planar, its normals along the plane's, the bias large enough
/// and no point lit more grazingly than cos θ = [`MIN_COS`].
fn self_shadow_free(o: &Prepared, b: Bounds, plan: &LightPlan) -> bool {
    if plan.bias[0] < 0.5 || plan.bias[1] < 1.0 {
        return false;
    }
    let Some((p0, n)) = plane_of(o) else {
        return false;
    };
    plan.emitters
        .iter()
        .all(|e| match (e.position, e.to_light) {
            (Some(p), _) => {
                let h = n.dot(p - p0).abs();
                corners(b).iter().all(|c| h >= MIN_COS * (*c - p).length())
            }
            (None, Some(l)) => n.dot(l).abs() >= MIN_COS,
            (None, None) => false,
        })
}

/// The plane (a point and unit normal) every vertex of `o` lies on, with
/// every vertex normal along it; `None` otherwise.
fn plane_of(o: &Prepared) -> Option<(DVec3, DVec3)> {
    let world: Vec<DVec3> = o
        .mesh
        .positions
        .iter()
        .map(|p| o.model.transform_point3(*p))
        .collect();
    let (lo, hi) = world
        .iter()
        .fold((world.first()?.to_owned(), world[0]), |(lo, hi), w| {
            (lo.min(*w), hi.max(*w))
        });
    let scale = (hi - lo).length();
    let n = o.mesh.triangles.iter().find_map(|t| {
        let [a, b, c] = t.map(|i| world.get(i as usize).copied());
        let (a, b, c) = (a?, b?, c?);
        (b - a).cross(c - a).try_normalize()
    })?;
    let p0 = world[0];
    let flat = world.iter().all(|w| n.dot(*w - p0).abs() <= 1e-9 * scale);
    let along = o.mesh.normals.iter().all(|m| {
        (o.normal_matrix * *m)
            .try_normalize()
            .is_some_and(|m| m.dot(n).abs() >= 1.0 - 1e-9)
    });
    (flat && along).then_some((p0, n))
}
