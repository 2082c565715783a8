//! The reference's world: every object as an exact surface (the analytic
//! primitive itself, or an OBJ mesh triangle by triangle), and the two ray
//! queries the tracer asks: the nearest hit a filter accepts, and the
//! light a segment lets through.
//!
//! Analytic primitives are intersected in object space (the ray mapped by
//! the inverse model matrix; the parameter t is the same in both spaces),
//! in closed form: sphere and cylinder side by their quadratic, solved
//! about the ray's point nearest the axis (no cancellation for distant
//! rays); plane, cube (slabs) and cylinder caps by their planes; the torus
//! by robust quartic root finding (module `torus`). The shapes are the ones
//! the tessellation approximates (module `scene::primitives`): a sphere of
//! `radius`, the square `size` in the XZ plane facing +Y, the box `size`,
//! the closed cylinder along Y with flat caps, the torus around Y. The
//! normal is the exact outward one, mapped to the world by the normal
//! matrix (inverse transpose), which keeps it outward under mirroring.
//! `segments` and `rings` are ignored.
//!
//! A hit is a *front* hit when the outward geometric normal faces the
//! ray (N·d ≤ 0), else a back hit; for meshes the geometric normal is the
//! triangle's and the shading normal the interpolated one.
//!
//! Shadow rays see both faces of everything (the rasterizer's light passes
//! cull nothing). A receiver is never shadowed by its own surface where
//! that cannot happen geometrically: a plane never, a closed convex
//! primitive (sphere, box, cylinder) not from its outside; elsewhere hits
//! closer than [`World::eps`] (10⁻⁹ of the scene's size) to the receiver
//! are taken to be the receiver itself.
//!
//! What it does not do: decide visibility rules (the tracer's filter) or
//! shade.

use glam::{DMat3, DMat4, DVec3};

use crate::light::Coefficients;
use crate::scene::{Scene, Shape};

use super::camera::Ray;
use super::mesh::WorldMesh;
use super::torus;

/// An object's exact geometry, in object space (meshes in world space).
#[derive(Debug, Clone, PartialEq)]
enum Form {
    Sphere { radius: f64 },
    Plane { hx: f64, hz: f64 },
    Cube { half: DVec3 },
    Cylinder { radius: f64, half_height: f64 },
    Torus { major: f64, minor: f64 },
    Mesh(WorldMesh),
}

/// One object of the scene, ready for rays.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    form: Form,
    /// World → object.
    inverse: DMat4,
    /// Object → world for normals (inverse transpose of the model's 3×3).
    normal_matrix: DMat3,
    /// World bounding sphere: centre and radius.
    pub bound: (DVec3, f64),
    /// Back faces are drawn (with the flipped normal).
    pub two_sided: bool,
    /// A receiver on this surface cannot be shadowed by it from the side
    /// `self_shadow_free` says: `Some(true)` never (a plane), `Some(false)`
    /// not from outside (closed convex), `None` maybe.
    self_shadow_free: Option<bool>,
    /// The material's coefficients under the (exposed) ambient light.
    pub coeffs: Coefficients,
    /// k_t.
    pub kt: f64,
    /// η of the material.
    pub ior: f64,
    /// Thin-shell thickness.
    pub thickness: Option<f64>,
    /// The colour the surface filters light with (`transparency::tint`).
    pub tint: DVec3,
}

/// A ray's hit on a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter.
    pub t: f64,
    /// World position.
    pub point: DVec3,
    /// Unit shading normal, outward (not turned to face the ray).
    pub normal: DVec3,
    /// Unit outward geometric normal: decides front and back.
    pub face: DVec3,
    /// The body's index (the object's, in scene order).
    pub body: usize,
}

impl Hit {
    /// Whether the ray `dir` meets the surface from behind.
    #[inline]
    #[must_use]
    pub fn back(&self, dir: DVec3) -> bool {
        self.face.dot(dir) > 0.0
    }
}

/// All objects, and the scale of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// One body per scene object, in scene order.
    pub bodies: Vec<Body>,
    /// Hits closer than this to a secondary ray's origin are its origin's
    /// own surface: 10⁻⁹ of the scene's size (at least 10⁻⁹).
    pub eps: f64,
}

