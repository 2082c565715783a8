//! FLIP (LDR): the perceptual error map of Andersson et al., "FLIP: A
//! Difference Evaluator for Alternating Images" (HPG 2020), computed as
//! NVIDIA's reference implementation (`flip-evaluator`, `FLIP.h`) computes
//! it for low dynamic range sRGB images.
//!
//! ```text
//! A (reference), B (test): straight RGBA → sRGB over black (c·α, in [0, 1])
//!   → linear RGB → XYZ (D65) → YCxCz
//! colour:  YCxCz ⊛ contrast sensitivity filters (separable; Y and Cx one
//!          Gaussian each, Cz the sum of two; radius ⌈3·√(0.04 / 2π²)·ppd⌉)
//!          → XYZ → linear RGB clamped to [0, 1] → L*a*b* → Hunt (a, b ·= L/100)
//!          → ΔE = HyAB = |ΔL| + ‖Δ(a, b)‖ → ΔE^0.7 → [0, 1]:
//!            ΔE·0.95/(0.4·cmax) below 0.4·cmax, else compressed into (0.95, 1]
//!            (cmax = HyAB(green, blue)^0.7, the largest possible)
//! feature: Y/116 + 16/116 ⊛ first and second derivatives of a Gaussian
//!          (σ = 0.5·0.082·ppd pixels, radius ⌈3σ⌉, positive and negative
//!          weights normalised to ±1) → edge = ‖(gx, gy)‖, point = ‖(gxx, gyy)‖
//!          → ΔF = (max(|Δedge|, |Δpoint|) / √2)^0.5
//! error = ΔE^(1 − ΔF), per pixel, in [0, 1]
//! ```
//!
//! Every convolution clamps to the edge (the border pixel repeats), as the
//! reference does. The constants are the reference implementation's, and
//! so is the arithmetic: `f32`, each expression in the reference's order
//! (sums tap by tap from the left or top), no fused multiply-add. That
//! matters where the true colour difference is below `f32`'s resolution
//! (near white, L* ≈ 100, a* and b* move in steps of ~3e-5) and an edge
//! nearby makes the error ΔE^(1 − ΔF) sensitive to it: the reference's
//! value there is its rounding, and `f64` would not see it. Every
//! transcendental goes through `libm` (`powf`, `expf`; `sqrt` is IEEE), so
//! the map is the same on every machine and thread count; it can differ
//! from the reference's by the last bits of those functions.
//!
//! FLIP has no alpha: each image is taken as its colour over black (as
//! SSIM is), so a fully transparent pixel is black and colour under alpha 0
//! never counts. Ignored pixels take A's value in B (they count as equal
//! where filters overlap them) and are left out of the statistics.
//!
//! The statistics are over the compared pixels: the mean, the maximum, and
//! the 95th percentile with linear interpolation between the two nearest
//! ranks (NumPy's default `percentile`). What this module does not do: HDR
//! FLIP (exposures, tone mapping), or drawing the map (module `magma`).

// The colour constants are the reference's literals, digit for digit; the
// compiler rounds them to `f32` as the reference's compiler does.
#![allow(clippy::excessive_precision)]

use super::pass::Sample;
use super::Image;

/// Pixels per degree of visual angle by default: the reference
/// implementation's default viewing condition, a 0.7 m wide display of
/// 3840 pixels seen from 0.7 m, computed in `f32` as it computes it
/// (0.7 · 3840/0.7 · π/180 ≈ 67.0206).
pub const DEFAULT_PPD: f64 = (0.7f32 * (3840.0f32 / 0.7f32) * (PI / 180.0f32)) as f64;

/// π as an `f32`: the reference's `FLIP::PI = 3.14159265358979f` rounds to
/// this same value.
const PI: f32 = std::f32::consts::PI;
/// The power ΔE is raised to (`gqc`).
const GQC: f32 = 0.7;
/// The fraction of cmax below which ΔE maps linearly (`gpc`).
const GPC: f32 = 0.4;
/// What that fraction maps to (`gpt`).
const GPT: f32 = 0.95;
/// The feature filter's width in degrees (`gw`).
const GW: f32 = 0.082;
/// The power of the feature difference (`gqf`).
const GQF: f32 = 0.5;

