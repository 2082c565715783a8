//! A port of pixelmatch 7.1's per-pixel decisions, operation for operation.
//!
//! pixelmatch (`index.js` of the npm package, version 7.1.0) decides for
//! each pixel of two equally sized 8-bit RGBA images:
//!
//! ```text
//! a32[i] == b32[i]                        → equal (delta 0)
//! |colorDelta(img1, img2, i, i)| ≤ maxDelta → similar
//! antialiased(img1, …) || antialiased(img2, …)
//!                                         → anti-aliasing (not counted
//!                                           unless includeAA)
//! otherwise                               → different (counted)
//! ```
//!
//! with `maxDelta = 35215 · threshold²` (35215 is the largest possible
//! YIQ delta). `colorDelta` is the YIQ distance of Kotsarenko and Ramos;
//! when either pixel is not opaque both are first blended over a background
//! that depends on the byte offset `k` of the first pixel (`48 + 159·b`
//! for b the parity of k, ⌊k/φ⌋ and ⌊k/φ²⌋ per channel), not over white.
//! `antialiased` is the detector of Vysniauskas (2009): among the 8
//! neighbours, more than two equal to the centre means no; otherwise the
//! darkest and the brightest neighbour (by the Y difference alone, first
//! in x-major order on ties) are found, and the pixel is anti-aliasing if
//! either of them has three or more identical neighbours in both images.
//!
//! Every arithmetic step is the one JavaScript performs, in `f64` and in
//! the same order (Rust does not contract `a·b + c` into a fused
//! multiply-add), so the decisions — and the count — are bit-for-bit
//! pixelmatch's. JavaScript's `x | 0` is [`to_int32`].
//!
//! What it does not do: pixelmatch's diff-image drawing (module `draw`
//! draws the same colours) or its `diffColorAlt`.

/// An 8-bit straight-alpha RGBA pixel, as pixelmatch's four bytes.
pub(crate) type Px = [u8; 4];

/// The largest YIQ delta of two colours.
pub(crate) const MAX_YIQ_DELTA: f64 = 35215.0;

/// pixelmatch's `maxDelta` for a threshold: `35215 * threshold * threshold`.
#[inline]
#[must_use]
pub(crate) fn max_delta(threshold: f64) -> f64 {
    MAX_YIQ_DELTA * threshold * threshold
}

/// JavaScript's ToInt32 (`x | 0`) of a finite, non-negative number below
/// 2⁶⁴: truncation, then the low 32 bits as a signed integer.
#[inline]
#[must_use]
pub(crate) fn to_int32(x: f64) -> i32 {
    // `as u64` truncates toward zero; `as u32` keeps the low 32 bits and
    // `as i32` reinterprets them, which is ToInt32's modulo 2³².
    (x as u64) as u32 as i32
}

/// pixelmatch's `colorDelta(img1, img2, k, m, yOnly)` with `k` and `m`
/// pixel indices (pixelmatch's byte offsets are 4·k and 4·m).
///
/// The squared YIQ distance, negative when the second pixel is darker
/// (Y of the first minus Y of the second is positive); with `y_only`, just
/// that Y difference.
#[inline]
#[must_use]
pub(crate) fn color_delta(img1: &[Px], img2: &[Px], k: usize, m: usize, y_only: bool) -> f64 {
    let [r1, g1, b1, a1] = img1[k].map(i64::from);
    let [r2, g2, b2, a2] = img2[m].map(i64::from);

    let da = a1 - a2;
    if r1 == r2 && g1 == g2 && b1 == b2 && da == 0 {
        return 0.0;
    }
    let (dr, dg, db);
    if a1 < 255 || a2 < 255 {
        // Blend both with the background pattern at byte offset kb.
        let kb = 4 * k as u64;
        let rb = 48 + 159 * (kb % 2) as i64;
        let gb = 48 + 159 * i64::from(to_int32(kb as f64 / 1.618033988749895) % 2);
        let bb = 48 + 159 * i64::from(to_int32(kb as f64 / 2.618033988749895) % 2);
        // The numerators are exact integers in JavaScript too.
        dr = (r1 * a1 - r2 * a2 - rb * da) as f64 / 255.0;
        dg = (g1 * a1 - g2 * a2 - gb * da) as f64 / 255.0;
        db = (b1 * a1 - b2 * a2 - bb * da) as f64 / 255.0;
    } else {
        dr = (r1 - r2) as f64;
        dg = (g1 - g2) as f64;
        db = (b1 - b2) as f64;
    }

    let y = dr * 0.29889531 + dg * 0.58662247 + db * 0.11448223;
    if y_only {
        return y;
    }
    let i = dr * 0.59597799 - dg * 0.27417610 - db * 0.32180189;
    let q = dr * 0.21147017 - dg * 0.52261711 + db * 0.31114694;
    let delta = 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q;
    if y > 0.0 {
        -delta
    } else {
        delta
    }
}

