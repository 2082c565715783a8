//! Decoding a colour given by its spectrum: `{ wavelength = nm }`,
//! `{ lines = [[nm, power], …] }` or `{ spectrum = [[nm, value], …] }`,
//! each with an optional `scale` (default 1), into linear RGB.
//!
//! Each number is checked where it stands (a wavelength in 360..=830 nm,
//! a power or value ≥ 0, a sampled curve's wavelengths increasing, at
//! least two points), so a bad one is reported at its own line and
//! column. What it does not do: the conversion itself (module
//! `scene::spectrum`), or decide which keys take colours (the
//! `Table::color_or` reader is the one place every colour key goes
//! through).

use glam::DVec3;

use super::located::{Field, Table};
use crate::error::Result;
use crate::scene::spectrum::{self, Role, Spectrum, MAX_NM, MIN_NM};

/// The keys of a spectral colour table.
const KEYS: [&str; 4] = ["wavelength", "lines", "spectrum", "scale"];

/// A wavelength in the table's range.
fn wavelength(v: f64) -> Option<String> {
    (!(MIN_NM..=MAX_NM).contains(&v)).then(|| {
        format!("must be in {MIN_NM}..={MAX_NM} nm (the CIE 1931 observer's range), got {v}")
    })
}

/// A power, value or scale: ≥ 0.
fn non_negative(v: f64) -> Option<String> {
    (v < 0.0).then(|| format!("must be >= 0, got {v}"))
}

/// `[[nm, value], …]`: at least `min` pairs, each located.
fn pairs(f: &Field<'_, '_>, what: &str, min: usize) -> Result<Vec<(f64, f64)>> {
    let expected = format!("an array of [nm, {what}] pairs");
    let items = f.elements(&expected)?;
    if items.len() < min {
        return Err(f.err(format!(
            "needs at least {min} [nm, {what}] pair{}, found {}",
            if min == 1 { "" } else { "s" },
            items.len()
        )));
    }
    let mut out = Vec::with_capacity(items.len());
    for item in &items {
        let pair = item.elements(&format!("a pair [nm, {what}]"))?;
        if pair.len() != 2 {
            return Err(item.err(format!(
                "expected a pair [nm, {what}], found {} numbers",
                pair.len()
            )));
        }
        let nm = pair[0].number_where(wavelength)?;
        let v = pair[1].number_where(non_negative)?;
        out.push((nm, v));
    }
    Ok(out)
}

/// The spectrum a colour table gives, and its scale.
fn decode(t: &Table<'_, '_>) -> Result<(Spectrum, f64)> {
    t.allow(&KEYS)?;
    let given: Vec<&str> = KEYS[..3]
        .iter()
        .copied()
        .filter(|k| t.get(k).is_some())
        .collect();
    let Some(&key) = given.first() else {
        return Err(t.missing(
            "wavelength",
            "a colour table needs one of wavelength, lines or spectrum",
        ));
    };
    if let Some(second) = given.get(1) {
        if let Some(f) = t.get(second) {
            return Err(f.err(format!(
                "give one of wavelength, lines or spectrum, not {key} and {second}"
            )));
        }
    }
    let scale = match t.get("scale") {
        Some(f) => f.number_where(non_negative)?,
        None => 1.0,
    };
    let f = t.require(key)?;
    let s = match key {
        "wavelength" => Spectrum::Line(f.number_where(wavelength)?),
        "lines" => Spectrum::Lines(pairs(&f, "power", 1)?),
        _ => {
            let points = pairs(&f, "value", 2)?;
            let items = f.elements("an array")?;
            for (k, w) in points.windows(2).enumerate() {
                if w[1].0 <= w[0].0 {
                    return Err(items[k + 1].err(format!(
                        "wavelengths must increase: {} nm follows {} nm",
                        w[1].0, w[0].0
                    )));
                }
            }
            Spectrum::Sampled(points)
        }
    };
    Ok((s, scale))
}

/// A colour: a number or three (RGB), or a spectral table converted to
/// linear RGB for `role`.
pub(super) fn color(f: &Field<'_, '_>, role: Role) -> Result<DVec3> {
    let Ok(t) = f.table() else {
        return f.triple();
    };
    let (s, scale) = decode(&t)?;
    spectrum::linear_rgb(&s, scale, role).map_err(|m| f.err(m))
}
