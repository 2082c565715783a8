//! Property tests (proptest, a fixed seed: the same cases on every run
//! and in CI; no failure files are written).
//!
//! - random convex fans and triangle strips tiling a region cover each
//!   pixel exactly once;
//! - random triangles in clip space never write outside their clipped,
//!   snapped bounds (the raster fuzz target's own checks,
//!   `fuzz/checks/raster.rs`);
//! - any small random scene gives the same bits on 1 and 2 threads;
//! - moving the camera and the scene together by up to 1e7 changes at
//!   most 1% of the pixels by more than 2 levels (the bound; the catalogue
//!   measured none at all);
//! - the diff metrics are symmetric, and zero on identical images.

#[path = "../fuzz/checks/raster.rs"]
mod raster;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use scanline::diff::{self, Ignore, Image, Tolerance};
use scanline::glam::DVec3;
use scanline::internals::{fill_polygon, Point};
use scanline::{Camera, Light, LightKind, Material, Object, Scene, Shading, Shape};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5ca1_ab1e),
        failure_persistence: None,
        ..Config::default()
    }
}

const W: i32 = 48;
const H: i32 = 40;

/// Per-pixel fill counts of `polys` (each a polygon of snapped points).
fn counts(polys: &[Vec<Point>]) -> Vec<u32> {
    let mut c = vec![0u32; (W * H) as usize];
    for p in polys {
        fill_polygon(p, (0, H), W, |y, a, b| {
            for x in a..b {
                c[(y * W + x) as usize] += 1;
            }
        });
    }
    c
}

/// A point in 1/256 pixel.
fn pt(x: f64, y: f64) -> Point {
    Point {
        x: scanline::internals::snap(x),
        y: scanline::internals::snap(y),
    }
}

proptest! {
    #![proptest_config(config(200))]

    /// A convex polygon (points on an ellipse at sorted angles) and its
    /// fan from the first vertex: the same pixels, each once.
    #[test]
    fn fans_cover_each_pixel_once(
        cx in 5.0f64..43.0, cy in 5.0f64..35.0, rx in 0.5f64..30.0, ry in 0.5f64..25.0,
        mut angles in prop::collection::vec(0.0f64..std::f64::consts::TAU, 3..12),
    ) {
        angles.sort_by(f64::total_cmp);
        angles.dedup();
        prop_assume!(angles.len() >= 3);
        let poly: Vec<Point> = angles
            .iter()
            .map(|a| pt(cx + rx * libm::cos(*a), cy + ry * libm::sin(*a)))
            .collect();
        let fan: Vec<Vec<Point>> = (1..poly.len() - 1)
            .map(|k| vec![poly[0], poly[k], poly[k + 1]])
            .collect();
        let whole = counts(&[poly]);
        let pieces = counts(&fan);
        prop_assert!(pieces.iter().all(|&c| c <= 1));
        prop_assert_eq!(whole, pieces);
    }

    /// A jittered grid of convex quads (each corner within a fifth of a
    /// step of the grid), each cut into two triangles in strip
    /// order: every pixel at most once, and exactly the pixels of the
    /// quads themselves.
    #[test]
    fn strips_cover_each_pixel_once(
        x0 in -5.0f64..10.0, y0 in -5.0f64..10.0, step in 1.5f64..9.0,
        jitter in prop::collection::vec((-0.2f64..0.2, -0.2f64..0.2), 36),
    ) {
        let n = 6;
        let at = |i: usize, j: usize| {
            let (dx, dy) = jitter[j * n + i];
            pt(x0 + (i as f64 + dx) * step, y0 + (j as f64 + dy) * step)
        };
        let mut strip = Vec::new();
        let mut quads = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                strip.push(vec![a, b, d]);
                strip.push(vec![b, c, d]);
                quads.push(vec![a, b, c, d]);
            }
        }
        let s = counts(&strip);
        prop_assert!(s.iter().all(|&c| c <= 1));
        prop_assert_eq!(s, counts(&quads));
    }

    /// Random triangles in clip space: spans inside the image and the
    /// clipped polygon's bounds, every covered centre inside it, the fan
    /// around an inner point exact (the raster fuzz target's checks).
    #[test]
    fn random_triangles_stay_in_their_clipped_bounds(
        size in (0u8..=255, 0u8..=255),
        coords in prop::collection::vec(-1e3f64..1e3, 9),
        near in 1e-3f64..2.0,
        depth in 1.0f64..1e6,
    ) {
        let mut data = vec![size.0, size.1, 0, 0];
        for v in coords.iter().chain([near, depth / near].iter()) {
            data.extend_from_slice(&v.to_le_bytes());
        }
        raster::check(&data);
    }
}

