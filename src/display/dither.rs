//! From linear pixels to stored values: plain quantisation, ordered
//! dithering and error diffusion.
//!
//! All three walk the image and, per pixel and channel, pick a level
//! (module `levels`) and read its stored value from the video lookup table
//! (module `lut`). They differ in the threshold that decides between the
//! two levels around a value:
//!
//! - **none**: ½, the nearest level in intensity.
//! - **ordered**: the Bayer matrix entry of the pixel, t = (B(x mod N,
//!   y mod N) + ½)/N², N = 2, 4 or 8, anchored at the image's top-left
//!   pixel. A flat field at position f of a step shows the upper level at
//!   the fraction f of the N² pixels (rounded to 1/N²), in the dispersed
//!   pattern that gives the Bayer matrix its name. All three channels use
//!   the same matrix, so the noise is in brightness, not in colour.
//! - **Floyd–Steinberg** error diffusion: the nearest level, then the
//!   difference (wanted − shown, in linear intensity) is passed on to the
//!   unvisited neighbours with weights 7/16 (ahead), 3/16, 5/16, 1/16 (the
//!   row below). Rows are walked in serpentine order (left to right, then
//!   right to left) to avoid the diagonal "worms" of a raster walk. The
//!   wanted value plus its incoming error is clamped to the displayable
//!   range [I_0, 1] before the level is chosen, so the error stays within a
//!   step and never accumulates in regions the display cannot show (black
//!   below a logarithmic I_0, or clipped highlights). Error pushed past the
//!   image border is dropped. Channels are diffused independently, in f64.
//!
//! Every walk is sequential and fixed, so the output depends only on the
//! pixels: deterministic on every platform and for every thread count.
//!
//! What it does not do: exposure (the renderer applies it, see
//! `display::expose`), level or table construction.

use super::levels::Levels;
use super::lut::VideoLut;

/// The sizes of Bayer matrix offered.
pub use crate::scene::BAYER_SIZES;

/// The N×N Bayer index matrix (entries 0..N², row-major), N a power of two
/// ≥ 2, built by the recursion B_2N = [[4B, 4B+2], [4B+3, 4B+1]].
///
/// ```
/// assert_eq!(scanline::display::bayer_matrix(2), [0, 2, 3, 1]);
/// ```
#[must_use]
pub fn bayer_matrix(size: u32) -> Vec<u32> {
    let mut m = vec![0u32];
    let mut n = 1usize;
    while n < size as usize {
        let mut next = vec![0u32; 4 * n * n];
        for y in 0..n {
            for x in 0..n {
                let b = 4 * m[y * n + x];
                next[y * 2 * n + x] = b;
                next[y * 2 * n + x + n] = b + 2;
                next[(y + n) * 2 * n + x] = b + 3;
                next[(y + n) * 2 * n + x + n] = b + 1;
            }
        }
        m = next;
        n *= 2;
    }
    m
}

/// The thresholds of an ordered dither: (B + ½)/N² per matrix cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Bayer {
    size: usize,
    thresholds: Vec<f64>,
}

impl Bayer {
    /// The thresholds of the `size`×`size` Bayer matrix; `None` unless
    /// `size` is one of [`BAYER_SIZES`].
    #[must_use]
    pub fn new(size: u32) -> Option<Bayer> {
        if !BAYER_SIZES.contains(&size) {
            return None;
        }
        let cells = f64::from(size * size);
        let thresholds = bayer_matrix(size)
            .into_iter()
            .map(|b| (f64::from(b) + 0.5) / cells)
            .collect();
        Some(Bayer {
            size: size as usize,
            thresholds,
        })
    }

    /// N.
    #[must_use]
    pub fn size(&self) -> u32 {
        self.size as u32
    }

    /// The threshold at pixel (x, y).
    #[inline]
    #[must_use]
    pub fn threshold(&self, x: usize, y: usize) -> f64 {
        let m = self.size - 1;
        self.thresholds[(y & m) * self.size + (x & m)]
    }
}

/// The wanted linear intensity of a channel value, clipped to [0, 1]
/// (NaN → 0).
#[inline]
fn wanted(c: f32) -> f64 {
    let v = f64::from(c);
    if v > 0.0 {
        v.min(1.0)
    } else {
        0.0
    }
}

/// Plain quantisation: the nearest level of every channel. `out` holds
/// three stored values per pixel.
pub(crate) fn quantize(color: &[[f32; 3]], levels: &[Levels; 3], lut: &VideoLut, out: &mut [u16]) {
    for (px, o) in color.iter().zip(out.chunks_exact_mut(3)) {
        for c in 0..3 {
            o[c] = lut.code(c, levels[c].level(wanted(px[c]), 0.5));
        }
    }
}

