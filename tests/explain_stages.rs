//! `scanline explain --stage shade` and `--stage clip`.
//!
//! - shade: on every example scene at several pixels the traced stored
//!   value equals the rendered PNG's pixel (a separate render, decoded);
//!   for a sphere lit head-on each term equals the model computed here by
//!   hand from the traced geometry and from the sphere's exact geometry.
//! - clip: the final polygon equals, vertex for vertex after snapping, the
//!   polygon the renderer rasterized; every intersection parameter is in
//!   [0, 1] and reproduces its new vertex; a triangle that needs no
//!   clipping says so.

use std::path::{Path, PathBuf};

use glam::DVec3;
use scanline::explain::{
    clip_text, clip_trace, explain_clip, explain_shade, shade_text, shade_trace, shade_traces,
    ClipOutcome,
};
use scanline::{DisplayImage, Renderer, Scene};

fn example_scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

/// The pixel as the PNG file stores it: written and decoded again.
fn png_pixel(img: &DisplayImage, x: u32, y: u32, dir: &Path, name: &str) -> [u16; 3] {
    let path = dir.join(format!("{name}.png"));
    img.save_png(&path).unwrap();
    let decoded = image::open(&path).unwrap();
    match decoded {
        image::DynamicImage::ImageRgb8(i) => i.get_pixel(x, y).0.map(u16::from),
        image::DynamicImage::ImageRgb16(i) => i.get_pixel(x, y).0,
        other => panic!("unexpected PNG layout {:?}", other.color()),
    }
}

