//! A render's error against its reference, in levels of the stored image
//! (after the display stage, as the PNG holds it).
//!
//! - RMSE, mean and largest absolute error and PSNR are the `diff`
//!   module's ([`crate::diff::metrics`]): over the N pixels' R, G and B
//!   samples, in levels of the stored bit depth (255 or 65535 at the top).
//! - `p99`: the 99th percentile of the samples' absolute errors, by
//!   nearest rank (the smallest e with at least ⌈0.99·3N⌉ samples off by e
//!   or less), from an exact histogram.
//! - `over_1_level`: the fraction of pixels with a channel off by more
//!   than one level (a difference of one level is rounding).
//! - `lit_differs` ([`lit_differs`]): for scenes with shadows, the fraction
//!   of pixels where both frames see an opaque surface whose lit state
//!   (mask ≥ ½) differs for some light that casts shadows in both.
//!
//! Everything is an integer count or a fixed-order sum, so the numbers are
//! the same on every run and platform. What it does not do: render (the
//! caller renders both frames) or perceptual metrics (module `diff`).

use crate::diff::{metrics, Ignore, Image, Tolerance};
use crate::display::DisplayImage;
use crate::error::{Error, Result};
use crate::render::Frame;

/// A render's error against its reference, in levels of the stored image.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorMetrics {
    /// Bits per stored channel, 8 or 16: what a level is.
    pub bit_depth: u32,
    /// Root of the mean squared error over every R, G, B sample.
    pub rmse: f64,
    /// Mean absolute error over every R, G, B sample.
    pub mean_abs: f64,
    /// The largest absolute error of a sample.
    pub max_abs: u16,
    /// The 99th percentile of the samples' absolute errors (nearest rank).
    pub p99: u16,
    /// Peak signal-to-noise ratio, dB; `f64::INFINITY` when nothing differs.
    pub psnr: f64,
    /// The fraction of pixels with a channel off by more than one level.
    pub over_1_level: f64,
    /// The fraction of visible pixels whose lit state differs
    /// ([`lit_differs`]); `None` without a light casting shadows in both.
    pub lit_differs: Option<f64>,
}

/// The stored values of an image as 16-bit numbers (an 8-bit image's
/// bytes as they are), three per pixel.
fn samples(img: &DisplayImage) -> Vec<u16> {
    match img {
        DisplayImage::Rgb8(i) => i.as_raw().iter().map(|&b| u16::from(b)).collect(),
        DisplayImage::Rgb16(i) => i.as_raw().clone(),
    }
}

fn bit_depth(img: &DisplayImage) -> u32 {
    match img {
        DisplayImage::Rgb8(_) => 8,
        DisplayImage::Rgb16(_) => 16,
    }
}

/// The error of the stored image `image` against `reference` (both as the
/// display stage stores them). `lit_differs` is left `None`.
///
/// ```
/// use scanline::DisplayImage;
/// let a = image::RgbImage::from_pixel(10, 10, image::Rgb([100, 100, 100]));
/// let mut b = a.clone();
/// b.put_pixel(0, 0, image::Rgb([100, 100, 130]));
/// let e = scanline::study::measure(&DisplayImage::Rgb8(b), &DisplayImage::Rgb8(a)).unwrap();
/// assert_eq!((e.max_abs, e.p99), (30, 0));
/// assert_eq!(e.over_1_level, 0.01);
/// assert_eq!(e.rmse, (900.0f64 / 300.0).sqrt());
/// ```
///
/// Errors: images of different sizes or bit depths ([`Error::Input`]).
pub fn measure(image: &DisplayImage, reference: &DisplayImage) -> Result<ErrorMetrics> {
    let depth = bit_depth(image);
    if depth != bit_depth(reference) {
        return Err(Error::input(
            crate::Location::default().field("reference"),
            format!(
                "the images differ in bit depth: {depth} and {} bits",
                bit_depth(reference)
            ),
        ));
    }
    let m = metrics(
        &Image::from(reference),
        &Image::from(image),
        &Tolerance::DEFAULT,
        &Ignore::NONE,
    )?;
    let (a, b) = (samples(image), samples(reference));
    let mut histogram = vec![0u64; usize::from(u16::MAX) + 1];
    let mut over = 0u64;
    for (pa, pb) in a.chunks_exact(3).zip(b.chunks_exact(3)) {
        let mut worst = 0u16;
        for (&x, &y) in pa.iter().zip(pb) {
            let d = x.abs_diff(y);
            histogram[usize::from(d)] += 1;
            worst = worst.max(d);
        }
        over += u64::from(worst > 1);
    }
    let pixels = (a.len() / 3) as u64;
    Ok(ErrorMetrics {
        bit_depth: depth,
        rmse: m.rmse,
        mean_abs: m.mae,
        max_abs: m.max_channel_delta(),
        p99: percentile(&histogram, 99),
        psnr: m.psnr,
        over_1_level: if pixels == 0 {
            0.0
        } else {
            over as f64 / pixels as f64
        },
        lit_differs: None,
    })
}

