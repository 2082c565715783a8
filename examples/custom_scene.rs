//! Builds a scene in code, without a TOML file: a hand-made triangle mesh
//! (a square pyramid), a sphere primitive and a floor, lit by a point light
//! and a directional light, and saves it as a PNG.
//!
//! `cargo run --example custom_scene [-- OUT.png]` (default
//! `custom_scene.png` in the current directory).

use std::path::PathBuf;
use std::sync::Arc;

use scanline::glam::DVec3;
use scanline::{Camera, ImageSettings, Light, Material, Mesh, Object, Scene, Shading, Shape};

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

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("custom_scene.png"), PathBuf::from);

    let shiny = |name: &str, kd: DVec3, ks: f64, s: f64| {
        Material::new(name)
            .with_ambient(DVec3::splat(0.35))
            .with_diffuse(kd)
            .with_specular(DVec3::splat(ks), s)
    };
    let mut scene = Scene {
        image: ImageSettings {
            width: 480,
            height: 320,
            background: DVec3::new(0.05, 0.06, 0.09),
        },
        camera: Camera::looking_at(DVec3::new(0.0, 1.8, 4.5), DVec3::new(0.0, 0.5, 0.0), 40.0),
        ambient: DVec3::splat(0.2),
        materials: vec![
            shiny("floor", DVec3::new(0.5, 0.5, 0.55), 0.05, 4.0),
            shiny("jade", DVec3::new(0.2, 0.65, 0.4), 0.5, 32.0),
            shiny("copper", DVec3::new(0.8, 0.45, 0.25), 0.7, 48.0),
        ],
        lights: vec![
            Light::point(DVec3::new(2.5, 3.5, 3.0))
                .with_intensity(DVec3::new(1.0, 0.95, 0.85))
                .with_attenuation([1.0, 0.0, 0.02]),
            Light::directional(DVec3::new(1.0, -0.5, -0.6))
                .with_intensity(DVec3::new(0.2, 0.25, 0.4)),
        ],
        ..Scene::default()
    };
    scene.render.shading = Shading::Phong;
    let (floor, jade, copper) = (0, 1, 2);
    let mut pyramid =
        Object::new(Shape::Mesh(Arc::new(pyramid())), jade).at(DVec3::new(-0.9, 0.0, 0.0));
    pyramid.rotate = DVec3::new(0.0, 20.0, 0.0);
    scene.objects = vec![
        Object::new(Shape::plane(8.0, 8.0), floor),
        pyramid,
        Object::new(
            Shape::Sphere {
                radius: 0.6,
                segments: 48,
                rings: 24,
            },
            copper,
        )
        .at(DVec3::new(0.9, 0.6, 0.3)),
    ];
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
