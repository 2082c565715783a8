//! The `[display]` settings: plain data with documented defaults, and the
//! rules they must follow.
//!
//! [`DisplaySettings::validate`] checks a value built in code; the scene
//! parser checks each key at its line and column with the same messages
//! (the `check_*` functions here), so both report alike.
//!
//! What it does not do: build tables or touch pixels (modules `levels`,
//! `lut`, `dither` and the [`Display`](super::Display) type).

use crate::error::{Error, Location, Result};

/// 2^bits − 1 for 8 or 16 bits: the largest stored value.
#[must_use]
pub(crate) fn max_code(bit_depth: u32) -> u32 {
    if bit_depth == 16 {
        u32::from(u16::MAX)
    } else {
        u32::from(u8::MAX)
    }
}

/// The sizes of Bayer matrix ordered dithering offers (`bayer = n`).
pub const BAYER_SIZES: [u32; 3] = [2, 4, 8];

/// `[display]`: how the linear image is shown and stored.
///
/// The defaults (every field's `Default`) are the plain conversion
/// byte = round(255·I) of linear intensity clipped to [0, 1]: a scene
/// without `[display]` renders exactly as without a display stage.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct DisplaySettings {
    /// The number of intensity levels, n + 1 (the file's `levels`), at
    /// least 2 and at most the number of stored values (256 at 8 bits,
    /// 65536 at 16). `None` (default; the file's `levels = "linear"`): one
    /// level per stored value.
    pub levels: Option<u32>,
    /// The lowest level I_0 per channel, each in (0, 1): given, the levels
    /// are spaced logarithmically, I_k = r^k·I_0; `None` (default): linearly,
    /// I_k = k/n.
    pub min_intensity: Option<[f64; 3]>,
    /// The monitor response the stored values are corrected for. Default
    /// γ = 1 (no correction).
    pub gamma: Gamma,
    /// The monitor's maximum intensity a in I = a·M(V), per channel, > 0.
    /// Default 1.
    pub a: [f64; 3],
    /// What happens to intensities above 1. Default [`Exposure::Clip`].
    pub exposure: Exposure,
    /// Dithering between levels. Default none.
    pub dither: Dither,
    /// Bits per stored channel value: 8 (default) or 16 (16-bit PNG).
    pub bit_depth: u32,
}

impl Default for DisplaySettings {
    fn default() -> Self {
        DisplaySettings {
            levels: None,
            min_intensity: None,
            gamma: Gamma::default(),
            a: [1.0; 3],
            exposure: Exposure::Clip,
            dither: Dither::None,
            bit_depth: 8,
        }
    }
}

impl DisplaySettings {
    /// The defaults: linear levels, one per stored 8-bit value, γ = 1,
    /// a = 1, clipping, no dithering.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The number of levels actually used: `levels`, or one per stored
    /// value.
    #[must_use]
    pub fn level_count(&self) -> u32 {
        self.levels.unwrap_or_else(|| max_code(self.bit_depth) + 1)
    }

    /// Checks every field; errors name the field as `display.KEY`.
    pub fn validate(&self) -> Result<()> {
        let bad = |key: &str, message: String| {
            Err(Error::input(
                Location::default().field(format!("display.{key}")),
                message,
            ))
        };
        if let Some(m) = check_bit_depth(i64::from(self.bit_depth)) {
            return bad("bit_depth", m);
        }
        if let Some(n) = self.levels {
            if let Some(m) = check_levels(i64::from(n), self.bit_depth) {
                return bad("levels", m);
            }
        }
        if let Some(i0) = self.min_intensity {
            if let Some(m) = first_message(i0, check_min_intensity) {
                return bad("min_intensity", m);
            }
        }
        if let Gamma::Power(g) = self.gamma {
            if let Some(m) = first_message(g, check_positive) {
                return bad("gamma", m);
            }
        }
        if let Some(m) = first_message(self.a, check_positive) {
            return bad("a", m);
        }
        if let Exposure::Scale(x) = self.exposure {
            if let Some(m) = check_positive(x) {
                return bad("exposure", m);
            }
        }
        if let Dither::Ordered { size } = self.dither {
            if let Some(m) = check_bayer(i64::from(size)) {
                return bad("bayer", m);
            }
        }
        Ok(())
    }
}

