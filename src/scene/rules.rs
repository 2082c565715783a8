//! The rules a scene must follow, each written once, and
//! [`Scene::validate`], which checks a whole scene against them.
//!
//! A rule is a function of the plain values that returns the message for a
//! value that breaks it (`None` when it holds): `fov_y(200.0)` is
//! `Some("must be in (0, 180) degrees, got 200")`. Two callers use the same
//! functions, so a scene file and a scene built in code are told the same
//! thing:
//!
//! - the scene parser (module `parse`) calls each rule as it reads the
//!   value, and reports the message at that value's FILE:LINE:COLUMN and
//!   field (`lights[0].attenuation[1]`); a check of one component (such as
//!   [`non_negative`]) is handed to the reader, which reports it at the
//!   offending component;
//! - [`Scene::validate`] calls them for a scene made in code (and on every
//!   scene the renderer is given), naming the field the same way but
//!   without a line.
//!
//! Integer rules take an `i64` and `samples` takes the numbers as read, so
//! that the parser can check a value before it converts it. Values a file
//! cannot hold (an infinite or NaN number: the reader rejects them) are
//! rules of [`Scene::validate`] only ("must be finite"), as are the
//! material and mesh indices an object refers to.
//!
//! What it does not do: read files, locate errors in them (module `parse`),
//! or check the parser-only rules about the file's own shape (unknown keys,
//! types, primitive parameters, material names).

use glam::DVec3;

use super::primitives::{triangle_count, MAX_COUNT};
use super::{
    Camera, Light, LightKind, Material, Object, Scene, Shape, MAX_IMAGE_SIZE, MAX_SAMPLES,
    MAX_SUPERSAMPLE,
};
use crate::error::{Error, Location, Result};
use crate::input::{
    MAX_LIGHTS, MAX_MATERIALS, MAX_OBJECTS, MAX_PRIMITIVE_TRIANGLES, MAX_TRIANGLES,
};

/// A value that must be finite and > 0 (the display settings' rule).
pub(crate) use crate::scene::display_settings::check_positive as positive;

/// A value that must be ≥ 0 (and finite).
pub(crate) fn non_negative(v: f64) -> Option<String> {
    if v.is_nan() || v < 0.0 {
        Some(format!("must be >= 0, got {v}"))
    } else if v.is_infinite() {
        Some(format!("must be finite, got {v}"))
    } else {
        None
    }
}

/// A value that must not be 0 (a scale factor).
pub(crate) fn non_zero(v: f64) -> Option<String> {
    (v == 0.0).then(|| "must be non-zero".to_owned())
}

/// `image.width`, `image.height`: 1..=[`MAX_IMAGE_SIZE`].
pub(crate) fn image_size(v: i64) -> Option<String> {
    in_range(v, 1, MAX_IMAGE_SIZE.into())
}

/// `render.supersample`: n in 1..=[`MAX_SUPERSAMPLE`], and for n > 1 at
/// most [`MAX_SAMPLES`] samples in a `width` × `height` frame.
pub(crate) fn supersample(n: i64, width: u32, height: u32) -> Option<String> {
    if let Some(m) = in_range(n, 1, MAX_SUPERSAMPLE.into()) {
        return Some(m);
    }
    let samples = (n as u64).pow(2) * u64::from(width) * u64::from(height);
    (n > 1 && samples > MAX_SAMPLES).then(|| {
        format!(
            "{n}×{n} samples of a {width}×{height} image are {samples} samples, more than the {MAX_SAMPLES} a frame may have"
        )
    })
}

/// A position or colour that must be finite.
fn finite(v: DVec3) -> Option<&'static str> {
    (!v.is_finite()).then_some("must be finite")
}

/// `camera.target`: the unit view direction from `eye`, or the message
/// for a target that gives none.
pub(crate) fn view_direction(
    eye: DVec3,
    target: DVec3,
) -> std::result::Result<DVec3, &'static str> {
    let view = (target - eye).normalize_or_zero();
    if view != DVec3::ZERO {
        Ok(view)
    } else if eye == target {
        Err("must differ from camera.eye")
    } else {
        Err("too close to camera.eye")
    }
}

/// `camera.up`: not zero nor parallel to the unit `view` direction.
pub(crate) fn camera_up(up: DVec3, view: DVec3) -> Option<&'static str> {
    let unit = up.normalize_or_zero();
    let ok = unit != DVec3::ZERO && unit.cross(view).length_squared() >= 1e-18;
    (!ok).then_some("must be non-zero and not parallel to the view direction")
}

