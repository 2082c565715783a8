//! One axis of a plot: its scale (linear or logarithmic), range, label
//! with unit, where its ticks go and how they are written.
//!
//! ```text
//!  linear  0    0.2   0.4   0.6   0.8   1     major step 1, 2, 2.5 or 5 × 10^k,
//!          ├──┬──┼──┬──┼──┬──┼──┬──┼──┬──┤     minor ticks halfway
//!  log     10⁻³     10⁻²     10⁻¹     1       majors at the decades (every
//!          ├┬┬┬┬┼┼┼┼┼┬┬┬┬┼┼┼┼┼┬┬┬┬┼┼┼┼┤       few for a long range), minors
//!                                             at 2..9 × 10^k
//! ```
//!
//! A value's place along the axis is its [`Axis::fraction`]: 0 at `min`,
//! 1 at `max`, linear in v or in log₁₀ v. Tick values are exact decimals
//! (0.6, not 3 × 0.2 = 0.6000000000000001): a tick is an integer multiple
//! of the step's mantissa scaled by a power of ten built from exact
//! products, so it is the double nearest the decimal. Logarithms go
//! through libm: the same ticks and positions everywhere.
//!
//! What it does not do: pixels (module `layout` maps fractions into a plot
//! area) or drawing (module `figure`).

/// How values map to positions along an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Position linear in the value.
    Linear,
    /// Position linear in log₁₀ of the value; only positive values have a
    /// place.
    Log,
}

/// Where an axis's ticks go.
#[derive(Debug, Clone, PartialEq)]
pub enum Ticks {
    /// Chosen from the range: round numbers 1, 2, 2.5 or 5 × 10^k apart
    /// with minor ticks halfway (linear), or the decades with minor ticks
    /// at 2..9 × 10^k (log; 1, 2, 5 × 10^k for a range under a decade).
    Auto,
    /// Exactly these values, no minor ticks.
    At(Vec<f64>),
}

/// One axis: scale, range, label, unit and ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Linear or logarithmic.
    pub scale: Scale,
    /// The value at the start (left or bottom) of the axis.
    pub min: f64,
    /// The value at the end (right or top); greater than `min`.
    pub max: f64,
    /// What the axis shows ("time", "RMSE"); may be empty.
    pub label: String,
    /// The unit, shown after the label in parentheses ("ms").
    pub unit: Option<String>,
    /// Where the ticks go.
    pub ticks: Ticks,
}

/// Tick spacing (or a tick): `mantissa` × 10^`exp`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Step {
    mantissa: f64,
    exp: i32,
}

impl Step {
    /// `k` steps, as the double nearest the decimal k·mantissa·10^exp.
    fn times(self, k: f64) -> f64 {
        scaled(k * self.mantissa, self.exp)
    }
    fn value(self) -> f64 {
        self.times(1.0)
    }
}

/// 10^e, exact for |e| ≤ 22 (products of exact integers; a negative power
/// is one correctly rounded division).
#[must_use]
pub fn pow10(e: i32) -> f64 {
    let mut p = 1.0;
    for _ in 0..e.unsigned_abs().min(400) {
        p *= 10.0;
    }
    if e < 0 {
        1.0 / p
    } else {
        p
    }
}

/// m·10^e, correctly rounded for an integer (or half-integer) m and
/// |e| ≤ 22.
fn scaled(m: f64, e: i32) -> f64 {
    if e < 0 {
        m / pow10(-e)
    } else {
        m * pow10(e)
    }
}

/// The round step for about `target` intervals over `span` (> 0): the
/// smallest of 1, 2, 2.5, 5 × 10^k at least span/target.
fn linear_step(span: f64, target: f64) -> Step {
    let raw = span / target;
    let mut exp = 0;
    while raw < pow10(exp) && exp > -300 {
        exp -= 1;
    }
    while raw >= pow10(exp + 1) && exp < 300 {
        exp += 1;
    }
    let p = pow10(exp);
    for mantissa in [1.0, 2.0, 2.5, 5.0] {
        if mantissa * p >= raw * (1.0 - 1e-12) {
            return Step { mantissa, exp };
        }
    }
    Step {
        mantissa: 1.0,
        exp: exp + 1,
    }
}