/// The monitor response curve (`gamma` in the file).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Gamma {
    /// I = a·V^γ with γ > 0 per channel (`gamma = 2.2` or
    /// `gamma = [2.2, 2.3, 2.1]`); γ = 1 is no correction.
    Power([f64; 3]),
    /// The sRGB transfer curve, I = a·sRGB⁻¹(V) (`gamma = "srgb"`).
    Srgb,
}

impl Default for Gamma {
    fn default() -> Self {
        Gamma::Power([1.0; 3])
    }
}

/// What happens to intensities above 1 (`exposure` in the file).
///
/// Either way a channel still above 1 is clipped on its own: the other
/// channels keep their values, so a colour whose brightest channel clips
/// loses saturation and shifts hue toward the unclipped channels (an
/// orange (1.6, 0.8, 0.2) shows as (1, 0.8, 0.2), yellower), and when all
/// three clip it turns white, like an over-exposed photograph. An exposure
/// below 1 keeps the channels' ratios, and so the hue, as long as nothing
/// clips.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum Exposure {
    /// Clip each channel at 1 (default; `exposure = "clip"` or no key).
    #[default]
    Clip,
    /// Multiply every intensity by this factor (> 0) before it is clipped
    /// and quantised (`exposure = 0.5`), like a camera's exposure. The
    /// renderer applies it where the intensities are made, by multiplying
    /// every light source, the ambient light and the background by the
    /// factor (the illumination model is linear in them, see
    /// [`expose`](crate::display::expose)), so that intensities above 1 are scaled
    /// before the renderer clamps them (at the vertices for Gouraud
    /// shading): an exposure below 1 recovers highlights that clipping
    /// would flatten.
    Scale(f64),
}

/// Dithering between the two levels around a value (`dither` in the file).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum Dither {
    /// The nearest level (default; `dither = "none"`).
    #[default]
    None,
    /// Ordered dithering with a `size`×`size` Bayer matrix, size 2, 4 or 8
    /// (`dither = "ordered"`, `bayer = 4`; the file's default size is 4).
    Ordered {
        /// N of the N×N matrix: 2, 4 or 8.
        size: u32,
    },
    /// Floyd–Steinberg error diffusion, serpentine
    /// (`dither = "floyd-steinberg"`).
    FloydSteinberg,
}

/// The Bayer matrix size of `dither = "ordered"` without `bayer`.
pub const DEFAULT_BAYER: u32 = 4;

/// The first message of `check` over three components, naming the channel
/// when they differ.
fn first_message(values: [f64; 3], check: fn(f64) -> Option<String>) -> Option<String> {
    let bits = values.map(f64::to_bits);
    if bits[0] == bits[1] && bits[1] == bits[2] {
        return check(values[0]);
    }
    let names = ["red", "green", "blue"];
    values
        .iter()
        .zip(names)
        .find_map(|(&v, name)| check(v).map(|m| format!("{name} channel: {m}")))
}

/// The message for a bad bit depth.
pub(crate) fn check_bit_depth(v: i64) -> Option<String> {
    (v != 8 && v != 16).then(|| format!("must be 8 or 16, got {v}"))
}

/// The message for a bad level count at `bit_depth` bits.
pub(crate) fn check_levels(v: i64, bit_depth: u32) -> Option<String> {
    let max = i64::from(max_code(bit_depth)) + 1;
    if v < 2 {
        Some(format!("must be at least 2, got {v}"))
    } else if v > max {
        Some(format!(
            "must be at most {max} (the number of {bit_depth}-bit values), got {v}"
        ))
    } else {
        None
    }
}

