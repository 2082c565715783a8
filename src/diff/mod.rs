//! Image comparison: metrics, tolerances, verdicts and diff images.
//!
//! ```text
//! PNG ─ Image::load_png (8/16-bit, grey/RGB/RGBA/palette → RGBA, as pngjs)
//!   │
//!   ├─ metrics(): one pass (module `pass`)
//!   │     pixelmatch-compatible count (module `pixelmatch`), changed pixels,
//!   │     max |Δ| per channel, MAE, RMSE, PSNR — exact integer sums;
//!   │     clusters and the densest window of the failing pixels when the
//!   │     tolerance asks (module `speckle`); FLIP when it limits FLIP
//!   ├─ ssim(): mean SSIM of the luma (module `ssim`)
//!   ├─ flip(): the FLIP (LDR) error map (module `flip`), drawn with magma
//!   │     (module `magma`)
//!   ├─ Comparison: metrics + Tolerance → rules → pass/fail, text, JSON
//!   │     (modules `tolerance`, `verdict`)
//!   ├─ compare_parts(): each region of the image under its own tolerance
//!   │     (module `parts`)
//!   └─ diff_image() / heatmap_image(): tiny-skia compositing (module `draw`)
//! ```
//!
//! A is the expected (reference) image, B the actual (test) one; only FLIP
//! is asymmetric (A is FLIP's reference).
//!
//! # The metrics, exactly, with their units
//!
//! - `diff_pixels` (pixels): pixelmatch 7.1's count on the 8-bit RGBA
//!   pixels with the tolerance's threshold (default 0.1, a YIQ distance
//!   threshold in [0, 1]) and anti-aliasing rule (see module `pixelmatch`):
//!   on the same pair and threshold it equals what `pixelmatch` reports,
//!   ignored pixels aside. `aa_pixels` are those over the threshold that
//!   pixelmatch takes for anti-aliasing and does not count (counted anyway
//!   with `include_aa`).
//! - `changed_pixels` (pixels): pixels with any channel different at all.
//! - Levels are those of the compared bit depth: 16 bits (levels of 65535)
//!   if either image is 16-bit (an 8-bit image's samples then scale
//!   exactly, ·257), else 8 (levels of 255).
//! - `max_delta` (levels): the largest |A − B| per channel R, G, B, A.
//! - MAE = Σ|Δ| / (N·c) and RMSE = √(ΣΔ² / (N·c)) in levels, over the N
//!   compared pixels and c channels: R, G, B, and A too when either image
//!   has a pixel that is not fully opaque (colours are straight, not
//!   premultiplied). PSNR = 10·log₁₀(L² / MSE) dB with L = 255 or 65535,
//!   and +∞ when nothing differs ([`Metrics::psnr`] is then
//!   `f64::INFINITY`; text output says `∞`, JSON `null` with
//!   `"psnr_infinite": true`).
//! - SSIM (unitless, 1 = identical): mean SSIM of the Rec. 601 luma (colour
//!   over black), 11×11 Gaussian window with σ = 1.5 at every position it
//!   fits, C1 = (0.01·L)², C2 = (0.03·L)² (Wang et al. 2004); see module
//!   `ssim`.
//! - FLIP (FLIP units, each pixel in [0, 1], 0 = identical): NVIDIA's
//!   perceptual error of B against the reference A for LDR sRGB images,
//!   at [`DEFAULT_PPD`] (≈ 67.02) pixels per degree unless the tolerance
//!   says otherwise; the mean, the 95th percentile and the maximum over the
//!   compared pixels. Colours are taken over black; see module `flip`.
//!
//! # Tolerance and verdict
//!
//! A pixel *fails* when pixelmatch counts it different, or (with
//! `max_delta`) one of its channels differs by more than `max_delta`
//! levels. With `min_cluster` N, a failing pixel *counts* only if it
//! belongs to an 8-connected cluster of at least N failing pixels (else
//! every failing pixel counts). The comparison fails when more pixels count
//! than `fail_over` allows (default 0), when `max_density` is set and some
//! W×W window has a larger percentage of counted pixels, or when a FLIP
//! limit is exceeded; [`Comparison::decided_by`] names the rule that
//! decided (module `verdict`). [`Tolerance::DEFAULT`] is pixelmatch's
//! view (threshold 0.1, no `max_delta`); [`Tolerance::EXACT`] adds
//! `max_delta = 0`, so any changed sample fails.
//!
//! # Ignoring pixels
//!
//! [`Ignore`] regions (`x,y,w,h`) and a mask image (black or fully
//! transparent mask pixels are ignored, all others compared) take pixels
//! out of every count and mean. The anti-aliasing detector still sees them
//! as neighbours, as pixelmatch would; SSIM and FLIP see A's pixel in B.
//!
//! Every transcendental (√, log₁₀, exp, pow) goes through `libm`, and every
//! sum runs in a fixed order, so the numbers are the same on every machine
//! and thread count. What this module does not do: HDR FLIP, CIEDE2000,
//! alignment, or resizing.

