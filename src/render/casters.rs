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
//! and the largest negative depth bias, in world units at B). A plane separating
//! A's box from that hull (tried along the box axes, the light's
//! directions and their cross products) proves A casts nothing on B. An
//! object shadows itself unless it is planar (every vertex on one plane,
//! every normal along it) with the slope bias covering its PCF kernel
//! (`shadow_bias` at least [0.5, 1]) and lit no more grazingly than the
//! bias's cap on tan θ (cos θ ≥ 0.05 everywhere): then its own texels
//! never shadow it, as module `shadow_map` argues. Two objects on one
//! plane (every vertex of both on it, every normal along it), each free
//! of self-shadowing, are one such object: neither shadows the other (a
//! floor made of tiles, or of one mesh per material).
//!
//! It also lists, per light, which object may shadow which
//! ([`cast_pairs`]): module `footprint` leaves out, view by view, what
//! those pairs show no look-up needs.
//!
//! What it does not do: look at pixels or at a light's views: it decides
//! from bounding boxes, once per renderer.

use glam::DVec3;

use crate::shadow_map::{Bounds, EmitterPlan, LightPlan, RECEIVER_SIZES};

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

/// A plane: a point on it and its unit normal.
pub(super) type Plane = (DVec3, DVec3);

/// Per object of `objects` (with their `boxes`), the plane it lies on
/// where it is planar ([`plane_of`]); found once for every light, and not
/// at all above [`MAX_OBJECTS`] objects (no pairs are examined then).
pub(super) fn object_planes(objects: &[Prepared], boxes: &[Option<Bounds>]) -> Vec<Option<Plane>> {
    if objects.len() > MAX_OBJECTS {
        return Vec::new();
    }
    objects
        .iter()
        .zip(boxes)
        .map(|(o, b)| b.and_then(|_| plane_of(&[o])))
        .collect()
}

