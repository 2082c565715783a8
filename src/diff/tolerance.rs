//! What a comparison allows: the [`Tolerance`] and its limits.
//!
//! A tolerance says which pixels fail (pixelmatch's threshold and
//! anti-aliasing rule, `max_delta`), which failing pixels count
//! (`min_cluster`), and the limits the verdict checks: the count
//! (`fail_over`), the densest window (`max_density`) and FLIP
//! (`max_flip_mean`, `max_flip_p95`, at `flip_ppd`). It holds numbers and
//! checks their ranges; it measures and judges nothing (modules `pass` and
//! `verdict` do).

use super::json::JsonObject;
use crate::error::{Error, Location, Result};

/// How many failing pixels a comparison allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FailOver {
    /// At most this many failing pixels.
    Pixels(u64),
    /// At most this percentage (0..=100) of the compared pixels.
    Percent(f64),
}

impl FailOver {
    /// Any number of failing pixels (100% of them): the count does not
    /// decide.
    pub const UNLIMITED: FailOver = FailOver::Percent(100.0);

    /// Whether every pixel may fail.
    #[must_use]
    pub fn is_unlimited(self) -> bool {
        matches!(self, FailOver::Percent(p) if p >= 100.0)
    }
}

/// The densest-window rule: fail when some `window × window` window (clipped
/// to the image) has more than `percent` percent failing pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DensityLimit {
    /// The largest allowed share of failing pixels in a window, in percent
    /// (0..=100) of the window's pixels.
    pub percent: f64,
    /// The window's side in pixels, ≥ 1.
    pub window: u32,
}

impl DensityLimit {
    /// The window side when none is given: 16 pixels.
    pub const DEFAULT_WINDOW: u32 = 16;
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
    /// How many failing pixels (of those that count) are allowed. Default
    /// `Pixels(0)`.
    pub fail_over: FailOver,
    /// A failing pixel counts only if it belongs to an 8-connected cluster
    /// of at least this many failing pixels (≥ 1). Default none: every
    /// failing pixel counts.
    pub min_cluster: Option<u32>,
    /// Fail when some window has too many failing pixels (of those that
    /// count), whatever the total. Default none.
    pub max_density: Option<DensityLimit>,
    /// Fail when the mean FLIP error exceeds this (FLIP units, [0, 1]).
    /// Default none.
    pub max_flip_mean: Option<f64>,
    /// Fail when the 95th percentile of the FLIP error exceeds this (FLIP
    /// units, [0, 1]). Default none.
    pub max_flip_p95: Option<f64>,
    /// The pixels per degree FLIP is computed for. Default
    /// [`super::DEFAULT_PPD`] (≈ 67.02).
    pub flip_ppd: f64,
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
        min_cluster: None,
        max_density: None,
        max_flip_mean: None,
        max_flip_p95: None,
        flip_ppd: super::flip::DEFAULT_PPD,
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

    /// The same with another smallest counted cluster.
    #[must_use]
    pub const fn with_min_cluster(mut self, min_cluster: Option<u32>) -> Self {
        self.min_cluster = min_cluster;
        self
    }

    /// The same with another densest-window rule.
    #[must_use]
    pub const fn with_max_density(mut self, max_density: Option<DensityLimit>) -> Self {
        self.max_density = max_density;
        self
    }

    /// The same with another limit on the mean FLIP error.
    #[must_use]
    pub const fn with_max_flip_mean(mut self, limit: Option<f64>) -> Self {
        self.max_flip_mean = limit;
        self
    }

    /// The same with another limit on the FLIP error's 95th percentile.
    #[must_use]
    pub const fn with_max_flip_p95(mut self, limit: Option<f64>) -> Self {
        self.max_flip_p95 = limit;
        self
    }

    /// The same with FLIP computed for another number of pixels per degree.
    #[must_use]
    pub const fn with_flip_ppd(mut self, ppd: f64) -> Self {
        self.flip_ppd = ppd;
        self
    }

    /// Whether a FLIP limit is set (so FLIP must be computed).
    #[must_use]
    pub fn needs_flip(&self) -> bool {
        self.max_flip_mean.is_some() || self.max_flip_p95.is_some()
    }

    /// Whether the failing pixels' positions matter (clusters or density).
    #[must_use]
    pub fn needs_positions(&self) -> bool {
        self.min_cluster.is_some() || self.max_density.is_some()
    }

    /// Checks the ranges: threshold in [0, 1], percentages in [0, 100],
    /// `min_cluster` and the window ≥ 1, FLIP limits in [0, 1], `flip_ppd`
    /// finite and > 0. The error names the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, message: String| {
            Err(Error::input(Location::default().field(field), message))
        };
        if !(0.0..=1.0).contains(&self.threshold) {
            return bad(
                "threshold",
                format!("must be in [0, 1], got {}", self.threshold),
            );
        }
        if let FailOver::Percent(p) = self.fail_over {
            if !(0.0..=100.0).contains(&p) {
                return bad("fail_over_percent", format!("must be in [0, 100], got {p}"));
            }
        }
        if self.min_cluster == Some(0) {
            return bad("min_cluster", "must be at least 1 pixel, got 0".into());
        }
        if let Some(d) = self.max_density {
            if !(0.0..=100.0).contains(&d.percent) {
                return bad(
                    "max_density",
                    format!("must be in [0, 100] percent, got {}", d.percent),
                );
            }
            if d.window == 0 {
                return bad("density_window", "must be at least 1 pixel, got 0".into());
            }
        }
        for (field, limit) in [
            ("max_flip_mean", self.max_flip_mean),
            ("max_flip_p95", self.max_flip_p95),
        ] {
            if let Some(v) = limit {
                if !(0.0..=1.0).contains(&v) {
                    return bad(field, format!("must be in [0, 1] (FLIP units), got {v}"));
                }
            }
        }
        if !super::flip::valid_ppd(self.flip_ppd) {
            return bad(
                "ppd",
                format!(
                    "must be a positive number of pixels per degree, got {}",
                    self.flip_ppd
                ),
            );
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

    /// Whether `counted` failing pixels are within the count limit.
    #[must_use]
    pub fn count_accepts(&self, counted: u64, compared: u64) -> bool {
        match self.fail_over {
            FailOver::Pixels(n) => counted <= n,
            FailOver::Percent(_) => counted as f64 <= self.allowed(compared),
        }
    }

    /// The limit in words: `0`, `10`, `1% (= 20.5 pixels)`.
    pub(crate) fn limit_text(&self, compared: u64) -> String {
        match self.fail_over {
            FailOver::Pixels(n) => n.to_string(),
            FailOver::Percent(p) => format!("{p}% (= {} pixels)", self.allowed(compared)),
        }
    }

    /// The tolerance as a JSON object.
    pub(crate) fn to_json(self) -> String {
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
        match self.min_cluster {
            Some(n) => o.uint("min_cluster", u64::from(n)),
            None => o.null("min_cluster"),
        };
        match self.max_density {
            Some(d) => o
                .number("max_density", d.percent)
                .uint("density_window", u64::from(d.window)),
            None => o.null("max_density").null("density_window"),
        };
        for (key, limit) in [
            ("max_flip_mean", self.max_flip_mean),
            ("max_flip_p95", self.max_flip_p95),
        ] {
            match limit {
                Some(v) => o.number(key, v),
                None => o.null(key),
            };
        }
        o.number("flip_ppd", self.flip_ppd);
        o.finish()
    }
}
