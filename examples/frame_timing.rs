//! Renders a scene file repeatedly and prints per-stage timings: a quick
//! way to see where a frame's time goes.
//!
//! `cargo run --release --example frame_timing -- SCENE.toml [FRAMES] [THREADS]`

use scanline::{Frame, Renderer, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: frame_timing SCENE.toml [FRAMES] [THREADS]")?;
    let frames: usize = args.next().map_or(Ok(10), |s| s.parse())?;
    let mut scene = Scene::from_file(&path)?;
    if let Some(t) = args.next() {
        scene.render.threads = t.parse()?;
    }
    let r = Renderer::new(&scene)?;
    let mut frame: Frame = r.render();
    println!(
        "prepare {:.2} ms, {} triangles, {} fragments",
        frame.stats.prepare_ms, frame.stats.triangles, frame.stats.fragments
    );
    let mut totals = Vec::new();
    for _ in 0..frames {
        r.render_into(&mut frame);
        let s = &frame.stats;
        let total = s.vertex_ms + s.raster_ms + s.shadow_ms + s.transparency_ms;
        totals.push(total);
        println!(
            "vertex {:7.2} ms  raster {:7.2} ms  shadows {:7.2} ms  transparency {:7.2} ms  total {total:7.2} ms",
            s.vertex_ms, s.raster_ms, s.shadow_ms, s.transparency_ms
        );
    }
    totals.sort_by(f64::total_cmp);
    if let Some(m) = totals.get(totals.len() / 2) {
        println!("median {m:.2} ms over {frames} frames");
    }
    Ok(())
}
