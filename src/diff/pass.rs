//! The one pass over a pair of images that counts and sums.
//!
//! ```text
//! rows split into T fixed bands (T = cores, 1 for small images)
//!   per row, 16-pixel chunks: equal chunk (branch-free XOR) → skipped
//!   per differing pixel, if compared (not ignored):
//!     |Δ| per channel → max, Σ|Δ|, ΣΔ²      (at the compared bit depth)
//!   one row later (its neighbours' rows now cached), per such pixel:
//!     pixelmatch decision on the 8-bit pixels → different / AA
//!     failing = different ∨ max|Δ| > max_delta
//! band accumulators merged (integer sums: order-free, exact); the
//!   failing pixels' indices, when asked for, in ascending order
//! ```
//!
//! Equal pixels contribute nothing to any sum, so only the differing ones
//! cost more than a comparison. Every sum is an integer, so the result is
//! the same for every thread count, and MAE, RMSE and PSNR are computed
//! once from exact totals. It does not compute SSIM (module `ssim`).

use super::pixelmatch::{max_delta as yiq_max_delta, Decision, Matcher, Px};
use super::{Image, Tolerance};

/// Pixels below which the pass runs on one thread.
const PARALLEL_PIXELS: usize = 1 << 17;

/// Pixels compared at once before looking at single pixels.
const CHUNK: usize = 16;

/// A sample type: `u8` or `u16`.
pub(crate) trait Sample: Copy + Eq + Send + Sync {
    /// The sample's level.
    fn level(self) -> u32;
    /// Zero exactly when the two pixels are equal (a branch-free test that
    /// vectorises over a chunk).
    fn xor(a: [Self; 4], b: [Self; 4]) -> u64;
}

impl Sample for u8 {
    #[inline]
    fn level(self) -> u32 {
        u32::from(self)
    }

    #[inline]
    fn xor(a: [u8; 4], b: [u8; 4]) -> u64 {
        u64::from(u32::from_ne_bytes(a) ^ u32::from_ne_bytes(b))
    }
}

impl Sample for u16 {
    #[inline]
    fn level(self) -> u32 {
        u32::from(self)
    }

    #[inline]
    fn xor(a: [u16; 4], b: [u16; 4]) -> u64 {
        let bits = |p: [u16; 4]| {
            u64::from(p[0]) | u64::from(p[1]) << 16 | u64::from(p[2]) << 32 | u64::from(p[3]) << 48
        };
        bits(a) ^ bits(b)
    }
}

/// The totals of a pass.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Totals {
    /// Pixels with any channel different.
    pub changed: u64,
    /// pixelmatch-different pixels.
    pub different: u64,
    /// Pixels over the threshold that pixelmatch takes for anti-aliasing.
    pub antialiased: u64,
    /// Pixels with a channel over `max_delta`.
    pub over_max_delta: u64,
    /// Pixels different or over `max_delta`.
    pub failing: u64,
    /// Largest |Δ| per channel R, G, B, A.
    pub max: [u32; 4],
    /// Σ|Δ| over all channels.
    pub sum_abs: u128,
    /// ΣΔ² over all channels.
    pub sum_sq: u128,
    /// The failing pixels' indices (y·width + x), ascending, if
    /// [`Setup::collect`] asked for them.
    pub failing_at: Vec<usize>,
}

impl Totals {
    fn merge(&mut self, o: &Totals) {
        self.changed += o.changed;
        self.different += o.different;
        self.antialiased += o.antialiased;
        self.over_max_delta += o.over_max_delta;
        self.failing += o.failing;
        for c in 0..4 {
            self.max[c] = self.max[c].max(o.max[c]);
        }
        self.sum_abs += o.sum_abs;
        self.sum_sq += o.sum_sq;
        self.failing_at.extend_from_slice(&o.failing_at);
    }
}

