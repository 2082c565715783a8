//! Renders the built-in default scene (`examples/scenes/default.toml`) and
//! saves it as a PNG.
//!
//! `cargo run --example render_default [-- OUT.png]` (default `default.png`
//! in the current directory).

use std::path::PathBuf;

use scanline::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("default.png"), PathBuf::from);
    let scene = Scene::default_scene();
    let frame = scanline::render(&scene)?;
    frame.save_png(&out)?;
    let s = &frame.stats;
    println!(
        "{}: {}x{}, {} triangles, {} fragments, {} threads, {:.1} ms",
        out.display(),
        frame.width,
        frame.height,
        s.triangles,
        s.fragments,
        s.threads,
        s.prepare_ms + s.vertex_ms + s.raster_ms
    );
    Ok(())
}