/// Ordered dithering with `bayer`.
pub(crate) fn ordered(
    width: usize,
    color: &[[f32; 3]],
    levels: &[Levels; 3],
    lut: &VideoLut,
    bayer: &Bayer,
    out: &mut [u16],
) {
    if width == 0 {
        return;
    }
    let rows = color
        .chunks_exact(width)
        .zip(out.chunks_exact_mut(3 * width));
    for (y, (row, orow)) in rows.enumerate() {
        for (x, (px, o)) in row.iter().zip(orow.chunks_exact_mut(3)).enumerate() {
            let t = bayer.threshold(x, y);
            for c in 0..3 {
                o[c] = lut.code(c, levels[c].level(wanted(px[c]), t));
            }
        }
    }
}

/// Floyd–Steinberg error diffusion, serpentine.
pub(crate) fn floyd_steinberg(
    width: usize,
    color: &[[f32; 3]],
    levels: &[Levels; 3],
    lut: &VideoLut,
    out: &mut [u16],
) {
    if width == 0 {
        return;
    }
    // Errors for this row and the next, with one cell of padding either
    // side so the border cases need no tests (what lands there is dropped).
    let mut here = vec![[0.0f64; 3]; width + 2];
    let mut below = vec![[0.0f64; 3]; width + 2];
    let lo = [levels[0].min(), levels[1].min(), levels[2].min()];
    let rows = color
        .chunks_exact(width)
        .zip(out.chunks_exact_mut(3 * width));
    for (y, (row, orow)) in rows.enumerate() {
        let forward = y % 2 == 0;
        for i in 0..width {
            let x = if forward { i } else { width - 1 - i };
            // Padded indices of this pixel, the one ahead and the one behind.
            let (p, ahead, behind) = if forward {
                (x + 1, x + 2, x)
            } else {
                (x + 1, x, x + 2)
            };
            for c in 0..3 {
                let u = (wanted(row[x][c]) + here[p][c]).clamp(lo[c], 1.0);
                let k = levels[c].level(u, 0.5);
                orow[3 * x + c] = lut.code(c, k);
                let e = u - levels[c].values()[k];
                here[ahead][c] += e * (7.0 / 16.0);
                below[behind][c] += e * (3.0 / 16.0);
                below[p][c] += e * (5.0 / 16.0);
                below[ahead][c] += e * (1.0 / 16.0);
            }
        }
        std::mem::swap(&mut here, &mut below);
        below.fill([0.0; 3]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bayer_matrices() {
        assert_eq!(bayer_matrix(2), [0, 2, 3, 1]);
        assert_eq!(
            bayer_matrix(4),
            [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5]
        );
        for n in BAYER_SIZES {
            let mut m = bayer_matrix(n);
            assert_eq!(m.len(), (n * n) as usize);
            m.sort_unstable();
            assert!(m.iter().enumerate().all(|(i, &v)| i as u32 == v));
        }
        assert!(Bayer::new(3).is_none());
        assert!(Bayer::new(16).is_none());
        let b = Bayer::new(2).unwrap();
        assert_eq!(b.threshold(0, 0), 0.125);
        assert_eq!(b.threshold(1, 0), 0.625);
        assert_eq!(b.threshold(0, 1), 0.875);
        assert_eq!(b.threshold(3, 3), 0.375);
    }

    #[test]
    fn serpentine_diffusion_of_one_row_keeps_the_sum() {
        // One row, 4 linear levels: every error goes ahead (7/16) or off
        // the image (the rest), so the row's mean is close to the input.
        let levels = [Levels::linear(4), Levels::linear(4), Levels::linear(4)];
        let lut = VideoLut::new(
            &levels,
            [super::super::Transfer::Power(1.0); 3],
            [1.0; 3],
            8,
        );
        let color = vec![[0.5f32; 3]; 64];
        let mut out = vec![0u16; 64 * 3];
        floyd_steinberg(64, &color, &levels, &lut, &mut out);
        let mean: f64 = out
            .iter()
            .step_by(3)
            .map(|&v| f64::from(v) / 255.0)
            .sum::<f64>()
            / 64.0;
        assert!((mean - 0.5).abs() < 0.05, "{mean}");
        // Both neighbouring levels are used.
        assert!(out.contains(&85) && out.contains(&170), "{out:?}");
    }
}