/// Integer k range with k·step in [min, max] (a hair of slack for
/// rounding).
fn multiples(min: f64, max: f64, step: f64) -> std::ops::RangeInclusive<i64> {
    let lo = (min / step - 1e-9).ceil() as i64;
    let hi = (max / step + 1e-9).floor() as i64;
    lo..=hi
}

/// log₁₀ through libm.
fn log10(v: f64) -> f64 {
    libm::log10(v)
}

/// The decades k with 10^k in [min, max].
fn decades(min: f64, max: f64) -> std::ops::RangeInclusive<i32> {
    let lo = (log10(min) - 1e-9).ceil() as i32;
    let hi = (log10(max) + 1e-9).floor() as i32;
    lo..=hi
}

/// A number with up to 6 significant digits, no trailing zeros, never in
/// exponent form, "-0" written "0".
#[must_use]
pub fn number(x: f64) -> String {
    let rounded: f64 = format!("{x:.5e}").parse().unwrap_or(x);
    if rounded == 0.0 {
        return "0".to_owned();
    }
    format!("{rounded}")
}

/// An integer in superscript digits (with a superscript minus).
#[must_use]
pub fn superscript(k: i32) -> String {
    const DIGITS: [char; 10] = [
        '\u{2070}', '\u{b9}', '\u{b2}', '\u{b3}', '\u{2074}', '\u{2075}', '\u{2076}', '\u{2077}',
        '\u{2078}', '\u{2079}',
    ];
    let mut s = String::new();
    if k < 0 {
        s.push('\u{207b}');
    }
    for d in k.unsigned_abs().to_string().bytes() {
        s.push(DIGITS[usize::from(d - b'0')]);
    }
    s
}

impl Axis {
    /// A linear axis over [min, max] with automatic ticks.
    #[must_use]
    pub fn linear(min: f64, max: f64, label: &str) -> Axis {
        Axis {
            scale: Scale::Linear,
            min,
            max,
            label: label.to_owned(),
            unit: None,
            ticks: Ticks::Auto,
        }
    }

    /// A logarithmic axis over [min, max] (0 < min < max) with decade
    /// ticks.
    #[must_use]
    pub fn log(min: f64, max: f64, label: &str) -> Axis {
        Axis {
            scale: Scale::Log,
            ..Axis::linear(min, max, label)
        }
    }

    /// An axis whose range covers `values`, widened to whole major ticks
    /// ([`Axis::nice`]). Non-finite values, and on a log axis values ≤ 0,
    /// are left out; with none left the range is [0, 1] (linear) or
    /// [1, 10] (log), and one value alone gets a range around it.
    #[must_use]
    pub fn fit(scale: Scale, values: &[f64], label: &str) -> Axis {
        let ok = |v: f64| v.is_finite() && (scale == Scale::Linear || v > 0.0);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in values.iter().filter(|&&v| ok(v)) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        let (min, max) = if lo < hi {
            (lo, hi)
        } else if lo == hi {
            // One value: a range around it.
            match scale {
                Scale::Linear => (lo - lo.abs().max(1.0) / 2.0, hi + hi.abs().max(1.0) / 2.0),
                Scale::Log => (lo / 2.0, hi * 2.0),
            }
        } else {
            // No values (lo = ∞, hi = −∞).
            match scale {
                Scale::Linear => (0.0, 1.0),
                Scale::Log => (1.0, 10.0),
            }
        };
        Axis {
            scale,
            ..Axis::linear(min, max, label)
        }
        .nice()
    }

    /// The same axis with a unit.
    #[must_use]
    pub fn with_unit(mut self, unit: &str) -> Axis {
        self.unit = Some(unit.to_owned());
        self
    }

    /// The same axis with ticks at exactly `values`.
    #[must_use]
    pub fn with_ticks(mut self, values: Vec<f64>) -> Axis {
        self.ticks = Ticks::At(values);
        self
    }

