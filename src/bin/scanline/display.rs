//! The display flags shared by `scanline render` and `scanline lut`: the
//! command-line form of the scene's `[display]` table.
//!
//! Flags override the scene's values. `--levels linear` also drops a
//! scene's `min_intensity` (it asks for linear levels); given together with
//! `--min-intensity` it is a contradiction. `--bayer` needs ordered
//! dithering (from `--dither ordered` or the scene). After the flags are
//! applied the settings are checked, and an error caused by a flag names
//! the flag (`--gamma: must be > 0, got 0`).

use clap::ValueEnum;
use scanline::display::{DisplaySettings, Dither, Exposure, Gamma, BAYER_SIZES, DEFAULT_BAYER};
use scanline::{Error, Location};

/// One number or three (`R,G,B`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triple(pub [f64; 3]);

/// `--levels`: a count or `linear`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LevelsArg {
    /// One level per stored value, linearly spaced.
    Linear,
    /// This many levels.
    Count(u32),
}

/// `--gamma`: a power law or sRGB.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GammaArg(pub Gamma);

/// `--exposure`: a factor or `clip`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExposureArg(pub Exposure);

/// `--dither`.
#[derive(Clone, Copy, Debug, PartialEq, ValueEnum)]
pub enum DitherArg {
    /// The nearest level.
    None,
    /// A Bayer matrix (see --bayer).
    Ordered,
    /// Floyd–Steinberg error diffusion.
    FloydSteinberg,
}

fn parse_number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("{s:?} is not a number"))
}

fn parse_triple(s: &str) -> Result<Triple, String> {
    let parts: Vec<&str> = s.split(',').collect();
    match parts.as_slice() {
        [one] => Ok(Triple([parse_number(one)?; 3])),
        [r, g, b] => Ok(Triple([
            parse_number(r)?,
            parse_number(g)?,
            parse_number(b)?,
        ])),
        _ => Err(format!(
            "expected one number or three separated by commas (R,G,B), got {s:?}"
        )),
    }
}

fn parse_levels(s: &str) -> Result<LevelsArg, String> {
    if s == "linear" {
        return Ok(LevelsArg::Linear);
    }
    s.parse::<u32>()
        .map(LevelsArg::Count)
        .map_err(|_| format!("expected a number of levels or \"linear\", got {s:?}"))
}

fn parse_gamma(s: &str) -> Result<GammaArg, String> {
    if s == "srgb" {
        return Ok(GammaArg(Gamma::Srgb));
    }
    parse_triple(s)
        .map(|t| GammaArg(Gamma::Power(t.0)))
        .map_err(|_| format!("expected a number, three (R,G,B) or \"srgb\", got {s:?}"))
}

fn parse_exposure(s: &str) -> Result<ExposureArg, String> {
    if s == "clip" {
        return Ok(ExposureArg(Exposure::Clip));
    }
    parse_number(s)
        .map(|x| ExposureArg(Exposure::Scale(x)))
        .map_err(|_| format!("expected a factor or \"clip\", got {s:?}"))
}

/// The flags of the lookup table itself (levels, monitor, bit depth).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct CurveFlags {
    /// Intensity levels: their number (2..=2^bit-depth), or "linear" for
    /// one linear level per stored value.
    #[arg(long, value_name = "N|linear", value_parser = parse_levels)]
    pub levels: Option<LevelsArg>,
    /// The lowest level I0, in (0, 1): makes the levels logarithmic,
    /// I_k = r^k·I0. One value, or R,G,B.
    #[arg(long, value_name = "I0|R,G,B", value_parser = parse_triple, allow_negative_numbers = true)]
    pub min_intensity: Option<Triple>,
    /// The monitor's gamma in I = a·V^γ (> 0; 1 = no correction), R,G,B,
    /// or "srgb" for the sRGB curve.
    #[arg(long, value_name = "G|R,G,B|srgb", value_parser = parse_gamma, allow_negative_numbers = true)]
    pub gamma: Option<GammaArg>,
    /// The monitor's maximum intensity a in I = a·V^γ (> 0), or R,G,B.
    #[arg(long = "a", value_name = "A|R,G,B", value_parser = parse_triple, allow_negative_numbers = true)]
    pub a: Option<Triple>,
    /// Bits per stored channel value: 8 or 16 (16-bit PNG).
    #[arg(long, value_name = "8|16", allow_negative_numbers = true)]
    pub bit_depth: Option<i64>,
}