#[cfg(feature = "overlay")]
mod draw;
mod flip;
mod image;
mod json;
mod magma;
mod parts;
mod pass;
mod pixelmatch;
mod speckle;
mod ssim;
mod tolerance;
mod verdict;

#[cfg(feature = "overlay")]
pub use self::draw::{diff_image, heatmap_image};
pub use self::flip::{FlipStats, DEFAULT_PPD};
pub use self::image::{BitDepth, Image};
pub use self::magma::magma;
#[cfg(feature = "png")]
pub use self::magma::magma_image;
#[cfg(feature = "overlay")]
pub use self::parts::parts_diff_image;
pub use self::parts::{compare_parts, Area, Part, PartComparison, PartsComparison};
pub use self::speckle::Density;
pub use self::ssim::{SSIM_SIGMA, SSIM_WINDOW};
pub use self::tolerance::{DensityLimit, FailOver, Tolerance};
pub use self::verdict::{Comparison, Rule, RuleCheck};

#[cfg(feature = "png")]
use std::path::Path;

use crate::error::{Error, Location, Result};

/// A rectangle of pixels: `x, y` its top left, `width × height` its size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels, ≥ 1.
    pub width: u32,
    /// Height in pixels, ≥ 1.
    pub height: u32,
}

impl std::str::FromStr for Region {
    type Err = Error;

    /// Parses `x,y,w,h` (non-negative integers, w and h ≥ 1).
    fn from_str(s: &str) -> Result<Region> {
        let bad = |m: String| Error::input(Location::default().field("region"), m);
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if parts.len() != 4 {
            return Err(bad(format!("expected x,y,w,h (four integers), got {s:?}")));
        }
        let mut v = [0u32; 4];
        for (slot, p) in v.iter_mut().zip(&parts) {
            *slot = p
                .parse()
                .map_err(|_| bad(format!("{p:?} is not a non-negative integer in {s:?}")))?;
        }
        if v[2] == 0 || v[3] == 0 {
            return Err(bad(format!("width and height must be at least 1 in {s:?}")));
        }
        Ok(Region {
            x: v[0],
            y: v[1],
            width: v[2],
            height: v[3],
        })
    }
}

impl std::fmt::Display for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.x, self.y, self.width, self.height)
    }
}

/// A mask: which pixels are compared.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mask {
    width: u32,
    height: u32,
    keep: Vec<bool>,
}

impl Mask {
    /// From an image: pixels that are black (R = G = B = 0) or fully
    /// transparent are ignored, all others compared.
    #[must_use]
    pub fn from_image(image: &Image) -> Mask {
        let keep = match image.rgba16() {
            Some(px) => px
                .iter()
                .map(|p| p[3] != 0 && (p[0] | p[1] | p[2]) != 0)
                .collect(),
            None => image
                .rgba8()
                .iter()
                .map(|p| p[3] != 0 && (p[0] | p[1] | p[2]) != 0)
                .collect(),
        };
        Mask {
            width: image.width(),
            height: image.height(),
            keep,
        }
    }

    /// Reads a mask PNG.
    #[cfg(feature = "png")]
    pub fn load(path: impl AsRef<Path>) -> Result<Mask> {
        Ok(Mask::from_image(&Image::load_png(path)?))
    }

    /// `(width, height)`.
    #[must_use]
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Whether pixel (x, y) is compared.
    #[must_use]
    pub fn compares(&self, x: u32, y: u32) -> bool {
        x < self.width
            && y < self.height
            && self.keep[y as usize * self.width as usize + x as usize]
    }
}

/// Pixels left out of a comparison.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Ignore {
    /// Regions to ignore. A region partly outside the image is clipped;
    /// one wholly outside is an error. Default none.
    pub regions: Vec<Region>,
    /// Only the pixels the mask marks are compared. Default none.
    pub mask: Option<Mask>,
}

