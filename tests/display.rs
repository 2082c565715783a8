//! The display stage through the public API and the command line: the
//! reference's intensity-level vectors, properties of the video lookup
//! table, dithering, exposure, 16-bit output, `scanline lut` and the
//! display flags of `scanline render`.
//!
//! The golden images of the display example scenes
//! (`examples/scenes/display-*.toml`) are checked by `tests/golden.rs`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

use scanline::display::{
    bayer_matrix, lut_table, srgb_encode, Display, DisplayImage, DisplaySettings, Dither, Exposure,
    Gamma, Levels, SRGB_BREAK_LINEAR,
};
use scanline::plot::{lut_figure, FigureOptions};
use scanline::{to_byte, Scene};

const BIN: &str = env!("CARGO_BIN_EXE_scanline");

// ---------------------------------------------------------------------------
// Helpers

fn settings(f: impl FnOnce(&mut DisplaySettings)) -> DisplaySettings {
    let mut s = DisplaySettings::default();
    f(&mut s);
    s
}

fn display(f: impl FnOnce(&mut DisplaySettings)) -> Display {
    Display::new(&settings(f)).expect("valid display settings")
}

/// Stored values of a `w`×`h` image.
fn stored(d: &Display, w: u32, h: u32, color: &[[f32; 3]]) -> Vec<u16> {
    d.stored_values(w, h, color)
}

/// The displayed intensity of each stored value of channel 0, found by
/// looking the value up among the table's (distinct) stored values.
fn shown_intensity(d: &Display, code: u16) -> f64 {
    let lut = d.lut();
    let k = lut
        .codes(0)
        .iter()
        .position(|&c| c == code)
        .unwrap_or_else(|| panic!("{code} is not a stored value of the table"));
    lut.intensities(0)[k]
}

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        let mut s = self.0;
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        self.0 = s;
        (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A fresh directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "scanline-display-{}-{n}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn write(&self, name: &str, contents: &str) -> PathBuf {
        let p = self.join(name);
        std::fs::write(&p, contents).unwrap();
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .output()
        .expect("running the scanline binary")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts exit code 2 with exactly one line on stderr and returns it.
fn bad_input(out: &Output) -> String {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err:?}");
    err.trim_end().to_owned()
}

/// A small scene; `[display]` is appended by the tests (line 22 on).
const SCENE: &str = "[image]
width = 48
height = 32
background = [0.05, 0.06, 0.09]
[camera]
eye = [0, 0, 4]
target = 0
fov_y = 40
[render]
shading = \"phong\"
[ambient]
intensity = 0.2
[[lights]]
position = [-2, 2, 4]
intensity = 1
[materials.m]
ka = 0.5
kd = [0.25, 0.45, 0.85]
ks = 0.7
shininess = 40
[[objects]]
sphere = { radius = 1 }
material = \"m\"
";

// ---------------------------------------------------------------------------
// The reference's vectors

#[test]
fn reference_levels_eighth_and_three() {
    let l = Levels::logarithmic(4, 0.125);
    let r = l.ratio().unwrap();
    assert!((r - 2.0).abs() < 1e-14, "r = {r}");
    for (got, want) in l.values().iter().zip([0.125, 0.25, 0.5, 1.0]) {
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
    }
    // The same through a display built from settings.
    let d = display(|s| {
        s.levels = Some(4);
        s.min_intensity = Some([0.125; 3]);
    });
    assert_eq!(d.lut().len(), 4);
    assert_eq!(d.levels()[1].values(), l.values());
}

#[test]
fn reference_levels_one_percent_eight_bits() {
    // I_0 = 0.01, n = 255: r = 1.0182 (4 digits); levels 0.01, 0.0102,
    // 0.0104, …, 0.9821, 1.
    let d = display(|s| s.min_intensity = Some([0.01; 3]));
    let l = &d.levels()[0];
    assert_eq!(l.count(), 256);
    assert_eq!(format!("{:.4}", l.ratio().unwrap()), "1.0182");
    let v = l.values();
    assert_eq!(v[0], 0.01);
    assert_eq!(format!("{:.4}", v[1]), "0.0102");
    assert_eq!(format!("{:.4}", v[2]), "0.0104");
    assert_eq!(format!("{:.4}", v[254]), "0.9821");
    assert_eq!(v[255], 1.0);
}

