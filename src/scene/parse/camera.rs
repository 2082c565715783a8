//! Decoding `[camera]` into a [`Camera`].
//!
//! `eye`, `target` and `fov_y` are required; `up` defaults to +Y, `near`
//! to 0.1 and `far` to 100. Each value is held to its rule (module
//! `scene::rules`) as it is read; a default that breaks one (a +Y parallel
//! to the view, a `near` past the default `far`) is reported at the
//! table's header with a hint to set the key. What it does not do: build matrices
//! (module `camera`).

use glam::DVec3;

use super::located::Table;
use crate::error::Result;
use crate::scene::{rules, Camera};

/// The keys of `[camera]`.
pub(super) const KEYS: &[&str] = &["eye", "target", "up", "fov_y", "near", "far"];

/// `[camera]`.
pub(super) fn decode_camera(t: &Table<'_, '_>) -> Result<Camera> {
    t.allow(KEYS)?;
    let eye = t.require("eye")?.triple()?;
    let target_field = t.require("target")?;
    let target = target_field.triple()?;
    let view = rules::view_direction(eye, target).map_err(|m| target_field.err(m))?;
    let up = decode_up(t, view)?;
    let fov_y = t.require("fov_y")?.number_where(rules::fov_y)?;
    let (near, far) = decode_clip_range(t)?;
    Ok(Camera {
        eye,
        target,
        up,
        fov_y,
        near,
        far,
    })
}

/// `camera.up`: default +Y, not zero nor parallel to the unit `view`.
fn decode_up(t: &Table<'_, '_>, view: DVec3) -> Result<DVec3> {
    let Some(field) = t.get("up") else {
        if rules::camera_up(DVec3::Y, view).is_some() {
            let message = "the default +Y is parallel to the view direction; set camera.up";
            return Err(t.missing("up", message));
        }
        return Ok(DVec3::Y);
    };
    let up = field.triple()?;
    field.check(rules::camera_up(up, view))?;
    Ok(up)
}

/// `camera.near` and `camera.far`.
fn decode_clip_range(t: &Table<'_, '_>) -> Result<(f64, f64)> {
    let near = match t.get("near") {
        Some(f) => f.number_where(rules::positive)?,
        None => 0.1,
    };
    let far = match t.get("far") {
        Some(f) => {
            let v = f.number()?;
            f.check(rules::far(near, v))?;
            v
        }
        None if rules::far(near, 100.0).is_some() => {
            return Err(t.missing(
                "far",
                &format!("the default 100 is not > near ({near}); set camera.far"),
            ));
        }
        None => 100.0,
    };
    Ok((near, far))
}
