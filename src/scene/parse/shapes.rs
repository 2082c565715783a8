//! Decoding the shapes that spade triangulates: a primitive's
//! `tessellation` keys, `terrain = { points }` (inline or a CSV file) and
//! `polygon = { outer, holes, extrude }`.
//!
//! Each value is checked by the rules of module `rules` and a broken rule
//! is reported at the offending point: its element of the TOML array, or
//! its line of the CSV file. Without the `triangulate` feature these keys
//! are errors naming the feature. What it does not do: triangulate
//! (module `tessellate`).

use glam::DVec3;

use super::located::{Field, Table};
use crate::error::{Error, Location, Result};
use crate::scene::{rules, Adaptive, Shape, DEFAULT_MAX_ERROR, DEFAULT_MAX_NORMAL_ERROR};

/// The keys of a sphere's, cylinder's or torus's table that choose its
/// tessellation.
pub(super) const TESSELLATION_KEYS: [&str; 3] = ["tessellation", "max_error", "max_normal_error"];

/// The starting grid of an adaptive tessellation, segments × rings.
const ADAPTIVE_GRID: (u32, u32) = (8, 4);

/// Whether the table asks for `tessellation = "adaptive"` (checked: a
/// known word, the feature compiled in).
pub(super) fn is_adaptive(t: &Table<'_, '_>) -> Result<bool> {
    let Some(f) = t.get("tessellation") else {
        return Ok(false);
    };
    let adaptive = f.choice(&[("uniform", false), ("adaptive", true)], "tessellation")?;
    if adaptive {
        f.check(rules::triangulate_feature("tessellation = \"adaptive\""))?;
    }
    Ok(adaptive)
}

/// The default `segments` (and `rings`) of a primitive: the file format's
/// for a uniform grid, 8 × 4 for an adaptive one.
pub(super) fn default_counts(adaptive: bool, uniform: (u32, u32)) -> (u32, u32) {
    if adaptive {
        ADAPTIVE_GRID
    } else {
        uniform
    }
}

/// `surface` wrapped in its adaptive tessellation when `adaptive`, with
/// `max_error` and `max_normal_error` read and checked (both are accepted
/// and ignored by a uniform grid, so that `compare --vary tessellation`
/// can switch one scene between the two).
pub(super) fn with_tessellation(
    t: &Table<'_, '_>,
    adaptive: bool,
    surface: Shape,
) -> Result<Shape> {
    let max_error = match t.get("max_error") {
        Some(f) => f.number_where(rules::positive)?,
        None => DEFAULT_MAX_ERROR,
    };
    let max_normal_error = match t.get("max_normal_error") {
        Some(f) => f.number_where(rules::max_normal_error)?,
        None => DEFAULT_MAX_NORMAL_ERROR,
    };
    Ok(if adaptive {
        Shape::Adaptive(Adaptive {
            surface: Box::new(surface),
            max_error,
            max_normal_error,
        })
    } else {
        surface
    })
}

/// A point `[x, y, z]`: an array of exactly three numbers.
fn point(f: &Field<'_, '_>) -> Result<DVec3> {
    let items = f.elements("a point [x, y, z]")?;
    if items.len() != 3 {
        return Err(f.err(format!(
            "expected 3 numbers [x, y, z], found {}",
            items.len()
        )));
    }
    let mut p = [0.0; 3];
    for (slot, item) in p.iter_mut().zip(&items) {
        *slot = item.number()?;
    }
    Ok(DVec3::from_array(p))
}

/// A list of points, each with its field (to report a rule at).
fn points<'a, 'i>(f: &Field<'a, 'i>) -> Result<(Vec<DVec3>, Vec<Field<'a, 'i>>)> {
    let items = f.elements("an array of points [[x, y, z], …]")?;
    let pts = items.iter().map(point).collect::<Result<Vec<_>>>()?;
    Ok((pts, items))
}