// ---------------------------------------------------------------------------
// The lookup table

#[test]
fn lut_is_monotone_for_random_displays() {
    let mut rng = Rng(0x5eed_1234);
    for case in 0..300 {
        let levels = 2 + (rng.next() * 300.0) as u32;
        let bit_depth = if rng.next() < 0.5 || levels > 256 {
            16
        } else {
            8
        };
        let log = rng.next() < 0.7;
        let g = [
            0.3 + 3.0 * rng.next(),
            0.3 + 3.0 * rng.next(),
            0.3 + 3.0 * rng.next(),
        ];
        let d = display(|s| {
            s.levels = Some(levels);
            s.bit_depth = bit_depth;
            if log {
                s.min_intensity = Some([
                    1e-4 + 0.3 * rng.next(),
                    1e-4 + 0.3 * rng.next(),
                    1e-4 + 0.3 * rng.next(),
                ]);
            }
            s.gamma = if case % 7 == 0 {
                Gamma::Srgb
            } else {
                Gamma::Power(g)
            };
            s.a = [0.5 + rng.next(), 0.5 + rng.next(), 0.5 + rng.next()];
        });
        let lut = d.lut();
        for c in 0..3 {
            let codes = lut.codes(c);
            assert!(
                codes.windows(2).all(|w| w[0] <= w[1]),
                "case {case}, channel {c}: {codes:?}"
            );
            let v = lut.voltages(c);
            assert!(v.windows(2).all(|w| w[0] <= w[1]), "case {case}");
            assert!(v.iter().all(|&x| (0.0..=1.0).contains(&x)), "case {case}");
            assert!(u32::from(*codes.last().unwrap()) <= lut.max_code());
        }
    }
}

