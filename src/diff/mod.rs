//! Image comparison: metrics, tolerances, verdicts and diff images.
//!
//! ```text
//! PNG ─ Image::load_png (8/16-bit, grey/RGB/RGBA/palette → RGBA, as pngjs)
//!   │
//!   ├─ metrics(): one pass (module `pass`)
//!   │     pixelmatch-compatible count (module `pixelmatch`), changed pixels,
//!   │     max |Δ| per channel, MAE, RMSE, PSNR — exact integer sums
//!   ├─ ssim(): mean SSIM of the luma (module `ssim`)
//!   ├─ Comparison: metrics + Tolerance → pass/fail, text, JSON
//!   └─ diff_image() / heatmap_image(): tiny-skia compositing (module `draw`)
//! ```
//!
//! # The metrics, exactly
//!
//! - `diff_pixels`: pixelmatch 7.1's count on the 8-bit RGBA pixels with
//!   the tolerance's threshold (default 0.1) and anti-aliasing rule (see
//!   module `pixelmatch`): on the same pair and threshold it equals what
//!   `pixelmatch` reports, ignored pixels aside. `aa_pixels` are those over
//!   the threshold that pixelmatch takes for anti-aliasing and does not
//!   count (counted anyway with `include_aa`).
//! - `changed_pixels`: pixels with any channel different at all.
//! - Levels are those of the compared bit depth: 16 bits if either image
//!   is 16-bit (an 8-bit image's samples then scale exactly, ·257), else 8.
//! - `max_delta`: the largest |A − B| per channel R, G, B, A.
//! - MAE = Σ|Δ| / (N·c) and RMSE = √(ΣΔ² / (N·c)) in levels, over the N
//!   compared pixels and c channels: R, G, B, and A too when either image
//!   has a pixel that is not fully opaque (colours are straight, not
//!   premultiplied). PSNR = 10·log₁₀(L² / MSE) dB with L = 255 or 65535,
//!   and +∞ when nothing differs ([`Metrics::psnr`] is then
//!   `f64::INFINITY`; text output says `∞`, JSON `null` with
//!   `"psnr_infinite": true`).
//! - SSIM: mean SSIM of the Rec. 601 luma (colour over black), 11×11
//!   Gaussian window with σ = 1.5 at every position it fits, C1 = (0.01·L)²,
//!   C2 = (0.03·L)² (Wang et al. 2004); see module `ssim`.
//!
//! # Tolerance and verdict
//!
//! A pixel *fails* when pixelmatch counts it different, or (with
//! `max_delta`) one of its channels differs by more than `max_delta`
//! levels. The comparison fails when more pixels fail than `fail_over`
//! allows (default 0: any failing pixel fails). [`Tolerance::DEFAULT`] is
//! pixelmatch's view (threshold 0.1, no `max_delta`); [`Tolerance::EXACT`]
//! adds `max_delta = 0`, so any changed sample fails.
//!
//! # Ignoring pixels
//!
//! [`Ignore`] regions (`x,y,w,h`) and a mask image (black or fully
//! transparent mask pixels are ignored, all others compared) take pixels
//! out of every count and mean. The anti-aliasing detector still sees them
//! as neighbours, as pixelmatch would.
//!
//! Every transcendental (√, log₁₀, exp) goes through `libm`, and every sum
//! runs in a fixed order, so the numbers are the same on every machine and
//! thread count. What this module does not do: perceptual metrics beyond
//! YIQ and SSIM (no FLIP, no CIEDE2000), alignment, or resizing.

mod draw;
mod flip;
mod image;
mod json;
mod pass;
mod pixelmatch;
mod ssim;

pub use self::draw::{diff_image, heatmap_image};
pub use self::flip::{FlipStats, DEFAULT_PPD};
pub use self::image::{BitDepth, Image};
pub use self::ssim::{SSIM_SIGMA, SSIM_WINDOW};

use self::json::JsonObject;

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Location, Result};

/// How many failing pixels a comparison allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FailOver {
    /// At most this many failing pixels.
    Pixels(u64),
    /// At most this percentage (0..=100) of the compared pixels.
    Percent(f64),
}

