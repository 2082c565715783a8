//! FLIP (LDR) against NVIDIA's reference implementation, `flip-evaluator`
//! 1.7 from PyPI (`flip_evaluator.evaluate(reference, test, "LDR")`, its
//! default 67.02 pixels per degree), on every pair of the diff tests'
//! images (`tests/common/pairs.rs`, the pixelmatch pairs) and on pairs made
//! here for FLIP: identical images, a one-level change, a shift by one
//! pixel, a colour change, noise, and fully transparent images.
//!
//! FLIP has no alpha: `scanline diff` takes each image as its colour over
//! black (c·α), so a fully transparent image is black, and two fully
//! transparent images are identical whatever colour their pixels hold.
//! The reference is given exactly those values (sRGB in [0, 1], as
//! `float32`), so both see the same input.
//!
//! The reference maps are stored as 16-bit grey PNGs under
//! `tests/data/flip/` (round(65535·v) per pixel), and the reference's own
//! mean, with the 95th percentile and maximum of its map
//! (`numpy.percentile(map, 95)`, `map.max()`), in [`REFERENCE`]. They were
//! made with:
//!
//! ```text
//! SCANLINE_FLIP_DIR=/tmp/flip cargo test --test flip -- --ignored write_flip_inputs
//! py=$(../shared/oracles/setup.sh | sed -n 's/^python: //p')   # numpy, pillow, flip-evaluator 1.7
//! $py tests/data/flip/reference.py /tmp/flip tests/data/flip   # prints the REFERENCE lines
//! ```
//!
//! The tests need neither Python nor the reference: they compare
//! `scanline::diff::flip` with the stored maps, within 1e-3 per pixel and
//! 1e-4 on the mean (the bounds asked for). Measured: at most 8.7e-5 per
//! pixel (grey8, a near-zero error where the last bits of `powf` differ),
//! most pairs under 1e-5 (the stored maps are quantised to 7.6e-6), and
//! at most 2e-7 on the mean.

use std::path::{Path, PathBuf};

use scanline::diff::{self, Ignore, Image, DEFAULT_PPD};

#[path = "common/pairs.rs"]
mod pairs;

use pairs::{encode, pairs, Rng};

/// `(name, reference mean, 95th percentile, max)` for each pair, in order,
/// as printed by `tests/data/flip/reference.py` (see the module docs).
#[rustfmt::skip]
const REFERENCE: &[(&str, f64, f64, f64)] = &[
    ("noise", 0.06255451589822769, 0.1406340956687927, 0.29599088430404663),
    ("aa-disc", 0.04703332856297493, 0.17811472564935685, 0.33570149540901184),
    ("aa-lines", 0.09778513759374619, 0.4490217506885531, 0.7993760704994202),
    ("alpha-ramps", 0.18101483583450317, 0.33947039842605586, 0.7532097697257996),
    ("alpha-disc", 0.22976060211658478, 0.5388592660427093, 0.6161535382270813),
    ("grey8", 0.23028825223445892, 0.6061812043190002, 0.8909943699836731),
    ("grey-alpha", 0.04009198024868965, 0.24166793376207346, 0.3831012547016144),
    ("grey16", 0.17328642308712006, 0.28538926392793657, 0.39103052020072937),
    ("rgba16", 0.11927440017461777, 0.38172508776187897, 0.48418572545051575),
    ("blocks", 0.04233741760253906, 0.19241340383887293, 0.8855839967727661),
    ("flip-identical", 0.0, 0.0, 0.0),
    ("flip-one-level", 0.0001999355445150286, 0.0009200935484841422, 0.011475132778286934),
    ("flip-shift", 0.2132858783006668, 0.6378289043903349, 0.8508297204971313),
    ("flip-colour", 0.11842216551303864, 0.7780639499425872, 0.9555039405822754),
    ("flip-noise", 0.0840984433889389, 0.1481119982898235, 0.21689358353614807),
    ("flip-transparent", 0.9227396249771118, 0.9847743004560471, 0.9899064898490906),
    ("flip-transparent-both", 0.0, 0.0, 0.0),
];

/// A pair of images to compare (A the reference, B the test image).
struct FlipPair {
    name: String,
    a: Image,
    b: Image,
}

