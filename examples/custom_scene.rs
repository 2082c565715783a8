//! Builds a scene in code, without a TOML file: a hand-made triangle mesh
//! (a square pyramid), a sphere primitive and a floor, lit by a point light
//! and a directional light, and saves it as a PNG.
//!
//! `cargo run --example custom_scene [-- OUT.png]` (default
//! `custom_scene.png` in the current directory).

use std::path::PathBuf;
use std::sync::Arc;

use glam::DVec3;
use scanline::{
    Camera, ImageSettings, Interpolation, Light, LightKind, Material, Mesh, Object, RenderSettings,
    Scene, Shading, Shape,
};

/// A square pyramid standing on y = 0: base 1.6 × 1.6, apex at height 1.3.
/// Each face has its own three vertices, so that `compute_normals` gives
/// flat facets (shared vertices would be smoothed across the edges).
fn pyramid() -> Mesh {
    let apex = DVec3::new(0.0, 1.3, 0.0);
    let h = 0.8;
    // Base corners counter-clockwise seen from above.
    let base = [
        DVec3::new(-h, 0.0, h),
        DVec3::new(h, 0.0, h),
        DVec3::new(h, 0.0, -h),
        DVec3::new(-h, 0.0, -h),
    ];
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut add = |tri: [DVec3; 3]| {
        let i = positions.len() as u32;
        positions.extend(tri);
        triangles.push([i, i + 1, i + 2]);
    };
    // Sides: counter-clockwise seen from outside.
    for k in 0..4 {
        add([base[k], base[(k + 1) % 4], apex]);
    }
    // The bottom, facing down.
    add([base[0], base[2], base[1]]);
    add([base[0], base[3], base[2]]);
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        triangles,
    };
    mesh.compute_normals();
    debug_assert_eq!(mesh.validate(), Ok(()));
    mesh
}

fn material(name: &str, kd: DVec3, ks: f64, shininess: f64) -> Material {
    Material {
        ka: DVec3::splat(0.35),
        kd,
        ks: DVec3::splat(ks),
        shininess,
        ..Material::new(name)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("custom_scene.png"), PathBuf::from);

    let materials = vec![
        material("floor", DVec3::new(0.5, 0.5, 0.55), 0.05, 4.0),
        material("jade", DVec3::new(0.2, 0.65, 0.4), 0.5, 32.0),
        material("copper", DVec3::new(0.8, 0.45, 0.25), 0.7, 48.0),
    ];
    let (floor, jade, copper) = (0, 1, 2);

    let mut pyramid = Object::new(Shape::Mesh(Arc::new(pyramid())), jade);
    pyramid.translate = DVec3::new(-0.9, 0.0, 0.0);
    pyramid.rotate = DVec3::new(0.0, 20.0, 0.0);

    let mut ball = Object::new(
        Shape::Sphere {
            radius: 0.6,
            segments: 48,
            rings: 24,
        },
        copper,
    );
    ball.translate = DVec3::new(0.9, 0.6, 0.3);

    let scene = Scene {
        image: ImageSettings {
            width: 480,
            height: 320,
            background: DVec3::new(0.05, 0.06, 0.09),
        },
        camera: Camera {
            eye: DVec3::new(0.0, 1.8, 4.5),
            target: DVec3::new(0.0, 0.5, 0.0),
            up: DVec3::Y,
            fov_y: 40.0,
            near: 0.1,
            far: 100.0,
        },
        render: RenderSettings {
            shading: Shading::Phong,
            interpolation: Interpolation::Perspective,
            threads: 0,
            medium_ior: 1.0,
        },
        ambient: DVec3::splat(0.2),
        lights: vec![
            Light {
                kind: LightKind::Point {
                    position: DVec3::new(2.5, 3.5, 3.0),
                },
                intensity: DVec3::new(1.0, 0.95, 0.85),
                attenuation: [1.0, 0.0, 0.02],
                shadow: Default::default(),
            },
            Light {
                kind: LightKind::Directional {
                    direction: DVec3::new(1.0, -0.5, -0.6),
                },
                intensity: DVec3::new(0.2, 0.25, 0.4),
                attenuation: [1.0, 0.0, 0.0],
                shadow: Default::default(),
            },
        ],
        materials,
        objects: vec![
            Object::new(Shape::Plane { size: [8.0, 8.0] }, floor),
            pyramid,
            ball,
        ],
        check: Default::default(),
        display: Default::default(),
        overlay: Default::default(),
    };
    // The same checks a scene file gets; `render` runs them too.
    scene.validate()?;
    let frame = scanline::render(&scene)?;
    frame.save_png(&out)?;
    println!(
        "{}: {}x{}, {} triangles",
        out.display(),
        frame.width,
        frame.height,
        frame.stats.triangles
    );
    Ok(())
}
