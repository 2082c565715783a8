//! Intensity levels: the n + 1 intensities a display channel can show, and
//! the choice of level for a linear intensity.
//!
//! - **Linear** levels: I_k = k / n, k = 0..n.
//! - **Logarithmic** levels (the reference's "Intensity levels"): a constant
//!   ratio between successive levels, so that each step looks the same:
//!   I_k = r^k·I_0 with r = (1/I_0)^(1/n), so that I_n = 1. They are
//!   computed as I_k = I_0^((n−k)/n), one `libm::pow` each, which is exact at
//!   both ends (I_0 and 1).
//!
//! Choosing a level is done in linear light. A value v between two levels,
//! I_k ≤ v < I_(k+1), is at position f = (v − I_k)/(I_(k+1) − I_k) of its
//! step, and goes up to level k+1 when f ≥ t for a threshold t ∈ (0, 1]:
//! t = ½ picks the nearest level in intensity (ties go up, like rounding
//! half up), a dither matrix supplies varying t. Deciding in linear light is
//! what makes dithering keep the mean: a region whose pixels are split
//! between I_k and I_(k+1) in the proportions (1−f, f) emits on average
//! exactly v. Values below the lowest level show as level 0 (I_0 is the
//! darkest the logarithmic display shows: black is shown as I_0), values
//! above 1 as level n; NaN as level 0.
//!
//! The choice is a table look-up, never a transcendental: linear levels are
//! found by one multiply and a floor, exactly as the plain
//! byte = ⌊255·v + ½⌋ conversion does; logarithmic levels by indexing a
//! table with the value's own bits (its exponent and leading mantissa bits,
//! which are a piecewise-linear logarithm) and a short binary search in the
//! few levels that bucket holds.
//!
//! What it does not do: voltages, gamma or stored values (modules `gamma`
//! and `lut`), or dithering itself (module `dither`).

/// How the levels of one channel are spaced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spacing {
    /// I_k = k / n.
    Linear,
    /// I_k = r^k·I_0 with this I_0 ∈ (0, 1).
    Logarithmic {
        /// The lowest level I_0.
        min_intensity: f64,
    },
}

/// The levels of one channel and the look-up that picks among them.
#[derive(Debug, Clone, PartialEq)]
pub struct Levels {
    spacing: Spacing,
    /// I_0 ..= I_n, strictly increasing, I_n = 1.
    values: Vec<f64>,
    /// n as a float (linear levels).
    n: f64,
    /// Logarithmic levels: for bucket b, the largest k with I_k ≤ the
    /// bucket's smallest value; `index[b + 1]` bounds the search above.
    index: Vec<u32>,
    /// Bits of an f64 dropped to form a bucket number.
    shift: u32,
    /// The bucket number of I_0.
    base: u64,
}

/// At most this many buckets per channel for logarithmic levels.
const MAX_BUCKETS: u64 = 1 << 16;

impl Levels {
    /// `count` = n + 1 linearly spaced levels, `count` ≥ 2.
    #[must_use]
    pub fn linear(count: u32) -> Levels {
        let count = count.max(2);
        let n = f64::from(count - 1);
        let values = (0..count).map(|k| f64::from(k) / n).collect();
        Levels {
            spacing: Spacing::Linear,
            values,
            n,
            index: Vec::new(),
            shift: 0,
            base: 0,
        }
    }

    /// `count` = n + 1 logarithmically spaced levels from `min_intensity`
    /// (I_0, in (0, 1)) to 1. `count` ≥ 2; an I_0 outside (0, 1) is taken
    /// as the nearest valid value (validation rejects it before this).
    #[must_use]
    pub fn logarithmic(count: u32, min_intensity: f64) -> Levels {
        let count = count.max(2);
        let i0 = if min_intensity > 0.0 {
            min_intensity.min(1.0 - f64::EPSILON)
        } else {
            f64::MIN_POSITIVE
        };
        let n = count - 1;
        let nf = f64::from(n);
        let mut values: Vec<f64> = (0..count)
            .map(|k| {
                if k == 0 {
                    i0
                } else if k == n {
                    1.0
                } else {
                    libm::pow(i0, f64::from(n - k) / nf)
                }
            })
            .collect();
        // Rounding can never make neighbours equal for valid inputs, but
        // keep the invariant (strictly increasing) whatever happens.
        for k in 1..values.len() {
            if values[k] <= values[k - 1] {
                values[k] = next_up(values[k - 1]);
            }
        }
        let mut levels = Levels {
            spacing: Spacing::Logarithmic { min_intensity: i0 },
            values,
            n: nf,
            index: Vec::new(),
            shift: 0,
            base: 0,
        };
        levels.build_index();
        levels
    }