/// The `pct`th percentile (nearest rank) of the values a histogram counts:
/// the smallest value with at least ⌈pct/100 · total⌉ counts at or below
/// it; 0 for an empty histogram.
#[must_use]
pub fn percentile(histogram: &[u64], pct: u64) -> u16 {
    let total: u64 = histogram.iter().sum();
    let rank = (total * pct).div_ceil(100).max(1);
    let mut seen = 0u64;
    for (v, &n) in histogram.iter().enumerate() {
        seen += n;
        if seen >= rank {
            return u16::try_from(v).unwrap_or(u16::MAX);
        }
    }
    0
}

/// The fraction of pixels where both frames see an opaque surface (1/w >
/// 0) whose lit state (mask ≥ ½) differs for a light that casts shadows
/// in both; `None` when no light does, or no pixel is visible in both.
/// Frames of different sizes give `None` too.
///
/// ```
/// let mut scene = scanline::Scene::from_file("examples/scenes/shadows-directional.toml").unwrap();
/// scene.image.width = 24;
/// scene.image.height = 16;
/// let frame = scanline::render(&scene).unwrap();
/// assert_eq!(scanline::study::lit_differs(&frame, &frame), Some(0.0));
/// ```
#[must_use]
pub fn lit_differs(frame: &Frame, reference: &Frame) -> Option<f64> {
    if (frame.width, frame.height) != (reference.width, reference.height) {
        return None;
    }
    let pairs: Vec<(&[f32], &[f32])> = frame
        .masks
        .iter()
        .filter_map(|m| {
            let r = reference.masks.iter().find(|r| r.light == m.light)?;
            Some((m.mask.as_slice(), r.mask.as_slice()))
        })
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let (mut visible, mut differ) = (0u64, 0u64);
    for (i, (&qa, &qb)) in frame.depth.iter().zip(&reference.depth).enumerate() {
        if qa <= 0.0 || qb <= 0.0 {
            continue;
        }
        visible += 1;
        let lit = |m: &[f32]| m.get(i).is_some_and(|&v| v >= 0.5);
        differ += u64::from(pairs.iter().any(|(a, b)| lit(a) != lit(b)));
    }
    (visible > 0).then(|| differ as f64 / visible as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        // 100 values 0..=99, once each: the 99th percentile is 98 (rank 99).
        let h = vec![1u64; 100];
        assert_eq!(percentile(&h, 99), 98);
        assert_eq!(percentile(&h, 100), 99);
        assert_eq!(percentile(&h, 1), 0);
        // 1000 zeros and 10 fives: rank ⌈0.99·1010⌉ = 1000 is still a zero.
        let mut h = vec![0u64; 6];
        h[0] = 1000;
        h[5] = 10;
        assert_eq!(percentile(&h, 99), 0);
        h[5] = 11;
        // rank ⌈0.99·1011⌉ = 1001: the first five.
        assert_eq!(percentile(&h, 99), 5);
        assert_eq!(percentile(&[0, 0], 99), 0);
    }

    #[test]
    fn metrics_of_two_images() {
        let a = image::RgbImage::from_pixel(4, 5, image::Rgb([10, 10, 10]));
        let mut b = a.clone();
        b.put_pixel(1, 1, image::Rgb([11, 10, 10])); // one level: rounding
        b.put_pixel(2, 2, image::Rgb([10, 14, 8])); // over one level
        let e = measure(&DisplayImage::Rgb8(b), &DisplayImage::Rgb8(a.clone())).unwrap();
        assert_eq!(e.bit_depth, 8);
        assert_eq!(e.max_abs, 4);
        assert_eq!(e.over_1_level, 1.0 / 20.0);
        // Σ|Δ| = 1 + 4 + 2 over 60 samples, ΣΔ² = 1 + 16 + 4.
        assert_eq!(e.mean_abs, 7.0 / 60.0);
        assert_eq!(e.rmse, (21.0f64 / 60.0).sqrt());
        assert_eq!(e.p99, 4); // rank ⌈0.99·60⌉ = 60: the largest
        let same = measure(&DisplayImage::Rgb8(a.clone()), &DisplayImage::Rgb8(a)).unwrap();
        assert_eq!((same.rmse, same.max_abs, same.p99), (0.0, 0, 0));
        assert_eq!(same.psnr, f64::INFINITY);
    }

    #[test]
    fn sizes_and_depths_must_match() {
        let a = DisplayImage::Rgb8(image::RgbImage::new(4, 4));
        let b = DisplayImage::Rgb8(image::RgbImage::new(4, 5));
        assert!(measure(&a, &b).unwrap_err().is_input());
        let c = DisplayImage::Rgb16(image::ImageBuffer::new(4, 4));
        assert!(measure(&a, &c).unwrap_err().is_input());
    }
}