/// A small random scene: up to three primitives with random placement,
/// shading and material, up to two lights (shadows on some).
fn scene_strategy() -> impl Strategy<Value = Scene> {
    let object = (
        0usize..4,
        (-1.5f64..1.5, -0.5f64..1.5, -1.5f64..1.0),
        (0.0f64..360.0, 0.0f64..360.0),
        0.3f64..1.2,
        any::<bool>(),
    );
    let light = (
        0usize..3,
        (-4.0f64..4.0, 1.0f64..5.0, -4.0f64..4.0),
        any::<bool>(),
    );
    (
        prop::collection::vec(object, 1..4),
        prop::collection::vec(light, 1..3),
        0usize..3,
        (
            0.0f64..1.0,
            0.0f64..1.0,
            0.0f64..1.0,
            0.0f64..200.0,
            0.0f64..0.9,
        ),
        (-1.0f64..1.0, 1.0f64..4.0, 3.0f64..6.0),
    )
        .prop_map(|(objects, lights, shading, (ka, kd, ks, sh, kt), eye)| {
            let mut s = Scene::default();
            s.image.width = 40;
            s.image.height = 30;
            s.image.background = DVec3::new(0.1, 0.2, 0.3);
            s.camera = Camera::looking_at(DVec3::new(eye.0, eye.1, eye.2), DVec3::ZERO, 45.0);
            s.render.shading = [Shading::Flat, Shading::Gouraud, Shading::Phong][shading];
            s.ambient = DVec3::splat(0.2);
            let mut m = Material::new("m");
            m.ka = DVec3::splat(ka);
            m.kd = DVec3::new(kd, kd * 0.5, 0.2);
            m.ks = DVec3::splat(ks);
            m.shininess = sh;
            let mut glass = m.clone();
            glass.name = "glass".into();
            glass.kt = kt;
            glass.ior = 1.3;
            s.materials = vec![m, glass];
            for (k, (kind, t, r, size, two)) in objects.into_iter().enumerate() {
                let shape = match kind {
                    0 => Shape::Sphere {
                        radius: size,
                        segments: 12,
                        rings: 6,
                    },
                    1 => Shape::Cube {
                        size: DVec3::splat(size),
                    },
                    2 => Shape::Torus {
                        major_radius: size,
                        minor_radius: size * 0.3,
                        segments: 10,
                        rings: 6,
                    },
                    _ => Shape::Plane {
                        size: [size * 4.0, size * 4.0],
                    },
                };
                let mut o = Object::new(shape, usize::from(k == 1));
                o.translate = DVec3::new(t.0, t.1, t.2);
                o.rotate = DVec3::new(r.0, r.1, 0.0);
                o.two_sided = two;
                s.objects.push(o);
            }
            for (kind, p, shadows) in lights {
                let p = DVec3::new(p.0, p.1, p.2);
                let mut l = match kind {
                    0 => Light::point(p),
                    1 => Light::directional(-p),
                    _ => {
                        let mut l = Light::point(p);
                        l.kind = LightKind::Spot {
                            position: p,
                            direction: -p,
                            cone: 40.0,
                            falloff: 2.0,
                        };
                        l
                    }
                };
                l.intensity = DVec3::splat(0.6);
                l.shadow.enabled = shadows;
                l.shadow.map_size = Some(128);
                s.lights.push(l);
            }
            s
        })
}

fn bits(f: &scanline::Frame) -> Vec<u32> {
    f.color.iter().flatten().map(|v| v.to_bits()).collect()
}