/// The exact surface of object `index`'s `shape`, its bounding radius in
/// object space (0 for meshes, which bound themselves) and whether it can
/// shadow itself. Adaptive tessellation is the primitive itself; a terrain
/// and a polygon are exactly their triangles (the samples are the
/// surface; the polygon's triangulation covers exactly the polygon).
fn form_of(
    shape: &Shape,
    scene: &Scene,
    index: usize,
    model: &DMat4,
    normal_matrix: &DMat3,
    mirrored: bool,
) -> (Form, f64, Option<bool>) {
    let hypot = |a: f64, b: f64| (a * a + b * b).sqrt();
    match shape {
        Shape::Mesh(mesh) => (
            Form::Mesh(WorldMesh::new(mesh, model, normal_matrix, mirrored)),
            0.0,
            None,
        ),
        Shape::Terrain { .. } | Shape::Polygon { .. } => {
            let mesh = crate::tessellate::object_mesh(scene, index);
            (
                Form::Mesh(WorldMesh::new(&mesh, model, normal_matrix, mirrored)),
                0.0,
                None,
            )
        }
        Shape::Adaptive(a) => form_of(&a.surface, scene, index, model, normal_matrix, mirrored),
        &Shape::Sphere { radius, .. } => (Form::Sphere { radius }, radius, Some(false)),
        &Shape::Plane { size } => {
            let (hx, hz) = (size[0] * 0.5, size[1] * 0.5);
            (Form::Plane { hx, hz }, hypot(hx, hz), Some(true))
        }
        &Shape::Cube { size } => {
            let half = size * 0.5;
            (Form::Cube { half }, half.length(), Some(false))
        }
        &Shape::Cylinder { radius, height, .. } => {
            let half_height = height * 0.5;
            (
                Form::Cylinder {
                    radius,
                    half_height,
                },
                hypot(radius, half_height),
                Some(false),
            )
        }
        &Shape::Torus {
            major_radius,
            minor_radius,
            ..
        } => (
            Form::Torus {
                major: major_radius,
                minor: minor_radius,
            },
            major_radius + minor_radius,
            None,
        ),
    }
}

/// Candidates of an analytic shape: (t, object-space outward normal).
type Candidates = [(f64, DVec3); 4];

impl World {
    /// The bodies of a (validated, exposed) scene.
    #[must_use]
    pub fn new(scene: &Scene) -> Self {
        let bodies: Vec<Body> = scene
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let model = o.model_matrix();
                let m3 = DMat3::from_mat4(model);
                let normal_matrix = m3.inverse().transpose();
                let mirrored = m3.determinant() < 0.0;
                let material = &scene.materials[o.material];
                let (form, radius, self_shadow_free) =
                    form_of(&o.shape, scene, i, &model, &normal_matrix, mirrored);
                // ‖M‖_F ≥ the largest stretch: the sphere maps inside this one.
                let stretch = (m3.x_axis.length_squared()
                    + m3.y_axis.length_squared()
                    + m3.z_axis.length_squared())
                .sqrt();
                let bound = match &form {
                    Form::Mesh(m) => m.bound,
                    _ => (
                        model.transform_point3(DVec3::ZERO),
                        radius * stretch * (1.0 + 1e-9) + 1e-12,
                    ),
                };
                Body {
                    form,
                    inverse: model.inverse(),
                    normal_matrix,
                    bound,
                    two_sided: o.two_sided,
                    self_shadow_free,
                    coeffs: Coefficients::new(material, scene.ambient),
                    kt: material.kt,
                    ior: material.ior,
                    thickness: material.thickness,
                    tint: crate::transparency::tint(material.diffuse()),
                }
            })
            .collect();
        let mut scale: f64 = 1.0;
        for b in &bodies {
            scale = scale.max(b.bound.0.abs().max_element() + b.bound.1);
        }
        scale = scale.max(scene.camera.eye.abs().max_element());
        World {
            bodies,
            eps: 1e-9 * scale,
        }
    }

    /// The nearest hit with `tmin < t ≤ tmax` that `accept` takes; ties go
    /// to the earlier object, as in the rasterizer's depth test.
    pub fn first(
        &self,
        ray: &Ray,
        tmin: f64,
        tmax: f64,
        accept: impl Fn(&Body, &Hit) -> bool,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (i, body) in self.bodies.iter().enumerate() {
            let limit = best.map_or(tmax, |b| b.t);
            if !body.may_meet(ray, tmin, limit) {
                continue;
            }
            if let Some(hit) = body.first(i, ray, tmin, limit, |h| accept(body, h)) {
                if best.is_none_or(|b| hit.t < b.t) {
                    best = Some(hit);
                }
            }
        }
        best
    }

    /// The light the segment from `origin` along the unit `dir` up to
    /// `tmax` lets through: the product of k_t over the transparent
    /// surfaces it crosses (both faces count, each crossing once) and of
    /// k_t·tint per channel; (0, 0) as soon as an opaque surface is in the
    /// way. The receiver `skip` (its body, and whether the receiver is on
    /// its front) is left out where it cannot shadow itself.
    #[must_use]
    pub fn transmission(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmax: f64,
        skip: (usize, bool),
    ) -> (f64, DVec3) {
        let ray = Ray { origin, dir };
        let (mut t, mut rgb) = (1.0, DVec3::ONE);
        for (i, body) in self.bodies.iter().enumerate() {
            if i == skip.0 && body.self_shadow_free.is_some_and(|never| never || skip.1) {
                continue;
            }
            if !body.may_meet(&ray, self.eps, tmax) {
                continue;
            }
            let opaque = body.kt <= 0.0;
            let mut blocked = false;
            body.each(i, &ray, self.eps, tmax, |_| {
                if opaque {
                    blocked = true;
                    return false;
                }
                t *= body.kt;
                rgb *= body.tint * body.kt;
                true
            });
            if blocked {
                return (0.0, DVec3::ZERO);
            }
        }
        (t, rgb)
    }
}

