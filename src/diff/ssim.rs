//! Mean SSIM of two images' luma, with Wang et al.'s Gaussian window.
//!
//! ```text
//! Y  = (0.299·R + 0.587·G + 0.114·B) · A/max      (Rec. 601 luma of the
//!                                                  colour over black)
//! window: 11×11 Gaussian, σ = 1.5, normalised; placed at every position
//!         where it lies wholly inside the image ("valid"), as in the
//!         reference implementation of Wang, Bovik, Sheikh and Simoncelli
//!         (2004); an image narrower or shorter than 11 pixels gets a window
//!         of its own width or height on that axis (same σ, renormalised)
//! SSIM = ((2μaμb + C1)(2σab + C2)) / ((μa² + μb² + C1)(σa² + σb² + C2)),
//!         C1 = (0.01·L)², C2 = (0.03·L)², L = 255 or 65535
//! mean over the windows whose centre pixel is compared
//! ```
//!
//! Ignored pixels take image A's value in B, so they count as equal where
//! windows overlap them, and windows centred on one are left out of the
//! mean (if every window is, SSIM is 1). Sums run in a fixed order (per
//! row left to right, rows top to bottom), whatever the thread count, so
//! the result is deterministic; identical images give exactly 1. The
//! Gaussian weights go through `libm::exp`.
//!
//! It does not compute colour SSIM, multi-scale SSIM or a SSIM map image.

use super::pass::Sample;
use super::Image;

/// Side of the Gaussian window in pixels.
pub const SSIM_WINDOW: usize = 11;
/// Standard deviation of the Gaussian window in pixels.
pub const SSIM_SIGMA: f64 = 1.5;
/// K1 of the stabilising constant C1 = (K1·L)².
const K1: f64 = 0.01;
/// K2 of the stabilising constant C2 = (K2·L)².
const K2: f64 = 0.03;

/// Output rows per band (each band filters its rows plus the window
/// height minus one).
const BAND_ROWS: usize = 64;

/// Normalised Gaussian weights of a window of `n` taps.
fn gaussian(n: usize) -> Vec<f64> {
    let c = (n as f64 - 1.0) / 2.0;
    let raw: Vec<f64> = (0..n)
        .map(|i| {
            let d = i as f64 - c;
            libm::exp(-(d * d) / (2.0 * SSIM_SIGMA * SSIM_SIGMA))
        })
        .collect();
    let sum: f64 = raw.iter().sum();
    raw.iter().map(|w| w / sum).collect()
}

/// The luma plane of one image, at its compared depth.
fn luma<S: Sample>(px: &[[S; 4]], max: f64) -> Vec<f64> {
    px.iter()
        .map(|p| {
            let [r, g, b, a] = p.map(|v| f64::from(v.level()));
            (0.299 * r + 0.587 * g + 0.114 * b) * (a / max)
        })
        .collect()
}

/// The two luma planes (B with ignored pixels replaced by A's) and L.
fn planes(a: &Image, b: &Image, considered: Option<&[bool]>) -> (Vec<f64>, Vec<f64>, f64) {
    let (ya, mut yb, max) = match (a.rgba16(), b.rgba16()) {
        (None, None) => (luma(a.rgba8(), 255.0), luma(b.rgba8(), 255.0), 255.0),
        _ => {
            let (a16, b16) = (a.to_rgba16(), b.to_rgba16());
            (luma(&a16, 65535.0), luma(&b16, 65535.0), 65535.0)
        }
    };
    if let Some(c) = considered {
        for ((vb, va), keep) in yb.iter_mut().zip(&ya).zip(c) {
            if !keep {
                *vb = *va;
            }
        }
    }
    (ya, yb, max)
}