    /// The bucket table of logarithmic levels: buckets are runs of f64 bit
    /// patterns between I_0 and 1 (positive floats order like their bits),
    /// as fine as [`MAX_BUCKETS`] allows.
    fn build_index(&mut self) {
        let lo = self.values[0].to_bits();
        let hi = 1.0f64.to_bits();
        let mut shift = 0;
        while ((hi >> shift) - (lo >> shift)) >= MAX_BUCKETS {
            shift += 1;
        }
        self.shift = shift;
        self.base = lo >> shift;
        let buckets = ((hi >> shift) - self.base + 1) as usize;
        let mut index = Vec::with_capacity(buckets + 1);
        let mut k = 0usize;
        for b in 0..buckets as u64 {
            // The smallest f64 of bucket b (at least I_0).
            let first = f64::from_bits(((self.base + b) << shift).max(lo));
            while k + 1 < self.values.len() && self.values[k + 1] <= first {
                k += 1;
            }
            index.push(k as u32);
        }
        index.push((self.values.len() - 1) as u32);
        self.index = index;
    }

    /// How the levels are spaced.
    #[must_use]
    pub fn spacing(&self) -> Spacing {
        self.spacing
    }

    /// The number of levels, n + 1.
    #[must_use]
    pub fn count(&self) -> usize {
        self.values.len()
    }

    /// The level intensities I_0 ..= I_n (strictly increasing, I_n = 1).
    #[must_use]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The ratio r of successive logarithmic levels, (1/I_0)^(1/n); `None`
    /// for linear levels.
    #[must_use]
    pub fn ratio(&self) -> Option<f64> {
        match self.spacing {
            Spacing::Linear => None,
            Spacing::Logarithmic { min_intensity } => {
                Some(libm::pow(1.0 / min_intensity, 1.0 / self.n))
            }
        }
    }

    /// The level shown for linear intensity `v` with threshold `t`
    /// (see the module docs): ½ for the nearest level.
    #[inline]
    #[must_use]
    pub fn level(&self, v: f64, t: f64) -> usize {
        let last = self.values.len() - 1;
        match self.spacing {
            Spacing::Linear => {
                if v.is_nan() || v <= 0.0 {
                    return 0;
                }
                if v >= 1.0 {
                    return last;
                }
                // ⌊n·v + (1 − t)⌋: for t = ½ exactly the byte rounding
                // ⌊255·v + ½⌋ of 8-bit output.
                ((v * self.n + (1.0 - t)) as usize).min(last)
            }
            Spacing::Logarithmic { .. } => {
                let lo = self.values[0];
                if v.is_nan() || v <= lo {
                    return 0;
                }
                if v >= 1.0 {
                    return last;
                }
                let k = self.bracket(v);
                let (a, b) = (self.values[k], self.values[k + 1]);
                if v - a >= t * (b - a) {
                    k + 1
                } else {
                    k
                }
            }
        }
    }

