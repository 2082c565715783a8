//! Adaptive against uniform tessellation: triangles, error and time for a
//! sphere and a torus (the table in the README).
//!
//! ```text
//! cargo run --release --example adaptive_table [OUT_DIR]
//! ```
//!
//! For each shape, a scene with the shape alone (640 × 480, Phong, one
//! light) is rendered with uniform grids of several sizes and with
//! adaptive tessellation at several `max_error`s. Each row gives:
//!
//! * `triangles`: after tessellation (`render --stats`' count);
//! * `geom px`: the measured geometric error: over the triangles the
//!   camera sees (facing the eye, centroid in view), the largest distance
//!   from 45 points of each (a barycentric lattice, step 1/8) to the
//!   analytic surface, in pixels at that point's depth;
//! * `RMSE`, `max`: the image against the reference (a uniform grid of
//!   1024 × 512 for the sphere, 1152 × 384 for the torus: its geometric
//!   error is below 0.006 px), in 8-bit levels (`compare --reference`'s
//!   metrics);
//! * `tessellate ms`: `tessellate::object_mesh` alone; `frame ms`: one
//!   `render` of a prepared `Renderer` (what each further frame costs);
//!   `total ms`: `Renderer::new` (tessellation included) and `render`;
//!   each the median of 5 runs on this machine.
//!
//! With OUT_DIR, it also writes each shape's wireframe pictures at
//! 400 × 300 of the meshes of two rows: `<shape>-adaptive.png` (max_error
//! 0.5) and `<shape>-uniform.png` (the first uniform grid whose measured
//! error is at most that row's), each also from the side
//! (`…-side.png`), where the half the camera does not see shows.

use std::time::Instant;

use scanline::glam::{DVec3, DVec4};
use scanline::{Camera, Light, Material, Mesh, Object, Renderer, Scene, Shape};

fn scene_of(shape: Shape, eye: DVec3, rotate: DVec3) -> Scene {
    let mut s = Scene::default();
    s.image.width = 640;
    s.image.height = 480;
    s.image.background = DVec3::new(0.06, 0.07, 0.1);
    s.camera = Camera::looking_at(eye, DVec3::ZERO, 40.0);
    s.render.shading = scanline::Shading::Phong;
    s.ambient = DVec3::splat(0.2);
    s.lights.push(Light::point(DVec3::new(-2.5, 3.0, 4.0)));
    let mut m = Material::new("m").with_diffuse(DVec3::new(0.25, 0.45, 0.85));
    m.ka = DVec3::splat(0.5);
    m.ks = DVec3::splat(0.7);
    m.shininess = 40.0;
    s.materials.push(m);
    let mut o = Object::new(shape, 0);
    o.rotate = rotate;
    s.objects.push(o);
    s
}

fn distance(shape: &Shape, p: DVec3) -> f64 {
    match shape {
        Shape::Sphere { radius, .. } => (p.length() - radius).abs(),
        Shape::Torus {
            major_radius,
            minor_radius,
            ..
        } => {
            let ring = (p.x * p.x + p.z * p.z).sqrt() - major_radius;
            ((ring * ring + p.y * p.y).sqrt() - minor_radius).abs()
        }
        Shape::Adaptive(a) => distance(&a.surface, p),
        _ => 0.0,
    }
}

/// The measured geometric error in pixels (see the module documentation).
fn geometric_error(scene: &Scene, mesh: &Mesh) -> f64 {
    let o = &scene.objects[0];
    let m = o.model_matrix();
    let cam = &scene.camera;
    let f = (cam.target - cam.eye).normalize();
    let r = f.cross(cam.up).normalize();
    let u = r.cross(f);
    let t = libm::tan(cam.fov_y.to_radians() / 2.0);
    let aspect = f64::from(scene.image.width) / f64::from(scene.image.height);
    let pixel = |depth: f64| 2.0 * depth * t / f64::from(scene.image.height);
    let mut worst: f64 = 0.0;
    for tri in &mesh.triangles {
        let p = tri.map(|i| mesh.positions[i as usize]);
        let w = p.map(|q| m.transform_point3(q));
        let c = (w[0] + w[1] + w[2]) / 3.0;
        if (w[1] - w[0]).cross(w[2] - w[0]).dot(cam.eye - c) <= 0.0 {
            continue;
        }
        let d = c - cam.eye;
        let depth = d.dot(f);
        let v = DVec4::new(
            d.dot(r) / (depth * aspect * t),
            d.dot(u) / (depth * t),
            0.0,
            0.0,
        );
        if depth <= 0.0 || v.x.abs() > 1.0 || v.y.abs() > 1.0 {
            continue;
        }
        for i in 0..=8 {
            for j in 0..=8 - i {
                let (a, b) = (f64::from(i) / 8.0, f64::from(j) / 8.0);
                let q = p[0] * (1.0 - a - b) + p[1] * a + p[2] * b;
                let depth = (m.transform_point3(q) - cam.eye).dot(f);
                worst = worst.max(distance(&o.shape, q) / pixel(depth));
            }
        }
    }
    worst
}