#[test]
fn stored_value_equals_the_rendered_png_for_every_example_scene() {
    let tmp = std::env::temp_dir().join(format!("scanline-shade-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let scenes = example_scenes();
    assert!(scenes.len() >= 20, "found only {scenes:?}");
    let mut summed = 0;
    for path in scenes {
        let scene = Scene::from_file(&path).unwrap();
        let (w, h) = (scene.image.width, scene.image.height);
        let pixels = [
            (w / 2, h / 2),
            (w / 3, h / 3),
            (2 * w / 3, 3 * h / 5),
            (w / 4, 3 * h / 4),
            (0, 0),
        ];
        let traces = shade_traces(&scene, &pixels).unwrap();
        let image = Renderer::new(&scene).unwrap().render().to_display_image();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        for (t, &(x, y)) in traces.iter().zip(&pixels) {
            let want = png_pixel(&image, x, y, &tmp, &name);
            assert_eq!(t.stored, want, "{name} pixel ({x}, {y})");
            let text = shade_text(t);
            let line = format!("stored: {} {} {}", want[0], want[1], want[2]);
            assert!(
                text.lines().any(|l| l == line),
                "{name} ({x}, {y}): no line {line:?} in\n{text}"
            );
            // Where an opaque surface is seen and nothing transparent is
            // in front, the terms added up and clamped are the renderer's
            // pixel (to the f32 depth the point is rebuilt from).
            if let (Some(s), true, 1) = (&t.surface, t.glass.is_empty(), t.supersample) {
                let d = (0..3)
                    .map(|c| (s.clamped[c] - t.linear[c]).abs())
                    .fold(0.0f32, f32::max);
                assert!(
                    d < 1e-3,
                    "{name} ({x}, {y}): sum {:?} vs pixel {:?}",
                    s.clamped,
                    t.linear
                );
                summed += 1;
            }
            // Without error diffusion the level chosen per channel is the
            // stored value through the lookup table.
            for ch in &t.channels {
                if ch.threshold.is_some() {
                    assert!(t.stored.contains(&ch.code), "{name} ({x}, {y})");
                }
            }
        }
    }
    assert!(summed >= 50, "only {summed} pixels checked term by term");
    std::fs::remove_dir_all(&tmp).ok();
}

#[test]
fn supersampled_pixel_lists_every_sample_and_their_mean() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/shading-phong.toml");
    let mut scene = Scene::from_file(&path).unwrap();
    scene.render.supersample = 3;
    let pixels = [(160, 120), (200, 90), (100, 160)];
    let traces = shade_traces(&scene, &pixels).unwrap();
    let image = Renderer::new(&scene).unwrap().render().to_display_image();
    let tmp = std::env::temp_dir().join(format!("scanline-shade-ss-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for (t, &(x, y)) in traces.iter().zip(&pixels) {
        assert_eq!(t.samples.len(), 9);
        assert_eq!(t.samples[t.detail].at, (3 * x + 1, 3 * y + 1));
        // The mean of the samples, per channel in f64 (as documented).
        for c in 0..3 {
            let mean: f64 = t
                .samples
                .iter()
                .map(|s| f64::from(s.linear[c]))
                .sum::<f64>()
                / 9.0;
            assert!(
                (mean - f64::from(t.linear[c])).abs() < 1e-6,
                "({x}, {y}) {c}"
            );
        }
        assert_eq!(t.stored, png_pixel(&image, x, y, &tmp, "ss"));
        assert!(shade_text(t).contains("samples (9 of them):"));
    }
    std::fs::remove_dir_all(&tmp).ok();
}

const HEAD_ON: &str = r#"
[image]
width = 41
height = 41
background = [0.0, 0.0, 0.0]

[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
fov_y = 30.0

[render]
shading = "phong"

[ambient]
intensity = [0.2, 0.25, 0.3]

[[lights]]
type = "point"
position = [0.0, 0.0, 5.0]
intensity = [1.0, 0.9, 0.8]
attenuation = [1.0, 0.05, 0.01]

[materials.m]
ka = 0.5
kd = [0.6, 0.4, 0.2]
ks = 0.3
shininess = 20.0

[[objects]]
sphere = { radius = 1.0, segments = 64, rings = 32 }
material = "m"
"#;

/// A sphere of radius 1 at the origin, the eye and a point light both on
/// +Z at distance 5: at the image centre the visible point is (0, 0, 1),
/// N = L = V = H = +Z, d = 4.
#[test]
fn each_term_equals_a_hand_computation_for_a_sphere_lit_head_on() {
    let scene = Scene::from_toml_str(HEAD_ON, Path::new("."), None).unwrap();
    let t = shade_trace(&scene, (20, 20)).unwrap();
    let s = t.surface.as_ref().expect("the sphere is visible");
    // Exact geometry: the point is on the unit sphere near (0, 0, 1).
    assert!((s.point.length() - 1.0).abs() < 2e-3, "{:?}", s.point);
    assert!((s.point - DVec3::Z).length() < 0.05, "{:?}", s.point);
    assert!((s.n - DVec3::Z).length() < 0.02, "{:?}", s.n);
    let l = &s.lights[0];
    let light = DVec3::new(0.0, 0.0, 5.0);
    // By hand from the traced point: the distance, f(d), L, H.
    let d = (light - s.point).length();
    assert!((d - 4.0).abs() < 0.05);
    assert!((l.d.unwrap() - d).abs() < 1e-12);
    let fd = 1.0 / (1.0 + 0.05 * d + 0.01 * d * d);
    assert!((l.fd - fd).abs() < 1e-12, "{} vs {fd}", l.fd);
    let lv = (light - s.point).normalize();
    assert!((l.l.unwrap() - lv).length() < 1e-12);
    let v = (scene.camera.eye - s.point).normalize();
    assert!((s.v - v).length() < 1e-12);
    let hv = (lv + v).normalize();
    assert!((l.h.unwrap() - hv).length() < 1e-12);
    let ndotl = s.n.dot(lv);
    let ndoth = s.n.dot(hv).clamp(0.0, 1.0);
    assert!((l.ndotl - ndotl).abs() < 1e-12);
    assert!((l.ndoth - ndoth).abs() < 1e-12);
    assert!((l.powed - ndoth.powi(20)).abs() < 1e-12);
    assert!(ndotl > 0.999 && ndoth > 0.999);
    // The terms, from the scene's numbers: I_L (1, 0.9, 0.8), k_d·S_d
    // (0.6, 0.4, 0.2), k_s·S_s 0.3, k_a·S_d·I_a = 0.5·(0.2, 0.25, 0.3).
    let il = DVec3::new(1.0, 0.9, 0.8);
    let diffuse = il * DVec3::new(0.6, 0.4, 0.2) * (fd * ndotl);
    let specular = il * (0.3 * fd * ndoth.powi(20));
    let ambient = DVec3::new(0.1, 0.125, 0.15);
    assert!((l.diffuse - diffuse).length() < 1e-12, "{:?}", l.diffuse);
    assert!((l.specular - specular).length() < 1e-12, "{:?}", l.specular);
    assert!((s.coeffs.ambient - ambient).length() < 1e-12);
    assert_eq!(l.mask, None);
    let sum = ambient + diffuse + specular;
    assert!((s.sum - sum).length() < 1e-12);
    // Head-on, the exact values: f(4) = 1/1.36, N·L = N·H = 1.
    let exact = ambient + il * (DVec3::new(0.6, 0.4, 0.2) + 0.3) / 1.36;
    assert!((s.sum - exact).length() < 5e-3, "{:?} vs {exact:?}", s.sum);
    // The renderer's own pixel and layers agree with the hand computation
    // (to the f32 depth the point is rebuilt from).
    let lin = DVec3::from(t.linear.map(f64::from));
    assert!(
        (lin - sum.min(DVec3::ONE)).length() < 1e-4,
        "{lin:?} vs {sum:?}"
    );
    let (ld, ls) = l.layer.unwrap();
    assert!((ld - diffuse).length() < 1e-4 && (ls - specular).length() < 1e-4);
    // 8-bit plain display: the stored byte is round(255·I).
    let want = t
        .linear
        .map(|c| (f64::from(c) * 255.0 + 0.5).floor() as u16);
    assert_eq!(t.stored, want);
    // Frames: pixel, vectors, one light, the sum, the display.
    let ex = explain_shade(&scene, (20, 20), "head-on").unwrap();
    assert_eq!(ex.frames.len(), 5);
    assert!(ex.frames[4]
        .text
        .iter()
        .any(|l| l == &format!("stored: {} {} {}", want[0], want[1], want[2])));
}

#[test]
fn shade_rejects_a_pixel_outside_the_image() {
    let scene = Scene::from_toml_str(HEAD_ON, Path::new("."), None).unwrap();
    let err = shade_trace(&scene, (41, 3)).unwrap_err().to_string();
    assert!(err.contains("--pixel") && err.contains("outside"), "{err}");
}

fn clip_scene() -> Scene {
    Scene::from_file(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/explain-clip.toml"),
    )
    .unwrap()
}

#[test]
fn clipped_polygon_is_what_the_renderer_rasterizes() {
    let scene = clip_scene();
    let renderer = Renderer::new(&scene).unwrap();
    let _ = renderer.render();
    let drawn = renderer.clipped_polygons();
    let mut checked = 0;
    for tri in 0..2 {
        let t = clip_trace(&scene, 0, tri).unwrap();
        assert!(
            matches!(t.outcome, ClipOutcome::Clipped { planes, .. } if planes & 1 == 1),
            "floor triangle {tri} crosses the near plane: {:?}",
            t.outcome
        );
        assert_eq!(t.dropped, None);
        let poly = drawn
            .iter()
            .find(|p| p.object == 0 && p.triangle == tri)
            .expect("the renderer clipped and drew it");
        let ours: Vec<_> = t.polygon.iter().map(|v| v.snapped).collect();
        let theirs: Vec<_> = poly.vertices.iter().map(|(p, _)| *p).collect();
        assert_eq!(ours, theirs, "triangle {tri}");
        for (v, (_, q)) in t.polygon.iter().zip(&poly.vertices) {
            assert!((v.q - q).abs() <= 1e-12 * q.abs());
        }
        // Every new vertex: t in [0, 1], inside + t·(outside − inside).
        for st in &t.steps {
            let by_name = |n: &str| st.input.iter().find(|(m, _)| m == n).unwrap().1;
            for c in &st.crossings {
                assert!((0.0..=1.0).contains(&c.t), "t = {}", c.t);
                let (a, b) = (by_name(&c.inside), by_name(&c.outside));
                let p = a + (b - a) * c.t;
                assert!(
                    (p - c.pos).length() <= 1e-9 * (1.0 + c.pos.length()),
                    "{p:?} vs {:?}",
                    c.pos
                );
                assert!((c.t - c.d_in / (c.d_in - c.d_out)).abs() < 1e-15);
                checked += 1;
            }
        }
    }
    assert!(checked >= 4, "only {checked} crossings");
}

#[test]
fn a_triangle_inside_every_plane_needs_no_clipping() {
    let scene = clip_scene();
    // A front face of the cube.
    let tri = (0..12)
        .find(|&k| clip_trace(&scene, 1, k).unwrap().dropped.is_none())
        .expect("a visible cube face");
    let t = clip_trace(&scene, 1, tri).unwrap();
    assert_eq!(t.outcome, ClipOutcome::Inside);
    assert!(t.steps.is_empty());
    assert_eq!(t.polygon.len(), 3);
    assert!(clip_text(&t).contains("no clipping needed"));
    let ex = explain_clip(&scene, 1, tri, "explain-clip").unwrap();
    assert!(ex
        .frames
        .iter()
        .any(|f| f.text.iter().any(|l| l.contains("needs no clipping"))));
    // One frame for the homogeneous triangle, one for divide and snap.
    assert_eq!(ex.frames.len(), 2);
}

/// Runs the built `scanline` binary.
fn scanline(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_scanline"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn cli_prints_the_tables_and_rejects_bad_flags() {
    let out = scanline(&[
        "explain",
        "examples/scenes/explain-shade.toml",
        "--stage",
        "shade",
        "--pixel",
        "90,50",
        "--format",
        "text",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let scene = Scene::from_file(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/explain-shade.toml"),
    )
    .unwrap();
    let px = Renderer::new(&scene).unwrap().render().to_rgb8();
    let p = px.get_pixel(90, 50);
    assert_eq!(
        text.lines().last().unwrap(),
        format!("stored: {} {} {}", p[0], p[1], p[2])
    );
    let out = scanline(&[
        "explain",
        "examples/scenes/explain-clip.toml",
        "--stage",
        "clip",
        "--object",
        "0",
        "--triangle",
        "0",
        "--format",
        "text",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("plane near (w ≥ near), Sutherland–Hodgman:"),
        "{text}"
    );
    // Bad input: exit 2, one line on stderr.
    for args in [
        &[
            "explain",
            "examples/scenes/explain-shade.toml",
            "--stage",
            "shade",
            "--format",
            "text",
        ][..],
        &[
            "explain",
            "examples/scenes/explain-shade.toml",
            "--stage",
            "shade",
            "--pixel",
            "900,1",
            "--format",
            "text",
        ],
        &[
            "explain",
            "examples/scenes/explain-clip.toml",
            "--stage",
            "clip",
            "--object",
            "0",
            "--format",
            "text",
        ],
        &[
            "explain",
            "examples/scenes/explain-clip.toml",
            "--stage",
            "fill",
            "--object",
            "0",
            "--triangle",
            "0",
            "--format",
            "text",
        ],
    ] {
        let out = scanline(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}