    /// The range widened outward to whole major ticks: to multiples of the
    /// round step (linear) or to decades (log). A valid range only.
    #[must_use]
    pub fn nice(mut self) -> Axis {
        if !self.is_valid() {
            return self;
        }
        match self.scale {
            Scale::Linear => {
                let step = linear_step(self.max - self.min, 5.0);
                let s = step.value();
                self.min = step.times((self.min / s + 1e-9).floor());
                self.max = step.times((self.max / s - 1e-9).ceil());
            }
            Scale::Log => {
                self.min = pow10((log10(self.min) + 1e-9).floor() as i32);
                self.max = pow10((log10(self.max) - 1e-9).ceil() as i32);
            }
        }
        self
    }

    /// Whether the range can be drawn: finite, min < max, and min > 0 on
    /// a log axis.
    #[must_use]
    pub fn is_valid(&self) -> bool {
        self.min.is_finite()
            && self.max.is_finite()
            && self.min < self.max
            && (self.scale == Scale::Linear || self.min > 0.0)
    }

    /// The label with its unit: "time (ms)".
    #[must_use]
    pub fn title(&self) -> String {
        match &self.unit {
            Some(u) if self.label.is_empty() => format!("({u})"),
            Some(u) => format!("{} ({u})", self.label),
            None => self.label.clone(),
        }
    }

    /// Where `v` lies along the axis: 0 at `min`, 1 at `max`, beyond for
    /// values outside. `None` where it has no place: a non-finite value,
    /// v ≤ 0 on a log axis, or an invalid range.
    #[must_use]
    pub fn fraction(&self, v: f64) -> Option<f64> {
        if !self.is_valid() || !v.is_finite() {
            return None;
        }
        match self.scale {
            Scale::Linear => Some((v - self.min) / (self.max - self.min)),
            Scale::Log if v > 0.0 => {
                let lo = log10(self.min);
                Some((log10(v) - lo) / (log10(self.max) - lo))
            }
            Scale::Log => None,
        }
    }

    /// The labelled ticks, in increasing order.
    #[must_use]
    pub fn major_ticks(&self) -> Vec<f64> {
        if !self.is_valid() {
            return Vec::new();
        }
        match (&self.ticks, self.scale) {
            (Ticks::At(v), _) => v
                .iter()
                .copied()
                .filter(|&t| {
                    self.fraction(t)
                        .is_some_and(|f| (-1e-9..=1.0 + 1e-9).contains(&f))
                })
                .collect(),
            (Ticks::Auto, Scale::Linear) => {
                let step = linear_step(self.max - self.min, 5.0);
                multiples(self.min, self.max, step.value())
                    .map(|k| step.times(k as f64))
                    .collect()
            }
            (Ticks::Auto, Scale::Log) => self.log_majors(),
        }
    }

    /// Decades, every `stride`-th for a long range, or 1, 2, 5 × 10^k
    /// when fewer than two decades fall in the range.
    fn log_majors(&self) -> Vec<f64> {
        let d = decades(self.min, self.max);
        let n = (d.end() - d.start() + 1).max(0);
        if n < 2 {
            let mut out = Vec::new();
            for e in (log10(self.min).floor() as i32)..=(log10(self.max).ceil() as i32) {
                for m in [1.0, 2.0, 5.0] {
                    let v = scaled(m, e);
                    if v >= self.min * (1.0 - 1e-9) && v <= self.max * (1.0 + 1e-9) {
                        out.push(v);
                    }
                }
            }
            return out;
        }
        let stride = (n + 7) / 8;
        d.filter(|e| e.rem_euclid(stride) == 0).map(pow10).collect()
    }

