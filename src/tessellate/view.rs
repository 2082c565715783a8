//! The error of a flat triangle for the scene's camera, and whether a part
//! of a surface needs refining at all.
//!
//! A triangle of the domain is measured at seven points of the flat
//! triangle (its edge midpoints, its centroid and the three points
//! (2/3, 1/6, 1/6)): at each, the nearest true surface point, the
//! distance to it in world units divided by the world size of one pixel
//! at that depth (not projected: a surface seen face-on is refined too),
//! and the angle between the interpolated vertex normal and the true
//! normal there, over `max_normal_error` degrees times `max_error`. Its
//! error is the largest of these.
//!
//! A part needs refining when the camera sees it (some sample of the true
//! surface faces the eye, within a margin for the normals' spread, and
//! where the flat triangle itself faces the eye also for the angle between
//! its normal and the true ones; and not every sample is
//! outside one plane of the view volume by more than the triangle's
//! deviation), or a shadow-casting light faces it, or the object is
//! transparent or two-sided (every part may show). What it does not do:
//! insert points (module `adaptive`).

use glam::{DMat3, DMat4, DVec3};

use super::surface::Surface;
use crate::camera::Rays;
use crate::scene::{LightKind, Object, Scene};

/// Barycentric weights of the samples; the first three are the edge
/// midpoints (edge k from vertex k to vertex k+1), the fourth the centroid.
pub(super) const SAMPLES: [[f64; 3]; 7] = [
    [0.5, 0.5, 0.0],
    [0.0, 0.5, 0.5],
    [0.5, 0.0, 0.5],
    [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
    [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
];

/// Where the surface must be seen from.
#[derive(Debug, Clone, Copy)]
enum Seer {
    /// A point (the eye, a point, spot or area light's centre).
    Point(DVec3),
    /// A direction towards a light at infinity.
    Towards(DVec3),
}

/// A plane `n·p + d ≥ 0` of the view volume, `n` unit.
type Plane = (DVec3, f64);

/// One object's view: the camera, its lights and the object's placement.
pub(super) struct View {
    rays: Rays,
    near: f64,
    /// The nearest depth any point of the object can have (≥ near).
    min_depth: f64,
    planes: [Plane; 6],
    /// The shadow-casting lights.
    lights: Vec<Seer>,
    /// Transparent or two-sided: every part may show.
    everywhere: bool,
    model: DMat4,
    m3: DMat3,
    normal_matrix: DMat3,
    max_error: f64,
    max_normal_error: f64,
}

/// A face's measure: its error (0 if it needs no refining) and the sample
/// where it is largest.
#[derive(Debug, Clone, Copy)]
pub(super) struct Measure {
    /// The error in the units of `max_error`.
    pub(super) error: f64,
    /// Index into [`SAMPLES`] of the worst sample.
    pub(super) worst: usize,
}

impl View {
    /// The view of object `o` of `scene`; `bounds` is the object-space
    /// bounding sphere (centre, radius) of its surface.
    pub(super) fn new(
        scene: &Scene,
        o: &Object,
        max_error: f64,
        max_normal_error: f64,
        bounds: (DVec3, f64),
    ) -> View {
        let cam = &scene.camera;
        let rays = Rays::new(cam, scene.image.width, scene.image.height);
        let model = o.model_matrix();
        let m3 = DMat3::from_mat4(model);
        let centre = model.transform_point3(bounds.0);
        let reach = bounds.1
            * m3.x_axis
                .length()
                .max(m3.y_axis.length())
                .max(m3.z_axis.length());
        let min_depth = (rays.depth_of(centre) - reach).max(cam.near);
        let lights = scene
            .lights
            .iter()
            .filter(|l| l.shadow.enabled)
            .map(|l| match l.kind {
                LightKind::Point { position }
                | LightKind::Spot { position, .. }
                | LightKind::Area { position, .. } => Seer::Point(position),
                LightKind::Directional { direction } => Seer::Towards(-direction),
            })
            .collect();
        let transparent = scene
            .materials
            .get(o.material)
            .is_some_and(crate::scene::Material::is_transparent);
        View {
            rays,
            near: cam.near,
            min_depth,
            planes: view_planes(&rays, cam.near, cam.far),
            lights,
            everywhere: o.two_sided || transparent,
            model,
            m3,
            normal_matrix: m3.inverse().transpose(),
            max_error,
            max_normal_error,
        }
    }

    /// The world size of one pixel at world point `p`.
    fn pixel_at(&self, p: DVec3) -> f64 {
        let depth = self.rays.depth_of(p).max(self.min_depth).max(self.near);
        self.rays.pixel_size(depth)
    }

    /// A world normal of an object-space normal (unit; `None` if zero).
    fn world_normal(&self, n: DVec3) -> Option<DVec3> {
        (self.normal_matrix * n).try_normalize()
    }

    /// The measure of the flat triangle with object-space corners `a` and
    /// unit normals `n` on `surface`.
    pub(super) fn measure(&self, surface: &Surface, a: [DVec3; 3], n: [DVec3; 3]) -> Measure {
        let mut points = [(DVec3::ZERO, DVec3::ZERO); 10];
        let mut errors = [0.0; 7];
        let mut deviation: f64 = 0.0;
        for (k, b) in SAMPLES.iter().enumerate() {
            let flat = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let (q, nq) = surface.closest(flat);
            let world_flat = self.model.transform_point3(flat);
            let dist = (self.m3 * (q - flat)).length();
            deviation = deviation.max(dist);
            let true_n = self.world_normal(nq).unwrap_or(DVec3::Y);
            let interpolated = self.world_normal(n[0] * b[0] + n[1] * b[1] + n[2] * b[2]);
            let angle = interpolated.map_or(180.0, |m| {
                libm::acos(m.dot(true_n).clamp(-1.0, 1.0)).to_degrees()
            });
            let by_distance = dist / self.pixel_at(world_flat);
            let by_normal = angle / self.max_normal_error * self.max_error;
            errors[k] = by_distance.max(by_normal);
            points[k] = (self.model.transform_point3(q), true_n);
        }
        for k in 0..3 {
            let nk = self.world_normal(n[k]).unwrap_or(DVec3::Y);
            points[7 + k] = (self.model.transform_point3(a[k]), nk);
        }
        let w = a.map(|p| self.model.transform_point3(p));
        let flat = (w[1] - w[0]).cross(w[2] - w[0]) * self.m3.determinant().signum();
        if !self.needs(&points, deviation, (w[0], flat)) {
            return Measure {
                error: 0.0,
                worst: 3,
            };
        }
        let worst = (0..7).fold(0, |w, k| if errors[k] > errors[w] { k } else { w });
        Measure {
            error: errors[worst],
            worst,
        }
    }

    /// Whether a part with these world samples (points, unit normals) and
    /// this largest deviation from its flat triangle (a corner and its
    /// outward normal, not unit) can show.
    fn needs(&self, samples: &[(DVec3, DVec3)], deviation: f64, flat: (DVec3, DVec3)) -> bool {
        if self.everywhere {
            return true;
        }
        let centre = samples.iter().map(|s| s.1).sum::<DVec3>();
        let centre = centre.try_normalize().unwrap_or(DVec3::Y);
        let spread = samples
            .iter()
            .map(|s| 1.0 - s.1.dot(centre))
            .fold(0.0, f64::max);
        // sin of the normals' spread: 1 − cos δ = spread.
        let margin = (2.0 * spread).min(1.0).sqrt() + 1e-9;
        let to = |seer: Seer, p: DVec3| match seer {
            Seer::Point(q) => q - p,
            Seer::Towards(d) => d,
        };
        // How far the flat triangle's normal turns from the true ones (its
        // sine): where the flat triangle faces the seer (the renderer draws
        // it), the surface counts as facing within that much more.
        let tilt = flat.1.try_normalize().map_or(1.0, |g| {
            let c = samples.iter().map(|s| s.1.dot(g)).fold(1.0, f64::min);
            (1.0 - c.clamp(-1.0, 1.0) * c.clamp(-1.0, 1.0)).sqrt()
        });
        let faces = |seer: Seer| {
            let slack = if flat.1.dot(to(seer, flat.0)) > 0.0 {
                margin + tilt
            } else {
                margin
            };
            samples.iter().any(|&(p, n)| {
                to(seer, p)
                    .try_normalize()
                    .is_none_or(|t| n.dot(t) > -slack)
            })
        };
        let in_view = !self.planes.iter().any(|&(n, d)| {
            samples
                .iter()
                .all(|&(p, _)| n.dot(p) + d < -deviation * 1.01 - 1e-12)
        });
        (in_view && faces(Seer::Point(self.rays.eye))) || self.lights.iter().any(|&l| faces(l))
    }
}

/// The six planes of the view volume (inside: `n·p + d ≥ 0`).
fn view_planes(rays: &Rays, near: f64, far: f64) -> [Plane; 6] {
    let (f, e) = (rays.forward, rays.eye);
    let r = rays.right / rays.right.length_squared().max(f64::MIN_POSITIVE);
    let u = rays.up / rays.up.length_squared().max(f64::MIN_POSITIVE);
    let plane = |g: DVec3, offset: f64| -> Plane {
        let len = g.length().max(f64::MIN_POSITIVE);
        (g / len, (offset - g.dot(e)) / len)
    };
    [
        plane(f + r, 0.0),
        plane(f - r, 0.0),
        plane(f + u, 0.0),
        plane(f - u, 0.0),
        plane(f, -near),
        plane(-f, far),
    ]
}
