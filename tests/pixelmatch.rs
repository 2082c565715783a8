//! The pixelmatch-compatible count against pixelmatch 7.1 itself.
//!
//! The image pairs are generated here, deterministically (a fixed-seed
//! SplitMix64 and integer 4×4 supersampling, no floating-point
//! transcendental), encoded to PNG and decoded again the way
//! `scanline diff` reads files. The expected counts were recorded by
//! running the npm package `pixelmatch@7.1.0` (its own command line, which
//! reads PNGs with pngjs 7.0.0) on exactly these files:
//!
//! ```text
//! SCANLINE_PAIRS_DIR=/tmp/pairs cargo test --test pixelmatch -- --ignored write_pairs
//! cd /tmp/pm && npm install pixelmatch@7.1.0
//! for a in /tmp/pairs/*-a.png; do n=${a%-a.png}
//!   for t in 0 0.05 0.1 0.3; do node_modules/.bin/pixelmatch $a $n-b.png '' $t false; done
//!   node_modules/.bin/pixelmatch $a $n-b.png '' 0.1 true
//! done   # the "different pixels: N" lines, in this order
//! ```
//!
//! The pairs cover noise, anti-aliased edges (discs and thin lines moved by
//! sub-pixel amounts), semi-transparent pixels (pixelmatch blends them
//! with its position-dependent background), grey and grey+alpha PNGs, and
//! 16-bit PNGs (scaled to 8 bits as pngjs scales them).

use std::path::Path;

use scanline::diff::{self, Ignore, Image, Tolerance};

#[path = "common/pairs.rs"]
mod pairs;

use pairs::{encode, pairs};

/// The tolerances the counts were recorded with, in the recorded order.
fn tolerances() -> [Tolerance; 5] {
    [
        Tolerance::DEFAULT.with_threshold(0.0),
        Tolerance::DEFAULT.with_threshold(0.05),
        Tolerance::DEFAULT.with_threshold(0.1),
        Tolerance::DEFAULT.with_threshold(0.3),
        Tolerance::DEFAULT.with_threshold(0.1).with_include_aa(true),
    ]
}

/// `pixelmatch` 7.1.0's "different pixels" for each pair, with threshold
/// 0, 0.05, 0.1, 0.3 (includeAA false), then 0.1 with includeAA true
/// (recorded with the commands in the module docs).
const EXPECTED: &[(&str, [u64; 5])] = &[
    ("noise", [332, 258, 66, 0, 66]),
    ("aa-disc", [1359, 11, 6, 0, 92]),
    ("aa-lines", [194, 194, 180, 97, 566]),
    ("alpha-ramps", [1478, 892, 460, 79, 460]),
    ("alpha-disc", [888, 452, 0, 0, 36]),
    ("grey8", [67, 60, 57, 40, 75]),
    ("grey-alpha", [77, 45, 24, 0, 24]),
    ("grey16", [492, 288, 273, 0, 273]),
    ("rgba16", [44, 20, 13, 0, 50]),
    ("blocks", [739, 734, 712, 441, 897]),
];

#[test]
fn counts_equal_pixelmatch() {
    let pairs = pairs();
    assert_eq!(pairs.len(), EXPECTED.len());
    let mut mismatches = Vec::new();
    for (pair, (name, expected)) in pairs.iter().zip(EXPECTED) {
        assert_eq!(pair.name, *name);
        let a = Image::decode_png(&encode(pair, &pair.a), Path::new("a.png")).unwrap();
        let b = Image::decode_png(&encode(pair, &pair.b), Path::new("b.png")).unwrap();
        let got: Vec<u64> = tolerances()
            .iter()
            .map(|t| diff::metrics(&a, &b, t, &Ignore::NONE).unwrap().diff_pixels)
            .collect();
        if got != expected {
            mismatches.push(format!("{name}: got {got:?}, pixelmatch {expected:?}"));
        }
    }
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n"));
}

/// FNV-1a (64-bit) of the R, G, B bytes of pixelmatch 7.1.0's own diff
/// image of each pair at its defaults, recorded with
///
/// ```text
/// node_modules/.bin/pixelmatch $n-a.png $n-b.png $n-pm.png 0.1 false
/// ```
///
/// and hashed after decoding with pngjs (alpha is 255 everywhere).
const PIXELMATCH_DIFF_IMAGES: &[(&str, u64)] = &[
    ("noise", 0xa0a67dc12d59ee19),
    ("aa-disc", 0x36bdd69110909a07),
    ("aa-lines", 0xdc80a81171cc49bd),
    ("alpha-ramps", 0x2e303b5d2ee1a91b),
    ("alpha-disc", 0xe78e3a76db00103b),
    ("grey8", 0xcb64b1f75f825ee8),
    ("grey-alpha", 0xf9d0dd05b2211e53),
    ("grey16", 0xca4f6484a976ea18),
    ("rgba16", 0xd92deaa658efb1db),
    ("blocks", 0x7cac530c87732677),
];

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

#[test]
fn diff_images_equal_pixelmatch() {
    for (pair, (name, expected)) in pairs().iter().zip(PIXELMATCH_DIFF_IMAGES) {
        assert_eq!(pair.name, *name);
        let a = Image::decode_png(&encode(pair, &pair.a), Path::new("a.png")).unwrap();
        let b = Image::decode_png(&encode(pair, &pair.b), Path::new("b.png")).unwrap();
        let d = diff::diff_image(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert_eq!(
            fnv1a(d.as_raw()),
            *expected,
            "{name}: diff image differs from pixelmatch's"
        );
    }
}

#[test]
fn pairs_exercise_what_they_claim() {
    for pair in pairs() {
        let a = Image::decode_png(&encode(&pair, &pair.a), Path::new("a.png")).unwrap();
        let b = Image::decode_png(&encode(&pair, &pair.b), Path::new("b.png")).unwrap();
        let m = diff::metrics(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert!(m.changed_pixels > 0, "{}: the pair differs", pair.name);
        if pair.name.starts_with("aa-") || pair.name == "blocks" || pair.name == "alpha-disc" {
            assert!(
                m.aa_pixels > 0,
                "{}: anti-aliased pixels detected",
                pair.name
            );
        }
        if pair.name.starts_with("alpha") || pair.name == "grey-alpha" || pair.name == "rgba16" {
            assert!(!a.is_opaque(), "{}: semi-transparent", pair.name);
        }
    }
}

/// Writes the pairs as `<name>-a.png` and `<name>-b.png` into
/// `$SCANLINE_PAIRS_DIR`, for recording the counts with pixelmatch.
#[test]
#[ignore = "writes the pixelmatch test pairs; run by hand (see the module docs)"]
fn write_pairs() {
    let dir = std::env::var_os("SCANLINE_PAIRS_DIR").expect("set SCANLINE_PAIRS_DIR");
    let dir = Path::new(&dir);
    std::fs::create_dir_all(dir).unwrap();
    for pair in pairs() {
        std::fs::write(
            dir.join(format!("{}-a.png", pair.name)),
            encode(&pair, &pair.a),
        )
        .unwrap();
        std::fs::write(
            dir.join(format!("{}-b.png", pair.name)),
            encode(&pair, &pair.b),
        )
        .unwrap();
    }
}
