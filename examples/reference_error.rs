//! The rasterizer's error against the exact reference, per scene: renders
//! each scene with both (`scanline::render` and
//! `scanline::reference::render_exact`), compares the stored 8-bit images
//! and prints RMSE and largest difference in levels, the share of pixels
//! more than 1 level apart, shadow-mask disagreement, and both times.
//!
//! ```text
//! cargo run --release --example reference_error [-- SCENE.toml ...] [--scale K]
//! ```
//!
//! Without scene arguments it takes every `examples/scenes/*.toml`.
//! `--scale K` divides the image size by K (for quick looks).

use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), scanline::Error> {
    let mut scale = 1u32;
    let mut scenes: Vec<PathBuf> = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--scale" {
            scale = args.next().and_then(|s| s.parse().ok()).unwrap_or(1).max(1);
        } else {
            scenes.push(a.into());
        }
    }
    if scenes.is_empty() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes");
        let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| scanline::Error::Io {
                path: dir.into(),
                source: e,
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        found.sort();
        scenes = found;
    }
    println!(
        "{:<34} {:>7} {:>5} {:>8} {:>9} {:>9} {:>9}",
        "scene", "RMSE", "max", ">1 lvl", "mask diff", "raster ms", "exact ms"
    );
    for path in &scenes {
        let mut scene = scanline::Scene::from_file(path)?;
        scene.image.width = (scene.image.width / scale).max(1);
        scene.image.height = (scene.image.height / scale).max(1);
        let t0 = Instant::now();
        let raster = scanline::render(&scene)?;
        let t1 = Instant::now();
        let exact = scanline::reference::render_exact(&scene, 1)?;
        let t2 = Instant::now();
        let (a, b) = (raster.to_rgb8(), exact.to_rgb8());
        let (mut sum, mut max, mut over) = (0.0f64, 0u8, 0usize);
        for (pa, pb) in a.pixels().zip(b.pixels()) {
            let mut worst = 0;
            for k in 0..3 {
                let d = pa[k].abs_diff(pb[k]);
                sum += f64::from(d) * f64::from(d);
                worst = worst.max(d);
            }
            max = max.max(worst);
            over += usize::from(worst > 1);
        }
        let n = a.pixels().len();
        let rmse = (sum / (3 * n) as f64).sqrt();
        let mut mask_diff = String::from("-");
        if !raster.masks.is_empty() {
            let (mut differ, mut visible) = (0usize, 0usize);
            for (mr, me) in raster.masks.iter().zip(&exact.masks) {
                for i in 0..n {
                    if raster.depth[i] > 0.0 && exact.depth[i] > 0.0 {
                        visible += 1;
                        differ += usize::from((mr.mask[i] >= 0.5) != (me.mask[i] >= 0.5));
                    }
                }
            }
            mask_diff = format!("{:.3}%", 100.0 * differ as f64 / visible.max(1) as f64);
        }
        let name = path
            .file_name()
            .map_or(String::new(), |s| s.to_string_lossy().into_owned());
        println!(
            "{:<34} {:>7.3} {:>5} {:>7.2}% {:>9} {:>9.1} {:>9.1}",
            name,
            rmse,
            max,
            100.0 * over as f64 / n as f64,
            mask_diff,
            (t1 - t0).as_secs_f64() * 1e3,
            (t2 - t1).as_secs_f64() * 1e3
        );
    }
    Ok(())
}
