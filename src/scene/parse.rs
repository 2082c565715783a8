//! Reading a scene from a TOML file into a [`Scene`].
//!
//! The document is parsed with `toml`'s spanned document API and decoded by
//! hand (no serde derive), so that every error is one line naming the file,
//! the 1-based line and column of the offending value (or of the key, for an
//! unknown key), and the field as a dotted path such as `lights[1].attenuation`.
//! Unknown keys and tables are errors, so a typo never silently does nothing.
//!
//! This module checks the file format's rules (types, ranges, required keys,
//! material names) and resolves `mesh` paths relative to the scene file,
//! loading them through module `obj`. It does not tessellate primitives,
//! render, or read anything but the scene file and the meshes it names
//! (those through a [`FileSource`], the disk unless told otherwise). The
//! decoded scene is finally passed through [`Scene::validate`].
//!
//! This file is the entry point and the top level of the document; the
//! located-TOML reader is `located`, and each table (or group of small
//! tables) has its own decoder: `settings` (`[image]`, `[render]`,
//! `[ambient]`), `check` (`[check]` and its regions), `camera`, `lights`,
//! `materials`, `objects`,
//! `display`, `overlay`; colours given by a spectrum are `spectral`'s. The tests are under `parse/tests/`.

use std::path::Path;

use glam::DVec3;
use toml::de::DeTable;
use toml::Spanned;

use super::{CheckSettings, Disk, FileSource, Scene};
use crate::error::{Error, Result};
use located::{not_utf8, required_table, Ctx, Table};

/// `[camera]`.
mod camera;
/// `[check]` and `[[check.regions]]`.
mod check;
/// `[display]`.
mod display;
/// `[[lights]]`.
mod lights;
/// The located-TOML reader.
mod located;
/// `[materials]`.
mod materials;
/// `[[objects]]`: shapes, placement, meshes.
mod objects;
/// `[overlay]`.
mod overlay;
/// `[image]`, `[render]`, `[ambient]`.
mod settings;
/// Terrains, polygons and adaptive tessellation.
mod shapes;
/// Colours given by a spectrum.
mod spectral;
#[cfg(test)]
mod tests;

/// The keys of the tables that hold plain values, as the file spells
/// them, by table (`lights[*]`: every light, its keys in groups): what
/// `compare` resolves a bare key through, so that it knows exactly the
/// keys the parser takes.
#[cfg(feature = "overlay")]
pub(crate) const TABLE_KEYS: &[(&str, &[&[&str]])] = &[
    ("image", &[settings::IMAGE_KEYS]),
    ("camera", &[camera::KEYS]),
    ("render", &[settings::RENDER_KEYS]),
    ("display", &[display::KEYS]),
    ("lights[*]", &[&lights::KEYS, &lights::TYPE_KEYS]),
    ("overlay", &[overlay::KEYS]),
];

/// The top-level keys.
const TOP_KEYS: &[&str] = &[
    "image",
    "camera",
    "render",
    "ambient",
    "lights",
    "materials",
    "objects",
    "check",
    "display",
    "overlay",
];