/// The contrast sensitivity Gaussians `a·√(π/b)·exp(−π²x²/b)`: (a, b) for
/// Y, Cx, and the two of Cz (Table 1 of the paper).
const CSF_Y: (f32, f32) = (1.0, 0.0047);
const CSF_CX: (f32, f32) = (1.0, 0.0053);
const CSF_CZ1: (f32, f32) = (34.1, 0.04);
const CSF_CZ2: (f32, f32) = (13.5, 0.025);
/// The largest b of all the Gaussians (it sets the filter radius).
const CSF_MAX_B: f32 = 0.04;

/// The D65 white point (the reference illuminant).
const WHITE: [f32; 3] = [0.950428545, 1.0, 1.088900371];
/// Its reciprocal, as the reference writes it.
const INV_WHITE: [f32; 3] = [1.052156925, 1.0, 0.918357670];

/// The FLIP statistics of a comparison, in FLIP units (each pixel's error
/// is in [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlipStats {
    /// The pixels per degree the map was computed for.
    pub ppd: f64,
    /// Mean error over the compared pixels.
    pub mean: f64,
    /// 95th percentile (linear interpolation between ranks).
    pub p95: f64,
    /// Largest error.
    pub max: f64,
}

/// Row bands computed at once (each output row depends only on inputs).
fn for_rows<T: Send>(out: &mut [T], width: usize, f: impl Fn(usize, &mut [T]) + Sync) {
    let height = out.len() / width.max(1);
    let threads = if out.len() < 1 << 16 {
        1
    } else {
        std::thread::available_parallelism()
            .map_or(1, std::num::NonZeroUsize::get)
            .clamp(1, 16)
            .min(height)
    };
    if threads <= 1 {
        for (y, row) in out.chunks_mut(width).enumerate() {
            f(y, row);
        }
        return;
    }
    let rows_per = height.div_ceil(threads);
    std::thread::scope(|s| {
        for (t, band) in out.chunks_mut(rows_per * width).enumerate() {
            let f = &f;
            s.spawn(move || {
                for (k, row) in band.chunks_mut(width).enumerate() {
                    f(t * rows_per + k, row);
                }
            });
        }
    });
}

/// sRGB → linear, the reference's piecewise curve.
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        libm::powf((c + 0.055) / 1.055, 2.4)
    }
}

/// Linear RGB → XYZ (D65), the reference's fractions (rounded to `f32`
/// first, then divided, as it does).
fn linear_to_xyz([r, g, b]: [f32; 3]) -> [f32; 3] {
    let m = [
        [
            10135552.0f32 / 24577794.0,
            8788810.0 / 24577794.0,
            4435075.0 / 24577794.0,
        ],
        [
            2613072.0 / 12288897.0,
            8788810.0 / 12288897.0,
            887015.0 / 12288897.0,
        ],
        [
            1425312.0 / 73733382.0,
            8788810.0 / 73733382.0,
            70074185.0 / 73733382.0,
        ],
    ];
    m.map(|row| row[0] * r + row[1] * g + row[2] * b)
}

/// XYZ → linear RGB (D65), the reference's matrix.
fn xyz_to_linear([x, y, z]: [f32; 3]) -> [f32; 3] {
    [
        3.241003275 * x + -1.537398934 * y + -0.498615861 * z,
        -0.969224334 * x + 1.875930071 * y + 0.041554224 * z,
        0.055639423 * x + -0.204011202 * y + 1.057148933 * z,
    ]
}