/// `color_delta(img, img, k, m, true)`, the brightness difference of two
/// pixels of one image, inlined into the anti-aliasing detector (the same
/// operations, so the same value).
#[inline(always)]
fn brightness_delta(img: &[Px], k: usize, m: usize) -> f64 {
    let (p, q) = (img[k], img[m]);
    if p == q {
        return 0.0;
    }
    if p[3] < 255 || q[3] < 255 {
        return color_delta(img, img, k, m, true);
    }
    let dr = f64::from(i32::from(p[0]) - i32::from(q[0]));
    let dg = f64::from(i32::from(p[1]) - i32::from(q[1]));
    let db = f64::from(i32::from(p[2]) - i32::from(q[2]));
    dr * 0.29889531 + dg * 0.58662247 + db * 0.11448223
}

/// pixelmatch's `antialiased(img, x1, y1, width, height, a32, b32)` with
/// `img` = `a32` (the image examined) and `other` = `b32`.
#[must_use]
pub(crate) fn antialiased(
    img: &[Px],
    other: &[Px],
    x1: usize,
    y1: usize,
    width: usize,
    height: usize,
) -> bool {
    let x0 = x1.saturating_sub(1);
    let y0 = y1.saturating_sub(1);
    let x2 = (x1 + 1).min(width - 1);
    let y2 = (y1 + 1).min(height - 1);
    let pos = y1 * width + x1;
    let mut zeroes = u32::from(x1 == x0 || x1 == x2 || y1 == y0 || y1 == y2);
    let mut min = 0.0;
    let mut max = 0.0;
    let (mut min_x, mut min_y, mut max_x, mut max_y) = (0, 0, 0, 0);

    for x in x0..=x2 {
        for y in y0..=y2 {
            if x == x1 && y == y1 {
                continue;
            }
            let delta = brightness_delta(img, pos, y * width + x);
            if delta == 0.0 {
                zeroes += 1;
                if zeroes > 2 {
                    return false;
                }
            } else if delta < min {
                min = delta;
                min_x = x;
                min_y = y;
            } else if delta > max {
                max = delta;
                max_x = x;
                max_y = y;
            }
        }
    }

    if min == 0.0 || max == 0.0 {
        return false;
    }
    (has_many_siblings(img, min_x, min_y, width, height)
        && has_many_siblings(other, min_x, min_y, width, height))
        || (has_many_siblings(img, max_x, max_y, width, height)
            && has_many_siblings(other, max_x, max_y, width, height))
}

