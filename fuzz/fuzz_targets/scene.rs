//! The scene parser: any bytes as a scene file. Parsing never panics; a
//! scene that parses and is cheap enough is rendered on 1 and 2 threads
//! and its frame checked (finite, the same bits).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

mod common;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    match scanline::Scene::from_toml_str(text, &base, Some(Path::new("fuzz.toml"))) {
        Ok(scene) => {
            if common::cheap(&scene) {
                common::render_and_check(&scene);
            }
        }
        Err(e) => {
            let m = e.to_string();
            assert!(!m.contains('\n'), "a multi-line error: {m}");
        }
    }
});
