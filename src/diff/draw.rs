//! Diff images: where two images differ, drawn with tiny-skia.
//!
//! ```text
//! diff_image:    base  = A in faded grey (pixelmatch's drawGrayPixel:
//!                        255 + (Y − 255)·0.1·α/255, truncated to a byte)
//!                marks = red where a pixel fails, yellow where pixelmatch
//!                        sees anti-aliasing (and the pixel does not fail),
//!                        pink where it fails but does not count (its
//!                        cluster is smaller than `min_cluster`)
//!                tint  = translucent blue over ignored pixels
//!                canvas = base ⊕ marks ⊕ tint   (tiny-skia source-over)
//! heatmap_image: base  = A in dark grey; pixels that differ coloured by
//!                        max |Δ| (plasma-like ramp from 1 level to the
//!                        largest difference); tint over ignored pixels;
//!                        a colour bar on the right labelled with the
//!                        levels at its ends
//! ```
//!
//! Without ignored pixels and `max_delta`, the diff image has exactly the
//! bytes of pixelmatch's own output for the pair (same grey, same red and
//! yellow). tiny-skia pixmaps are premultiplied; every layer here is either
//! opaque or converted with [`premultiplied`], and the finished canvas —
//! opaque — becomes an `RgbImage` in [`to_rgb_image`], the one place pixels
//! leave tiny-skia. Nothing here is a transcendental function.
//!
//! What it does not do: text beyond the digits of the colour bar, scaling.

use image::RgbImage;
use tiny_skia::{
    Paint, PathBuilder, Pixmap, PixmapPaint, PremultipliedColorU8, Rect, Stroke, Transform,
};

use super::pixelmatch::{max_delta as yiq_max_delta, Decision, Matcher};
use super::{speckle, Ignore, Image, Tolerance};
use crate::error::{Error, Location, Result};

/// The colour of failing pixels.
const RED: [u8; 3] = [255, 0, 0];
/// The colour of anti-aliased pixels.
const YELLOW: [u8; 3] = [255, 255, 0];
/// The colour of failing pixels that do not count (in a cluster smaller
/// than `min_cluster`).
const PINK: [u8; 3] = [255, 170, 200];
/// The tint over ignored pixels (straight RGBA).
const IGNORED_TINT: [u8; 4] = [0, 90, 255, 96];
/// pixelmatch's default opacity of the grey copy.
const GREY_ALPHA: f64 = 0.1;

/// Width of the heat map's colour-bar panel.
const PANEL: u32 = 80;
/// Smallest heat map height (room for the colour bar).
const MIN_HEIGHT: u32 = 64;

/// An opaque premultiplied pixel.
fn opaque(rgb: [u8; 3]) -> PremultipliedColorU8 {
    premultiplied([rgb[0], rgb[1], rgb[2], 255])
}

/// A straight-alpha colour, premultiplied (rounded to nearest).
fn premultiplied([r, g, b, a]: [u8; 4]) -> PremultipliedColorU8 {
    let m = |c: u8| ((u32::from(c) * u32::from(a) + 127) / 255) as u8;
    PremultipliedColorU8::from_rgba(m(r), m(g), m(b), a)
        .unwrap_or(PremultipliedColorU8::TRANSPARENT)
}

/// The finished (opaque) canvas as 8-bit RGB.
fn to_rgb_image(p: &Pixmap) -> RgbImage {
    let raw: Vec<u8> = p
        .pixels()
        .iter()
        .flat_map(|c| {
            let c = c.demultiply();
            [c.red(), c.green(), c.blue()]
        })
        .collect();
    RgbImage::from_raw(p.width(), p.height(), raw)
        .unwrap_or_else(|| RgbImage::new(p.width(), p.height()))
}

fn new_pixmap(w: u32, h: u32) -> Result<Pixmap> {
    Pixmap::new(w, h).ok_or_else(|| {
        Error::input(
            Location::default().field("image"),
            format!("{w}x{h} is too large to draw a diff image"),
        )
    })
}

