//! View and projection: object → world → view → clip transforms.
//!
//! Right-handed world; the camera looks from `eye` to `target` down its
//! local −Z. The projection maps view space to clip space with
//! w = −z_view (the distance along the view axis), so near/far clipping is
//! done on w in homogeneous space (module `clip`). No depth is taken from
//! clip z: the depth buffer stores 1/w (module `raster`). `tan` of the field
//! of view goes through `libm`. The object-to-world matrix is the scene's
//! own ([`crate::scene::Object::model_matrix`]).

use glam::{DMat4, DVec3, DVec4};

use crate::scene::Camera;

/// The world-to-view matrix of a camera (right-handed look-at).
#[must_use]
pub fn view_matrix(camera: &Camera) -> DMat4 {
    look_at(camera.eye, camera.target - camera.eye, camera.up)
}

/// A right-handed look-at matrix from `eye` along `forward` (not zero, not
/// parallel to `up`): the view looks down its −Z.
#[must_use]
pub fn look_at(eye: DVec3, forward: DVec3, up: DVec3) -> DMat4 {
    let f = forward.normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    DMat4::from_cols(
        DVec4::new(s.x, u.x, -f.x, 0.0),
        DVec4::new(s.y, u.y, -f.y, 0.0),
        DVec4::new(s.z, u.z, -f.z, 0.0),
        DVec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// The view-to-clip projection for a `width`×`height` image.
///
/// x_clip = x_view / (aspect · tan(fov/2)), y_clip = y_view / tan(fov/2),
/// z_clip = 0 (unused), w_clip = −z_view. After the divide, x and y are in
/// [−1, 1] across the image.
#[must_use]
pub fn projection_matrix(camera: &Camera, width: u32, height: u32) -> DMat4 {
    let t = libm::tan(camera.fov_y.to_radians() * 0.5);
    let aspect = f64::from(width) / f64::from(height);
    perspective(t, aspect)
}

/// The perspective projection with tan(fov_y/2) = `t` and the aspect
/// ratio width/height: x/(aspect·t), y/t, w = −z_view.
#[must_use]
pub fn perspective(t: f64, aspect: f64) -> DMat4 {
    DMat4::from_cols(
        DVec4::new(1.0 / (aspect * t), 0.0, 0.0, 0.0),
        DVec4::new(0.0, 1.0 / t, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 0.0, -1.0),
        DVec4::ZERO,
    )
}

/// The camera's pixel rays: the world point seen at a pixel from its
/// depth 1/w, and back from a world point to the pixel it is seen at.
/// Used by the passes that work on visible points (shadow masks,
/// transparency).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rays {
    /// The eye.
    pub eye: DVec3,
    /// Unit view axis.
    pub forward: DVec3,
    /// right · aspect · tan(fov/2)
    pub right: DVec3,
    /// up · tan(fov/2)
    pub up: DVec3,
    width: u32,
    height: u32,
    half_w: f64,
    half_h: f64,
}

impl Rays {
    pub(crate) fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let f = (camera.target - camera.eye).normalize_or_zero();
        let r = f.cross(camera.up).normalize_or_zero();
        let u = r.cross(f);
        let t = libm::tan(camera.fov_y.to_radians() * 0.5);
        let a = f64::from(width) / f64::from(height);
        Rays {
            eye: camera.eye,
            forward: f,
            right: r * (a * t),
            up: u * t,
            width,
            height,
            half_w: f64::from(width) * 0.5,
            half_h: f64::from(height) * 0.5,
        }
    }

    /// The point at view depth 1/q on the ray through pixel (x, y)'s centre.
    #[inline]
    pub(crate) fn point(&self, x: usize, y: usize, q: f32) -> DVec3 {
        let w = 1.0 / f64::from(q);
        let nx = (x as f64 + 0.5) / self.half_w - 1.0;
        let ny = 1.0 - (y as f64 + 0.5) / self.half_h;
        self.eye + (self.forward + self.right * nx + self.up * ny) * w
    }

    /// The pixel (x, y) whose square contains the projection of `p`, or
    /// `None` when `p` is not in front of the eye or projects outside the
    /// image (or is not finite).
    #[inline]
    pub(crate) fn pixel_of(&self, p: DVec3) -> Option<(usize, usize)> {
        let (sx, sy) = self.screen_of(p)?;
        let inside =
            sx >= 0.0 && sx < f64::from(self.width) && sy >= 0.0 && sy < f64::from(self.height);
        // In range and ≥ 0, so truncation is the floor.
        inside.then_some((sx as usize, sy as usize))
    }

    /// Continuous screen position (pixels from the top-left corner) of a
    /// world point in front of the eye, inside the image or not.
    #[inline]
    pub(crate) fn screen_of(&self, p: DVec3) -> Option<(f64, f64)> {
        let d = p - self.eye;
        let w = d.dot(self.forward);
        if w.is_nan() || w <= 0.0 {
            return None;
        }
        let nx = d.dot(self.right) / (w * self.right.length_squared());
        let ny = d.dot(self.up) / (w * self.up.length_squared());
        Some(((nx + 1.0) * self.half_w, (1.0 - ny) * self.half_h))
    }

    /// The world size of a pixel at view depth `w` (for the adaptive
    /// tessellation and `explain`).
    #[cfg(any(feature = "triangulate", feature = "overlay"))]
    #[inline]
    pub(crate) fn pixel_size(&self, w: f64) -> f64 {
        2.0 * w * self.up.length() / f64::from(self.height)
    }

    /// Depth along the view axis of a world point.
    #[inline]
    pub(crate) fn depth_of(&self, p: DVec3) -> f64 {
        (p - self.eye).dot(self.forward)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_round_trip_pixels() {
        let rays = Rays::new(&cam(), 64, 48);
        for (x, y) in [(0, 0), (63, 47), (10, 20), (32, 24)] {
            let p = rays.point(x, y, 0.25);
            assert!((rays.depth_of(p) - 4.0).abs() < 1e-12);
            assert_eq!(rays.pixel_of(p), Some((x, y)));
        }
        assert_eq!(
            rays.pixel_of(DVec3::new(0.0, 0.0, 6.0)),
            None,
            "behind the eye"
        );
        assert_eq!(rays.pixel_of(DVec3::new(100.0, 0.0, 0.0)), None, "outside");
        assert_eq!(rays.pixel_of(DVec3::NAN), None);
    }

    fn cam() -> Camera {
        Camera {
            eye: DVec3::new(0.0, 0.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 90.0,
            near: 0.1,
            far: 100.0,
        }
    }

    #[test]
    fn view_puts_target_on_negative_z() {
        let v = view_matrix(&cam());
        let p = v.transform_point3(DVec3::ZERO);
        assert!((p - DVec3::new(0.0, 0.0, -5.0)).length() < 1e-12);
        let q = v.transform_point3(DVec3::new(1.0, 2.0, 0.0));
        assert!((q - DVec3::new(1.0, 2.0, -5.0)).length() < 1e-12);
    }

    #[test]
    fn projection_w_is_distance() {
        let p = projection_matrix(&cam(), 200, 100);
        let c = p * DVec4::new(1.0, 1.0, -2.0, 1.0);
        assert!((c.w - 2.0).abs() < 1e-12);
        // fov 90 → tan 45° = 1; aspect 2.
        assert!((c.y / c.w - 0.5).abs() < 1e-12);
        assert!((c.x / c.w - 0.25).abs() < 1e-12);
    }
}