impl Body {
    /// Whether the ray's part with t in [tmin, tmax] can meet the bounding
    /// sphere.
    #[inline]
    fn may_meet(&self, ray: &Ray, tmin: f64, tmax: f64) -> bool {
        let (c, r) = self.bound;
        let dd = ray.dir.length_squared();
        if dd == 0.0 {
            return false;
        }
        let tc = ((c - ray.origin).dot(ray.dir) / dd).clamp(tmin, tmax.min(f64::MAX));
        let off = ray.at(tc) - c;
        // NaN (a non-finite ray) fails the comparison: no hit.
        off.length_squared() <= r * r * (1.0 + 1e-9)
    }

    /// The nearest hit of this body (index `index`) with tmin < t ≤ tmax
    /// that `accept` takes.
    fn first(
        &self,
        index: usize,
        ray: &Ray,
        tmin: f64,
        tmax: f64,
        mut accept: impl FnMut(&Hit) -> bool,
    ) -> Option<Hit> {
        if let Form::Mesh(m) = &self.form {
            let mut found = None;
            m.first(ray, tmin, tmax, |mh| {
                let hit = mesh_hit(index, ray, mh.t, mh.normal, mh.face);
                let ok = accept(&hit);
                if ok {
                    found = Some(hit);
                }
                ok
            })?;
            return found;
        }
        let mut cands = [(0.0, DVec3::ZERO); 4];
        let n = self.candidates(ray, &mut cands);
        for &(t, n_obj) in &cands[..n] {
            if !(t > tmin && t <= tmax) {
                continue;
            }
            let hit = self.analytic_hit(index, ray, t, n_obj);
            if accept(&hit) {
                return Some(hit);
            }
        }
        None
    }

    /// Calls `f` on every hit with tmin < t < tmax until it returns false.
    fn each(&self, index: usize, ray: &Ray, tmin: f64, tmax: f64, mut f: impl FnMut(&Hit) -> bool) {
        if let Form::Mesh(m) = &self.form {
            m.each(ray, tmin, tmax, |mh| {
                f(&mesh_hit(index, ray, mh.t, mh.normal, mh.face))
            });
            return;
        }
        let mut cands = [(0.0, DVec3::ZERO); 4];
        let n = self.candidates(ray, &mut cands);
        for &(t, n_obj) in &cands[..n] {
            if t > tmin && t < tmax && !f(&self.analytic_hit(index, ray, t, n_obj)) {
                return;
            }
        }
    }

