//! What every target shares: rendering a scene when it is cheap enough for
//! a fuzzing iteration, and the checks on the frame.

use std::path::PathBuf;

use scanline::{Scene, Shape};

/// `fuzz/data`, the folder the scene target's relative mesh paths are
/// resolved in, from the fuzz crate or from the main crate's tests.
pub fn data_dir() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let here = root.join("data");
    if here.join("tri.obj").exists() {
        here
    } else {
        root.join("fuzz").join("data")
    }
}

/// Whether `scene` renders in a few milliseconds: a tiny image, few
/// triangles, small shadow maps, few area emitters.
pub fn cheap(scene: &Scene) -> bool {
    let n = u64::from(scene.render.supersample.max(1));
    let pixels = u64::from(scene.image.width) * u64::from(scene.image.height) * n * n;
    let triangles: u64 = scene
        .objects
        .iter()
        .map(|o| match &o.shape {
            Shape::Mesh(m) => m.triangles.len() as u64,
            Shape::Sphere {
                segments, rings, ..
            }
            | Shape::Torus {
                segments, rings, ..
            } => 2 * u64::from(*segments.max(&3)) * u64::from(*rings.max(&3)),
            Shape::Cylinder { segments, .. } => 4 * u64::from(*segments.max(&3)),
            _ => 12,
        })
        .sum();
    let lights_ok = scene.lights.iter().all(|l| {
        let emitters = match l.kind {
            scanline::LightKind::Area { samples, .. } => samples[0] * samples[1],
            _ => 1,
        };
        emitters <= 4 && (!l.shadow.enabled || l.shadow.map_size.is_some_and(|m| m <= 128))
    });
    pixels <= 64 * 64 && triangles <= 4096 && scene.lights.len() <= 4 && lights_ok
}

/// Renders `scene` on one and on two threads and checks the frames: the
/// same bits, every colour and depth value finite and non-negative, every
/// mask value in [0, 1].
pub fn render_and_check(scene: &Scene) {
    let mut one = scene.clone();
    one.render.threads = 1;
    let mut two = scene.clone();
    two.render.threads = 2;
    let (Ok(a), Ok(b)) = (scanline::render(&one), scanline::render(&two)) else {
        // A scene that passed validation may still be refused by the
        // renderer (too many shadow-casting lights): an error, not a panic.
        return;
    };
    for c in &a.color {
        for v in c {
            assert!(v.is_finite() && *v >= 0.0, "colour {c:?}");
        }
    }
    for d in &a.depth {
        assert!(d.is_finite() && *d >= 0.0, "depth {d}");
    }
    for m in &a.masks {
        assert!(
            m.mask.iter().all(|v| (0.0..=1.0).contains(v)),
            "mask out of [0, 1]"
        );
    }
    let bits = |f: &scanline::Frame| -> Vec<u32> {
        f.color.iter().flatten().map(|v| v.to_bits()).collect()
    };
    assert!(bits(&a) == bits(&b), "threads 1 and 2 differ");
}
