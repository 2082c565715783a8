//! Shared by the web crate's tests: the repository's paths, the example
//! scenes, and the digest of a golden image computed natively.
//!
//! What it does not do: run a browser or build the site.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use scanline::diff::Image;
use scanline_web::sha256::sha256_hex;

/// The repository's root (the web crate is `web/` in it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("web/ is inside the repository")
        .to_path_buf()
}

/// The example scenes' names (`examples/scenes/NAME.toml`), sorted.
pub fn example_scenes() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("examples/scenes"))
        .expect("examples/scenes")
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "toml").then(|| p.file_stem()?.to_str().map(String::from))?
        })
        .collect();
    names.sort();
    names
}

/// The SHA-256 (hex) of the decoded RGBA8 pixels of `tests/golden/NAME.png`.
pub fn golden_digest(name: &str) -> String {
    let path = root().join("tests/golden").join(format!("{name}.png"));
    let img = Image::load_png(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let bytes: Vec<u8> = img.rgba8().iter().flatten().copied().collect();
    sha256_hex(&bytes)
}
