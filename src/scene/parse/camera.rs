//! Decoding `[camera]` into a [`Camera`].
//!
//! `eye`, `target` and `fov_y` are required; `up` defaults to +Y, `near`
//! to 0.1 and `far` to 100. A default that breaks a rule (a +Y parallel to
//! the view, a `near` past the default `far`) is reported at the table's
//! header with a hint to set the key. What it does not do: build matrices
//! (module `camera`).

use glam::DVec3;

use super::located::{positive_check, Field, Table};
use crate::error::Result;
use crate::scene::Camera;

/// The keys of `[camera]`.
pub(super) const KEYS: &[&str] = &["eye", "target", "up", "fov_y", "near", "far"];

/// `[camera]`.
pub(super) fn decode_camera(t: &Table<'_, '_>) -> Result<Camera> {
    t.allow(KEYS)?;
    let eye = t.require("eye")?.triple()?;
    let target_field = t.require("target")?;
    let target = target_field.triple()?;
    let view = (target - eye).normalize_or_zero();
    if view == DVec3::ZERO {
        let message = if eye == target {
            "must differ from camera.eye"
        } else {
            "too close to camera.eye"
        };
        return Err(target_field.err(message));
    }
    let up = decode_up(t, view)?;
    let fov_field = t.require("fov_y")?;
    let fov_y = fov_field.number()?;
    if !(fov_y > 0.0 && fov_y < 180.0) {
        return Err(fov_field.err(format!("must be in (0, 180) degrees, got {fov_y}")));
    }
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
    let field = t.get("up");
    let up = field.as_ref().map_or(Ok(DVec3::Y), Field::triple)?;
    let unit = up.normalize_or_zero();
    if unit != DVec3::ZERO && unit.cross(view).length_squared() >= 1e-18 {
        return Ok(up);
    }
    Err(match field {
        Some(f) => f.err("must be non-zero and not parallel to the view direction"),
        None => t.missing(
            "up",
            "the default +Y is parallel to the view direction; set camera.up",
        ),
    })
}

/// `camera.near` and `camera.far`.
fn decode_clip_range(t: &Table<'_, '_>) -> Result<(f64, f64)> {
    let near = match t.get("near") {
        Some(f) => {
            let v = f.number()?;
            positive_check(v).map_or(Ok(v), |message| Err(f.err(message)))?
        }
        None => 0.1,
    };
    let far = match t.get("far") {
        Some(f) => {
            let v = f.number()?;
            if v <= near {
                return Err(f.err(format!("must be > near ({near}), got {v}")));
            }
            v
        }
        None if near >= 100.0 => {
            return Err(t.missing(
                "far",
                &format!("the default 100 is not > near ({near}); set camera.far"),
            ));
        }
        None => 100.0,
    };
    Ok((near, far))
}
