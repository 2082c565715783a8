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
    if let Shape::Mesh(m) = &o.shape {
        check(&format!("objects[{i}].mesh"), m.validate_in_scene().err())?;
    }
    check(&format!("objects[{i}]"), primitive_size(&o.shape))
}
