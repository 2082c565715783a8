//! Image-diff benchmarks: `scanline::diff` on a decoded 1920×1080 pair.
//!
//! The pair: A is an opaque 8-bit RGB image (smooth gradients with a
//! checkerboard of 64-pixel tiles, so most pixels have equal neighbours as
//! in renders); B is A with exactly 1% of the pixels (20,736, picked by a
//! fixed-seed SplitMix64 without repeats) replaced by a colour far from
//! the original, so every one of them is over pixelmatch's threshold and
//! goes through the anti-aliasing detector. Both are built in memory and
//! also encoded to PNG (default compression of the `image` crate) for the
//! decode benchmark. Nothing is read from disk.
//!
//! The benchmarks:
//!
//! - `diff/metrics/1920x1080-1pct`: `diff::metrics` with the default
//!   tolerance — the pixelmatch-compatible count, changed pixels, max |Δ|
//!   per channel, MAE, RMSE and PSNR, all in one pass. The target is under
//!   15 ms on the project's 2-core machine.
//! - `diff/metrics/1920x1080-identical`: the same on A against itself (the
//!   memcmp fast path).
//! - `diff/ssim/1920x1080-1pct`: `diff::ssim` alone (11×11 Gaussian, luma).
//! - `diff/decode/1920x1080-pair`: `Image::decode_png` of both PNGs.
//! - `diff/diff_image/1920x1080-1pct`: the tiny-skia diff image.
//!
//! Sampling: flat mode, 1 s warm-up, 3 s measurement, 20 samples; `cargo
//! bench --bench diff -- --test` runs each once.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, SamplingMode};
use scanline::diff::{self, Ignore, Image, Tolerance};

const WIDTH: u32 = 1920;
const HEIGHT: u32 = 1080;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// A and B as RGB samples.
fn pair() -> (Vec<u8>, Vec<u8>) {
    let (w, h) = (WIDTH as usize, HEIGHT as usize);
    let mut a = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            let tile = ((x / 64) + (y / 64)) % 2 == 0;
            let i = (y * w + x) * 3;
            a[i] = (x * 255 / w) as u8;
            a[i + 1] = (y * 255 / h) as u8;
            a[i + 2] = if tile { 200 } else { 40 };
        }
    }
    let mut b = a.clone();
    let n = w * h / 100;
    let mut picked = vec![false; w * h];
    let mut rng = Rng(42);
    let mut done = 0;
    while done < n {
        let p = (rng.next() % (w * h) as u64) as usize;
        if picked[p] {
            continue;
        }
        picked[p] = true;
        done += 1;
        for c in 0..3 {
            b[p * 3 + c] = 255 - a[p * 3 + c];
        }
    }
    (a, b)
}

fn configure(group: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
}

fn bench_diff(c: &mut Criterion) {
    let (ra, rb) = pair();
    let a = Image::from_rgb8(WIDTH, HEIGHT, &ra).expect("valid size");
    let b = Image::from_rgb8(WIDTH, HEIGHT, &rb).expect("valid size");
    let (pa, pb) = (
        a.encode_png().expect("encodes"),
        b.encode_png().expect("encodes"),
    );
    let t = Tolerance::DEFAULT;
    let m = diff::metrics(&a, &b, &t, &Ignore::NONE).expect("same size");
    assert_eq!(m.changed_pixels, u64::from(WIDTH * HEIGHT / 100));
    eprintln!(
        "pair: {} changed, {} pixelmatch-different, {} anti-aliased",
        m.changed_pixels, m.diff_pixels, m.aa_pixels
    );

    let mut group = c.benchmark_group("diff");
    configure(&mut group);
    group.bench_function("metrics/1920x1080-1pct", |bench| {
        bench.iter(|| {
            black_box(diff::metrics(
                black_box(&a),
                black_box(&b),
                &t,
                &Ignore::NONE,
            ))
        });
    });
    group.bench_function("metrics/1920x1080-identical", |bench| {
        bench.iter(|| {
            black_box(diff::metrics(
                black_box(&a),
                black_box(&a),
                &t,
                &Ignore::NONE,
            ))
        });
    });
    group.bench_function("ssim/1920x1080-1pct", |bench| {
        bench.iter(|| black_box(diff::ssim(black_box(&a), black_box(&b), &Ignore::NONE)));
    });
    group.bench_function("decode/1920x1080-pair", |bench| {
        bench.iter(|| {
            let x = Image::decode_png(black_box(&pa), Path::new("a.png"));
            let y = Image::decode_png(black_box(&pb), Path::new("b.png"));
            black_box((x, y))
        });
    });
    group.bench_function("diff_image/1920x1080-1pct", |bench| {
        bench.iter(|| {
            black_box(diff::diff_image(
                black_box(&a),
                black_box(&b),
                &t,
                &Ignore::NONE,
            ))
        });
    });
    group.finish();
}

criterion_group!(benches, bench_diff);
criterion_main!(benches);
