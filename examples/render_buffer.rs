//! The library without any Cargo feature: reads a TOML scene, renders it
//! into a buffer and writes it as a binary PPM (P6) with the standard
//! library only — no `image`, no tiny-skia, no clap.
//!
//! `cargo run --no-default-features --example render_buffer -- SCENE.toml OUT.ppm`
//! (without arguments: the built-in default scene to `render_buffer.ppm`).

use std::io::Write as _;
use std::process::ExitCode;

use scanline::Scene;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let scene = match args.next() {
        Some(path) => Scene::from_file(&path),
        None => Ok(Scene::default_scene()),
    };
    let out = args
        .next()
        .unwrap_or_else(|| "render_buffer.ppm".to_string());
    let frame = match scene.and_then(|s| scanline::render(&s)) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("render_buffer: {e}");
            return ExitCode::from(2);
        }
    };
    // Three bytes a pixel, row-major: the display stage's stored values.
    let bytes = frame.rgb8_bytes();
    let mut ppm = format!("P6\n{} {}\n255\n", frame.width, frame.height).into_bytes();
    ppm.extend_from_slice(&bytes);
    let written = std::fs::File::create(&out).and_then(|mut f| f.write_all(&ppm));
    if let Err(e) = written {
        eprintln!("render_buffer: {out}: {e}");
        return ExitCode::from(2);
    }
    println!("{}×{} pixels to {out}", frame.width, frame.height);
    ExitCode::SUCCESS
}
