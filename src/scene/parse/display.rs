//! Decoding the `[display]` table into [`DisplaySettings`].
//!
//! ```toml
//! [display]
//! levels = 8              # a count (2..=2^bit_depth), or "linear" (default)
//! min_intensity = 0.02    # I_0 in (0, 1), or [r, g, b]: logarithmic levels
//! gamma = 2.2             # > 0, or [r, g, b], or "srgb"; default 1
//! a = 1.0                 # > 0, or [r, g, b]; default 1
//! exposure = "clip"       # "clip" (default) or a factor > 0
//! dither = "none"         # "none" | "ordered" | "floyd-steinberg"
//! bayer = 4               # 2 | 4 | 8, only with dither = "ordered"
//! bit_depth = 8           # 8 | 16
//! ```
//!
//! Every bad value is reported at its line and column with the same
//! message [`DisplaySettings::validate`] gives. `levels = "linear"` with a
//! `min_intensity` is a contradiction and an error; a `min_intensity`
//! without `levels` gives one logarithmic level per stored value (256 at
//! 8 bits), the reference's 8-bit example. `bayer` without
//! `dither = "ordered"` is an error rather than silently unused.
//!
//! What it does not do: build tables (module `display`).

use toml::de::DeValue;

use super::located::{Field, Table};
use crate::error::Result;
use crate::scene::display_settings::{
    check_bayer, check_bit_depth, check_levels, check_min_intensity, check_positive,
    DisplaySettings, Dither, Exposure, Gamma, DEFAULT_BAYER,
};

/// The keys of `[display]`.
pub(super) const KEYS: &[&str] = &[
    "levels",
    "min_intensity",
    "gamma",
    "a",
    "exposure",
    "dither",
    "bayer",
    "bit_depth",
];

/// `[display]`.
pub(super) fn decode_display(t: &Table<'_, '_>) -> Result<DisplaySettings> {
    t.allow(KEYS)?;
    let mut s = DisplaySettings::default();
    // First: the level count's upper bound depends on it.
    if let Some(f) = t.get("bit_depth") {
        let v = f.integer_where(check_bit_depth)?;
        s.bit_depth = if v == 16 { 16 } else { 8 };
    }
    let linear_field = decode_levels(t, &mut s)?;
    if let Some(f) = t.get("min_intensity") {
        if linear_field.is_some() {
            return Err(f.err(
                "gives logarithmic levels, but levels = \"linear\"; set levels to their number (such as 256)",
            ));
        }
        s.min_intensity = Some(f.numbers::<3>(check_min_intensity)?);
    }
    if let Some(f) = t.get("gamma") {
        s.gamma = match f.value.get_ref() {
            DeValue::String(_) => match f.string()? {
                "srgb" => Gamma::Srgb,
                other => {
                    return Err(f.err(format!(
                    "unknown gamma {other:?} (expected a number > 0, three of them, or \"srgb\")"
                )))
                }
            },
            _ => Gamma::Power(f.numbers::<3>(check_positive)?),
        };
    }
    if let Some(f) = t.get("a") {
        s.a = f.numbers::<3>(check_positive)?;
    }
    if let Some(f) = t.get("exposure") {
        s.exposure = decode_exposure(&f)?;
    }
    if let Some(f) = t.get("dither") {
        let options = [
            ("none", Dither::None),
            (
                "ordered",
                Dither::Ordered {
                    size: DEFAULT_BAYER,
                },
            ),
            ("floyd-steinberg", Dither::FloydSteinberg),
        ];
        s.dither = f.choice(&options, "dither")?;
    }
    if let Some(f) = t.get("bayer") {
        if !matches!(s.dither, Dither::Ordered { .. }) {
            return Err(f.err("only used with dither = \"ordered\""));
        }
        let v = f.integer_where(check_bayer)?;
        s.dither = Dither::Ordered {
            size: u32::try_from(v).unwrap_or(DEFAULT_BAYER),
        };
    }
    Ok(s)
}

/// `levels`: a count or `"linear"`. Returns the field when it is
/// `"linear"` (so that a contradicting `min_intensity` can be reported).
fn decode_levels<'a, 'i>(
    t: &Table<'a, 'i>,
    s: &mut DisplaySettings,
) -> Result<Option<Field<'a, 'i>>> {
    let Some(f) = t.get("levels") else {
        return Ok(None);
    };
    match f.value.get_ref() {
        DeValue::String(_) => {
            let word = f.string()?;
            if word != "linear" {
                return Err(f.err(format!(
                    "unknown levels {word:?} (expected a number of levels, or \"linear\")"
                )));
            }
            Ok(Some(f))
        }
        DeValue::Integer(_) => {
            let v = f.integer()?;
            f.check(check_levels(v, s.bit_depth))?;
            s.levels = u32::try_from(v).ok();
            Ok(None)
        }
        _ => Err(f.wrong_type("an integer (the number of levels) or \"linear\"")),
    }
}

/// `exposure`: `"clip"` or a factor > 0.
fn decode_exposure(f: &Field<'_, '_>) -> Result<Exposure> {
    match f.value.get_ref() {
        DeValue::String(_) => match f.string()? {
            "clip" => Ok(Exposure::Clip),
            other => Err(f.err(format!(
                "unknown exposure {other:?} (expected a factor > 0 or \"clip\")"
            ))),
        },
        DeValue::Integer(_) | DeValue::Float(_) => {
            f.number_where(check_positive).map(Exposure::Scale)
        }
        _ => Err(f.wrong_type("a number or \"clip\"")),
    }
}