fn check_sizes(a: &Image, b: &Image) -> Result<()> {
    if a.dimensions() == b.dimensions() {
        return Ok(());
    }
    Err(Error::input(
        Location::default().field("size"),
        format!(
            "the images differ in size: {}x{} and {}x{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        ),
    ))
}

/// pixelmatch's `drawGrayPixel` value for an 8-bit pixel, as the byte its
/// `Uint8Array` stores (truncated).
fn pixelmatch_grey([r, g, b, a]: [u8; 4]) -> u8 {
    let y = f64::from(r) * 0.29889531 + f64::from(g) * 0.58662247 + f64::from(b) * 0.11448223;
    let val = 255.0 + (y - 255.0) * GREY_ALPHA * f64::from(a) / 255.0;
    val as u8
}

/// Per pixel, the largest |Δ| of any channel at the compared depth.
fn level_deltas(a: &Image, b: &Image) -> Vec<u32> {
    let one = |p: &[u8; 4], q: &[u8; 4]| {
        (0..4)
            .map(|c| u32::from(p[c].abs_diff(q[c])))
            .max()
            .unwrap_or(0)
    };
    let one16 = |p: &[u16; 4], q: &[u16; 4]| {
        (0..4)
            .map(|c| u32::from(p[c].abs_diff(q[c])))
            .max()
            .unwrap_or(0)
    };
    match (a.rgba16(), b.rgba16()) {
        (None, None) => a
            .rgba8()
            .iter()
            .zip(b.rgba8())
            .map(|(p, q)| one(p, q))
            .collect(),
        _ => {
            let (pa, pb) = (a.to_rgba16(), b.to_rgba16());
            pa.iter().zip(&pb).map(|(p, q)| one16(p, q)).collect()
        }
    }
}

/// Draws the translucent tint over the ignored pixels.
fn tint_ignored(canvas: &mut Pixmap, considered: Option<&[bool]>, w: u32, h: u32) -> Result<()> {
    let Some(keep) = considered else {
        return Ok(());
    };
    let mut tint = new_pixmap(w, h)?;
    let c = premultiplied(IGNORED_TINT);
    for (px, &k) in tint.pixels_mut().iter_mut().zip(keep) {
        if !k {
            *px = c;
        }
    }
    canvas.draw_pixmap(
        0,
        0,
        tint.as_ref(),
        &PixmapPaint::default(),
        Transform::identity(),
        None,
    );
    Ok(())
}

/// The diff image of A and B (see the module docs): red where a pixel
/// fails under `tolerance`, yellow for anti-aliasing, over a faded grey A.
pub fn diff_image(
    a: &Image,
    b: &Image,
    tolerance: &Tolerance,
    ignore: &Ignore,
) -> Result<RgbImage> {
    check_sizes(a, b)?;
    tolerance.validate()?;
    let (w, h) = a.dimensions();
    let considered = ignore.considered(w, h)?;
    let owner = match &considered {
        Some(c) => c.iter().map(|&k| if k { 0 } else { SKIP }).collect(),
        None => vec![0; w as usize * h as usize],
    };
    let tint: Option<Vec<bool>> = considered.map(|c| c.iter().map(|k| !k).collect());
    Ok(draw_diff(a, b, &[*tolerance], &owner, tint.as_deref()))
}

pub(crate) use super::parts::SKIP;

/// The diff image with each pixel judged under `tolerances[owner[i]]`
/// (not at all where `owner[i]` is [`SKIP`]), the `tint` pixels tinted.
/// Failing pixels that do not count (in a cluster smaller than their
/// tolerance's `min_cluster`) are pink instead of red. Sizes and
/// tolerances are valid (the caller checked).
pub(crate) fn draw_diff(
    a: &Image,
    b: &Image,
    tolerances: &[Tolerance],
    owner: &[u16],
    tint: Option<&[bool]>,
) -> RgbImage {
    let (w, h) = a.dimensions();
    let (wu, hu) = (w as usize, h as usize);
    let (a8, b8) = (a.rgba8(), b.rgba8());
    let deltas = tolerances
        .iter()
        .any(|t| t.max_delta.is_some())
        .then(|| level_deltas(a, b));
    let matchers: Vec<Matcher<'_>> = tolerances
        .iter()
        .map(|t| Matcher {
            a: a8,
            b: b8,
            width: wu,
            height: hu,
            max_delta: yiq_max_delta(t.threshold),
            include_aa: t.include_aa,
        })
        .collect();
    let Some(mut canvas) = Pixmap::new(w, h) else {
        return RgbImage::new(w, h);
    };
    for (px, p) in canvas.pixels_mut().iter_mut().zip(a8) {
        let v = pixelmatch_grey(*p);
        *px = opaque([v, v, v]);
    }
    let mut marks = vec![None; wu * hu];
    // Per tolerance, its failing pixels (ascending), for the clusters.
    let mut failing: Vec<Vec<usize>> = vec![Vec::new(); tolerances.len()];
    for y in 0..hu {
        for x in 0..wu {
            let i = y * wu + x;
            let k = usize::from(owner[i]);
            let Some(t) = tolerances.get(k) else { continue };
            if a8[i] == b8[i] && deltas.as_ref().is_none_or(|d| d[i] == 0) {
                continue;
            }
            let decision = matchers[k].decide(x, y);
            let over = match (&deltas, t.max_delta) {
                (Some(d), Some(m)) => d[i] > u32::from(m),
                _ => false,
            };
            marks[i] = match decision {
                Decision::Different => Some(RED),
                _ if over => Some(RED),
                Decision::AntiAliased => Some(YELLOW),
                Decision::Similar => None,
            };
            if marks[i] == Some(RED) {
                failing[k].push(i);
            }
        }
    }
    for (t, at) in tolerances.iter().zip(&failing) {
        let Some(min) = t.min_cluster else { continue };
        let c = speckle::clusters(at, wu);
        for (&i, &size) in at.iter().zip(&c.size_of) {
            if size < u64::from(min) {
                marks[i] = Some(PINK);
            }
        }
    }
    if let Some(mut layer) = Pixmap::new(w, h) {
        for (px, m) in layer.pixels_mut().iter_mut().zip(&marks) {
            if let Some(c) = m {
                *px = opaque(*c);
            }
        }
        canvas.draw_pixmap(
            0,
            0,
            layer.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }
    if let Some(t) = tint {
        let keep: Vec<bool> = t.iter().map(|x| !x).collect();
        let _ = tint_ignored(&mut canvas, Some(&keep), w, h);
    }
    to_rgb_image(&canvas)
}

/// The heat-map colour for t in [0, 1]: a plasma-like ramp from dark blue
/// through magenta and orange to yellow (linear between five stops).
#[must_use]
fn heat(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [13.0, 8.0, 135.0],
        [126.0, 3.0, 168.0],
        [204.0, 71.0, 120.0],
        [248.0, 149.0, 64.0],
        [240.0, 249.0, 33.0],
    ];
    crate::ramp::between_stops(&STOPS, t)
}

/// Glyphs of the digits 0–9, 3×5 cells, rows top to bottom, bit 2 = left.
const DIGITS: [[u8; 5]; 10] = [
    [7, 5, 5, 5, 7],
    [2, 6, 2, 2, 7],
    [7, 1, 7, 4, 7],
    [7, 1, 7, 1, 7],
    [5, 5, 7, 1, 1],
    [7, 4, 7, 1, 7],
    [7, 4, 7, 5, 7],
    [7, 1, 1, 1, 1],
    [7, 5, 7, 5, 7],
    [7, 5, 7, 1, 7],
];

/// Cell size of the digit glyphs in pixels.
const DIGIT_SCALE: f32 = 2.0;

/// Draws the decimal digits of `n` with their top left at (x, y).
fn draw_number(canvas: &mut Pixmap, x: f32, y: f32, n: u32, paint: &Paint<'_>) {
    let s = DIGIT_SCALE;
    for (k, ch) in n.to_string().bytes().enumerate() {
        let glyph = DIGITS[usize::from(ch - b'0')];
        let gx = x + k as f32 * 4.0 * s;
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) != 0 {
                    if let Some(r) = Rect::from_xywh(gx + col as f32 * s, y + row as f32 * s, s, s)
                    {
                        canvas.fill_rect(r, paint, Transform::identity(), None);
                    }
                }
            }
        }
    }
}

