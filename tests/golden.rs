//! Golden-image tests: every scene in `examples/scenes/` renders to exactly
//! the pixels of `tests/golden/<stem>.png`, with 1 and with 2 threads.
//!
//! Pixels are compared after decoding (RGB bytes), never the PNG files'
//! bytes, so a different encoder or compression level does not matter.
//!
//! On a mismatch the actual image and a diff image are written to
//! `target/golden-failures/<stem>-actual.png` and `<stem>-diff.png` (in the
//! diff, unchanged pixels are the golden darkened to a quarter, changed ones
//! red, brighter the larger the change).
//!
//! To (re)generate the goldens after an intended change:
//!
//! ```text
//! SCANLINE_BLESS=1 cargo test --test golden
//! ```
//!
//! and look at the images before committing them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use image::RgbImage;
use scanline::Scene;

/// The thread counts every scene is rendered with; all must match the golden.
const THREADS: [usize; 2] = [1, 2];

fn manifest_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scenes_dir() -> PathBuf {
    manifest_dir().join("examples/scenes")
}

fn golden_dir() -> PathBuf {
    manifest_dir().join("tests/golden")
}

/// `target/golden-failures` (under `CARGO_TARGET_DIR` when that is set).
fn failures_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| {
            if p.is_absolute() {
                p
            } else {
                manifest_dir().join(p)
            }
        })
        .unwrap_or_else(|| manifest_dir().join("target"));
    target.join("golden-failures")
}

fn blessing() -> bool {
    std::env::var("SCANLINE_BLESS").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// Every `*.toml` in `examples/scenes/`, sorted by file name.
fn scene_files() -> Vec<PathBuf> {
    let dir = scenes_dir();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .expect("a file name")
        .to_string_lossy()
        .into_owned()
}

/// Renders a scene file with the given thread count.
fn render(path: &Path, threads: usize) -> RgbImage {
    let mut scene =
        Scene::from_file(path).unwrap_or_else(|e| panic!("{}: cannot load: {e}", path.display()));
    scene.render.threads = threads;
    let frame = scanline::render(&scene)
        .unwrap_or_else(|e| panic!("{}: render failed: {e}", path.display()));
    frame.to_rgb8()
}

/// Number of differing pixels and the largest channel difference.
fn compare(actual: &RgbImage, golden: &RgbImage) -> (usize, u8) {
    let mut count = 0;
    let mut max = 0u8;
    for (a, g) in actual.pixels().zip(golden.pixels()) {
        let d = (0..3).map(|c| a[c].abs_diff(g[c])).max().unwrap_or(0);
        if d > 0 {
            count += 1;
            max = max.max(d);
        }
    }
    (count, max)
}

/// Unchanged pixels: the golden at a quarter brightness; changed ones: red,
/// from 128 (a difference of 1) to 255 (a difference of 16 or more).
fn diff_image(actual: &RgbImage, golden: &RgbImage) -> RgbImage {
    RgbImage::from_fn(golden.width(), golden.height(), |x, y| {
        let (a, g) = (actual.get_pixel(x, y), golden.get_pixel(x, y));
        let d = (0..3).map(|c| a[c].abs_diff(g[c])).max().unwrap_or(0);
        if d == 0 {
            image::Rgb([g[0] / 4, g[1] / 4, g[2] / 4])
        } else {
            let v = (120 + 8 * u32::from(d)).min(255) as u8;
            image::Rgb([v, 0, 0])
        }
    })
}

/// Writes `<stem>-actual.png` and, if a golden of the same size exists,
/// `<stem>-diff.png`; returns a note naming them.
fn write_failure(stem: &str, actual: &RgbImage, golden: Option<&RgbImage>) -> String {
    let dir = failures_dir();
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return format!(" (could not create {}: {e})", dir.display());
    }
    let actual_path = dir.join(format!("{stem}-actual.png"));
    let mut note = String::new();
    match scanline::save_rgb8_png(actual, &actual_path) {
        Ok(()) => write!(note, "; actual: {}", actual_path.display()).unwrap(),
        Err(e) => write!(note, "; could not write the actual image: {e}").unwrap(),
    }
    if let Some(golden) = golden.filter(|g| g.dimensions() == actual.dimensions()) {
        let diff_path = dir.join(format!("{stem}-diff.png"));
        match scanline::save_rgb8_png(&diff_image(actual, golden), &diff_path) {
            Ok(()) => write!(note, ", diff: {}", diff_path.display()).unwrap(),
            Err(e) => write!(note, "; could not write the diff image: {e}").unwrap(),
        }
    }
    note
}

/// Removes the failure images of an earlier run for a scene that now passes.
fn remove_stale_failures(stem: &str) {
    for suffix in ["actual", "diff"] {
        let _ = std::fs::remove_file(failures_dir().join(format!("{stem}-{suffix}.png")));
    }
}

