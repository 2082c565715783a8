//! The verdict: metrics judged against a tolerance, rule by rule, and the
//! comparison as text and JSON (every number with its unit).
//!
//! ```text
//! count rule   fail_over   failing pixels ≤ limit         (pixels)
//!              min_cluster … counting only those in 8-connected
//!                          clusters of ≥ N failing pixels (pixels)
//! max_density  the densest W×W window's share of counted
//!              failing pixels ≤ P                         (percent)
//! max_flip_mean / max_flip_p95   FLIP ≤ limit             (FLIP units, [0, 1])
//! passed = every rule passes
//! decided by: when failing, the first failing rule (in the order above);
//!             when passing, the count rule, unless it is unlimited (then
//!             the first other rule)
//! ```
//!
//! What it does not do: measure (modules `pass`, `speckle`, `flip`).

use std::fmt::Write as _;

use super::json::JsonObject;
use super::{Metrics, Tolerance, SSIM_SIGMA, SSIM_WINDOW};

/// One of the rules a verdict checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// The count of failing pixels against `fail_over`.
    FailOver,
    /// The count of failing pixels in clusters of at least `min_cluster`
    /// pixels against `fail_over`.
    MinCluster,
    /// The densest window's share of failing pixels against `max_density`.
    MaxDensity,
    /// The mean FLIP error against `max_flip_mean`.
    MaxFlipMean,
    /// The FLIP error's 95th percentile against `max_flip_p95`.
    MaxFlipP95,
}

impl Rule {
    /// The rule's name as the tolerance key that sets it: `fail_over`,
    /// `min_cluster`, `max_density`, `max_flip_mean`, `max_flip_p95`.
    #[must_use]
    pub const fn key(self) -> &'static str {
        match self {
            Rule::FailOver => "fail_over",
            Rule::MinCluster => "min_cluster",
            Rule::MaxDensity => "max_density",
            Rule::MaxFlipMean => "max_flip_mean",
            Rule::MaxFlipP95 => "max_flip_p95",
        }
    }
}

/// One rule checked.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleCheck {
    /// Which rule.
    pub rule: Rule,
    /// Whether the value is within the limit.
    pub passed: bool,
    /// What was measured (`None`: not measured, which fails).
    pub value: Option<f64>,
    /// The limit.
    pub limit: f64,
    /// The unit of `value` and `limit`.
    pub unit: &'static str,
    /// The check in words, e.g. `3 failing pixels (limit 5): …`.
    pub text: String,
}

/// Metrics with a tolerance, and the verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// What was measured.
    pub metrics: Metrics,
    /// What was allowed.
    pub tolerance: Tolerance,
    /// Whether the metrics are within the tolerance: every rule passes.
    pub passed: bool,
    /// Every rule the tolerance sets, in the order they are checked.
    pub rules: Vec<RuleCheck>,
    /// The rule that decided the verdict (see the module docs).
    pub decided_by: Rule,
}

