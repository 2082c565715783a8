//! Colours given by their spectrum: a single wavelength, a line spectrum
//! (a lamp's emission lines) or a sampled curve, converted once, when
//! the scene is read, to the linear RGB the renderer works in.
//!
//! ```text
//!  spectrum S(λ)                    a line: S = δ(λ − λ₀); lines: Σ p_i·δ(λ − λ_i);
//!     │                             sampled: linear between the points, 0 outside
//!     ▼
//!  X, Y, Z = Σ S(λ)·(x̄, ȳ, z̄)(λ)    the CIE 1931 2° observer, 1 nm steps,
//!     │                             360..=830 nm (table in `cie1931`)
//!     ▼
//!  R, G, B = M·(X, Y, Z)            M: XYZ → linear sRGB (IEC 61966-2-1)
//!     │
//!     ▼
//!  ÷ (R, G, B) of the flat spectrum  per channel: S(λ) = 1 gives R = G = B = 1
//!     │
//!     ▼
//!  negative components → 0          out of gamut (spectral colours are more
//!     │                             saturated than the sRGB primaries)
//!     ▼
//!  emitter:     × scale / Y         Y = 0.2126·R + 0.7152·G + 0.0722·B, so the
//!                                   colour's luminance is `scale`
//!  reflectance: × scale             a sampled curve keeps its level (flat 1 →
//!                                   (1, 1, 1)); a line or line spectrum, which
//!                                   has no level, is set so that its largest
//!                                   channel is `scale`
//! ```
//!
//! The normalisation by the flat spectrum makes the equal-energy
//! spectrum white: that is what the renderer's "white light" (1, 1, 1)
//! means. A line between two rows of the table takes the colour-matching
//! functions interpolated linearly; a sampled curve is evaluated at every
//! whole nanometre. Sums run in a fixed order in f64: the same bits
//! everywhere.
//!
//! What it does not do: read the file format (module `parse`, which
//! checks the wavelengths and values and locates errors), or render
//! spectrally: after this stage a colour is three numbers like any other.

mod cie1931;

use glam::DVec3;

use cie1931::{CIE1931, FIRST_NM, LAST_NM};

/// The shortest wavelength a colour may name, nm.
pub const MIN_NM: f64 = FIRST_NM as f64;

/// The longest wavelength a colour may name, nm.
pub const MAX_NM: f64 = LAST_NM as f64;

/// XYZ → linear sRGB (IEC 61966-2-1, the D65 primaries), by rows.
pub const XYZ_TO_SRGB: [[f64; 3]; 3] = [
    [3.2406, -1.5372, -0.4986],
    [-0.9689, 1.8758, 0.0415],
    [0.0557, -0.2040, 1.0570],
];

/// The luminance Y of linear sRGB: the second row of its RGB → XYZ matrix.
pub const LUMINANCE: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// A spectrum, as the scene file gives it.
#[derive(Debug, Clone, PartialEq)]
pub enum Spectrum {
    /// One line at this wavelength, nm (`{ wavelength = 589.0 }`).
    Line(f64),
    /// Lines `(nm, power)` (`{ lines = [[nm, power], …] }`).
    Lines(Vec<(f64, f64)>),
    /// A curve sampled at `(nm, value)`, nm increasing, linear between the
    /// points and 0 outside them (`{ spectrum = [[nm, value], …] }`).
    Sampled(Vec<(f64, f64)>),
}

/// What a colour is the colour of, which decides its level.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Light: a light's intensity, the ambient light, the background.
    /// Scaled so that its luminance Y is the `scale`.
    Emitter,
    /// A material's `diffuse_color` or `specular_color`: a sampled curve
    /// keeps its level; a line has its largest channel at `scale`.
    Reflectance,
}

/// The colour-matching functions x̄, ȳ, z̄ at `nm` (in `MIN_NM..=MAX_NM`),
/// linear between the table's whole nanometres; 0 outside the table.
#[must_use]
pub fn cmf(nm: f64) -> DVec3 {
    if !(MIN_NM..=MAX_NM).contains(&nm) {
        return DVec3::ZERO;
    }
    let at = nm - MIN_NM;
    let k = (at as usize).min(CIE1931.len() - 1);
    let t = at - k as f64;
    let a = DVec3::from_array(CIE1931[k]);
    if t == 0.0 || k + 1 == CIE1931.len() {
        return a;
    }
    let b = DVec3::from_array(CIE1931[k + 1]);
    a + (b - a) * t
}

/// The value of a sampled curve at `nm`: linear between its points, 0
/// outside them.
fn sampled_at(points: &[(f64, f64)], nm: f64) -> f64 {
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return 0.0;
    };
    if nm < first.0 || nm > last.0 {
        return 0.0;
    }
    for w in points.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if nm <= x1 {
            if x1 <= x0 {
                return y1;
            }
            return y0 + (y1 - y0) * ((nm - x0) / (x1 - x0));
        }
    }
    last.1
}

/// The tristimulus values X, Y, Z of a spectrum (1 nm steps).
#[must_use]
pub fn xyz(s: &Spectrum) -> DVec3 {
    match s {
        Spectrum::Line(nm) => cmf(*nm),
        Spectrum::Lines(lines) => lines
            .iter()
            .fold(DVec3::ZERO, |acc, &(nm, p)| acc + cmf(nm) * p),
        Spectrum::Sampled(points) => {
            CIE1931
                .iter()
                .enumerate()
                .fold(DVec3::ZERO, |acc, (k, row)| {
                    let v = sampled_at(points, MIN_NM + k as f64);
                    acc + DVec3::from_array(*row) * v
                })
        }
    }
}