/// Median milliseconds of 5 runs of preparation (tessellation included)
/// plus render, and of the render alone; and the image.
fn timed(scene: &Scene) -> (f64, f64, image::RgbImage) {
    let (mut total, mut frame_ms) = (Vec::new(), Vec::new());
    let mut img = None;
    for _ in 0..5 {
        let t = Instant::now();
        let renderer = Renderer::new(scene).expect("valid scene");
        let t1 = Instant::now();
        let frame = renderer.render();
        total.push(t.elapsed().as_secs_f64() * 1e3);
        frame_ms.push(t1.elapsed().as_secs_f64() * 1e3);
        img = Some(frame.to_rgb8());
    }
    total.sort_by(f64::total_cmp);
    frame_ms.sort_by(f64::total_cmp);
    (total[2], frame_ms[2], img.expect("rendered"))
}

struct Case {
    name: &'static str,
    make: fn(u32, u32) -> Shape,
    per_ring: u32,
    eye: DVec3,
    rotate: DVec3,
    reference_rings: u32,
}

fn sphere(s: u32, r: u32) -> Shape {
    Shape::Sphere {
        radius: 1.0,
        segments: s,
        rings: r,
    }
}

fn torus(s: u32, r: u32) -> Shape {
    Shape::Torus {
        major_radius: 1.0,
        minor_radius: 0.35,
        segments: s,
        rings: r,
    }
}

/// The wireframe of `scene`'s mesh (tessellated for its 640 × 480
/// camera) drawn at 400 × 300 from the camera (`NAME.png`) and from the
/// side (`NAME-side.png`: the eye turned 90° about the Y axis, so the
/// half the camera does not see shows), hidden lines removed.
fn pictures(scene: &Scene, dir: &std::path::Path, name: &str) -> scanline::Result<()> {
    let mesh = scanline::tessellate::object_mesh(scene, 0);
    let mut s = scene.clone();
    s.objects[0].shape = Shape::Mesh(mesh);
    s.image.width = 400;
    s.image.height = 300;
    s.overlay.wireframe = true;
    let eye = scene.camera.eye;
    let side = DVec3::new(-eye.z, eye.y, eye.x);
    for (suffix, eye) in [("", eye), ("-side", side)] {
        s.camera.eye = eye;
        let frame = scanline::render(&s)?;
        let img = scanline::overlay::draw(&s, &frame, &s.overlay)?;
        scanline::save_rgb8_png(&img, &dir.join(format!("{name}{suffix}.png")))?;
    }
    Ok(())
}

fn main() -> scanline::Result<()> {
    let out_dir = std::env::args().nth(1).map(std::path::PathBuf::from);
    let cases = [
        Case {
            name: "sphere",
            make: sphere,
            per_ring: 2,
            eye: DVec3::new(0.0, 0.8, 3.2),
            rotate: DVec3::ZERO,
            reference_rings: 512,
        },
        Case {
            name: "torus",
            make: torus,
            per_ring: 3,
            eye: DVec3::new(0.0, 1.5, 3.0),
            rotate: DVec3::new(0.0, 20.0, 0.0),
            reference_rings: 384,
        },
    ];
    println!(
        "| shape | tessellation | triangles | geom px | RMSE | max | tessellate ms | frame ms | total ms |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for c in &cases {
        let reference = scene_of(
            (c.make)(c.per_ring * c.reference_rings, c.reference_rings),
            c.eye,
            c.rotate,
        );
        let (_, _, ref_img) = timed(&reference);
        let ref_geom = geometric_error(
            &reference,
            &scanline::tessellate::object_mesh(&reference, 0),
        );
        eprintln!("{} reference geometric error {ref_geom:.4} px", c.name);
        let mut adaptive_half = f64::INFINITY;
        let mut rows: Vec<(String, Scene)> = Vec::new();
        for e in [2.0, 1.0, 0.5, 0.25] {
            rows.push((
                format!("adaptive, max_error {e}"),
                scene_of((c.make)(8, 4).adaptive(e), c.eye, c.rotate),
            ));
        }
        for r in [16, 24, 32, 48, 64, 96, 128] {
            let s = c.per_ring * r;
            rows.push((
                format!("uniform {s} × {r}"),
                scene_of((c.make)(s, r), c.eye, c.rotate),
            ));
        }
        let mut uniform_pick: Option<Scene> = None;
        for (label, scene) in &rows {
            let mut tess = Vec::new();
            for _ in 0..5 {
                let t = Instant::now();
                let _ = scanline::tessellate::object_mesh(scene, 0);
                tess.push(t.elapsed().as_secs_f64() * 1e3);
            }
            tess.sort_by(f64::total_cmp);
            let mesh = scanline::tessellate::object_mesh(scene, 0);
            let geom = geometric_error(scene, &mesh);
            let (ms, frame_ms, img) = timed(scene);
            let m = scanline::compare::error_against(&ref_img, &img)?;
            if label == "adaptive, max_error 0.5" {
                adaptive_half = geom;
            }
            if label.starts_with("uniform") && uniform_pick.is_none() && geom <= adaptive_half {
                uniform_pick = Some(scene.clone());
            }
            println!(
                "| {} | {label} | {} | {geom:.3} | {:.3} | {} | {:.1} | {frame_ms:.1} | {ms:.1} |",
                c.name,
                mesh.triangles.len(),
                m.rmse,
                m.max_channel_delta(),
                tess[2]
            );
        }
        if let Some(dir) = &out_dir {
            let adaptive = &rows[2].1;
            let pick = uniform_pick.unwrap_or_else(|| rows[rows.len() - 1].1.clone());
            for (suffix, scene) in [("adaptive", adaptive), ("uniform", &pick)] {
                pictures(scene, dir, &format!("{}-{suffix}", c.name))?;
            }
        }
    }
    Ok(())
}