/// What every band needs.
pub(crate) struct Setup<'a> {
    /// The 8-bit pixels pixelmatch sees.
    pub a8: &'a [Px],
    /// The 8-bit pixels pixelmatch sees.
    pub b8: &'a [Px],
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// pixelmatch's maxDelta.
    pub yiq_max_delta: f64,
    /// Count anti-aliased pixels as different.
    pub include_aa: bool,
    /// The level difference a channel may have.
    pub max_delta: Option<u32>,
    /// Per pixel: compared (not ignored); `None`: all are.
    pub considered: Option<&'a [bool]>,
    /// Keep the failing pixels' indices.
    pub collect: bool,
}

/// The totals over two images of equal size.
pub(crate) fn totals(
    a: &Image,
    b: &Image,
    tolerance: &Tolerance,
    considered: Option<&[bool]>,
    collect: bool,
) -> Totals {
    let setup = Setup {
        a8: a.rgba8(),
        b8: b.rgba8(),
        width: a.width() as usize,
        height: a.height() as usize,
        yiq_max_delta: yiq_max_delta(tolerance.threshold),
        include_aa: tolerance.include_aa,
        max_delta: tolerance.max_delta.map(u32::from),
        considered,
        collect,
    };
    match (a.rgba16(), b.rgba16()) {
        (None, None) => parallel(a.rgba8(), b.rgba8(), &setup),
        (Some(a16), Some(b16)) => parallel(a16, b16, &setup),
        (Some(a16), None) => parallel(a16, &b.to_rgba16(), &setup),
        (None, Some(b16)) => parallel(&a.to_rgba16(), b16, &setup),
    }
}

/// Splits the rows into fixed bands, one per thread.
fn parallel<S: Sample>(sa: &[[S; 4]], sb: &[[S; 4]], setup: &Setup<'_>) -> Totals {
    let threads = if setup.width * setup.height < PARALLEL_PIXELS {
        1
    } else {
        std::thread::available_parallelism()
            .map_or(1, std::num::NonZeroUsize::get)
            .clamp(1, 16)
            .min(setup.height)
    };
    if threads == 1 {
        return band(sa, sb, setup, 0..setup.height);
    }
    let rows = setup.height.div_ceil(threads);
    let parts: Vec<Totals> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let range = (t * rows).min(setup.height)..((t + 1) * rows).min(setup.height);
                s.spawn(move || band(sa, sb, setup, range))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| match h.join() {
                Ok(t) => t,
                Err(panic) => std::panic::resume_unwind(panic),
            })
            .collect()
    });
    let mut total = Totals::default();
    for p in &parts {
        total.merge(p);
    }
    total
}

/// The totals of the rows `rows`.
///
/// pixelmatch's decisions for a row's differing pixels look at the rows
/// above and below, so they are made one row late: after row y + 1 has
/// been scanned (and so is in the cache), not while row y is. The totals
/// are sums, so the order does not change them.
fn band<S: Sample>(
    sa: &[[S; 4]],
    sb: &[[S; 4]],
    setup: &Setup<'_>,
    rows: std::ops::Range<usize>,
) -> Totals {
    let w = setup.width;
    let matcher = Matcher {
        a: setup.a8,
        b: setup.b8,
        width: setup.width,
        height: setup.height,
        max_delta: setup.yiq_max_delta,
        include_aa: setup.include_aa,
    };
    let mut t = Totals::default();
    // (x, largest |Δ|) of the differing pixels of the previous row and of
    // this one.
    let mut pending: Vec<(usize, u32)> = Vec::new();
    let mut current: Vec<(usize, u32)> = Vec::new();
    let mut previous_row = None;
    for y in rows {
        let row = y * w..(y + 1) * w;
        let (ra, rb) = (&sa[row.clone()], &sb[row]);
        let mut x = 0;
        while x < w {
            let end = (x + CHUNK).min(w);
            let differs = ra[x..end]
                .iter()
                .zip(&rb[x..end])
                .fold(0, |acc, (p, q)| acc | S::xor(*p, *q));
            if differs != 0 {
                for xi in x..end {
                    if ra[xi] != rb[xi] {
                        if let Some(largest) = sums(&mut t, ra[xi], rb[xi], y * w + xi, setup) {
                            current.push((xi, largest));
                        }
                    }
                }
            }
            x = end;
        }
        if let Some(py) = previous_row {
            decide_row(&mut t, &pending, py, &matcher, setup);
        }
        std::mem::swap(&mut pending, &mut current);
        current.clear();
        previous_row = Some(y);
    }
    if let Some(py) = previous_row {
        decide_row(&mut t, &pending, py, &matcher, setup);
    }
    t
}

