//! Anti-aliasing by supersampling: the frame is rendered at n·W × n·H
//! samples (every pass per sample: depth, shadow look-ups, transparency),
//! then each pixel's n × n samples are averaged.
//!
//! Sample (i, j) of pixel (x, y) is the centre of sample pixel
//! (n·x + i, n·y + j), so it sits at ((i + ½)/n, (j + ½)/n) of the pixel:
//! the ordered grid, and exactly rendering at n times the size and
//! box-filtering. Each sample has already been scaled by the display's
//! exposure and clipped to [0, 1] by the renderer; the mean is taken per
//! channel in f64 in a fixed order (row by row of samples), so it is the
//! same bits on every thread count and platform, and the display stage
//! (levels, gamma, dithering) applies to the mean.
//!
//! What the pixel keeps of the other buffers: depth, the nearest 1/w of
//! its samples (0 where none saw an opaque surface); each shadow mask,
//! tint and shading layer, the mean of its samples'. The light passes'
//! depth maps do not depend on n and are moved over as they are.
//!
//! What it does not do: other filters or sample patterns, or adaptive
//! sampling.

use super::frame::{Frame, LightLayer, LightMask, ShadingLayers};
use crate::parallel;

/// Resolves `samples` (n·W × n·H) into `frame` (W × H).
pub(super) fn resolve(samples: &mut Frame, n: u32, frame: &mut Frame, threads: usize) {
    let (w, h) = (samples.width / n, samples.height / n);
    let n = n as usize;
    let sw = samples.width as usize;
    frame.width = w;
    frame.height = h;
    frame.display = samples.display.clone();
    frame.stats = samples.stats.clone();
    let npix = w as usize * h as usize;
    frame.color.resize(npix, [0.0; 3]);
    frame.depth.resize(npix, 0.0);
    mean3(&samples.color, sw, n, &mut frame.color, threads);
    parallel::rows(&mut frame.depth, w as usize, threads, |y0, out| {
        for (k, d) in out.iter_mut().enumerate() {
            let (x, y) = (k % w as usize, y0 + k / w as usize);
            let mut q = 0.0f32;
            for j in 0..n {
                let row = (y * n + j) * sw + x * n;
                for &s in &samples.depth[row..row + n] {
                    q = q.max(s);
                }
            }
            *d = q;
        }
    });
    let spare: Vec<LightMask> = std::mem::take(&mut frame.masks);
    let mut spare = spare.into_iter();
    frame.masks = samples
        .masks
        .iter_mut()
        .map(|m| {
            let mut out = spare.next().map_or_else(Vec::new, |s| s.mask);
            out.resize(npix, 0.0);
            mean1(&m.mask, sw, n, &mut out, threads);
            let mut tint = Vec::new();
            if !m.tint.is_empty() {
                tint.resize(npix, [0.0; 3]);
                mean3(&m.tint, sw, n, &mut tint, threads);
            }
            LightMask {
                light: m.light,
                mask: out,
                tint,
                depth_maps: std::mem::take(&mut m.depth_maps),
            }
        })
        .collect();
    frame.layers = samples.layers.as_ref().map(|l| ShadingLayers {
        background: mean3_new(&l.background, sw, n, npix, threads),
        ambient: mean3_new(&l.ambient, sw, n, npix, threads),
        lights: l
            .lights
            .iter()
            .map(|ll| LightLayer {
                light: ll.light,
                diffuse: mean3_new(&ll.diffuse, sw, n, npix, threads),
                specular: mean3_new(&ll.specular, sw, n, npix, threads),
            })
            .collect(),
        normal: mean3_new(&l.normal, sw, n, npix, threads),
        transparent: mean3_new(&l.transparent, sw, n, npix, threads),
    });
}

/// The mean of each pixel's n × n RGB samples, into `out` (W × H).
fn mean3(src: &[[f32; 3]], sw: usize, n: usize, out: &mut [[f32; 3]], threads: usize) {
    let w = sw / n;
    let count = (n * n) as f64;
    parallel::rows(out, w, threads, |y0, rows| {
        for (k, px) in rows.iter_mut().enumerate() {
            let (x, y) = (k % w, y0 + k / w);
            let mut sum = [0.0f64; 3];
            for j in 0..n {
                let row = (y * n + j) * sw + x * n;
                for s in &src[row..row + n] {
                    for c in 0..3 {
                        sum[c] += f64::from(s[c]);
                    }
                }
            }
            *px = sum.map(|v| (v / count) as f32);
        }
    });
}

fn mean3_new(src: &[[f32; 3]], sw: usize, n: usize, npix: usize, threads: usize) -> Vec<[f32; 3]> {
    let mut out = vec![[0.0; 3]; npix];
    if src.len() >= npix * n * n {
        mean3(src, sw, n, &mut out, threads);
    }
    out
}

/// The mean of each pixel's n × n scalar samples, into `out` (W × H).
fn mean1(src: &[f32], sw: usize, n: usize, out: &mut [f32], threads: usize) {
    let w = sw / n;
    let count = (n * n) as f64;
    parallel::rows(out, w, threads, |y0, rows| {
        for (k, px) in rows.iter_mut().enumerate() {
            let (x, y) = (k % w, y0 + k / w);
            let mut sum = 0.0f64;
            for j in 0..n {
                let row = (y * n + j) * sw + x * n;
                for &s in &src[row..row + n] {
                    sum += f64::from(s);
                }
            }
            *px = (sum / count) as f32;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_are_per_pixel_in_a_fixed_order() {
        // A 4 × 2 sample image of a 2 × 1 frame at n = 2.
        let src: Vec<[f32; 3]> = (0..8).map(|k| [k as f32, 1.0, 0.1]).collect();
        for threads in [1, 2] {
            let mut out = vec![[0.0; 3]; 2];
            mean3(&src, 4, 2, &mut out, threads);
            // Pixel 0: samples 0, 1, 4, 5; pixel 1: 2, 3, 6, 7.
            assert_eq!(out[0][0], 2.5);
            assert_eq!(out[1][0], 4.5);
            assert_eq!(out[0][1], 1.0);
            let tenth = ((0.1f32 as f64 * 4.0) / 4.0) as f32;
            assert_eq!(out[1][2], tenth);
        }
    }
}
