//! The reference's camera rays, in f64, from the [`Camera`] fields and the
//! projection's definition (module `camera`): one ray per sample position,
//! exactly where the rasterizer samples.
//!
//! The rasterizer's projection maps a view-space point to
//! x_ndc = x_view / (aspect · tan(fov_y/2) · w), y_ndc = y_view / (tan(fov_y/2) · w)
//! with w = −z_view the distance along the view axis, and the image to
//! screen x = (x_ndc + 1) · width/2, y = (1 − y_ndc) · height/2 (y down, in
//! pixels from the top-left corner). Pixel (x, y) is sampled at its centre
//! (x + ½, y + ½). Inverting that, the point at view depth w seen at screen
//! position (sx, sy) is
//!
//! ```text
//!   eye + (f + r·(a·t)·nx + u·t·ny) · w,   nx = sx/(width/2) − 1,  ny = 1 − sy/(height/2)
//! ```
//!
//! with f the unit view axis, r = normalize(f × up), u = r × f, t =
//! tan(fov_y/2) and a the aspect ratio. The ray direction
//! `d = f + r·(a·t)·nx + u·t·ny` has d·f = 1, so the ray parameter *is* the
//! view depth w: near and far clip the parameter directly.
//!
//! Supersampling: sample (i, j) of n × n in pixel (x, y) is at
//! (x + (i + ½)/n, y + (j + ½)/n); n = 1 is the pixel centre.
//!
//! What it does not do: intersect anything (module `scene`), or use the
//! rasterizer's matrices (they are only compared against in the tests).

use glam::DVec3;

use crate::scene::Camera;

/// A ray: origin and direction (not necessarily unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Where it starts.
    pub origin: DVec3,
    /// Which way it goes; the point at parameter t is origin + t·dir.
    pub dir: DVec3,
}

impl Ray {
    /// The point at parameter `t`.
    #[inline]
    #[must_use]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }
}

/// The camera's rays for a `width` × `height` image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelRays {
    /// The eye.
    pub eye: DVec3,
    /// Unit view axis f.
    pub forward: DVec3,
    /// r · aspect · tan(fov_y/2).
    pub right: DVec3,
    /// u · tan(fov_y/2).
    pub up: DVec3,
    /// Near clipping distance along the view axis.
    pub near: f64,
    /// Far clipping distance along the view axis.
    pub far: f64,
    half_w: f64,
    half_h: f64,
}

impl PixelRays {
    /// The rays of `camera` for a `width` × `height` image. The camera is
    /// expected to be valid ([`Scene::validate`](crate::Scene::validate)):
    /// eye ≠ target, up not parallel to the view. An invalid one gives
    /// zero vectors here (never NaN from a normalisation).
    #[must_use]
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let f = (camera.target - camera.eye).normalize_or_zero();
        let r = f.cross(camera.up).normalize_or_zero();
        let u = r.cross(f);
        let t = libm::tan(camera.fov_y.to_radians() * 0.5);
        let a = f64::from(width) / f64::from(height.max(1));
        PixelRays {
            eye: camera.eye,
            forward: f,
            right: r * (a * t),
            up: u * t,
            near: camera.near,
            far: camera.far,
            half_w: f64::from(width) * 0.5,
            half_h: f64::from(height) * 0.5,
        }
    }

    /// The ray from the eye through screen position (`sx`, `sy`), in
    /// pixels from the image's top-left corner (y down); its parameter is
    /// the view depth.
    #[inline]
    #[must_use]
    pub fn ray(&self, sx: f64, sy: f64) -> Ray {
        let nx = sx / self.half_w - 1.0;
        let ny = 1.0 - sy / self.half_h;
        Ray {
            origin: self.eye,
            dir: self.forward + self.right * nx + self.up * ny,
        }
    }

    /// The view depth w of a world point: its distance along the view axis.
    #[inline]
    #[must_use]
    pub fn depth_of(&self, p: DVec3) -> f64 {
        (p - self.eye).dot(self.forward)
    }

    /// Whether a point at view depth `w` survives near and far clipping.
    #[inline]
    #[must_use]
    pub fn in_range(&self, w: f64) -> bool {
        w >= self.near && w <= self.far
    }
}

/// The screen position of sample (`i`, `j`) of `n` × `n` in pixel
/// (`x`, `y`): (x + (i + ½)/n, y + (j + ½)/n).
#[inline]
#[must_use]
pub fn sample_position(x: u32, y: u32, i: u32, j: u32, n: u32) -> (f64, f64) {
    let n = f64::from(n.max(1));
    (
        f64::from(x) + (f64::from(i) + 0.5) / n,
        f64::from(y) + (f64::from(j) + 0.5) / n,
    )
}