/// `camera.fov_y`: in (0, 180) degrees.
pub(crate) fn fov_y(v: f64) -> Option<String> {
    (!(v > 0.0 && v < 180.0)).then(|| format!("must be in (0, 180) degrees, got {v}"))
}

/// `camera.far`: finite and beyond `near`.
pub(crate) fn far(near: f64, far: f64) -> Option<String> {
    (!(far > near && far.is_finite())).then(|| format!("must be > near ({near}), got {far}"))
}

/// A light's `direction`, an area light's `u`: finite and not zero.
pub(crate) fn direction(v: DVec3) -> Option<&'static str> {
    finite(v).or((v.length_squared() == 0.0).then_some("must be non-zero"))
}

/// A spot light's `cone`: its half-angle, in (0, 90] degrees.
pub(crate) fn cone(v: f64) -> Option<String> {
    (!(v > 0.0 && v <= 90.0))
        .then(|| format!("must be in (0, 90] degrees (the cone's half-angle), got {v}"))
}

/// A rectangular area light's `v`: finite, not zero nor parallel to `u`.
pub(crate) fn area_v(u: DVec3, v: DVec3) -> Option<&'static str> {
    finite(v)
        .or((u.cross(v).length_squared() == 0.0)
            .then_some("must be non-zero and not parallel to u"))
}

/// An area light's `samples` (each already > 0, see [`positive`]): two
/// whole numbers in 1..=64; one row for a segment (no `v`).
pub(crate) fn samples([a, b]: [f64; 2], segment: bool) -> Option<&'static str> {
    let ok = |x: f64| x.fract() == 0.0 && (1.0..=64.0).contains(&x);
    if !ok(a) || !ok(b) {
        Some("must be two integers in 1..=64")
    } else if segment && b != 1.0 {
        Some("a segment light (no `v`) has one row: samples = [n, 1]")
    } else {
        None
    }
}

/// A light's `attenuation` (each ≥ 0, see [`non_negative`]): not all 0.
pub(crate) fn attenuation(a: [f64; 3]) -> Option<&'static str> {
    (a == [0.0; 3]).then_some("must not be all 0")
}

/// A light's `shadow_map`: texels per side, 16..=8192.
pub(crate) fn shadow_map(v: i64) -> Option<String> {
    in_range(v, 16, 8192)
}

/// A light's `pcf` kernel radius: 0..=16.
pub(crate) fn pcf(v: i64) -> Option<String> {
    in_range(v, 0, 16)
}

/// A material's `kt`: in [0, 1].
pub(crate) fn kt(v: f64) -> Option<String> {
    (!(0.0..=1.0).contains(&v)).then(|| format!("must be in [0, 1], got {v}"))
}

/// A primitive's size: each `segments` / `rings` count at most
/// [`MAX_COUNT`], and at most [`MAX_PRIMITIVE_TRIANGLES`] triangles
/// (counts that are each allowed can multiply to far more). A mesh has
/// no rule here (its file has a bound of its own).
pub(crate) fn primitive_size(shape: &Shape) -> Option<String> {
    let counts: &[(&str, u32)] = match shape {
        Shape::Sphere {
            segments, rings, ..
        }
        | Shape::Torus {
            segments, rings, ..
        } => &[("segments", *segments), ("rings", *rings)],
        Shape::Cylinder { segments, .. } => &[("segments", *segments)],
        _ => &[],
    };
    if let Some((key, n)) = counts.iter().find(|(_, n)| *n > MAX_COUNT) {
        return Some(format!("{key} must be at most {MAX_COUNT}, got {n}"));
    }
    let triangles = triangle_count(shape);
    (!matches!(shape, Shape::Mesh(_)) && triangles > MAX_PRIMITIVE_TRIANGLES).then(|| {
        format!(
            "{triangles} triangles, more than the {MAX_PRIMITIVE_TRIANGLES} a primitive may have (lower segments or rings)"
        )
    })
}

/// The objects of a scene counted as they are read, so that a file cannot
/// make the parser load more than a scene may hold before
/// [`Scene::validate`] sees it.
#[derive(Debug, Default)]
pub(crate) struct Budget {
    objects: usize,
    triangles: u64,
}

