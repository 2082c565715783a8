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
//! render, or read anything but the scene file and the meshes it names. The
//! decoded scene is finally passed through [`Scene::validate`].

use std::borrow::Cow;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::DVec3;
use toml::de::{DeFloat, DeInteger, DeTable, DeValue};
use toml::Spanned;

use super::{
    Camera, CheckSettings, ImageSettings, Interpolation, Light, LightKind, Material, Object,
    RenderSettings, Scene, Shading, Shadow, Shape, MAX_IMAGE_SIZE,
};
use crate::error::{Error, Location, Result};

/// A spanned TOML value.
type Value<'i> = Spanned<DeValue<'i>>;
/// A spanned TOML key.
type Key<'i> = Spanned<Cow<'i, str>>;

/// `[check]`, in its own file (`parse/check.rs`).
mod check;
/// `[display]`, in its own file (`parse/display.rs`).
mod display;
/// `[overlay]`, in its own file (`parse/overlay.rs`).
mod overlay;

/// The keys of `[image]`.
const IMAGE_KEYS: &[&str] = &["width", "height", "background"];
/// The keys of `[camera]`.
const CAMERA_KEYS: &[&str] = &["eye", "target", "up", "fov_y", "near", "far"];
/// The keys of `[render]`.
const RENDER_KEYS: &[&str] = &["shading", "interpolation", "threads", "medium_ior"];

/// The keys of the tables that hold plain values, as the file spells
/// them, by table (`lights[*]`: every light, its keys in groups): what
/// `compare` resolves a bare key through, so that it knows exactly the
/// keys the parser takes.
pub(crate) const TABLE_KEYS: &[(&str, &[&[&str]])] = &[
    ("image", &[IMAGE_KEYS]),
    ("camera", &[CAMERA_KEYS]),
    ("render", &[RENDER_KEYS]),
    ("display", &[display::KEYS]),
    ("lights[*]", &[&LIGHT_KEYS, &LIGHT_TYPE_KEYS]),
    ("overlay", &[overlay::KEYS]),
];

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
const SHAPES: &[&str] = &["mesh", "sphere", "plane", "cube", "cylinder", "torus"];
const OBJECT_KEYS: &[&str] = &[
    "mesh",
    "sphere",
    "plane",
    "cube",
    "cylinder",
    "torus",
    "material",
    "translate",
    "rotate",
    "scale",
    "two_sided",
];

impl Scene {
    /// Reads a scene from a TOML file.
    ///
    /// Relative `mesh` paths are resolved against the file's directory, and
    /// errors name the file as `path` was given. I/O failures are
    /// [`Error::Io`]; everything wrong with the content is [`Error::Input`]
    /// with a line, column and field.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scene> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let text =
            std::str::from_utf8(&bytes).map_err(|e| not_utf8(&bytes, e.valid_up_to(), path))?;
        let base_dir = path.parent().unwrap_or(Path::new(""));
        Scene::from_toml_str(text, base_dir, Some(path))
    }

    /// Reads a scene from TOML text.
    ///
    /// `base_dir` is the directory relative `mesh` paths are resolved
    /// against; `label` is the file name used in error locations (none for
    /// text that did not come from a file). The result has passed
    /// [`Scene::validate`].
    pub fn from_toml_str(text: &str, base_dir: &Path, label: Option<&Path>) -> Result<Scene> {
        let ctx = Ctx {
            src: text,
            label: label.map(Path::to_path_buf),
            base_dir,
        };
        let root = DeTable::parse(text).map_err(|e| ctx.syntax_error(&e))?;
        let scene = decode_scene(&ctx, &root)?;
        scene.validate().map_err(|e| ctx.with_label(e))?;
        Ok(scene)
    }
}

/// The error for a file that is not UTF-8, at the first bad byte.
fn not_utf8(bytes: &[u8], valid_up_to: usize, path: &Path) -> Error {
    let prefix = String::from_utf8_lossy(&bytes[..valid_up_to]);
    let (line, column) = line_col(&prefix, prefix.len());
    Error::input(
        Location::file(path).at(line, column),
        "the scene file is not valid UTF-8",
    )
}

/// 1-based line and character column of a byte offset in `src` (a leading
/// byte-order mark is not counted).
fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &src[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let line_text = &before[line_start..];
    let line_text = line_text.strip_prefix('\u{feff}').unwrap_or(line_text);
    (line, line_text.chars().count() + 1)
}

/// What every decoder needs: the source text (for locations), the label and
/// the mesh base directory.
struct Ctx<'s> {
    src: &'s str,
    label: Option<PathBuf>,
    #[cfg_attr(not(feature = "obj"), allow(dead_code))]
    base_dir: &'s Path,
}

impl Ctx<'_> {
    /// A location naming only the file.
    fn file_location(&self) -> Location {
        Location {
            path: self.label.clone(),
            ..Location::default()
        }
    }

    /// The location of a byte offset.
    fn location(&self, offset: usize) -> Location {
        let (line, column) = line_col(self.src, offset);
        self.file_location().at(line, column)
    }

    /// An input error at the start of `span`, naming `field`.
    fn error(&self, span: &Range<usize>, field: &str, message: impl Into<String>) -> Error {
        Error::input(self.location(span.start).field(field), message)
    }

    /// Our one-line version of a TOML syntax error.
    fn syntax_error(&self, e: &toml::de::Error) -> Error {
        let first = e.message().lines().next().unwrap_or("").trim();
        let first = first.strip_suffix(", expected nothing").unwrap_or(first);
        let location = match e.span() {
            Some(span) => self.location(span.start),
            None => self.file_location(),
        };
        Error::input(location, format!("invalid TOML: {first}"))
    }

    /// Adds the file name to an error from [`Scene::validate`].
    fn with_label(&self, e: Error) -> Error {
        match e {
            Error::Input {
                mut location,
                message,
            } => {
                if location.path.is_none() {
                    location.path.clone_from(&self.label);
                }
                Error::Input { location, message }
            }
            other => other,
        }
    }
}

/// `"a string"`, `"an integer"`, … for "expected X, found Y" messages.
fn kind(value: &DeValue<'_>) -> &'static str {
    match value {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a datetime",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// A key as it appears in a field path: bare if it can be, else quoted.
fn path_segment(key: &str) -> Cow<'_, str> {
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        Cow::Borrowed(key)
    } else {
        Cow::Owned(format!("{key:?}"))
    }
}

/// The value of a TOML integer, `None` if it does not fit in an `i64`.
fn parse_int(i: &DeInteger<'_>) -> Option<i64> {
    let digits: String = i.as_str().chars().filter(|&c| c != '_').collect();
    i64::from_str_radix(&digits, i.radix()).ok()
}

/// The value of a TOML float (`inf` and `nan` included).
fn parse_float(f: &DeFloat<'_>) -> Option<f64> {
    let text: String = f.as_str().chars().filter(|&c| c != '_').collect();
    text.parse().ok()
}

/// A TOML table being decoded, with its span and field path.
struct Table<'a, 'i> {
    ctx: &'a Ctx<'a>,
    map: &'a DeTable<'i>,
    span: Range<usize>,
    path: String,
}

impl<'a, 'i> Table<'a, 'i> {
    /// The field path of `key` in this table.
    fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            path_segment(key).into_owned()
        } else {
            format!("{}.{}", self.path, path_segment(key))
        }
    }

    /// The entries in file order.
    fn entries(&self) -> Vec<(&'a Key<'i>, &'a Value<'i>)> {
        let mut entries: Vec<_> = self.map.iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        entries
    }

    /// The error for a key this table does not accept, at the key.
    fn unknown_key(&self, key: &Key<'_>, allowed: &[&str]) -> Error {
        let message = format!(
            "unknown key {:?} (expected one of: {})",
            key.get_ref(),
            allowed.join(", ")
        );
        self.ctx
            .error(&key.span(), &self.key_path(key.get_ref()), message)
    }

    /// Fails on the first key (in file order) not in `allowed`.
    fn allow(&self, allowed: &[&str]) -> Result<()> {
        match self
            .entries()
            .into_iter()
            .find(|(k, _)| !allowed.contains(&k.get_ref().as_ref()))
        {
            Some((key, _)) => Err(self.unknown_key(key, allowed)),
            None => Ok(()),
        }
    }

    /// The value of `key`, if present.
    fn get(&self, key: &str) -> Option<Field<'a, 'i>> {
        self.map.get(key).map(|value| Field {
            ctx: self.ctx,
            value,
            path: self.key_path(key),
        })
    }

    /// The error for a missing required key, at this table's header.
    fn missing(&self, key: &str, message: &str) -> Error {
        self.ctx.error(&self.span, &self.key_path(key), message)
    }

    /// The value of a required key.
    fn require(&self, key: &str) -> Result<Field<'a, 'i>> {
        self.get(key)
            .ok_or_else(|| self.missing(key, "missing required key"))
    }

    /// A scalar-or-triple value, or `default` if absent.
    fn triple_or(&self, key: &str, default: DVec3) -> Result<DVec3> {
        self.get(key).map_or(Ok(default), |f| f.triple())
    }

    /// A count (integer ≥ `min`), or `default` if absent.
    fn count_or(&self, key: &str, min: u32, default: u32) -> Result<u32> {
        self.get(key).map_or(Ok(default), |f| f.count(min))
    }

    /// A required number > 0.
    fn positive(&self, key: &str) -> Result<f64> {
        let field = self.require(key)?;
        let v = field.number()?;
        match positive_check(v) {
            Some(message) => Err(field.err(message)),
            None => Ok(v),
        }
    }
}

