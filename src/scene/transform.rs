//! Object placement: the object-to-world matrix of an [`Object`](super::Object)'s
//! `translate`, `rotate` and `scale`, with `libm` sin/cos so that every
//! platform gets the same bits.
//!
//! What it does not do: view or projection (module `camera`).

use glam::{DMat4, DVec3, DVec4};

/// The object-to-world matrix: scale, then rotate about X, then Y, then Z
/// (degrees), then translate.
#[must_use]
pub(crate) fn model_matrix(translate: DVec3, rotate_deg: DVec3, scale: DVec3) -> DMat4 {
    let rx = rotation(rotate_deg.x, 0);
    let ry = rotation(rotate_deg.y, 1);
    let rz = rotation(rotate_deg.z, 2);
    DMat4::from_translation(translate) * rz * ry * rx * DMat4::from_scale(scale)
}

/// Rotation about axis 0 (X), 1 (Y) or 2 (Z), degrees, with libm sin/cos.
fn rotation(deg: f64, axis: usize) -> DMat4 {
    if deg == 0.0 {
        return DMat4::IDENTITY;
    }
    let r = deg.to_radians();
    let (s, c) = (libm::sin(r), libm::cos(r));
    match axis {
        0 => DMat4::from_cols(
            DVec4::new(1.0, 0.0, 0.0, 0.0),
            DVec4::new(0.0, c, s, 0.0),
            DVec4::new(0.0, -s, c, 0.0),
            DVec4::W,
        ),
        1 => DMat4::from_cols(
            DVec4::new(c, 0.0, -s, 0.0),
            DVec4::Y,
            DVec4::new(s, 0.0, c, 0.0),
            DVec4::W,
        ),
        _ => DMat4::from_cols(
            DVec4::new(c, s, 0.0, 0.0),
            DVec4::new(-s, c, 0.0, 0.0),
            DVec4::Z,
            DVec4::W,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_rotation_order_x_then_y() {
        let m = model_matrix(DVec3::ZERO, DVec3::new(90.0, 90.0, 0.0), DVec3::ONE);
        // +Y rotated 90° about X → +Z, then 90° about Y → +X.
        let p = m.transform_vector3(DVec3::Y);
        assert!((p - DVec3::X).length() < 1e-12, "{p}");
    }
}