    /// The largest k < n with I_k ≤ v, for I_0 < v < 1.
    #[inline]
    fn bracket(&self, v: f64) -> usize {
        let b = ((v.to_bits() >> self.shift) - self.base) as usize;
        let b = b.min(self.index.len() - 2);
        let mut lo = self.index[b] as usize;
        let mut hi = (self.index[b + 1] as usize + 1).min(self.values.len());
        // Invariant: values[lo] ≤ v, and v < values[hi] or hi = n + 1.
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if self.values[mid] <= v {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo.min(self.values.len() - 2)
    }

    /// The lowest level, I_0 (0 for linear levels).
    #[must_use]
    pub fn min(&self) -> f64 {
        self.values[0]
    }
}

/// The next f64 above a positive finite `x`.
fn next_up(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference value the quantiser must agree with: the largest k
    /// with I_k ≤ v by a plain binary search over all levels, then the
    /// threshold rule.
    fn slow_level(levels: &Levels, v: f64, t: f64) -> usize {
        let values = levels.values();
        let n = values.len() - 1;
        if v.is_nan() || v <= values[0] {
            return 0;
        }
        if v >= 1.0 {
            return n;
        }
        let k = (values.partition_point(|&x| x <= v) - 1).min(n - 1);
        if v - values[k] >= t * (values[k + 1] - values[k]) {
            k + 1
        } else {
            k
        }
    }

    #[test]
    fn reference_vectors_eighth_and_three() {
        // I_0 = 1/8, n = 3 → r = 2, levels 1/8, 1/4, 1/2, 1.
        let l = Levels::logarithmic(4, 0.125);
        assert!((l.ratio().unwrap() - 2.0).abs() < 1e-14);
        for (got, want) in l.values().iter().zip([0.125, 0.25, 0.5, 1.0]) {
            assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        }
        assert_eq!(l.values()[0], 0.125);
        assert_eq!(l.values()[3], 1.0);
    }

    #[test]
    fn reference_vectors_one_percent_and_255() {
        // I_0 = 0.01, n = 255 → r ≈ 1.0182; levels 0.01, 0.0102, 0.0104,
        // …, 0.9821, 1.
        let l = Levels::logarithmic(256, 0.01);
        let r = l.ratio().unwrap();
        assert_eq!(format!("{r:.4}"), "1.0182");
        let v = l.values();
        assert_eq!(v.len(), 256);
        assert_eq!(v[0], 0.01);
        assert_eq!(format!("{:.4}", v[1]), "0.0102");
        assert_eq!(format!("{:.4}", v[2]), "0.0104");
        assert_eq!(format!("{:.4}", v[254]), "0.9821");
        assert_eq!(v[255], 1.0);
        // The ratio is constant.
        for k in 1..256 {
            assert!((v[k] / v[k - 1] - r).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn linear_levels_round_like_bytes() {
        let l = Levels::linear(256);
        for bits in (0u32..=0x3f80_0000).step_by(997) {
            let x = f32::from_bits(bits);
            let byte = (f64::from(x) * 255.0 + 0.5) as usize;
            assert_eq!(l.level(f64::from(x), 0.5), byte, "{x}");
        }
        assert_eq!(l.level(0.5, 0.5), 128);
        assert_eq!(l.level(-3.0, 0.5), 0);
        assert_eq!(l.level(7.0, 0.5), 255);
        assert_eq!(l.level(f64::NAN, 0.5), 0);
        assert_eq!(l.level(f64::INFINITY, 0.5), 255);
    }

    #[test]
    fn linear_threshold_rule() {
        // 4 levels: 0, 1/3, 2/3, 1; v at 2.5 steps.
        let l = Levels::linear(4);
        let v = 2.5 / 3.0;
        assert_eq!(l.level(v, 0.5), 3);
        assert_eq!(l.level(v, 0.4), 3);
        assert_eq!(l.level(v, 0.6), 2);
        assert_eq!(l.level(v, 1.0), 2);
    }

    #[test]
    fn logarithmic_levels_pick_the_nearest_in_intensity() {
        let l = Levels::logarithmic(4, 0.125);
        assert_eq!(l.level(0.0, 0.5), 0);
        assert_eq!(l.level(0.125, 0.5), 0);
        assert_eq!(l.level(0.1874, 0.5), 0);
        assert_eq!(l.level(0.1875, 0.5), 1); // the midpoint goes up
        assert_eq!(l.level(0.37, 0.5), 1);
        assert_eq!(l.level(0.375, 0.5), 2);
        assert_eq!(l.level(0.75, 0.5), 3);
        assert_eq!(l.level(0.99, 0.5), 3);
        assert_eq!(l.level(1.0, 0.5), 3);
        assert_eq!(l.level(5.0, 0.5), 3);
        assert_eq!(l.level(f64::NAN, 0.5), 0);
    }

    /// A small deterministic generator (xorshift64*) for property tests.
    fn rng(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn bucket_search_agrees_with_a_linear_scan() {
        let mut next = rng(7);
        for &(count, i0) in &[
            (2, 0.5),
            (4, 0.125),
            (8, 0.02),
            (256, 0.01),
            (256, 0.005),
            (1000, 1e-6),
            (65536, 0.005),
            (300, 1e-300),
        ] {
            let l = Levels::logarithmic(count, i0);
            let values = l.values().to_vec();
            // Every level, its neighbours in f64, midpoints, random values.
            let mut probes = Vec::new();
            for (k, &v) in values.iter().enumerate().step_by(1 + values.len() / 500) {
                probes.extend([v, f64::from_bits(v.to_bits() - 1), next_up(v)]);
                if k + 1 < values.len() {
                    probes.push(0.5 * (v + values[k + 1]));
                }
            }
            for _ in 0..2000 {
                let u = next();
                probes.push(i0 * libm::pow(1.0 / i0, u));
                probes.push(u);
            }
            for v in probes {
                for t in [0.5, 0.125, 0.875, 1.0 / 128.0] {
                    assert_eq!(
                        l.level(v, t),
                        slow_level(&l, v, t),
                        "count {count}, I0 {i0}, v {v}, t {t}"
                    );
                }
            }
        }
    }

    #[test]
    fn levels_are_strictly_increasing_and_end_at_one() {
        for &(count, i0) in &[(2, 0.999), (65536, 0.9999), (65536, 1e-9), (3, 1e-300)] {
            let l = Levels::logarithmic(count, i0);
            let v = l.values();
            assert_eq!(*v.last().unwrap(), 1.0);
            assert!(v.windows(2).all(|w| w[0] < w[1]), "{count} {i0}");
        }
    }
}
