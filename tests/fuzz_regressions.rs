//! The inputs the fuzz targets found (`fuzz/regressions/<target>/`), and
//! a sample of the stored corpus (`fuzz/corpus/<target>/`), run through the targets' own
//! checks (`fuzz/checks/*.rs`, compiled here as plain modules): every
//! input that once failed keeps passing in a plain `cargo test`, without
//! nightly. See `fuzz/README.md` for the runs and what each input was.

#[path = "../fuzz/checks/common.rs"]
#[allow(dead_code)]
mod common;
#[path = "../fuzz/checks/obj.rs"]
mod obj;
#[path = "../fuzz/checks/png.rs"]
mod png;
#[path = "../fuzz/checks/raster.rs"]
mod raster;
#[path = "../fuzz/checks/scene.rs"]
mod scene;

use std::path::Path;

/// Every file of `fuzz/<folder>/<target>/`, sorted, with its contents.
fn inputs(folder: &str, target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz")
        .join(folder)
        .join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect()
}

/// Runs `check` on every regression input and on every corpus input, and
/// returns how many regression inputs there were.
fn run(target: &str, check: fn(&[u8])) -> usize {
    let found = inputs("regressions", target);
    for (name, data) in &found {
        let r = std::panic::catch_unwind(|| check(data));
        assert!(r.is_ok(), "fuzz/regressions/{target}/{name} fails again");
    }
    let corpus = inputs("corpus", target);
    assert!(!corpus.is_empty(), "fuzz/corpus/{target} is empty");
    // A fixed sample of at most 120 corpus inputs (every k-th by name),
    // so that a plain `cargo test` stays quick; CI's fuzz step runs them
    // all.
    let k = corpus.len().div_ceil(120);
    for (name, data) in corpus.iter().step_by(k) {
        let r = std::panic::catch_unwind(|| check(data));
        assert!(r.is_ok(), "fuzz/corpus/{target}/{name} fails");
    }
    found.len()
}

#[test]
fn raster_regressions() {
    assert!(run("raster", raster::check) >= 2);
}

#[test]
fn scene_regressions() {
    run("scene", scene::check);
}

#[test]
fn obj_regressions() {
    run("obj", obj::check);
}

#[test]
fn png_regressions() {
    run("png", png::check);
}
