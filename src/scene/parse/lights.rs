//! Decoding `[[lights]]`: point, directional, spot and area lights and
//! their shadow keys.
//!
//! `type` (default `"point"`) decides which geometry keys a light takes; a
//! key of another type is reported as "not used by … lights" rather than
//! as unknown. Each value is held to its rule (module `scene::rules`) as it
//! is read. What it does not do: resolve lights for shading (module
//! `light`) or plan shadow maps (module `shadow`).

use glam::DVec3;

use super::located::{table_array, Table};
use crate::error::Result;
use crate::scene::spectrum::Role;
use crate::scene::{rules, Light, LightKind, Shadow};

/// `[[lights]]`, in file order.
pub(super) fn decode_lights(root: &Table<'_, '_>) -> Result<Vec<Light>> {
    table_array(root, "lights")?
        .iter()
        .map(decode_light)
        .collect()
}

/// The kinds of light in the file format.
#[derive(Clone, Copy, PartialEq)]
enum LightType {
    Point,
    Directional,
    Spot,
    Area,
}

/// The keys only some light types take.
pub(super) const TYPE_KEYS: [&str; 7] = [
    "position",
    "direction",
    "cone",
    "falloff",
    "u",
    "v",
    "samples",
];

/// The keys every light accepts.
pub(super) const KEYS: [&str; 7] = [
    "type",
    "intensity",
    "attenuation",
    "shadows",
    "shadow_map",
    "pcf",
    "shadow_bias",
];

/// One `[[lights]]` table.
fn decode_light(t: &Table<'_, '_>) -> Result<Light> {
    let light_type = match t.get("type") {
        Some(f) => f.choice(
            &[
                ("point", LightType::Point),
                ("directional", LightType::Directional),
                ("spot", LightType::Spot),
                ("area", LightType::Area),
            ],
            "light type",
        )?,
        None => LightType::Point,
    };
    let (own, type_name): (&[&str], &str) = match light_type {
        LightType::Point => (&["position"], "point"),
        LightType::Directional => (&["direction"], "directional"),
        LightType::Spot => (&["position", "direction", "cone", "falloff"], "spot"),
        LightType::Area => (&["position", "u", "v", "samples"], "area"),
    };
    // A key of another light type gets its own message, not "unknown".
    for other in TYPE_KEYS {
        if own.contains(&other) {
            continue;
        }
        if let Some((key, _)) = t.map.get_key_value(other) {
            let message = format!("{other:?} is not used by {type_name} lights");
            return Err(t.ctx.error(&key.span(), &t.key_path(other), message));
        }
    }
    let allowed: Vec<&str> = KEYS.iter().chain(own).copied().collect();
    t.allow(&allowed)?;
    let kind = match light_type {
        LightType::Point => LightKind::Point {
            position: t.require("position")?.triple()?,
        },
        LightType::Directional => LightKind::Directional {
            direction: decode_direction(t)?,
        },
        LightType::Spot => decode_spot(t)?,
        LightType::Area => decode_area(t)?,
    };
    Ok(Light {
        kind,
        intensity: t.color_or("intensity", Role::Emitter, DVec3::ONE)?,
        attenuation: decode_attenuation(t)?,
        shadow: decode_shadow(t)?,
    })
}

/// A spot light: position, direction, cone half-angle, falloff exponent.
fn decode_spot(t: &Table<'_, '_>) -> Result<LightKind> {
    let cone = t.require("cone")?.number_where(rules::cone)?;
    let falloff = match t.get("falloff") {
        Some(f) => f.number_where(rules::non_negative)?,
        None => 1.0,
    };
    Ok(LightKind::Spot {
        position: t.require("position")?.triple()?,
        direction: decode_direction(t)?,
        cone,
        falloff,
    })
}

/// An area light: a rectangle (`u` and `v`) or a segment (`u` only).
fn decode_area(t: &Table<'_, '_>) -> Result<LightKind> {
    let position = t.require("position")?.triple()?;
    let u_field = t.require("u")?;
    let u = u_field.triple()?;
    u_field.check(rules::direction(u))?;
    let v = match t.get("v") {
        Some(f) => {
            let v = f.triple()?;
            f.check(rules::area_v(u, v))?;
            Some(v)
        }
        None => None,
    };
    let samples = match t.get("samples") {
        Some(f) => {
            let n = f.numbers::<2>(rules::positive)?;
            f.check(rules::samples(n, v.is_none()))?;
            n.map(|x| x as u32)
        }
        None if v.is_some() => [4, 4],
        None => [8, 1],
    };
    Ok(LightKind::Area {
        position,
        u,
        v,
        samples,
    })
}

/// The shadow keys of a light.
fn decode_shadow(t: &Table<'_, '_>) -> Result<Shadow> {
    let mut shadow = Shadow::default();
    if let Some(f) = t.get("shadows") {
        shadow.enabled = f.boolean()?;
    }
    if let Some(f) = t.get("shadow_map") {
        shadow.map_size = Some(f.integer_where(rules::shadow_map)? as u32);
    }
    if let Some(f) = t.get("pcf") {
        shadow.pcf = f.integer_where(rules::pcf)? as u32;
    }
    if let Some(f) = t.get("shadow_bias") {
        shadow.bias = f.numbers::<2>(rules::non_negative)?;
    }
    Ok(shadow)
}

/// A light's `direction`: required, non-zero.
fn decode_direction(t: &Table<'_, '_>) -> Result<DVec3> {
    let field = t.require("direction")?;
    let direction = field.triple()?;
    field.check(rules::direction(direction))?;
    Ok(direction)
}

/// A light's `attenuation`: default [1, 0, 0], all ≥ 0, not all 0.
fn decode_attenuation(t: &Table<'_, '_>) -> Result<[f64; 3]> {
    let Some(field) = t.get("attenuation") else {
        return Ok([1.0, 0.0, 0.0]);
    };
    let a = field.numbers::<3>(rules::non_negative)?;
    field.check(rules::attenuation(a))?;
    Ok(a)
}