/// What counts as a failing pixel and how many may fail.
///
/// Build one from [`Tolerance::DEFAULT`] or [`Tolerance::EXACT`] with the
/// `with_*` methods:
///
/// ```
/// use scanline::diff::{FailOver, Tolerance};
/// let t = Tolerance::EXACT.with_max_delta(Some(1)).with_fail_over(FailOver::Pixels(10));
/// assert_eq!(t.threshold, 0.1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Tolerance {
    /// pixelmatch's matching threshold in [0, 1]; smaller is more
    /// sensitive. Default 0.1.
    pub threshold: f64,
    /// Count the pixels pixelmatch takes for anti-aliasing as different.
    /// Default false.
    pub include_aa: bool,
    /// A pixel with a channel differing by more than this many levels
    /// fails. Default none (only pixelmatch decides).
    pub max_delta: Option<u16>,
    /// How many failing pixels are allowed. Default `Pixels(0)`.
    pub fail_over: FailOver,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Tolerance {
    /// pixelmatch's defaults; any pixelmatch-different pixel fails.
    pub const DEFAULT: Tolerance = Tolerance {
        threshold: 0.1,
        include_aa: false,
        max_delta: None,
        fail_over: FailOver::Pixels(0),
    };

    /// Any changed sample fails (`max_delta = 0`, `fail_over = 0`).
    pub const EXACT: Tolerance = Tolerance {
        max_delta: Some(0),
        ..Self::DEFAULT
    };

    /// The same with another threshold.
    #[must_use]
    pub const fn with_threshold(mut self, threshold: f64) -> Self {
        self.threshold = threshold;
        self
    }

    /// The same with anti-aliased pixels counted (or not).
    #[must_use]
    pub const fn with_include_aa(mut self, include_aa: bool) -> Self {
        self.include_aa = include_aa;
        self
    }

    /// The same with another per-channel limit.
    #[must_use]
    pub const fn with_max_delta(mut self, max_delta: Option<u16>) -> Self {
        self.max_delta = max_delta;
        self
    }

    /// The same with another number of allowed failing pixels.
    #[must_use]
    pub const fn with_fail_over(mut self, fail_over: FailOver) -> Self {
        self.fail_over = fail_over;
        self
    }

    /// Checks the ranges: threshold in [0, 1], percentage in [0, 100].
    pub fn validate(&self) -> Result<()> {
        if !(0.0..=1.0).contains(&self.threshold) {
            return Err(Error::input(
                Location::default().field("threshold"),
                format!("must be in [0, 1], got {}", self.threshold),
            ));
        }
        if let FailOver::Percent(p) = self.fail_over {
            if !(0.0..=100.0).contains(&p) {
                return Err(Error::input(
                    Location::default().field("fail_over_percent"),
                    format!("must be in [0, 100], got {p}"),
                ));
            }
        }
        Ok(())
    }

    /// The number of failing pixels allowed among `compared` pixels (a
    /// fraction for a percentage).
    #[must_use]
    pub fn allowed(&self, compared: u64) -> f64 {
        match self.fail_over {
            FailOver::Pixels(n) => n as f64,
            FailOver::Percent(p) => p / 100.0 * compared as f64,
        }
    }

    /// Whether the metrics are within this tolerance.
    #[must_use]
    pub fn accepts(&self, m: &Metrics) -> bool {
        match self.fail_over {
            FailOver::Pixels(n) => m.failing_pixels <= n,
            FailOver::Percent(_) => m.failing_pixels as f64 <= self.allowed(m.compared_pixels),
        }
    }

    /// The limit in words: `0`, `10`, `1% (= 20.5 pixels)`.
    fn limit_text(&self, compared: u64) -> String {
        match self.fail_over {
            FailOver::Pixels(n) => n.to_string(),
            FailOver::Percent(p) => format!("{p}% (= {} pixels)", self.allowed(compared)),
        }
    }

    /// The tolerance as a JSON object.
    fn to_json(self) -> String {
        let mut o = JsonObject::new();
        o.number("threshold", self.threshold)
            .boolean("include_aa", self.include_aa);
        match self.max_delta {
            Some(d) => o.uint("max_delta", u64::from(d)),
            None => o.null("max_delta"),
        };
        match self.fail_over {
            FailOver::Pixels(n) => o.uint("fail_over", n).null("fail_over_percent"),
            FailOver::Percent(p) => o.null("fail_over").number("fail_over_percent", p),
        };
        o.finish()
    }
}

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