/// A per-pixel heat map of max |Δ| over a dark grey A, with a colour bar
/// (its ends labelled in levels of the compared depth).
pub fn heatmap_image(a: &Image, b: &Image, ignore: &Ignore) -> Result<RgbImage> {
    check_sizes(a, b)?;
    let (w, h) = a.dimensions();
    let considered = ignore.considered(w, h)?;
    let considered = considered.as_deref();
    let deltas = level_deltas(a, b);
    let largest = deltas
        .iter()
        .enumerate()
        .filter(|(i, _)| considered.is_none_or(|c| c[*i]))
        .map(|(_, &d)| d)
        .max()
        .unwrap_or(0);
    let (cw, ch) = (w + PANEL, h.max(MIN_HEIGHT));

    let mut image = new_pixmap(w, h)?;
    for ((px, p), (i, &d)) in image
        .pixels_mut()
        .iter_mut()
        .zip(a.rgba8())
        .zip(deltas.iter().enumerate())
    {
        let ignored = considered.is_some_and(|c| !c[i]);
        *px = if d == 0 || ignored {
            let y = (0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2]))
                * (f64::from(p[3]) / 255.0);
            let v = (32.0 + y * 0.25) as u8;
            opaque([v, v, v])
        } else {
            let t = if largest <= 1 {
                1.0
            } else {
                f64::from(d - 1) / f64::from(largest - 1)
            };
            opaque(heat(t))
        };
    }
    tint_ignored(&mut image, considered, w, h)?;

    let mut canvas = new_pixmap(cw, ch)?;
    canvas.fill(tiny_skia::Color::from_rgba8(24, 24, 24, 255));
    canvas.draw_pixmap(
        0,
        0,
        image.as_ref(),
        &PixmapPaint::default(),
        Transform::identity(),
        None,
    );

    // The colour bar: top = the largest difference, bottom = 1 level.
    let (bar_x, bar_w, top, bottom) = (w as f32 + 10.0, 14.0f32, 8u32, ch - 8);
    let rows = bottom - top;
    let mut paint = Paint {
        anti_alias: false,
        ..Paint::default()
    };
    for r in 0..rows {
        let t = if rows <= 1 {
            1.0
        } else {
            1.0 - f64::from(r) / f64::from(rows - 1)
        };
        let [cr, cg, cb] = heat(t);
        paint.set_color_rgba8(cr, cg, cb, 255);
        if let Some(rect) = Rect::from_xywh(bar_x, (top + r) as f32, bar_w, 1.0) {
            canvas.fill_rect(rect, &paint, Transform::identity(), None);
        }
    }
    paint.set_color_rgba8(200, 200, 200, 255);
    if let Some(outline) = Rect::from_xywh(
        bar_x - 0.5,
        top as f32 - 0.5,
        bar_w + 1.0,
        rows as f32 + 1.0,
    )
    .map(PathBuilder::from_rect)
    {
        let stroke = Stroke {
            width: 1.0,
            ..Stroke::default()
        };
        canvas.stroke_path(&outline, &paint, &stroke, Transform::identity(), None);
    }
    let label_x = bar_x + bar_w + 6.0;
    draw_number(&mut canvas, label_x, top as f32, largest, &paint);
    draw_number(
        &mut canvas,
        label_x,
        bottom as f32 - 5.0 * DIGIT_SCALE,
        largest.min(1),
        &paint,
    );
    Ok(to_rgb_image(&canvas))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diff::image::grey;
    use crate::diff::{Region, Tolerance};

    #[test]
    fn grey_is_pixelmatch_grey() {
        // The coefficients add up to 1.00000001: white stays 255.
        assert_eq!(pixelmatch_grey([255, 255, 255, 255]), 255);
        assert_eq!(pixelmatch_grey([0, 0, 0, 255]), 229);
        assert_eq!(pixelmatch_grey([0, 0, 0, 0]), 255);
    }

    #[test]
    fn marks_failing_and_antialiased_pixels() {
        let a = grey(6, 4, |_, _| 0);
        let b = grey(6, 4, |x, y| {
            if (x, y) == (2, 1) {
                255
            } else if (x, y) == (4, 2) {
                1
            } else {
                0
            }
        });
        let d = diff_image(&a, &b, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert_eq!(d.dimensions(), (6, 4));
        assert_eq!(d.get_pixel(2, 1).0, RED);
        assert_eq!(d.get_pixel(4, 2).0, [229; 3], "under the threshold: grey");
        assert_eq!(d.get_pixel(0, 0).0, [229; 3]);
        // With max_delta 0 the one-level pixel fails too.
        let d = diff_image(&a, &b, &Tolerance::EXACT, &Ignore::NONE).unwrap();
        assert_eq!(d.get_pixel(4, 2).0, RED);
        // Ignored: tinted, not marked.
        let ignore = Ignore {
            regions: vec![Region {
                x: 2,
                y: 1,
                width: 1,
                height: 1,
            }],
            mask: None,
        };
        let d = diff_image(&a, &b, &Tolerance::DEFAULT, &ignore).unwrap();
        let p = d.get_pixel(2, 1).0;
        assert!(p[2] > p[0] && p != RED, "{p:?}");
        // An anti-aliased edge: black | grey | white, the grey column moved.
        let edge = |g: u32| {
            move |x: u32, _y: u32| match x.cmp(&g) {
                std::cmp::Ordering::Less => 0u8,
                std::cmp::Ordering::Equal => 128,
                std::cmp::Ordering::Greater => 255,
            }
        };
        let (p, q) = (
            grey(7, 5, edge(3)),
            grey(7, 5, |x, y| if x == 3 { 60 } else { edge(3)(x, y) }),
        );
        let d = diff_image(&p, &q, &Tolerance::DEFAULT, &Ignore::NONE).unwrap();
        assert_eq!(d.get_pixel(3, 2).0, YELLOW);
        let d = diff_image(
            &p,
            &q,
            &Tolerance::DEFAULT.with_include_aa(true),
            &Ignore::NONE,
        )
        .unwrap();
        assert_eq!(d.get_pixel(3, 2).0, RED);
    }

    #[test]
    fn heatmap_has_a_colour_bar() {
        let a = grey(20, 10, |_, _| 100);
        let b = grey(20, 10, |x, _| 100 + x as u8);
        let m = heatmap_image(&a, &b, &Ignore::NONE).unwrap();
        assert_eq!(m.dimensions(), (20 + PANEL, MIN_HEIGHT));
        // x = 0 does not differ: grey; x = 1 is the smallest, x = 19 the largest.
        let v = (32.0 + (0.299 * 100.0 + 0.587 * 100.0 + 0.114 * 100.0) * 0.25) as u8;
        assert_eq!(m.get_pixel(0, 0).0, [v; 3]);
        assert_eq!(m.get_pixel(1, 0).0, heat(0.0));
        assert_eq!(m.get_pixel(19, 0).0, heat(1.0));
        // The bar: its top is the hottest colour, its bottom the coolest.
        assert_eq!(m.get_pixel(20 + 15, 8).0, heat(1.0));
        assert_eq!(m.get_pixel(20 + 15, MIN_HEIGHT - 9).0, heat(0.0));
        // Below the image, the panel background.
        assert_eq!(m.get_pixel(0, 30).0, [24; 3]);
        // Some label pixels are drawn.
        let labels = (20 + 30..20 + PANEL).flat_map(|x| (0..MIN_HEIGHT).map(move |y| (x, y)));
        assert!(labels
            .into_iter()
            .any(|(x, y)| m.get_pixel(x, y).0 == [200; 3]));
    }

    #[test]
    fn heat_ramp_ends() {
        assert_eq!(heat(0.0), [13, 8, 135]);
        assert_eq!(heat(1.0), [240, 249, 33]);
        assert_eq!(heat(0.5), [204, 71, 120]);
        assert_eq!(heat(-1.0), heat(0.0));
    }
}
