//! Decoding `[[objects]]`: one shape (a mesh or a primitive), a material
//! and a placement per entry.
//!
//! A primitive's parameters are read from its inline table; a `mesh` path
//! is resolved against the scene file's directory and loaded through
//! module `obj`, one object per part, each part with its MTL material
//! unless the entry names one. Terrains, polygons and the `tessellation`
//! keys are decoded by module `shapes`. What it does not do: tessellate
//! (modules `primitives` and `tessellate`).

#[cfg(feature = "obj")]
use std::path::Path;

use glam::DVec3;

use super::located::{table_array, Ctx, Field, Table};
use super::materials::Materials;
use super::shapes::{self, default_counts, is_adaptive, with_tessellation, TESSELLATION_KEYS};
use crate::error::Result;
#[cfg(feature = "obj")]
use crate::error::{Error, Location};
use crate::scene::{rules, Object, Shape};

/// The shape keys: an object has exactly one.
const SHAPES: &[&str] = &[
    "mesh", "sphere", "plane", "cube", "cylinder", "torus", "terrain", "polygon",
];
/// The keys of an `[[objects]]` entry.
const OBJECT_KEYS: &[&str] = &[
    "mesh",
    "sphere",
    "plane",
    "cube",
    "cylinder",
    "torus",
    "terrain",
    "polygon",
    "material",
    "translate",
    "rotate",
    "scale",
    "two_sided",
];

/// `[[objects]]`: at least one. A mesh may become several objects.
pub(super) fn decode_objects(
    root: &Table<'_, '_>,
    materials: &mut Materials,
) -> Result<Vec<Object>> {
    let tables = table_array(root, "objects")?;
    if tables.is_empty() {
        let message = "the scene needs at least one [[objects]] entry";
        return Err(match root.get("objects") {
            Some(f) => f.err(message),
            None => root.missing("objects", message),
        });
    }
    let mut objects = Vec::new();
    let mut budget = rules::Budget::default();
    for t in &tables {
        let first = objects.len();
        decode_object(t, materials, &mut objects)?;
        if let Some(m) = budget.add(&objects[first..]) {
            return Err(t.ctx.error(&t.span, &t.path, m));
        }
    }
    Ok(objects)
}

/// An object's placement, shared by all objects made from one entry.
struct Placement {
    translate: DVec3,
    rotate: DVec3,
    scale: DVec3,
    two_sided: bool,
}

impl Placement {
    /// An object with this placement.
    fn object(&self, shape: Shape, material: usize) -> Object {
        Object {
            shape,
            material,
            translate: self.translate,
            rotate: self.rotate,
            scale: self.scale,
            two_sided: self.two_sided,
        }
    }
}

/// One `[[objects]]` table, appended to `objects`.
fn decode_object(
    t: &Table<'_, '_>,
    materials: &mut Materials,
    objects: &mut Vec<Object>,
) -> Result<()> {
    t.allow(OBJECT_KEYS)?;
    let (shape_name, shape_field) = find_shape(t)?;
    let material = t
        .get("material")
        .map(|f| materials.lookup(&f))
        .transpose()?;
    let placement = decode_placement(t)?;
    if shape_name == "mesh" {
        return push_mesh(
            t.ctx,
            &shape_field,
            material,
            &placement,
            materials,
            objects,
        );
    }
    let shape = match shape_name {
        "terrain" => shapes::decode_terrain(&shape_field)?,
        "polygon" => shapes::decode_polygon(&shape_field)?,
        _ => decode_primitive(shape_name, &shape_field.table()?)?,
    };
    if let Some(m) = rules::primitive_size(&shape) {
        return Err(shape_field.err(m));
    }
    let material = material.ok_or_else(|| t.missing("material", "missing required key"))?;
    objects.push(placement.object(shape, material));
    Ok(())
}

/// The one shape key of an object.
fn find_shape<'a, 'i>(t: &Table<'a, 'i>) -> Result<(&'static str, Field<'a, 'i>)> {
    let mut shapes = t
        .entries()
        .into_iter()
        .filter(|(k, _)| SHAPES.contains(&k.get_ref().as_ref()));
    let Some((first, _)) = shapes.next() else {
        let message = format!("no shape (expected exactly one of: {})", SHAPES.join(", "));
        return Err(t.ctx.error(&t.span, &t.path, message));
    };
    if let Some((second, _)) = shapes.next() {
        let message = format!(
            "more than one shape ({:?} and {:?}); an object has exactly one",
            first.get_ref(),
            second.get_ref()
        );
        return Err(t
            .ctx
            .error(&second.span(), &t.key_path(second.get_ref()), message));
    }
    let name = SHAPES
        .iter()
        .copied()
        .find(|s| *s == first.get_ref().as_ref())
        .unwrap_or("mesh");
    let field = t.require(name)?;
    Ok((name, field))
}