/// One value being decoded, with its field path.
struct Field<'a, 'i> {
    ctx: &'a Ctx<'a>,
    value: &'a Value<'i>,
    path: String,
}

impl<'a, 'i> Field<'a, 'i> {
    /// An input error at this value.
    fn err(&self, message: impl Into<String>) -> Error {
        self.ctx.error(&self.value.span(), &self.path, message)
    }

    /// "expected X, found Y" at this value.
    fn wrong_type(&self, expected: &str) -> Error {
        self.err(format!(
            "expected {expected}, found {}",
            kind(self.value.get_ref())
        ))
    }

    /// The value as a table.
    fn table(&self) -> Result<Table<'a, 'i>> {
        match self.value.get_ref() {
            DeValue::Table(map) => Ok(Table {
                ctx: self.ctx,
                map,
                span: self.value.span(),
                path: self.path.clone(),
            }),
            _ => Err(self.wrong_type("a table")),
        }
    }

    /// The value as an array, each element with its indexed path.
    fn elements(&self, expected: &str) -> Result<Vec<Field<'a, 'i>>> {
        match self.value.get_ref() {
            DeValue::Array(items) => Ok(items
                .iter()
                .enumerate()
                .map(|(i, value)| Field {
                    ctx: self.ctx,
                    value,
                    path: format!("{}[{i}]", self.path),
                })
                .collect()),
            _ => Err(self.wrong_type(expected)),
        }
    }

    /// The value as a string.
    fn string(&self) -> Result<&'a str> {
        self.value
            .get_ref()
            .as_str()
            .ok_or_else(|| self.wrong_type("a string"))
    }

    /// The value as a boolean.
    fn boolean(&self) -> Result<bool> {
        self.value
            .get_ref()
            .as_bool()
            .ok_or_else(|| self.wrong_type("a boolean"))
    }

    /// The value as an integer.
    fn integer(&self) -> Result<i64> {
        match self.value.get_ref() {
            DeValue::Integer(i) => {
                parse_int(i).ok_or_else(|| self.err("integer out of range (must fit in 64 bits)"))
            }
            _ => Err(self.wrong_type("an integer")),
        }
    }

    /// An integer in `min..=max`.
    fn int_in(&self, min: i64, max: i64) -> Result<i64> {
        let v = self.integer()?;
        if (min..=max).contains(&v) {
            return Ok(v);
        }
        let message = if max < i64::from(u32::MAX) {
            format!("must be in {min}..={max}, got {v}")
        } else if v < min {
            format!("must be >= {min}, got {v}")
        } else {
            format!("must be at most {max}, got {v}")
        };
        Err(self.err(message))
    }

    /// An integer ≥ `min` that fits in a `u32`.
    fn count(&self, min: u32) -> Result<u32> {
        let v = self.int_in(min.into(), u32::MAX.into())?;
        Ok(u32::try_from(v).unwrap_or(u32::MAX))
    }

    /// Whether the value is an integer or a float.
    fn is_number(&self) -> bool {
        matches!(
            self.value.get_ref(),
            DeValue::Integer(_) | DeValue::Float(_)
        )
    }

    /// The value as a number (integer or float), finite as an `f32`.
    fn number(&self) -> Result<f64> {
        let v = match self.value.get_ref() {
            DeValue::Integer(i) => parse_int(i)
                .ok_or_else(|| self.err("integer out of range (must fit in 64 bits)"))?
                as f64,
            DeValue::Float(f) => parse_float(f)
                .ok_or_else(|| self.err(format!("invalid number {:?}", f.as_str())))?,
            _ => return Err(self.wrong_type("a number")),
        };
        if (v as f32).is_finite() {
            Ok(v)
        } else {
            Err(self.err("not finite as f32"))
        }
    }

    /// A number, or an array of exactly `N` numbers; a number `v` means
    /// `[v; N]`. `check` returns a message for a bad component, reported at
    /// that component.
    fn numbers<const N: usize>(&self, check: fn(f64) -> Option<String>) -> Result<[f64; N]> {
        let checked = |field: &Field<'_, '_>| -> Result<f64> {
            let v = field.number()?;
            check(v).map_or(Ok(v), |message| Err(field.err(message)))
        };
        if self.is_number() {
            return Ok([checked(self)?; N]);
        }
        let expected = format!("a number or an array of {N} numbers");
        let items = self.elements(&expected)?;
        if items.len() != N {
            return Err(self.err(format!("expected {N} numbers, found {}", items.len())));
        }
        let mut out = [0.0; N];
        for (slot, item) in out.iter_mut().zip(&items) {
            *slot = checked(item)?;
        }
        Ok(out)
    }

    /// A scalar-or-triple (RGB colour, position, direction, …).
    fn triple(&self) -> Result<DVec3> {
        self.numbers::<3>(|_| None).map(DVec3::from_array)
    }

    /// One of a fixed set of strings; `what` names the setting in messages.
    fn choice<T: Copy>(&self, options: &[(&str, T)], what: &str) -> Result<T> {
        let s = self.string()?;
        match options.iter().find(|(name, _)| *name == s) {
            Some(&(_, v)) => Ok(v),
            None => {
                let names: Vec<&str> = options.iter().map(|(name, _)| *name).collect();
                Err(self.err(format!(
                    "unknown {what} {s:?} (expected one of: {})",
                    names.join(", ")
                )))
            }
        }
    }
}

/// The message for a value that must be > 0.
fn positive_check(v: f64) -> Option<String> {
    (v <= 0.0).then(|| format!("must be > 0, got {v}"))
}

/// The message for a value that must be ≥ 0.
fn non_negative_check(v: f64) -> Option<String> {
    (v < 0.0).then(|| format!("must be >= 0, got {v}"))
}