/// pixelmatch's `hasManySiblings`: whether the pixel has three or more
/// neighbours with exactly its four bytes (a pixel on the border counts
/// one extra).
#[must_use]
pub(crate) fn has_many_siblings(
    img: &[Px],
    x1: usize,
    y1: usize,
    width: usize,
    height: usize,
) -> bool {
    let x0 = x1.saturating_sub(1);
    let y0 = y1.saturating_sub(1);
    let x2 = (x1 + 1).min(width - 1);
    let y2 = (y1 + 1).min(height - 1);
    let val = img[y1 * width + x1];
    let mut zeroes = u32::from(x1 == x0 || x1 == x2 || y1 == y0 || y1 == y2);
    for x in x0..=x2 {
        for y in y0..=y2 {
            if x == x1 && y == y1 {
                continue;
            }
            zeroes += u32::from(val == img[y * width + x]);
            if zeroes > 2 {
                return true;
            }
        }
    }
    false
}

/// What pixelmatch decides for one pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Decision {
    /// Equal or within the threshold.
    Similar,
    /// Over the threshold but anti-aliasing (not counted unless include_aa).
    AntiAliased,
    /// Over the threshold and counted.
    Different,
}

/// Two equally sized 8-bit images and pixelmatch's options.
#[derive(Clone, Copy)]
pub(crate) struct Matcher<'a> {
    /// The first image (pixelmatch's img1).
    pub a: &'a [Px],
    /// The second image (pixelmatch's img2).
    pub b: &'a [Px],
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `maxDelta`, from the threshold.
    pub max_delta: f64,
    /// pixelmatch's `includeAA`.
    pub include_aa: bool,
}