/// `terrain = { points = "file.csv" | [[x, y, z], …] }`.
pub(super) fn decode_terrain(shape_field: &Field<'_, '_>) -> Result<Shape> {
    shape_field.check(rules::triangulate_feature("a terrain"))?;
    let t = shape_field.table()?;
    t.allow(&["points"])?;
    let f = t.require("points")?;
    let (points, fault) = match f.string() {
        Ok(relative) => {
            let (points, lines, path) = read_csv(&t, &f, relative)?;
            let fault = rules::terrain_points(&points).map(|(i, m)| match i {
                Some(i) => Error::input(
                    Location::file(&path)
                        .at_line(lines[i])
                        .field(format!("{}[{i}]", f.path)),
                    m,
                ),
                None => f.err(format!("{}: {m}", path.display())),
            });
            (points, fault)
        }
        Err(_) => {
            let (points, items) = points(&f)?;
            let fault = rules::terrain_points(&points).map(|(i, m)| match i {
                Some(i) => items[i].err(m),
                None => f.err(m),
            });
            (points, fault)
        }
    };
    match fault {
        Some(e) => Err(e),
        None => Ok(Shape::Terrain { points }),
    }
}

/// The points of a CSV file, `x,y,z` per line (blank lines and lines
/// starting with `#` skipped), with their 1-based line numbers and the
/// file's path as errors name it.
fn read_csv(
    t: &Table<'_, '_>,
    f: &Field<'_, '_>,
    relative: &str,
) -> Result<(Vec<DVec3>, Vec<usize>, std::path::PathBuf)> {
    if relative.is_empty() {
        return Err(f.err("must not be empty"));
    }
    let path = t.ctx.base_dir.join(relative);
    let bytes = crate::input::read_bounded(
        &path,
        crate::input::MAX_OBJ_BYTES,
        "a terrain's points file",
        crate::input::Content::Text,
    )
    .map_err(|e| f.err(format!("cannot read {}: {e}", path.display())))?;
    let text = String::from_utf8_lossy(&bytes);
    let (mut points, mut lines) = (Vec::new(), Vec::new());
    for (n, line) in text.lines().enumerate() {
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let at = |column: usize, message: String| {
            Error::input(
                Location::file(&path)
                    .at(n + 1, column)
                    .field(f.path.clone()),
                message,
            )
        };
        let parts: Vec<&str> = line.split(',').collect();
        if parts.len() != 3 {
            return Err(at(
                1,
                format!("expected x,y,z (3 numbers), found {} fields", parts.len()),
            ));
        }
        let mut p = [0.0; 3];
        let mut column = 1;
        for (slot, part) in p.iter_mut().zip(&parts) {
            let v: f64 = part
                .trim()
                .parse()
                .map_err(|_| at(column, format!("not a number: {:?}", part.trim())))?;
            if !(v as f32).is_finite() {
                return Err(at(column, "not finite as f32".into()));
            }
            *slot = v;
            column += part.chars().count() + 1;
        }
        points.push(DVec3::from_array(p));
        lines.push(n + 1);
    }
    Ok((points, lines, path))
}

/// `polygon = { outer = [[x, y, z], …], holes = [[[x, y, z], …], …], extrude = h }`.
pub(super) fn decode_polygon(shape_field: &Field<'_, '_>) -> Result<Shape> {
    shape_field.check(rules::triangulate_feature("a polygon"))?;
    let t = shape_field.table()?;
    t.allow(&["outer", "holes", "extrude"])?;
    let outer_field = t.require("outer")?;
    let (outer, outer_items) = points(&outer_field)?;
    let mut holes = Vec::new();
    let mut hole_fields = Vec::new();
    if let Some(f) = t.get("holes") {
        for h in f.elements("an array of holes [[[x, y, z], …], …]")? {
            let (ring, items) = points(&h)?;
            holes.push(ring);
            hole_fields.push((h, items));
        }
    }
    let extrude = t
        .get("extrude")
        .map(|f| f.number_where(rules::positive))
        .transpose()?;
    if let Some((ring, point, m)) = rules::polygon(&outer, &holes) {
        let (whole, items) = match ring {
            None => (&outer_field, &outer_items),
            Some(h) => (&hole_fields[h].0, &hole_fields[h].1),
        };
        return Err(match point {
            Some(p) => items[p].err(m),
            None => whole.err(m),
        });
    }
    Ok(Shape::Polygon {
        outer,
        holes,
        extrude,
    })
}