/// `translate`, `rotate`, `scale`, `two_sided`.
fn decode_placement(t: &Table<'_, '_>) -> Result<Placement> {
    Ok(Placement {
        translate: t.triple_or("translate", DVec3::ZERO)?,
        rotate: t.triple_or("rotate", DVec3::ZERO)?,
        scale: match t.get("scale") {
            Some(f) => DVec3::from_array(f.numbers::<3>(rules::non_zero)?),
            None => DVec3::ONE,
        },
        two_sided: t.get("two_sided").map_or(Ok(false), |f| f.boolean())?,
    })
}

/// A built-in primitive's parameter table.
fn decode_primitive(name: &str, t: &Table<'_, '_>) -> Result<Shape> {
    let allow = |keys: &[&str]| t.allow(&[keys, &TESSELLATION_KEYS[..]].concat());
    match name {
        "sphere" => {
            allow(&["radius", "segments", "rings"])?;
            let adaptive = is_adaptive(t)?;
            let (segments, rings) = default_counts(adaptive, (64, 32));
            let sphere = Shape::Sphere {
                radius: t.positive("radius")?,
                segments: t.count_or("segments", 3, segments)?,
                rings: t.count_or("rings", 2, rings)?,
            };
            with_tessellation(t, adaptive, sphere)
        }
        "plane" => {
            t.allow(&["size"])?;
            Ok(Shape::Plane {
                size: t.require("size")?.numbers::<2>(rules::positive)?,
            })
        }
        "cube" => {
            t.allow(&["size"])?;
            let size = t
                .get("size")
                .map_or(Ok([1.0; 3]), |f| f.numbers::<3>(rules::positive))?;
            Ok(Shape::Cube {
                size: DVec3::from_array(size),
            })
        }
        "cylinder" => {
            allow(&["radius", "height", "segments"])?;
            let adaptive = is_adaptive(t)?;
            let (segments, _) = default_counts(adaptive, (64, 0));
            let cylinder = Shape::Cylinder {
                radius: t.positive("radius")?,
                height: t.positive("height")?,
                segments: t.count_or("segments", 3, segments)?,
            };
            with_tessellation(t, adaptive, cylinder)
        }
        _ => {
            allow(&["major_radius", "minor_radius", "segments", "rings"])?;
            let adaptive = is_adaptive(t)?;
            let (segments, rings) = default_counts(adaptive, (64, 32));
            let torus = Shape::Torus {
                major_radius: t.positive("major_radius")?,
                minor_radius: t.positive("minor_radius")?,
                segments: t.count_or("segments", 3, segments)?,
                rings: t.count_or("rings", 3, rings)?,
            };
            with_tessellation(t, adaptive, torus)
        }
    }
}

/// `mesh = "path"`: one object per part of the OBJ file.
#[cfg(feature = "obj")]
fn push_mesh(
    ctx: &Ctx<'_>,
    field: &Field<'_, '_>,
    material: Option<usize>,
    placement: &Placement,
    materials: &mut Materials,
    objects: &mut Vec<Object>,
) -> Result<()> {
    let relative = field.string()?;
    if relative.is_empty() {
        return Err(field.err("must not be empty"));
    }
    let path = ctx.base_dir.join(relative);
    let data = crate::scene::obj::load_obj(&path).map_err(|e| obj_error(e, &path, field))?;
    if data.parts.is_empty() {
        return Err(field.err(format!("{} contains no faces", path.display())));
    }
    ctx.warn(data.warnings);
    for part in data.parts {
        let index = material.unwrap_or_else(|| materials.obj_part_material(part.material));
        objects.push(placement.object(Shape::Mesh(std::sync::Arc::new(part.mesh)), index));
    }
    Ok(())
}

/// An OBJ loading error: kept if it names a file, else placed at the
/// scene's `mesh` value with the OBJ path in the message.
#[cfg(feature = "obj")]
fn obj_error(e: Error, path: &Path, field: &Field<'_, '_>) -> Error {
    match e {
        Error::Input { location, message } if location.path.is_none() => {
            let inner = Location {
                path: Some(path.to_path_buf()),
                ..location
            };
            field.err(format!("{inner}: {message}"))
        }
        // A mesh file that cannot be read is a bad scene value: say where
        // in the scene it is named.
        Error::Io { path, source } => {
            field.err(format!("cannot read {}: {source}", path.display()))
        }
        other => other,
    }
}

/// `mesh = "path"` without the `obj` feature: an error.
#[cfg(not(feature = "obj"))]
fn push_mesh(
    _ctx: &Ctx<'_>,
    field: &Field<'_, '_>,
    _material: Option<usize>,
    _placement: &Placement,
    _materials: &mut Materials,
    _objects: &mut Vec<Object>,
) -> Result<()> {
    Err(field.err("OBJ support is not compiled in (enable the `obj` feature)"))
}