impl Ignore {
    /// Nothing ignored.
    pub const NONE: Ignore = Ignore {
        regions: Vec::new(),
        mask: None,
    };

    /// Per pixel, whether it is compared; `None` when every pixel is.
    pub(crate) fn considered(&self, width: u32, height: u32) -> Result<Option<Vec<bool>>> {
        if self.regions.is_empty() && self.mask.is_none() {
            return Ok(None);
        }
        let mut keep = match &self.mask {
            Some(m) => {
                if m.dimensions() != (width, height) {
                    return Err(Error::input(
                        Location::default().field("mask"),
                        format!(
                            "the mask is {}x{}, the images are {width}x{height}",
                            m.width, m.height
                        ),
                    ));
                }
                m.keep.clone()
            }
            None => vec![true; width as usize * height as usize],
        };
        for r in &self.regions {
            if r.x >= width || r.y >= height {
                return Err(Error::input(
                    Location::default().field("ignore"),
                    format!("region {r} lies outside the {width}x{height} image"),
                ));
            }
            let x1 = r.x.saturating_add(r.width).min(width);
            let y1 = r.y.saturating_add(r.height).min(height);
            for y in r.y..y1 {
                let row = y as usize * width as usize;
                keep[row + r.x as usize..row + x1 as usize].fill(false);
            }
        }
        Ok(Some(keep))
    }
}

/// Everything measured about a pair of images. See the module docs for
/// the exact definitions.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The depth levels are counted in.
    pub bit_depth: BitDepth,
    /// Channels in MAE and RMSE: 3 (RGB) or 4 (with alpha).
    pub channels: u32,
    /// width × height.
    pub pixels: u64,
    /// Pixels not ignored.
    pub compared_pixels: u64,
    /// pixelmatch-compatible count of different pixels.
    pub diff_pixels: u64,
    /// Pixels over the threshold taken for anti-aliasing (not in
    /// `diff_pixels` unless `include_aa`).
    pub aa_pixels: u64,
    /// Pixels with any channel changed.
    pub changed_pixels: u64,
    /// Pixels with a channel over the tolerance's `max_delta` (0 without).
    pub over_max_delta_pixels: u64,
    /// Pixels that fail: pixelmatch-different or over `max_delta`.
    pub failing_pixels: u64,
    /// Failing pixels that count: those in 8-connected clusters of at least
    /// the tolerance's `min_cluster` failing pixels; without `min_cluster`,
    /// all of `failing_pixels`.
    pub counted_pixels: u64,
    /// The clusters of failing pixels, measured with `min_cluster`.
    pub clusters: Option<ClusterSummary>,
    /// The densest window of counted pixels, measured with `max_density`.
    pub density: Option<Density>,
    /// Largest |Δ| per channel R, G, B, A, in levels.
    pub max_delta: [u16; 4],
    /// Mean absolute error in levels.
    pub mae: f64,
    /// Root-mean-square error in levels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB; `f64::INFINITY` when nothing
    /// differs.
    pub psnr: f64,
    /// Mean SSIM, if computed.
    pub ssim: Option<f64>,
    /// FLIP mean, 95th percentile and maximum, if computed.
    pub flip: Option<FlipStats>,
}

/// The 8-connected clusters of failing pixels (module `speckle`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClusterSummary {
    /// How many clusters.
    pub count: u64,
    /// The largest cluster's size in pixels (0 if none).
    pub largest: u64,
    /// The smallest `min_cluster` (≥ 1) with which the count rule would
    /// still pass under the same `fail_over`.
    pub tightest_min_cluster: u64,
}

impl Metrics {
    /// The largest |Δ| of any channel.
    #[must_use]
    pub fn max_channel_delta(&self) -> u16 {
        self.max_delta.into_iter().max().unwrap_or(0)
    }

    /// Whether every compared sample is equal.
    #[must_use]
    pub fn identical(&self) -> bool {
        self.changed_pixels == 0
    }
}