/// The message for a value that must not be 0.
fn non_zero_check(v: f64) -> Option<String> {
    (v == 0.0).then(|| "must be non-zero".to_owned())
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
    let image = decode_image(&required_table(&root, "image")?)?;
    let camera = decode_camera(&required_table(&root, "camera")?)?;
    let render = match root.get("render") {
        Some(f) => decode_render(&f.table()?)?,
        None => default_render(),
    };
    let display = match root.get("display") {
        Some(f) => display::decode_display(&f.table()?)?,
        None => crate::display::DisplaySettings::default(),
    };
    let ambient = match root.get("ambient") {
        Some(f) => decode_ambient(&f.table()?)?,
        None => DVec3::ZERO,
    };
    let check = match root.get("check") {
        Some(f) => check::decode_check(&f.table()?)?,
        None => CheckSettings::default(),
    };
    let overlay = match root.get("overlay") {
        Some(f) => overlay::decode_overlay(&f.table()?)?,
        None => crate::overlay::OverlaySettings::default(),
    };
    let mut materials = decode_materials(&root)?;
    let lights = decode_lights(&root)?;
    let objects = decode_objects(&root, &mut materials)?;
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

/// A top-level table that must be present.
fn required_table<'a, 'i>(root: &Table<'a, 'i>, key: &str) -> Result<Table<'a, 'i>> {
    match root.get(key) {
        Some(f) => f.table(),
        None => Err(root.missing(key, &format!("missing required table [{key}]"))),
    }
}

/// `[image]`.
fn decode_image(t: &Table<'_, '_>) -> Result<ImageSettings> {
    t.allow(IMAGE_KEYS)?;
    let size = |key: &str| -> Result<u32> {
        let v = t.require(key)?.int_in(1, MAX_IMAGE_SIZE.into())?;
        Ok(u32::try_from(v).unwrap_or(MAX_IMAGE_SIZE))
    };
    Ok(ImageSettings {
        width: size("width")?,
        height: size("height")?,
        background: t.triple_or("background", DVec3::ZERO)?,
    })
}

/// `[camera]`.
fn decode_camera(t: &Table<'_, '_>) -> Result<Camera> {
    t.allow(CAMERA_KEYS)?;
    let eye = t.require("eye")?.triple()?;
    let target_field = t.require("target")?;
    let target = target_field.triple()?;
    let view = (target - eye).normalize_or_zero();
    if view == DVec3::ZERO {
        let message = if eye == target {
            "must differ from camera.eye"
        } else {
            "too close to camera.eye"
        };
        return Err(target_field.err(message));
    }
    let up = decode_up(t, view)?;
    let fov_field = t.require("fov_y")?;
    let fov_y = fov_field.number()?;
    if !(fov_y > 0.0 && fov_y < 180.0) {
        return Err(fov_field.err(format!("must be in (0, 180) degrees, got {fov_y}")));
    }
    let (near, far) = decode_clip_range(t)?;
    Ok(Camera {
        eye,
        target,
        up,
        fov_y,
        near,
        far,
    })
}

/// `camera.up`: default +Y, not zero nor parallel to the unit `view`.
fn decode_up(t: &Table<'_, '_>, view: DVec3) -> Result<DVec3> {
    let field = t.get("up");
    let up = field.as_ref().map_or(Ok(DVec3::Y), Field::triple)?;
    let unit = up.normalize_or_zero();
    if unit != DVec3::ZERO && unit.cross(view).length_squared() >= 1e-18 {
        return Ok(up);
    }
    Err(match field {
        Some(f) => f.err("must be non-zero and not parallel to the view direction"),
        None => t.missing(
            "up",
            "the default +Y is parallel to the view direction; set camera.up",
        ),
    })
}

/// `camera.near` and `camera.far`.
fn decode_clip_range(t: &Table<'_, '_>) -> Result<(f64, f64)> {
    let near = match t.get("near") {
        Some(f) => {
            let v = f.number()?;
            positive_check(v).map_or(Ok(v), |message| Err(f.err(message)))?
        }
        None => 0.1,
    };
    let far = match t.get("far") {
        Some(f) => {
            let v = f.number()?;
            if v <= near {
                return Err(f.err(format!("must be > near ({near}), got {v}")));
            }
            v
        }
        None if near >= 100.0 => {
            return Err(t.missing(
                "far",
                &format!("the default 100 is not > near ({near}); set camera.far"),
            ));
        }
        None => 100.0,
    };
    Ok((near, far))
}

/// The `[render]` defaults.
fn default_render() -> RenderSettings {
    RenderSettings::default()
}

/// `[render]`.
fn decode_render(t: &Table<'_, '_>) -> Result<RenderSettings> {
    t.allow(RENDER_KEYS)?;
    let mut render = default_render();
    if let Some(f) = t.get("shading") {
        let options = [
            ("flat", Shading::Flat),
            ("gouraud", Shading::Gouraud),
            ("phong", Shading::Phong),
        ];
        render.shading = f.choice(&options, "shading")?;
    }
    if let Some(f) = t.get("interpolation") {
        let options = [
            ("perspective", Interpolation::Perspective),
            ("screen", Interpolation::Screen),
        ];
        render.interpolation = f.choice(&options, "interpolation")?;
    }
    if let Some(f) = t.get("threads") {
        render.threads = usize::try_from(f.count(0)?).unwrap_or(usize::MAX);
    }
    if let Some(f) = t.get("medium_ior") {
        let v = f.number()?;
        render.medium_ior = positive_check(v).map_or(Ok(v), |message| Err(f.err(message)))?;
    }
    Ok(render)
}

/// `[ambient]`.
fn decode_ambient(t: &Table<'_, '_>) -> Result<DVec3> {
    t.allow(&["intensity"])?;
    t.triple_or("intensity", DVec3::ZERO)
}

/// The scene's materials while objects are decoded.
struct Materials {
    /// All materials: those of `[materials]` first, in file order, then
    /// those loaded from MTL files.
    list: Vec<Material>,
    /// How many of `list` come from `[materials]`.
    declared: usize,
    /// Index by name of the `[materials]` entries.
    by_name: HashMap<String, usize>,
    /// Index by name of the materials added for OBJ parts.
    #[cfg_attr(not(feature = "obj"), allow(dead_code))]
    from_obj: HashMap<String, usize>,
}

impl Materials {
    /// The index of the material an object names, at `objects[i].material`.
    fn lookup(&self, field: &Field<'_, '_>) -> Result<usize> {
        let name = field.string()?;
        if let Some(&i) = self.by_name.get(name) {
            return Ok(i);
        }
        let names: Vec<&str> = self.list[..self.declared]
            .iter()
            .map(|m| m.name.as_str())
            .collect();
        Err(field.err(if names.is_empty() {
            format!("unknown material {name:?} (no [materials] are defined)")
        } else {
            format!("unknown material {name:?} (defined: {})", names.join(", "))
        }))
    }

    /// The index of an OBJ part's material (a grey default if it has none),
    /// adding it on first use.
    #[cfg(feature = "obj")]
    fn obj_part_material(&mut self, material: Option<Material>) -> usize {
        let material = material.unwrap_or_else(default_obj_material);
        if let Some(&i) = self.from_obj.get(&material.name) {
            return i;
        }
        let i = self.list.len();
        self.from_obj.insert(material.name.clone(), i);
        self.list.push(material);
        i
    }
}

/// The material of OBJ parts without one: grey, matte.
#[cfg(feature = "obj")]
fn default_obj_material() -> Material {
    Material {
        ka: DVec3::splat(0.1),
        kd: DVec3::splat(0.7),
        ks: DVec3::ZERO,
        ..Material::new("default")
    }
}

/// `[materials.NAME]` tables, in file order.
fn decode_materials(root: &Table<'_, '_>) -> Result<Materials> {
    let mut materials = Materials {
        list: Vec::new(),
        declared: 0,
        by_name: HashMap::new(),
        from_obj: HashMap::new(),
    };
    let Some(field) = root.get("materials") else {
        return Ok(materials);
    };
    let table = field.table()?;
    for (key, value) in table.entries() {
        let field = Field {
            ctx: table.ctx,
            value,
            path: table.key_path(key.get_ref()),
        };
        let material = decode_material(key.get_ref(), &field.table()?)?;
        materials
            .by_name
            .insert(material.name.clone(), materials.list.len());
        materials.list.push(material);
    }
    materials.declared = materials.list.len();
    Ok(materials)
}

/// One `[materials.NAME]` table.
fn decode_material(name: &str, t: &Table<'_, '_>) -> Result<Material> {
    t.allow(&[
        "ka",
        "kd",
        "ks",
        "shininess",
        "diffuse_color",
        "specular_color",
        "kt",
        "ior",
        "thickness",
    ])?;
    let mut m = Material::new(name);
    m.ka = t.triple_or("ka", DVec3::ZERO)?;
    m.kd = t.triple_or("kd", DVec3::ZERO)?;
    m.ks = t.triple_or("ks", DVec3::ZERO)?;
    if let Some(f) = t.get("shininess") {
        let v = f.number()?;
        m.shininess = non_negative_check(v).map_or(Ok(v), |message| Err(f.err(message)))?;
    }
    m.diffuse_color = t.triple_or("diffuse_color", DVec3::ONE)?;
    m.specular_color = t.triple_or("specular_color", DVec3::ONE)?;
    if let Some(f) = t.get("kt") {
        let v = f.number()?;
        if !(0.0..=1.0).contains(&v) {
            return Err(f.err(format!("must be in [0, 1], got {v}")));
        }
        m.kt = v;
    }
    if let Some(f) = t.get("ior") {
        let v = f.number()?;
        m.ior = positive_check(v).map_or(Ok(v), |message| Err(f.err(message)))?;
    }
    if let Some(f) = t.get("thickness") {
        let v = f.number()?;
        m.thickness = Some(non_negative_check(v).map_or(Ok(v), |message| Err(f.err(message)))?);
    }
    Ok(m)
}

/// The `[[NAME]]` array of tables at the top level, each with its
/// `NAME[i]` path; empty if absent.
fn table_array<'a, 'i>(root: &Table<'a, 'i>, key: &str) -> Result<Vec<Table<'a, 'i>>> {
    let Some(field) = root.get(key) else {
        return Ok(Vec::new());
    };
    let expected = format!("an array of tables ([[{key}]])");
    field
        .elements(&expected)?
        .iter()
        .map(|item| item.table())
        .collect()
}

/// `[[lights]]`, in file order.
fn decode_lights(root: &Table<'_, '_>) -> Result<Vec<Light>> {
    table_array(root, "lights")?
        .iter()
        .map(decode_light)
        .collect()
}

/// The kinds of light in the file format.
#[derive(Clone, Copy, PartialEq)]
enum LightType {
    Point,
    Directional,
    Spot,
    Area,
}

/// Keys every light accepts.
/// The keys only some light types take.
const LIGHT_TYPE_KEYS: [&str; 7] = [
    "position",
    "direction",
    "cone",
    "falloff",
    "u",
    "v",
    "samples",
];

const LIGHT_KEYS: [&str; 7] = [
    "type",
    "intensity",
    "attenuation",
    "shadows",
    "shadow_map",
    "pcf",
    "shadow_bias",
];

/// One `[[lights]]` table.
fn decode_light(t: &Table<'_, '_>) -> Result<Light> {
    let light_type = match t.get("type") {
        Some(f) => f.choice(
            &[
                ("point", LightType::Point),
                ("directional", LightType::Directional),
                ("spot", LightType::Spot),
                ("area", LightType::Area),
            ],
            "light type",
        )?,
        None => LightType::Point,
    };
    let (own, type_name): (&[&str], &str) = match light_type {
        LightType::Point => (&["position"], "point"),
        LightType::Directional => (&["direction"], "directional"),
        LightType::Spot => (&["position", "direction", "cone", "falloff"], "spot"),
        LightType::Area => (&["position", "u", "v", "samples"], "area"),
    };
    // A key of another light type gets its own message, not "unknown".
    for other in LIGHT_TYPE_KEYS {
        if own.contains(&other) {
            continue;
        }
        if let Some((key, _)) = t.map.get_key_value(other) {
            let message = format!("{other:?} is not used by {type_name} lights");
            return Err(t.ctx.error(&key.span(), &t.key_path(other), message));
        }
    }
    let allowed: Vec<&str> = LIGHT_KEYS.iter().chain(own).copied().collect();
    t.allow(&allowed)?;
    let kind = match light_type {
        LightType::Point => LightKind::Point {
            position: t.require("position")?.triple()?,
        },
        LightType::Directional => LightKind::Directional {
            direction: decode_direction(t)?,
        },
        LightType::Spot => decode_spot(t)?,
        LightType::Area => decode_area(t)?,
    };
    Ok(Light {
        kind,
        intensity: t.triple_or("intensity", DVec3::ONE)?,
        attenuation: decode_attenuation(t)?,
        shadow: decode_shadow(t)?,
    })
}

/// A spot light: position, direction, cone half-angle, falloff exponent.
fn decode_spot(t: &Table<'_, '_>) -> Result<LightKind> {
    let cone_field = t.require("cone")?;
    let cone = cone_field.number()?;
    if !(cone > 0.0 && cone <= 90.0) {
        return Err(cone_field.err(format!(
            "must be in (0, 90] degrees (the cone's half-angle), got {cone}"
        )));
    }
    let falloff = match t.get("falloff") {
        Some(f) => {
            let v = f.number()?;
            if let Some(message) = non_negative_check(v) {
                return Err(f.err(message));
            }
            v
        }
        None => 1.0,
    };
    Ok(LightKind::Spot {
        position: t.require("position")?.triple()?,
        direction: decode_direction(t)?,
        cone,
        falloff,
    })
}

/// An area light: a rectangle (`u` and `v`) or a segment (`u` only).
fn decode_area(t: &Table<'_, '_>) -> Result<LightKind> {
    let position = t.require("position")?.triple()?;
    let u_field = t.require("u")?;
    let u = u_field.triple()?;
    if u.length_squared() == 0.0 {
        return Err(u_field.err("must be non-zero"));
    }
    let v = match t.get("v") {
        Some(f) => {
            let v = f.triple()?;
            if u.cross(v).length_squared() == 0.0 {
                return Err(f.err("must be non-zero and not parallel to u"));
            }
            Some(v)
        }
        None => None,
    };
    let samples = match t.get("samples") {
        Some(f) => {
            let [a, b] = f.numbers::<2>(positive_check)?;
            let ok = |x: f64| x.fract() == 0.0 && (1.0..=64.0).contains(&x);
            if !ok(a) || !ok(b) {
                return Err(f.err("must be two integers in 1..=64"));
            }
            if v.is_none() && b != 1.0 {
                return Err(f.err("a segment light (no `v`) has one row: samples = [n, 1]"));
            }
            [a as u32, b as u32]
        }
        None if v.is_some() => [4, 4],
        None => [8, 1],
    };
    Ok(LightKind::Area {
        position,
        u,
        v,
        samples,
    })
}

/// The shadow keys of a light.
fn decode_shadow(t: &Table<'_, '_>) -> Result<Shadow> {
    let mut shadow = Shadow::default();
    if let Some(f) = t.get("shadows") {
        shadow.enabled = f.boolean()?;
    }
    if let Some(f) = t.get("shadow_map") {
        shadow.map_size = Some(f.int_in(16, 8192)? as u32);
    }
    if let Some(f) = t.get("pcf") {
        shadow.pcf = f.int_in(0, 16)? as u32;
    }
    if let Some(f) = t.get("shadow_bias") {
        shadow.bias = f.numbers::<2>(non_negative_check)?;
    }
    Ok(shadow)
}

/// A light's `direction`: required, non-zero.
fn decode_direction(t: &Table<'_, '_>) -> Result<DVec3> {
    let field = t.require("direction")?;
    let direction = field.triple()?;
    if direction.normalize_or_zero() == DVec3::ZERO {
        return Err(field.err("must be non-zero"));
    }
    Ok(direction)
}

/// A light's `attenuation`: default [1, 0, 0], all ≥ 0, not all 0.
fn decode_attenuation(t: &Table<'_, '_>) -> Result<[f64; 3]> {
    let Some(field) = t.get("attenuation") else {
        return Ok([1.0, 0.0, 0.0]);
    };
    let a = field.numbers::<3>(non_negative_check)?;
    if a == [0.0; 3] {
        return Err(field.err("must not be all 0"));
    }
    Ok(a)
}

/// `[[objects]]`: at least one. A mesh may become several objects.
fn decode_objects(root: &Table<'_, '_>, materials: &mut Materials) -> Result<Vec<Object>> {
    let tables = table_array(root, "objects")?;
    if tables.is_empty() {
        let message = "the scene needs at least one [[objects]] entry";
        return Err(match root.get("objects") {
            Some(f) => f.err(message),
            None => root.missing("objects", message),
        });
    }
    let mut objects = Vec::new();
    for t in &tables {
        decode_object(t, materials, &mut objects)?;
    }
    Ok(objects)
}

/// An object's placement, shared by all objects made from one entry.
struct Placement {
    translate: DVec3,
    rotate: DVec3,
    scale: DVec3,
    two_sided: bool,
}

impl Placement {
    /// An object with this placement.
    fn object(&self, shape: Shape, material: usize) -> Object {
        Object {
            shape,
            material,
            translate: self.translate,
            rotate: self.rotate,
            scale: self.scale,
            two_sided: self.two_sided,
        }
    }
}

/// One `[[objects]]` table, appended to `objects`.
fn decode_object(
    t: &Table<'_, '_>,
    materials: &mut Materials,
    objects: &mut Vec<Object>,
) -> Result<()> {
    t.allow(OBJECT_KEYS)?;
    let (shape_name, shape_field) = find_shape(t)?;
    let material = t
        .get("material")
        .map(|f| materials.lookup(&f))
        .transpose()?;
    let placement = decode_placement(t)?;
    if shape_name == "mesh" {
        return push_mesh(
            t.ctx,
            &shape_field,
            material,
            &placement,
            materials,
            objects,
        );
    }
    let shape = decode_primitive(shape_name, &shape_field.table()?)?;
    let material = material.ok_or_else(|| t.missing("material", "missing required key"))?;
    objects.push(placement.object(shape, material));
    Ok(())
}

/// The one shape key of an object.
fn find_shape<'a, 'i>(t: &Table<'a, 'i>) -> Result<(&'static str, Field<'a, 'i>)> {
    let mut shapes = t
        .entries()
        .into_iter()
        .filter(|(k, _)| SHAPES.contains(&k.get_ref().as_ref()));
    let Some((first, _)) = shapes.next() else {
        let message = format!("no shape (expected exactly one of: {})", SHAPES.join(", "));
        return Err(t.ctx.error(&t.span, &t.path, message));
    };
    if let Some((second, _)) = shapes.next() {
        let message = format!(
            "more than one shape ({:?} and {:?}); an object has exactly one",
            first.get_ref(),
            second.get_ref()
        );
        return Err(t
            .ctx
            .error(&second.span(), &t.key_path(second.get_ref()), message));
    }
    let name = SHAPES
        .iter()
        .copied()
        .find(|s| *s == first.get_ref().as_ref())
        .unwrap_or("mesh");
    let field = t.require(name)?;
    Ok((name, field))
}

/// `translate`, `rotate`, `scale`, `two_sided`.
fn decode_placement(t: &Table<'_, '_>) -> Result<Placement> {
    Ok(Placement {
        translate: t.triple_or("translate", DVec3::ZERO)?,
        rotate: t.triple_or("rotate", DVec3::ZERO)?,
        scale: match t.get("scale") {
            Some(f) => DVec3::from_array(f.numbers::<3>(non_zero_check)?),
            None => DVec3::ONE,
        },
        two_sided: t.get("two_sided").map_or(Ok(false), |f| f.boolean())?,
    })
}

/// A built-in primitive's parameter table.
fn decode_primitive(name: &str, t: &Table<'_, '_>) -> Result<Shape> {
    match name {
        "sphere" => {
            t.allow(&["radius", "segments", "rings"])?;
            Ok(Shape::Sphere {
                radius: t.positive("radius")?,
                segments: t.count_or("segments", 3, 64)?,
                rings: t.count_or("rings", 2, 32)?,
            })
        }
        "plane" => {
            t.allow(&["size"])?;
            Ok(Shape::Plane {
                size: t.require("size")?.numbers::<2>(positive_check)?,
            })
        }
        "cube" => {
            t.allow(&["size"])?;
            let size = t
                .get("size")
                .map_or(Ok([1.0; 3]), |f| f.numbers::<3>(positive_check))?;
            Ok(Shape::Cube {
                size: DVec3::from_array(size),
            })
        }
        "cylinder" => {
            t.allow(&["radius", "height", "segments"])?;
            Ok(Shape::Cylinder {
                radius: t.positive("radius")?,
                height: t.positive("height")?,
                segments: t.count_or("segments", 3, 64)?,
            })
        }
        _ => {
            t.allow(&["major_radius", "minor_radius", "segments", "rings"])?;
            Ok(Shape::Torus {
                major_radius: t.positive("major_radius")?,
                minor_radius: t.positive("minor_radius")?,
                segments: t.count_or("segments", 3, 64)?,
                rings: t.count_or("rings", 3, 32)?,
            })
        }
    }
}

/// `mesh = "path"`: one object per part of the OBJ file.
#[cfg(feature = "obj")]
fn push_mesh(
    ctx: &Ctx<'_>,
    field: &Field<'_, '_>,
    material: Option<usize>,
    placement: &Placement,
    materials: &mut Materials,
    objects: &mut Vec<Object>,
) -> Result<()> {
    let relative = field.string()?;
    if relative.is_empty() {
        return Err(field.err("must not be empty"));
    }
    let path = ctx.base_dir.join(relative);
    let data = super::obj::load_obj(&path).map_err(|e| obj_error(e, &path, field))?;
    if data.parts.is_empty() {
        return Err(field.err(format!("{} contains no faces", path.display())));
    }
    for part in data.parts {
        let index = material.unwrap_or_else(|| materials.obj_part_material(part.material));
        objects.push(placement.object(Shape::Mesh(std::sync::Arc::new(part.mesh)), index));
    }
    Ok(())
}

/// An OBJ loading error: kept if it names a file, else placed at the
/// scene's `mesh` value with the OBJ path in the message.
#[cfg(feature = "obj")]
fn obj_error(e: Error, path: &Path, field: &Field<'_, '_>) -> Error {
    match e {
        Error::Input { location, message } if location.path.is_none() => {
            let inner = Location {
                path: Some(path.to_path_buf()),
                ..location
            };
            field.err(format!("{inner}: {message}"))
        }
        // A mesh file that cannot be read is a bad scene value: say where
        // in the scene it is named.
        Error::Io { path, source } => {
            field.err(format!("cannot read {}: {source}", path.display()))
        }
        other => other,
    }
}

/// `mesh = "path"` without the `obj` feature: an error.
#[cfg(not(feature = "obj"))]
fn push_mesh(
    _ctx: &Ctx<'_>,
    field: &Field<'_, '_>,
    _material: Option<usize>,
    _placement: &Placement,
    _materials: &mut Materials,
    _objects: &mut Vec<Object>,
) -> Result<()> {
    Err(field.err("OBJ support is not compiled in (enable the `obj` feature)"))
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let dir =
            std::env::temp_dir().join(format!("scanline-parse-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn full_scene() {
        let text = r#"
[image]
width = 800
height = 600
background = [0.1, 0.2, 0.3]
[camera]
eye = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov_y = 45.0
near = 0.5
far = 50.0
[render]
shading = "phong"
interpolation = "screen"
threads = 3
[ambient]
intensity = [0.2, 0.3, 0.4]
[check]
max_delta = 2
fail_over = 10
[[lights]]
position = [2.0, 4.0, 3.0]
intensity = [1.0, 0.5, 0.25]
attenuation = [1.0, 0.5, 0.25]
[[lights]]
type = "directional"
direction = [0, -1, 0]
[materials.red]
ka = 0.2
kd = [0.8, 0.1, 0.1]
ks = 0.5
shininess = 32.0
diffuse_color = [1, 0.5, 1]
specular_color = [0.5, 1, 1]
[materials.blue]
kd = [0, 0, 1]
[[objects]]
sphere = { radius = 1.5, segments = 16, rings = 8 }
material = "blue"
translate = [1, 2, 3]
rotate = [10, 20, 30]
scale = [1, 2, 3]
two_sided = true
[[objects]]
plane = { size = [10.0, 20.0] }
material = "red"
[[objects]]
cube = {}
material = "red"
[[objects]]
cylinder = { radius = 0.5, height = 2, segments = 12 }
material = "red"
[[objects]]
torus = { major_radius = 1.0, minor_radius = 0.25, segments = 10, rings = 5 }
material = "red"
"#;
        let s = parse(text).unwrap();
        assert_eq!(
            s.image,
            ImageSettings {
                width: 800,
                height: 600,
                background: DVec3::new(0.1, 0.2, 0.3)
            }
        );
        assert_eq!(
            s.camera,
            Camera {
                eye: DVec3::new(0.0, 1.0, 5.0),
                target: DVec3::ZERO,
                up: DVec3::Y,
                fov_y: 45.0,
                near: 0.5,
                far: 50.0
            }
        );
        assert_eq!(
            s.render,
            RenderSettings {
                shading: Shading::Phong,
                interpolation: Interpolation::Screen,
                threads: 3,
                medium_ior: 1.0,
            }
        );
        assert_eq!(s.ambient, DVec3::new(0.2, 0.3, 0.4));
        assert_eq!(
            s.check,
            CheckSettings {
                max_delta: Some(2),
                fail_over: Some(10),
                ..CheckSettings::default()
            }
        );
        assert_eq!(
            s.lights,
            vec![
                Light {
                    kind: LightKind::Point {
                        position: DVec3::new(2.0, 4.0, 3.0)
                    },
                    intensity: DVec3::new(1.0, 0.5, 0.25),
                    attenuation: [1.0, 0.5, 0.25],
                    shadow: Default::default(),
                },
                Light {
                    kind: LightKind::Directional {
                        direction: DVec3::new(0.0, -1.0, 0.0)
                    },
                    intensity: DVec3::ONE,
                    attenuation: [1.0, 0.0, 0.0],
                    shadow: Default::default(),
                },
            ]
        );
        // File order, not key order.
        let red = Material {
            ka: DVec3::splat(0.2),
            kd: DVec3::new(0.8, 0.1, 0.1),
            ks: DVec3::splat(0.5),
            shininess: 32.0,
            diffuse_color: DVec3::new(1.0, 0.5, 1.0),
            specular_color: DVec3::new(0.5, 1.0, 1.0),
            ..Material::new("red")
        };
        let blue = Material {
            kd: DVec3::Z,
            ..Material::new("blue")
        };
        assert_eq!(s.materials, vec![red, blue]);
        let first = Object {
            translate: DVec3::new(1.0, 2.0, 3.0),
            rotate: DVec3::new(10.0, 20.0, 30.0),
            scale: DVec3::new(1.0, 2.0, 3.0),
            two_sided: true,
            ..Object::new(
                Shape::Sphere {
                    radius: 1.5,
                    segments: 16,
                    rings: 8,
                },
                1,
            )
        };
        let expected = vec![
            first,
            Object::new(Shape::Plane { size: [10.0, 20.0] }, 0),
            Object::new(Shape::Cube { size: DVec3::ONE }, 0),
            Object::new(
                Shape::Cylinder {
                    radius: 0.5,
                    height: 2.0,
                    segments: 12,
                },
                0,
            ),
            Object::new(
                Shape::Torus {
                    major_radius: 1.0,
                    minor_radius: 0.25,
                    segments: 10,
                    rings: 5,
                },
                0,
            ),
        ];
        assert_eq!(s.objects, expected);
    }

    #[test]
    fn defaults() {
        let s = parse(MIN).unwrap();
        assert_eq!(s.image.background, DVec3::ZERO);
        assert_eq!(
            (s.camera.up, s.camera.near, s.camera.far),
            (DVec3::Y, 0.1, 100.0)
        );
        assert_eq!(s.render, default_render());
        assert_eq!(s.ambient, DVec3::ZERO);
        assert!(s.lights.is_empty());
        let m = &s.materials[0];
        assert_eq!((m.ka, m.ks, m.shininess), (DVec3::ZERO, DVec3::ZERO, 1.0));
        assert_eq!(
            (m.diffuse_color, m.specular_color),
            (DVec3::ONE, DVec3::ONE)
        );
        let o = &s.objects[0];
        assert_eq!(
            o.shape,
            Shape::Sphere {
                radius: 1.0,
                segments: 64,
                rings: 32
            }
        );
        assert_eq!(
            (o.translate, o.rotate, o.scale, o.two_sided),
            (DVec3::ZERO, DVec3::ZERO, DVec3::ONE, false)
        );
        let s = parse(&min_plus("[[lights]]\nposition = 1\n[[objects]]\ncylinder = { radius = 1, height = 1 }\nmaterial = \"m\"\n[[objects]]\ntorus = { major_radius = 1, minor_radius = 0.5 }\nmaterial = \"m\"\n")).unwrap();
        assert_eq!(s.lights[0].intensity, DVec3::ONE);
        assert_eq!(s.lights[0].attenuation, [1.0, 0.0, 0.0]);
        assert_eq!(
            s.objects[1].shape,
            Shape::Cylinder {
                radius: 1.0,
                height: 1.0,
                segments: 64
            }
        );
        assert_eq!(
            s.objects[2].shape,
            Shape::Torus {
                major_radius: 1.0,
                minor_radius: 0.5,
                segments: 64,
                rings: 32
            }
        );
    }

    #[test]
    fn scalar_for_triple() {
        let text = min_with("eye = [0, 0, 5]", "eye = 5")
            .replace("up = [0, 1, 0]", "up = [0, 1, 0]\nfar = 7")
            + "[ambient]\nintensity = 0.25\n[[lights]]\nposition = 2\nintensity = 3\nattenuation = 1\n"
            + "[[objects]]\ncube = { size = 2 }\nmaterial = \"m\"\nscale = -2\n";
        let s = parse(&text).unwrap();
        assert_eq!(s.camera.eye, DVec3::splat(5.0));
        assert_eq!(s.ambient, DVec3::splat(0.25));
        assert_eq!(
            s.lights[0].kind,
            LightKind::Point {
                position: DVec3::splat(2.0)
            }
        );
        assert_eq!(s.lights[0].intensity, DVec3::splat(3.0));
        assert_eq!(s.lights[0].attenuation, [1.0; 3]);
        assert_eq!(s.materials[0].kd, DVec3::ONE);
        assert_eq!(
            s.objects[1].shape,
            Shape::Cube {
                size: DVec3::splat(2.0)
            }
        );
        assert_eq!(s.objects[1].scale, DVec3::splat(-2.0));
        let s = parse(&min_plus(
            "[[objects]]\nplane = { size = 3 }\nmaterial = \"m\"\n",
        ))
        .unwrap();
        assert_eq!(s.objects[1].shape, Shape::Plane { size: [3.0, 3.0] });
    }

    #[test]
    fn toml_number_forms() {
        let text = min_with("width = 4", "width = 0x10")
            .replace(
                "height = 3",
                "height = 0o17\nbackground = [1_0.5e-1, +2, 0b11]",
            )
            .replace("near = 0.1", "near = 1_0e-2\nfar = 1_000");
        let s = parse(&text).unwrap();
        assert_eq!((s.image.width, s.image.height), (16, 15));
        assert_eq!(s.image.background, DVec3::new(1.05, 2.0, 3.0));
        assert_eq!((s.camera.near, s.camera.far), (0.1, 1000.0));
    }

    #[test]
    fn fov_out_of_range() {
        assert_eq!(
            err(&min_with("fov_y = 45", "fov_y = 200.0")),
            "s.toml:9:9: camera.fov_y: must be in (0, 180) degrees, got 200"
        );
        assert_eq!(
            err(&min_with("fov_y = 45", "fov_y = 0")),
            "s.toml:9:9: camera.fov_y: must be in (0, 180) degrees, got 0"
        );
    }

    #[test]
    fn unknown_keys() {
        assert_eq!(
            err(&min_with("height = 3", "height = 3\ncolour = 1")),
            "s.toml:4:1: image.colour: unknown key \"colour\" (expected one of: width, height, background)"
        );
        let e = err(&min_plus("[imgae]\n"));
        assert_eq!(
            e,
            format!(
                "s.toml:{AFTER}:2: imgae: unknown key \"imgae\" (expected one of: image, camera, render, ambient, \
                 lights, materials, objects, check, display, overlay)"
            )
        );
        let e = err(&min_with("radius = 1 }", "radius = 1, radiu = 2 }"));
        assert_eq!(
            e,
            "s.toml:13:24: objects[0].sphere.radiu: unknown key \"radiu\" (expected one of: radius, segments, rings)"
        );
        let e = err(&min_with("kd = 1", "kd = 1\nshinyness = 3"));
        assert!(
            e.starts_with("s.toml:12:1: materials.m.shinyness: unknown key \"shinyness\""),
            "{e}"
        );
        let e = err(&min_plus("[[lights]]\nposition = 1\npower = 2\n"));
        assert!(
            e.starts_with(&format!(
                "s.toml:{}:1: lights[0].power: unknown key",
                AFTER + 2
            )),
            "{e}"
        );
        let e = err(&min_plus("[check]\nmax_delta = 1\nfail = 2\n"));
        assert!(
            e.starts_with(&format!("s.toml:{}:1: check.fail: unknown key", AFTER + 2)),
            "{e}"
        );
        let e = err(&min_with(
            "material = \"m\"",
            "material = \"m\"\ntwosided = true",
        ));
        assert!(
            e.starts_with("s.toml:15:1: objects[0].twosided: unknown key"),
            "{e}"
        );
        // A quoted key is quoted in the path.
        let e = err(&min_with(
            "[materials.m]\nkd = 1",
            "[materials.\"my m\"]\nkd = \"x\"",
        ));
        assert_eq!(e, "s.toml:11:6: materials.\"my m\".kd: expected a number or an array of 3 numbers, found a string");
    }

    #[test]
    fn missing_required() {
        assert_eq!(
            err(&min_with("fov_y = 45\n", "")),
            "s.toml:4:1: camera.fov_y: missing required key"
        );
        assert_eq!(
            err(&min_with("width = 4\n", "")),
            "s.toml:1:1: image.width: missing required key"
        );
        assert_eq!(
            err(&min_with("eye = [0, 0, 5]\n", "")),
            "s.toml:4:1: camera.eye: missing required key"
        );
        assert_eq!(
            err(&min_with("target = 0\n", "")),
            "s.toml:4:1: camera.target: missing required key"
        );
        let no_image = min_with("[image]\nwidth = 4\nheight = 3\n", "");
        assert_eq!(
            err(&no_image),
            "s.toml:1:1: image: missing required table [image]"
        );
        assert_eq!(
            err(&min_with("material = \"m\"\n", "")),
            "s.toml:12:1: objects[0].material: missing required key"
        );
        let e = err(&min_with(
            "sphere = { radius = 1 }",
            "sphere = { segments = 4 }",
        ));
        assert_eq!(
            e,
            "s.toml:13:10: objects[0].sphere.radius: missing required key"
        );
        let e = err(&min_plus("[[lights]]\ntype = \"directional\"\n"));
        assert_eq!(
            e,
            format!("s.toml:{AFTER}:1: lights[0].direction: missing required key")
        );
        let e = err(&min_plus("[[lights]]\n"));
        assert_eq!(
            e,
            format!("s.toml:{AFTER}:1: lights[0].position: missing required key")
        );
    }

    #[test]
    fn objects_required() {
        let none = min_with(
            "[[objects]]\nsphere = { radius = 1 }\nmaterial = \"m\"\n",
            "",
        );
        assert_eq!(
            err(&none),
            "s.toml:1:1: objects: the scene needs at least one [[objects]] entry"
        );
        // A key after a table header belongs to that table.
        assert_eq!(
            err(&min_plus("objects = []\n")),
            "s.toml:15:1: objects[0].objects: unknown key \"objects\" (expected one of: mesh, sphere, plane, \
             cube, cylinder, torus, material, translate, rotate, scale, two_sided)"
        );
        let empty = format!("objects = []\n{none}");
        assert_eq!(
            err(&empty),
            "s.toml:1:11: objects: the scene needs at least one [[objects]] entry"
        );
        let e = err(&format!("objects = 1\n{none}"));
        assert_eq!(
            e,
            "s.toml:1:11: objects: expected an array of tables ([[objects]]), found an integer"
        );
        let e = err(&format!("objects = [1]\n{none}"));
        assert_eq!(
            e,
            "s.toml:1:12: objects[0]: expected a table, found an integer"
        );
    }

    #[test]
    fn value_types_and_ranges() {
        assert_eq!(
            err(&min_with("width = 4", "width = 0")),
            "s.toml:2:9: image.width: must be in 1..=16384, got 0"
        );
        assert_eq!(
            err(&min_with("height = 3", "height = 16385")),
            "s.toml:3:10: image.height: must be in 1..=16384, got 16385"
        );
        assert_eq!(
            err(&min_with("width = 4", "width = \"4\"")),
            "s.toml:2:9: image.width: expected an integer, found a string"
        );
        assert_eq!(
            err(&min_with("width = 4", "width = 4.0")),
            "s.toml:2:9: image.width: expected an integer, found a float"
        );
        assert_eq!(
            err(&min_with("fov_y = 45", "fov_y = \"45\"")),
            "s.toml:9:9: camera.fov_y: expected a number, found a string"
        );
        assert_eq!(
            err(&min_with("eye = [0, 0, 5]", "eye = [0, 5]")),
            "s.toml:5:7: camera.eye: expected 3 numbers, found 2"
        );
        assert_eq!(
            err(&min_with("eye = [0, 0, 5]", "eye = [0, true, 5]")),
            "s.toml:5:11: camera.eye[1]: expected a number, found a boolean"
        );
        assert_eq!(
            err(&min_with("eye = [0, 0, 5]", "eye = { x = 1 }")),
            "s.toml:5:7: camera.eye: expected a number or an array of 3 numbers, found a table"
        );
        assert_eq!(
            err(&min_plus("[render]\nthreads = -1\n")),
            format!(
                "s.toml:{}:11: render.threads: must be >= 0, got -1",
                AFTER + 1
            )
        );
        assert_eq!(
            err(&min_plus("[render]\nthreads = 99999999999999999999\n")),
            format!(
                "s.toml:{}:11: render.threads: integer out of range (must fit in 64 bits)",
                AFTER + 1
            )
        );
        assert_eq!(
            err(&min_plus("[check]\nfail_over = -3\n")),
            format!(
                "s.toml:{}:13: check.fail_over: must be >= 0, got -3",
                AFTER + 1
            )
        );
        let e = err(&min_with(
            "material = \"m\"",
            "material = \"m\"\ntwo_sided = 1",
        ));
        assert_eq!(
            e,
            "s.toml:15:13: objects[0].two_sided: expected a boolean, found an integer"
        );
        assert!(parse(&min_plus("[render]\n")).is_ok());
    }

    #[test]
    fn not_finite_as_f32() {
        assert_eq!(
            err(&min_with("near = 0.1", "near = 1e39")),
            "s.toml:8:8: camera.near: not finite as f32"
        );
        assert_eq!(
            err(&min_with("eye = [0, 0, 5]", "eye = [0, inf, 5]")),
            "s.toml:5:11: camera.eye[1]: not finite as f32"
        );
        assert_eq!(
            err(&min_with("eye = [0, 0, 5]", "eye = [0, 0, -nan]")),
            "s.toml:5:14: camera.eye[2]: not finite as f32"
        );
        assert_eq!(
            err(&min_with("kd = 1", "kd = +inf")),
            "s.toml:11:6: materials.m.kd: not finite as f32"
        );
        // Large but finite as f32 is fine.
        assert!(parse(&min_with("kd = 1", "kd = 3e38")).is_ok());
    }

    #[test]
    fn camera_geometry() {
        assert_eq!(
            err(&min_with("target = 0", "target = [0, 0, 5]")),
            "s.toml:6:10: camera.target: must differ from camera.eye"
        );
        assert_eq!(
            err(&min_with("up = [0, 1, 0]", "up = [0, 0, 2]")),
            "s.toml:7:6: camera.up: must be non-zero and not parallel to the view direction"
        );
        assert_eq!(
            err(&min_with("up = [0, 1, 0]", "up = 0")),
            "s.toml:7:6: camera.up: must be non-zero and not parallel to the view direction"
        );
        let e = err(&min_with(
            "eye = [0, 0, 5]\ntarget = 0\nup = [0, 1, 0]",
            "eye = [0, 5, 0]\ntarget = 0",
        ));
        assert_eq!(e, "s.toml:4:1: camera.up: the default +Y is parallel to the view direction; set camera.up");
        assert_eq!(
            err(&min_with("near = 0.1", "near = 0")),
            "s.toml:8:8: camera.near: must be > 0, got 0"
        );
        assert_eq!(
            err(&min_with("near = 0.1", "near = 2\nfar = 2")),
            "s.toml:9:7: camera.far: must be > near (2), got 2"
        );
        assert!(err(&min_with("near = 0.1", "near = 200"))
            .starts_with("s.toml:4:1: camera.far: the default 100"));
    }

    #[test]
    fn lights() {
        let e = err(&min_plus(
            "[[lights]]\nposition = 1\n[[lights]]\nposition = 1\nattenuation = [0, 0, 0]\n",
        ));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:15: lights[1].attenuation: must not be all 0",
                AFTER + 4
            )
        );
        let e = err(&min_plus(
            "[[lights]]\nposition = 1\nattenuation = [1, -0.5, 0]\n",
        ));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:19: lights[0].attenuation[1]: must be >= 0, got -0.5",
                AFTER + 2
            )
        );
        let e = err(&min_plus("[[lights]]\ntype = \"laser\"\n"));
        assert_eq!(
            e,
            format!("s.toml:{}:8: lights[0].type: unknown light type \"laser\" (expected one of: point, directional, spot, area)", AFTER + 1)
        );
        let e = err(&min_plus(
            "[[lights]]\ntype = \"spot\"\nposition = 1\ndirection = [0, -1, 0]\ncone = 95\n",
        ));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:8: lights[0].cone: must be in (0, 90] degrees (the cone's half-angle), got 95",
                AFTER + 4
            )
        );
        let e = err(&min_plus(
            "[[lights]]\ntype = \"area\"\nposition = 1\nu = [1, 0, 0]\nsamples = [4, 2]\n",
        ));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:11: lights[0].samples: a segment light (no `v`) has one row: samples = [n, 1]",
                AFTER + 4
            )
        );
        let e = err(&min_plus("[[lights]]\nposition = 1\ncone = 30\n"));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:1: lights[0].cone: \"cone\" is not used by point lights",
                AFTER + 2
            )
        );
        let e = err(&min_plus(
            "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n",
        ));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:13: lights[0].direction: must be non-zero",
                AFTER + 2
            )
        );
        let e = err(&min_plus("[[lights]]\nposition = 1\ndirection = 1\n"));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:1: lights[0].direction: \"direction\" is not used by point lights",
                AFTER + 2
            )
        );
        let e = err(&format!("lights = 3\n{MIN}"));
        assert_eq!(
            e,
            "s.toml:1:10: lights: expected an array of tables ([[lights]]), found an integer"
        );
    }

    #[test]
    fn render_choices() {
        let e = err(&min_plus("[render]\nshading = \"smooth\"\n"));
        assert_eq!(
            e,
            format!("s.toml:{}:11: render.shading: unknown shading \"smooth\" (expected one of: flat, gouraud, phong)", AFTER + 1)
        );
        let e = err(&min_plus("[render]\ninterpolation = \"linear\"\n"));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:17: render.interpolation: unknown interpolation \"linear\" (expected one of: perspective, screen)",
                AFTER + 1
            )
        );
        let s = parse(&min_plus(
            "[render]\nshading = \"flat\"\n[check]\nmax_delta = 0\nfail_over = 7\n",
        ))
        .unwrap();
        assert_eq!(s.render.shading, Shading::Flat);
        assert_eq!(
            s.check,
            CheckSettings {
                max_delta: Some(0),
                fail_over: Some(7),
                ..CheckSettings::default()
            }
        );
    }

    #[test]
    fn check_tolerances() {
        assert_eq!(parse(MIN).unwrap().check, CheckSettings::default());
        let s = parse(&min_plus("[check]\nmax_delta = 65535\n")).unwrap();
        assert_eq!(
            s.check,
            CheckSettings {
                max_delta: Some(65535),
                fail_over: None,
                ..CheckSettings::default()
            }
        );
        assert_eq!(
            err(&min_plus("[check]\nmax_delta = 65536\n")),
            format!(
                "s.toml:{}:13: check.max_delta: must be in 0..=65535, got 65536",
                AFTER + 1
            )
        );
        assert_eq!(
            err(&min_plus("[check]\nmax_delta = 1.5\n")),
            format!(
                "s.toml:{}:13: check.max_delta: expected an integer, found a float",
                AFTER + 1
            )
        );
    }

    #[test]
    fn transparency_keys() {
        let s = parse(MIN).unwrap();
        assert_eq!(
            (
                s.materials[0].kt,
                s.materials[0].ior,
                s.materials[0].thickness
            ),
            (0.0, 1.0, None)
        );
        assert_eq!(s.render.medium_ior, 1.0);
        let s = parse(&min_with(
            "kd = 1",
            "kd = 1\nkt = 0.75\nior = 1.5\nthickness = 0.02",
        ))
        .unwrap();
        let m = &s.materials[0];
        assert_eq!((m.kt, m.ior, m.thickness), (0.75, 1.5, Some(0.02)));
        assert!(m.is_transparent());
        let s = parse(&min_plus("[render]\nmedium_ior = 1.33\n")).unwrap();
        assert_eq!(s.render.medium_ior, 1.33);
        for (from, to, at, msg) in [
            (
                "kd = 1",
                "kd = 1\nkt = 1.5",
                "12:6: materials.m.kt",
                "must be in [0, 1], got 1.5",
            ),
            (
                "kd = 1",
                "kd = 1\nkt = -0.1",
                "12:6: materials.m.kt",
                "must be in [0, 1], got -0.1",
            ),
            (
                "kd = 1",
                "kd = 1\nior = 0",
                "12:7: materials.m.ior",
                "must be > 0, got 0",
            ),
            (
                "kd = 1",
                "kd = 1\nthickness = -1",
                "12:13: materials.m.thickness",
                "must be >= 0, got -1",
            ),
            (
                "kd = 1",
                "kd = 1\nkt = \"glass\"",
                "12:6: materials.m.kt",
                "expected a number, found a string",
            ),
        ] {
            assert_eq!(err(&min_with(from, to)), format!("s.toml:{at}: {msg}"));
        }
        assert_eq!(
            err(&min_plus("[render]\nmedium_ior = -1\n")),
            format!(
                "s.toml:{}:14: render.medium_ior: must be > 0, got -1",
                AFTER + 1
            )
        );
        // A scene built in code is held to the same rules.
        let mut s = parse(MIN).unwrap();
        s.materials[0].kt = f64::NAN;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("materials.m.kt"));
        s.materials[0].kt = 0.5;
        s.materials[0].ior = f64::INFINITY;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("materials.m.ior"));
        s.materials[0].ior = 1.5;
        s.materials[0].thickness = Some(-0.5);
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("materials.m.thickness"));
        s.materials[0].thickness = None;
        s.render.medium_ior = 0.0;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("render.medium_ior"));
    }

    #[test]
    fn materials() {
        let e = err(&min_with("kd = 1", "kd = 1\nshininess = -1"));
        assert_eq!(
            e,
            "s.toml:12:13: materials.m.shininess: must be >= 0, got -1"
        );
        let e = err(&min_with("material = \"m\"", "material = \"blu\""));
        assert_eq!(
            e,
            "s.toml:14:12: objects[0].material: unknown material \"blu\" (defined: m)"
        );
        let e = err(&min_with("[materials.m]\nkd = 1\n", "").replace("\"m\"", "\"x\""));
        assert_eq!(e, "s.toml:12:12: objects[0].material: unknown material \"x\" (no [materials] are defined)");
        let e = err(&min_with("[materials.m]\nkd = 1", "[materials]\nm = 1"));
        assert_eq!(
            e,
            "s.toml:11:5: materials.m: expected a table, found an integer"
        );
        // Order of appearance, not key order; objects refer by index.
        let text = min_with(
            "[materials.m]\nkd = 1",
            "[materials.zeta]\nkd = 1\n[materials.alpha]\nkd = 0.5",
        )
        .replace("\"m\"", "\"alpha\"");
        let s = parse(&text).unwrap();
        let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["zeta", "alpha"]);
        assert_eq!(s.objects[0].material, 1);
    }

    #[test]
    fn shapes() {
        let shape = |s: &str| min_with("sphere = { radius = 1 }", s);
        assert_eq!(
            err(&shape("sphere = { radius = 0 }")),
            "s.toml:13:21: objects[0].sphere.radius: must be > 0, got 0"
        );
        assert_eq!(
            err(&shape("sphere = { radius = 1, rings = 1 }")),
            "s.toml:13:32: objects[0].sphere.rings: must be >= 2, got 1"
        );
        assert_eq!(
            err(&shape("sphere = { radius = 1, segments = 2 }")),
            "s.toml:13:35: objects[0].sphere.segments: must be >= 3, got 2"
        );
        assert_eq!(
            err(&shape("plane = { size = [1, 0] }")),
            "s.toml:13:22: objects[0].plane.size[1]: must be > 0, got 0"
        );
        assert_eq!(
            err(&shape("plane = { size = [1, 2, 3] }")),
            "s.toml:13:18: objects[0].plane.size: expected 2 numbers, found 3"
        );
        assert_eq!(
            err(&shape("plane = {}")),
            "s.toml:13:9: objects[0].plane.size: missing required key"
        );
        assert_eq!(
            err(&shape("cube = { size = -1 }")),
            "s.toml:13:17: objects[0].cube.size: must be > 0, got -1"
        );
        assert_eq!(
            err(&shape("cylinder = { radius = 1 }")),
            "s.toml:13:12: objects[0].cylinder.height: missing required key"
        );
        assert_eq!(
            err(&shape("cylinder = { radius = 1, height = -2 }")),
            "s.toml:13:35: objects[0].cylinder.height: must be > 0, got -2"
        );
        assert_eq!(
            err(&shape("torus = { major_radius = 1, minor_radius = 0 }")),
            "s.toml:13:44: objects[0].torus.minor_radius: must be > 0, got 0"
        );
        assert_eq!(
            err(&shape("sphere = 1")),
            "s.toml:13:10: objects[0].sphere: expected a table, found an integer"
        );
        assert_eq!(
            err(&shape("sphere = { radius = 1 }\ncube = {}")),
            "s.toml:14:1: objects[0].cube: more than one shape (\"sphere\" and \"cube\"); an object has exactly one"
        );
        assert_eq!(
            err(&shape("")),
            "s.toml:12:1: objects[0]: no shape (expected exactly one of: mesh, sphere, plane, cube, cylinder, torus)"
        );
        assert_eq!(
            err(&min_with(
                "material = \"m\"",
                "material = \"m\"\nscale = [1, 0, 1]"
            )),
            "s.toml:15:13: objects[0].scale[1]: must be non-zero"
        );
        assert_eq!(
            err(&min_with("material = \"m\"", "material = \"m\"\nscale = 0")),
            "s.toml:15:9: objects[0].scale: must be non-zero"
        );
        let e = err(&min_plus(
            "[[objects]]\ncube = {}\nmaterial = \"m\"\nrotate = [1, 2]\n",
        ));
        assert_eq!(
            e,
            format!(
                "s.toml:{}:10: objects[1].rotate: expected 3 numbers, found 2",
                AFTER + 3
            )
        );
    }

    #[test]
    fn syntax_errors_are_one_line() {
        let e = err(&min_with("width = 4", "width = "));
        assert!(e.starts_with("s.toml:2:9: invalid TOML: "), "{e}");
        assert!(!e.contains('\n'), "{e}");
        let e = err(&min_with("width = 4", "width = 4\nwidth = 5"));
        assert_eq!(e, "s.toml:3:1: invalid TOML: duplicate key");
        let e = err("[image]\nwidth = [1, 2\n");
        assert!(e.starts_with("s.toml:2:14: invalid TOML: "), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }

    #[test]
    fn empty_file() {
        assert_eq!(err(""), "s.toml: the scene file is empty");
        assert_eq!(
            err("  \n# only a comment\n\n"),
            "s.toml: the scene file is empty"
        );
        let e = Scene::from_toml_str("", Path::new(""), None).unwrap_err();
        assert_eq!(e.to_string(), "<input>: the scene file is empty");
    }

    #[test]
    fn line_col_counts_characters() {
        assert_eq!(line_col("aé = x", 6), (1, 6));
        assert_eq!(line_col("a\nbé\nxyz", 7), (3, 2));
        assert_eq!(line_col("ab", 99), (1, 3));
        assert_eq!(line_col("é", 1), (1, 1));
        assert_eq!(line_col("\u{feff}a = 1", 7), (1, 5));
    }

    #[test]
    fn from_file_and_errors() {
        let dir = temp_dir("from-file");
        let file = dir.join("scene.toml");
        std::fs::write(&file, MIN.replace("fov_y = 45", "fov_y = 500")).unwrap();
        let e = Scene::from_file(&file).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{}:9:9: camera.fov_y: must be in (0, 180) degrees, got 500",
                file.display()
            )
        );
        std::fs::write(&file, MIN).unwrap();
        assert_eq!(Scene::from_file(&file).unwrap(), parse(MIN).unwrap());
        let missing = dir.join("nope.toml");
        assert!(
            matches!(Scene::from_file(&missing), Err(Error::Io { path, .. }) if path == missing)
        );
        std::fs::write(&file, b"[image]\nwidth = \xff\n").unwrap();
        let e = Scene::from_file(&file).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("{}:2:9: the scene file is not valid UTF-8", file.display())
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(feature = "obj")]
    #[test]
    fn meshes() {
        let dir = temp_dir("meshes");
        std::fs::create_dir_all(dir.join("models")).unwrap();
        std::fs::write(
            dir.join("models/tri.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        )
        .unwrap();
        std::fs::write(dir.join("models/red.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
        std::fs::write(
            dir.join("models/redtri.obj"),
            "mtllib red.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
        )
        .unwrap();
        let objects = "[[objects]]\nmesh = \"models/tri.obj\"\ntranslate = 1\ntwo_sided = true\n\
                       [[objects]]\nmesh = \"models/tri.obj\"\nmaterial = \"m\"\n\
                       [[objects]]\nmesh = \"models/redtri.obj\"\n[[objects]]\nmesh = \"models/redtri.obj\"\n";
        let text = min_plus(objects);
        let s = Scene::from_toml_str(&text, &dir, Some(Path::new("s.toml"))).unwrap();
        assert_eq!(s.objects.len(), 5);
        // [materials.m], the grey default, then the MTL material once.
        assert_eq!(s.materials.len(), 3, "{:?}", s.materials);
        let grey = &s.materials[1];
        assert_eq!(grey.name, "default");
        assert_eq!(
            (grey.ka, grey.kd, grey.ks),
            (DVec3::splat(0.1), DVec3::splat(0.7), DVec3::ZERO)
        );
        assert!(
            s.materials[2].name.ends_with(":red"),
            "{}",
            s.materials[2].name
        );
        let o = &s.objects[1];
        assert!(matches!(&o.shape, Shape::Mesh(m) if m.triangles.len() == 1));
        assert_eq!(
            (o.material, o.translate, o.two_sided),
            (1, DVec3::ONE, true)
        );
        assert_eq!(s.objects[2].material, 0);
        assert_eq!((s.objects[3].material, s.objects[4].material), (2, 2));
        // A missing mesh file is an error naming it.
        let bad = min_plus("[[objects]]\nmesh = \"models/none.obj\"\n");
        let e = Scene::from_toml_str(&bad, &dir, Some(Path::new("s.toml"))).unwrap_err();
        assert!(e.to_string().contains("none.obj"), "{e}");
        let e = err(&min_plus("[[objects]]\nmesh = \"\"\n"));
        assert_eq!(
            e,
            format!("s.toml:{}:8: objects[1].mesh: must not be empty", AFTER + 1)
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(not(feature = "obj"))]
    #[test]
    fn meshes_need_the_obj_feature() {
        let e = err(&min_plus("[[objects]]\nmesh = \"a.obj\"\n"));
        assert_eq!(
            e,
            format!("s.toml:{}:8: objects[1].mesh: OBJ support is not compiled in (enable the `obj` feature)", AFTER + 1)
        );
    }
}
