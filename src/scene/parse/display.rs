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

use super::{Field, Table};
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
        let v = f.integer()?;
        if let Some(m) = check_bit_depth(v) {
            return Err(f.err(m));
        }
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
        let v = f.integer()?;
        if let Some(m) = check_bayer(v) {
            return Err(f.err(m));
        }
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
            if let Some(m) = check_levels(v, s.bit_depth) {
                return Err(f.err(m));
            }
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
            let v = f.number()?;
            match check_positive(v) {
                Some(m) => Err(f.err(m)),
                None => Ok(Exposure::Scale(v)),
            }
        }
        _ => Err(f.wrong_type("a number or \"clip\"")),
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::scene::display_settings::{DisplaySettings, Dither, Exposure, Gamma};
    use crate::scene::Scene;

    /// A minimal valid scene; `[display]` follows on line 15.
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
[display]
";

    fn parse(display: &str) -> crate::Result<DisplaySettings> {
        let text = format!("{MIN}{display}");
        Scene::from_toml_str(&text, Path::new(""), Some(Path::new("s.toml"))).map(|s| s.display)
    }

    fn err(display: &str) -> String {
        match parse(display) {
            Ok(s) => panic!("expected an error for {display:?}, got {s:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn no_display_table_is_the_default() {
        let text = MIN.replace("[display]\n", "");
        let s = Scene::from_toml_str(&text, Path::new(""), None).unwrap();
        assert_eq!(s.display, DisplaySettings::default());
        assert_eq!(parse("").unwrap(), DisplaySettings::default());
    }

    #[test]
    fn full_table() {
        let s = parse(
            "levels = 8\nmin_intensity = [0.01, 0.012, 0.02]\ngamma = [2.2, 2.3, 2.1]\n\
             a = 0.9\nexposure = 0.5\ndither = \"ordered\"\nbayer = 8\nbit_depth = 16\n",
        )
        .unwrap();
        assert_eq!(s.levels, Some(8));
        assert_eq!(s.min_intensity, Some([0.01, 0.012, 0.02]));
        assert_eq!(s.gamma, Gamma::Power([2.2, 2.3, 2.1]));
        assert_eq!(s.a, [0.9; 3]);
        assert_eq!(s.exposure, Exposure::Scale(0.5));
        assert_eq!(s.dither, Dither::Ordered { size: 8 });
        assert_eq!(s.bit_depth, 16);
        let s = parse("gamma = \"srgb\"\nexposure = 2\ndither = \"floyd-steinberg\"\n").unwrap();
        assert_eq!(
            (s.gamma, s.exposure, s.dither),
            (Gamma::Srgb, Exposure::Scale(2.0), Dither::FloydSteinberg)
        );
        let s = parse("levels = \"linear\"\nexposure = \"clip\"\ndither = \"ordered\"\n").unwrap();
        assert_eq!(s.levels, None);
        assert_eq!(s.exposure, Exposure::Clip);
        assert_eq!(s.dither, Dither::Ordered { size: 4 });
        // min_intensity alone: one logarithmic level per stored value.
        let s = parse("min_intensity = 0.01\n").unwrap();
        assert_eq!((s.levels, s.level_count()), (None, 256));
        assert_eq!(
            parse("levels = 4\ngamma = 1").unwrap().gamma,
            Gamma::Power([1.0; 3])
        );
    }

    #[test]
    fn bad_values_are_located() {
        assert_eq!(
            err("levels = 1\n"),
            "s.toml:16:10: display.levels: must be at least 2, got 1"
        );
        assert_eq!(
            err("levels = 300\n"),
            "s.toml:16:10: display.levels: must be at most 256 (the number of 8-bit values), got 300"
        );
        assert!(parse("levels = 300\nbit_depth = 16\n").is_ok());
        assert_eq!(
            err("levels = 2.5\n"),
            "s.toml:16:10: display.levels: expected an integer (the number of levels) or \"linear\", found a float"
        );
        assert_eq!(
            err("levels = \"log\"\n"),
            "s.toml:16:10: display.levels: unknown levels \"log\" (expected a number of levels, or \"linear\")"
        );
        assert_eq!(
            err("min_intensity = 0\n"),
            "s.toml:16:17: display.min_intensity: must be in (0, 1) (exclusive), got 0"
        );
        assert_eq!(
            err("levels = 8\nmin_intensity = [0.1, 1, 0.1]\n"),
            "s.toml:17:23: display.min_intensity[1]: must be in (0, 1) (exclusive), got 1"
        );
        assert_eq!(
            err("levels = \"linear\"\nmin_intensity = 0.1\n"),
            "s.toml:17:17: display.min_intensity: gives logarithmic levels, but levels = \"linear\"; set levels to their number (such as 256)"
        );
        assert_eq!(
            err("gamma = 0\n"),
            "s.toml:16:9: display.gamma: must be > 0, got 0"
        );
        assert_eq!(
            err("gamma = -2.2\n"),
            "s.toml:16:9: display.gamma: must be > 0, got -2.2"
        );
        assert_eq!(
            err("gamma = \"ntsc\"\n"),
            "s.toml:16:9: display.gamma: unknown gamma \"ntsc\" (expected a number > 0, three of them, or \"srgb\")"
        );
        assert_eq!(
            err("gamma = true\n"),
            "s.toml:16:9: display.gamma: expected a number or an array of 3 numbers, found a boolean"
        );
        assert_eq!(err("a = 0\n"), "s.toml:16:5: display.a: must be > 0, got 0");
        assert_eq!(
            err("a = [1, 1, -1]\n"),
            "s.toml:16:12: display.a[2]: must be > 0, got -1"
        );
        assert_eq!(
            err("exposure = 0\n"),
            "s.toml:16:12: display.exposure: must be > 0, got 0"
        );
        assert_eq!(
            err("exposure = \"bright\"\n"),
            "s.toml:16:12: display.exposure: unknown exposure \"bright\" (expected a factor > 0 or \"clip\")"
        );
        assert_eq!(
            err("dither = \"random\"\n"),
            "s.toml:16:10: display.dither: unknown dither \"random\" (expected one of: none, ordered, floyd-steinberg)"
        );
        assert_eq!(
            err("bayer = 4\n"),
            "s.toml:16:9: display.bayer: only used with dither = \"ordered\""
        );
        assert_eq!(
            err("dither = \"ordered\"\nbayer = 3\n"),
            "s.toml:17:9: display.bayer: must be 2, 4 or 8 (an N×N Bayer matrix), got 3"
        );
        assert_eq!(
            err("bit_depth = 12\n"),
            "s.toml:16:13: display.bit_depth: must be 8 or 16, got 12"
        );
        assert_eq!(
            err("bit_depth = 8.0\n"),
            "s.toml:16:13: display.bit_depth: expected an integer, found a float"
        );
        assert_eq!(
            err("levls = 8\n"),
            "s.toml:16:1: display.levls: unknown key \"levls\" (expected one of: levels, min_intensity, gamma, a, exposure, dither, bayer, bit_depth)"
        );
    }
}
