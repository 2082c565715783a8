//! Tests of the scene parser, by area, with the shared minimal scene
//! `MIN` and its helpers. Every error is asserted with its exact text and
//! FILE:LINE:COLUMN: FIELD location.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::located::line_col;
use super::settings::default_render;
use crate::error::{Error, Result};
use crate::scene::{
    Camera, CheckSettings, ImageSettings, Interpolation, Light, LightKind, Material, Object,
    RenderSettings, Scene, Shading, Shape,
};

/// `[camera]`.
mod camera;
/// `[display]` (its own minimal scene).
mod display;
/// `[[lights]]`.
mod lights;
/// `[materials]`, transparency keys.
mod materials;
/// `[[objects]]`: shapes, placement, meshes.
mod objects;
/// `[overlay]` (its own minimal scene).
mod overlay;
/// The located-TOML reader: keys, types, ranges, syntax, locations, files.
mod reader;
/// Each rule written once: `Scene::validate` and the parser agree.
mod rules;
/// Whole scenes and their defaults.
mod scene;
/// `[render]` and `[check]`.
mod settings;
/// Adaptive tessellation, terrains, polygons (and without `triangulate`).
mod shapes;

/// A minimal valid scene; `fov_y` is on line 9, its value at column 9.
const MIN: &str = "[image]
width = 4
height = 3
[camera]
eye = [0, 0, 5]
target = 0
up = [0, 1, 0]
near = 0.1
fov_y = 45
[materials.m]
kd = 1
[[objects]]
sphere = { radius = 1 }
material = \"m\"
";

fn parse(text: &str) -> Result<Scene> {
    Scene::from_toml_str(text, Path::new(""), Some(Path::new("s.toml")))
}

fn err(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// MIN with `from` replaced by `to` (which must occur).
fn min_with(from: &str, to: &str) -> String {
    assert!(MIN.contains(from), "{from:?} not in MIN");
    MIN.replacen(from, to, 1)
}

/// MIN with `extra` appended.
fn min_plus(extra: &str) -> String {
    format!("{MIN}{extra}")
}

/// Line number of the first line of MIN + extra that follows MIN.
const AFTER: usize = 15;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("scanline-parse-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
