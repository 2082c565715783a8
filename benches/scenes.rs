//! The whole feature set at 1920×1080: every example scene, frame only and
//! as the whole process from command to PNG.
//!
//! - `frame/<scene>`: `examples/scenes/<scene>.toml` with its image set to
//!   1920×1080, prepared once by `Renderer::new` outside the timed loop;
//!   each iteration is `Renderer::render_into` into a reused frame (vertex
//!   stage, raster, shadow passes, transparency, supersampling as the
//!   scene asks), on all cores.
//! - `process/<scene>`: the built binary, `scanline render SCENE --width
//!   1920 --height 1080 -o OUT.png`: start, parse, prepare, render, display
//!   stage, PNG encoding and the atomic write, as a user runs it.
//! - `leave-out/…`: what leaving out saves: a 1M-triangle Gouraud sphere
//!   with k_s > 0 and with k_s = 0 (no specular term, no halfway vector);
//!   the default scene with one light's `shadows = false` and with the key
//!   removed (the same scene: the comparison shows the flag costs nothing).
//!
//! Sampling: flat, 10 samples, 1 s warm-up, 3 s measurement (the slowest
//! scenes take seconds a frame: criterion extends the time as needed).
//! `cargo bench --bench scenes -- --test` runs each case once;
//! `cargo bench --bench scenes -- frame/default` runs one.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, SamplingMode};
use scanline::{Renderer, Scene, Shape};

const WIDTH: u32 = 1920;
const HEIGHT: u32 = 1080;

fn scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("examples/scenes")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    out.sort();
    out
}

fn name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn at_1080p(path: &Path) -> Scene {
    let mut scene = Scene::from_file(path).expect("example scene parses");
    scene.image.width = WIDTH;
    scene.image.height = HEIGHT;
    scene
}

fn configure(group: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
}

fn bench_frames(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame");
    configure(&mut group);
    for path in scenes() {
        let Ok(renderer) = Renderer::new(&at_1080p(&path)) else {
            continue; // a scene too large at 1080p (supersampling bound)
        };
        let mut frame = renderer.render();
        group.bench_function(name(&path), |b| {
            b.iter(|| {
                renderer.render_into(&mut frame);
                black_box(&frame.color);
            });
        });
    }
    group.finish();
}

fn bench_process(c: &mut Criterion) {
    let mut group = c.benchmark_group("process");
    configure(&mut group);
    let out = std::env::temp_dir().join(format!("scanline-bench-{}.png", std::process::id()));
    for path in scenes() {
        let run = || {
            let status = Command::new(env!("CARGO_BIN_EXE_scanline"))
                .arg("render")
                .arg(&path)
                .args(["--width", "1920", "--height", "1080", "-o"])
                .arg(&out)
                .status()
                .expect("the scanline binary runs");
            assert!(status.success(), "{}", path.display());
        };
        group.bench_function(name(&path), |b| b.iter(run));
    }
    let _ = std::fs::remove_file(&out);
    group.finish();
}

fn bench_leave_out(c: &mut Criterion) {
    let mut group = c.benchmark_group("leave-out");
    configure(&mut group);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut sphere = at_1080p(&dir.join("shading-gouraud.toml"));
    sphere.render.shading = scanline::Shading::Gouraud;
    for o in &mut sphere.objects {
        if let Shape::Sphere {
            segments, rings, ..
        } = &mut o.shape
        {
            (*segments, *rings) = (1000, 501);
        }
    }
    for (label, ks) in [
        ("sphere-1m/specular", None),
        ("sphere-1m/no-specular", Some(0.0)),
    ] {
        let mut s = sphere.clone();
        if let Some(ks) = ks {
            for m in &mut s.materials {
                m.ks = scanline::glam::DVec3::splat(ks);
            }
        }
        let renderer = Renderer::new(&s).expect("valid scene");
        let mut frame = renderer.render();
        group.bench_function(label, |b| {
            b.iter(|| {
                renderer.render_into(&mut frame);
                black_box(&frame.color);
            });
        });
    }
    let text = std::fs::read_to_string(dir.join("default.toml")).expect("default scene");
    let off = text.replacen("type = \"point\"", "type = \"point\"\nshadows = false", 1);
    for (label, t) in [
        ("default/shadows-key-absent", &text),
        ("default/shadows-false", &off),
    ] {
        let mut s = Scene::from_toml_str(t, &dir, None).expect("valid scene");
        s.image.width = WIDTH;
        s.image.height = HEIGHT;
        let renderer = Renderer::new(&s).expect("valid scene");
        let mut frame = renderer.render();
        group.bench_function(label, |b| {
            b.iter(|| {
                renderer.render_into(&mut frame);
                black_box(&frame.color);
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench_frames, bench_process, bench_leave_out);
criterion_main!(benches);