impl Budget {
    /// Counts `objects` in; the message once the scene holds more than
    /// [`MAX_OBJECTS`] objects or [`MAX_TRIANGLES`] triangles.
    pub(crate) fn add(&mut self, objects: &[Object]) -> Option<String> {
        self.objects += objects.len();
        for o in objects {
            self.triangles = self.triangles.saturating_add(triangle_count(&o.shape));
        }
        if self.objects > MAX_OBJECTS {
            Some(format!("more than {MAX_OBJECTS} objects"))
        } else if self.triangles > MAX_TRIANGLES {
            Some(format!(
                "{} triangles so far, more than the {MAX_TRIANGLES} a scene may have",
                self.triangles
            ))
        } else {
            None
        }
    }
}

/// The message for an integer outside `min..=max` (also the reader's,
/// for a bounded integer).
pub(crate) fn in_range(v: i64, min: i64, max: i64) -> Option<String> {
    (!(min..=max).contains(&v)).then(|| format!("must be in {min}..={max}, got {v}"))
}

/// An error of [`Scene::validate`]: no line, only the field.
fn bad(field: &str, message: impl Into<String>) -> Error {
    Error::input(Location::default().field(field), message)
}

/// Fails with `message` at `field` if there is one.
fn check<M: Into<String>>(field: &str, message: Option<M>) -> Result<()> {
    match message {
        Some(m) => Err(bad(field, m)),
        None => Ok(()),
    }
}

/// Fails at `field[k]` for the first component `rule` rejects.
fn each<const N: usize>(
    field: &str,
    values: [f64; N],
    rule: fn(f64) -> Option<String>,
) -> Result<()> {
    match values
        .iter()
        .enumerate()
        .find_map(|(k, &v)| Some((k, rule(v)?)))
    {
        Some((k, m)) => Err(bad(&format!("{field}[{k}]"), m)),
        None => Ok(()),
    }
}

impl Scene {
    /// Checks a scene against the rules the file format enforces (sizes,
    /// camera, materials, lights). [`Scene::from_file`] returns only scenes
    /// that pass; call this on a scene built in code. The renderer calls it.
    pub fn validate(&self) -> Result<()> {
        self.display.validate()?;
        check("image.width", image_size(self.image.width.into()))?;
        check("image.height", image_size(self.image.height.into()))?;
        check_camera(&self.camera)?;
        for (i, light) in self.lights.iter().enumerate() {
            check_light(i, light)?;
        }
        let medium_ior = self.render.medium_ior;
        check("render.medium_ior", positive(medium_ior))?;
        check(
            "render.supersample",
            supersample(
                self.render.supersample.into(),
                self.image.width,
                self.image.height,
            ),
        )?;
        for m in &self.materials {
            check_material(m)?;
        }
        if self.objects.is_empty() {
            return Err(bad("objects", "the scene needs at least one object"));
        }
        for (i, o) in self.objects.iter().enumerate() {
            check_object(i, o, self.materials.len())?;
        }
        check_counts(self)
    }
}

/// The numbers of lights, materials, objects and triangles.
fn check_counts(scene: &Scene) -> Result<()> {
    if scene.lights.len() > MAX_LIGHTS {
        let message = format!("{} lights, more than {MAX_LIGHTS}", scene.lights.len());
        return Err(bad("lights", message));
    }
    if scene.materials.len() > MAX_MATERIALS {
        let n = scene.materials.len();
        return Err(bad(
            "materials",
            format!("{n} materials, more than {MAX_MATERIALS}"),
        ));
    }
    let mut budget = Budget::default();
    check("objects", budget.add(&scene.objects))
}

/// `[camera]`.
fn check_camera(c: &Camera) -> Result<()> {
    check("camera.eye", finite(c.eye))?;
    check("camera.target", finite(c.target))?;
    check("camera.up", finite(c.up))?;
    let view = view_direction(c.eye, c.target).map_err(|m| bad("camera.target", m))?;
    check("camera.up", camera_up(c.up, view))?;
    check("camera.fov_y", fov_y(c.fov_y))?;
    check("camera.near", positive(c.near))?;
    check("camera.far", far(c.near, c.far))
}

/// Light `i`, in the order the parser reads its keys.
fn check_light(i: usize, l: &Light) -> Result<()> {
    let key = |key: &str| format!("lights[{i}].{key}");
    check_light_kind(key, &l.kind)?;
    check(&key("intensity"), finite(l.intensity))?;
    each(&key("attenuation"), l.attenuation, non_negative)?;
    check(&key("attenuation"), attenuation(l.attenuation))?;
    if let Some(m) = l.shadow.map_size {
        check(&key("shadow_map"), shadow_map(m.into()))?;
    }
    check(&key("pcf"), pcf(l.shadow.pcf.into()))?;
    each(&key("shadow_bias"), l.shadow.bias, non_negative)
}