    fn analytic_hit(&self, index: usize, ray: &Ray, t: f64, n_obj: DVec3) -> Hit {
        let fallback = (-ray.dir).try_normalize().unwrap_or(DVec3::Y);
        let normal = (self.normal_matrix * n_obj)
            .try_normalize()
            .unwrap_or(fallback);
        Hit {
            t,
            point: ray.at(t),
            normal,
            face: normal,
            body: index,
        }
    }

    /// Every intersection of the ray with an analytic shape, ascending in
    /// t, with the object-space outward normal; how many.
    fn candidates(&self, ray: &Ray, out: &mut Candidates) -> usize {
        let o = self.inverse.transform_point3(ray.origin);
        let d = self.inverse.transform_vector3(ray.dir);
        if !(o.is_finite() && d.is_finite()) {
            return 0;
        }
        let n = match self.form {
            Form::Sphere { radius } => sphere(o, d, radius, out),
            Form::Plane { hx, hz } => plane(o, d, hx, hz, out),
            Form::Cube { half } => cube(o, d, half, out),
            Form::Cylinder {
                radius,
                half_height,
            } => cylinder(o, d, radius, half_height, out),
            Form::Torus { major, minor } => torus_hits(o, d, major, minor, out),
            Form::Mesh(_) => 0,
        };
        sort(&mut out[..n]);
        n
    }
}

fn mesh_hit(index: usize, ray: &Ray, t: f64, normal: DVec3, face: DVec3) -> Hit {
    Hit {
        t,
        point: ray.at(t),
        normal,
        face,
        body: index,
    }
}

/// Insertion sort by t (stable; at most four entries).
fn sort(c: &mut [(f64, DVec3)]) {
    for i in 1..c.len() {
        let mut j = i;
        while j > 0 && c[j].0 < c[j - 1].0 {
            c.swap(j, j - 1);
            j -= 1;
        }
    }
}

/// The two roots of |o + t·d|² = r², solved about the ray's point nearest
/// the origin (no cancellation for distant rays), or `None`.
#[inline]
fn quadratic_about_axis(o: DVec3, d: DVec3, r: f64) -> Option<(f64, f64)> {
    let a = d.length_squared();
    if a.is_nan() || a <= 0.0 {
        return None;
    }
    let tc = -o.dot(d) / a;
    let m = o + d * tc;
    let h2 = r * r - m.length_squared();
    if h2.is_nan() || h2 < 0.0 {
        return None;
    }
    let delta = (h2 / a).sqrt();
    Some((tc - delta, tc + delta))
}

fn sphere(o: DVec3, d: DVec3, radius: f64, out: &mut Candidates) -> usize {
    let Some((t0, t1)) = quadratic_about_axis(o, d, radius) else {
        return 0;
    };
    out[0] = (t0, o + d * t0);
    out[1] = (t1, o + d * t1);
    2
}

fn plane(o: DVec3, d: DVec3, hx: f64, hz: f64, out: &mut Candidates) -> usize {
    if d.y == 0.0 {
        return 0; // parallel: never crosses (or lies in it: edge-on, not drawn)
    }
    let t = -o.y / d.y;
    let q = o + d * t;
    if q.x.abs() <= hx && q.z.abs() <= hz {
        out[0] = (t, DVec3::Y);
        1
    } else {
        0
    }
}

fn cube(o: DVec3, d: DVec3, half: DVec3, out: &mut Candidates) -> usize {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut n0, mut n1) = (DVec3::ZERO, DVec3::ZERO);
    for k in 0..3 {
        if d[k] == 0.0 {
            if o[k].abs() > half[k] {
                return 0;
            }
            continue;
        }
        let a = (-half[k] - o[k]) / d[k];
        let b = (half[k] - o[k]) / d[k];
        let mut axis = DVec3::ZERO;
        axis[k] = 1.0;
        // Entering through the face the ray faces: −axis if d > 0.
        let (near, far, enter) = if d[k] > 0.0 {
            (a, b, -axis)
        } else {
            (b, a, axis)
        };
        if near > t0 {
            t0 = near;
            n0 = enter;
        }
        if far < t1 {
            t1 = far;
            n1 = -enter;
        }
    }
    if t0 > t1 || t0.is_nan() || t1.is_nan() || n0 == DVec3::ZERO || n1 == DVec3::ZERO {
        return 0;
    }
    out[0] = (t0, n0);
    out[1] = (t1, n1);
    2
}