/// What light `plan` has to cast among `objects` (with their `boxes` and
/// `planes`, [`object_planes`]).
pub(super) fn casting(
    objects: &[Prepared],
    (boxes, planes): (&[Option<Bounds>], &[Option<Plane>]),
    plan: &LightPlan,
    eye: DVec3,
) -> Casting {
    if objects.len() > MAX_OBJECTS || plan.emitters.is_empty() {
        return Casting::Casters;
    }
    let planes = Planes::new(planes, boxes, plan);
    let mut lit_any = false;
    for (b, (ob, bb)) in objects.iter().zip(boxes).enumerate() {
        let Some(bb) = *bb else { continue };
        if ob.culled || !plan.emitters.iter().any(|e| reaches(e, bb)) {
            continue;
        }
        lit_any = true;
        if !planes.free[b] {
            return Casting::Casters;
        }
        let widened = widen(bb, reach(plan, bb) + slack(bb, eye));
        for (a, ab) in boxes.iter().enumerate() {
            let Some(ab) = *ab else { continue };
            if a != b && planes.may_shadow(objects, (a, ab), (b, widened), plan) {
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

/// One object that may shadow another from a light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pair {
    /// The caster's object index.
    pub caster: usize,
    /// The receiver's.
    pub receiver: usize,
    /// The part of the receiver's box the caster may shadow.
    pub part: Bounds,
    /// How far (world units) a look-up at a point of the receiver reads
    /// around it.
    pub reach: f64,
}

/// The pairs of objects among `objects` (with their `boxes`) where the
/// first may shadow the second from light `plan`, in ascending order:
/// every receiver the camera may see and the light reaches, with each
/// object the separating planes do not clear of it (itself too, unless it
/// is free of self-shadowing). The part of the receiver a plane aligned
/// with the axes may shadow is its box cut to the plane's far side from
/// the light, widened by the look-up's reach (a point on the lit side of
/// a plane is never behind it; a pair is left out where nothing is
/// left). `None` above [`MAX_OBJECTS`] objects: then any object may
/// shadow any other. Receivers' boxes are widened by the slack of the
/// points rebuilt from the depth buffer (seen from `eye`).
pub(super) fn cast_pairs(
    objects: &[Prepared],
    (boxes, planes): (&[Option<Bounds>], &[Option<Plane>]),
    plan: &LightPlan,
    eye: DVec3,
) -> Option<Vec<Pair>> {
    if objects.len() > MAX_OBJECTS || plan.emitters.is_empty() {
        return None;
    }
    let planes = Planes::new(planes, boxes, plan);
    let sides: Vec<Option<Side>> = planes
        .plane
        .iter()
        .zip(boxes)
        .map(|(plane, b)| far_side((*plane)?, (*b)?, plan))
        .collect();
    let mut pairs = Vec::new();
    for (b, (ob, bb)) in objects.iter().zip(boxes).enumerate() {
        let Some(bb) = *bb else { continue };
        if ob.culled || !plan.emitters.iter().any(|e| reaches(e, bb)) {
            continue;
        }
        let r = reach(plan, bb);
        // The visible points, rebuilt from the depth buffer, lie within
        // the slack of their box.
        let bb = widen(bb, slack(bb, eye));
        let widened = widen(bb, r);
        for (a, ab) in boxes.iter().enumerate() {
            let Some(ab) = *ab else { continue };
            let casts = if a == b {
                !planes.free[b]
            } else {
                planes.may_shadow(objects, (a, ab), (b, widened), plan)
            };
            if !casts {
                continue;
            }
            let part = match sides[a] {
                Some(side) if a != b => side.cut(bb, r),
                _ => Some(bb),
            };
            if let Some(part) = part {
                pairs.push(Pair {
                    caster: a,
                    receiver: b,
                    part,
                    reach: r,
                });
            }
        }
    }
    pairs.sort_unstable_by_key(|p| (p.caster, p.receiver));
    Some(pairs)
}

/// The far side from a light of a plane normal to an axis: points with
/// coordinate `axis` below `at` (`below`) or above it.
#[derive(Debug, Clone, Copy)]
struct Side {
    axis: usize,
    at: f64,
    below: bool,
}

impl Side {
    /// Box `b` cut to this side, widened by `r` across the plane; `None`
    /// where nothing of it is left.
    fn cut(self, (mut lo, mut hi): Bounds, r: f64) -> Option<Bounds> {
        let (l, h) = (&mut lo[self.axis], &mut hi[self.axis]);
        if self.below {
            *h = h.min(self.at + r);
        } else {
            *l = l.max(self.at - r);
        }
        (*l <= *h).then_some((lo, hi))
    }
}

/// The far side from every emitter of `plan` of a planar object through
/// `p0` with unit normal `n` and box `b`, where the plane is normal to an
/// axis and every emitter is strictly on one side of it; `None`
/// otherwise. The side begins at the box's face beyond the plane (its
/// vertices lie within rounding of the plane).
fn far_side((p0, n): (DVec3, DVec3), b: Bounds, plan: &LightPlan) -> Option<Side> {
    let axis = (0..3).find(|&i| n[i].abs() >= 1.0 - 1e-12)?;
    let mut sign = 0.0;
    for e in &plan.emitters {
        let s = match (e.position, e.to_light) {
            (Some(p), _) => p[axis] - p0[axis],
            (None, Some(l)) => l[axis],
            (None, None) => return None,
        };
        if s.is_nan() || s.abs() <= 1e-9 || (sign != 0.0 && s.signum() != sign) {
            return None;
        }
        sign = s.signum();
    }
    // The emitters above the plane shadow only what is below it.
    let below = sign > 0.0;
    Some(Side {
        axis,
        at: if below { b.1[axis] } else { b.0[axis] },
        below,
    })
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
/// PCF kernel, a texel of rounding (which also covers the normal offset
/// of half a texel) and the largest negative bias, doubled, in texels of
/// the coarsest map the light may render. A bias of zero or more only
/// lets more light through (a texel shadows a point only if it is nearer
/// the light than the point less the bias), so it does not widen what
/// can shadow.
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
            // A view sized to its receivers may be rendered as coarse as
            // the smallest receiver size: its texels are then larger.
            let coarsest = if plan.sized_to_receivers {
                (f64::from(v.size) / f64::from(RECEIVER_SIZES.0)).max(1.0)
            } else {
                1.0
            };
            texel = texel.max(t * coarsest);
        }
    }
    let pcf = f64::from(plan.pcf);
    let bias = (-plan.bias[0]).max(0.0) + (-plan.bias[1]).max(0.0) * (pcf + 1.0) * 20.0;
    2.0 * texel * (pcf + 2.0 + bias)
}

/// How far outside its object's box `b` a visible point may be
/// rebuilt from its pixel's f32 depth 1/w seen from `eye`: 10⁻⁶ of the
/// box's farthest distance (an f32 carries 2⁻²⁴ ≈ 6·10⁻⁸ of it).
fn slack(b: Bounds, eye: DVec3) -> f64 {
    1e-6 * corners(b)
        .iter()
        .map(|c| (*c - eye).length())
        .fold(0.0, f64::max)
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

/// What the tests between objects need of each object once, for one
/// light: its plane where it is planar, and whether it is free of
/// self-shadowing.
struct Planes<'a> {
    /// Per object, the plane it lies on ([`object_planes`]).
    plane: &'a [Option<Plane>],
    /// Per object, whether it can never shadow itself
    /// ([`self_shadow_free`]).
    free: Vec<bool>,
}

impl<'a> Planes<'a> {
    fn new(plane: &'a [Option<Plane>], boxes: &[Option<Bounds>], plan: &LightPlan) -> Planes<'a> {
        let free = plane
            .iter()
            .zip(boxes)
            .map(|(p, b)| matches!((p, b), (Some(p), Some(b)) if self_shadow_free(*p, *b, plan)))
            .collect();
        Planes { plane, free }
    }

    /// Whether object `a` (with box `ab`) may shadow object `b` (with its
    /// box widened by the reach and slack, `widened`), `a` ≠ `b`: unless
    /// a separating plane clears it, or both lie on one plane and are free
    /// of self-shadowing (together they are then one planar object, whose
    /// texels never shadow it: its own, or the other's on the same plane).
    fn may_shadow(
        &self,
        objects: &[Prepared],
        (a, ab): (usize, Bounds),
        (b, widened): (usize, Bounds),
        plan: &LightPlan,
    ) -> bool {
        if self.free[a] && self.free[b] && self.one_plane(objects, a, b) {
            return false;
        }
        !plan.emitters.iter().all(|e| separated(ab, widened, e))
    }

    /// Whether planar objects `a` and `b` lie on one plane, as
    /// [`plane_of`] finds it for both together; tried only where their
    /// own planes nearly agree.
    fn one_plane(&self, objects: &[Prepared], a: usize, b: usize) -> bool {
        let (Some((pa, na)), Some((pb, nb))) = (self.plane[a], self.plane[b]) else {
            return false;
        };
        let near = na.dot(nb).abs() >= 1.0 - 1e-6
            && na.dot(pb - pa).abs() <= 1e-6 * (pb - pa).length().max(1.0);
        near && plane_of(&[&objects[a], &objects[b]]).is_some()
    }
}

/// Whether an object on `plane` (with box `b`) can never shadow itself
/// from this light: its normals along the plane's, the bias large enough
/// and no point lit more grazingly than cos θ = [`MIN_COS`].
fn self_shadow_free((p0, n): (DVec3, DVec3), b: Bounds, plan: &LightPlan) -> bool {
    if plan.bias[0] < 0.5 || plan.bias[1] < 1.0 {
        return false;
    }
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

/// The plane (a point and unit normal) every vertex of `objects` lies on
/// (within 10⁻⁹ of their bounding box's diagonal), with every vertex
/// normal along it; `None` otherwise. The normal is that of the first
/// object's first triangle with an area.
fn plane_of(objects: &[&Prepared]) -> Option<(DVec3, DVec3)> {
    fn world<'a>(o: &&'a Prepared) -> impl Iterator<Item = DVec3> + 'a {
        let o: &'a Prepared = o;
        o.mesh
            .positions
            .iter()
            .map(move |p| o.model.transform_point3(*p))
    }
    let p0 = world(objects.first()?).next()?;
    let (lo, hi) = objects
        .iter()
        .flat_map(world)
        .fold((p0, p0), |(lo, hi), w| (lo.min(w), hi.max(w)));
    let scale = (hi - lo).length();
    let first = objects[0];
    let n = first.mesh.triangles.iter().find_map(|t| {
        let [a, b, c] = t.map(|i| {
            first
                .mesh
                .positions
                .get(i as usize)
                .map(|p| first.model.transform_point3(*p))
        });
        let (a, b, c) = (a?, b?, c?);
        (b - a).cross(c - a).try_normalize()
    })?;
    let flat = objects
        .iter()
        .flat_map(world)
        .all(|w| n.dot(w - p0).abs() <= 1e-9 * scale);
    let along = objects.iter().all(|o| {
        o.mesh.normals.iter().all(|m| {
            (o.normal_matrix * *m)
                .try_normalize()
                .is_some_and(|m| m.dot(n).abs() >= 1.0 - 1e-9)
        })
    });
    (flat && along).then_some((p0, n))
}