/// A light's geometry; `key` makes a key's field path.
fn check_light_kind(key: impl Fn(&str) -> String, kind: &LightKind) -> Result<()> {
    match *kind {
        LightKind::Point { position } => check(&key("position"), finite(position)),
        LightKind::Directional { direction: d } => check(&key("direction"), direction(d)),
        LightKind::Spot {
            position,
            direction: d,
            cone: c,
            falloff,
        } => {
            check(&key("position"), finite(position))?;
            check(&key("direction"), direction(d))?;
            check(&key("cone"), cone(c))?;
            check(&key("falloff"), non_negative(falloff))
        }
        LightKind::Area {
            position,
            u,
            v,
            samples: n,
        } => {
            check(&key("position"), finite(position))?;
            check(&key("u"), direction(u))?;
            if let Some(v) = v {
                check(&key("v"), area_v(u, v))?;
            }
            let n = n.map(f64::from);
            each(&key("samples"), n, positive)?;
            check(&key("samples"), samples(n, v.is_none()))
        }
    }
}

/// One material, named by its name.
fn check_material(m: &Material) -> Result<()> {
    let key = |key: &str| format!("materials.{}.{key}", m.name);
    check(&key("shininess"), non_negative(m.shininess))?;
    check(&key("kt"), kt(m.kt))?;
    check(&key("ior"), positive(m.ior))?;
    match m.thickness {
        Some(t) => check(&key("thickness"), non_negative(t)),
        None => Ok(()),
    }
}

/// Object `i` of a scene with `materials` materials.
fn check_object(i: usize, o: &Object, materials: usize) -> Result<()> {
    if o.material >= materials {
        return Err(bad(
            &format!("objects[{i}].material"),
            format!("no material with index {}", o.material),
        ));
    }
    if !(o.translate.is_finite() && o.rotate.is_finite() && o.scale.is_finite()) {
        return Err(bad(&format!("objects[{i}]"), "transform must be finite"));
    }
    each(&format!("objects[{i}].scale"), o.scale.to_array(), non_zero)?;
    check_shape(&format!("objects[{i}]"), &o.shape)?;
    check(&format!("objects[{i}]"), primitive_size(&o.shape))
}

/// An object's shape; `object` is its field path (`objects[2]`).
fn check_shape(object: &str, shape: &Shape) -> Result<()> {
    let key = |k: &str| format!("{object}.{}{k}", shape.key());
    match shape {
        Shape::Mesh(m) => check(&key(""), m.validate_in_scene().err()),
        Shape::Adaptive(a) => {
            check(
                &key(".tessellation"),
                triangulate_feature("tessellation = \"adaptive\""),
            )?;
            check(&key(".tessellation"), adaptive_surface(&a.surface))?;
            check(&key(".max_error"), positive(a.max_error))?;
            check(
                &key(".max_normal_error"),
                max_normal_error(a.max_normal_error),
            )
        }
        Shape::Terrain { points } => {
            check(&key(""), triangulate_feature("a terrain"))?;
            match terrain_points(points) {
                Some((Some(p), m)) => Err(bad(&key(&format!(".points[{p}]")), m)),
                Some((None, m)) => Err(bad(&key(".points"), m)),
                None => Ok(()),
            }
        }
        Shape::Polygon {
            outer,
            holes,
            extrude,
        } => {
            check(&key(""), triangulate_feature("a polygon"))?;
            if let Some(h) = extrude {
                check(&key(".extrude"), positive(*h))?;
            }
            match polygon(outer, holes) {
                Some((ring, point, m)) => {
                    let ring =
                        ring.map_or_else(|| ".outer".to_string(), |h| format!(".holes[{h}]"));
                    let point = point.map_or_else(String::new, |p| format!("[{p}]"));
                    Err(bad(&key(&format!("{ring}{point}")), m))
                }
                None => Ok(()),
            }
        }
        _ => Ok(()),
    }
}

/// The message for a shape this build cannot triangulate: the
/// `triangulate` feature (spade) is left out. `None` in a build with it.
pub(crate) fn triangulate_feature(what: &str) -> Option<String> {
    (!cfg!(feature = "triangulate")).then(|| {
        format!("{what} needs the `triangulate` feature (spade), which this build of scanline leaves out")
    })
}

/// `max_normal_error`: in (0, 90) degrees.
pub(crate) fn max_normal_error(v: f64) -> Option<String> {
    (!(v > 0.0 && v < 90.0)).then(|| format!("must be in (0, 90) degrees, got {v}"))
}