/// Adds one differing pixel's channel differences; returns its largest,
/// or `None` if the pixel is ignored.
#[inline]
fn sums<S: Sample>(
    t: &mut Totals,
    pa: [S; 4],
    pb: [S; 4],
    i: usize,
    setup: &Setup<'_>,
) -> Option<u32> {
    if let Some(c) = setup.considered {
        if !c[i] {
            return None;
        }
    }
    t.changed += 1;
    let mut largest = 0;
    for c in 0..4 {
        let d = pa[c].level().abs_diff(pb[c].level());
        t.max[c] = t.max[c].max(d);
        t.sum_abs += u128::from(d);
        t.sum_sq += u128::from(u64::from(d) * u64::from(d));
        largest = largest.max(d);
    }
    Some(largest)
}

/// pixelmatch's decisions and the failing count for one row's differing
/// pixels.
fn decide_row(
    t: &mut Totals,
    pixels: &[(usize, u32)],
    y: usize,
    matcher: &Matcher<'_>,
    setup: &Setup<'_>,
) {
    for &(x, largest) in pixels {
        let different = match matcher.decide(x, y) {
            Decision::Similar => false,
            Decision::AntiAliased => {
                t.antialiased += 1;
                false
            }
            Decision::Different => {
                t.different += 1;
                true
            }
        };
        let over = setup.max_delta.is_some_and(|m| largest > m);
        t.over_max_delta += u64::from(over);
        t.failing += u64::from(different || over);
        if setup.collect && (different || over) {
            t.failing_at.push(y * setup.width + x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> Image {
        let px = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect();
        Image::from_pixels8(w, h, px)
    }

    #[test]
    fn threads_do_not_change_the_totals() {
        // Large enough for the parallel path; differences everywhere.
        let (w, h) = (512, 300);
        let a = img(w, h, |x, y| {
            [(x % 256) as u8, (y % 256) as u8, ((x * y) % 251) as u8, 255]
        });
        let b = img(w, h, |x, y| {
            let v = ((x * 7 + y * 13) % 97) as u8;
            [
                (x % 256) as u8,
                (y % 256) as u8 ^ (v & 3),
                ((x * y) % 251) as u8,
                255 - (v % 5),
            ]
        });
        let tol = Tolerance::DEFAULT.with_max_delta(Some(2));
        let all = totals(&a, &b, &tol, None, true);
        let setup = Setup {
            a8: a.rgba8(),
            b8: b.rgba8(),
            width: w as usize,
            height: h as usize,
            yiq_max_delta: yiq_max_delta(0.1),
            include_aa: false,
            max_delta: Some(2),
            considered: None,
            collect: true,
        };
        let one = band(a.rgba8(), b.rgba8(), &setup, 0..h as usize);
        assert_eq!(all, one);
        assert!(all.changed > 10_000 && all.over_max_delta > 0, "{all:?}");
        assert_eq!(all.failing_at.len() as u64, all.failing);
        assert!(all.failing_at.windows(2).all(|p| p[0] < p[1]), "ascending");
    }

    #[test]
    fn sums_are_exact() {
        let a = img(3, 1, |_, _| [10, 20, 30, 255]);
        let b = img(3, 1, |x, _| {
            if x == 1 {
                [13, 16, 30, 250]
            } else {
                [10, 20, 30, 255]
            }
        });
        let t = totals(&a, &b, &Tolerance::DEFAULT, None, false);
        assert_eq!(t.changed, 1);
        assert_eq!(t.max, [3, 4, 0, 5]);
        assert_eq!(t.sum_abs, 12);
        assert_eq!(t.sum_sq, 9 + 16 + 25);
        // Ignored: nothing counted.
        let t = totals(
            &a,
            &b,
            &Tolerance::DEFAULT,
            Some(&[true, false, true]),
            true,
        );
        assert_eq!(t, Totals::default());
    }
}