/// 32×32 RGB: smooth ramps, a disc and stripes (edges and flat areas).
fn pattern(shift: u32) -> Vec<[u8; 4]> {
    let mut out = Vec::new();
    for y in 0..32u32 {
        for x in 0..32u32 {
            // The pattern moved right by `shift`, its left column repeated.
            let sx = x.saturating_sub(shift);
            let (dx, dy) = (sx as i32 - 20, y as i32 - 12);
            let v = if dx * dx + dy * dy < 49 {
                [230, 60, 40]
            } else if (sx / 3) % 4 == 0 && y > 20 {
                [20, 20, 30]
            } else {
                [
                    (sx * 7) as u8,
                    (y * 6 + 40) as u8,
                    ((sx + y) * 3 + 20) as u8,
                ]
            };
            out.push([v[0], v[1], v[2], 255]);
        }
    }
    out
}

fn image(px: &[[u8; 4]]) -> Image {
    let flat: Vec<u8> = px.iter().flatten().copied().collect();
    Image::from_rgba8(32, 32, &flat).unwrap()
}

/// Every pair, in a fixed order: the diff tests' pairs, then FLIP's own.
fn flip_pairs() -> Vec<FlipPair> {
    let mut out: Vec<FlipPair> = pairs()
        .iter()
        .map(|p| FlipPair {
            name: p.name.to_string(),
            a: Image::decode_png(&encode(p, &p.a), Path::new("a.png")).unwrap(),
            b: Image::decode_png(&encode(p, &p.b), Path::new("b.png")).unwrap(),
        })
        .collect();
    let base = pattern(0);
    let mut own = |name: &str, b: Vec<[u8; 4]>| {
        out.push(FlipPair {
            name: name.into(),
            a: image(&base),
            b: image(&b),
        });
    };
    own("flip-identical", base.clone());
    let mut one = base.clone();
    one[16 * 32 + 5][1] += 1;
    own("flip-one-level", one);
    own("flip-shift", pattern(1));
    let mut colour = base.clone();
    for y in 4..12 {
        for x in 2..10 {
            colour[y * 32 + x] = [40, 160, 220, 255];
        }
    }
    own("flip-colour", colour);
    let mut rng = Rng(23);
    let noise = base
        .iter()
        .map(|p| {
            let mut q = *p;
            for v in q.iter_mut().take(3) {
                *v = (i32::from(*v) + rng.below(33) as i32 - 16).clamp(0, 255) as u8;
            }
            q
        })
        .collect();
    own("flip-noise", noise);
    let transparent: Vec<[u8; 4]> = base.iter().map(|p| [p[2], p[0], p[1], 0]).collect();
    own("flip-transparent", transparent.clone());
    out.push(FlipPair {
        name: "flip-transparent-both".into(),
        a: image(
            &base
                .iter()
                .map(|p| [p[0], p[1], p[2], 0])
                .collect::<Vec<_>>(),
        ),
        b: image(&transparent),
    });
    out
}

/// The sRGB values FLIP sees: colour over black, in [0, 1].
fn over_black(img: &Image) -> Vec<f32> {
    let px: Vec<[f64; 4]> = match img.rgba16() {
        Some(p) => p
            .iter()
            .map(|q| q.map(|v| f64::from(v) / 65535.0))
            .collect(),
        None => img
            .rgba8()
            .iter()
            .map(|q| q.map(|v| f64::from(v) / 255.0))
            .collect(),
    };
    px.iter()
        .flat_map(|p| [p[0] * p[3], p[1] * p[3], p[2] * p[3]].map(|v| v as f32))
        .collect()
}

/// Writes each pair as `<name>.a.f32` and `<name>.b.f32` (row-major RGB,
/// little-endian `f32`, colour over black) and `pairs.txt` (`name width
/// height` lines) into `$SCANLINE_FLIP_DIR`, for the reference script.
#[test]
#[ignore = "writes the FLIP reference inputs; run by hand (see the module docs)"]
fn write_flip_inputs() {
    let dir = PathBuf::from(std::env::var_os("SCANLINE_FLIP_DIR").expect("set SCANLINE_FLIP_DIR"));
    std::fs::create_dir_all(&dir).unwrap();
    let mut list = String::new();
    for p in flip_pairs() {
        for (suffix, img) in [("a", &p.a), ("b", &p.b)] {
            let bytes: Vec<u8> = over_black(img)
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect();
            std::fs::write(dir.join(format!("{}.{suffix}.f32", p.name)), bytes).unwrap();
        }
        list.push_str(&format!("{} {} {}\n", p.name, p.a.width(), p.a.height()));
    }
    std::fs::write(dir.join("pairs.txt"), list).unwrap();
}

