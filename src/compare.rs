//! Contact sheets: variants of one scene rendered side by side.
//!
//! ```text
//!  scene file ── parse as a TOML document ──► set KEY = Vᵢ ──► TOML text
//!                                                  │
//!            Scene::from_toml_str (the same checks and errors as a file)
//!                                                  ▼
//!                        render each variant at the scene's full size
//!                                                  ▼
//!          sheet: cells in a grid, each under a label "KEY = Vᵢ"
//! ```
//!
//! Any key of the scene format can be varied ([`Vary`]): a dotted path as
//! the file spells it (`render.shading`, `lights[0].shadow_map`,
//! `materials.red.shininess`, `lights[*].pcf` for every light), or a bare
//! key that names its table unambiguously (`shading`, `fov_y`, `gamma`,
//! `wireframe`; the light keys `shadow_map`, `pcf`, `shadows`, … apply to
//! every light; the primitive keys `segments`, `rings`, `tessellation`,
//! `max_error`, `max_normal_error` to every sphere, cylinder and torus that
//! has them, [`crate::scene::PRIMITIVE_KEYS`]). Values are TOML values; a bare word is a string, so
//! `shading=flat,phong` works unquoted. A varied value is checked by the
//! scene parser like any other: a bad one is an [`crate::Error::Input`]
//! naming the `--vary` and the field.
//!
//! One varied key lays the cells out in a row; two make a grid (the first
//! along the row, the second down the columns).
//!
//! Error next to time: with a reference variant (`--reference KEY=V` on
//! the command line), each cell is measured against it with the `diff`
//! module's metrics ([`error_against`]); its RMSE and largest difference
//! go under its label ([`error_label`]), and the command prints each
//! cell's render time beside them. The sheet itself holds no times, so it
//! stays the same bytes from run to run.
//!
//! What it does not do: render (the caller renders each [`Variant`]) or
//! compare pixels itself (module `diff`).

use std::path::Path;

use image::RgbImage;

use crate::error::{Error, Location, Result};
use crate::font;
use crate::overlay::{text_scale, Canvas};
use crate::scene::Scene;

/// One option to vary: a key of the scene format and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The key as given (`shadow_map`, `render.shading`, `lights[1].pcf`).
    pub key: String,
    /// The values, each TOML (a bare word is taken as a string).
    pub values: Vec<String>,
}

pub(crate) fn flag_error(flag: &str, message: impl Into<String>) -> Error {
    Error::input(Location::default().field(flag.to_string()), message)
}

/// Splits at commas outside brackets, braces and quotes.
fn split_values(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for ch in s.chars() {
        match (quote, ch) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(ch),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(std::mem::take(&mut cur).trim().to_string());
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    out.push(cur.trim().to_string());
    out
}

impl Vary {
    /// Parses `KEY=V1,V2,…` (commas inside `[…]`, `{…}` or quotes do not
    /// split). `flag` names the option in errors (`--vary`).
    pub fn parse(spec: &str, flag: &str) -> Result<Vary> {
        let Some((key, values)) = spec.split_once('=') else {
            return Err(flag_error(
                flag,
                format!("expected KEY=V1,V2,…, got {spec:?}"),
            ));
        };
        let key = key.trim();
        if key.is_empty() {
            return Err(flag_error(flag, format!("no key before '=' in {spec:?}")));
        }
        let values = split_values(values);
        if values.iter().any(String::is_empty) {
            return Err(flag_error(flag, format!("an empty value in {spec:?}")));
        }
        Ok(Vary {
            key: key.to_string(),
            values,
        })
    }

    /// The key as a path of the scene document: `(table path, key)`, where
    /// a bare key is resolved through its table.
    fn path(&self, flag: &str) -> Result<Vec<Step>> {
        let key = self.key.as_str();
        if let Some((_, shapes)) = crate::scene::PRIMITIVE_KEYS.iter().find(|(k, _)| *k == key) {
            return Ok(vec![
                Step::Key("objects".into()),
                Step::Every,
                Step::Primitive(shapes),
                Step::Key(key.into()),
            ]);
        }
        let full = if key.contains('.') || key.contains('[') {
            key.to_string()
        } else {
            let tables: Vec<&str> = crate::scene::TABLE_KEYS
                .iter()
                .filter(|(_, groups)| groups.iter().any(|keys| keys.contains(&key)))
                .map(|(t, _)| *t)
                .collect();
            match tables.as_slice() {
                [t] => format!("{t}.{key}"),
                [] => {
                    return Err(flag_error(
                        flag,
                        format!("{key:?} is not a key of [image], [camera], [render], [display], [[lights]] or [overlay]; give its full path, such as materials.NAME.{key}"),
                    ))
                }
                _ => return Err(flag_error(flag, format!("{key:?} is ambiguous; give its full path"))),
            }
        };
        parse_path(&full)
            .ok_or_else(|| flag_error(flag, format!("cannot read the key path {full:?}")))
    }
}

/// One step of a key path.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
    Every,
    /// The primitive table of an object, whichever of these shapes it
    /// is (an object of another shape is left alone).
    Primitive(&'static [&'static str]),
}

