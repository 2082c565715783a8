//! Decoding `[materials.NAME]` tables, and the registry objects look
//! materials up in by name.
//!
//! Materials keep their file order; OBJ parts add theirs (or a grey
//! default) after them, once each. What it does not do: read MTL files
//! (module `obj`).

use std::collections::HashMap;

use glam::DVec3;

use super::located::{Field, Table};
use crate::error::Result;
use crate::scene::spectrum::Role;
use crate::scene::{rules, Material};

/// The scene's materials while objects are decoded.
pub(super) struct Materials {
    /// All materials: those of `[materials]` first, in file order, then
    /// those loaded from MTL files.
    pub(super) list: Vec<Material>,
    /// How many of `list` come from `[materials]`.
    declared: usize,
    /// Index by name of the `[materials]` entries.
    by_name: HashMap<String, usize>,
    /// Index by name of the materials added for OBJ parts.
    #[cfg_attr(not(feature = "obj"), allow(dead_code))]
    from_obj: HashMap<String, usize>,
}

impl Materials {
    /// The index of the material an object names, at `objects[i].material`.
    pub(super) fn lookup(&self, field: &Field<'_, '_>) -> Result<usize> {
        let name = field.string()?;
        if let Some(&i) = self.by_name.get(name) {
            return Ok(i);
        }
        let names: Vec<&str> = self.list[..self.declared]
            .iter()
            .map(|m| m.name.as_str())
            .collect();
        Err(field.err(if names.is_empty() {
            format!("unknown material {name:?} (no [materials] are defined)")
        } else {
            format!("unknown material {name:?} (defined: {})", names.join(", "))
        }))
    }

    /// The index of an OBJ part's material (a grey default if it has none),
    /// adding it on first use.
    #[cfg(feature = "obj")]
    pub(super) fn obj_part_material(&mut self, material: Option<Material>) -> usize {
        let material = material.unwrap_or_else(default_obj_material);
        if let Some(&i) = self.from_obj.get(&material.name) {
            return i;
        }
        let i = self.list.len();
        self.from_obj.insert(material.name.clone(), i);
        self.list.push(material);
        i
    }
}

/// The material of OBJ parts without one: grey, matte.
#[cfg(feature = "obj")]
fn default_obj_material() -> Material {
    Material {
        ka: DVec3::splat(0.1),
        kd: DVec3::splat(0.7),
        ks: DVec3::ZERO,
        ..Material::new("default")
    }
}

/// `[materials.NAME]` tables, in file order.
pub(super) fn decode_materials(root: &Table<'_, '_>) -> Result<Materials> {
    let mut materials = Materials {
        list: Vec::new(),
        declared: 0,
        by_name: HashMap::new(),
        from_obj: HashMap::new(),
    };
    let Some(field) = root.get("materials") else {
        return Ok(materials);
    };
    let table = field.table()?;
    for (key, value) in table.entries() {
        let field = Field {
            ctx: table.ctx,
            value,
            path: table.key_path(key.get_ref()),
        };
        let material = decode_material(key.get_ref(), &field.table()?)?;
        materials
            .by_name
            .insert(material.name.clone(), materials.list.len());
        materials.list.push(material);
    }
    materials.declared = materials.list.len();
    Ok(materials)
}

/// One `[materials.NAME]` table.
fn decode_material(name: &str, t: &Table<'_, '_>) -> Result<Material> {
    t.allow(&[
        "ka",
        "kd",
        "ks",
        "shininess",
        "diffuse_color",
        "specular_color",
        "kt",
        "ior",
        "thickness",
    ])?;
    let mut m = Material::new(name);
    m.ka = t.triple_or("ka", DVec3::ZERO)?;
    m.kd = t.triple_or("kd", DVec3::ZERO)?;
    m.ks = t.triple_or("ks", DVec3::ZERO)?;
    if let Some(f) = t.get("shininess") {
        m.shininess = f.number_where(rules::non_negative)?;
    }
    m.diffuse_color = t.color_or("diffuse_color", Role::Reflectance, DVec3::ONE)?;
    m.specular_color = t.color_or("specular_color", Role::Reflectance, DVec3::ONE)?;
    if let Some(f) = t.get("kt") {
        m.kt = f.number_where(rules::kt)?;
    }
    if let Some(f) = t.get("ior") {
        m.ior = f.number_where(rules::positive)?;
    }
    if let Some(f) = t.get("thickness") {
        m.thickness = Some(f.number_where(rules::non_negative)?);
    }
    Ok(m)
}
