//! Decoding the `[overlay]` table into [`OverlaySettings`].
//!
//! ```toml
//! [overlay]
//! wireframe = true          # triangle edges
//! hidden_lines = "remove"   # "remove" (default) | "dashed" | "show"
//! edges = "all"             # "all" (default) | "creases"
//! normals = true            # vertex normals as arrows
//! face_normals = true       # face normals as arrows
//! normal_length = 0.2       # world units (default 4% of the scene's size)
//! lights = true             # light gizmos
//! axes = true               # the camera's axes
//! bounds = true             # bounding boxes
//! masks = true              # shadow-mask tint per light
//! depth = true              # depth visualisation
//! labels = true             # text labels (default true)
//! line_width = 1.0          # pixels, (0, 16]
//! ```
//!
//! Every bad value is reported at its line and column. What it does not
//! do: draw (module `overlay`).

use super::{positive_check, Table};
use crate::error::Result;
use crate::scene::overlay_settings::{Edges, HiddenLines, OverlaySettings};

/// The keys of `[overlay]`.
pub(super) const KEYS: &[&str] = &[
    "wireframe",
    "hidden_lines",
    "edges",
    "normals",
    "face_normals",
    "normal_length",
    "lights",
    "axes",
    "bounds",
    "masks",
    "depth",
    "labels",
    "line_width",
];

/// `[overlay]`.
pub(super) fn decode_overlay(t: &Table<'_, '_>) -> Result<OverlaySettings> {
    t.allow(KEYS)?;
    let mut s = OverlaySettings::default();
    for (key, slot) in [
        ("wireframe", &mut s.wireframe),
        ("normals", &mut s.normals),
        ("face_normals", &mut s.face_normals),
        ("lights", &mut s.lights),
        ("axes", &mut s.axes),
        ("bounds", &mut s.bounds),
        ("masks", &mut s.masks),
        ("depth", &mut s.depth),
        ("labels", &mut s.labels),
    ] {
        if let Some(f) = t.get(key) {
            *slot = f.boolean()?;
        }
    }
    if let Some(f) = t.get("hidden_lines") {
        let options = [
            ("remove", HiddenLines::Remove),
            ("dashed", HiddenLines::Dashed),
            ("show", HiddenLines::Show),
        ];
        s.hidden_lines = f.choice(&options, "hidden_lines")?;
    }
    if let Some(f) = t.get("edges") {
        s.edges = f.choice(&[("all", Edges::All), ("creases", Edges::Creases)], "edges")?;
    }
    if let Some(f) = t.get("normal_length") {
        let v = f.number()?;
        s.normal_length = Some(positive_check(v).map_or(Ok(v), |m| Err(f.err(m)))?);
    }
    if let Some(f) = t.get("line_width") {
        let v = f.number()?;
        if !(v > 0.0 && v <= 16.0) {
            return Err(f.err(format!("must be in (0, 16], got {v}")));
        }
        s.line_width = v;
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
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
        assert!(err("normal_length = -1\n")
            .starts_with("s.toml:14:17: overlay.normal_length: must be > 0"));
        assert!(err("wirefrme = true\n").starts_with("s.toml:14:1: overlay.wirefrme: unknown key"));
    }
}
