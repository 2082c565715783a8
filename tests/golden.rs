//! Golden-image tests: every scene in `examples/scenes/` renders to exactly
//! the pixels of `tests/golden/<stem>.png`, with 1 and with 2 threads,
//! checked with the library's own helper, `scanline::golden::assert_matches`
//! under `Tolerance::EXACT` (any changed sample fails; a missing golden
//! fails).
//!
//! Pixels are compared after decoding, never the PNG files' bytes, so a
//! different encoder or compression level does not matter. The renders of
//! every thread count must also agree with each other exactly.
//!
//! On a mismatch the helper writes the actual image and a diff image to
//! `target/scanline-golden/tests/golden/<stem>-actual.png` and
//! `<stem>-diff.png` (the diff: the golden in faded grey, failing pixels
//! red) and the test prints that folder.
//!
//! To (re)generate the goldens after an intended change:
//!
//! ```text
//! SCANLINE_BLESS=1 cargo test --test golden
//! ```
//!
//! and look at the images before committing them.

use std::path::{Path, PathBuf};

use scanline::diff::{self, Ignore, Image};
use scanline::golden::{assert_matches, blessing, Tolerance};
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
fn render(path: &Path, threads: usize) -> Image {
    let mut scene =
        Scene::from_file(path).unwrap_or_else(|e| panic!("{}: cannot load: {e}", path.display()));
    scene.render.threads = threads;
    let frame = scanline::render(&scene)
        .unwrap_or_else(|e| panic!("{}: render failed: {e}", path.display()));
    Image::from(&frame)
}

/// Checks (or, when blessing, writes) one scene's golden; panics on a
/// mismatch.
fn check_scene(path: &Path) {
    let name = stem(path);
    let images: Vec<(usize, Image)> = THREADS.iter().map(|&t| (t, render(path, t))).collect();
    let (t0, first) = &images[0];
    for (t, img) in &images[1..] {
        let same = img.dimensions() == first.dimensions()
            && diff::metrics(first, img, &Tolerance::EXACT, &Ignore::NONE)
                .is_ok_and(|m| m.identical());
        assert!(
            same,
            "{name}: the render with {t} threads differs from the one with {t0}"
        );
    }
    let golden = golden_dir().join(format!("{name}.png"));
    if blessing() {
        assert_matches(&golden, first, Tolerance::EXACT);
        return;
    }
    for (_, img) in &images {
        assert_matches(&golden, img, Tolerance::EXACT);
    }
}

/// The message of a caught panic.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else {
        "panicked (see above)".to_string()
    }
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
    let mut failures: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = scenes
            .iter()
            .map(|p| s.spawn(move || check_scene(p)))
            .collect();
        handles
            .into_iter()
            .zip(&scenes)
            .filter_map(|(h, p)| {
                h.join()
                    .err()
                    .map(|e| format!("{}: {}", stem(p), panic_message(&*e)))
            })
            .collect()
    });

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