#[cfg(test)]
mod tests {
    use glam::DVec4;

    use super::*;
    use crate::camera::{projection_matrix, view_matrix, Rays};

    fn cameras() -> Vec<(Camera, u32, u32)> {
        vec![
            (
                Camera {
                    eye: DVec3::new(0.0, 2.2, 6.5),
                    target: DVec3::new(0.0, 0.6, 0.0),
                    up: DVec3::Y,
                    fov_y: 40.0,
                    near: 0.1,
                    far: 100.0,
                },
                640,
                480,
            ),
            (
                Camera {
                    eye: DVec3::new(-3.0, 1.0, 2.0),
                    target: DVec3::new(1.0, -0.5, -4.0),
                    up: DVec3::new(0.2, 1.0, 0.1),
                    fov_y: 75.0,
                    near: 0.5,
                    far: 30.0,
                },
                33,
                71,
            ),
            (
                Camera {
                    eye: DVec3::new(0.0, 3.0, 0.0),
                    target: DVec3::ZERO,
                    up: DVec3::NEG_Z,
                    fov_y: 10.0,
                    near: 0.1,
                    far: 100.0,
                },
                5,
                5,
            ),
        ]
    }

    #[test]
    fn rays_agree_with_the_rasterizers_pixel_rays() {
        for (cam, w, h) in cameras() {
            let mine = PixelRays::new(&cam, w, h);
            let theirs = Rays::new(&cam, w, h);
            for (x, y) in [(0, 0), (w - 1, h - 1), (w / 2, h / 2), (w / 3, h - 1)] {
                let ray = mine.ray(f64::from(x) + 0.5, f64::from(y) + 0.5);
                // Rays::point at 1/w = 1 is the point at view depth 1.
                let p = theirs.point(x as usize, y as usize, 1.0);
                assert!((ray.at(1.0) - p).length() < 1e-12, "{x},{y}");
                assert!((ray.dir.dot(mine.forward) - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn rays_agree_with_the_projection_matrices() {
        // A point on the ray through a screen position projects back to
        // that position through the rasterizer's P·V, and its clip w is the
        // ray parameter.
        for (cam, w, h) in cameras() {
            let mine = PixelRays::new(&cam, w, h);
            let vp = projection_matrix(&cam, w, h) * view_matrix(&cam);
            for n in [1, 3, 4] {
                for (x, y) in [(0, 0), (w - 1, h - 1), (w / 2, h / 3)] {
                    for (i, j) in [(0, 0), (n - 1, 0), (n / 2, n - 1)] {
                        let (sx, sy) = sample_position(x, y, i, j, n);
                        for depth in [cam.near, 1.0, 7.5, cam.far] {
                            let p = mine.ray(sx, sy).at(depth);
                            let c = vp * DVec4::new(p.x, p.y, p.z, 1.0);
                            assert!((c.w - depth).abs() < 1e-9 * depth, "w {}", c.w);
                            let px = (c.x / c.w + 1.0) * f64::from(w) * 0.5;
                            let py = (1.0 - c.y / c.w) * f64::from(h) * 0.5;
                            assert!((px - sx).abs() < 1e-9, "{px} vs {sx}");
                            assert!((py - sy).abs() < 1e-9, "{py} vs {sy}");
                            assert!((mine.depth_of(p) - depth).abs() < 1e-9 * depth);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn sample_positions_are_an_ordered_grid() {
        assert_eq!(sample_position(3, 4, 0, 0, 1), (3.5, 4.5));
        assert_eq!(sample_position(0, 0, 0, 0, 2), (0.25, 0.25));
        assert_eq!(sample_position(0, 0, 1, 0, 2), (0.75, 0.25));
        assert_eq!(sample_position(2, 1, 3, 1, 4), (2.875, 1.375));
        // n = 0 is read as 1: never a division by zero.
        assert_eq!(sample_position(1, 1, 0, 0, 0), (1.5, 1.5));
    }

    #[test]
    fn clipping_range_is_inclusive() {
        let (cam, w, h) = cameras().remove(0);
        let r = PixelRays::new(&cam, w, h);
        assert!(r.in_range(cam.near) && r.in_range(cam.far) && r.in_range(5.0));
        assert!(!r.in_range(cam.near * 0.999) && !r.in_range(cam.far * 1.001));
        assert!(!r.in_range(f64::NAN));
    }
}
