//! The generated image pairs of the diff tests (`tests/pixelmatch.rs`
//! checks pixelmatch's counts on them, `tests/flip.rs` FLIP's map):
//! deterministic (a fixed-seed SplitMix64 and integer 4×4 supersampling,
//! no floating-point transcendental), encoded to PNG as the files
//! `scanline diff` reads. Included with `#[path]` by the tests that use it.
#![allow(dead_code)]

use image::ImageEncoder;

/// SplitMix64: a tiny deterministic generator.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    pub fn byte(&mut self) -> u8 {
        (self.next() >> 56) as u8
    }
}

/// How a pair is stored.
#[derive(Clone, Copy)]
pub enum Format {
    Rgb8,
    Rgba8,
    L8,
    La8,
    L16,
    Rgba16,
}

/// A generated pair: RGBA samples at 8 or 16 bits, and its PNG format.
pub struct Pair {
    pub name: &'static str,
    pub width: u32,
    pub height: u32,
    pub format: Format,
    /// RGBA samples (0..=255 for 8-bit formats, 0..=65535 for 16-bit).
    pub a: Vec<[u16; 4]>,
    pub b: Vec<[u16; 4]>,
}

/// Coverage (0..=16) of a pixel by a shape, 4×4 samples per pixel.
pub fn coverage(x: u32, y: u32, inside: impl Fn(f64, f64) -> bool) -> u32 {
    let mut c = 0;
    for j in 0..4 {
        for i in 0..4 {
            let sx = f64::from(x) + (f64::from(i) + 0.5) / 4.0;
            let sy = f64::from(y) + (f64::from(j) + 0.5) / 4.0;
            c += u32::from(inside(sx, sy));
        }
    }
    c
}

/// bg·(16−c)/16 + fg·c/16, rounded, per channel.
pub fn mix(bg: [u16; 4], fg: [u16; 4], c: u32) -> [u16; 4] {
    let mut out = [0u16; 4];
    for k in 0..4 {
        out[k] = ((u32::from(bg[k]) * (16 - c) + u32::from(fg[k]) * c + 8) / 16) as u16;
    }
    out
}

pub fn disc(cx: f64, cy: f64, r: f64) -> impl Fn(f64, f64) -> bool {
    move |x, y| (x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r
}

/// A strip of half-width `w` around the line a·x + b·y = c.
pub fn strip(a: f64, b: f64, c: f64, w: f64) -> impl Fn(f64, f64) -> bool {
    move |x, y| (a * x + b * y - c).abs() < w
}

pub fn pixels(w: u32, h: u32, mut f: impl FnMut(u32, u32) -> [u16; 4]) -> Vec<[u16; 4]> {
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            out.push(f(x, y));
        }
    }
    out
}

