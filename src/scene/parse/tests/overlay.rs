//! `[overlay]`: the defaults, every key decoded, bad values located.

use std::path::Path;

use crate::scene::overlay_settings::{Edges, HiddenLines, OverlaySettings};
use crate::Scene;

const MIN: &str = "\
[image]
width = 8
height = 8
[camera]
eye = [0, 0, 5]
target = [0, 0, 0]
fov_y = 45
[materials.m]
kd = 1
[[objects]]
sphere = { radius = 1 }
material = \"m\"
[overlay]
";

fn parse(overlay: &str) -> crate::Result<OverlaySettings> {
    let text = format!("{MIN}{overlay}");
    Scene::from_toml_str(&text, Path::new(""), Some(Path::new("s.toml"))).map(|s| s.overlay)
}

fn err(overlay: &str) -> String {
    match parse(overlay) {
        Ok(s) => panic!("expected an error for {overlay:?}, got {s:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn default_and_full_table() {
    assert_eq!(parse("").unwrap(), OverlaySettings::default());
    let text = MIN.replace("[overlay]\n", "");
    let s = Scene::from_toml_str(&text, Path::new(""), None).unwrap();
    assert!(!s.overlay.any());
    let s = parse(
        "wireframe = true\nhidden_lines = \"dashed\"\nedges = \"creases\"\nnormals = true\n\
         face_normals = true\nnormal_length = 0.25\nlights = true\naxes = true\nbounds = true\n\
         masks = true\ndepth = true\nlabels = false\nline_width = 2\n",
    )
    .unwrap();
    assert!(s.wireframe && s.normals && s.face_normals && s.lights && s.axes);
    assert!(s.bounds && s.masks && s.depth && !s.labels);
    assert_eq!(
        (s.hidden_lines, s.edges),
        (HiddenLines::Dashed, Edges::Creases)
    );
    assert_eq!((s.normal_length, s.line_width), (Some(0.25), 2.0));
}

#[test]
fn bad_values_are_located() {
    assert_eq!(
        err("wireframe = 1\n"),
        "s.toml:14:13: overlay.wireframe: expected a boolean, found an integer"
    );
    assert!(err("hidden_lines = \"maybe\"\n")
        .starts_with("s.toml:14:16: overlay.hidden_lines: unknown hidden_lines"));
    assert_eq!(
        err("line_width = 0\n"),
        "s.toml:14:14: overlay.line_width: must be in (0, 16], got 0"
    );
    assert!(
        err("normal_length = -1\n").starts_with("s.toml:14:17: overlay.normal_length: must be > 0")
    );
    assert!(err("wirefrme = true\n").starts_with("s.toml:14:1: overlay.wirefrme: unknown key"));
}
