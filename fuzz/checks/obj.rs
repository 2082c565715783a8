//! The OBJ/MTL path: the input split at its first 0xFF byte into an OBJ
//! file and an MTL library (`m.mtl` beside it), loaded by `load_obj`. It
//! never panics; a loaded mesh holds its invariants (indices in range,
//! positions finite, normals unit or zero), and a small one renders.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

fn dir() -> PathBuf {
    static N: AtomicU64 = AtomicU64::new(0);
    let d = std::env::temp_dir().join(format!(
        "scanline-fuzz-obj-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed) % 4
    ));
    let _ = std::fs::create_dir_all(&d);
    d
}

/// One input: checks it (panics on a violated invariant).
pub fn check(data: &[u8]) {
    let (obj, mtl) = match data.iter().position(|&b| b == 0xff) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let d = dir();
    let path = d.join("m.obj");
    if std::fs::write(&path, obj).is_err() || std::fs::write(d.join("m.mtl"), mtl).is_err() {
        return;
    }
    let Ok(loaded) = scanline::scene::load_obj(&path) else {
        return;
    };
    for part in &loaded.parts {
        let m = &part.mesh;
        assert!(m.validate().is_ok(), "{:?}", m.validate());
        for n in &m.normals {
            let l = n.length();
            assert!(l == 0.0 || (l - 1.0).abs() < 1e-9, "normal {n:?}");
        }
    }
    for w in &loaded.warnings {
        assert!(!w.contains('\n'));
    }
    let triangles: usize = loaded.parts.iter().map(|p| p.mesh.triangles.len()).sum();
    if triangles <= 256 {
        let mut scene = scanline::Scene::default_scene();
        scene.image.width = 24;
        scene.image.height = 16;
        for l in &mut scene.lights {
            l.shadow.enabled = false;
        }
        scene.objects.clear();
        for part in loaded.parts {
            let mut o =
                scanline::Object::new(scanline::Shape::Mesh(std::sync::Arc::new(part.mesh)), 0);
            o.two_sided = true;
            scene.objects.push(o);
        }
        if scene.validate().is_ok() {
            crate::common::render_and_check(&scene);
        }
    }
}