/// The tristimulus values of the flat (equal-energy) spectrum, S(λ) = 1
/// from 360 to 830 nm.
#[must_use]
pub fn flat_xyz() -> DVec3 {
    CIE1931
        .iter()
        .fold(DVec3::ZERO, |acc, row| acc + DVec3::from_array(*row))
}

/// Linear sRGB of XYZ, by [`XYZ_TO_SRGB`] (may be negative: out of gamut).
#[must_use]
pub fn xyz_to_srgb(c: DVec3) -> DVec3 {
    let m = XYZ_TO_SRGB;
    let row = |r: [f64; 3]| r[0] * c.x + r[1] * c.y + r[2] * c.z;
    DVec3::new(row(m[0]), row(m[1]), row(m[2]))
}

/// The spectrum's RGB normalised per channel so that the flat spectrum is
/// (1, 1, 1), negative components set to 0; before any scaling.
#[must_use]
pub fn balanced_rgb(s: &Spectrum) -> DVec3 {
    let white = xyz_to_srgb(flat_xyz());
    (xyz_to_srgb(xyz(s)) / white).max(DVec3::ZERO)
}

/// The luminance Y of a linear RGB colour ([`LUMINANCE`]).
#[must_use]
pub fn luminance(c: DVec3) -> f64 {
    LUMINANCE[0] * c.x + LUMINANCE[1] * c.y + LUMINANCE[2] * c.z
}

/// The linear RGB of a spectrum in a role, times `scale` as the role
/// says (see the module docs). `Err` with a message when the colour has
/// no level to scale: an emitter with luminance 0 after conversion, or a
/// line reflectance with every channel 0.
///
/// ```
/// use scanline::scene::spectrum::{linear_rgb, Role, Spectrum};
/// let sodium = linear_rgb(&Spectrum::Line(589.0), 1.0, Role::Emitter).unwrap();
/// assert!(sodium.x > sodium.y && sodium.y > sodium.z); // orange
/// let flat = Spectrum::Sampled(vec![(360.0, 1.0), (830.0, 1.0)]);
/// assert_eq!(linear_rgb(&flat, 1.0, Role::Reflectance).unwrap(), glam::DVec3::ONE);
/// ```
pub fn linear_rgb(s: &Spectrum, scale: f64, role: Role) -> Result<DVec3, String> {
    let c = balanced_rgb(s);
    match (role, s) {
        (Role::Emitter, _) => {
            let y = luminance(c);
            if y > 0.0 && y.is_finite() {
                Ok(c * (scale / y))
            } else {
                Err("gives no visible light (luminance 0 after conversion to RGB)".into())
            }
        }
        (Role::Reflectance, Spectrum::Sampled(_)) => Ok(c * scale),
        (Role::Reflectance, _) => {
            let top = c.max_element();
            if top > 0.0 && top.is_finite() {
                Ok(c * (scale / top))
            } else {
                Err("gives no colour (every channel 0 after conversion to RGB)".into())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_the_cie_observer() {
        // Spot values of the CIE 1931 2° observer (CIE 15:2004, table T.4,
        // independent of the copied table): ȳ(555) = 1, x̄(600) = 1.0622,
        // z̄(450) = 1.7721 (rounded to 4 digits there).
        assert_eq!(cmf(555.0).y, 1.0);
        assert!((cmf(600.0).x - 1.0622).abs() < 5e-5);
        assert!((cmf(450.0).z - 1.7721).abs() < 5e-5);
        assert_eq!(CIE1931.len() as u32, LAST_NM - FIRST_NM + 1);
        // Halfway between two rows: their mean.
        let m = (cmf(555.0) + cmf(556.0)) * 0.5;
        assert!((cmf(555.5) - m).abs().max_element() < 1e-15);
        assert_eq!(cmf(359.9), DVec3::ZERO);
        assert_eq!(cmf(830.0), DVec3::from_array(CIE1931[470]));
    }

    #[test]
    fn the_matrix_takes_d65_to_white() {
        // D65's XYZ (0.95047, 1, 1.08883) is sRGB's white (1, 1, 1) within
        // the matrix's 4 digits.
        let c = xyz_to_srgb(DVec3::new(0.95047, 1.0, 1.08883));
        assert!((c - DVec3::ONE).abs().max_element() < 2e-3, "{c}");
    }

    #[test]
    fn sampled_curves_are_linear_between_points() {
        let p = [(400.0, 0.0), (500.0, 1.0), (600.0, 0.5)];
        assert_eq!(sampled_at(&p, 450.0), 0.5);
        assert_eq!(sampled_at(&p, 550.0), 0.75);
        assert_eq!(sampled_at(&p, 399.0), 0.0);
        assert_eq!(sampled_at(&p, 601.0), 0.0);
        assert_eq!(sampled_at(&p, 600.0), 0.5);
    }

    #[test]
    fn flat_is_white_and_emitters_have_their_luminance() {
        let flat = Spectrum::Sampled(vec![(360.0, 1.0), (830.0, 1.0)]);
        assert_eq!(balanced_rgb(&flat), DVec3::ONE);
        let e = linear_rgb(&flat, 2.0, Role::Emitter).unwrap();
        assert!((e - DVec3::splat(2.0)).abs().max_element() < 1e-12, "{e}");
        for nm in [380.0, 450.0, 520.0, 589.0, 700.0, 780.0] {
            let c = linear_rgb(&Spectrum::Line(nm), 3.0, Role::Emitter).unwrap();
            assert!((luminance(c) - 3.0).abs() < 1e-12, "{nm}: {c}");
            assert!(c.min_element() >= 0.0, "{nm}: {c}");
            let r = linear_rgb(&Spectrum::Line(nm), 0.5, Role::Reflectance).unwrap();
            assert!((r.max_element() - 0.5).abs() < 1e-15, "{nm}: {r}");
        }
    }
}