    /// The unlabelled ticks: halfway between the majors (linear), or
    /// 2..9 × 10^k and the decades skipped by a stride (log); none for
    /// ticks given with [`Axis::with_ticks`].
    #[must_use]
    pub fn minor_ticks(&self) -> Vec<f64> {
        if !self.is_valid() || self.ticks != Ticks::Auto {
            return Vec::new();
        }
        let majors = self.major_ticks();
        let inside = |v: f64| {
            self.fraction(v)
                .is_some_and(|f| (1e-9..=1.0 - 1e-9).contains(&f))
                && !majors
                    .iter()
                    .any(|&m| (m - v).abs() <= 1e-9 * m.abs().max(v.abs()))
        };
        match self.scale {
            Scale::Linear => {
                let step = linear_step(self.max - self.min, 5.0);
                let half = Step {
                    mantissa: step.mantissa / 2.0,
                    exp: step.exp,
                };
                multiples(self.min, self.max, half.value())
                    .filter(|k| k.rem_euclid(2) == 1)
                    .map(|k| half.times(k as f64))
                    .filter(|&v| inside(v))
                    .collect()
            }
            Scale::Log => {
                let lo = log10(self.min).floor() as i32;
                let hi = log10(self.max).ceil() as i32;
                let d = decades(self.min, self.max);
                let strided = (d.end() - d.start() + 1) > 8;
                let mut out = Vec::new();
                for e in lo..=hi {
                    if strided {
                        out.push(pow10(e));
                    } else {
                        out.extend((2..=9).map(|m| scaled(f64::from(m), e)));
                    }
                }
                out.into_iter().filter(|&v| inside(v)).collect()
            }
        }
    }

    /// How a tick value is written: [`number`] on a linear axis and on a
    /// log axis whose ticks all lie in [10⁻³, 10⁵); else powers of ten,
    /// "10⁻⁶" or "2·10⁻⁶".
    #[must_use]
    pub fn tick_label(&self, v: f64) -> String {
        if self.scale == Scale::Linear || !self.powers_of_ten() {
            return number(v);
        }
        let e = (log10(v) + 1e-9).floor() as i32;
        let m = v / pow10(e);
        let power = format!("10{}", superscript(e));
        if (m - 1.0).abs() < 1e-6 {
            power
        } else {
            format!("{}\u{b7}{power}", number(m))
        }
    }

    /// Whether the log axis writes its ticks as powers of ten.
    fn powers_of_ten(&self) -> bool {
        self.major_ticks()
            .iter()
            .any(|&t| !(1e-3 * (1.0 - 1e-9)..1e5).contains(&t))
    }