fn parse_path(s: &str) -> Option<Vec<Step>> {
    let mut steps = Vec::new();
    for part in s.split('.') {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return None;
        }
        steps.push(Step::Key(name.to_string()));
        let mut rest = rest;
        while let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']')?;
            let inner = r[..end].trim();
            steps.push(if inner == "*" {
                Step::Every
            } else {
                Step::Index(inner.parse().ok()?)
            });
            rest = &r[end + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
    }
    Some(steps)
}

/// A value as TOML, or a bare word as a string.
fn toml_value(v: &str) -> toml::Value {
    match toml::from_str::<toml::Table>(&format!("v = {v}")) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(v.into())),
        Err(_) => toml::Value::String(v.into()),
    }
}

/// Sets `value` at `path` below `node`. A missing top-level table
/// (`[render]`, `[overlay]`, …) is made, and a missing last key is added;
/// a missing table further down (`materials.NAME` for a material the
/// file does not have, `objects[0].sphere` on a cube) is an error, since
/// making it would vary something that is not in the scene.
fn set(
    node: &mut toml::Value,
    path: &[Step],
    value: &toml::Value,
    shown: &str,
) -> std::result::Result<(), String> {
    set_at(node, path, value, shown, 0)
}

fn set_at(
    node: &mut toml::Value,
    path: &[Step],
    value: &toml::Value,
    shown: &str,
    depth: usize,
) -> std::result::Result<(), String> {
    let Some((first, rest)) = path.split_first() else {
        *node = value.clone();
        return Ok(());
    };
    match first {
        Step::Key(k) => {
            let toml::Value::Table(t) = node else {
                return Err(format!("{shown}: not a table"));
            };
            if !t.contains_key(k) && depth > 0 && !rest.is_empty() {
                return Err(format!("{shown}: the scene has no {k:?}"));
            }
            let child = t
                .entry(k.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set_at(child, rest, value, shown, depth + 1)
        }
        Step::Index(i) => {
            let toml::Value::Array(a) = node else {
                return Err(format!("{shown}: not an array of tables"));
            };
            let n = a.len();
            let child = a
                .get_mut(*i)
                .ok_or_else(|| format!("{shown}: index {i} out of range (there are {n})"))?;
            set_at(child, rest, value, shown, depth + 1)
        }
        Step::Every => {
            let toml::Value::Array(a) = node else {
                return Err(format!("{shown}: not an array of tables"));
            };
            if a.is_empty() {
                return Err(format!("{shown}: the scene has none"));
            }
            if let Some(Step::Primitive(shapes)) = rest.first() {
                let has = |child: &toml::Value| {
                    shapes
                        .iter()
                        .any(|s| child.get(s).is_some_and(toml::Value::is_table))
                };
                if !a.iter().any(has) {
                    return Err(format!("{shown}: the scene has no {}", shapes.join(", ")));
                }
            }
            a.iter_mut()
                .try_for_each(|child| set_at(child, rest, value, shown, depth + 1))
        }
        Step::Primitive(shapes) => {
            let toml::Value::Table(t) = node else {
                return Err(format!("{shown}: not a table"));
            };
            let found = shapes
                .iter()
                .find(|s| t.get(**s).is_some_and(toml::Value::is_table));
            match found.and_then(|s| t.get_mut(*s)) {
                Some(child) => set_at(child, rest, value, shown, depth + 1),
                None => Ok(()),
            }
        }
    }
}

/// Whether two key paths set a common value: equal steps, `[*]` matching
/// any index, or one path a prefix of the other (a table and a key in it).
fn overlap(a: &[Step], b: &[Step]) -> bool {
    a.iter().zip(b).all(|(x, y)| match (x, y) {
        (Step::Every, Step::Every | Step::Index(_)) | (Step::Index(_), Step::Every) => true,
        _ => x == y,
    })
}

/// A key path as the file spells it (`lights[0].pcf`, `camera.fov_y`).
fn shown_path(path: &[Step]) -> String {
    let mut out = String::new();
    for s in path {
        match s {
            Step::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
            Step::Every => out.push_str("[*]"),
            // A primitive's key applies to every primitive that has it: it
            // is shown bare, as it is given (`segments`).
            Step::Primitive(_) => out.clear(),
        }
    }
    out
}

/// One cell of a sheet: its label and its scene.
#[derive(Debug, Clone)]
pub struct Variant {
    /// `KEY = V` (and `, KEY2 = W` on a grid).
    pub label: String,
    /// The scene with the values set.
    pub scene: Scene,
}

/// The scene file text `text` as a TOML document (errors located in
/// `label`, the file it was read from).
pub(crate) fn document(text: &str, label: Option<&Path>) -> Result<toml::Table> {
    toml::from_str(text).map_err(|e| {
        let loc = label.map_or_else(Location::default, Location::file);
        Error::input(loc, e.message().to_string())
    })
}

/// The scene of `doc` with each `(key, value)` of `set_values` set,
/// written back to TOML and read by the scene parser (its relative paths
/// against `base_dir`): the same checks and errors as a file, reported as
/// `FLAG KEY=V …: FIELD: message`.
pub(crate) fn scene_with(
    doc: &toml::Table,
    set_values: &[(&Vary, &String)],
    base_dir: &Path,
    label: Option<&Path>,
    flag: &str,
) -> Result<Scene> {
    let mut node = toml::Value::Table(doc.clone());
    for (v, value) in set_values {
        let shown = format!("{flag} {}={value}", v.key);
        let path = v.path(flag)?;
        set(&mut node, &path, &toml_value(value), &v.key).map_err(|m| flag_error(&shown, m))?;
    }
    let text = toml::to_string(&node)
        .map_err(|e| Error::Internal(format!("cannot write the varied scene: {e}")))?;
    Scene::from_toml_str(&text, base_dir, label).map_err(|e| {
        let shown: Vec<String> = set_values
            .iter()
            .map(|(v, value)| format!("{}={value}", v.key))
            .collect();
        match e {
            Error::Input { location, message } => flag_error(
                &format!("{flag} {}", shown.join(" ")),
                match location.field {
                    Some(f) => format!("{f}: {message}"),
                    None => message,
                },
            ),
            other => other,
        }
    })
}

/// The variants of the scene file text `text` (read from `label`, its
/// relative paths against `base_dir`) for one or two varied keys: rows of
/// cells, one row for one key. `flag` names the option in errors.
pub fn variants(
    text: &str,
    base_dir: &Path,
    label: Option<&Path>,
    vary: &[Vary],
    flag: &str,
) -> Result<Vec<Vec<Variant>>> {
    let doc = document(text, label)?;
    let (across, down) = match vary {
        [a] => (a, None),
        [a, b] => (a, Some(b)),
        [] => return Err(flag_error(flag, "nothing to vary")),
        _ => {
            return Err(flag_error(
                flag,
                "at most two options can be varied (a row and a column)",
            ))
        }
    };
    if let Some(d) = down {
        let (a, b) = (across.path(flag)?, d.path(flag)?);
        if overlap(&a, &b) {
            return Err(flag_error(
                flag,
                format!(
                    "{} and {} set the same key ({}): vary each key once",
                    across.key,
                    d.key,
                    shown_path(&a)
                ),
            ));
        }
    }
    let down_values: Vec<Option<&String>> = match down {
        Some(d) => d.values.iter().map(Some).collect(),
        None => vec![None],
    };
    let mut rows = Vec::new();
    for dv in &down_values {
        let mut row = Vec::new();
        for av in &across.values {
            let mut set_values = vec![(across, av)];
            if let (Some(d), Some(v)) = (down, dv) {
                set_values.push((d, *v));
            }
            let scene = scene_with(&doc, &set_values, base_dir, label, flag)?;
            let label = set_values
                .iter()
                .map(|(v, value)| format!("{} = {}", v.key, value.trim_matches('"')))
                .collect::<Vec<_>>()
                .join(", ");
            row.push(Variant { label, scene });
        }
        rows.push(row);
    }
    Ok(rows)
}

/// A cell's error against a reference image: the `diff` module's metrics
/// (pixelmatch-compatible count, largest difference, MAE, RMSE, PSNR, in
/// 8-bit levels) with its default tolerance and nothing ignored.
///
/// ```
/// let a = image::RgbImage::from_pixel(4, 4, image::Rgb([10, 20, 30]));
/// let mut b = a.clone();
/// b.put_pixel(1, 1, image::Rgb([10, 20, 40]));
/// let m = scanline::compare::error_against(&a, &b).unwrap();
/// assert_eq!((m.changed_pixels, m.max_channel_delta()), (1, 10));
/// assert_eq!(scanline::compare::error_against(&a, &a).unwrap().rmse, 0.0);
/// ```
///
/// Errors: images of different sizes ([`Error::Input`]).
pub fn error_against(reference: &RgbImage, cell: &RgbImage) -> Result<crate::diff::Metrics> {
    let image = |i: &RgbImage| crate::diff::Image::from_rgb8(i.width(), i.height(), i.as_raw());
    crate::diff::metrics(
        &image(reference)?,
        &image(cell)?,
        &crate::diff::Tolerance::DEFAULT,
        &crate::diff::Ignore::NONE,
    )
}

/// The line a cell's label gets for its error against the reference:
/// RMSE and the largest difference, in 8-bit levels.
#[must_use]
pub fn error_label(m: &crate::diff::Metrics) -> String {
    if m.identical() {
        "= reference".to_string()
    } else {
        format!("RMSE {:.2}, max {}", m.rmse, m.max_channel_delta())
    }
}

/// The sheet's background.
pub const SHEET_BACKGROUND: [u8; 3] = [34, 36, 40];
/// The labels' colour.
pub const SHEET_TEXT: [u8; 3] = [236, 236, 236];
/// The largest sheet side, pixels.
pub const MAX_SHEET: u32 = 32768;

/// Lays labelled images out in a grid: `rows` of `(label, image)`, each
/// image at its own size under its label, columns as wide as their widest
/// image or label (up to 64 characters; longer labels are cut short);
/// `title` (if any) across the top.
pub fn contact_sheet(rows: &[Vec<(String, RgbImage)>], title: Option<&str>) -> Result<RgbImage> {
    let ncols = rows.iter().map(Vec::len).max().unwrap_or(0);
    if ncols == 0 {
        return Err(Error::Internal(
            "a contact sheet needs at least one cell".into(),
        ));
    }
    let widest = rows
        .iter()
        .flatten()
        .map(|(_, i)| i.width())
        .max()
        .unwrap_or(1);
    let scale = text_scale(widest);
    let margin = 8 * scale;
    let label_h = font::text_height("x", scale) + 2 * scale;
    // As wide as the widest image, or its label if the images are small
    // (the images stay at their full size either way).
    let col_w: Vec<u32> = (0..ncols)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|(l, i)| {
                    i.width()
                        .max(font::text_width(l, scale).min(64 * font::CELL_WIDTH * scale))
                })
                .max()
                .unwrap_or(0)
        })
        .collect();
    let row_h: Vec<u32> = rows
        .iter()
        .map(|r| r.iter().map(|(_, i)| i.height()).max().unwrap_or(0))
        .collect();
    let title_h = title.map_or(0, |_| label_h + margin / 2);
    let width =
        col_w.iter().map(|w| u64::from(*w)).sum::<u64>() + u64::from(margin) * (ncols as u64 + 1);
    let height = row_h.iter().map(|h| u64::from(*h + label_h)).sum::<u64>()
        + u64::from(margin) * (rows.len() as u64 + 1)
        + u64::from(title_h);
    if width > u64::from(MAX_SHEET) || height > u64::from(MAX_SHEET) {
        return Err(Error::input(
            Location::default().field("sheet"),
            format!("the sheet would be {width}x{height} pixels, more than {MAX_SHEET} on a side"),
        ));
    }
    let mut c = Canvas::new(width as u32, height as u32, SHEET_BACKGROUND)?;
    if let Some(t) = title {
        c.text(margin as i32, margin as i32, scale, t, SHEET_TEXT);
    }
    let mut y = margin + title_h;
    for (r, row) in rows.iter().enumerate() {
        let mut x = margin;
        for (k, (label, img)) in row.iter().enumerate() {
            let fit = (col_w[k] / (font::CELL_WIDTH * scale)).max(1) as usize;
            let text = if label.chars().count() > fit {
                let mut t: String = label.chars().take(fit.saturating_sub(2)).collect();
                t.push_str("..");
                t
            } else {
                label.clone()
            };
            c.text(x as i32, y as i32, scale, &text, SHEET_TEXT);
            c.blit_rgb(img, x as i32, (y + label_h) as i32, 1)?;
            x += col_w[k] + margin;
        }
        y += row_h[r] + label_h + margin;
    }
    Ok(c.into_rgb())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_split_at_top_level_commas() {
        let v = Vary::parse("background=[0, 0, 0],[1,1,1], 0.5", "--vary").unwrap();
        assert_eq!(v.key, "background");
        assert_eq!(v.values, vec!["[0, 0, 0]", "[1,1,1]", "0.5"]);
        let v = Vary::parse("shading=flat,\"phong\"", "--vary").unwrap();
        assert_eq!(v.values, vec!["flat", "\"phong\""]);
        assert!(Vary::parse("shading", "--vary").is_err());
        assert!(Vary::parse("shading=flat,,phong", "--vary").is_err());
    }

    #[test]
    fn paths_and_bare_keys() {
        let p = |k: &str| {
            Vary {
                key: k.into(),
                values: vec![],
            }
            .path("--vary")
        };
        assert_eq!(
            p("shadow_map").unwrap(),
            vec![
                Step::Key("lights".into()),
                Step::Every,
                Step::Key("shadow_map".into())
            ]
        );
        assert_eq!(
            p("shading").unwrap(),
            vec![Step::Key("render".into()), Step::Key("shading".into())]
        );
        assert_eq!(
            p("lights[1].pcf").unwrap(),
            vec![
                Step::Key("lights".into()),
                Step::Index(1),
                Step::Key("pcf".into())
            ]
        );
        assert!(p("shininess")
            .unwrap_err()
            .to_string()
            .contains("materials.NAME.shininess"));
        assert!(p("lights[x].pcf").is_err());
    }

    #[test]
    fn a_key_varied_twice_is_rejected_however_it_is_spelled() {
        // Before this check, the second value silently won in every cell
        // while the label showed the first.
        let text = crate::scene::DEFAULT_SCENE_TOML;
        let dir = Path::new("examples/scenes");
        let bad = |a: &str, b: &str| {
            let v = [
                Vary::parse(a, "--vary").unwrap(),
                Vary::parse(b, "--vary").unwrap(),
            ];
            let e = variants(text, dir, None, &v, "--vary").unwrap_err();
            assert!(e.is_input());
            e.to_string()
        };
        let m = bad("fov_y=30,40", "camera.fov_y=50,60");
        assert!(
            m.contains("fov_y and camera.fov_y") && m.contains("(camera.fov_y)"),
            "{m}"
        );
        assert!(!m.contains('\n'));
        let m = bad("shading=flat,phong", "render.shading=gouraud");
        assert!(m.contains("render.shading"), "{m}");
        let m = bad("lights[*].pcf=0,1", "lights[0].pcf=2");
        assert!(m.contains("lights[*].pcf"), "{m}");
        assert!(bad("pcf=0,1", "pcf=2").contains("lights[*].pcf"));
        // Different keys (and different lights) still make a grid.
        let ok = [
            Vary::parse("lights[0].pcf=0,1", "--vary").unwrap(),
            Vary::parse("lights[1].pcf=2", "--vary").unwrap(),
        ];
        // (The default scene has two lights.)
        assert!(variants(text, dir, None, &ok, "--vary").is_ok());
    }

    #[test]
    fn values_are_toml_or_words() {
        assert_eq!(toml_value("256"), toml::Value::Integer(256));
        assert_eq!(toml_value("phong"), toml::Value::String("phong".into()));
        assert_eq!(toml_value("\"srgb\""), toml::Value::String("srgb".into()));
        assert_eq!(toml_value("true"), toml::Value::Boolean(true));
        assert!(matches!(toml_value("[1, 0, 0]"), toml::Value::Array(_)));
    }

    #[test]
    fn variants_set_values_and_check_them() {
        let text = crate::scene::DEFAULT_SCENE_TOML;
        let dir = Path::new("examples/scenes");
        let v = [Vary::parse("shading=flat,phong", "--vary").unwrap()];
        let rows = variants(text, dir, None, &v, "--vary").unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0][0].scene.render.shading, crate::Shading::Flat);
        assert_eq!(rows[0][1].scene.render.shading, crate::Shading::Phong);
        assert_eq!(rows[0][1].label, "shading = phong");
        let two = [
            Vary::parse("fov_y=30,40", "--vary").unwrap(),
            Vary::parse("lights[*].intensity=0.5,1", "--vary").unwrap(),
        ];
        let rows = variants(text, dir, None, &two, "--vary").unwrap();
        assert_eq!((rows.len(), rows[0].len()), (2, 2));
        assert_eq!(rows[1][0].scene.camera.fov_y, 30.0);
        assert!(rows[1][0]
            .scene
            .lights
            .iter()
            .all(|l| l.intensity == glam::DVec3::ONE));
        assert_eq!(rows[1][0].label, "fov_y = 30, lights[*].intensity = 1");
        let bad = [Vary::parse("shadow_map=3", "--vary").unwrap()];
        let e = variants(text, dir, None, &bad, "--vary")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--vary shadow_map=3: lights[0].shadow_map: must be in 16..="),
            "{e}"
        );
        let ks = [Vary::parse("materials.red.ks=0,0.9", "--vary").unwrap()];
        let rows = variants(text, dir, None, &ks, "--vary").unwrap();
        let red = |r: &Variant| {
            r.scene
                .materials
                .iter()
                .find(|m| m.name == "red")
                .unwrap()
                .ks
        };
        assert_eq!(red(&rows[0][0]), glam::DVec3::ZERO);
        assert_eq!(red(&rows[0][1]), glam::DVec3::splat(0.9));
        // A table the scene does not have is not made up.
        let bad = [Vary::parse("materials.nosuch.ks=0,1", "--vary").unwrap()];
        let e = variants(text, dir, None, &bad, "--vary")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "--vary materials.nosuch.ks=0: materials.nosuch.ks: the scene has no \"nosuch\""
        );
        let bad = [Vary::parse("shading=glossy", "--vary").unwrap()];
        let e = variants(text, dir, None, &bad, "--vary")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--vary shading=glossy: render.shading: unknown shading \"glossy\""),
            "{e}"
        );
    }

    #[test]
    fn primitive_keys_apply_to_every_primitive_that_has_them() {
        let text = crate::scene::DEFAULT_SCENE_TOML;
        let dir = Path::new("examples/scenes");
        let v = [
            Vary::parse("tessellation=uniform,adaptive", "--vary").unwrap(),
            Vary::parse("segments=12", "--vary").unwrap(),
        ];
        let rows = variants(text, dir, None, &v, "--vary").unwrap();
        let spheres = |r: &Variant| -> Vec<crate::Shape> {
            r.scene
                .objects
                .iter()
                .filter(|o| o.shape.key() == "sphere")
                .map(|o| o.shape.clone())
                .collect()
        };
        let uniform = spheres(&rows[0][0]);
        assert!(!uniform.is_empty());
        assert!(uniform
            .iter()
            .all(|s| matches!(s, crate::Shape::Sphere { segments: 12, .. })));
        // The default scene gives its sphere 32 rings: the starting grid.
        let adaptive = spheres(&rows[0][1]);
        assert!(adaptive
            .iter()
            .all(|s| matches!(s, crate::Shape::Adaptive(a)
            if matches!(*a.surface, crate::Shape::Sphere { segments: 12, rings: 32, .. }))));
        assert_eq!(rows[0][1].label, "tessellation = adaptive, segments = 12");
        // The planes and cubes are left alone.
        assert_eq!(
            rows[0][1].scene.objects.len(),
            crate::Scene::default_scene().objects.len()
        );
        let bad = [Vary::parse("max_error=0", "--vary").unwrap()];
        let e = variants(text, dir, None, &bad, "--vary")
            .unwrap_err()
            .to_string();
        assert!(e.contains("max_error: must be > 0, got 0"), "{e}");
        let no =
            "[image]\nwidth = 4\nheight = 4\n[camera]\neye = [0, 0, 5]\ntarget = 0\nfov_y = 40\n\
                  [materials.m]\nkd = 1\n[[objects]]\ncube = {}\nmaterial = \"m\"\n";
        let v = [Vary::parse("rings=4,8", "--vary").unwrap()];
        let e = variants(no, dir, None, &v, "--vary")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "--vary rings=4: rings: the scene has no sphere, torus");
    }

    #[test]
    fn sheet_layout() {
        let a = RgbImage::from_pixel(20, 10, image::Rgb([255, 0, 0]));
        let b = RgbImage::from_pixel(30, 12, image::Rgb([0, 255, 0]));
        let rows = vec![
            vec![("a".to_string(), a.clone()), ("b".to_string(), b)],
            vec![("c".to_string(), a)],
        ];
        let sheet = contact_sheet(&rows, Some("t")).unwrap();
        // Columns 20 and 30 wide, three margins of 8.
        assert_eq!(sheet.width(), 20 + 30 + 3 * 8);
        // A label wider than its image widens the column.
        let img = RgbImage::new(10, 10);
        let wide = contact_sheet(&[vec![("a long label".to_string(), img)]], None).unwrap();
        assert_eq!(wide.width(), font::text_width("a long label", 1) + 2 * 8);
        // The first cell's top-left pixel is red, right below its label.
        let label_h = font::text_height("x", 1) + 2;
        let title_h = label_h + 4;
        assert_eq!(sheet.get_pixel(8, 8 + title_h + label_h).0, [255, 0, 0]);
    }
}