/// The stored reference map of a pair, values in [0, 1].
fn reference_map(name: &str) -> (u32, u32, Vec<f64>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/flip/{name}.png"));
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_luma16();
    let values = img
        .as_raw()
        .iter()
        .map(|&v| f64::from(v) / 65535.0)
        .collect();
    (img.width(), img.height(), values)
}

#[test]
fn maps_equal_the_reference_implementation() {
    let pairs = flip_pairs();
    assert_eq!(pairs.len(), REFERENCE.len(), "one reference per pair");
    let mut report = Vec::new();
    let mut worst = (0.0f64, 0.0f64);
    for (p, &(name, mean, p95, max)) in pairs.iter().zip(REFERENCE) {
        assert_eq!(p.name, name);
        let ours = diff::flip(&p.a, &p.b, DEFAULT_PPD, &Ignore::NONE).unwrap();
        let (w, h, reference) = reference_map(name);
        assert_eq!((w, h), p.a.dimensions(), "{name}");
        let per_pixel = ours
            .values
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f64, f64::max);
        let mean_diff = (ours.stats.mean - mean).abs();
        report.push(format!(
            "{name}: max per-pixel difference {per_pixel:.2e}, mean difference {mean_diff:.2e}"
        ));
        worst = (worst.0.max(per_pixel), worst.1.max(mean_diff));
        assert!(
            per_pixel <= 1e-3,
            "{name}: per-pixel difference {per_pixel}"
        );
        assert!(
            mean_diff <= 1e-4,
            "{name}: mean {} vs {mean}",
            ours.stats.mean
        );
        assert!(
            (ours.stats.p95 - p95).abs() <= 1e-3,
            "{name}: p95 {} vs {p95}",
            ours.stats.p95
        );
        assert!(
            (ours.stats.max - max).abs() <= 1e-3,
            "{name}: max {} vs {max}",
            ours.stats.max
        );
    }
    eprintln!("{}\nworst: {worst:?}", report.join("\n"));
}

#[test]
fn special_cases_are_exact() {
    let pairs = flip_pairs();
    let get = |name: &str| pairs.iter().find(|p| p.name == name).unwrap();
    let flip = |p: &FlipPair| diff::flip(&p.a, &p.b, DEFAULT_PPD, &Ignore::NONE).unwrap();
    // Identical: exactly zero everywhere.
    let f = flip(get("flip-identical"));
    assert!(f.values.iter().all(|&v| v == 0.0));
    assert_eq!((f.stats.mean, f.stats.p95, f.stats.max), (0.0, 0.0, 0.0));
    // Colour under alpha 0 never counts: two transparent images are equal.
    let f = flip(get("flip-transparent-both"));
    assert_eq!(f.stats.max, 0.0);
    // A transparent image is black: the same as comparing with black.
    let t = get("flip-transparent");
    let black = Image::from_rgb8(32, 32, &[0; 32 * 32 * 3]).unwrap();
    let vs_black = diff::flip(&t.a, &black, DEFAULT_PPD, &Ignore::NONE).unwrap();
    assert_eq!(flip(t).values, vs_black.values);
    // One level is far below a colour change; errors stay in [0, 1].
    let one = flip(get("flip-one-level")).stats;
    let colour = flip(get("flip-colour")).stats;
    assert!(one.max > 0.0 && one.max < 0.05, "{one:?}");
    assert!(colour.max > 0.5 && colour.max <= 1.0, "{colour:?}");
    // Ignored pixels are left out of the statistics.
    let c = get("flip-colour");
    let ignore = Ignore {
        regions: vec!["0,0,12,14".parse().unwrap()],
        mask: None,
    };
    let ignored = diff::flip(&c.a, &c.b, DEFAULT_PPD, &ignore).unwrap();
    assert_eq!(ignored.stats.max, 0.0, "the change is wholly ignored");
}
