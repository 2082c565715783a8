//! A tiny-skia pixmap with the few drawing calls overlays, contact sheets,
//! explain frames and plots (module `plot`) need, and the one place images
//! cross between `image` and tiny-skia.
//!
//! tiny-skia pixmaps hold premultiplied RGBA8, `image`'s buffers straight
//! RGB or RGBA. The renderer's own buffer ([`Frame::color`]) is linear f32
//! RGB, a format no pixmap holds, so it cannot become one without a
//! conversion; what goes into a pixmap is the display stage's stored image.
//! [`Canvas::from_frame`] writes the display's stored values (levels,
//! lookup table, dithering) in one pass into one RGBA8 buffer with alpha
//! 255, and that buffer is moved into the pixmap (`Pixmap::from_vec` takes
//! it over: no second copy, no intermediate RGB image). At alpha 255
//! premultiplied and straight are the same bytes, so nothing is multiplied
//! and nothing is lost. [`Canvas::from_rgb`] does the same for any opaque
//! RGB image (one widening pass). Translucent layers (mask tints) are
//! premultiplied explicitly, c·a/255 rounded, which keeps every channel ≤
//! alpha as tiny-skia requires. Coming out, [`Canvas::into_rgb`] drops
//! alpha (exact: every canvas made here stays opaque under source-over and
//! `Plus`), [`Canvas::into_opaque_rgba`] hands the pixmap's buffer over as
//! is, and [`Canvas::into_rgba`] demultiplies (exact where alpha is 255, ±½
//! level elsewhere). Everything drawn here is anti-aliased by tiny-skia
//! except text, which is the crate's bitmap font on whole pixels (module
//! `font`). tiny-skia's float functions go through libm (feature
//! `no-std-float`): the same pixels on every platform.

use image::{RgbImage, RgbaImage};
use tiny_skia::{
    BlendMode, Color, FillRule, IntSize, LineCap, LineJoin, Paint, PathBuilder, Pixmap,
    PixmapPaint, Rect, Stroke, StrokeDash, Transform,
};

use crate::error::{Error, Result};
use crate::font;
use crate::render::Frame;

/// An RGBA colour, straight alpha.
pub type Rgba = [u8; 4];
/// A point in pixels.
pub type Pt = (f32, f32);
/// A line segment in pixels.
pub type Seg = (Pt, Pt);

/// A pixmap to draw on.
pub struct Canvas {
    /// The pixels, premultiplied RGBA8.
    pub pixmap: Pixmap,
}

fn paint(c: Rgba) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(c[0], c[1], c[2], c[3]));
    p.anti_alias = true;
    p
}

impl Canvas {
    /// A canvas of `width`×`height` filled with the opaque colour `bg`.
    pub fn new(width: u32, height: u32, bg: [u8; 3]) -> Result<Self> {
        let size = IntSize::from_wh(width, height)
            .ok_or_else(|| Error::Internal(format!("cannot make a {width}x{height} pixmap")))?;
        let data = [bg[0], bg[1], bg[2], 255].repeat(width as usize * height as usize);
        let pixmap = Pixmap::from_vec(data, size)
            .ok_or_else(|| Error::Internal("pixmap size mismatch".into()))?;
        Ok(Canvas { pixmap })
    }

