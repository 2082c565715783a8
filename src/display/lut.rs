//! The video lookup table: quantised level → drive voltage → stored value.
//!
//! As the reference describes it, one table holds both conversions at
//! once: for each level k of each channel it holds the voltage
//! V_k = M⁻¹(I_k / a) that makes the monitor show the level's intensity I_k
//! (logarithmic or linear, module `levels`; M the response curve, module
//! `gamma`), and the integer stored in the file for it,
//! round(V_k·(2^bits − 1)) (round half up), one byte per channel at 8 bits or
//! a 16-bit value at 16.
//!
//! The table is built once per image (a few hundred `libm::pow` calls at 8
//! bits, at most 3·65536 at 16) and is then only indexed: the per-pixel work
//! of the display stage is a level look-up and a table read.
//!
//! What it does not do: choose levels for pixels (module `levels`), dither
//! (module `dither`) or write images (module `display`).

use super::gamma::Transfer;
use super::levels::Levels;

/// One channel's column of the table.
#[derive(Debug, Clone, PartialEq)]
struct Column {
    intensity: Vec<f64>,
    voltage: Vec<f64>,
    code: Vec<u16>,
}

/// The video lookup table of one display: three columns (R, G, B) with the
/// same number of levels.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoLut {
    bit_depth: u32,
    columns: [Column; 3],
}

/// One row of the table: a level and, per channel, its intensity, voltage
/// and stored value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LutRow {
    /// The level k, 0..=n.
    pub level: usize,
    /// I_k per channel (linear, relative to the monitor's white).
    pub intensity: [f64; 3],
    /// The drive voltage V_k per channel, in [0, 1].
    pub voltage: [f64; 3],
    /// The stored value per channel, in 0..=2^bits − 1.
    pub stored: [u16; 3],
}

impl VideoLut {
    /// Builds the table for per-channel `levels`, response curves
    /// `transfer` and maximum intensities `a` (> 0), storing `bit_depth`
    /// (8 or 16) bits per channel. All channels must have the same number
    /// of levels.
    #[must_use]
    pub fn new(levels: &[Levels; 3], transfer: [Transfer; 3], a: [f64; 3], bit_depth: u32) -> Self {
        let max = f64::from(max_code(bit_depth));
        let column = |c: usize| {
            let intensity = levels[c].values().to_vec();
            let voltage: Vec<f64> = intensity
                .iter()
                .map(|&i| {
                    let rel = if a[c] == 1.0 { i } else { i / a[c] };
                    transfer[c].correction(rel)
                })
                .collect();
            // V ∈ [0, 1], so V·max + ½ is in [½, max + ½]: the cast is the
            // floor, and the result fits.
            let code = voltage.iter().map(|&v| (v * max + 0.5) as u16).collect();
            Column {
                intensity,
                voltage,
                code,
            }
        };
        VideoLut {
            bit_depth,
            columns: [column(0), column(1), column(2)],
        }
    }

    /// Bits per stored value: 8 or 16.
    #[must_use]
    pub fn bit_depth(&self) -> u32 {
        self.bit_depth
    }

    /// The largest stored value, 2^bits − 1.
    #[must_use]
    pub fn max_code(&self) -> u32 {
        max_code(self.bit_depth)
    }

    /// The number of levels, n + 1.
    #[must_use]
    pub fn len(&self) -> usize {
        self.columns[0].code.len()
    }

    /// Always false: a table has at least two levels.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The stored value of level `level` of channel `channel` (0 = R).
    #[inline]
    #[must_use]
    pub fn code(&self, channel: usize, level: usize) -> u16 {
        self.columns[channel].code[level]
    }

    /// The stored values of one channel, indexed by level.
    #[must_use]
    pub fn codes(&self, channel: usize) -> &[u16] {
        &self.columns[channel].code
    }

    /// The drive voltages of one channel, indexed by level.
    #[must_use]
    pub fn voltages(&self, channel: usize) -> &[f64] {
        &self.columns[channel].voltage
    }

