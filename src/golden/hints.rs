//! Tolerance hints: for a passing scene, the `[check]` keys that could be
//! tighter and still pass.
//!
//! ```text
//! for each key the scene (or a region) sets, over the comparisons it
//! governs (the scene's: the pixels outside every region and each region
//! that does not set the key itself; a region's: its own):
//!   max_delta     d  → largest |Δ| measured, if smaller
//!   fail_over     n  → the most counted failing pixels, if fewer
//!   min_cluster   N  → the smallest min_cluster that still passes, if smaller
//!   max_density   P  → the densest window's percent, rounded up to 0.01
//!   max_flip_mean / max_flip_p95 → the measured value rounded up to 1e-4
//! ```
//!
//! Each hint holds with the other keys as they are: a tighter value of one
//! key passes on this render. What it does not do: change a file, or hint
//! for the suite's own (command line) tolerance.

use crate::diff::Comparison;
use crate::scene::CheckSettings;

use super::{GoldenCheck, GoldenStatus};

/// `v` rounded up to `digits` decimals.
fn round_up(v: f64, digits: i32) -> f64 {
    let scale = libm::pow(10.0, f64::from(digits));
    libm::ceil(v * scale - 1e-9) / scale
}

/// The hints for one table (`prefix` is `""` or `regions[i].`) over the
/// comparisons it governs.
fn table_hints(
    prefix: &str,
    keys: &CheckSettings,
    governed: &[&Comparison],
    out: &mut Vec<String>,
) {
    if governed.is_empty() {
        return;
    }
    let max_of = |f: &dyn Fn(&Comparison) -> Option<f64>| -> Option<f64> {
        governed
            .iter()
            .map(|c| f(c))
            .try_fold(f64::NEG_INFINITY, |acc, v| v.map(|v| acc.max(v)))
    };
    if let Some(d) = keys.max_delta {
        let largest = governed
            .iter()
            .map(|c| c.metrics.max_channel_delta())
            .max()
            .unwrap_or(0);
        if largest < d {
            let levels = governed[0].metrics.bit_depth.max_level();
            out.push(format!(
                "{prefix}max_delta = {largest} (now {d}; the largest difference is {largest} of {levels} levels)"
            ));
        }
    }
    if let Some(n) = keys.fail_over {
        let most = governed
            .iter()
            .map(|c| c.metrics.counted_pixels)
            .max()
            .unwrap_or(0);
        if most < u64::from(n) {
            out.push(format!(
                "{prefix}fail_over = {most} (now {n}; {most} failing pixels count)"
            ));
        }
    }
    if let Some(n) = keys.min_cluster {
        let needed = max_of(&|c| c.metrics.clusters.map(|k| k.tightest_min_cluster as f64));
        if let Some(t) = needed.filter(|&t| t < f64::from(n)) {
            out.push(format!(
                "{prefix}min_cluster = {t} (now {n}; still passes with clusters of {t} pixels counted)"
            ));
        }
    }
    if let Some(p) = keys.max_density {
        if let Some(d) = max_of(&|c| c.metrics.density.map(|d| d.percent)) {
            let tighter = round_up(d, 2);
            if tighter < p {
                out.push(format!(
                    "{prefix}max_density = {tighter} (now {p}; the densest window has {d}% failing)"
                ));
            }
        }
    }
    for (key, limit, pick) in [
        ("max_flip_mean", keys.max_flip_mean, 0),
        ("max_flip_p95", keys.max_flip_p95, 1),
    ] {
        let Some(limit) = limit else { continue };
        let measured = max_of(&|c| {
            c.metrics
                .flip
                .map(|f| if pick == 0 { f.mean } else { f.p95 })
        });
        if let Some(v) = measured {
            let tighter = round_up(v, 4);
            if tighter < limit {
                out.push(format!(
                    "{prefix}{key} = {tighter} (now {limit}; measured {v:.6} FLIP units)"
                ));
            }
        }
    }
}

/// Whether a region's table sets the key a scene-level hint is about.
fn sets(keys: &CheckSettings, key: &str) -> bool {
    match key {
        "max_delta" => keys.max_delta.is_some(),
        // A region with a density or FLIP limit and no fail_over of its
        // own is not count-limited at all.
        "fail_over" => {
            keys.fail_over.is_some()
                || keys.max_density.is_some()
                || keys.max_flip_mean.is_some()
                || keys.max_flip_p95.is_some()
        }
        "min_cluster" => keys.min_cluster.is_some(),
        "max_density" => keys.max_density.is_some(),
        "max_flip_mean" => keys.max_flip_mean.is_some(),
        "max_flip_p95" => keys.max_flip_p95.is_some(),
        _ => false,
    }
}

