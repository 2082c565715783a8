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

use super::located::Table;
use crate::error::Result;
use crate::scene::overlay_settings::{
    line_width_rule, normal_length_rule, Edges, HiddenLines, OverlaySettings,
};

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
        s.normal_length = Some(f.number_where(normal_length_rule)?);
    }
    if let Some(f) = t.get("line_width") {
        s.line_width = f.number_where(line_width_rule)?;
    }
    Ok(s)
}