/// `10`, `0.1234`, …: a float with up to `digits` decimals, trailing zeros
/// dropped.
pub(crate) fn decimals(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `pixel` or `pixels`.
fn plural(n: u64) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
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

/// `(limit 5)` or `(not limited)`.
fn count_limit(t: &Tolerance, compared: u64) -> String {
    if t.fail_over.is_unlimited() {
        "(not limited)".into()
    } else {
        format!("(limit {})", t.limit_text(compared))
    }
}

/// Why pixels fail: `3 different by pixelmatch at threshold 0.1, 1 over max-delta 0`.
fn failing_why(m: &Metrics, t: &Tolerance) -> String {
    let mut why = format!(
        "{} different by pixelmatch at threshold {}",
        m.diff_pixels, t.threshold
    );
    if let Some(d) = t.max_delta {
        let _ = write!(why, ", {} over max-delta {d}", m.over_max_delta_pixels);
    }
    why
}

/// The count rule (fail_over, or min_cluster when set).
fn count_rule(m: &Metrics, t: &Tolerance) -> RuleCheck {
    let passed = t.count_accepts(m.counted_pixels, m.compared_pixels);
    let limit = count_limit(t, m.compared_pixels);
    let (rule, text) = match (t.min_cluster, &m.clusters) {
        (Some(n), Some(c)) => (
            Rule::MinCluster,
            format!(
                "{} failing pixel{} in clusters of at least {n} {limit}: {} failing in {} cluster{}, the largest {}; {}",
                m.counted_pixels,
                plural(m.counted_pixels),
                m.failing_pixels,
                c.count,
                plural(c.count),
                c.largest,
                failing_why(m, t)
            ),
        ),
        (Some(n), None) => (
            Rule::MinCluster,
            format!("clusters of at least {n} not measured"),
        ),
        (None, _) => (
            Rule::FailOver,
            format!(
                "{} failing pixel{} {limit}: {}",
                m.counted_pixels,
                plural(m.counted_pixels),
                failing_why(m, t)
            ),
        ),
    };
    let measured = t.min_cluster.is_none() || m.clusters.is_some();
    RuleCheck {
        rule,
        passed: passed && measured,
        value: measured.then_some(m.counted_pixels as f64),
        limit: t.allowed(m.compared_pixels),
        unit: "pixels",
        text,
    }
}

/// The densest-window rule, if set.
fn density_rule(m: &Metrics, t: &Tolerance) -> Option<RuleCheck> {
    let limit = t.max_density?;
    let check = match &m.density {
        Some(d) => RuleCheck {
            rule: Rule::MaxDensity,
            passed: d.percent <= limit.percent,
            value: Some(d.percent),
            limit: limit.percent,
            unit: "percent",
            text: format!(
                "{}% failing in the densest {}x{} window, at {},{} ({} pixel{}; limit {}%)",
                decimals(d.percent, 3),
                d.width,
                d.height,
                d.x,
                d.y,
                d.failing,
                plural(d.failing),
                limit.percent
            ),
        },
        None => not_measured(Rule::MaxDensity, limit.percent, "percent", "density"),
    };
    Some(check)
}

/// A rule whose value was not measured: it fails.
fn not_measured(rule: Rule, limit: f64, unit: &'static str, what: &str) -> RuleCheck {
    RuleCheck {
        rule,
        passed: false,
        value: None,
        limit,
        unit,
        text: format!("{what} not measured (limit {limit})"),
    }
}

/// The FLIP rules that are set.
fn flip_rules(m: &Metrics, t: &Tolerance) -> Vec<RuleCheck> {
    let mut out = Vec::new();
    for (rule, limit, what) in [
        (Rule::MaxFlipMean, t.max_flip_mean, "FLIP mean"),
        (Rule::MaxFlipP95, t.max_flip_p95, "FLIP 95th percentile"),
    ] {
        let Some(limit) = limit else { continue };
        let unit = "FLIP units in [0, 1]";
        out.push(match &m.flip {
            Some(f) => {
                let v = if rule == Rule::MaxFlipMean {
                    f.mean
                } else {
                    f.p95
                };
                RuleCheck {
                    rule,
                    passed: v <= limit,
                    value: Some(v),
                    limit,
                    unit,
                    text: format!("{what} {} (limit {limit})", decimals(v, 6)),
                }
            }
            None => not_measured(rule, limit, unit, what),
        });
    }
    out
}

impl Comparison {
    /// Judges metrics against a tolerance, rule by rule.
    #[must_use]
    pub fn new(metrics: Metrics, tolerance: Tolerance) -> Comparison {
        let mut rules = vec![count_rule(&metrics, &tolerance)];
        rules.extend(density_rule(&metrics, &tolerance));
        rules.extend(flip_rules(&metrics, &tolerance));
        let passed = rules.iter().all(|r| r.passed);
        let decided_by = match rules.iter().find(|r| !r.passed) {
            Some(r) => r.rule,
            None if tolerance.fail_over.is_unlimited() && rules.len() > 1 => rules[1].rule,
            None => rules[0].rule,
        };
        Comparison {
            metrics,
            tolerance,
            passed,
            rules,
            decided_by,
        }
    }

    /// The check of the rule that decided.
    fn deciding(&self) -> Option<&RuleCheck> {
        self.rules.iter().find(|r| r.rule == self.decided_by)
    }

    /// One line: `PASS: …` or `FAIL: …`, the deciding rule's check and its
    /// name, and the other failing rules.
    #[must_use]
    pub fn verdict(&self) -> String {
        let mut s = format!(
            "{}: {} (decided by {})",
            if self.passed { "PASS" } else { "FAIL" },
            self.deciding().map_or("", |r| r.text.as_str()),
            self.decided_by.key()
        );
        let others: Vec<&str> = self
            .rules
            .iter()
            .filter(|r| !r.passed && r.rule != self.decided_by)
            .map(|r| r.rule.key())
            .collect();
        if !others.is_empty() {
            let _ = write!(s, "; also failing: {}", others.join(", "));
        }
        s
    }

    /// The metrics on one line: `12 failing (limit 0), diff_pixels 10,
    /// changed 12, max Δ 3, PSNR 48.1 dB, SSIM 0.9993`, with the cluster,
    /// density and FLIP figures when measured.
    #[must_use]
    pub fn summary(&self) -> String {
        let m = &self.metrics;
        let t = &self.tolerance;
        let mut s = format!("{} failing", m.failing_pixels);
        if let Some(n) = t.min_cluster {
            let _ = write!(s, ", {} in clusters of ≥ {n}", m.counted_pixels);
        }
        let _ = write!(
            s,
            " {}, diff_pixels {}, changed {}, max Δ {}",
            count_limit(t, m.compared_pixels),
            m.diff_pixels,
            m.changed_pixels,
            m.max_channel_delta()
        );
        if let Some(d) = t.max_delta {
            let _ = write!(s, " (limit {d})");
        }
        if let Some(d) = &m.density {
            let _ = write!(s, ", densest {}% ", decimals(d.percent, 3));
            match t.max_density {
                Some(l) => {
                    let _ = write!(s, "(limit {}%)", l.percent);
                }
                None => s.push_str("(no limit)"),
            }
        }
        let _ = write!(s, ", {}", psnr_text(m.psnr));
        if let Some(ssim) = m.ssim {
            let _ = write!(s, ", SSIM {}", decimals(ssim, 6));
        }
        if let Some(f) = &m.flip {
            let _ = write!(
                s,
                ", FLIP mean {} p95 {} max {}",
                decimals(f.mean, 4),
                decimals(f.p95, 4),
                decimals(f.max, 4)
            );
        }
        s
    }

    /// The full report, several lines (no trailing newline), every number
    /// with its unit; the last line is the verdict.
    #[must_use]
    pub fn report(&self) -> String {
        let m = &self.metrics;
        let t = &self.tolerance;
        let levels = format!("levels of {}", m.bit_depth.max_level());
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
            "size {}x{} pixels, {}-bit, {} of {} pixels compared",
            m.width,
            m.height,
            m.bit_depth.bits(),
            m.compared_pixels,
            m.pixels
        );
        let _ = writeln!(
            s,
            "different (pixelmatch, threshold {}{}): {} pixels ({}% of compared), anti-aliased {}{}",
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
        let _ = write!(s, "changed in any channel: {} pixels", m.changed_pixels);
        if let Some(d) = t.max_delta {
            let _ = write!(s, ", over max-delta {d}: {}", m.over_max_delta_pixels);
        }
        s.push('\n');
        if let Some(c) = &m.clusters {
            let _ = writeln!(
                s,
                "clusters (8-connected) of failing pixels: {}, the largest {} pixels; in clusters of at least {}: {} pixels",
                c.count,
                c.largest,
                t.min_cluster.unwrap_or(1),
                m.counted_pixels
            );
        }
        if let Some(d) = &m.density {
            let _ = writeln!(
                s,
                "densest {}x{} window: {}% failing ({} pixels) at {},{}",
                d.width,
                d.height,
                decimals(d.percent, 3),
                d.failing,
                d.x,
                d.y
            );
        }
        let [r, g, b, a] = m.max_delta;
        let _ = writeln!(s, "max difference ({levels}): R {r}, G {g}, B {b}, A {a}");
        let _ = writeln!(
            s,
            "MAE {} {levels}, RMSE {} {levels} ({} channels), {}",
            decimals(m.mae, 6),
            decimals(m.rmse, 6),
            m.channels,
            psnr_text(m.psnr)
        );
        match m.ssim {
            Some(v) => {
                let _ = writeln!(
                    s,
                    "SSIM {} (luma, {SSIM_WINDOW}x{SSIM_WINDOW} Gaussian window, sigma {SSIM_SIGMA}; unitless, 1 = identical)",
                    decimals(v, 6)
                );
            }
            None => s.push_str("SSIM not computed\n"),
        }
        if let Some(f) = &m.flip {
            let _ = writeln!(
                s,
                "FLIP (LDR, {} pixels per degree, A is the reference): mean {}, 95th percentile {}, max {} (FLIP units in [0, 1])",
                decimals(f.ppd, 2),
                decimals(f.mean, 6),
                decimals(f.p95, 6),
                decimals(f.max, 6)
            );
        }
        for r in &self.rules {
            let _ = writeln!(
                s,
                "rule {}: {}, {}",
                r.rule.key(),
                if r.passed { "pass" } else { "FAIL" },
                r.text
            );
        }
        s.push_str(&self.verdict());
        s
    }

    /// Every metric, the tolerance, the rules and the verdict as one JSON
    /// object, with a `units` object naming the unit of every number;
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
            .uint("failing_pixels", m.failing_pixels)
            .uint("counted_pixels", m.counted_pixels);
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
        );
        self.speckle_json(&mut o);
        match &m.flip {
            Some(f) => o
                .number("flip_mean", f.mean)
                .number("flip_p95", f.p95)
                .number("flip_max", f.max)
                .number("flip_ppd", f.ppd),
            None => o
                .null("flip_mean")
                .null("flip_p95")
                .null("flip_max")
                .null("flip_ppd"),
        };
        o.raw("tolerance", &self.tolerance.to_json()).number(
            "allowed_failing_pixels",
            self.tolerance.allowed(m.compared_pixels),
        );
        o.raw("rules", &self.rules_json())
            .string("decided_by", self.decided_by.key())
            .string("verdict", if self.passed { "pass" } else { "fail" })
            .boolean("passed", self.passed)
            .string("reason", &self.verdict())
            .raw("units", &units_json(m.bit_depth.max_level()));
        o.finish()
    }

    /// `clusters` and `density` (objects or null).
    fn speckle_json(&self, o: &mut JsonObject) {
        let m = &self.metrics;
        match &m.clusters {
            Some(c) => o.raw(
                "clusters",
                &JsonObject::new()
                    .uint("count", c.count)
                    .uint("largest", c.largest)
                    .uint("tightest_passing_min_cluster", c.tightest_min_cluster)
                    .finish(),
            ),
            None => o.null("clusters"),
        };
        match &m.density {
            Some(d) => o.raw(
                "density",
                &JsonObject::new()
                    .uint("window_width", u64::from(d.width))
                    .uint("window_height", u64::from(d.height))
                    .uint("x", u64::from(d.x))
                    .uint("y", u64::from(d.y))
                    .uint("failing_pixels", d.failing)
                    .number("percent", d.percent)
                    .finish(),
            ),
            None => o.null("density"),
        };
    }

    /// The rules as a JSON array.
    fn rules_json(&self) -> String {
        let items: Vec<String> = self
            .rules
            .iter()
            .map(|r| {
                let mut o = JsonObject::new();
                o.string("rule", r.rule.key()).boolean("passed", r.passed);
                match r.value {
                    Some(v) => o.number("value", v),
                    None => o.null("value"),
                };
                o.number("limit", r.limit)
                    .string("unit", r.unit)
                    .string("text", &r.text)
                    .finish()
            })
            .collect();
        format!("[{}]", items.join(","))
    }
}

