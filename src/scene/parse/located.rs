//! The located-TOML reader: TOML values with their FILE:LINE:COLUMN and
//! field path, for the table decoders.
//!
//! [`Ctx`] turns byte offsets into 1-based lines and character columns and
//! makes the one-line errors (`FILE:LINE:COLUMN: FIELD: message`), TOML
//! syntax errors included. [`Table`] and [`Field`] wrap the spanned document
//! `toml` gives: key checking (an unknown key is an error at the key),
//! required keys (an error at the table's header), and typed reads of
//! strings, booleans, integers in a range, numbers finite as `f32`, a
//! number-or-array of N numbers (each component checked and located) and
//! one-of-a-set words, colours (RGB or a spectrum, decoded by module
//! `spectral`), each failing with "expected X, found Y" or the
//! check's message at the offending value.
//!
//! What it does not do: know any table of the scene format (the sibling
//! modules do), or any rule beyond types and the checks it is handed.

use std::borrow::Cow;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::DVec3;
use toml::de::{DeFloat, DeInteger, DeTable, DeValue};
use toml::Spanned;

use crate::error::{Error, Location, Result};
use crate::scene::rules;
use crate::scene::spectrum::Role;

/// A spanned TOML value.
pub(super) type Value<'i> = Spanned<DeValue<'i>>;
/// A spanned TOML key.
pub(super) type Key<'i> = Spanned<Cow<'i, str>>;

/// The error for a file that is not UTF-8, at the first bad byte.
pub(super) fn not_utf8(bytes: &[u8], valid_up_to: usize, path: &Path) -> Error {
    let prefix = String::from_utf8_lossy(&bytes[..valid_up_to]);
    let (line, column) = line_col(&prefix, prefix.len());
    Error::input(
        Location::file(path).at(line, column),
        "the scene file is not valid UTF-8",
    )
}

/// 1-based line and character column of a byte offset in `src` (a leading
/// byte-order mark is not counted).
pub(super) fn line_col(src: &str, offset: usize) -> (usize, usize) {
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
pub(super) struct Ctx<'s> {
    src: &'s str,
    label: Option<PathBuf>,
    /// The directory relative `mesh` paths are resolved against.
    pub(super) base_dir: &'s Path,
    /// What was repaired while reading (an OBJ's bad normals), one line
    /// each.
    warnings: std::cell::RefCell<Vec<String>>,
}

impl<'s> Ctx<'s> {
    /// The context of `src`, named `label` in errors, its meshes under
    /// `base_dir`.
    pub(super) fn new(src: &'s str, label: Option<&Path>, base_dir: &'s Path) -> Self {
        Ctx {
            src,
            label: label.map(Path::to_path_buf),
            base_dir,
            warnings: std::cell::RefCell::default(),
        }
    }

    /// Records warnings (one line each).
    #[cfg_attr(not(feature = "obj"), allow(dead_code))]
    pub(super) fn warn(&self, lines: impl IntoIterator<Item = String>) {
        self.warnings.borrow_mut().extend(lines);
    }

    /// The warnings recorded so far.
    pub(super) fn take_warnings(&self) -> Vec<String> {
        self.warnings.take()
    }