/// The surface of an adaptive tessellation: a sphere, cylinder or torus.
pub(crate) fn adaptive_surface(shape: &Shape) -> Option<&'static str> {
    (!matches!(
        shape,
        Shape::Sphere { .. } | Shape::Cylinder { .. } | Shape::Torus { .. }
    ))
    .then_some("adaptive tessellation is for a sphere, cylinder or torus")
}

/// A rule broken by one point of a list: its index (`None` for the whole
/// list) and the message.
pub(crate) type PointFault = (Option<usize>, String);

/// `(x, z)` of a point as exact bits, −0 and +0 the same.
fn xz_key(p: DVec3) -> (u64, u64) {
    ((p.x + 0.0).to_bits(), (p.z + 0.0).to_bits())
}

/// A terrain's `points`: at least 3, finite, no two at the same (x, z),
/// not all on one line in X–Z.
pub(crate) fn terrain_points(points: &[DVec3]) -> Option<PointFault> {
    if points.len() < 3 {
        return Some((
            None,
            format!("needs at least 3 points, got {}", points.len()),
        ));
    }
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        return Some((Some(i), "must be finite".into()));
    }
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by_key(|&i| (xz_key(points[i]), i));
    for w in order.windows(2) {
        if xz_key(points[w[0]]) == xz_key(points[w[1]]) {
            let (a, b) = (w[0].min(w[1]), w[0].max(w[1]));
            return Some((
                Some(b),
                format!("has the same (x, z) as point {a}: a terrain has one height per place"),
            ));
        }
    }
    let flat: Vec<glam::DVec2> = points.iter().map(|p| glam::DVec2::new(p.x, p.z)).collect();
    if collinear(&flat) {
        return Some((
            None,
            "all points lie on one line in x–z: no triangle".into(),
        ));
    }
    None
}

/// Whether 2-D points all lie on one line (within 10⁻¹² of the squared
/// extent, relative).
fn collinear(p: &[glam::DVec2]) -> bool {
    let a = p[0];
    let Some(b) = p
        .iter()
        .copied()
        .max_by(|x, y| x.distance_squared(a).total_cmp(&y.distance_squared(a)))
    else {
        return true;
    };
    let d = b - a;
    let len2 = d.length_squared();
    len2 == 0.0 || p.iter().all(|&q| d.perp_dot(q - a).abs() <= 1e-12 * len2)
}

/// A rule broken by a polygon: the ring (`None` for `outer`, `Some(h)`
/// for hole `h`), the point in it (if one is at fault) and the message.
pub(crate) type RingFault = (Option<usize>, Option<usize>, String);

/// The unit front normal (Newell's) of a closed ring, `None` for one of
/// zero area.
pub(crate) fn ring_normal(ring: &[DVec3]) -> Option<DVec3> {
    let mut n = DVec3::ZERO;
    let c = ring.iter().sum::<DVec3>() / ring.len().max(1) as f64;
    for (k, &a) in ring.iter().enumerate() {
        let b = ring[(k + 1) % ring.len()];
        n += (a - c).cross(b - c);
    }
    n.try_normalize()
}

