//! The playground's own code path, run natively: every example scene
//! rendered by `Session` (scene text parsed against in-memory files, as in
//! the page) has the digest of its golden image's decoded RGBA8 pixels, and
//! an invalid scene fails with its located one-line message and line.
//!
//! What it does not do: run the WebAssembly build (tests/chromium.rs does).

mod common;

use scanline_web::session::Session;

/// A session with the files the page inlines (scenes' CSVs, models).
fn session() -> Session {
    let mut s = Session::new();
    let root = common::root();
    for dir in ["examples/scenes", "examples/models"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(&root).unwrap().to_str().unwrap().to_string();
            s.add_file(&rel, &std::fs::read(&p).unwrap());
        }
    }
    s
}

#[test]
fn every_example_scene_matches_its_golden() {
    let mut s = session();
    let names = common::example_scenes();
    assert!(names.len() >= 20, "example scenes: {names:?}");
    for name in &names {
        let path = common::root().join(format!("examples/scenes/{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        s.render(&text, name)
            .unwrap_or_else(|f| panic!("{name}: {}", f.message));
        assert_eq!(s.digest(), common::golden_digest(name), "{name}");
    }
}

#[test]
fn an_invalid_scene_is_located_in_the_editor() {
    let mut s = session();
    let text = "[image]\nwidth = 64\nheight = -3\n";
    let f = s.render(text, "broken").unwrap_err();
    assert!(
        f.message
            .starts_with("examples/scenes/broken.toml:3:10: image.height: "),
        "{}",
        f.message
    );
    assert_eq!((f.line, f.column), (Some(3), Some(10)));
    assert!(!f.message.contains('\n'));
    // A missing model is reported in the scene, at its `mesh` line.
    let text = "[image]\nwidth = 8\nheight = 8\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n\
                fov_y = 40\n[[objects]]\nmesh = \"../models/nope.obj\"\n";
    let f = s.render(text, "missing").unwrap_err();
    assert!(f.message.contains("nope.obj"), "{}", f.message);
    assert!(
        f.message.starts_with("examples/scenes/missing.toml:9:"),
        "{}",
        f.message
    );
    assert_eq!(f.line, Some(9));
}
