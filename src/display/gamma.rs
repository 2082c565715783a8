//! Gamma: the monitor's response curve and its inverse, the correction.
//!
//! A monitor shows intensity I = a·M(V) for a normalised drive voltage
//! V ∈ [0, 1], where M is its response curve and a its maximum intensity
//! (the reference's I = a·V^γ). To show a wanted intensity I the display
//! stage drives V = M⁻¹(I / a), clamped to [0, 1]: a monitor cannot be
//! driven past full voltage, so with a < 1 every I ≥ a shows at V = 1.
//!
//! Two response curves are offered ([`Transfer`]):
//! - the power law M(V) = V^γ, γ > 0 (γ = 1 is no correction);
//! - the sRGB curve of IEC 61966-2-1: linear near black, a 2.4 power with
//!   an offset above the break point (L = 0.0031308, V = 0.04045).
//!
//! Every transcendental goes through `libm`, so the curves give the same
//! bits on every platform. This module evaluates curves only; it does not
//! quantise, store or build tables (modules `levels` and `lut`).

/// The linear intensity of the sRGB break point: below it the curve is the
/// straight line V = 12.92·L.
pub const SRGB_BREAK_LINEAR: f64 = 0.003_130_8;

/// The encoded value of the sRGB break point, as the standard gives it for
/// decoding: below it L = V / 12.92.
pub const SRGB_BREAK_ENCODED: f64 = 0.040_45;

/// A monitor response curve M: normalised voltage → relative intensity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transfer {
    /// M(V) = V^γ with the given γ > 0.
    Power(f64),
    /// The sRGB transfer curve.
    Srgb,
}

impl Transfer {
    /// The monitor response M(V): the relative intensity shown at voltage
    /// `v` (clamped to [0, 1]).
    #[must_use]
    pub fn response(self, v: f64) -> f64 {
        let v = clamp_unit(v);
        match self {
            Transfer::Power(1.0) => v,
            Transfer::Power(g) => libm::pow(v, g),
            Transfer::Srgb => srgb_decode(v),
        }
    }

    /// The correction M⁻¹(i): the voltage that shows relative intensity
    /// `i` (clamped to [0, 1]).
    #[must_use]
    pub fn correction(self, i: f64) -> f64 {
        let i = clamp_unit(i);
        match self {
            Transfer::Power(1.0) => i,
            Transfer::Power(g) => libm::pow(i, 1.0 / g),
            Transfer::Srgb => srgb_encode(i),
        }
    }

    /// Whether this is the identity (γ = 1).
    #[must_use]
    pub fn is_identity(self) -> bool {
        self == Transfer::Power(1.0)
    }
}

/// x clamped to [0, 1]; NaN becomes 0.
#[inline]
fn clamp_unit(x: f64) -> f64 {
    if x > 0.0 {
        x.min(1.0)
    } else {
        0.0
    }
}

/// sRGB encoding (the "gamma correction" direction): linear L ∈ [0, 1] →
/// encoded V: 12.92·L up to [`SRGB_BREAK_LINEAR`], else 1.055·L^(1/2.4) − 0.055
/// (exactly 1 at 1).
#[must_use]
pub fn srgb_encode(l: f64) -> f64 {
    if l <= SRGB_BREAK_LINEAR {
        12.92 * l
    } else if l >= 1.0 {
        // Exactly 1: 1.055 − 0.055 rounds to 1 − 2⁻⁵³ in f64.
        1.0
    } else {
        1.055 * libm::pow(l, 1.0 / 2.4) - 0.055
    }
}

/// sRGB decoding (the monitor's response): encoded V ∈ [0, 1] → linear L:
/// V / 12.92 up to [`SRGB_BREAK_ENCODED`], else ((V + 0.055) / 1.055)^2.4
/// (exactly 1 at 1).
#[must_use]
pub fn srgb_decode(v: f64) -> f64 {
    if v <= SRGB_BREAK_ENCODED {
        v / 12.92
    } else if v >= 1.0 {
        1.0
    } else {
        libm::pow((v + 0.055) / 1.055, 2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_law_and_its_inverse() {
        let t = Transfer::Power(2.2);
        assert_eq!(t.response(0.0), 0.0);
        assert_eq!(t.response(1.0), 1.0);
        assert!((t.response(0.5) - 0.217_637_640_824_031).abs() < 1e-12);
        for k in 0..=100 {
            let i = f64::from(k) / 100.0;
            assert!((t.response(t.correction(i)) - i).abs() < 1e-12, "{i}");
        }
        // Out of range and NaN clamp.
        assert_eq!(t.correction(2.0), 1.0);
        assert_eq!(t.correction(-1.0), 0.0);
        assert_eq!(t.correction(f64::NAN), 0.0);
    }

    #[test]
    fn gamma_one_is_exactly_the_identity() {
        let t = Transfer::Power(1.0);
        assert!(t.is_identity());
        for k in 0..=1000 {
            let x = f64::from(k) / 1000.0;
            assert_eq!(t.correction(x).to_bits(), x.to_bits());
            assert_eq!(t.response(x).to_bits(), x.to_bits());
        }
    }

    #[test]
    fn srgb_matches_the_standard_at_its_break_point() {
        // Below and at the break point the curve is the straight line.
        assert_eq!(srgb_encode(SRGB_BREAK_LINEAR), 12.92 * SRGB_BREAK_LINEAR);
        assert!((srgb_encode(SRGB_BREAK_LINEAR) - 0.040_449_936).abs() < 1e-9);
        assert_eq!(srgb_decode(SRGB_BREAK_ENCODED), SRGB_BREAK_ENCODED / 12.92);
        // The two pieces meet there (the standard's constants make the
        // curve continuous to about 1e-8, not exactly).
        let above = 1.055 * libm::pow(SRGB_BREAK_LINEAR, 1.0 / 2.4) - 0.055;
        assert!((above - 12.92 * SRGB_BREAK_LINEAR).abs() < 1e-7, "{above}");
        let just_above = srgb_encode(SRGB_BREAK_LINEAR * (1.0 + 1e-12));
        assert!((just_above - 0.040_449_936).abs() < 1e-7);
        // Decoding the encoded break point returns the linear one.
        let l = srgb_decode(SRGB_BREAK_ENCODED);
        assert!((l - SRGB_BREAK_LINEAR).abs() < 1e-6, "{l}");
        // End points and a mid value (0.5 linear is 0.735357 encoded).
        assert_eq!(srgb_encode(0.0), 0.0);
        assert_eq!(srgb_encode(1.0), 1.0);
        assert_eq!(srgb_decode(1.0), 1.0);
        assert!((srgb_encode(0.5) - 0.735_356_983_052_449).abs() < 1e-12);
        assert!((srgb_decode(0.735_356_983_052_449) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn srgb_round_trips_and_is_monotone() {
        let t = Transfer::Srgb;
        let mut last = -1.0;
        for k in 0..=4096 {
            let i = f64::from(k) / 4096.0;
            let v = t.correction(i);
            assert!(v > last || k == 0, "not increasing at {i}");
            last = v;
            assert!((t.response(v) - i).abs() < 1e-12, "{i}");
        }
    }
}