    /// An opaque image as a canvas: its pixels widened to RGBA with alpha
    /// 255 (premultiplied is then straight) in one pass, and that buffer
    /// moved into the pixmap.
    pub fn from_rgb(img: &RgbImage) -> Result<Self> {
        let mut data = Vec::with_capacity(img.as_raw().len() / 3 * 4);
        for p in img.as_raw().chunks_exact(3) {
            data.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
        let size = IntSize::from_wh(img.width(), img.height())
            .ok_or_else(|| Error::Internal("an empty image has no pixmap".into()))?;
        let pixmap = Pixmap::from_vec(data, size)
            .ok_or_else(|| Error::Internal("pixmap size mismatch".into()))?;
        Ok(Canvas { pixmap })
    }

    /// A frame's stored image as a canvas: the display stage's values
    /// (8-bit, or 16-bit reduced to round(v·255/65535) as
    /// [`crate::DisplayImage::to_rgb8`] does) written once into an RGBA8
    /// buffer with alpha 255, which becomes the pixmap's storage. The same
    /// pixels as `Canvas::from_rgb(&frame.to_rgb8())`, one buffer fewer.
    pub fn from_frame(frame: &Frame) -> Result<Self> {
        let (w, h) = (frame.width, frame.height);
        let values = frame.display.stored_values(w, h, &frame.color);
        let wide = frame.display.bit_depth() == 16;
        let mut data = Vec::with_capacity(values.len() / 3 * 4);
        for p in values.chunks_exact(3) {
            let b = |v: u16| {
                if wide {
                    ((u32::from(v) * 255 + 32767) / 65535) as u8
                } else {
                    v as u8
                }
            };
            data.extend_from_slice(&[b(p[0]), b(p[1]), b(p[2]), 255]);
        }
        let size = IntSize::from_wh(w, h)
            .ok_or_else(|| Error::Internal("an empty frame has no pixmap".into()))?;
        let pixmap = Pixmap::from_vec(data, size)
            .ok_or_else(|| Error::Internal("pixmap size mismatch".into()))?;
        Ok(Canvas { pixmap })
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// The pixels as straight RGBA (demultiplied; exact where opaque).
    #[must_use]
    pub fn into_rgba(self) -> RgbaImage {
        let (w, h) = (self.pixmap.width(), self.pixmap.height());
        let mut data = self.pixmap.take();
        for p in data.chunks_exact_mut(4) {
            let a = u32::from(p[3]);
            if a != 255 && a != 0 {
                for c in &mut p[..3] {
                    *c = ((u32::from(*c) * 255 + a / 2) / a).min(255) as u8;
                }
            }
        }
        RgbaImage::from_raw(w, h, data).unwrap_or_else(|| RgbaImage::new(w, h))
    }

    /// The pixels as RGBA for an opaque canvas: the pixmap's own buffer
    /// (premultiplied with alpha 255 is straight), no copy.
    #[must_use]
    pub fn into_opaque_rgba(self) -> RgbaImage {
        let (w, h) = (self.pixmap.width(), self.pixmap.height());
        RgbaImage::from_raw(w, h, self.pixmap.take()).unwrap_or_else(|| RgbaImage::new(w, h))
    }

    /// The pixels as RGB over black (alpha dropped: exact for an opaque
    /// canvas, which every canvas made by [`Canvas::new`] and
    /// [`Canvas::from_rgb`] stays under source-over drawing).
    #[must_use]
    pub fn into_rgb(self) -> RgbImage {
        let (w, h) = (self.pixmap.width(), self.pixmap.height());
        let data = self.pixmap.take();
        let rgb = data
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        RgbImage::from_raw(w, h, rgb).unwrap_or_else(|| RgbImage::new(w, h))
    }

    /// Strokes the polyline through `pts`.
    pub fn polyline(&mut self, pts: &[(f32, f32)], color: Rgba, width: f32, dash: Option<f32>) {
        let mut pb = PathBuilder::new();
        for (i, &(x, y)) in pts.iter().enumerate() {
            if i == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
        self.stroke_path(pb, color, width, dash, LineCap::Round);
    }

    /// Strokes polylines, all in one path, with flat (butt) ends: each
    /// ends exactly at its end points and every dash is exactly `dash`
    /// long, as plots need (round joins).
    pub fn flat_polylines(
        &mut self,
        lines: &[Vec<Pt>],
        color: Rgba,
        width: f32,
        dash: Option<f32>,
    ) {
        let mut pb = PathBuilder::new();
        for line in lines {
            for (i, &(x, y)) in line.iter().enumerate() {
                if i == 0 {
                    pb.move_to(x, y);
                } else {
                    pb.line_to(x, y);
                }
            }
        }
        self.stroke_path(pb, color, width, dash, LineCap::Butt);
    }

    /// Strokes line segments, all in one path.
    pub fn segments(&mut self, segs: &[Seg], color: Rgba, width: f32, dash: Option<f32>) {
        if segs.is_empty() {
            return;
        }
        let mut pb = PathBuilder::new();
        for &((x0, y0), (x1, y1)) in segs {
            pb.move_to(x0, y0);
            pb.line_to(x1, y1);
        }
        self.stroke_path(pb, color, width, dash, LineCap::Round);
    }

    fn stroke_path(
        &mut self,
        pb: PathBuilder,
        color: Rgba,
        width: f32,
        dash: Option<f32>,
        line_cap: LineCap,
    ) {
        let Some(path) = pb.finish() else { return };
        let stroke = Stroke {
            width,
            line_cap,
            line_join: LineJoin::Round,
            dash: dash.and_then(|d| StrokeDash::new(vec![d, d], 0.0)),
            ..Stroke::default()
        };
        self.pixmap
            .stroke_path(&path, &paint(color), &stroke, Transform::identity(), None);
    }

    /// Fills the closed polygon through `pts`.
    pub fn fill_polygon(&mut self, pts: &[(f32, f32)], color: Rgba) {
        let mut pb = PathBuilder::new();
        for (i, &(x, y)) in pts.iter().enumerate() {
            if i == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
        pb.close();
        if let Some(path) = pb.finish() {
            self.pixmap.fill_path(
                &path,
                &paint(color),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }

    /// Fills an axis-aligned rectangle (no anti-aliasing on whole pixels).
    pub fn fill_rect(&mut self, x: f32, y: f32, w: f32, h: f32, color: Rgba) {
        if let Some(r) = Rect::from_xywh(x, y, w, h) {
            let mut p = paint(color);
            p.anti_alias = false;
            self.pixmap.fill_rect(r, &p, Transform::identity(), None);
        }
    }

    /// Strokes an axis-aligned rectangle's outline.
    pub fn stroke_rect(&mut self, x: f32, y: f32, w: f32, h: f32, color: Rgba, width: f32) {
        self.polyline(
            &[(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y)],
            color,
            width,
            None,
        );
    }

    /// A filled and/or outlined circle.
    pub fn circle(
        &mut self,
        cx: f32,
        cy: f32,
        r: f32,
        fill: Option<Rgba>,
        stroke: Option<(Rgba, f32)>,
    ) {
        let Some(path) = PathBuilder::from_circle(cx, cy, r) else {
            return;
        };
        if let Some(c) = fill {
            self.pixmap.fill_path(
                &path,
                &paint(c),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
        if let Some((c, w)) = stroke {
            let s = Stroke {
                width: w,
                ..Stroke::default()
            };
            self.pixmap
                .stroke_path(&path, &paint(c), &s, Transform::identity(), None);
        }
    }

    /// An arrow from `a` to `b` with a head of `head` pixels.
    pub fn arrow(&mut self, a: (f32, f32), b: (f32, f32), color: Rgba, width: f32, head: f32) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        if len < 0.5 {
            self.circle(a.0, a.1, width.max(1.0), Some(color), None);
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let h = head.min(len * 0.5);
        // A 25° head: cos 25° ≈ 0.906, sin 25° ≈ 0.423 (no trig needed).
        let (c, s) = (0.906_307_8_f32, 0.422_618_26_f32);
        let l = (b.0 - h * (ux * c - uy * s), b.1 - h * (uy * c + ux * s));
        let r = (b.0 - h * (ux * c + uy * s), b.1 - h * (uy * c - ux * s));
        self.segments(&[(a, b)], color, width, None);
        self.fill_polygon(&[b, l, r], color);
    }

    /// Text in the bitmap font with its top-left corner at (x, y): the
    /// whole-pixel rectangles of `font::text_rects`, written directly in
    /// one opaque colour (no anti-aliasing).
    pub fn text(&mut self, x: i32, y: i32, scale: u32, text: &str, color: [u8; 3]) {
        for [rx, ry, rw, rh] in font::text_rects(x, y, scale, text) {
            self.fill_px(rx, ry, rw, rh, color);
        }
    }

    /// Text reading upward (a quarter turn counter-clockwise, as a
    /// vertical axis label) with the top-left corner of its rotated box at
    /// (x, y): the box is `font::text_height` wide and `font::text_width`
    /// high. Whole pixels, as [`Canvas::text`].
    pub fn text_up(&mut self, x: i32, y: i32, scale: u32, text: &str, color: [u8; 3]) {
        for [rx, ry, rw, rh] in font::text_rects_up(x, y, scale, text) {
            self.fill_px(rx, ry, rw, rh, color);
        }
    }

    /// Fills whole pixels `x..x+w`, `y..y+h` (clipped) with an opaque
    /// colour, writing the buffer directly.
    pub fn fill_px(&mut self, x: i32, y: i32, w: i32, h: i32, color: [u8; 3]) {
        self.blend_px(x, y, w, h, [color[0], color[1], color[2], 255]);
    }

    /// Composites a colour source-over on whole pixels `x..x+w`,
    /// `y..y+h` (clipped), in integers on the premultiplied buffer:
    /// d = s·a + d·(1 − a), each rounded.
    pub fn blend_px(&mut self, x: i32, y: i32, w: i32, h: i32, c: Rgba) {
        let (pw, ph) = (self.pixmap.width() as i32, self.pixmap.height() as i32);
        let (x0, x1) = (x.max(0), (x + w).min(pw));
        let (y0, y1) = (y.max(0), (y + h).min(ph));
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        let a = u32::from(c[3]);
        let src = [0, 1, 2].map(|k| (u32::from(c[k]) * a + 127) / 255);
        let data = self.pixmap.data_mut();
        if a == 255 {
            // One row built once, copied into every row.
            let line = [c[0], c[1], c[2], 255].repeat((x1 - x0) as usize);
            for yy in y0..y1 {
                data[(yy * pw + x0) as usize * 4..(yy * pw + x1) as usize * 4]
                    .copy_from_slice(&line);
            }
            return;
        }
        for yy in y0..y1 {
            let row = &mut data[(yy * pw + x0) as usize * 4..(yy * pw + x1) as usize * 4];
            for p in row.chunks_exact_mut(4) {
                {
                    for k in 0..3 {
                        p[k] = (src[k] + (u32::from(p[k]) * (255 - a) + 127) / 255).min(255) as u8;
                    }
                    p[3] = (a + (u32::from(p[3]) * (255 - a) + 127) / 255).min(255) as u8;
                }
            }
        }
    }

    /// Text on a translucent dark box, legible over any image.
    pub fn label(&mut self, x: i32, y: i32, scale: u32, text: &str, color: [u8; 3]) {
        let (w, h) = (
            font::text_width(text, scale),
            font::text_height(text, scale),
        );
        let pad = scale as i32;
        self.blend_px(
            x - pad,
            y - pad,
            w as i32 + pad,
            h as i32 + pad,
            [0, 0, 0, 160],
        );
        self.text(x, y, scale, text, color);
    }

    /// Composites `layer` over the canvas at (x, y) with `blend` and
    /// `opacity` (tiny-skia's compositing).
    pub fn draw_layer(&mut self, layer: &Pixmap, x: i32, y: i32, blend: BlendMode, opacity: f32) {
        let p = PixmapPaint {
            opacity,
            blend_mode: blend,
            ..PixmapPaint::default()
        };
        self.pixmap
            .draw_pixmap(x, y, layer.as_ref(), &p, Transform::identity(), None);
    }

    /// Draws an opaque image into the rectangle `x, y, w, h` (whole
    /// pixels, clipped), nearest-neighbour: destination pixel (i, j) shows
    /// source pixel (⌊i·W/w⌋, ⌊j·H/h⌋), in integers. Written directly.
    pub fn blit_scaled(&mut self, img: &RgbImage, x: i32, y: i32, w: i32, h: i32) {
        let (pw, ph) = (self.pixmap.width() as i32, self.pixmap.height() as i32);
        let (sw, sh) = (img.width() as i64, img.height() as i64);
        if w <= 0 || h <= 0 || sw == 0 || sh == 0 {
            return;
        }
        let src = img.as_raw();
        let cols: Vec<usize> = (0..w)
            .map(|i| (i64::from(i) * sw / i64::from(w)) as usize)
            .collect();
        let data = self.pixmap.data_mut();
        let mut line = vec![0u8; w as usize * 4];
        for j in 0..h {
            let yy = y + j;
            if yy < 0 || yy >= ph {
                continue;
            }
            let sy = (i64::from(j) * sh / i64::from(h)) as usize;
            let row = &src[sy * sw as usize * 3..(sy + 1) * sw as usize * 3];
            for (k, &sx) in cols.iter().enumerate() {
                line[k * 4..k * 4 + 4].copy_from_slice(&[
                    row[sx * 3],
                    row[sx * 3 + 1],
                    row[sx * 3 + 2],
                    255,
                ]);
            }
            let (x0, x1) = (x.max(0), (x + w).min(pw));
            if x0 < x1 {
                let from = (x0 - x) as usize * 4;
                data[(yy * pw + x0) as usize * 4..(yy * pw + x1) as usize * 4]
                    .copy_from_slice(&line[from..from + (x1 - x0) as usize * 4]);
            }
        }
    }

    /// Draws an opaque image at (x, y), scaled by the integer `zoom`
    /// (nearest: each pixel a zoom × zoom block).
    pub fn blit_rgb(&mut self, img: &RgbImage, x: i32, y: i32, zoom: u32) -> Result<()> {
        let layer = Canvas::from_rgb(img)?.pixmap;
        let z = zoom.max(1) as f32;
        let p = PixmapPaint {
            quality: tiny_skia::FilterQuality::Nearest,
            ..PixmapPaint::default()
        };
        self.pixmap.draw_pixmap(
            0,
            0,
            layer.as_ref(),
            &p,
            Transform::from_row(z, 0.0, 0.0, z, x as f32, y as f32),
            None,
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgb_round_trips_exactly() {
        let mut img = RgbImage::new(3, 2);
        for (i, p) in img.pixels_mut().enumerate() {
            *p = image::Rgb([i as u8 * 40, 255 - i as u8, 7]);
        }
        let c = Canvas::from_rgb(&img).unwrap();
        assert_eq!(c.into_rgb(), img);
        let c = Canvas::from_rgb(&img).unwrap();
        let rgba = c.into_rgba();
        assert!(rgba.pixels().all(|p| p.0[3] == 255));
    }

    #[test]
    fn a_frame_goes_in_as_its_stored_image() {
        let mut scene = crate::Scene::default_scene();
        scene.image.width = 48;
        scene.image.height = 32;
        for (bits, dither) in [
            (8, crate::display::Dither::None),
            (16, crate::display::Dither::FloydSteinberg),
        ] {
            scene.display.bit_depth = bits;
            scene.display.dither = dither;
            scene.display.gamma = crate::display::Gamma::Power([2.2; 3]);
            let frame = crate::render(&scene).unwrap();
            let direct = Canvas::from_frame(&frame).unwrap();
            let via_rgb = Canvas::from_rgb(&frame.to_rgb8()).unwrap();
            assert!(direct.pixmap.data().chunks_exact(4).all(|p| p[3] == 255));
            assert_eq!(direct.pixmap.data(), via_rgb.pixmap.data(), "{bits} bits");
            assert_eq!(direct.into_rgb(), frame.to_rgb8());
        }
    }

    #[test]
    fn upward_text_is_flat_text_turned() {
        let mut flat = Canvas::new(20, 12, [255, 255, 255]).unwrap();
        flat.text(0, 0, 1, "Fg", [0, 0, 0]);
        let mut up = Canvas::new(12, 20, [255, 255, 255]).unwrap();
        up.text_up(1, 1, 1, "Fg", [0, 0, 0]);
        let (flat, up) = (flat.into_rgb(), up.into_rgb());
        assert!(flat.pixels().filter(|p| p.0 == [0, 0, 0]).count() > 20);
        // Flat (u, v) is up (1 + v, 1 + 11 − u); only black or white.
        for v in 0..10 {
            for u in 0..12 {
                let a = flat.get_pixel(u, v).0;
                assert!(a == [0, 0, 0] || a == [255, 255, 255], "{a:?}");
                assert_eq!(a, up.get_pixel(1 + v, 1 + 11 - u).0, "({u}, {v})");
            }
        }
    }

    #[test]
    fn flat_ends_stop_at_the_end_points() {
        let mut round = Canvas::new(20, 9, [255, 255, 255]).unwrap();
        round.polyline(&[(5.0, 4.5), (15.0, 4.5)], [0, 0, 0, 255], 3.0, None);
        let mut flat = Canvas::new(20, 9, [255, 255, 255]).unwrap();
        flat.flat_polylines(&[vec![(5.0, 4.5), (15.0, 4.5)]], [0, 0, 0, 255], 3.0, None);
        let (round, flat) = (round.into_rgb(), flat.into_rgb());
        // Inside the line both are black; left of x = 5 only the round
        // cap reaches.
        assert_eq!(flat.get_pixel(10, 4).0, [0, 0, 0]);
        assert_eq!(flat.get_pixel(4, 4).0, [255, 255, 255]);
        assert_ne!(round.get_pixel(4, 4).0, [255, 255, 255]);
    }

    #[test]
    fn demultiplies_translucent_pixels() {
        let mut c = Canvas::new(1, 1, [0, 0, 0]).unwrap();
        c.pixmap.fill(Color::from_rgba8(200, 100, 50, 128));
        let p = c.into_rgba().get_pixel(0, 0).0;
        assert_eq!(p[3], 128);
        for (got, want) in p[..3].iter().zip([200u8, 100, 50]) {
            assert!(got.abs_diff(want) <= 1, "{p:?}");
        }
    }
}