    /// A location naming only the file.
    pub(super) fn file_location(&self) -> Location {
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
    pub(super) fn error(
        &self,
        span: &Range<usize>,
        field: &str,
        message: impl Into<String>,
    ) -> Error {
        Error::input(self.location(span.start).field(field), message)
    }

    /// Our one-line version of a TOML syntax error.
    pub(super) fn syntax_error(&self, e: &toml::de::Error) -> Error {
        let first = e.message().lines().next().unwrap_or("").trim();
        let first = first.strip_suffix(", expected nothing").unwrap_or(first);
        let location = match e.span() {
            Some(span) => self.location(span.start),
            None => self.file_location(),
        };
        Error::input(location, format!("invalid TOML: {first}"))
    }

    /// Adds the file name to an error from [`Scene::validate`].
    pub(super) fn with_label(&self, e: Error) -> Error {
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
pub(super) struct Table<'a, 'i> {
    /// The document's context.
    pub(super) ctx: &'a Ctx<'a>,
    /// The entries.
    pub(super) map: &'a DeTable<'i>,
    /// The table's span (its header, for errors about the whole table).
    pub(super) span: Range<usize>,
    /// Its field path (empty for the document itself).
    pub(super) path: String,
}

impl<'a, 'i> Table<'a, 'i> {
    /// The field path of `key` in this table.
    pub(super) fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            path_segment(key).into_owned()
        } else {
            format!("{}.{}", self.path, path_segment(key))
        }
    }

    /// The entries in file order.
    pub(super) fn entries(&self) -> Vec<(&'a Key<'i>, &'a Value<'i>)> {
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
    pub(super) fn allow(&self, allowed: &[&str]) -> Result<()> {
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
    pub(super) fn get(&self, key: &str) -> Option<Field<'a, 'i>> {
        self.map.get(key).map(|value| Field {
            ctx: self.ctx,
            value,
            path: self.key_path(key),
        })
    }

    /// The error for a missing required key, at this table's header.
    pub(super) fn missing(&self, key: &str, message: &str) -> Error {
        self.ctx.error(&self.span, &self.key_path(key), message)
    }

    /// The value of a required key.
    pub(super) fn require(&self, key: &str) -> Result<Field<'a, 'i>> {
        self.get(key)
            .ok_or_else(|| self.missing(key, "missing required key"))
    }

    /// A scalar-or-triple value, or `default` if absent.
    pub(super) fn triple_or(&self, key: &str, default: DVec3) -> Result<DVec3> {
        self.get(key).map_or(Ok(default), |f| f.triple())
    }

    /// A colour, or `default` if absent: a number or three (RGB), or a
    /// spectrum (`{ wavelength = nm }`, `{ lines = … }`, `{ spectrum = … }`,
    /// module `spectral`) converted to linear RGB as `role` says. Every
    /// colour key of the format is read here.
    pub(super) fn color_or(&self, key: &str, role: Role, default: DVec3) -> Result<DVec3> {
        self.get(key)
            .map_or(Ok(default), |f| super::spectral::color(&f, role))
    }

    /// A count (integer ≥ `min`), or `default` if absent.
    pub(super) fn count_or(&self, key: &str, min: u32, default: u32) -> Result<u32> {
        self.get(key).map_or(Ok(default), |f| f.count(min))
    }

    /// A required number > 0.
    pub(super) fn positive(&self, key: &str) -> Result<f64> {
        self.require(key)?.number_where(rules::positive)
    }
}

/// One value being decoded, with its field path.
pub(super) struct Field<'a, 'i> {
    /// The document's context.
    pub(super) ctx: &'a Ctx<'a>,
    /// The value.
    pub(super) value: &'a Value<'i>,
    /// Its field path.
    pub(super) path: String,
}

impl<'a, 'i> Field<'a, 'i> {
    /// An input error at this value.
    pub(super) fn err(&self, message: impl Into<String>) -> Error {
        self.ctx.error(&self.value.span(), &self.path, message)
    }

    /// "expected X, found Y" at this value.
    pub(super) fn wrong_type(&self, expected: &str) -> Error {
        self.err(format!(
            "expected {expected}, found {}",
            kind(self.value.get_ref())
        ))
    }

    /// The value as a table.
    pub(super) fn table(&self) -> Result<Table<'a, 'i>> {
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
    pub(super) fn elements(&self, expected: &str) -> Result<Vec<Field<'a, 'i>>> {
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
    pub(super) fn string(&self) -> Result<&'a str> {
        self.value
            .get_ref()
            .as_str()
            .ok_or_else(|| self.wrong_type("a string"))
    }

    /// The value as a boolean.
    pub(super) fn boolean(&self) -> Result<bool> {
        self.value
            .get_ref()
            .as_bool()
            .ok_or_else(|| self.wrong_type("a boolean"))
    }

    /// The value as an integer.
    pub(super) fn integer(&self) -> Result<i64> {
        match self.value.get_ref() {
            DeValue::Integer(i) => {
                parse_int(i).ok_or_else(|| self.err("integer out of range (must fit in 64 bits)"))
            }
            _ => Err(self.wrong_type("an integer")),
        }
    }

    /// An integer in `min..=max`.
    pub(super) fn int_in(&self, min: i64, max: i64) -> Result<i64> {
        let v = self.integer()?;
        if max < i64::from(u32::MAX) {
            self.check(rules::in_range(v, min, max))?;
        } else if v < min {
            return Err(self.err(format!("must be >= {min}, got {v}")));
        } else if v > max {
            return Err(self.err(format!("must be at most {max}, got {v}")));
        }
        Ok(v)
    }

    /// An integer ≥ `min` that fits in a `u32`.
    pub(super) fn count(&self, min: u32) -> Result<u32> {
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
    pub(super) fn number(&self) -> Result<f64> {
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

    /// A number that `rule` accepts; else the rule's message at this value.
    pub(super) fn number_where(&self, rule: fn(f64) -> Option<String>) -> Result<f64> {
        let v = self.number()?;
        self.check(rule(v))?;
        Ok(v)
    }

    /// An integer that `rule` accepts; else the rule's message at this
    /// value.
    pub(super) fn integer_where(&self, rule: fn(i64) -> Option<String>) -> Result<i64> {
        let v = self.integer()?;
        self.check(rule(v))?;
        Ok(v)
    }

    /// Fails with a rule's `message` at this value, if there is one.
    pub(super) fn check<M: Into<String>>(&self, message: Option<M>) -> Result<()> {
        match message {
            Some(m) => Err(self.err(m)),
            None => Ok(()),
        }
    }

    /// A number, or an array of exactly `N` numbers; a number `v` means
    /// `[v; N]`. `check` returns a message for a bad component, reported at
    /// that component.
    pub(super) fn numbers<const N: usize>(
        &self,
        check: fn(f64) -> Option<String>,
    ) -> Result<[f64; N]> {
        let checked = |field: &Field<'_, '_>| field.number_where(check);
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
    pub(super) fn triple(&self) -> Result<DVec3> {
        self.numbers::<3>(|_| None).map(DVec3::from_array)
    }

    /// One of a fixed set of strings; `what` names the setting in messages.
    pub(super) fn choice<T: Copy>(&self, options: &[(&str, T)], what: &str) -> Result<T> {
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

/// A top-level table that must be present.
pub(super) fn required_table<'a, 'i>(root: &Table<'a, 'i>, key: &str) -> Result<Table<'a, 'i>> {
    match root.get(key) {
        Some(f) => f.table(),
        None => Err(root.missing(key, &format!("missing required table [{key}]"))),
    }
}

/// The `[[NAME]]` array of tables at the top level, each with its
/// `NAME[i]` path; empty if absent.
pub(super) fn table_array<'a, 'i>(root: &Table<'a, 'i>, key: &str) -> Result<Vec<Table<'a, 'i>>> {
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
