//! The scene parser: any bytes as a scene file. Parsing never panics; a
//! scene that parses and is cheap enough is rendered on 1 and 2 threads
//! and its frame checked (finite, the same bits).

use std::path::Path;

/// One input: checks it (panics on a violated invariant).
pub fn check(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let base = crate::common::data_dir();
    match scanline::Scene::from_toml_str(text, &base, Some(Path::new("fuzz.toml"))) {
        Ok(scene) => {
            if crate::common::cheap(&scene) {
                crate::common::render_and_check(&scene);
            }
        }
        Err(e) => {
            let m = e.to_string();
            assert!(!m.contains('\n'), "a multi-line error: {m}");
        }
    }
}