#[test]
fn gamma_one_linear_levels_is_the_identity() {
    for bits in [8u32, 16] {
        let d = display(|s| s.bit_depth = bits);
        let lut = d.lut();
        assert_eq!(lut.len() as u32, lut.max_code() + 1);
        for (k, &code) in lut.codes(0).iter().enumerate() {
            assert_eq!(usize::from(code), k, "{bits} bits, level {k}");
        }
    }
    // And the whole 8-bit mapping equals byte = round(255·I), for every
    // value a channel can take on a sampled grid and at every rounding
    // boundary.
    let d = Display::default();
    let mut values: Vec<f32> = (0..=100_000).map(|k| k as f32 / 100_000.0).collect();
    for k in 0..255 {
        let edge = (k as f32 + 0.5) / 255.0;
        let bits = edge.to_bits();
        values.extend([f32::from_bits(bits - 1), edge, f32::from_bits(bits + 1)]);
    }
    values.extend([-1.0, 2.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
    let color: Vec<[f32; 3]> = values.iter().map(|&v| [v, 1.0 - v, v * 0.5]).collect();
    let out = stored(&d, color.len() as u32, 1, &color);
    for (px, c) in out.chunks_exact(3).zip(&color) {
        for ch in 0..3 {
            assert_eq!(px[ch], u16::from(to_byte(c[ch])), "{c:?}");
        }
    }
}

#[test]
fn srgb_lookup_table_follows_the_standard_at_the_break_point() {
    // 65536 linear levels at 16 bits: levels are k/65535; find those
    // around L = 0.0031308 and check the stored values against the
    // standard's two formulas.
    let d = display(|s| {
        s.gamma = Gamma::Srgb;
        s.bit_depth = 16;
    });
    let lut = d.lut();
    let k_break = (SRGB_BREAK_LINEAR * 65535.0) as usize; // 205
    for k in k_break - 3..=k_break + 3 {
        let l = k as f64 / 65535.0;
        let v = if l <= 0.0031308 {
            12.92 * l
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        };
        assert!((lut.voltages(0)[k] - v).abs() < 1e-12, "level {k}");
        assert_eq!(
            u32::from(lut.codes(0)[k]),
            (v * 65535.0 + 0.5).floor() as u32,
            "level {k}"
        );
    }
    // At the break point the linear piece gives 12.92·0.0031308 =
    // 0.040449936, and the power piece meets it there.
    assert_eq!(srgb_encode(SRGB_BREAK_LINEAR), 12.92 * 0.0031308);
    let power = 1.055 * 0.0031308f64.powf(1.0 / 2.4) - 0.055;
    assert!((power - 0.040_449_936).abs() < 1e-7, "{power}");
    // The familiar 8-bit values: linear 0.5 → 188, 0.2 → 124.
    let d8 = display(|s| s.gamma = Gamma::Srgb);
    assert_eq!(
        d8.stored_values(2, 1, &[[0.5; 3], [0.2; 3]]),
        [188, 188, 188, 124, 124, 124]
    );
}

#[test]
fn gamma_and_a_in_the_table() {
    // Reference example: 4 levels from 1/8, γ = 2.2: V_k = I_k^(1/2.2).
    let d = display(|s| {
        s.levels = Some(4);
        s.min_intensity = Some([0.125; 3]);
        s.gamma = Gamma::Power([2.2; 3]);
    });
    assert_eq!(d.lut().codes(0), &[99, 136, 186, 255]);
    // a = 2 (a monitor twice as bright): V = (I/2)^(1/2.2).
    let d = display(|s| {
        s.levels = Some(2);
        s.gamma = Gamma::Power([2.2; 3]);
        s.a = [2.0; 3];
    });
    assert_eq!(d.lut().codes(0), &[0, 186]);
}

// ---------------------------------------------------------------------------
// Dithering

#[test]
fn ordered_dither_of_level_two_and_a_half_is_a_fifty_percent_pattern() {
    // 4 linear levels: 0, 1/3, 2/3, 1; a flat field at level 2.5.
    for size in [2u32, 4, 8] {
        let d = display(|s| {
            s.levels = Some(4);
            s.dither = Dither::Ordered { size };
        });
        let (w, h) = (16u32, 16u32);
        let color = vec![[2.5f32 / 3.0; 3]; (w * h) as usize];
        let out = stored(&d, w, h, &color);
        let (lo, hi) = (d.lut().code(0, 2), d.lut().code(0, 3));
        let up: Vec<bool> = out
            .chunks_exact(3)
            .map(|p| {
                assert!(p[0] == lo || p[0] == hi, "{p:?}");
                assert!(p[0] == p[1] && p[1] == p[2]);
                p[0] == hi
            })
            .collect();
        assert_eq!(
            up.iter().filter(|&&u| u).count(),
            (w * h / 2) as usize,
            "{size}"
        );
        // Every N×N tile holds exactly half; the pattern is the matrix's
        // lower half of entries.
        let m = bayer_matrix(size);
        let n = size as usize;
        for y in 0..h as usize {
            for x in 0..w as usize {
                let entry = m[(y % n) * n + x % n];
                assert_eq!(
                    up[y * w as usize + x],
                    entry < size * size / 2,
                    "({x}, {y})"
                );
            }
        }
        if size == 2 {
            // A checkerboard.
            for y in 0..h as usize {
                for x in 0..w as usize {
                    assert_eq!(up[y * w as usize + x], (x + y) % 2 == 0, "({x}, {y})");
                }
            }
        }
    }
    // Logarithmic levels: halfway in intensity between levels 2 and 3.
    let d = display(|s| {
        s.levels = Some(4);
        s.min_intensity = Some([0.125; 3]);
        s.dither = Dither::Ordered { size: 4 };
    });
    let color = vec![[0.75f32; 3]; 64];
    let out = stored(&d, 8, 8, &color);
    let hi = d.lut().code(0, 3);
    assert_eq!(out.chunks_exact(3).filter(|p| p[0] == hi).count(), 32);
}

#[test]
fn ordered_dither_keeps_a_flat_fields_mean() {
    // Any flat value: the fraction of upper levels is its position in the
    // step, to 1/N² (8×8: 1/64).
    let d = display(|s| {
        s.levels = Some(8);
        s.dither = Dither::Ordered { size: 8 };
    });
    for k in 0..=70 {
        let v = k as f32 / 70.0;
        let color = vec![[v; 3]; 64 * 64];
        let out = stored(&d, 64, 64, &color);
        let mean = out
            .chunks_exact(3)
            .map(|p| shown_intensity(&d, p[0]))
            .sum::<f64>()
            / (64.0 * 64.0);
        assert!(
            (mean - f64::from(v)).abs() <= (1.0 / 7.0) / 64.0 + 1e-9,
            "{v}: {mean}"
        );
    }
}

#[test]
fn error_diffusion_keeps_the_mean_of_a_ramp() {
    let (w, h) = (256u32, 24u32);
    let ramp: Vec<[f32; 3]> = (0..h)
        .flat_map(|_| (0..w).map(|x| [x as f32 / (w - 1) as f32; 3]))
        .collect();
    for (levels, log) in [
        (2u32, false),
        (4, false),
        (8, false),
        (4, true),
        (8, true),
        (16, true),
    ] {
        let d = display(|s| {
            s.levels = Some(levels);
            if log {
                s.min_intensity = Some([0.02; 3]);
            }
            s.dither = Dither::FloydSteinberg;
        });
        let out = stored(&d, w, h, &ramp);
        let shown: Vec<f64> = out
            .chunks_exact(3)
            .map(|p| shown_intensity(&d, p[0]))
            .collect();
        // Below I_0 nothing darker can be shown: compare with the ramp as
        // the display can show it.
        let lo = d.levels()[0].min();
        let want: Vec<f64> = ramp.iter().map(|c| f64::from(c[0]).max(lo)).collect();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let tol = 1.0 / f64::from(levels);
        let (m_out, m_in) = (mean(&shown), mean(&want));
        assert!(
            (m_out - m_in).abs() < tol,
            "{levels} levels (log {log}): {m_out} vs {m_in}"
        );
        // Much better than that over the whole image, and in every band of
        // 32 columns (a local mean, where plain rounding is off by up to
        // half a step).
        assert!(
            (m_out - m_in).abs() < tol / 10.0,
            "{levels}: {m_out} vs {m_in}"
        );
        for band in 0..(w / 32) as usize {
            let cols = |v: &[f64]| -> f64 {
                let mut sum = 0.0;
                for y in 0..h as usize {
                    for x in band * 32..(band + 1) * 32 {
                        sum += v[y * w as usize + x];
                    }
                }
                sum / (32.0 * f64::from(h))
            };
            let (a, b) = (cols(&shown), cols(&want));
            assert!(
                (a - b).abs() < tol,
                "{levels} levels, band {band}: {a} vs {b}"
            );
        }
        // Both neighbouring levels appear in the middle of a step.
        let distinct: std::collections::BTreeSet<u16> = out.iter().copied().collect();
        assert_eq!(distinct.len(), levels as usize, "{levels}");
    }
}

#[test]
fn dithering_is_deterministic() {
    let scene = Scene::from_toml_str(
        &format!("{SCENE}[display]\nlevels = 4\ndither = \"floyd-steinberg\"\n"),
        Path::new(""),
        None,
    )
    .unwrap();
    let a = scanline::render(&scene).unwrap().to_rgb8();
    let b = scanline::render(&scene).unwrap().to_rgb8();
    assert_eq!(a, b);
}

// ---------------------------------------------------------------------------
// Exposure, clipping, bit depth, through the renderer

fn render_scene(display: &str) -> scanline::Frame {
    let text = format!("{SCENE}[display]\n{display}");
    let scene = Scene::from_toml_str(&text, Path::new(""), None).unwrap();
    scanline::render(&scene).unwrap()
}

#[test]
fn no_display_table_and_explicit_defaults_render_alike() {
    let plain = Scene::from_toml_str(SCENE, Path::new(""), None).unwrap();
    let a = scanline::render(&plain).unwrap();
    let b = render_scene(
        "levels = \"linear\"\ngamma = 1\na = 1\nexposure = \"clip\"\ndither = \"none\"\nbit_depth = 8\n",
    );
    assert_eq!(a.to_rgb8(), b.to_rgb8());
    // And both are the plain conversion of the linear colour.
    let bytes: Vec<u8> = a.color.iter().flat_map(|c| c.map(to_byte)).collect();
    assert_eq!(a.to_rgb8().into_raw(), bytes);
}

#[test]
fn exposure_scales_before_the_clip() {
    // A light 4× too bright: clipped, the lit side is flat white-blue.
    let bright = SCENE.replace(
        "position = [-2, 2, 4]\nintensity = 1",
        "position = [-2, 2, 4]\nintensity = 4",
    );
    let clip = Scene::from_toml_str(&bright, Path::new(""), None).unwrap();
    let clipped = scanline::render(&clip).unwrap();
    let mut exposed_scene = clip.clone();
    exposed_scene.display.exposure = Exposure::Scale(0.25);
    let exposed = scanline::render(&exposed_scene).unwrap();
    // The original scene, and the bright one exposed by 1/4: the same
    // image (the model is linear in the light), to rounding.
    let reference = scanline::render(
        &Scene::from_toml_str(
            &SCENE
                .replace("ambient]\nintensity = 0.2", "ambient]\nintensity = 0.05")
                .replace(
                    "background = [0.05, 0.06, 0.09]",
                    "background = [0.0125, 0.015, 0.0225]",
                ),
            Path::new(""),
            None,
        )
        .unwrap(),
    )
    .unwrap();
    let (e, r) = (exposed.to_rgb8(), reference.to_rgb8());
    let max_diff = e
        .as_raw()
        .iter()
        .zip(r.as_raw())
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap();
    assert!(max_diff <= 1, "{max_diff}");
    // Clipping flattened many pixels to 255 in some channel; the exposure
    // kept them apart.
    let saturated = |img: &image::RgbImage| img.as_raw().iter().filter(|&&v| v == 255).count();
    assert!(
        saturated(&clipped.to_rgb8()) > 10 * saturated(&e).max(1),
        "{}",
        saturated(&e)
    );
}

#[test]
fn sixteen_bit_png() {
    let dir = TempDir::new("sixteen");
    let frame = render_scene("bit_depth = 16\ngamma = 2.2\n");
    let DisplayImage::Rgb16(img) = frame.to_display_image() else {
        panic!("expected 16 bits");
    };
    let path = dir.join("out.png");
    frame.save_png(&path).unwrap();
    let decoded = image::open(&path).unwrap();
    assert_eq!(decoded.color(), image::ColorType::Rgb16);
    assert_eq!(decoded.to_rgb16(), img);
    // The 16-bit values are the 8-bit ones refined: reduced, they are
    // within one step of the 8-bit display's.
    let eight = render_scene("gamma = 2.2\n").to_rgb8();
    let reduced = frame.to_rgb8();
    for (a, b) in eight.as_raw().iter().zip(reduced.as_raw()) {
        assert!(a.abs_diff(*b) <= 1);
    }
}

#[test]
fn logarithmic_levels_show_black_as_the_lowest_level() {
    let frame = render_scene("levels = 8\nmin_intensity = 0.02\ngamma = 2.2\n");
    let img = frame.to_rgb8();
    // Every stored value is one of the table's eight.
    let codes = frame.display.lut().codes(0).to_vec();
    for p in img.pixels() {
        assert!(codes.contains(&u16::from(p[0])), "{p:?}");
    }
    // Black shows as I_0, the darkest level.
    let black = frame.display.stored_values(1, 1, &[[0.0; 3]]);
    assert_eq!(
        u32::from(black[0]),
        (0.02f64.powf(1.0 / 2.2) * 255.0 + 0.5) as u32
    );
}

// ---------------------------------------------------------------------------
// The figure

#[test]
fn lut_figure_draws_the_curves() {
    let d = display(|s| {
        s.levels = Some(4);
        s.min_intensity = Some([0.125; 3]);
        s.gamma = Gamma::Power([2.2; 3]);
    });
    let img = lut_figure(&d, &FigureOptions::default()).unwrap();
    assert_eq!(img.dimensions(), (1200, 720));
    let count = |rgb: [u8; 3]| img.pixels().filter(|p| p.0 == rgb).count();
    // The three curve colours are all there (response blue, correction
    // red, staircase green), each a good number of pixels.
    assert!(count([31, 78, 156]) > 300, "response");
    assert!(count([176, 58, 46]) > 300, "correction");
    assert!(count([30, 123, 58]) > 300, "staircase");
    // Deterministic.
    assert_eq!(img, lut_figure(&d, &FigureOptions::default()).unwrap());
    // Per-channel displays draw in the channels' colours.
    let c = display(|s| {
        s.levels = Some(8);
        s.min_intensity = Some([0.01, 0.02, 0.04]);
        s.gamma = Gamma::Power([2.2, 2.5, 1.8]);
    });
    let img = lut_figure(&c, &FigureOptions::default()).unwrap();
    let count = |rgb: [u8; 3]| img.pixels().filter(|p| p.0 == rgb).count();
    for rgb in [[200, 40, 40], [30, 140, 50], [40, 80, 200]] {
        assert!(count(rgb) > 300, "{rgb:?}");
    }
}

// ---------------------------------------------------------------------------
// The command line

#[test]
fn lut_table_on_stdout() {
    let dir = TempDir::new("table");
    let out = run(
        &dir.0,
        &[
            "lut",
            "--levels",
            "4",
            "--min-intensity",
            "0.125",
            "--gamma",
            "2.2",
            "--format",
            "table",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    let rows: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 4, "{text}");
    let want = [
        ["0", "0.125000", "0.388602", "99"],
        ["1", "0.250000", "0.532521", "136"],
        ["2", "0.500000", "0.729740", "186"],
        ["3", "1.00000", "1.00000", "255"],
    ];
    for (row, want) in rows.iter().zip(want) {
        assert_eq!(row.as_slice(), want);
    }
    // At least 6 significant digits in every real number.
    for row in &rows {
        for cell in &row[1..3] {
            let digits = cell.trim_start_matches(['0', '.']).replace('.', "");
            assert!(digits.len() >= 6, "{cell}");
        }
    }
    assert_eq!(
        text,
        lut_table(&display(|s| {
            s.levels = Some(4);
            s.min_intensity = Some([0.125; 3]);
            s.gamma = Gamma::Power([2.2; 3]);
        }))
    );
}

#[test]
fn lut_png_csv_and_files() {
    let dir = TempDir::new("png");
    let out = run(
        &dir.0,
        &[
            "lut",
            "--levels",
            "4",
            "--min-intensity",
            "0.125",
            "--gamma",
            "2.2",
            "-o",
            "lut.png",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out.stderr.is_empty());
    let img = image::open(dir.join("lut.png")).unwrap();
    assert_eq!((img.width(), img.height()), (1200, 720));
    let out = run(
        &dir.0,
        &[
            "lut",
            "-o",
            "small.png",
            "--width",
            "800",
            "--height",
            "450",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(image::open(dir.join("small.png")).unwrap().width(), 800);
    let out = run(
        &dir.0,
        &[
            "lut",
            "--format",
            "csv",
            "--gamma",
            "srgb",
            "--bit-depth",
            "16",
            "-o",
            "t.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    assert_eq!(
        csv.lines().filter(|l| !l.starts_with('#')).count(),
        1 + 65536
    );
    assert!(csv.lines().last().unwrap().ends_with(",1,65535"));
    // From a scene's [display], with a flag on top.
    let scene = dir.write(
        "s.toml",
        &format!("{SCENE}[display]\nlevels = 8\nmin_intensity = 0.02\n"),
    );
    let out = run(
        &dir.0,
        &[
            "lut",
            scene.to_str().unwrap(),
            "--gamma",
            "2.2",
            "--format",
            "table",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("8 logarithmic levels"), "{text}");
    assert!(text.contains("gamma = 2.20000"), "{text}");
}

#[test]
fn lut_bad_values_are_clear_errors() {
    let dir = TempDir::new("bad-lut");
    let cases: &[(&[&str], &str)] = &[
        (&["--levels", "1"], "--levels: must be at least 2, got 1"),
        (
            &["--levels", "257"],
            "--levels: must be at most 256 (the number of 8-bit values), got 257",
        ),
        (
            &["--min-intensity", "0"],
            "--min-intensity: must be in (0, 1) (exclusive), got 0",
        ),
        (
            &["--min-intensity", "1"],
            "--min-intensity: must be in (0, 1) (exclusive), got 1",
        ),
        (
            &["--min-intensity", "-0.1"],
            "--min-intensity: must be in (0, 1) (exclusive), got -0.1",
        ),
        (&["--gamma", "0"], "--gamma: must be > 0, got 0"),
        (&["--gamma", "-2.2"], "--gamma: must be > 0, got -2.2"),
        (&["--a", "0"], "--a: must be > 0, got 0"),
        (&["--a", "1,1,-1"], "--a: blue channel: must be > 0, got -1"),
        (
            &["--bit-depth", "12"],
            "--bit-depth: must be 8 or 16, got 12",
        ),
        (
            &["--levels", "linear", "--min-intensity", "0.1"],
            "--min-intensity: gives logarithmic levels, but --levels linear asks for linear ones",
        ),
        (&["--width", "800"], "--width: only used with --format png"),
    ];
    for (args, want) in cases {
        let mut all = vec!["lut", "--format", "table"];
        all.extend_from_slice(args);
        assert_eq!(bad_input(&run(&dir.0, &all)), *want, "{args:?}");
    }
    let e = bad_input(&run(&dir.0, &["lut", "--gamma", "bright"]));
    assert!(e.contains("--gamma") && e.contains("\"srgb\""), "{e}");
    let e = bad_input(&run(&dir.0, &["lut"]));
    assert_eq!(
        e,
        "--output: the figure needs an output file (-o FILE.png), or use --format table"
    );
    let e = bad_input(&run(&dir.0, &["lut", "-o", "x.png", "--width", "10"]));
    assert_eq!(
        e,
        "--width: the figure's width must be in 640..=8192, got 10"
    );
    assert!(!dir.join("x.png").exists());
}

#[test]
fn render_display_flags() {
    let dir = TempDir::new("render");
    let scene = dir.write("s.toml", SCENE);
    let s = scene.to_str().unwrap();
    let ok = |args: &[&str], out: &str| {
        let mut all = vec!["render", s, "-o", out];
        all.extend_from_slice(args);
        let o = run(&dir.0, &all);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        image::open(dir.join(out)).unwrap()
    };
    let plain = ok(&[], "plain.png").to_rgb8();
    let explicit = ok(
        &[
            "--levels",
            "linear",
            "--gamma",
            "1",
            "--a",
            "1",
            "--exposure",
            "clip",
            "--dither",
            "none",
            "--bit-depth",
            "8",
        ],
        "explicit.png",
    )
    .to_rgb8();
    assert_eq!(plain, explicit);
    // The flags give what the [display] table gives.
    let flagged = ok(
        &[
            "--levels",
            "8",
            "--min-intensity",
            "0.02",
            "--gamma",
            "2.2",
            "--dither",
            "ordered",
            "--bayer",
            "2",
        ],
        "flags.png",
    )
    .to_rgb8();
    let from_table = render_scene(
        "levels = 8\nmin_intensity = 0.02\ngamma = 2.2\ndither = \"ordered\"\nbayer = 2\n",
    )
    .to_rgb8();
    assert_eq!(flagged, from_table);
    assert_ne!(flagged, plain);
    let sixteen = ok(&["--bit-depth", "16"], "16.png");
    assert_eq!(sixteen.color(), image::ColorType::Rgb16);
    // A scene's dither can be switched off, its exposure back to clipping.
    let scene2 = dir.write(
        "d.toml",
        &format!("{SCENE}[display]\ndither = \"floyd-steinberg\"\nexposure = 0.5\n"),
    );
    let o = run(
        &dir.0,
        &[
            "render",
            scene2.to_str().unwrap(),
            "-o",
            "off.png",
            "--dither",
            "none",
            "--exposure",
            "clip",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(image::open(dir.join("off.png")).unwrap().to_rgb8(), plain);
}

#[test]
fn render_bad_display_values() {
    let dir = TempDir::new("render-bad");
    let scene = dir.write("s.toml", SCENE);
    let s = scene.to_str().unwrap();
    for (args, want) in [
        (vec!["--levels", "1"], "--levels: must be at least 2, got 1"),
        (vec!["--gamma", "0"], "--gamma: must be > 0, got 0"),
        (vec!["--exposure", "-1"], "--exposure: must be > 0, got -1"),
        (
            vec!["--bayer", "4"],
            "--bayer: only used with --dither ordered",
        ),
        (
            vec!["--dither", "ordered", "--bayer", "3"],
            "--bayer: must be 2, 4 or 8 (an N×N Bayer matrix), got 3",
        ),
        (
            vec!["--bit-depth", "32"],
            "--bit-depth: must be 8 or 16, got 32",
        ),
    ] {
        let mut all = vec!["render", s, "-o", "out.png"];
        all.extend(args.iter().copied());
        assert_eq!(bad_input(&run(&dir.0, &all)), want, "{args:?}");
        assert!(!dir.join("out.png").exists());
    }
    // Scene values: located.
    let bad = dir.write("b.toml", &format!("{SCENE}[display]\ngamma = 0\n"));
    let e = bad_input(&run(
        &dir.0,
        &["render", bad.to_str().unwrap(), "-o", "out.png"],
    ));
    assert_eq!(
        e,
        format!("{}:25:9: display.gamma: must be > 0, got 0", bad.display())
    );
    let bad = dir.write("c.toml", &format!("{SCENE}[display]\nbit_depth = 4\n"));
    let e = bad_input(&run(
        &dir.0,
        &["render", bad.to_str().unwrap(), "-o", "out.png"],
    ));
    assert_eq!(
        e,
        format!(
            "{}:25:13: display.bit_depth: must be 8 or 16, got 4",
            bad.display()
        )
    );
}

#[test]
fn validate_catches_settings_built_in_code() {
    let mut scene = Scene::from_toml_str(SCENE, Path::new(""), None).unwrap();
    scene.display = settings(|s| s.levels = Some(0));
    let e = scanline::render(&scene).unwrap_err();
    assert_eq!(e.to_string(), "display.levels: must be at least 2, got 0");
    scene.display = settings(|s| s.min_intensity = Some([0.5, 0.0, 0.5]));
    assert_eq!(
        scanline::render(&scene).unwrap_err().to_string(),
        "display.min_intensity: green channel: must be in (0, 1) (exclusive), got 0"
    );
}