/// Every pair, in a fixed order.
pub fn pairs() -> Vec<Pair> {
    let mut out = Vec::new();

    // Random colours; a tenth of the pixels perturbed by up to ±40.
    let mut rng = Rng(1);
    let (w, h) = (64, 48);
    let a = pixels(w, h, |_, _| {
        [rng.byte().into(), rng.byte().into(), rng.byte().into(), 255]
    });
    let b = a
        .iter()
        .map(|p| {
            if rng.below(10) == 0 {
                let mut q = *p;
                for v in q.iter_mut().take(3) {
                    let d = rng.below(81) as i32 - 40;
                    *v = (i32::from(*v) + d).clamp(0, 255) as u16;
                }
                q
            } else {
                *p
            }
        })
        .collect();
    out.push(Pair {
        name: "noise",
        width: w,
        height: h,
        format: Format::Rgb8,
        a,
        b,
    });

    // An anti-aliased disc on a gradient, moved by half a pixel and
    // recoloured a little.
    let (w, h) = (97, 64);
    let bg = |x: u32, y: u32| [(x * 2) as u16, (y * 3) as u16, 90, 255];
    let a = pixels(w, h, |x, y| {
        mix(
            bg(x, y),
            [230, 40, 30, 255],
            coverage(x, y, disc(40.0, 30.0, 21.3)),
        )
    });
    let b = pixels(w, h, |x, y| {
        mix(
            bg(x, y),
            [236, 40, 30, 255],
            coverage(x, y, disc(40.5, 30.25, 21.3)),
        )
    });
    out.push(Pair {
        name: "aa-disc",
        width: w,
        height: h,
        format: Format::Rgb8,
        a,
        b,
    });

    // Thin anti-aliased lines (black on white), shifted by sub-pixel
    // amounts; one line appears only in B.
    let (w, h) = (80, 60);
    let lines = |shift: f64, extra: bool| {
        move |x: u32, y: u32| {
            let mut c = 0;
            c = c.max(coverage(x, y, strip(0.6, 0.8, 30.0 + shift, 0.7)));
            c = c.max(coverage(x, y, strip(1.0, 0.0, 20.0 + shift, 0.5)));
            c = c.max(coverage(x, y, strip(0.28, -0.96, -20.0 - shift, 0.9)));
            if extra {
                c = c.max(coverage(x, y, strip(0.0, 1.0, 47.3, 0.6)));
            }
            mix([255, 255, 255, 255], [0, 0, 0, 255], c)
        }
    };
    let a = pixels(w, h, lines(0.0, false));
    let b = pixels(w, h, lines(0.35, true));
    out.push(Pair {
        name: "aa-lines",
        width: w,
        height: h,
        format: Format::Rgba8,
        a,
        b,
    });

    // Semi-transparent pixels: smooth colour and alpha ramps with random
    // changes to colour, alpha, and colour under alpha 0.
    let mut rng = Rng(7);
    let (w, h) = (61, 53);
    let a = pixels(w, h, |x, y| {
        let alpha = if x < 6 { 0 } else { ((x * 4 + y) % 256) as u16 };
        [(x * 4) as u16, (y * 4) as u16, ((x + y) * 2) as u16, alpha]
    });
    let b = a
        .iter()
        .map(|p| match rng.below(8) {
            0 => [p[0], p[1], p[2], (p[3] + 60).min(255)],
            1 => [255 - p[0], p[1], p[2], p[3]],
            2 => [p[0], (p[1] + 9).min(255), p[2], p[3]],
            3 => [
                rng.byte().into(),
                rng.byte().into(),
                rng.byte().into(),
                p[3],
            ],
            _ => *p,
        })
        .collect();
    out.push(Pair {
        name: "alpha-ramps",
        width: w,
        height: h,
        format: Format::Rgba8,
        a,
        b,
    });

    // An anti-aliased disc whose coverage is its alpha (transparent
    // background), shifted: semi-transparent anti-aliased edges.
    let (w, h) = (72, 41);
    let shape = |cx: f64, colour: [u16; 4]| {
        move |x: u32, y: u32| {
            let c = coverage(x, y, disc(cx, 20.0, 15.7));
            let c2 = coverage(x, y, disc(cx + 22.0, 20.0, 8.2));
            mix([colour[0], colour[1], colour[2], 0], colour, c.max(c2))
        }
    };
    let a = pixels(w, h, shape(24.0, [20, 120, 220, 255]));
    let b = pixels(w, h, shape(24.6, [20, 120, 220, 200]));
    out.push(Pair {
        name: "alpha-disc",
        width: w,
        height: h,
        format: Format::Rgba8,
        a,
        b,
    });

    // Grey and grey+alpha PNGs.
    let mut rng = Rng(11);
    let (w, h) = (50, 21);
    let a = pixels(w, h, |x, y| {
        let v = mix(
            [30; 4],
            [220; 4],
            coverage(x, y, strip(0.8, 0.6, 25.0, 4.0)),
        )[0];
        [v, v, v, 255]
    });
    let b = a
        .iter()
        .map(|p| {
            let v = if rng.below(12) == 0 {
                rng.byte().into()
            } else {
                p[0]
            };
            [v, v, v, 255]
        })
        .collect();
    out.push(Pair {
        name: "grey8",
        width: w,
        height: h,
        format: Format::L8,
        a,
        b,
    });
    let a = pixels(w, h, |x, y| {
        let c = coverage(x, y, disc(20.0, 10.0, 9.0));
        let v = (x * 5) as u16;
        [v, v, v, (c * 16).min(255) as u16]
    });
    let b = pixels(w, h, |x, y| {
        let c = coverage(x, y, disc(20.3, 10.6, 9.0));
        let v = (x * 5) as u16;
        [v, v, v, (c * 16).min(255) as u16]
    });
    out.push(Pair {
        name: "grey-alpha",
        width: w,
        height: h,
        format: Format::La8,
        a,
        b,
    });

    // 16-bit grey: values around pngjs's rounding boundaries (v·255/65535
    // near k + ½) and small changes that cross them or not.
    let mut rng = Rng(13);
    let (w, h) = (40, 30);
    let a = pixels(w, h, |x, y| {
        let k = (x * 7 + y * 3) % 255;
        let v = (k * 257 + 128 + (x % 3)) as u16;
        [v, v, v, 65535]
    });
    let b = a
        .iter()
        .map(|p| {
            let v = match rng.below(4) {
                0 => p[0].saturating_sub(2),
                1 => p[0].saturating_add(9000),
                _ => p[0],
            };
            [v, v, v, 65535]
        })
        .collect();
    out.push(Pair {
        name: "grey16",
        width: w,
        height: h,
        format: Format::L16,
        a,
        b,
    });

    // 16-bit RGBA with alpha and an anti-aliased edge.
    let (w, h) = (33, 32);
    let edge = |shift: f64| {
        move |x: u32, y: u32| {
            let c = coverage(x, y, strip(0.6, -0.8, -4.0 + shift, 6.0));
            let p = mix([9000, 50000, 20000, 65535], [60000, 3000, 40000, 30000], c);
            [p[0], p[1], p[2], if x % 5 == 0 { 40000 } else { p[3] }]
        }
    };
    let a = pixels(w, h, edge(0.0));
    let b = pixels(w, h, edge(0.4));
    out.push(Pair {
        name: "rgba16",
        width: w,
        height: h,
        format: Format::Rgba16,
        a,
        b,
    });

    // A larger image: blocks with anti-aliased discs, 1% random pixels
    // changed, one disc moved.
    let mut rng = Rng(17);
    let (w, h) = (320, 240);
    let scene = |dx: f64| {
        move |x: u32, y: u32| {
            let block = [
                ((x / 40) * 30 + 20) as u16,
                ((y / 30) * 28 + 10) as u16,
                128,
                255,
            ];
            let c1 = coverage(x, y, disc(100.0, 120.0, 50.0));
            let c2 = coverage(x, y, disc(230.0 + dx, 80.0, 33.3));
            let p = mix(block, [250, 250, 240, 255], c1);
            mix(p, [10, 10, 60, 255], c2)
        }
    };
    let a = pixels(w, h, scene(0.0));
    let mut b = pixels(w, h, scene(0.7));
    for _ in 0..(w * h / 100) {
        let i = rng.below(u64::from(w * h)) as usize;
        b[i] = [rng.byte().into(), rng.byte().into(), rng.byte().into(), 255];
    }
    out.push(Pair {
        name: "blocks",
        width: w,
        height: h,
        format: Format::Rgb8,
        a,
        b,
    });

    out
}

/// PNG bytes of one image of a pair.
pub fn encode(pair: &Pair, px: &[[u16; 4]]) -> Vec<u8> {
    use image::ExtendedColorType as E;
    let (data, color): (Vec<u8>, E) = match pair.format {
        Format::Rgb8 => (
            px.iter()
                .flat_map(|p| [p[0] as u8, p[1] as u8, p[2] as u8])
                .collect(),
            E::Rgb8,
        ),
        Format::Rgba8 => (
            px.iter().flat_map(|p| p.map(|v| v as u8)).collect(),
            E::Rgba8,
        ),
        Format::L8 => (px.iter().map(|p| p[0] as u8).collect(), E::L8),
        Format::La8 => (
            px.iter().flat_map(|p| [p[0] as u8, p[3] as u8]).collect(),
            E::La8,
        ),
        Format::L16 => (px.iter().flat_map(|p| p[0].to_ne_bytes()).collect(), E::L16),
        Format::Rgba16 => (
            px.iter().flatten().flat_map(|v| v.to_ne_bytes()).collect(),
            E::Rgba16,
        ),
    };
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(&data, pair.width, pair.height, color)
        .unwrap();
    out
}