fn cylinder(o: DVec3, d: DVec3, radius: f64, hh: f64, out: &mut Candidates) -> usize {
    let mut n = 0;
    let flat = |v: DVec3| DVec3::new(v.x, 0.0, v.z);
    if let Some((t0, t1)) = quadratic_about_axis(flat(o), flat(d), radius) {
        for t in [t0, t1] {
            let q = o + d * t;
            if q.y.abs() <= hh {
                let radial = flat(q).try_normalize().unwrap_or(DVec3::X);
                out[n] = (t, radial);
                n += 1;
            }
        }
    }
    if d.y != 0.0 {
        for (y, normal) in [(hh, DVec3::Y), (-hh, DVec3::NEG_Y)] {
            let t = (y - o.y) / d.y;
            let q = o + d * t;
            if q.x * q.x + q.z * q.z <= radius * radius {
                out[n] = (t, normal);
                n += 1;
            }
        }
    }
    n
}

fn torus_hits(o: DVec3, d: DVec3, major: f64, minor: f64, out: &mut Candidates) -> usize {
    let len = d.length();
    if len.is_nan() || len <= 0.0 {
        return 0;
    }
    let du = d / len;
    let mut roots = [0.0; torus::MAX_ROOTS];
    let n = torus::roots(o, du, major, minor, &mut roots);
    for (slot, &u) in out.iter_mut().zip(&roots[..n]) {
        let q = o + du * u;
        *slot = (u / len, torus::normal(q, major, minor));
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, Object};

    fn scene_with(shape: Shape, place: impl FnOnce(&mut Object)) -> Scene {
        let mut scene = Scene::default_scene();
        let mut m = Material::new("m");
        m.kd = DVec3::splat(0.5);
        scene.materials = vec![m];
        let mut o = Object::new(shape, 0);
        place(&mut o);
        scene.objects = vec![o];
        scene
    }

    fn nearest(world: &World, o: DVec3, d: DVec3) -> Option<Hit> {
        world.first(&Ray { origin: o, dir: d }, 0.0, f64::INFINITY, |_, _| true)
    }

    #[test]
    fn sphere_scaled_and_moved() {
        let world = World::new(&scene_with(
            Shape::Sphere {
                radius: 1.0,
                segments: 8,
                rings: 4,
            },
            |o| {
                o.translate = DVec3::new(1.0, 2.0, 3.0);
                o.scale = DVec3::new(2.0, 1.0, 1.0);
            },
        ));
        let hit = nearest(&world, DVec3::new(10.0, 2.0, 3.0), DVec3::NEG_X).unwrap();
        assert!((hit.t - 7.0).abs() < 1e-12 && (hit.normal - DVec3::X).length() < 1e-12);
        // An ellipsoid's normal at (1 + 2cos a, 2 + sin a): ∝ (cos a / 2, sin a).
        let a: f64 = 0.7;
        let p = DVec3::new(1.0 + 2.0 * libm::cos(a), 2.0 + libm::sin(a), 3.0);
        let want = DVec3::new(libm::cos(a) / 2.0, libm::sin(a), 0.0).normalize();
        let hit = nearest(&world, p + want * 5.0, -want).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-9);
        assert!(hit.point.distance(p) < 1e-9 && hit.normal.distance(want) < 1e-9);
    }

    #[test]
    fn both_faces_of_a_cube_in_order() {
        let world = World::new(&scene_with(
            Shape::Cube {
                size: DVec3::new(2.0, 1.0, 4.0),
            },
            |o| o.rotate = DVec3::new(0.0, 90.0, 0.0),
        ));
        let body = &world.bodies[0];
        let ray = Ray {
            origin: DVec3::new(-5.0, 0.1, 0.2),
            dir: DVec3::X,
        };
        let mut ts = Vec::new();
        body.each(0, &ray, 0.0, f64::INFINITY, |h| {
            ts.push((h.t, h.normal, h.back(ray.dir)));
            true
        });
        // Rotated 90° about Y, the box is 4 wide along X.
        assert_eq!(ts.len(), 2);
        assert!((ts[0].0 - 3.0).abs() < 1e-12 && (ts[1].0 - 7.0).abs() < 1e-12);
        assert!(ts[0].1.distance(DVec3::NEG_X) < 1e-12 && !ts[0].2);
        assert!(ts[1].1.distance(DVec3::X) < 1e-12 && ts[1].2);
    }

    #[test]
    fn cylinder_side_and_caps() {
        let world = World::new(&scene_with(
            Shape::Cylinder {
                radius: 0.5,
                height: 2.0,
                segments: 8,
            },
            |_| {},
        ));
        let down = nearest(&world, DVec3::new(0.1, 5.0, 0.0), DVec3::NEG_Y).unwrap();
        assert!((down.t - 4.0).abs() < 1e-12 && down.normal == DVec3::Y);
        let side = nearest(&world, DVec3::new(0.0, 0.3, 5.0), DVec3::NEG_Z).unwrap();
        assert!((side.t - 4.5).abs() < 1e-12 && side.normal.distance(DVec3::Z) < 1e-12);
        // Parallel to the axis outside the radius: no hit; inside: the cap.
        assert!(nearest(&world, DVec3::new(0.6, 5.0, 0.0), DVec3::NEG_Y).is_none());
        // Through the rim diagonally.
        assert!(nearest(
            &world,
            DVec3::new(0.0, 3.0, 3.0),
            DVec3::new(0.0, -1.0, -1.0)
        )
        .is_some());
    }

    #[test]
    fn plane_is_one_square_and_parallel_rays_miss() {
        let world = World::new(&scene_with(Shape::Plane { size: [2.0, 4.0] }, |o| {
            o.rotate = DVec3::new(90.0, 0.0, 0.0)
        }));
        // Rotated 90° about X, +Y → +Z: a wall 2 wide (x), 4 tall (y).
        let hit = nearest(&world, DVec3::new(0.9, 1.9, 3.0), DVec3::NEG_Z).unwrap();
        assert!(hit.normal.distance(DVec3::Z) < 1e-12 && (hit.t - 3.0).abs() < 1e-12);
        assert!(nearest(&world, DVec3::new(1.1, 0.0, 3.0), DVec3::NEG_Z).is_none());
        assert!(nearest(&world, DVec3::new(0.0, 0.0, 0.0), DVec3::X).is_none());
        assert!(nearest(&world, DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO).is_none());
    }

    #[test]
    fn torus_tilted() {
        let world = World::new(&scene_with(
            Shape::Torus {
                major_radius: 1.0,
                minor_radius: 0.25,
                segments: 8,
                rings: 8,
            },
            |o| o.rotate = DVec3::new(90.0, 0.0, 0.0),
        ));
        // Rotated about X the ring lies in the XY plane: down the Z axis
        // through the hole misses, at x = 1 it meets the tube at z = ±0.25.
        assert!(nearest(&world, DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z).is_none());
        let hit = nearest(&world, DVec3::new(1.0, 0.0, 5.0), DVec3::NEG_Z).unwrap();
        assert!((hit.t - 4.75).abs() < 1e-12 && hit.normal.distance(DVec3::Z) < 1e-12);
    }

    #[test]
    fn transmission_through_glass_and_stone() {
        let mut scene = scene_with(
            Shape::Sphere {
                radius: 1.0,
                segments: 8,
                rings: 4,
            },
            |_| {},
        );
        scene.materials[0].kt = 0.5;
        scene.materials[0].kd = DVec3::new(1.0, 0.5, 0.0);
        let mut stone = Object::new(Shape::Plane { size: [1.0, 1.0] }, 1);
        stone.translate = DVec3::new(0.0, 0.0, -3.0);
        stone.rotate = DVec3::new(90.0, 0.0, 0.0);
        scene.materials.push(Material::new("stone"));
        scene.objects.push(stone);
        let world = World::new(&scene);
        // Through the sphere (two crossings) only: k_t² and tint².
        let (t, rgb) = world.transmission(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z, 6.5, (9, true));
        assert_eq!(t, 0.25);
        assert!(rgb.distance(DVec3::new(0.25, 0.0625, 0.0)) < 1e-15);
        // On to the plane, from behind: opaque, both faces cast.
        let (t, _) = world.transmission(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z, 20.0, (9, true));
        assert_eq!(t, 0.0);
        // From the sphere's own surface outward: no self-shadow.
        let (t, _) = world.transmission(DVec3::new(0.0, 0.0, 1.0), DVec3::Z, 9.0, (0, true));
        assert_eq!(t, 1.0);
    }
}