    /// The major ticks with their labels.
    #[must_use]
    pub fn tick_labels(&self) -> Vec<(f64, String)> {
        self.major_ticks()
            .into_iter()
            .map(|t| (t, self.tick_label(t)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_exact_round_decimals() {
        // 0.6 and 0.3 are the doubles nearest the decimals, not 3 × 0.2.
        let a = Axis::linear(0.0, 1.0, "");
        assert_eq!(a.major_ticks(), [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(a.minor_ticks(), [0.1, 0.3, 0.5, 0.7, 0.9]);
        assert_eq!(Axis::linear(0.0, 2.0, "").major_ticks().len(), 5);
        // 1.3/5 = 0.26 rounds up to the step 0.5.
        let a = Axis::linear(0.0, 1.3, "").nice();
        assert_eq!((a.min, a.max), (0.0, 1.5));
        assert_eq!(a.major_ticks(), [0.0, 0.5, 1.0, 1.5]);
        // A range not starting at 0, with 2.5 steps.
        let a = Axis::linear(-3.0, 9.0, "");
        assert_eq!(a.major_ticks(), [-2.5, 0.0, 2.5, 5.0, 7.5]);
        assert_eq!(a.minor_ticks()[0], -1.25);
        let a = Axis::linear(-3.0, 9.0, "").nice();
        assert_eq!((a.min, a.max), (-5.0, 10.0));
        // Large and tiny spans.
        assert_eq!(
            Axis::linear(0.0, 65535.0, "").major_ticks(),
            [0.0, 20000.0, 40000.0, 60000.0]
        );
        assert_eq!(
            Axis::linear(1e-6, 5e-6, "").major_ticks(),
            [1e-6, 2e-6, 3e-6, 4e-6, 5e-6]
        );
    }

    #[test]
    fn log_ticks_are_decades_with_minor_ticks_between() {
        let a = Axis::log(1e-3, 1.0, "");
        assert_eq!(a.major_ticks(), [1e-3, 1e-2, 0.1, 1.0]);
        let minor = a.minor_ticks();
        assert_eq!(minor.len(), 3 * 8);
        assert_eq!(&minor[..3], &[2e-3, 3e-3, 4e-3]);
        assert_eq!(minor[23], 0.9);
        // A range inside a decade: 1, 2, 5 × 10^k.
        assert_eq!(Axis::log(0.15, 0.9, "").major_ticks(), [0.2, 0.5]);
        // A long range: every other decade, the rest minor.
        let a = Axis::log(1e-10, 1e5, "");
        let majors = a.major_ticks();
        assert_eq!(majors.len(), 8);
        assert_eq!(majors[0], 1e-10);
        assert_eq!(majors[7], 1e4);
        assert!(a.minor_ticks().contains(&1e-9));
        // Fitting covers the data with whole decades.
        let a = Axis::fit(Scale::Log, &[0.03, 250.0, -1.0, f64::NAN], "t");
        assert_eq!((a.min, a.max), (0.01, 1000.0));
        // One value: a range around it; none: the default range.
        let a = Axis::fit(Scale::Log, &[0.3], "t");
        assert_eq!((a.min, a.max), (0.1, 1.0));
        let a = Axis::fit(Scale::Linear, &[4.0], "t");
        assert_eq!((a.min, a.max), (2.0, 6.0));
        let a = Axis::fit(Scale::Log, &[0.0, -2.0], "t");
        assert_eq!((a.min, a.max), (1.0, 10.0));
    }

    #[test]
    fn tick_labels() {
        let a = Axis::log(1e-3, 100.0, "");
        let labels: Vec<String> = a.tick_labels().into_iter().map(|t| t.1).collect();
        assert_eq!(labels, ["0.001", "0.01", "0.1", "1", "10", "100"]);
        let a = Axis::log(1e-7, 1e-5, "");
        assert_eq!(a.tick_label(1e-6), "10\u{207b}\u{2076}");
        assert_eq!(a.tick_label(2e-6), "2\u{b7}10\u{207b}\u{2076}");
        assert_eq!(Axis::log(1.0, 1e6, "").tick_label(1e6), "10\u{2076}");
        assert_eq!(superscript(-12), "\u{207b}\u{b9}\u{b2}");
        assert_eq!(number(0.6000000000000001), "0.6");
        assert_eq!(number(2.0000000000000004), "2");
        assert_eq!(number(1.018_225_2), "1.01823");
        assert_eq!(number(-0.0), "0");
        assert_eq!(
            Axis::linear(0.0, 1.0, "time").with_unit("ms").title(),
            "time (ms)"
        );
    }

    #[test]
    fn fractions() {
        let a = Axis::linear(-1.0, 3.0, "");
        assert_eq!(a.fraction(-1.0), Some(0.0));
        assert_eq!(a.fraction(1.0), Some(0.5));
        assert_eq!(a.fraction(5.0), Some(1.5));
        let l = Axis::log(0.01, 100.0, "");
        assert_eq!(l.fraction(0.01), Some(0.0));
        assert_eq!(l.fraction(1.0), Some(0.5));
        assert_eq!(l.fraction(100.0), Some(1.0));
        assert_eq!(l.fraction(0.0), None);
        assert_eq!(l.fraction(f64::NAN), None);
        assert_eq!(Axis::log(0.0, 1.0, "").fraction(0.5), None);
        assert!(Axis::log(0.0, 1.0, "").major_ticks().is_empty());
        // Explicit ticks outside the range are dropped.
        let a = Axis::linear(0.0, 255.0, "").with_ticks(vec![0.0, 128.0, 255.0, 300.0]);
        assert_eq!(a.major_ticks(), [0.0, 128.0, 255.0]);
        assert!(a.minor_ticks().is_empty());
    }
}