/// Metrics with a tolerance, and the verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// What was measured.
    pub metrics: Metrics,
    /// What was allowed.
    pub tolerance: Tolerance,
    /// Whether the metrics are within the tolerance.
    pub passed: bool,
}

/// `10`, `0.1234`, …: a float with up to `digits` decimals, trailing zeros
/// dropped.
fn decimals(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

impl Comparison {
    /// Judges metrics against a tolerance.
    #[must_use]
    pub fn new(metrics: Metrics, tolerance: Tolerance) -> Comparison {
        let passed = tolerance.accepts(&metrics);
        Comparison {
            metrics,
            tolerance,
            passed,
        }
    }

    /// One line: `PASS: …` or `FAIL: …` with the failing pixels and why.
    #[must_use]
    pub fn verdict(&self) -> String {
        let m = &self.metrics;
        let t = &self.tolerance;
        let limit = t.limit_text(m.compared_pixels);
        let mut why = format!(
            "{} different by pixelmatch at threshold {}",
            m.diff_pixels, t.threshold
        );
        if let Some(d) = t.max_delta {
            let _ = write!(why, ", {} over max-delta {d}", m.over_max_delta_pixels);
        }
        format!(
            "{}: {} failing pixel{} (limit {limit}): {why}",
            if self.passed { "PASS" } else { "FAIL" },
            m.failing_pixels,
            if m.failing_pixels == 1 { "" } else { "s" },
        )
    }

    /// The metrics on one line: `12 failing, diff 10, max Δ 3, PSNR 48.1 dB, SSIM 0.9993`.
    #[must_use]
    pub fn summary(&self) -> String {
        let m = &self.metrics;
        let mut s = format!(
            "{} failing (limit {}), diff_pixels {}, changed {}, max Δ {}",
            m.failing_pixels,
            self.tolerance.limit_text(m.compared_pixels),
            m.diff_pixels,
            m.changed_pixels,
            m.max_channel_delta()
        );
        if let Some(d) = self.tolerance.max_delta {
            let _ = write!(s, " (limit {d})");
        }
        let _ = write!(s, ", {}", psnr_text(m.psnr));
        if let Some(ssim) = m.ssim {
            let _ = write!(s, ", SSIM {}", decimals(ssim, 6));
        }
        s
    }

    /// The full report, several lines (no trailing newline).
    #[must_use]
    pub fn report(&self) -> String {
        let m = &self.metrics;
        let t = &self.tolerance;
        let percent = |n: u64| {
            if m.compared_pixels == 0 {
                0.0
            } else {
                100.0 * n as f64 / m.compared_pixels as f64
            }
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "size {}x{}, {}-bit, {} of {} pixels compared",
            m.width,
            m.height,
            m.bit_depth.bits(),
            m.compared_pixels,
            m.pixels
        );
        let _ = writeln!(
            s,
            "different (pixelmatch, threshold {}{}): {} ({}%), anti-aliased {}{}",
            t.threshold,
            if t.include_aa { ", AA included" } else { "" },
            m.diff_pixels,
            decimals(percent(m.diff_pixels), 3),
            m.aa_pixels,
            if t.include_aa {
                " (counted)"
            } else {
                " (not counted)"
            }
        );
        let _ = write!(s, "changed in any channel: {}", m.changed_pixels);
        if let Some(d) = t.max_delta {
            let _ = write!(s, ", over max-delta {d}: {}", m.over_max_delta_pixels);
        }
        s.push('\n');
        let [r, g, b, a] = m.max_delta;
        let _ = writeln!(s, "max difference (levels): R {r}, G {g}, B {b}, A {a}");
        let _ = writeln!(
            s,
            "MAE {} levels, RMSE {} levels ({} channels), {}",
            decimals(m.mae, 6),
            decimals(m.rmse, 6),
            m.channels,
            psnr_text(m.psnr)
        );
        match m.ssim {
            Some(v) => {
                let _ = writeln!(
                    s,
                    "SSIM {} (luma, {SSIM_WINDOW}x{SSIM_WINDOW} Gaussian window, sigma {SSIM_SIGMA})",
                    decimals(v, 6)
                );
            }
            None => s.push_str("SSIM not computed\n"),
        }
        s.push_str(&self.verdict());
        s
    }

    /// Every metric, the tolerance and the verdict as one JSON object;
    /// `files` names A and B (keys `a` and `b`).
    #[must_use]
    pub fn to_json(&self, files: Option<[&str; 2]>) -> String {
        let m = &self.metrics;
        let mut o = JsonObject::new();
        if let Some([a, b]) = files {
            o.string("a", a).string("b", b);
        }
        o.uint("width", u64::from(m.width))
            .uint("height", u64::from(m.height))
            .uint("bit_depth", u64::from(m.bit_depth.bits()))
            .uint("pixels", m.pixels)
            .uint("compared_pixels", m.compared_pixels)
            .uint("diff_pixels", m.diff_pixels)
            .uint("aa_pixels", m.aa_pixels)
            .uint("changed_pixels", m.changed_pixels)
            .uint("over_max_delta_pixels", m.over_max_delta_pixels)
            .uint("failing_pixels", m.failing_pixels);
        let [r, g, b, a] = m.max_delta.map(u64::from);
        o.raw(
            "max_delta",
            &JsonObject::new()
                .uint("r", r)
                .uint("g", g)
                .uint("b", b)
                .uint("a", a)
                .uint("max", u64::from(m.max_channel_delta()))
                .finish(),
        );
        o.uint("channels", u64::from(m.channels))
            .number("mae", m.mae)
            .number("rmse", m.rmse)
            .number("psnr_db", m.psnr)
            .boolean("psnr_infinite", m.psnr.is_infinite());
        match m.ssim {
            Some(v) => o.number("ssim", v),
            None => o.null("ssim"),
        };
        o.string(
            "ssim_window",
            &format!("gaussian {SSIM_WINDOW}x{SSIM_WINDOW} sigma {SSIM_SIGMA}"),
        )
        .raw("tolerance", &self.tolerance.to_json())
        .number(
            "allowed_failing_pixels",
            self.tolerance.allowed(m.compared_pixels),
        )
        .string("verdict", if self.passed { "pass" } else { "fail" })
        .boolean("passed", self.passed)
        .string("reason", &self.verdict());
        o.finish()
    }
}

/// `PSNR 48.13 dB`, or `PSNR ∞ (identical)`.
fn psnr_text(psnr: f64) -> String {
    if psnr.is_infinite() {
        "PSNR ∞ (identical)".into()
    } else {
        format!("PSNR {} dB", decimals(psnr, 3))
    }
}

/// The error for images of different sizes.
fn size_mismatch(a: &Image, b: &Image) -> Error {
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

/// Counts, maxima, MAE, RMSE and PSNR (no SSIM): the fast pass.
///
/// Errors: images of different sizes, a tolerance out of range, a mask of
/// another size or a region outside the image ([`Error::Input`]).
pub fn metrics(a: &Image, b: &Image, tolerance: &Tolerance, ignore: &Ignore) -> Result<Metrics> {
    if a.dimensions() != b.dimensions() {
        return Err(size_mismatch(a, b));
    }
    tolerance.validate()?;
    let considered = ignore.considered(a.width(), a.height())?;
    let t = pass::totals(a, b, tolerance, considered.as_deref());
    let pixels = u64::from(a.width()) * u64::from(a.height());
    let compared = considered
        .as_ref()
        .map_or(pixels, |c| c.iter().filter(|&&k| k).count() as u64);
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
    Ok(Metrics {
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
        max_delta: t.max.map(|v| u16::try_from(v).unwrap_or(u16::MAX)),
        mae,
        rmse: libm::sqrt(mse),
        psnr,
        ssim: None,
    })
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

    fn grey(w: u32, h: u32, f: impl Fn(u32, u32) -> u8) -> Image {
        let px = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                let v = f(x, y);
                [v, v, v, 255]
            })
            .collect();
        Image::from_pixels8(w, h, px)
    }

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
            "FAIL: 1 failing pixel (limit 0): 0 different by pixelmatch at threshold 0.1, 1 over max-delta 0"
        );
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
            r#""tolerance":{"threshold":0.1,"include_aa":false,"max_delta":null,"fail_over":null,"fail_over_percent":10}"#,
            r#""allowed_failing_pixels":1.6"#,
            r#""verdict":"fail","passed":false"#,
        ] {
            assert!(json.contains(key), "{key} not in {json}");
        }
        assert!(json.ends_with('}') && !json.contains('\n'));
    }
}