/// Checks (or, when blessing, writes) one scene's golden. `Err` describes
/// what is wrong, in one line.
fn check_scene(path: &Path, bless: bool) -> Result<(), String> {
    let stem = stem(path);
    let images: Vec<(usize, RgbImage)> = THREADS.iter().map(|&t| (t, render(path, t))).collect();
    let golden_path = golden_dir().join(format!("{stem}.png"));
    if bless {
        let (t0, first) = &images[0];
        for (t, img) in &images[1..] {
            let (n, max) = compare(img, first);
            if img.dimensions() != first.dimensions() || n > 0 {
                return Err(format!(
                    "{stem}: {t} threads differ from {t0} ({n} pixels, max channel difference {max}); not blessed"
                ));
            }
        }
        std::fs::create_dir_all(golden_dir()).map_err(|e| format!("{stem}: {e}"))?;
        scanline::save_rgb8_png(first, &golden_path)
            .map_err(|e| format!("{stem}: cannot write the golden: {e}"))?;
        remove_stale_failures(&stem);
        eprintln!("blessed {}", golden_path.display());
        return Ok(());
    }
    if !golden_path.exists() {
        let note = write_failure(&stem, &images[0].1, None);
        return Err(format!(
            "{stem}: no golden image {} (generate it with `SCANLINE_BLESS=1 cargo test --test golden` and look at it){note}",
            golden_path.display()
        ));
    }
    let golden = image::open(&golden_path)
        .map_err(|e| format!("{stem}: cannot decode {}: {e}", golden_path.display()))?
        .to_rgb8();
    let mut problems = Vec::new();
    for (t, img) in &images {
        if img.dimensions() != golden.dimensions() {
            problems.push(format!(
                "{t} threads: size {}x{}, golden {}x{}",
                img.width(),
                img.height(),
                golden.width(),
                golden.height()
            ));
            continue;
        }
        let (n, max) = compare(img, &golden);
        if n > 0 {
            problems.push(format!(
                "{t} threads: {n} of {} pixels differ, max channel difference {max}",
                golden.width() * golden.height()
            ));
        }
    }
    if problems.is_empty() {
        remove_stale_failures(&stem);
        return Ok(());
    }
    // The first thread count that differs is the one written out.
    let bad = images
        .iter()
        .find(|(_, img)| img.dimensions() != golden.dimensions() || compare(img, &golden).0 > 0)
        .map_or(&images[0].1, |(_, img)| img);
    let note = write_failure(&stem, bad, Some(&golden));
    Err(format!("{stem}: {}{note}", problems.join("; ")))
}

#[test]
fn scenes_match_golden_images() {
    let scenes = scene_files();
    assert!(
        scenes.iter().any(|p| p.ends_with("default.toml")),
        "examples/scenes/default.toml not found among {scenes:?}"
    );
    let bless = blessing();
    // One scene per thread: each renders in well under a second, but there
    // are several and each is rendered twice.
    let results: Vec<Result<(), String>> = std::thread::scope(|s| {
        let handles: Vec<_> = scenes
            .iter()
            .map(|p| s.spawn(move || check_scene(p, bless)))
            .collect();
        handles
            .into_iter()
            .zip(&scenes)
            .map(|(h, p)| {
                h.join()
                    .unwrap_or_else(|_| Err(format!("{}: panicked (see above)", stem(p))))
            })
            .collect()
    });
    let mut failures: Vec<String> = results.into_iter().filter_map(Result::err).collect();

    // Goldens whose scene is gone: removed when blessing, an error otherwise.
    let stems: Vec<String> = scenes.iter().map(|p| stem(p)).collect();
    if let Ok(entries) = std::fs::read_dir(golden_dir()) {
        let mut orphans: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .filter(|p| !stems.contains(&stem(p)))
            .collect();
        orphans.sort();
        for p in orphans {
            if bless {
                std::fs::remove_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                eprintln!("removed {} (no such scene)", p.display());
            } else {
                failures.push(format!(
                    "{}: golden image without a scene in examples/scenes/ (delete it, or bless)",
                    p.display()
                ));
            }
        }
    }

    assert!(
        failures.is_empty(),
        "{} of {} scenes do not match their golden image:\n  {}",
        failures.len(),
        scenes.len(),
        failures.join("\n  ")
    );
}

#[test]
fn golden_diff_helpers() {
    let golden = RgbImage::from_fn(3, 2, |x, y| {
        image::Rgb([(x * 40) as u8, (y * 80) as u8, 200])
    });
    let mut actual = golden.clone();
    assert_eq!(compare(&actual, &golden), (0, 0));
    actual.put_pixel(1, 1, image::Rgb([40, 80, 203]));
    actual.put_pixel(2, 0, image::Rgb([90, 0, 200]));
    assert_eq!(compare(&actual, &golden), (2, 10));
    let diff = diff_image(&actual, &golden);
    assert_eq!(diff.get_pixel(0, 0), &image::Rgb([0, 0, 50]));
    assert_eq!(diff.get_pixel(1, 1), &image::Rgb([144, 0, 0]));
    assert_eq!(diff.get_pixel(2, 0), &image::Rgb([200, 0, 0]));
}
