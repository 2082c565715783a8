//! Animated GIFs of explanations: at most 256 colours a frame, chosen
//! deterministically, encoded by the `image` crate's GIF encoder.
//!
//! A frame with at most 256 distinct colours is kept as it is (the
//! encoder then builds an exact palette). Otherwise the colours are
//! binned by their top 4 bits per channel, the 256 most used bins are kept
//! (ties: lower bin first), each represented by its most used exact colour
//! (so flat fills and text keep their exact colours), and every colour maps
//! to the representative of its own bin if kept, else to the nearest one
//! (squared RGB distance, ties to the lower index). No randomness, no
//! floating point: the same bytes on every platform.
//!
//! It encodes the frames it is given, with their delays: it draws none.

use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};

use super::ExplainFrame;
use crate::error::{Error, Result};

fn pack(p: [u8; 3]) -> u32 {
    u32::from(p[0]) << 16 | u32::from(p[1]) << 8 | u32::from(p[2])
}

fn unpack(v: u32) -> [u8; 3] {
    [(v >> 16) as u8, (v >> 8) as u8, v as u8]
}

fn bin(v: u32) -> usize {
    (((v >> 20) & 0xF) << 8 | ((v >> 12) & 0xF) << 4 | ((v >> 4) & 0xF)) as usize
}

/// The opaque image with at most 256 distinct colours (see the module
/// docs); alpha is set to 255.
#[must_use]
pub fn quantize(img: &RgbaImage) -> RgbaImage {
    // Runs of equal pixels first: frames are mostly flat fills.
    let mut runs: Vec<(u32, u32)> = Vec::new();
    for p in img.as_raw().chunks_exact(4) {
        let c = pack([p[0], p[1], p[2]]);
        match runs.last_mut() {
            Some((v, n)) if *v == c => *n += 1,
            _ => runs.push((c, 1)),
        }
    }
    let mut sorted = runs.clone();
    sorted.sort_unstable_by_key(|r| r.0);
    let mut distinct: Vec<(u32, u32)> = Vec::new();
    for (c, n) in sorted {
        match distinct.last_mut() {
            Some((v, m)) if *v == c => *m += n,
            _ => distinct.push((c, n)),
        }
    }
    if distinct.len() <= 256 {
        return img.clone();
    }
    // Bins: total count and the most used exact colour.
    let mut bins = vec![(0u32, 0u32, 0u32); 4096];
    for &(c, n) in &distinct {
        let b = &mut bins[bin(c)];
        b.0 += n;
        if n > b.2 || (n == b.2 && c < b.1) {
            b.1 = c;
            b.2 = n;
        }
    }
    let mut order: Vec<usize> = (0..4096).filter(|&b| bins[b].0 > 0).collect();
    order.sort_by(|&a, &b| bins[b].0.cmp(&bins[a].0).then(a.cmp(&b)));
    order.truncate(256);
    let palette: Vec<[u8; 3]> = order.iter().map(|&b| unpack(bins[b].1)).collect();
    let mut slot = vec![usize::MAX; 4096];
    for (k, &b) in order.iter().enumerate() {
        slot[b] = k;
    }
    let nearest = |c: [u8; 3]| -> usize {
        let mut best = (u32::MAX, 0);
        for (k, p) in palette.iter().enumerate() {
            let d: u32 = (0..3).map(|i| u32::from(c[i].abs_diff(p[i])).pow(2)).sum();
            if d < best.0 {
                best = (d, k);
            }
        }
        best.1
    };
    let mapped: Vec<u32> = distinct
        .iter()
        .map(|&(c, _)| {
            let k = match slot[bin(c)] {
                usize::MAX => nearest(unpack(c)),
                k => k,
            };
            pack(palette[k])
        })
        .collect();
    let mut out = Vec::with_capacity(img.as_raw().len());
    for (c, n) in runs {
        let i = distinct.binary_search_by_key(&c, |&(v, _)| v).unwrap_or(0);
        let [r, g, b] = unpack(mapped[i]);
        out.extend_from_slice(&[r, g, b, 255].repeat(n as usize));
    }
    RgbaImage::from_raw(img.width(), img.height(), out).unwrap_or_else(|| img.clone())
}

/// The frames as an animated GIF (looping forever), each shown for its
/// `delay_ms`.
pub fn encode_gif(frames: &[ExplainFrame]) -> Result<Vec<u8>> {
    let mut data = Vec::new();
    {
        let mut enc = GifEncoder::new_with_speed(&mut data, 30);
        enc.set_repeat(Repeat::Infinite).map_err(gif_error)?;
        for f in frames {
            let frame = Frame::from_parts(
                quantize(&f.image),
                0,
                0,
                Delay::from_numer_denom_ms(f.delay_ms, 1),
            );
            enc.encode_frame(frame).map_err(gif_error)?;
        }
    }
    Ok(data)
}

fn gif_error(e: image::ImageError) -> Error {
    Error::Internal(format!("GIF encoding failed: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_colours_are_kept_and_many_are_reduced() {
        let mut img = RgbaImage::new(64, 64);
        for (x, y, p) in img.enumerate_pixels_mut() {
            p.0 = [(x * 4) as u8, (y * 4) as u8, 7, 255];
        }
        let q = quantize(&img);
        let mut set: Vec<u32> = q.pixels().map(|p| pack([p.0[0], p.0[1], p.0[2]])).collect();
        set.sort_unstable();
        set.dedup();
        assert!(set.len() <= 256);
        // Every colour moved by at most one bin width.
        for (a, b) in img.pixels().zip(q.pixels()) {
            for k in 0..3 {
                assert!(a.0[k].abs_diff(b.0[k]) < 32, "{a:?} → {b:?}");
            }
        }
        let small = RgbaImage::from_pixel(4, 4, image::Rgba([1, 2, 3, 255]));
        assert_eq!(quantize(&small), small);
    }
}
