//! Supersampling (`[render] supersample = n`): the same as rendering at
//! n·W × n·H and box-filtering, bit for bit; anti-aliasing that brings the
//! rasterizer closer to a sample-exact reference; every pass per sample
//! (shadows, glass) and the same bytes for every thread count; the
//! samples-per-frame bound as a located error and exit 2.

mod common;

use std::path::Path;

use scanline::{Renderer, Scene};

fn scene(toml: &str) -> Scene {
    Scene::from_toml_str(toml, Path::new("."), None).expect("test scene parses")
}

/// Edges against the background and between objects: a Phong sphere in
/// front of a rotated cube.
const EDGES: &str = r#"
[image]
width = 96
height = 72
background = [0.1, 0.1, 0.15]
[camera]
eye = [0.0, 0.8, 4.0]
target = [0.0, 0.3, 0.0]
fov_y = 40.0
[render]
shading = "phong"
[ambient]
intensity = 0.3
[[lights]]
type = "directional"
direction = [1.0, -1.0, -0.6]
[materials.a]
ka = 0.3
kd = [0.9, 0.3, 0.2]
ks = 0.3
shininess = 16.0
[materials.b]
ka = 0.3
kd = [0.2, 0.4, 0.9]
[[objects]]
sphere = { radius = 0.7, segments = 128, rings = 64 }
material = "a"
translate = [-0.3, 0.3, 0.6]
[[objects]]
cube = { size = 1.0 }
material = "b"
translate = [0.5, 0.2, -0.3]
rotate = [0.0, 35.0, 0.0]
"#;

/// RMSE of two frames' stored 8-bit images, in levels.
fn rmse(a: &scanline::Frame, b: &scanline::Frame) -> f64 {
    let (a, b) = (a.to_rgb8(), b.to_rgb8());
    let sum: f64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| (f64::from(*x) - f64::from(*y)).powi(2))
        .sum();
    (sum / a.as_raw().len() as f64).sqrt()
}

#[test]
fn supersampling_is_rendering_larger_and_box_filtering() {
    for n in [2u32, 3] {
        let mut s = scene(EDGES);
        s.render.supersample = n;
        let frame = scanline::render(&s).unwrap();
        let mut big = scene(EDGES);
        big.image.width *= n;
        big.image.height *= n;
        let large = scanline::render(&big).unwrap();
        let (w, h, n) = (frame.width as usize, frame.height as usize, n as usize);
        let sw = w * n;
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0.0f64; 3];
                let mut q = 0.0f32;
                for j in 0..n {
                    for i in 0..n {
                        let k = (y * n + j) * sw + x * n + i;
                        for (acc, v) in sum.iter_mut().zip(large.color[k]) {
                            *acc += f64::from(v);
                        }
                        q = q.max(large.depth[k]);
                    }
                }
                let want = sum.map(|v| (v / (n * n) as f64) as f32);
                assert_eq!(frame.color[y * w + x], want, "pixel ({x}, {y}) at n = {n}");
                assert_eq!(frame.depth[y * w + x], q, "depth ({x}, {y}) at n = {n}");
            }
        }
        assert_eq!(frame.stats.fragments, large.stats.fragments);
    }
}

#[test]
fn supersampling_lowers_the_error_against_a_sample_exact_reference() {
    let s = scene(EDGES);
    let reference = scanline::reference::render_exact(&s, 4).unwrap();
    let one = scanline::render(&s).unwrap();
    let mut s4 = s.clone();
    s4.render.supersample = 4;
    let four = scanline::render(&s4).unwrap();
    let (e1, e4) = (rmse(&one, &reference), rmse(&four, &reference));
    // One sample a pixel leaves every edge pixel wholly one side's colour
    // (errors of tens of levels along the silhouettes); 4 × 4 samples are
    // the reference's own sample positions.
    assert!(e4 < e1 / 3.0, "supersample 4: {e4:.3}, 1: {e1:.3} levels");
    assert!(
        e4 < 1.5,
        "supersample 4 against its reference: {e4:.3} levels"
    );
}

#[test]
fn shadows_and_glass_per_sample_and_the_same_bytes_on_any_thread_count() {
    let mut s = scene(&EDGES.replace(
        "direction = [1.0, -1.0, -0.6]",
        "direction = [1.0, -1.0, -0.6]\nshadows = true\nshadow_map = 512",
    ));
    s.materials[1].kt = 0.5;
    s.materials[1].ior = 1.3;
    s.render.supersample = 2;
    let mut frames = Vec::new();
    for threads in [1, 2, 3] {
        s.render.threads = threads;
        let r = Renderer::new(&s).unwrap();
        let mut f = r.render();
        // A second frame into the same buffers gives the same bytes.
        r.render_into(&mut f);
        frames.push(f);
    }
    assert_eq!(frames[0].color, frames[1].color);
    assert_eq!(frames[0].color, frames[2].color);
    assert_eq!(frames[0].masks, frames[1].masks);
    let f = &frames[0];
    assert_eq!((f.width, f.height), (96, 72));
    assert_eq!(f.masks.len(), 1);
    assert_eq!(f.masks[0].mask.len(), 96 * 72);
    // A mask averaged over samples takes values strictly between 0 and 1
    // along the shadow's edge.
    assert!(f.masks[0].mask.iter().any(|&m| m > 0.1 && m < 0.9));
    assert!(f.stats.transparent_fragments > 0);
    assert!(f.color.iter().flatten().all(|c| c.is_finite()));
}

#[test]
fn the_samples_per_frame_bound_is_a_located_error() {
    let text = EDGES.replace(
        "shading = \"phong\"",
        "shading = \"phong\"\nsupersample = 16",
    );
    // 96 × 72 × 256 samples are within the bound.
    assert_eq!(scene(&text).render.supersample, 16);
    let big = text
        .replace("width = 96", "width = 1920")
        .replace("height = 72", "height = 1080");
    let err = Scene::from_toml_str(&big, Path::new("."), Some(Path::new("s.toml")))
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("s.toml:12:15: render.supersample: 16×16 samples of a 1920×1080 image"),
        "{err}"
    );
    let zero = text.replace("supersample = 16", "supersample = 0");
    let err = Scene::from_toml_str(&zero, Path::new("."), Some(Path::new("s.toml")))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("render.supersample: must be in 1..=16, got 0"),
        "{err}"
    );
    // The command line: the flag, and exit 2 with one line.
    let dir = common::TempDir::new("supersample", "bound");
    let path = dir.join("s.toml");
    std::fs::write(&path, EDGES).unwrap();
    let out = common::run(
        dir.path(),
        &[
            "render",
            path.to_str().unwrap(),
            "-o",
            "x.png",
            "--supersample",
            "16",
            "--width",
            "1920",
            "--height",
            "1080",
        ],
    );
    assert_eq!(common::code(&out), 2);
    let err = common::stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("render.supersample"), "{err}");
    assert!(!dir.join("x.png").exists());
    let out = common::run(
        dir.path(),
        &[
            "render",
            path.to_str().unwrap(),
            "-o",
            "x.png",
            "--supersample",
            "2",
        ],
    );
    assert_eq!(common::code(&out), 0, "{}", common::stderr(&out));
    let img = image::open(dir.join("x.png")).unwrap();
    assert_eq!((img.width(), img.height()), (96, 72));
}