impl Scene {
    /// Reads a scene from a TOML file.
    ///
    /// Relative `mesh` paths are resolved against the file's directory, and
    /// errors name the file as `path` was given. I/O failures are
    /// [`Error::Io`]; everything wrong with the content is [`Error::Input`]
    /// with a line, column and field.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scene> {
        Scene::from_file_with_warnings(path).map(|(scene, _)| scene)
    }

    /// [`Scene::from_file`], and what was repaired on the way, one line
    /// each (located at the file, such as an OBJ's normals of zero length
    /// that were computed from its faces instead). The command prints them.
    pub fn from_file_with_warnings(path: impl AsRef<Path>) -> Result<(Scene, Vec<String>)> {
        let path = path.as_ref();
        let text = Scene::read_text(path)?;
        let base_dir = path.parent().unwrap_or(Path::new(""));
        parse_scene(&text, base_dir, Some(path), &Disk)
    }

    /// The text of the scene file at `path`, read within
    /// [`crate::input::MAX_SCENE_BYTES`] (a larger file, an endless device
    /// or a NUL byte is a located error, before it is all read), as UTF-8.
    pub fn read_text(path: impl AsRef<Path>) -> Result<String> {
        let path = path.as_ref();
        let bytes = crate::input::read_bounded(
            path,
            crate::input::MAX_SCENE_BYTES,
            "a scene file",
            crate::input::Content::Text,
        )?;
        String::from_utf8(bytes).map_err(|e| {
            let up_to = e.utf8_error().valid_up_to();
            not_utf8(e.as_bytes(), up_to, path)
        })
    }

    /// Reads a scene from TOML text.
    ///
    /// `base_dir` is the directory relative `mesh` paths are resolved
    /// against; `label` is the file name used in error locations (none for
    /// text that did not come from a file). The result has passed
    /// [`Scene::validate`].
    pub fn from_toml_str(text: &str, base_dir: &Path, label: Option<&Path>) -> Result<Scene> {
        parse_scene(text, base_dir, label, &Disk).map(|(scene, _)| scene)
    }

    /// [`Scene::from_toml_str`] reading the files the scene names (meshes,
    /// their material libraries, terrain CSVs) from `files` instead of the
    /// disk: for example a [`MemoryFiles`](crate::scene::MemoryFiles) on a
    /// host without a filesystem. The same checks and errors.
    pub fn from_toml_str_with(
        text: &str,
        base_dir: &Path,
        label: Option<&Path>,
        files: &dyn FileSource,
    ) -> Result<Scene> {
        parse_scene(text, base_dir, label, files).map(|(scene, _)| scene)
    }
}

/// The scene of `text` and its warnings.
fn parse_scene(
    text: &str,
    base_dir: &Path,
    label: Option<&Path>,
    files: &dyn FileSource,
) -> Result<(Scene, Vec<String>)> {
    let ctx = Ctx::new(text, label, base_dir, files);
    let root = DeTable::parse(text).map_err(|e| ctx.syntax_error(&e))?;
    let scene = decode_scene(&ctx, &root)?;
    scene.validate().map_err(|e| ctx.with_label(e))?;
    Ok((scene, ctx.take_warnings()))
}

/// Decodes the whole document.
fn decode_scene(ctx: &Ctx<'_>, root: &Spanned<DeTable<'_>>) -> Result<Scene> {
    let root = Table {
        ctx,
        map: root.get_ref(),
        span: root.span(),
        path: String::new(),
    };
    if root.map.is_empty() {
        return Err(Error::input(ctx.file_location(), "the scene file is empty"));
    }
    root.allow(TOP_KEYS)?;
    let image = settings::decode_image(&required_table(&root, "image")?)?;
    let camera = camera::decode_camera(&required_table(&root, "camera")?)?;
    let render = match root.get("render") {
        Some(f) => settings::decode_render(&f.table()?, &image)?,
        None => settings::default_render(),
    };
    let display = match root.get("display") {
        Some(f) => display::decode_display(&f.table()?)?,
        None => crate::scene::display_settings::DisplaySettings::default(),
    };
    let ambient = match root.get("ambient") {
        Some(f) => settings::decode_ambient(&f.table()?)?,
        None => DVec3::ZERO,
    };
    let check = match root.get("check") {
        Some(f) => check::decode_check(&f.table()?)?,
        None => CheckSettings::default(),
    };
    let overlay = match root.get("overlay") {
        Some(f) => overlay::decode_overlay(&f.table()?)?,
        None => crate::scene::overlay_settings::OverlaySettings::default(),
    };
    let mut materials = materials::decode_materials(&root)?;
    let lights = lights::decode_lights(&root)?;
    let objects = objects::decode_objects(&root, &mut materials)?;
    Ok(Scene {
        image,
        camera,
        render,
        ambient,
        lights,
        materials: materials.list,
        objects,
        check,
        display,
        overlay,
    })
}