/// The error for images of different sizes.
pub(crate) fn size_mismatch(a: &Image, b: &Image) -> Error {
    Error::input(
        Location::default().field("size"),
        format!(
            "the images differ in size: {}x{} and {}x{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        ),
    )
}

/// Counts, maxima, MAE, RMSE and PSNR (no SSIM), and what the tolerance
/// needs besides: clusters and the densest window of the failing pixels
/// (with `min_cluster` / `max_density`), FLIP (with a FLIP limit).
///
/// Errors: images of different sizes, a tolerance out of range, a mask of
/// another size or a region outside the image ([`Error::Input`]).
pub fn metrics(a: &Image, b: &Image, tolerance: &Tolerance, ignore: &Ignore) -> Result<Metrics> {
    if a.dimensions() != b.dimensions() {
        return Err(size_mismatch(a, b));
    }
    tolerance.validate()?;
    let considered = ignore.considered(a.width(), a.height())?;
    let map = tolerance
        .needs_flip()
        .then(|| flip::flip_map(a, b, tolerance.flip_ppd, considered.as_deref()));
    Ok(measure(
        a,
        b,
        tolerance,
        considered.as_deref(),
        map.as_deref(),
    ))
}

/// [`metrics`] of images of equal size under a valid tolerance, over the
/// `considered` pixels, with FLIP statistics from `flip_map` if given.
pub(crate) fn measure(
    a: &Image,
    b: &Image,
    tolerance: &Tolerance,
    considered: Option<&[bool]>,
    flip_map: Option<&[f64]>,
) -> Metrics {
    let mut t = pass::totals(a, b, tolerance, considered, tolerance.needs_positions());
    let pixels = u64::from(a.width()) * u64::from(a.height());
    let compared = considered.map_or(pixels, |c| c.iter().filter(|&&k| k).count() as u64);
    let depth = a.bit_depth().max(b.bit_depth());
    let channels = if a.is_opaque() && b.is_opaque() { 3 } else { 4 };
    let samples = compared as f64 * f64::from(channels);
    let (mae, mse) = if compared == 0 {
        (0.0, 0.0)
    } else {
        (t.sum_abs as f64 / samples, t.sum_sq as f64 / samples)
    };
    let peak = f64::from(depth.max_level());
    let psnr = if t.sum_sq == 0 {
        f64::INFINITY
    } else {
        10.0 * libm::log10(peak * peak / mse)
    };
    let (w, h) = (a.width() as usize, a.height() as usize);
    let mut clusters = None;
    if let Some(n) = tolerance.min_cluster {
        let c = speckle::clusters(&t.failing_at, w);
        let min = u64::from(n);
        let mut k = 0;
        t.failing_at.retain(|_| {
            k += 1;
            c.size_of[k - 1] >= min
        });
        clusters = Some(ClusterSummary {
            count: c.sizes.len() as u64,
            largest: c.sizes.first().copied().unwrap_or(0),
            tightest_min_cluster: c.tightest_min(tolerance.allowed(compared)),
        });
    }
    let counted = if tolerance.min_cluster.is_some() {
        t.failing_at.len() as u64
    } else {
        t.failing
    };
    let density = tolerance
        .max_density
        .map(|d| speckle::densest(&t.failing_at, w, h, d.window as usize));
    Metrics {
        width: a.width(),
        height: a.height(),
        bit_depth: depth,
        channels,
        pixels,
        compared_pixels: compared,
        diff_pixels: t.different,
        aa_pixels: t.antialiased,
        changed_pixels: t.changed,
        over_max_delta_pixels: t.over_max_delta,
        failing_pixels: t.failing,
        counted_pixels: counted,
        clusters,
        density,
        max_delta: t.max.map(|v| u16::try_from(v).unwrap_or(u16::MAX)),
        mae,
        rmse: libm::sqrt(mse),
        psnr,
        ssim: None,
        flip: flip_map.map(|map| flip::stats(map, considered, tolerance.flip_ppd)),
    }
}

/// Mean SSIM of the two images' luma (see module `ssim`).
pub fn ssim(a: &Image, b: &Image, ignore: &Ignore) -> Result<f64> {
    if a.dimensions() != b.dimensions() {
        return Err(size_mismatch(a, b));
    }
    let considered = ignore.considered(a.width(), a.height())?;
    Ok(ssim::mean_ssim(a, b, considered.as_deref()))
}

/// A FLIP error map and its statistics (see module `flip`).
#[derive(Debug, Clone, PartialEq)]
pub struct FlipMap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Per pixel, row-major from the top left: the error in [0, 1].
    pub values: Vec<f64>,
    /// Mean, 95th percentile and maximum over the compared pixels.
    pub stats: FlipStats,
}