/// The message for a bad I_0.
pub(crate) fn check_min_intensity(v: f64) -> Option<String> {
    (!(v > 0.0 && v < 1.0)).then(|| format!("must be in (0, 1) (exclusive), got {v}"))
}

/// The message for a value that must be finite and > 0.
pub(crate) fn check_positive(v: f64) -> Option<String> {
    if v.is_nan() || v <= 0.0 {
        Some(format!("must be > 0, got {v}"))
    } else if v.is_infinite() {
        Some(format!("must be finite, got {v}"))
    } else {
        None
    }
}

/// The message for a bad Bayer matrix size.
pub(crate) fn check_bayer(v: i64) -> Option<String> {
    (!BAYER_SIZES.iter().any(|&s| i64::from(s) == v))
        .then(|| format!("must be 2, 4 or 8 (an N×N Bayer matrix), got {v}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(s: &DisplaySettings) -> String {
        s.validate().unwrap_err().to_string()
    }

    #[test]
    fn defaults_are_valid_and_plain() {
        let s = DisplaySettings::default();
        assert!(s.validate().is_ok());
        assert_eq!(s.level_count(), 256);
        assert_eq!(s.gamma, Gamma::Power([1.0; 3]));
        assert_eq!(s.exposure, Exposure::Clip);
        assert_eq!(s.dither, Dither::None);
        assert_eq!(s.bit_depth, 8);
        assert_eq!(s.a, [1.0; 3]);
        let s16 = DisplaySettings {
            bit_depth: 16,
            ..DisplaySettings::default()
        };
        assert_eq!(s16.level_count(), 65536);
    }

    #[test]
    fn bad_values_are_named() {
        let d = DisplaySettings::default;
        assert_eq!(
            err(&DisplaySettings {
                levels: Some(1),
                ..d()
            }),
            "display.levels: must be at least 2, got 1"
        );
        assert_eq!(
            err(&DisplaySettings {
                levels: Some(257),
                ..d()
            }),
            "display.levels: must be at most 256 (the number of 8-bit values), got 257"
        );
        assert!(DisplaySettings {
            levels: Some(257),
            bit_depth: 16,
            ..d()
        }
        .validate()
        .is_ok());
        for bad in [0.0, 1.0, -0.5, 2.0, f64::NAN] {
            let e = err(&DisplaySettings {
                min_intensity: Some([bad; 3]),
                ..d()
            });
            assert!(
                e.starts_with("display.min_intensity: must be in (0, 1)"),
                "{e}"
            );
        }
        assert_eq!(
            err(&DisplaySettings {
                min_intensity: Some([0.01, 0.02, 1.0]),
                ..d()
            }),
            "display.min_intensity: blue channel: must be in (0, 1) (exclusive), got 1"
        );
        assert_eq!(
            err(&DisplaySettings {
                gamma: Gamma::Power([0.0; 3]),
                ..d()
            }),
            "display.gamma: must be > 0, got 0"
        );
        assert_eq!(
            err(&DisplaySettings {
                gamma: Gamma::Power([2.2, -1.0, 2.2]),
                ..d()
            }),
            "display.gamma: green channel: must be > 0, got -1"
        );
        assert_eq!(
            err(&DisplaySettings {
                a: [f64::INFINITY; 3],
                ..d()
            }),
            "display.a: must be finite, got inf"
        );
        assert_eq!(
            err(&DisplaySettings {
                a: [-1.0; 3],
                ..d()
            }),
            "display.a: must be > 0, got -1"
        );
        assert_eq!(
            err(&DisplaySettings {
                exposure: Exposure::Scale(0.0),
                ..d()
            }),
            "display.exposure: must be > 0, got 0"
        );
        assert_eq!(
            err(&DisplaySettings {
                dither: Dither::Ordered { size: 3 },
                ..d()
            }),
            "display.bayer: must be 2, 4 or 8 (an N×N Bayer matrix), got 3"
        );
        assert_eq!(
            err(&DisplaySettings {
                bit_depth: 12,
                ..d()
            }),
            "display.bit_depth: must be 8 or 16, got 12"
        );
    }
}