/// All display flags of `scanline render`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct DisplayFlags {
    #[command(flatten)]
    pub curve: CurveFlags,
    /// Multiply all light by this factor (> 0) before intensities are
    /// clipped at 1, or "clip" (no exposure).
    #[arg(long, value_name = "X|clip", value_parser = parse_exposure, allow_negative_numbers = true)]
    pub exposure: Option<ExposureArg>,
    /// Dithering between levels.
    #[arg(long, value_enum)]
    pub dither: Option<DitherArg>,
    /// The Bayer matrix of --dither ordered: 2, 4 or 8 (default 4).
    #[arg(long, value_name = "2|4|8", allow_negative_numbers = true)]
    pub bayer: Option<i64>,
}

/// A flag error, naming the flag.
fn flag_error(flag: &str, message: impl Into<String>) -> Error {
    Error::input(Location::default().field(flag), message)
}

impl CurveFlags {
    /// Applies the flags to `s` (unchecked: see [`check`]).
    pub fn apply(&self, s: &mut DisplaySettings) -> Result<(), Error> {
        if let Some(b) = self.bit_depth {
            s.bit_depth = match b {
                8 => 8,
                16 => 16,
                _ => {
                    return Err(flag_error(
                        "--bit-depth",
                        format!("must be 8 or 16, got {b}"),
                    ))
                }
            };
        }
        match self.levels {
            Some(LevelsArg::Linear) => {
                if self.min_intensity.is_some() {
                    return Err(flag_error(
                        "--min-intensity",
                        "gives logarithmic levels, but --levels linear asks for linear ones",
                    ));
                }
                s.levels = None;
                s.min_intensity = None;
            }
            Some(LevelsArg::Count(n)) => s.levels = Some(n),
            None => {}
        }
        if let Some(t) = self.min_intensity {
            s.min_intensity = Some(t.0);
        }
        if let Some(g) = self.gamma {
            s.gamma = g.0;
        }
        if let Some(a) = self.a {
            s.a = a.0;
        }
        Ok(())
    }

    /// The flag that sets `display.KEY`, if it was given.
    fn flag_of(&self, key: &str) -> Option<&'static str> {
        match key {
            "levels" if self.levels.is_some() => Some("--levels"),
            "min_intensity" if self.min_intensity.is_some() => Some("--min-intensity"),
            "gamma" if self.gamma.is_some() => Some("--gamma"),
            "a" if self.a.is_some() => Some("--a"),
            "bit_depth" if self.bit_depth.is_some() => Some("--bit-depth"),
            _ => None,
        }
    }
}

impl DisplayFlags {
    /// Applies the flags to `s` (unchecked: see [`check`]).
    pub fn apply(&self, s: &mut DisplaySettings) -> Result<(), Error> {
        self.curve.apply(s)?;
        if let Some(e) = self.exposure {
            s.exposure = e.0;
        }
        if let Some(d) = self.dither {
            s.dither = match (d, s.dither) {
                (DitherArg::Ordered, Dither::Ordered { size }) => Dither::Ordered { size },
                (DitherArg::Ordered, _) => Dither::Ordered {
                    size: DEFAULT_BAYER,
                },
                (DitherArg::FloydSteinberg, _) => Dither::FloydSteinberg,
                (DitherArg::None, _) => Dither::None,
            };
        }
        if let Some(b) = self.bayer {
            if !matches!(s.dither, Dither::Ordered { .. }) {
                return Err(flag_error("--bayer", "only used with --dither ordered"));
            }
            let size = u32::try_from(b)
                .ok()
                .filter(|n| BAYER_SIZES.contains(n))
                .ok_or_else(|| {
                    flag_error(
                        "--bayer",
                        format!("must be 2, 4 or 8 (an N×N Bayer matrix), got {b}"),
                    )
                })?;
            s.dither = Dither::Ordered { size };
        }
        Ok(())
    }