/// Mean SSIM of two images of equal size; `considered` marks the compared
/// pixels (`None`: all).
pub(crate) fn mean_ssim(a: &Image, b: &Image, considered: Option<&[bool]>) -> f64 {
    let (w, h) = (a.width() as usize, a.height() as usize);
    let (ya, yb, l) = planes(a, b, considered);
    let kx = SSIM_WINDOW.min(w);
    let ky = SSIM_WINDOW.min(h);
    let (wx, wy) = (gaussian(kx), gaussian(ky));
    let (nx, ny) = (w - kx + 1, h - ky + 1);
    let consts = Consts {
        c1: (K1 * l) * (K1 * l),
        c2: (K2 * l) * (K2 * l),
    };
    let job = Job {
        ya: &ya,
        yb: &yb,
        w,
        kx,
        ky,
        wx: &wx,
        wy: &wy,
        nx,
        considered,
        consts,
    };

    let bands = ny.div_ceil(BAND_ROWS);
    let threads = if w * h < 1 << 16 {
        1
    } else {
        std::thread::available_parallelism()
            .map_or(1, std::num::NonZeroUsize::get)
            .clamp(1, 16)
            .min(bands)
    };
    // Per band: (Σ SSIM per output row, windows counted).
    let per_band: Vec<(Vec<f64>, u64)> = if threads <= 1 {
        (0..bands).map(|b| job.band(b, ny)).collect()
    } else {
        let per_thread = bands.div_ceil(threads);
        std::thread::scope(|s| {
            let job = &job;
            let handles: Vec<_> = (0..threads)
                .map(|t| {
                    s.spawn(move || {
                        let first = (t * per_thread).min(bands);
                        let last = ((t + 1) * per_thread).min(bands);
                        (first..last).map(|b| job.band(b, ny)).collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| match h.join() {
                    Ok(v) => v,
                    Err(panic) => std::panic::resume_unwind(panic),
                })
                .collect()
        })
    };
    let mut sum = 0.0;
    let mut count = 0u64;
    for (rows, n) in &per_band {
        for r in rows {
            sum += r;
        }
        count += n;
    }
    if count == 0 {
        1.0
    } else {
        sum / count as f64
    }
}

#[derive(Clone, Copy)]
struct Consts {
    c1: f64,
    c2: f64,
}

/// The read-only state of the computation.
struct Job<'a> {
    ya: &'a [f64],
    yb: &'a [f64],
    w: usize,
    kx: usize,
    ky: usize,
    wx: &'a [f64],
    wy: &'a [f64],
    nx: usize,
    considered: Option<&'a [bool]>,
    consts: Consts,
}

impl Job<'_> {
    /// Output rows `band·BAND_ROWS ..` (at most BAND_ROWS, below `ny`):
    /// the sum of SSIM per row and the number of windows counted.
    fn band(&self, band: usize, ny: usize) -> (Vec<f64>, u64) {
        let y_first = band * BAND_ROWS;
        let y_last = (y_first + BAND_ROWS).min(ny);
        let in_rows = y_last - y_first + self.ky - 1;
        let nx = self.nx;
        // Horizontally filtered rows: μa, μb, E[a²], E[b²], E[ab].
        let mut hf = vec![[0.0f64; 5]; in_rows * nx];
        for r in 0..in_rows {
            let y = y_first + r;
            let (ra, rb) = (
                &self.ya[y * self.w..(y + 1) * self.w],
                &self.yb[y * self.w..(y + 1) * self.w],
            );
            let out = &mut hf[r * nx..(r + 1) * nx];
            for (x0, o) in out.iter_mut().enumerate() {
                let mut s = [0.0f64; 5];
                for (i, &wt) in self.wx.iter().enumerate() {
                    let (va, vb) = (ra[x0 + i], rb[x0 + i]);
                    s[0] += wt * va;
                    s[1] += wt * vb;
                    s[2] += wt * (va * va);
                    s[3] += wt * (vb * vb);
                    s[4] += wt * (va * vb);
                }
                *o = s;
            }
        }
        let (cx, cy) = (self.kx / 2, self.ky / 2);
        let Consts { c1, c2 } = self.consts;
        let mut rows = Vec::with_capacity(y_last - y_first);
        let mut count = 0u64;
        for y0 in y_first..y_last {
            let r0 = y0 - y_first;
            let mut row_sum = 0.0;
            for x0 in 0..nx {
                if let Some(c) = self.considered {
                    if !c[(y0 + cy) * self.w + x0 + cx] {
                        continue;
                    }
                }
                let mut s = [0.0f64; 5];
                for (j, &wt) in self.wy.iter().enumerate() {
                    let v = &hf[(r0 + j) * nx + x0];
                    for k in 0..5 {
                        s[k] += wt * v[k];
                    }
                }
                let (ma, mb) = (s[0], s[1]);
                let va = s[2] - ma * ma;
                let vb = s[3] - mb * mb;
                let cov = s[4] - ma * mb;
                let num = (2.0 * ma * mb + c1) * (2.0 * cov + c2);
                let den = (ma * ma + mb * mb + c1) * (va + vb + c2);
                row_sum += num / den;
                count += 1;
            }
            rows.push(row_sum);
        }
        (rows, count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diff::image::grey as img;

    #[test]
    fn weights() {
        let g = gaussian(11);
        assert!((g.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!(g[5] > g[4] && g[4] == g[6] && g[0] == g[10]);
        assert!((g[4] / g[5] - libm::exp(-1.0 / 4.5)).abs() < 1e-15);
        assert_eq!(gaussian(1), vec![1.0]);
    }

    #[test]
    fn identical_is_exactly_one() {
        let a = img(40, 30, |x, y| ((x * 37 + y * 11) % 256) as u8);
        assert_eq!(mean_ssim(&a, &a, None), 1.0);
        let small = img(3, 2, |x, y| (x * 50 + y * 7) as u8);
        assert_eq!(mean_ssim(&small, &small, None), 1.0);
        // Big enough for several bands and threads.
        let big = img(300, 400, |x, y| ((x ^ y) % 256) as u8);
        assert_eq!(mean_ssim(&big, &big, None), 1.0);
    }

    #[test]
    fn differences_lower_it_and_threads_do_not_matter() {
        let a = img(300, 400, |x, y| ((x * 3 + y * 5) % 256) as u8);
        let b = img(300, 400, |x, y| ((x * 3 + y * 5 + (x * y) % 7) % 256) as u8);
        let s = mean_ssim(&a, &b, None);
        assert!(s < 1.0 && s > 0.0, "{s}");
        // Symmetric.
        assert_eq!(s, mean_ssim(&b, &a, None));
        // Constant images: SSIM of two flat images is the luminance term.
        let (p, q) = (img(20, 20, |_, _| 100), img(20, 20, |_, _| 110));
        let (c1, l) = ((0.01f64 * 255.0) * (0.01 * 255.0), |v: f64| {
            0.299 * v + 0.587 * v + 0.114 * v
        });
        let (ma, mb) = (l(100.0), l(110.0));
        let expected = (2.0 * ma * mb + c1) / (ma * ma + mb * mb + c1);
        assert!((mean_ssim(&p, &q, None) - expected).abs() < 1e-12);
    }

    #[test]
    fn ignored_pixels_count_as_equal() {
        let a = img(30, 30, |x, y| ((x * 9 + y * 4) % 256) as u8);
        let b = img(30, 30, |x, y| {
            if x < 5 {
                0
            } else {
                ((x * 9 + y * 4) % 256) as u8
            }
        });
        assert!(mean_ssim(&a, &b, None) < 1.0);
        let keep: Vec<bool> = (0..900).map(|i| i % 30 >= 5).collect();
        assert_eq!(mean_ssim(&a, &b, Some(&keep)), 1.0);
        // Nothing compared: 1.
        assert_eq!(mean_ssim(&a, &b, Some(&[false; 900])), 1.0);
    }
}