/// XYZ → YCxCz (the linear opponent space the filters work in).
fn xyz_to_ycxcz(xyz: [f32; 3]) -> [f32; 3] {
    let [x, y, z] = [
        xyz[0] * INV_WHITE[0],
        xyz[1] * INV_WHITE[1],
        xyz[2] * INV_WHITE[2],
    ];
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

/// YCxCz → XYZ.
fn ycxcz_to_xyz([yy, cx, cz]: [f32; 3]) -> [f32; 3] {
    let y = (yy + 16.0) / 116.0;
    let (cx, cz) = (cx / 500.0, cz / 200.0);
    [(y + cx) * WHITE[0], y * WHITE[1], (y - cz) * WHITE[2]]
}

/// XYZ → CIE L*a*b* (D65), with the reference's `powf(v, 1/3)`.
fn xyz_to_lab(xyz: [f32; 3]) -> [f32; 3] {
    let delta = 6.0f32 / 29.0;
    let delta_square = delta * delta;
    let delta_cube = delta * delta_square;
    let factor = 1.0 / (3.0 * delta_square);
    let term = 4.0f32 / 29.0;
    let f = |v: f32| {
        if v > delta_cube {
            libm::powf(v, 1.0 / 3.0)
        } else {
            factor * v + term
        }
    };
    let [x, y, z] = [
        f(xyz[0] * INV_WHITE[0]),
        f(xyz[1] * INV_WHITE[1]),
        f(xyz[2] * INV_WHITE[2]),
    ];
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

/// L*a*b* with the Hunt adjustment: a and b scaled by L/100.
fn hunt([l, a, b]: [f32; 3]) -> [f32; 3] {
    [l, 0.01 * l * a, 0.01 * l * b]
}

/// HyAB distance: city block on L, Euclidean on (a, b).
fn hyab(p: [f32; 3], q: [f32; 3]) -> f32 {
    let (da, db) = (p[1] - q[1], p[2] - q[2]);
    (p[0] - q[0]).abs() + f32::sqrt(da * da + db * db)
}

/// A linear RGB colour to Hunt-adjusted L*a*b*.
fn linear_to_hunt_lab(rgb: [f32; 3]) -> [f32; 3] {
    hunt(xyz_to_lab(linear_to_xyz(rgb)))
}

/// An image in YCxCz, one plane per channel, row-major.
struct Planes {
    y: Vec<f32>,
    cx: Vec<f32>,
    cz: Vec<f32>,
}

/// sRGB over black, linearised and clamped to [0, 1], of a sample and its
/// alpha: the value rounded to `f32` (as the reference is given it).
fn linear_over_black(c: u32, alpha: u32, max: f64) -> f32 {
    let s = (f64::from(c) / max * (f64::from(alpha) / max)) as f32;
    srgb_to_linear(s).clamp(0.0, 1.0)
}

/// An image as YCxCz planes: its colour over black, linearised. 8-bit
/// samples go through a table of the (sample, alpha) pairs met (the same
/// function of the same inputs, computed once).
fn to_ycxcz<S: Sample>(px: &[[S; 4]], max: f64) -> Planes {
    let mut table = if max <= 255.0 {
        vec![f32::NAN; 256 * 256]
    } else {
        Vec::new()
    };
    let mut linear = |c: u32, alpha: u32| -> f32 {
        match table.get_mut((alpha * 256 + c) as usize) {
            Some(v) if !v.is_nan() => *v,
            Some(v) => {
                *v = linear_over_black(c, alpha, max);
                *v
            }
            None => linear_over_black(c, alpha, max),
        }
    };
    let n = px.len();
    let mut out = Planes {
        y: Vec::with_capacity(n),
        cx: Vec::with_capacity(n),
        cz: Vec::with_capacity(n),
    };
    for p in px {
        let alpha = p[3].level();
        let lin = [0, 1, 2].map(|c| linear(p[c].level(), alpha));
        let [y, cx, cz] = xyz_to_ycxcz(linear_to_xyz(lin));
        out.y.push(y);
        out.cx.push(cx);
        out.cz.push(cz);
    }
    out
}

/// Both images in YCxCz, B's ignored pixels replaced by A's.
fn planes(a: &Image, b: &Image, considered: Option<&[bool]>) -> (Planes, Planes) {
    let (pa, mut pb) = match (a.rgba16(), b.rgba16()) {
        (None, None) => (to_ycxcz(a.rgba8(), 255.0), to_ycxcz(b.rgba8(), 255.0)),
        _ => (
            to_ycxcz(&a.to_rgba16(), 65535.0),
            to_ycxcz(&b.to_rgba16(), 65535.0),
        ),
    };
    if let Some(c) = considered {
        for (i, _) in c.iter().enumerate().filter(|(_, &keep)| !keep) {
            pb.y[i] = pa.y[i];
            pb.cx[i] = pa.cx[i];
            pb.cz[i] = pa.cz[i];
        }
    }
    (pa, pb)
}

/// The contrast sensitivity filters' taps: (Y, Cx) normalised to sum 1
/// each, and the two Cz square-root Gaussians normalised so that their
/// separable squares sum to 1 (the reference's `setSpatialFilters`).
fn spatial_filters(ppd: f32) -> (Vec<[f32; 2]>, Vec<[f32; 2]>) {
    let pi_sq = PI * PI;
    let radius = libm::ceilf(3.0 * f32::sqrt(CSF_MAX_B / (2.0 * pi_sq)) * ppd) as i32;
    let gauss = |x2: f32, (a, b): (f32, f32)| a * f32::sqrt(PI / b) * libm::expf(-pi_sq * x2 / b);
    let gauss_sqrt = |x2: f32, (a, b): (f32, f32)| {
        f32::sqrt(a * f32::sqrt(PI / b)) * libm::expf(-pi_sq * x2 / b)
    };
    let delta_x = 1.0 / ppd;
    let (mut ycx, mut cz) = (Vec::new(), Vec::new());
    let (mut sums_ycx, mut sums_cz) = ([0.0f32; 2], [0.0f32; 2]);
    for i in -radius..=radius {
        let x = i as f32 * delta_x;
        let x2 = x * x;
        let w_ycx = [gauss(x2, CSF_Y), gauss(x2, CSF_CX)];
        let w_cz = [gauss_sqrt(x2, CSF_CZ1), gauss_sqrt(x2, CSF_CZ2)];
        for k in 0..2 {
            sums_ycx[k] += w_ycx[k];
            sums_cz[k] += w_cz[k];
        }
        ycx.push(w_ycx);
        cz.push(w_cz);
    }
    let norm_ycx = [1.0 / sums_ycx[0], 1.0 / sums_ycx[1]];
    let norm_cz = 1.0 / f32::sqrt(sums_cz[0] * sums_cz[0] + sums_cz[1] * sums_cz[1]);
    for w in &mut ycx {
        *w = [w[0] * norm_ycx[0], w[1] * norm_ycx[1]];
    }
    for w in &mut cz {
        *w = [w[0] * norm_cz, w[1] * norm_cz];
    }
    (ycx, cz)
}

/// The feature filter's taps: Gaussian (sum 1), its first derivative and
/// its second, each with positive and negative weights summing to ±1.
fn feature_filter(ppd: f32) -> Vec<[f32; 3]> {
    let sd = 0.5 * GW * ppd;
    let radius = libm::ceilf(3.0 * sd) as i32;
    let mut taps = Vec::new();
    let (mut g_sum, mut dg_pos, mut dg_neg, mut ddg_pos, mut ddg_neg) =
        (0.0f32, 0.0f32, 0.0f32, 0.0f32, 0.0f32);
    for i in -radius..=radius {
        let x = i as f32;
        let g = libm::expf(-(x * x) / (2.0 * sd * sd));
        g_sum += g;
        let dg = -x * g;
        if dg > 0.0 {
            dg_pos += dg;
        } else {
            dg_neg -= dg;
        }
        let ddg = (x * x / (sd * sd) - 1.0) * g;
        if ddg > 0.0 {
            ddg_pos += ddg;
        } else {
            ddg_neg -= ddg;
        }
        taps.push([g, dg, ddg]);
    }
    taps.iter()
        .map(|&[g, dg, ddg]| {
            [
                g / g_sum,
                dg / if dg > 0.0 { dg_pos } else { dg_neg },
                ddg / if ddg > 0.0 { ddg_pos } else { ddg_neg },
            ]
        })
        .collect()
}

/// The index `i + k − r` clamped to `0..n`.
#[inline]
fn clamped(i: usize, k: usize, r: usize, n: usize) -> usize {
    (i + k).saturating_sub(r).min(n - 1)
}

/// `plane` (rows of `w`) convolved along its rows with `taps` (centred),
/// the edge pixel repeated: each output Σₖ tapₖ·in[x + k − r], summed
/// in tap order from 0.
fn horizontal(plane: &[f32], w: usize, taps: &[f32]) -> Vec<f32> {
    let r = taps.len() / 2;
    let mut out = vec![0.0f32; plane.len()];
    for_rows(&mut out, w, |y, row| {
        let src = &plane[y * w..(y + 1) * w];
        let padded: Vec<f32> = (0..w + 2 * r).map(|j| src[clamped(j, 0, r, w)]).collect();
        for (k, &t) in taps.iter().enumerate() {
            for (o, &v) in row.iter_mut().zip(&padded[k..k + w]) {
                *o += t * v;
            }
        }
    });
    out
}

/// Row `y` of `plane` (`w × h`) convolved along its columns with `taps`
/// into `out`, the edge row repeated, summed in tap order from 0.
fn vertical_row(plane: &[f32], w: usize, h: usize, y: usize, taps: &[f32], out: &mut [f32]) {
    let r = taps.len() / 2;
    out.fill(0.0);
    for (k, &t) in taps.iter().enumerate() {
        let yy = clamped(y, k, r, h);
        for (o, &v) in out.iter_mut().zip(&plane[yy * w..(yy + 1) * w]) {
            *o += t * v;
        }
    }
}

/// One image's planes filtered along the rows by the contrast sensitivity
/// filters: Y·wY, Cx·wCx, Cz·wCz1, Cz·wCz2.
fn csf_horizontal(p: &Planes, w: usize, taps: &Csf) -> [Vec<f32>; 4] {
    [
        horizontal(&p.y, w, &taps.y),
        horizontal(&p.cx, w, &taps.cx),
        horizontal(&p.cz, w, &taps.cz1),
        horizontal(&p.cz, w, &taps.cz2),
    ]
}

/// The contrast sensitivity filters' taps, one vector per Gaussian.
struct Csf {
    y: Vec<f32>,
    cx: Vec<f32>,
    cz1: Vec<f32>,
    cz2: Vec<f32>,
}

/// The colour difference per pixel, in [0, 1] (before the feature term).
fn colour_difference(pa: &Planes, pb: &Planes, w: usize, ppd: f32) -> Vec<f32> {
    let h = pa.y.len() / w;
    let (ycx, cz) = spatial_filters(ppd);
    let taps = Csf {
        y: ycx.iter().map(|t| t[0]).collect(),
        cx: ycx.iter().map(|t| t[1]).collect(),
        cz1: cz.iter().map(|t| t[0]).collect(),
        cz2: cz.iter().map(|t| t[1]).collect(),
    };
    let (ha, hb) = (csf_horizontal(pa, w, &taps), csf_horizontal(pb, w, &taps));
    let cmax = libm::powf(
        hyab(
            linear_to_hunt_lab([0.0, 1.0, 0.0]),
            linear_to_hunt_lab([0.0, 0.0, 1.0]),
        ),
        GQC,
    );
    let pccmax = GPC * cmax;
    let mut out = vec![0.0f32; pa.y.len()];
    for_rows(&mut out, w, |y, row| {
        // Per image, the four filtered rows.
        let filtered = |hp: &[Vec<f32>; 4]| {
            let mut rows = [
                vec![0.0f32; w],
                vec![0.0f32; w],
                vec![0.0f32; w],
                vec![0.0f32; w],
            ];
            for ((plane, t), out) in hp
                .iter()
                .zip([&taps.y, &taps.cx, &taps.cz1, &taps.cz2])
                .zip(&mut rows)
            {
                vertical_row(plane, w, h, y, t, out);
            }
            rows
        };
        let (fa, fb) = (filtered(&ha), filtered(&hb));
        let lab = |f: &[Vec<f32>; 4], x: usize| {
            let rgb = xyz_to_linear(ycxcz_to_xyz([f[0][x], f[1][x], f[2][x] + f[3][x]]));
            linear_to_hunt_lab(rgb.map(|v| v.clamp(0.0, 1.0)))
        };
        for (x, o) in row.iter_mut().enumerate() {
            let de = libm::powf(hyab(lab(&fa, x), lab(&fb, x)), GQC);
            *o = if de < pccmax {
                de * (GPT / pccmax)
            } else {
                GPT + ((de - pccmax) / (cmax - pccmax)) * (1.0 - GPT)
            };
        }
    });
    out
}

/// The feature difference per pixel, in [0, 1].
fn feature_difference(pa: &Planes, pb: &Planes, w: usize, ppd: f32) -> Vec<f32> {
    let h = pa.y.len() / w;
    let filter = feature_filter(ppd);
    let tap = |k: usize| filter.iter().map(|t| t[k]).collect::<Vec<f32>>();
    let (g, dg, ddg) = (tap(0), tap(1), tap(2));
    let (one_over_116, sixteen_over_116) = (1.0f32 / 116.0, 16.0f32 / 116.0);
    // Along the rows, on Y normalised to [0, 1]: (dx, ddx, gauss).
    let along_rows = |p: &Planes| {
        let yn: Vec<f32> =
            p.y.iter()
                .map(|&v| v * one_over_116 + sixteen_over_116)
                .collect();
        [
            horizontal(&yn, w, &dg),
            horizontal(&yn, w, &ddg),
            horizontal(&yn, w, &g),
        ]
    };
    let (ha, hb) = (along_rows(pa), along_rows(pb));
    let normalisation = 1.0 / f32::sqrt(2.0);
    let mut out = vec![0.0f32; pa.y.len()];
    for_rows(&mut out, w, |y, row| {
        // Along the columns: dx, ddx (by the Gaussian), dy, ddy.
        let features = |hp: &[Vec<f32>; 3]| {
            let mut rows = [
                vec![0.0f32; w],
                vec![0.0f32; w],
                vec![0.0f32; w],
                vec![0.0f32; w],
            ];
            let [dx, ddx, dy, ddy] = &mut rows;
            vertical_row(&hp[0], w, h, y, &g, dx);
            vertical_row(&hp[1], w, h, y, &g, ddx);
            vertical_row(&hp[2], w, h, y, &dg, dy);
            vertical_row(&hp[2], w, h, y, &ddg, ddy);
            rows
        };
        let (fa, fb) = (features(&ha), features(&hb));
        let edge_point = |f: &[Vec<f32>; 4], x: usize| {
            let (dx, ddx, dy, ddy) = (f[0][x], f[1][x], f[2][x], f[3][x]);
            (
                f32::sqrt(dx * dx + dy * dy),
                f32::sqrt(ddx * ddx + ddy * ddy),
            )
        };
        for (x, o) in row.iter_mut().enumerate() {
            let ((edge_a, point_a), (edge_b, point_b)) = (edge_point(&fa, x), edge_point(&fb, x));
            let (de, dp) = ((edge_a - edge_b).abs(), (point_a - point_b).abs());
            *o = libm::powf(normalisation * if de > dp { de } else { dp }, GQF);
        }
    });
    out
}

/// The FLIP error map of test image `b` against reference `a` (same size;
/// the caller checks), row-major, each value in [0, 1].
pub(crate) fn flip_map(a: &Image, b: &Image, ppd: f64, considered: Option<&[bool]>) -> Vec<f64> {
    let w = a.width() as usize;
    let ppd = ppd as f32;
    let (pa, pb) = planes(a, b, considered);
    let colour = colour_difference(&pa, &pb, w, ppd);
    let feature = feature_difference(&pa, &pb, w, ppd);
    colour
        .iter()
        .zip(&feature)
        .map(|(&c, &f)| f64::from(libm::powf(c, 1.0 - f)))
        .collect()
}

/// Mean, 95th percentile and maximum of the map over the compared pixels
/// (all zero when none is compared).
pub(crate) fn stats(map: &[f64], considered: Option<&[bool]>, ppd: f64) -> FlipStats {
    let mut values: Vec<f64> = match considered {
        Some(c) => map
            .iter()
            .zip(c)
            .filter(|(_, &k)| k)
            .map(|(&v, _)| v)
            .collect(),
        None => map.to_vec(),
    };
    if values.is_empty() {
        return FlipStats {
            ppd,
            mean: 0.0,
            p95: 0.0,
            max: 0.0,
        };
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    values.sort_by(f64::total_cmp);
    let rank = 0.95 * (values.len() - 1) as f64;
    let lo = libm::floor(rank) as usize;
    let hi = (lo + 1).min(values.len() - 1);
    let frac = rank - lo as f64;
    let p95 = values[lo] + (values[hi] - values[lo]) * frac;
    FlipStats {
        ppd,
        mean,
        p95,
        max: values[values.len() - 1],
    }
}

/// Whether a pixels-per-degree value is usable (finite and > 0).
pub(crate) fn valid_ppd(ppd: f64) -> bool {
    ppd.is_finite() && ppd > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_sizes_follow_the_reference() {
        // Radius ⌈3·√(0.04/2π²)·67.02⌉ = ⌈9.05⌉ = 10; feature ⌈3·2.748⌉ = 9.
        let (ycx, cz) = spatial_filters(DEFAULT_PPD as f32);
        assert_eq!((ycx.len(), cz.len()), (21, 21));
        assert_eq!(feature_filter(DEFAULT_PPD as f32).len(), 19);
        let s: f32 = ycx.iter().map(|w| w[0]).sum();
        assert!((s - 1.0).abs() < 1e-6);
        let (s1, s2): (f32, f32) = (cz.iter().map(|w| w[0]).sum(), cz.iter().map(|w| w[1]).sum());
        assert!((s1 * s1 + s2 * s2 - 1.0).abs() < 1e-5);
        let f = feature_filter(DEFAULT_PPD as f32);
        let pos: f32 = f.iter().map(|t| t[1]).filter(|&v| v > 0.0).sum();
        let neg: f32 = f.iter().map(|t| t[2]).filter(|&v| v < 0.0).sum();
        assert!((pos - 1.0).abs() < 1e-6 && (neg + 1.0).abs() < 1e-6);
    }

    #[test]
    fn colour_conversions_round_trip() {
        for rgb in [[0.2, 0.5, 0.9], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]] {
            let back = xyz_to_linear(ycxcz_to_xyz(xyz_to_ycxcz(linear_to_xyz(rgb))));
            for c in 0..3 {
                assert!((back[c] - rgb[c]).abs() < 1e-5, "{rgb:?} -> {back:?}");
            }
        }
        // White is L* = 100, a* = b* = 0.
        let lab = xyz_to_lab(linear_to_xyz([1.0, 1.0, 1.0]));
        assert!((lab[0] - 100.0).abs() < 1e-4 && lab[1].abs() < 1e-3 && lab[2].abs() < 1e-3);
        // The default viewing condition: 3840·π/180 to f32 precision.
        assert!((DEFAULT_PPD - 3840.0 * std::f64::consts::PI / 180.0).abs() < 1e-4);
    }

    #[test]
    fn percentile_interpolates_like_numpy() {
        // numpy.percentile(range(11), 95) = 9.5; of [0, 1] = 0.95.
        let map: Vec<f64> = (0..11).map(f64::from).collect();
        let s = stats(&map, None, 1.0);
        assert_eq!((s.mean, s.p95, s.max), (5.0, 9.5, 10.0));
        assert_eq!(stats(&[1.0, 0.0], None, 1.0).p95, 0.95);
        let s = stats(&[1.0, 0.5], Some(&[false, true]), 1.0);
        assert_eq!((s.mean, s.p95, s.max), (0.5, 0.5, 0.5));
        assert_eq!(stats(&[1.0], Some(&[false]), 1.0).max, 0.0);
    }
}