/// The hints for a check that passed (none for one that did not): each a
/// phrase `key = value (why)`, the scene's keys first, then each region's
/// as `regions[i].key = value (…)`.
#[must_use]
pub fn tighter_tolerances(check: &GoldenCheck, settings: &CheckSettings) -> Vec<String> {
    let GoldenStatus::Compared(rest) = &check.status else {
        return Vec::new();
    };
    if !check.passed() {
        return Vec::new();
    }
    let mut out = Vec::new();
    // Scene keys, one at a time: the rest and the regions that inherit it.
    for key in [
        "max_delta",
        "fail_over",
        "min_cluster",
        "max_density",
        "max_flip_mean",
        "max_flip_p95",
    ] {
        if !sets(settings, key) {
            continue;
        }
        let mut governed: Vec<&Comparison> = vec![rest];
        for (part, region) in check.parts.iter().zip(&settings.regions) {
            if let Some(c) = &part.comparison {
                if !sets(&region.tolerances, key) {
                    governed.push(c);
                }
            }
        }
        let only = only_key(settings, key);
        table_hints("", &only, &governed, &mut out);
    }
    for (i, (part, region)) in check.parts.iter().zip(&settings.regions).enumerate() {
        if let Some(c) = &part.comparison {
            table_hints(
                &format!("regions[{i}]."),
                &region.tolerances,
                &[c],
                &mut out,
            );
        }
    }
    out
}

/// The table with only `key` kept.
fn only_key(s: &CheckSettings, key: &str) -> CheckSettings {
    let mut t = CheckSettings::default();
    match key {
        "max_delta" => t.max_delta = s.max_delta,
        "fail_over" => t.fail_over = s.fail_over,
        "min_cluster" => t.min_cluster = s.min_cluster,
        "max_density" => t.max_density = s.max_density,
        "max_flip_mean" => t.max_flip_mean = s.max_flip_mean,
        "max_flip_p95" => t.max_flip_p95 = s.max_flip_p95,
        _ => {}
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diff::{self, Ignore, Image, Tolerance};
    use std::path::PathBuf;

    fn checked(a: &Image, b: &Image, t: &Tolerance) -> GoldenCheck {
        GoldenCheck {
            path: PathBuf::from("g.png"),
            golden: Some(a.clone()),
            status: GoldenStatus::Compared(Box::new(
                diff::compare(a, b, t, &Ignore::NONE).unwrap(),
            )),
            parts: Vec::new(),
        }
    }

    #[test]
    fn hints_name_tighter_values() {
        let a = Image::from_rgb8(4, 1, &[10; 12]).unwrap();
        let b = Image::from_rgb8(4, 1, &[10, 10, 11, 10, 10, 10, 10, 10, 10, 10, 10, 10]).unwrap();
        let keys = CheckSettings {
            max_delta: Some(3),
            fail_over: Some(5),
            ..CheckSettings::default()
        };
        let t = super::super::scene_tolerance(Tolerance::EXACT, &keys);
        let c = checked(&a, &b, &t);
        assert!(c.passed());
        assert_eq!(
            tighter_tolerances(&c, &keys),
            vec![
                "max_delta = 1 (now 3; the largest difference is 1 of 255 levels)".to_string(),
                "fail_over = 0 (now 5; 0 failing pixels count)".to_string(),
            ]
        );
        // Already tight: no hint. Failing: no hint.
        let tight = CheckSettings {
            max_delta: Some(1),
            ..CheckSettings::default()
        };
        let t = super::super::scene_tolerance(Tolerance::EXACT, &tight);
        assert!(tighter_tolerances(&checked(&a, &b, &t), &tight).is_empty());
        let t = super::super::scene_tolerance(Tolerance::EXACT, &CheckSettings::default());
        assert!(tighter_tolerances(&checked(&a, &b, &t), &keys).is_empty());
        assert_eq!(round_up(0.012301, 4), 0.0124);
        assert_eq!(round_up(0.0123, 4), 0.0123);
    }
}