/// The FLIP (LDR) error map of test image `b` against reference image `a`
/// at `ppd` pixels per degree ([`DEFAULT_PPD`] is the reference
/// implementation's default).
///
/// Errors: images of different sizes, `ppd` not finite and positive, a
/// mask of another size or a region outside the image.
pub fn flip(a: &Image, b: &Image, ppd: f64, ignore: &Ignore) -> Result<FlipMap> {
    if a.dimensions() != b.dimensions() {
        return Err(size_mismatch(a, b));
    }
    if !flip::valid_ppd(ppd) {
        return Err(Error::input(
            Location::default().field("ppd"),
            format!("must be a positive number of pixels per degree, got {ppd}"),
        ));
    }
    let considered = ignore.considered(a.width(), a.height())?;
    let values = flip::flip_map(a, b, ppd, considered.as_deref());
    let stats = flip::stats(&values, considered.as_deref(), ppd);
    Ok(FlipMap {
        width: a.width(),
        height: a.height(),
        values,
        stats,
    })
}

/// Every metric, SSIM included, judged against the tolerance.
pub fn compare(a: &Image, b: &Image, tolerance: &Tolerance, ignore: &Ignore) -> Result<Comparison> {
    let mut m = metrics(a, b, tolerance, ignore)?;
    m.ssim = Some(ssim(a, b, ignore)?);
    Ok(Comparison::new(m, *tolerance))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diff::image::grey;

    #[test]
    fn identical_images() {
        let a = grey(17, 9, |x, y| (x * 13 + y * 29) as u8);
        let c = compare(&a, &a, &Tolerance::EXACT, &Ignore::NONE).unwrap();
        let m = &c.metrics;
        assert!(c.passed);
        assert_eq!(
            (
                m.diff_pixels,
                m.changed_pixels,
                m.failing_pixels,
                m.aa_pixels
            ),
            (0, 0, 0, 0)
        );
        assert_eq!(m.max_delta, [0; 4]);
        assert_eq!((m.mae, m.rmse), (0.0, 0.0));
        assert_eq!(m.psnr, f64::INFINITY);
        assert_eq!(m.ssim, Some(1.0));
        assert_eq!((m.compared_pixels, m.pixels, m.channels), (153, 153, 3));
        assert!(c.report().contains("PSNR ∞ (identical)"));
        let json = c.to_json(None);
        assert!(
            json.contains(r#""psnr_db":null,"psnr_infinite":true"#),
            "{json}"
        );
        assert!(json.contains(r#""diff_pixels":0,"#));
        assert!(json.contains(r#""ssim":1,"#));
    }

    #[test]
    fn one_level_on_one_pixel() {
        let a = grey(10, 10, |_, _| 100);
        let mut px = a.rgba8().to_vec();
        px[37][1] = 101;
        let b = Image::from_pixels8(10, 10, px);
        let m = metrics(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert_eq!(m.changed_pixels, 1);
        assert_eq!(m.diff_pixels, 0, "one level is far under threshold 0.1");
        assert_eq!(m.max_delta, [0, 1, 0, 0]);
        assert_eq!(m.mae, 1.0 / 300.0);
        assert_eq!(m.rmse, libm::sqrt(1.0 / 300.0));
        assert_eq!(m.psnr, 10.0 * libm::log10(255.0 * 255.0 * 300.0));
        assert!(Comparison::new(m.clone(), Tolerance::DEFAULT).passed);
        let exact = metrics(&a, &b, &Tolerance::EXACT, &Ignore::NONE).unwrap();
        assert_eq!((exact.failing_pixels, exact.over_max_delta_pixels), (1, 1));
        let c = Comparison::new(exact, Tolerance::EXACT);
        assert!(!c.passed);
        assert_eq!(
            c.verdict(),
            "FAIL: 1 failing pixel (limit 0): 0 different by pixelmatch at threshold 0.1, 1 over max-delta 0 (decided by fail_over)"
        );
        assert_eq!(c.decided_by, Rule::FailOver);
        // Allowed by max_delta 1 or by one failing pixel.
        let t = Tolerance::EXACT.with_max_delta(Some(1));
        assert!(compare(&a, &b, &t, &Ignore::NONE).unwrap().passed);
        let t = Tolerance::EXACT.with_fail_over(FailOver::Pixels(1));
        assert!(compare(&a, &b, &t, &Ignore::NONE).unwrap().passed);
        let t = Tolerance::EXACT.with_fail_over(FailOver::Percent(1.0));
        assert!(compare(&a, &b, &t, &Ignore::NONE).unwrap().passed);
        let t = Tolerance::EXACT.with_fail_over(FailOver::Percent(0.99));
        assert!(!compare(&a, &b, &t, &Ignore::NONE).unwrap().passed);
        // Threshold 0 makes pixelmatch count it.
        let t = Tolerance::DEFAULT.with_threshold(0.0);
        assert_eq!(metrics(&a, &b, &t, &Ignore::NONE).unwrap().diff_pixels, 1);
    }

    #[test]
    fn sixteen_bit_levels() {
        let a = Image::from_rgba16(2, 1, &[1000, 0, 0, 65535, 5, 5, 5, 65535]).unwrap();
        let b = Image::from_rgba16(2, 1, &[1003, 0, 0, 65535, 5, 5, 5, 65535]).unwrap();
        let m = metrics(&a, &b, &Tolerance::EXACT, &Ignore::NONE).unwrap();
        assert_eq!(m.bit_depth, BitDepth::Sixteen);
        assert_eq!(m.max_delta, [3, 0, 0, 0]);
        assert_eq!(m.changed_pixels, 1);
        assert_eq!(m.diff_pixels, 0);
        let peak = 65535.0f64;
        assert_eq!(m.psnr, 10.0 * libm::log10(peak * peak / (9.0 / 6.0)));
        // An 8-bit image against its exact 16-bit scaling: identical.
        let e = Image::from_rgb8(1, 1, &[10, 20, 30]).unwrap();
        let s = Image::from_rgba16(1, 1, &[2570, 5140, 7710, 65535]).unwrap();
        let m = metrics(&e, &s, &Tolerance::EXACT, &Ignore::NONE).unwrap();
        assert!(m.identical() && m.psnr.is_infinite());
    }

    #[test]
    fn alpha_channel_counts_when_not_opaque() {
        let a = Image::from_rgba8(1, 1, &[10, 10, 10, 255]).unwrap();
        let b = Image::from_rgba8(1, 1, &[10, 10, 10, 251]).unwrap();
        let m = metrics(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert_eq!((m.channels, m.mae, m.max_delta[3]), (4, 1.0, 4));
    }

    #[test]
    fn sizes_and_ranges() {
        let a = grey(2, 2, |_, _| 0);
        let b = grey(3, 2, |_, _| 0);
        let e = metrics(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap_err();
        assert_eq!(
            e.to_string(),
            "size: the images differ in size: 2x2 and 3x2"
        );
        let t = Tolerance::DEFAULT.with_threshold(1.5);
        let e = metrics(&a, &a, &t, &Ignore::NONE).unwrap_err();
        assert_eq!(e.to_string(), "threshold: must be in [0, 1], got 1.5");
        let t = Tolerance::DEFAULT.with_fail_over(FailOver::Percent(101.0));
        assert!(metrics(&a, &a, &t, &Ignore::NONE).is_err());
    }

    #[test]
    fn regions_and_masks() {
        assert_eq!(
            "1, 2,3,4".parse::<Region>().unwrap(),
            Region {
                x: 1,
                y: 2,
                width: 3,
                height: 4
            }
        );
        for bad in ["1,2,3", "1,2,3,0", "a,1,1,1", "-1,0,1,1", ""] {
            assert!(bad.parse::<Region>().is_err(), "{bad}");
        }
        let a = grey(8, 8, |_, _| 0);
        let b = grey(8, 8, |x, y| if x >= 6 && y < 2 { 255 } else { 0 });
        let m = metrics(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert_eq!(m.diff_pixels, 4);
        let ignore = Ignore {
            regions: vec!["6,0,100,1".parse().unwrap(), "7,1,1,1".parse().unwrap()],
            mask: None,
        };
        let m = metrics(&a, &b, &Tolerance::DEFAULT, &ignore).unwrap();
        assert_eq!((m.diff_pixels, m.compared_pixels), (1, 61));
        let outside = Ignore {
            regions: vec!["8,0,1,1".parse().unwrap()],
            mask: None,
        };
        let e = metrics(&a, &b, &Tolerance::DEFAULT, &outside).unwrap_err();
        assert_eq!(
            e.to_string(),
            "ignore: region 8,0,1,1 lies outside the 8x8 image"
        );
        // Mask: compare only the left half (white), ignore the right (black).
        let mask = Mask::from_image(&grey(8, 8, |x, _| if x < 4 { 255 } else { 0 }));
        assert!(mask.compares(0, 0) && !mask.compares(4, 0) && !mask.compares(9, 0));
        let with_mask = Ignore {
            regions: Vec::new(),
            mask: Some(mask),
        };
        let m = metrics(&a, &b, &Tolerance::DEFAULT, &with_mask).unwrap();
        assert_eq!((m.diff_pixels, m.compared_pixels), (0, 32));
        let small = Ignore {
            regions: Vec::new(),
            mask: Some(Mask::from_image(&grey(4, 4, |_, _| 255))),
        };
        let e = metrics(&a, &b, &Tolerance::DEFAULT, &small).unwrap_err();
        assert_eq!(e.to_string(), "mask: the mask is 4x4, the images are 8x8");
    }

    #[test]
    fn json_has_every_key() {
        let a = grey(4, 4, |_, _| 10);
        let b = grey(4, 4, |x, _| if x == 0 { 200 } else { 10 });
        let t = Tolerance::DEFAULT.with_fail_over(FailOver::Percent(10.0));
        let c = compare(&a, &b, &t, &Ignore::NONE).unwrap();
        let json = c.to_json(Some(["a.png", "b \"x\".png"]));
        for key in [
            r#"{"a":"a.png","b":"b \"x\".png","width":4,"height":4,"bit_depth":8"#,
            r#""diff_pixels":4,"#,
            r#""max_delta":{"r":190,"g":190,"b":190,"a":0,"max":190}"#,
            r#""psnr_infinite":false"#,
            r#""tolerance":{"threshold":0.1,"include_aa":false,"max_delta":null,"fail_over":null,"fail_over_percent":10,"min_cluster":null,"max_density":null,"density_window":null,"max_flip_mean":null,"max_flip_p95":null,"flip_ppd":67.0206"#,
            r#""flip_mean":null,"flip_p95":null,"flip_max":null,"flip_ppd":null"#,
            r#""rules":[{"rule":"fail_over","passed":false,"value":4,"limit":1.6,"unit":"pixels","#,
            r#""decided_by":"fail_over""#,
            r#""units":{"width":"pixels","#,
            r#""mae":"levels of 255""#,
            r#""flip_mean":"FLIP units in [0, 1]""#,
            r#""psnr_db":"dB""#,
            r#""allowed_failing_pixels":1.6"#,
            r#""verdict":"fail","passed":false"#,
        ] {
            assert!(json.contains(key), "{key} not in {json}");
        }
        assert!(json.ends_with('}') && !json.contains('\n'));
    }

    /// 32×32 grey 100 with the pixels `at` set to 255 in B.
    fn with_spots(at: &[(u32, u32)]) -> (Image, Image) {
        let a = grey(32, 32, |_, _| 100);
        let b = grey(32, 32, |x, y| if at.contains(&(x, y)) { 255 } else { 100 });
        (a, b)
    }

    fn scattered() -> Vec<(u32, u32)> {
        (0..16)
            .map(|k| (2 + 8 * (k % 4), 2 + 8 * (k / 4)))
            .collect()
    }

    fn block() -> Vec<(u32, u32)> {
        (0..16).map(|k| (10 + k % 4, 12 + k / 4)).collect()
    }

    #[test]
    fn min_cluster_excuses_speckle_not_blocks() {
        let t = Tolerance::DEFAULT.with_min_cluster(Some(3));
        let (a, b) = with_spots(&scattered());
        let c = compare(&a, &b, &t, &Ignore::NONE).unwrap();
        let m = &c.metrics;
        assert_eq!((m.failing_pixels, m.counted_pixels), (16, 0));
        let clusters = m.clusters.unwrap();
        assert_eq!((clusters.count, clusters.largest), (16, 1));
        assert_eq!(clusters.tightest_min_cluster, 2);
        assert!(
            c.passed && c.decided_by == Rule::MinCluster,
            "{}",
            c.verdict()
        );
        assert!(c.verdict().starts_with(
            "PASS: 0 failing pixels in clusters of at least 3 (limit 0): 16 failing in 16 clusters, the largest 1"
        ), "{}", c.verdict());
        let (a, b) = with_spots(&block());
        let c = compare(&a, &b, &t, &Ignore::NONE).unwrap();
        assert_eq!(
            (c.metrics.failing_pixels, c.metrics.counted_pixels),
            (16, 16)
        );
        assert!(!c.passed && c.decided_by == Rule::MinCluster);
        // Without min_cluster both fail on the count.
        let c = compare(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert!(!c.passed && c.decided_by == Rule::FailOver && c.metrics.clusters.is_none());
        assert_eq!(
            Tolerance::DEFAULT
                .with_min_cluster(Some(0))
                .validate()
                .unwrap_err()
                .to_string(),
            "min_cluster: must be at least 1 pixel, got 0"
        );
    }

    #[test]
    fn max_density_fails_a_patch_not_the_same_count_spread_out() {
        let t = Tolerance::DEFAULT
            .with_fail_over(FailOver::UNLIMITED)
            .with_max_density(Some(DensityLimit {
                percent: 10.0,
                window: 8,
            }));
        let (a, b) = with_spots(&block());
        let c = compare(&a, &b, &t, &Ignore::NONE).unwrap();
        let d = c.metrics.density.unwrap();
        assert_eq!((d.width, d.height, d.failing, d.percent), (8, 8, 16, 25.0));
        assert_eq!(
            (d.x, d.y),
            (6, 8),
            "the first densest window in row-major order"
        );
        assert!(!c.passed && c.decided_by == Rule::MaxDensity);
        assert_eq!(
            c.verdict(),
            "FAIL: 25% failing in the densest 8x8 window, at 6,8 (16 pixels; limit 10%) (decided by max_density)"
        );
        let (a, b) = with_spots(&scattered());
        let c = compare(&a, &b, &t, &Ignore::NONE).unwrap();
        assert_eq!(c.metrics.density.unwrap().failing, 1);
        assert_eq!(c.metrics.failing_pixels, 16);
        assert!(
            c.passed && c.decided_by == Rule::MaxDensity,
            "{}",
            c.verdict()
        );
        // With a count limit as well, the count can fail it too.
        let both = t.with_fail_over(FailOver::Pixels(3));
        let c = compare(&a, &b, &both, &Ignore::NONE).unwrap();
        assert!(!c.passed && c.decided_by == Rule::FailOver);
        assert!(
            c.summary().contains(", densest 1.562% (limit 10%)"),
            "{}",
            c.summary()
        );
        let bad = t.with_max_density(Some(DensityLimit {
            percent: 101.0,
            window: 8,
        }));
        assert!(bad.validate().is_err());
    }

    #[test]
    fn flip_limits_and_stats() {
        let (a, b) = with_spots(&block());
        let t = Tolerance::DEFAULT
            .with_fail_over(FailOver::UNLIMITED)
            .with_max_flip_mean(Some(0.5))
            .with_max_flip_p95(Some(0.0));
        let c = compare(&a, &a, &t, &Ignore::NONE).unwrap();
        let f = c.metrics.flip.unwrap();
        assert_eq!((f.mean, f.p95, f.max), (0.0, 0.0, 0.0));
        assert!(c.passed && c.decided_by == Rule::MaxFlipMean);
        let c = compare(&a, &b, &t, &Ignore::NONE).unwrap();
        let f = c.metrics.flip.unwrap();
        assert!(f.mean > 0.0 && f.mean < f.max && f.max <= 1.0, "{f:?}");
        assert!(
            !c.passed && c.decided_by == Rule::MaxFlipP95,
            "{}",
            c.verdict()
        );
        // The library's map gives the same statistics.
        let map = flip(&a, &b, DEFAULT_PPD, &Ignore::NONE).unwrap();
        assert_eq!(map.stats, f);
        assert_eq!(map.values.len(), 32 * 32);
        // A failing count and a failing FLIP: the count decides, FLIP is named too.
        let c = compare(
            &a,
            &b,
            &t.with_fail_over(FailOver::Pixels(0)),
            &Ignore::NONE,
        )
        .unwrap();
        assert!(
            c.verdict()
                .ends_with("(decided by fail_over); also failing: max_flip_p95"),
            "{}",
            c.verdict()
        );
        // A FLIP limit without FLIP measured fails rather than passes.
        let m = metrics(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert!(!Comparison::new(m, t).passed);
        assert!(flip(&a, &b, 0.0, &Ignore::NONE).is_err());
        assert!(t.with_max_flip_mean(Some(1.5)).validate().is_err());
    }
}