    /// The level intensities of one channel, indexed by level.
    #[must_use]
    pub fn intensities(&self, channel: usize) -> &[f64] {
        &self.columns[channel].intensity
    }

    /// Row `level` of the table.
    #[must_use]
    pub fn row(&self, level: usize) -> LutRow {
        let c = &self.columns;
        LutRow {
            level,
            intensity: [0, 1, 2].map(|k| c[k].intensity[level]),
            voltage: [0, 1, 2].map(|k| c[k].voltage[level]),
            stored: [0, 1, 2].map(|k| c[k].code[level]),
        }
    }

    /// All rows, level 0 first.
    pub fn rows(&self) -> impl Iterator<Item = LutRow> + '_ {
        (0..self.len()).map(|k| self.row(k))
    }

    /// Whether the three columns are identical (a grey display).
    #[must_use]
    pub fn is_grey(&self) -> bool {
        self.columns[0] == self.columns[1] && self.columns[1] == self.columns[2]
    }
}

pub(crate) use crate::scene::display_settings::max_code;

#[cfg(test)]
mod tests {
    use super::*;

    fn grey(levels: Levels, t: Transfer, a: f64, bits: u32) -> VideoLut {
        VideoLut::new(
            &[levels.clone(), levels.clone(), levels],
            [t; 3],
            [a; 3],
            bits,
        )
    }

    #[test]
    fn gamma_one_linear_is_the_identity() {
        let lut = grey(Levels::linear(256), Transfer::Power(1.0), 1.0, 8);
        assert_eq!(lut.len(), 256);
        for k in 0..256 {
            assert_eq!(usize::from(lut.code(0, k)), k);
        }
        let lut = grey(Levels::linear(65536), Transfer::Power(1.0), 1.0, 16);
        for k in 0..65536 {
            assert_eq!(usize::from(lut.code(2, k)), k);
        }
        assert!(lut.is_grey());
    }

    #[test]
    fn reference_table_four_levels() {
        // I_0 = 1/8, n = 3, γ = 2.2: V_k = I_k^(1/2.2).
        let lut = grey(Levels::logarithmic(4, 0.125), Transfer::Power(2.2), 1.0, 8);
        let want_v = [0.388_601_6, 0.532_520_5, 0.729_740_1, 1.0];
        for (k, want) in want_v.iter().enumerate() {
            let row = lut.row(k);
            assert!((row.voltage[0] - want).abs() < 1e-6, "{k}: {row:?}");
            assert_eq!(
                u32::from(row.stored[0]),
                (want * 255.0 + 0.5).floor() as u32
            );
        }
        assert_eq!(lut.codes(0), &[99, 136, 186, 255]);
    }

    #[test]
    fn a_scales_and_clamps_the_voltage() {
        // With a = 0.5 the monitor is half as bright: I = 0.5 needs full
        // voltage, and everything above shows at full voltage too.
        let lut = grey(Levels::linear(5), Transfer::Power(1.0), 0.5, 8);
        assert_eq!(lut.codes(0), &[0, 128, 255, 255, 255]);
        let lut = grey(Levels::linear(3), Transfer::Power(2.0), 2.0, 8);
        // V = sqrt(I/2): 0, 0.5, 0.7071.
        assert_eq!(lut.codes(1), &[0, 128, 180]);
    }

    #[test]
    fn per_channel_columns() {
        let levels = [
            Levels::logarithmic(8, 0.01),
            Levels::logarithmic(8, 0.012),
            Levels::logarithmic(8, 0.02),
        ];
        let lut = VideoLut::new(
            &levels,
            [Transfer::Power(2.2), Transfer::Power(2.4), Transfer::Srgb],
            [1.0; 3],
            16,
        );
        assert!(!lut.is_grey());
        assert_eq!(lut.max_code(), 65535);
        assert_eq!(lut.row(7).stored, [65535; 3]);
        assert!(lut.row(0).stored[0] < lut.row(0).stored[2]);
        assert_eq!(lut.rows().count(), 8);
    }
}