/// A planar polygon's `outer` and `holes`: rings of at least 3 finite
/// points, all within 10⁻⁶ of the polygon's size of the plane of `outer`;
/// no ring crosses or touches itself or another; every hole strictly
/// inside `outer` and outside every other hole.
pub(crate) fn polygon(outer: &[DVec3], holes: &[Vec<DVec3>]) -> Option<RingFault> {
    let rings: Vec<(Option<usize>, &[DVec3])> = std::iter::once((None, outer))
        .chain(
            holes
                .iter()
                .enumerate()
                .map(|(h, r)| (Some(h), r.as_slice())),
        )
        .collect();
    for &(r, ring) in &rings {
        if ring.len() < 3 {
            return Some((
                r,
                None,
                format!("needs at least 3 points, got {}", ring.len()),
            ));
        }
        if let Some(i) = ring.iter().position(|p| !p.is_finite()) {
            return Some((r, Some(i), "must be finite".into()));
        }
    }
    let Some(n) = ring_normal(outer) else {
        return Some((None, None, "has zero area (no front)".into()));
    };
    let (lo, hi) = outer
        .iter()
        .fold((outer[0], outer[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let size = (hi - lo).length();
    let d = n.dot(outer[0]);
    for &(r, ring) in &rings {
        if let Some(i) = ring
            .iter()
            .position(|p| (n.dot(*p) - d).abs() > 1e-6 * size)
        {
            let off = (n.dot(ring[i]) - d).abs();
            return Some((
                r,
                Some(i),
                format!(
                    "is {off:.3e} off the plane of outer (more than 1e-6 × its size {size:.4})"
                ),
            ));
        }
    }
    let (e1, e2) = plane_basis(n);
    let flat: Vec<Vec<glam::DVec2>> = rings
        .iter()
        .map(|(_, ring)| {
            ring.iter()
                .map(|&p| glam::DVec2::new(p.dot(e1), p.dot(e2)))
                .collect()
        })
        .collect();
    polygon_topology(&flat).map(|(k, i, m)| (rings[k].0, i, m))
}

/// An orthonormal basis (e1, e2) of the plane with unit normal `n`, with
/// e1 × e2 = n: a ring counter-clockwise seen from the front is
/// counter-clockwise in (p·e1, p·e2).
pub(crate) fn plane_basis(n: DVec3) -> (DVec3, DVec3) {
    let axis = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        DVec3::X
    } else if n.y.abs() <= n.z.abs() {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let e2 = n.cross(axis).normalize_or(DVec3::Y);
    let e1 = e2.cross(n);
    (e1, e2)
}

/// Orientation of c against the line a→b: > 0 left, < 0 right, 0 on it.
fn orient(a: glam::DVec2, b: glam::DVec2, c: glam::DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Whether segments a–b and c–d meet (cross, touch or overlap).
fn segments_meet(a: glam::DVec2, b: glam::DVec2, c: glam::DVec2, d: glam::DVec2) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    let within = |p: glam::DVec2, q: glam::DVec2, x: glam::DVec2| {
        x.x >= p.x.min(q.x) && x.x <= p.x.max(q.x) && x.y >= p.y.min(q.y) && x.y <= p.y.max(q.y)
    };
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    (o1 == 0.0 && within(a, b, c))
        || (o2 == 0.0 && within(a, b, d))
        || (o3 == 0.0 && within(c, d, a))
        || (o4 == 0.0 && within(c, d, b))
}

/// Even-odd point-in-ring test.
pub(crate) fn inside_ring(p: glam::DVec2, ring: &[glam::DVec2]) -> bool {
    let mut inside = false;
    for (k, &a) in ring.iter().enumerate() {
        let b = ring[(k + 1) % ring.len()];
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    inside
}

/// The topology rules of [`polygon`] on the rings in the plane (ring 0
/// the outer one): `(ring, point, message)`.
fn polygon_topology(rings: &[Vec<glam::DVec2>]) -> Option<(usize, Option<usize>, String)> {
    let edges: Vec<(usize, usize, glam::DVec2, glam::DVec2)> = rings
        .iter()
        .enumerate()
        .flat_map(|(r, ring)| {
            (0..ring.len()).map(move |k| (r, k, ring[k], ring[(k + 1) % ring.len()]))
        })
        .collect();
    for &(r, k, a, b) in &edges {
        if a == b {
            return Some((
                r,
                Some((k + 1) % rings[r].len()),
                "repeats the point before it".into(),
            ));
        }
    }
    for (x, &(r, k, a, b)) in edges.iter().enumerate() {
        for &(s, m, c, d) in &edges[x + 1..] {
            let n = rings[r].len();
            let next = r == s && (m == (k + 1) % n || k == (m + 1) % n);
            let meet = if next {
                // Neighbours share one end: they may only fold back onto
                // each other along one line.
                let (p, q, far) = if m == (k + 1) % n {
                    (a, b, d)
                } else {
                    (c, d, b)
                };
                orient(p, q, far) == 0.0 && (q - p).dot(far - q) < 0.0
            } else {
                segments_meet(a, b, c, d)
            };
            if meet {
                let name = |r: usize| {
                    if r == 0 {
                        "outer".to_string()
                    } else {
                        format!("hole {}", r - 1)
                    }
                };
                return Some((
                    s,
                    Some(m),
                    format!(
                        "the edge from point {m} of {} meets the edge from point {k} of {}",
                        name(s),
                        name(r)
                    ),
                ));
            }
        }
    }
    for h in 1..rings.len() {
        if !inside_ring(rings[h][0], &rings[0]) {
            return Some((h, None, "reaches outside outer".into()));
        }
        for g in 1..rings.len() {
            if g != h && inside_ring(rings[h][0], &rings[g]) {
                return Some((h, None, format!("lies inside hole {}", g - 1)));
            }
        }
    }
    None
}