    fn flag_of(&self, key: &str) -> Option<&'static str> {
        match key {
            "exposure" if self.exposure.is_some() => Some("--exposure"),
            "bayer" if self.bayer.is_some() => Some("--bayer"),
            _ => self.curve.flag_of(key),
        }
    }
}

/// Checks settings after flags were applied; an error in a value a flag
/// set names the flag instead of `display.KEY`.
pub fn check(
    s: &DisplaySettings,
    flag_of: impl Fn(&str) -> Option<&'static str>,
) -> Result<(), Error> {
    s.validate().map_err(|e| match e {
        Error::Input {
            mut location,
            message,
        } => {
            let flag = location
                .field
                .as_deref()
                .and_then(|f| f.strip_prefix("display."))
                .and_then(&flag_of);
            if let Some(flag) = flag {
                location.field = Some(flag.to_owned());
            }
            Error::Input { location, message }
        }
        other => other,
    })
}

impl DisplayFlags {
    /// Applies and checks.
    pub fn apply_checked(&self, s: &mut DisplaySettings) -> Result<(), Error> {
        self.apply(s)?;
        check(s, |k| self.flag_of(k))
    }
}

impl CurveFlags {
    /// Applies and checks.
    pub fn apply_checked(&self, s: &mut DisplaySettings) -> Result<(), Error> {
        self.apply(s)?;
        check(s, |k| self.flag_of(k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_parsers() {
        assert_eq!(parse_triple("0.5"), Ok(Triple([0.5; 3])));
        assert_eq!(parse_triple("1,2,3"), Ok(Triple([1.0, 2.0, 3.0])));
        assert!(parse_triple("1,2").is_err());
        assert!(parse_triple("x").is_err());
        assert_eq!(parse_levels("linear"), Ok(LevelsArg::Linear));
        assert_eq!(parse_levels("8"), Ok(LevelsArg::Count(8)));
        assert!(parse_levels("-1").is_err());
        assert_eq!(parse_gamma("srgb"), Ok(GammaArg(Gamma::Srgb)));
        assert_eq!(parse_gamma("2.2"), Ok(GammaArg(Gamma::Power([2.2; 3]))));
        assert_eq!(parse_exposure("clip"), Ok(ExposureArg(Exposure::Clip)));
        assert_eq!(parse_exposure("0.5"), Ok(ExposureArg(Exposure::Scale(0.5))));
    }

    #[test]
    fn errors_name_the_flag() {
        let flags = DisplayFlags {
            curve: CurveFlags {
                gamma: Some(GammaArg(Gamma::Power([0.0; 3]))),
                ..CurveFlags::default()
            },
            ..DisplayFlags::default()
        };
        let mut s = DisplaySettings::default();
        let e = flags.apply_checked(&mut s).unwrap_err();
        assert_eq!(e.to_string(), "--gamma: must be > 0, got 0");
        let flags = DisplayFlags {
            bayer: Some(4),
            ..DisplayFlags::default()
        };
        let e = flags.apply_checked(&mut s).unwrap_err();
        assert_eq!(e.to_string(), "--bayer: only used with --dither ordered");
        // A scene's ordered dither takes --bayer; the size is checked.
        let mut s = DisplaySettings::default();
        s.dither = Dither::Ordered { size: 2 };
        let flags = DisplayFlags {
            bayer: Some(5),
            ..DisplayFlags::default()
        };
        let e = flags.apply_checked(&mut s).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--bayer: must be 2, 4 or 8 (an N×N Bayer matrix), got 5"
        );
    }
}
