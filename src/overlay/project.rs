//! Projecting world geometry onto the image the way the renderer does.
//!
//! The renderer's vertex stage computes clip = (P·V)·M·p with the matrices
//! of module `camera`, divides x and y by w and snaps to the 1/256-pixel
//! grid (`raster::snap`). [`Projector`] does the same arithmetic in the
//! same order, so a vertex projected here lands on the very subpixel the
//! renderer filled from (`scanline explain` relies on it; a test checks it
//! against rendered pixels), and segments are clipped against the near
//! plane in homogeneous space before the divide, as polygons are.
//!
//! What it does not do: polygon clipping (module `clip`), rasterization.

use glam::{DMat4, DVec2, DVec3, DVec4};

use crate::camera::{projection_matrix, view_matrix};
use crate::clip::ClipVolume;
use crate::raster::{snap, Point};
use crate::scene::{Object, Scene};

/// A scene's camera transform and clip volume.
#[derive(Debug, Clone, Copy)]
pub struct Projector {
    /// World → clip: projection · view.
    pub vp: DMat4,
    /// The camera's clip volume (near, far, guard band).
    pub vol: ClipVolume,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    half_w: f64,
    half_h: f64,
}

/// A point after projection: clip coordinates and, when in front of the
/// near plane, its screen position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projected {
    /// Clip-space (x, y, w), w the distance along the view axis.
    pub clip: DVec3,
    /// Screen position in pixels (y down), unsnapped; meaningful when
    /// `clip.z > 0`.
    pub screen: DVec2,
    /// 1/w: the depth the renderer stores.
    pub q: f64,
}

impl Projector {
    /// The projector of `scene`'s camera at the scene's image size.
    #[must_use]
    pub fn new(scene: &Scene) -> Self {
        let (w, h) = (scene.image.width, scene.image.height);
        let c = &scene.camera;
        Projector {
            vp: projection_matrix(c, w, h) * view_matrix(c),
            vol: ClipVolume::new(c.near, c.far, w, h),
            width: w,
            height: h,
            half_w: f64::from(w) * 0.5,
            half_h: f64::from(h) * 0.5,
        }
    }

    /// Object → clip for `object`, multiplied in the renderer's order.
    #[must_use]
    pub fn mvp(&self, object: &Object) -> DMat4 {
        self.vp * object.model_matrix()
    }

    /// Clip (x, y, w) of object-space `p` under `mvp` (from [`Self::mvp`]).
    #[must_use]
    pub fn clip_of(mvp: &DMat4, p: DVec3) -> DVec3 {
        let c: DVec4 = *mvp * p.extend(1.0);
        DVec3::new(c.x, c.y, c.w)
    }

    /// Screen position and 1/w of a clip-space point (w > 0): the renderer's
    /// divide, before snapping.
    #[must_use]
    pub fn to_screen(&self, c: DVec3) -> Projected {
        let q = 1.0 / c.z;
        Projected {
            clip: c,
            screen: DVec2::new((c.x * q + 1.0) * self.half_w, (1.0 - c.y * q) * self.half_h),
            q,
        }
    }

    /// The snapped vertex the renderer fills from.
    #[must_use]
    pub fn snapped(&self, c: DVec3) -> Point {
        let s = self.to_screen(c).screen;
        Point {
            x: snap(s.x),
            y: snap(s.y),
        }
    }

    /// A world point's projection; `None` behind the near plane.
    #[must_use]
    pub fn world(&self, p: DVec3) -> Option<Projected> {
        let c = Self::clip_of(&self.vp, p);
        (c.z >= self.vol.near).then(|| self.to_screen(c))
    }

    /// A world segment clipped to the near plane (w ≥ near) in homogeneous
    /// space and projected: its two ends, or `None` when it lies wholly
    /// behind the near plane.
    #[must_use]
    pub fn segment(&self, a: DVec3, b: DVec3) -> Option<(Projected, Projected)> {
        self.clip_segment(Self::clip_of(&self.vp, a), Self::clip_of(&self.vp, b))
    }

    /// [`Self::segment`] for clip-space ends.
    #[must_use]
    pub fn clip_segment(&self, mut ca: DVec3, mut cb: DVec3) -> Option<(Projected, Projected)> {
        let near = self.vol.near;
        let (da, db) = (ca.z - near, cb.z - near);
        if !(da >= 0.0 || db >= 0.0) || !ca.is_finite() || !cb.is_finite() {
            return None;
        }
        // From the inside end toward the outside one, as module `clip` does.
        if da < 0.0 {
            ca = cb + (ca - cb) * (db / (db - da));
            ca.z = near;
        } else if db < 0.0 {
            cb = ca + (cb - ca) * (da / (da - db));
            cb.z = near;
        }
        Some((self.to_screen(ca), self.to_screen(cb)))
    }

    /// The image's pixel count.
    #[must_use]
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// Clips the screen segment `a`–`b` to the rectangle `[lo, hi]`
/// (Liang–Barsky): the parameter range `[t0, t1]` inside, or `None`.
#[must_use]
pub fn clip_to_rect(a: DVec2, b: DVec2, lo: DVec2, hi: DVec2) -> Option<(f64, f64)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, a.x - lo.x),
        (d.x, hi.x - a.x),
        (-d.y, a.y - lo.y),
        (d.y, hi.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_projects_to_the_image_centre() {
        let scene = Scene::default_scene();
        let p = Projector::new(&scene);
        let c = p.world(scene.camera.target).unwrap();
        assert!((c.screen.x - f64::from(scene.image.width) / 2.0).abs() < 1e-9);
        assert!((c.screen.y - f64::from(scene.image.height) / 2.0).abs() < 1e-9);
        let d = (scene.camera.target - scene.camera.eye).length();
        assert!((c.q - 1.0 / d).abs() < 1e-12);
    }

    #[test]
    fn segments_are_clipped_at_the_near_plane() {
        let scene = Scene::default_scene();
        let p = Projector::new(&scene);
        let eye = scene.camera.eye;
        let fwd = (scene.camera.target - eye).normalize();
        let (a, b) = p.segment(eye - fwd, scene.camera.target).unwrap();
        assert!((a.clip.z - scene.camera.near).abs() < 1e-12);
        assert!(b.clip.z > 1.0);
        assert!(p.segment(eye - fwd, eye - fwd * 2.0).is_none());
    }

    #[test]
    fn rect_clipping() {
        let r = clip_to_rect(
            DVec2::new(-5.0, 5.0),
            DVec2::new(15.0, 5.0),
            DVec2::ZERO,
            DVec2::splat(10.0),
        );
        assert_eq!(r, Some((0.25, 0.75)));
        assert_eq!(
            clip_to_rect(
                DVec2::new(-5.0, -1.0),
                DVec2::new(15.0, -1.0),
                DVec2::ZERO,
                DVec2::splat(10.0)
            ),
            None
        );
    }
}