/// The scene moved by `offset`: camera, lights and objects together.
fn moved(s: &Scene, offset: DVec3) -> Scene {
    let mut s = s.clone();
    s.camera.eye += offset;
    s.camera.target += offset;
    for l in &mut s.lights {
        match &mut l.kind {
            LightKind::Point { position } | LightKind::Spot { position, .. } => *position += offset,
            _ => {}
        }
    }
    for o in &mut s.objects {
        o.translate += offset;
    }
    s
}

proptest! {
    #![proptest_config(config(24))]

    #[test]
    fn any_scene_is_the_same_on_one_and_two_threads(s in scene_strategy()) {
        let mut one = s.clone();
        one.render.threads = 1;
        let mut two = s;
        two.render.threads = 2;
        let a = scanline::render(&one).unwrap();
        let b = scanline::render(&two).unwrap();
        prop_assert!(bits(&a) == bits(&b));
        prop_assert!(a.masks.iter().zip(&b.masks).all(|(x, y)| x.mask == y.mask));
    }

    #[test]
    fn a_large_offset_changes_the_image_within_the_bound(
        s in scene_strategy(),
        offset in (-1e7f64..1e7, -1e7f64..1e7, -1e7f64..1e7),
    ) {
        let a = scanline::render(&s).unwrap().to_rgb8();
        let b = scanline::render(&moved(&s, DVec3::new(offset.0, offset.1, offset.2)))
            .unwrap()
            .to_rgb8();
        let n = a.pixels().len();
        let big = a
            .pixels()
            .zip(b.pixels())
            .filter(|(p, q)| (0..3).any(|k| p.0[k].abs_diff(q.0[k]) > 2))
            .count();
        prop_assert!(big * 100 <= n, "{} of {} pixels differ by more than 2 levels", big, n);
    }
}

/// A random RGBA image of `w` × `h` from `seed` bytes.
fn image(w: u32, h: u32, bytes: &[u8]) -> Image {
    let n = (w * h * 4) as usize;
    let data: Vec<u8> = (0..n).map(|i| bytes[i % bytes.len()]).collect();
    Image::from_rgba8(w, h, &data).unwrap()
}

proptest! {
    #![proptest_config(config(100))]

    #[test]
    fn diff_metrics_are_symmetric_and_zero_on_identical_images(
        (w, h) in (1u32..24, 1u32..24),
        a_bytes in prop::collection::vec(any::<u8>(), 1..64),
        b_bytes in prop::collection::vec(any::<u8>(), 1..64),
        threshold in 0.0f64..1.0,
    ) {
        let (a, b) = (image(w, h, &a_bytes), image(w, h, &b_bytes));
        let t = Tolerance::DEFAULT.with_threshold(threshold);
        let same = diff::metrics(&a, &a, &t, &Ignore::NONE).unwrap();
        prop_assert_eq!(same.diff_pixels, 0);
        prop_assert_eq!(same.changed_pixels, 0);
        prop_assert_eq!(same.max_delta, [0; 4]);
        prop_assert_eq!(same.mae, 0.0);
        prop_assert_eq!(same.rmse, 0.0);
        prop_assert!(same.psnr.is_infinite());
        prop_assert_eq!(diff::ssim(&a, &a, &Ignore::NONE).unwrap(), 1.0);
        let ab = diff::metrics(&a, &b, &t, &Ignore::NONE).unwrap();
        let ba = diff::metrics(&b, &a, &t, &Ignore::NONE).unwrap();
        prop_assert_eq!(ab.diff_pixels, ba.diff_pixels);
        prop_assert_eq!(ab.changed_pixels, ba.changed_pixels);
        prop_assert_eq!(ab.max_delta, ba.max_delta);
        prop_assert_eq!(ab.mae.to_bits(), ba.mae.to_bits());
        prop_assert_eq!(ab.rmse.to_bits(), ba.rmse.to_bits());
        prop_assert_eq!(ab.psnr.to_bits(), ba.psnr.to_bits());
        let (s1, s2) = (diff::ssim(&a, &b, &Ignore::NONE).unwrap(), diff::ssim(&b, &a, &Ignore::NONE).unwrap());
        prop_assert_eq!(s1.to_bits(), s2.to_bits());
    }
}