impl Matcher<'_> {
    /// pixelmatch's decision for pixel (x, y).
    #[inline]
    #[must_use]
    pub(crate) fn decide(&self, x: usize, y: usize) -> Decision {
        let (a, b, w, h) = (self.a, self.b, self.width, self.height);
        let i = y * w + x;
        if a[i] == b[i] {
            return Decision::Similar;
        }
        let delta = color_delta(a, b, i, i, false);
        if delta.abs() <= self.max_delta {
            return Decision::Similar;
        }
        // pixelmatch evaluates the detector even with includeAA; its result
        // is then unused, so it is skipped here.
        if !self.include_aa && (antialiased(a, b, x, y, w, h) || antialiased(b, a, x, y, w, h)) {
            Decision::AntiAliased
        } else {
            Decision::Different
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn to_int32_wraps_like_javascript() {
        assert_eq!(to_int32(0.0), 0);
        assert_eq!(to_int32(3.99), 3);
        assert_eq!(to_int32(2147483647.5), 2147483647);
        assert_eq!(to_int32(2147483648.0), -2147483648);
        assert_eq!(to_int32(4294967297.0), 1);
        assert_eq!(-3 % 2, -1, "Rust's % keeps the dividend's sign, as JS's");
    }

    #[test]
    fn opaque_delta_is_yiq() {
        let a = [[255, 0, 0, 255]];
        let b = [[0, 0, 0, 255]];
        let y: f64 = 255.0 * 0.29889531;
        let i: f64 = 255.0 * 0.59597799;
        let q: f64 = 255.0 * 0.21147017;
        let expected = 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q;
        // a is brighter than b: negative.
        assert_eq!(color_delta(&a, &b, 0, 0, false), -expected);
        assert_eq!(color_delta(&b, &a, 0, 0, false), expected);
        assert_eq!(color_delta(&a, &b, 0, 0, true), y);
        assert_eq!(color_delta(&a, &a, 0, 0, false), 0.0);
        // White against black: Y only (I and Q nearly cancel), under the
        // largest possible delta 35215.
        let w = [[255, 255, 255, 255]];
        let d = color_delta(&b, &w, 0, 0, false);
        assert!((d - 0.5053 * 255.0 * 255.0).abs() < 1e-3, "{d}");
        assert!(d < MAX_YIQ_DELTA);
    }

    #[test]
    fn alpha_blends_with_the_position_pattern() {
        // Fully transparent pixels of any colour are equal.
        let a = [[200, 10, 30, 0]; 8];
        let b = [[0, 250, 0, 0]; 8];
        for k in 0..8 {
            assert_eq!(color_delta(&a, &b, k, k, false), 0.0);
        }
        // Opaque black against transparent: the background shows through,
        // and it depends on the pixel's position. Byte offsets 0, 4, 8, …:
        // r is always 48 (k even); g and b follow ⌊k/φ⌋ and ⌊k/φ²⌋.
        let black = [[0, 0, 0, 255]; 8];
        let clear = [[0, 0, 0, 0]; 8];
        let ys: Vec<f64> = (0..8)
            .map(|k| color_delta(&black, &clear, k, k, true))
            .collect();
        let bg = |k: u64| {
            let g = if (4 * k as usize * 1000 / 1618) % 2 == 1 {
                207.0
            } else {
                48.0
            };
            let b = if (4 * k as usize * 1000 / 2618) % 2 == 1 {
                207.0
            } else {
                48.0
            };
            (48.0, g, b)
        };
        for (k, y) in ys.iter().enumerate() {
            let (rb, gb, bb) = bg(k as u64);
            // da = 255: d = -bg·255/255 = -bg.
            let expected = -(rb * 255.0) / 255.0 * 0.29889531
                + -(gb * 255.0) / 255.0 * 0.58662247
                + -(bb * 255.0) / 255.0 * 0.11448223;
            assert_eq!(*y, expected, "pixel {k}");
        }
        assert_ne!(ys[0], ys[1], "the pattern varies with the position");
    }

    #[test]
    fn brightness_delta_is_color_delta_y() {
        let px: Vec<Px> = (0..64u32)
            .map(|i| {
                let v = (i * 37 % 256) as u8;
                [
                    v,
                    v.wrapping_mul(3),
                    255 - v,
                    if i % 3 == 0 { v } else { 255 },
                ]
            })
            .collect();
        for k in 0..64 {
            for m in 0..64 {
                let (a, b) = (
                    brightness_delta(&px, k, m),
                    color_delta(&px, &px, k, m, true),
                );
                assert_eq!(a.to_bits(), b.to_bits(), "{k} {m}");
            }
        }
    }

    #[test]
    fn antialiasing_detector() {
        // A vertical edge, black | grey | white, in 5×3 images: the grey
        // column is anti-aliasing (its darkest and brightest neighbours sit
        // in flat regions in both images).
        let row = [
            [0, 0, 0, 255],
            [0, 0, 0, 255],
            [128, 128, 128, 255],
            [255; 4],
            [255; 4],
        ];
        let img: Vec<Px> = (0..3).flat_map(|_| row).collect();
        assert!(antialiased(&img, &img, 2, 1, 5, 3));
        // The flat pixels are not.
        assert!(!antialiased(&img, &img, 0, 1, 5, 3));
        assert!(!antialiased(&img, &img, 4, 1, 5, 3));
        // A lone grey dot in black: no brighter neighbour, so not AA.
        let mut dot = vec![[0, 0, 0, 255]; 9];
        dot[4] = [128, 128, 128, 255];
        assert!(!antialiased(&dot, &dot, 1, 1, 3, 3));
        assert!(has_many_siblings(&dot, 0, 0, 3, 3));
        assert!(!has_many_siblings(&dot, 1, 1, 3, 3));
    }

    #[test]
    fn decisions() {
        let a = vec![[10, 10, 10, 255]; 9];
        let mut b = a.clone();
        b[4] = [11, 10, 10, 255];
        let m = |b: &[Px], t: f64| {
            let m = Matcher {
                a: &a,
                b,
                width: 3,
                height: 3,
                max_delta: max_delta(t),
                include_aa: false,
            };
            (m.decide(1, 1), m.decide(0, 0))
        };
        assert_eq!(m(&b, 0.1).0, Decision::Similar);
        assert_eq!(m(&b, 0.0).0, Decision::Different);
        b[4] = [250, 250, 250, 255];
        assert_eq!(m(&b, 0.1), (Decision::Different, Decision::Similar));
    }
}