/// The unit of every number in the JSON object (keys as there; nested
/// objects as `object.key`).
fn units_json(max_level: u16) -> String {
    let levels = format!("levels of {max_level}");
    let mut o = JsonObject::new();
    for key in [
        "width",
        "height",
        "pixels",
        "compared_pixels",
        "diff_pixels",
        "aa_pixels",
        "changed_pixels",
        "over_max_delta_pixels",
        "failing_pixels",
        "counted_pixels",
        "allowed_failing_pixels",
    ] {
        o.string(key, "pixels");
    }
    o.string("bit_depth", "bits per sample")
        .string("max_delta", &levels)
        .string("mae", &levels)
        .string("rmse", &levels)
        .string("psnr_db", "dB")
        .string("ssim", "unitless, 1 = identical")
        .string("clusters", "pixels")
        .string("density.percent", "percent of the window's pixels")
        .string("density", "pixels")
        .string("flip_mean", "FLIP units in [0, 1]")
        .string("flip_p95", "FLIP units in [0, 1]")
        .string("flip_max", "FLIP units in [0, 1]")
        .string("flip_ppd", "pixels per degree of visual angle")
        .string("tolerance.threshold", "pixelmatch YIQ threshold in [0, 1]")
        .string("tolerance.max_delta", &levels)
        .string("tolerance.fail_over", "pixels")
        .string("tolerance.fail_over_percent", "percent of compared pixels")
        .string("tolerance.min_cluster", "pixels")
        .string("tolerance.max_density", "percent of the window's pixels")
        .string("tolerance.density_window", "pixels")
        .string("tolerance.max_flip_mean", "FLIP units in [0, 1]")
        .string("tolerance.max_flip_p95", "FLIP units in [0, 1]")
        .string("tolerance.flip_ppd", "pixels per degree of visual angle")
        .string("rules", "each rule's own unit");
    o.finish()
}
