//! The frames of the shade explanation, one function each, in the order
//! `explain_shade` makes them: the pixel, the vectors at the point, one
//! frame per light, the sum, the samples, the display stage.
//!
//! They show what module `shade` traced: nothing here shades or renders.

use glam::DVec3;

use super::super::draw::{self, Panel, AREA, DIM, HEAD, SCAN, STRIP};
use super::super::frames::Frames;
use super::text::{c3, display_lines, light_lines, sum_lines, surface_lines, v3};
use super::{ShadeTrace, Surface};
use crate::error::Result;
use crate::overlay::{light_color, Canvas, Projector, Rgba};
use crate::scene::Scene;

/// Everything the frames draw from.
pub(super) struct Shown<'a> {
    pub(super) t: &'a ShadeTrace,
    pub(super) scene: &'a Scene,
    pub(super) name: &'a str,
    /// The finished image.
    pub(super) image: &'a image::RgbImage,
}

/// N, V and H colours.
const NORMAL: Rgba = [90, 220, 110, 255];
const VIEW: Rgba = [200, 200, 210, 255];
const HALF: Rgba = [255, 205, 80, 255];

/// A labelled RGB bar group per term, scaled to the largest value (at
/// least 1), in `rect`.
fn bars(c: &mut Canvas, rect: (f32, f32, f32, f32), items: &[(String, DVec3)]) {
    let (x, y, w, h) = rect;
    let top = items
        .iter()
        .map(|(_, v)| v.max_element())
        .fold(1.0f64, f64::max);
    let base = y + h - 16.0;
    let span = h - 30.0;
    c.segments(&[((x, base), (x + w, base))], [90, 94, 102, 255], 1.0, None);
    // The clamp at 1.
    let one = base - (span as f64 / top) as f32;
    c.segments(
        &[((x, one), (x + w, one))],
        [255, 80, 70, 255],
        1.0,
        Some(4.0),
    );
    c.text(x as i32 + 2, one as i32 - 11, 1, "1", [255, 80, 70]);
    let n = items.len().max(1) as f32;
    let slot = w / n;
    let bw = (slot / 4.0).min(18.0);
    for (k, (label, v)) in items.iter().enumerate() {
        let x0 = x + slot * k as f32 + (slot - 3.0 * bw) / 2.0;
        for (j, (val, col)) in [
            (v.x, [230, 70, 60, 255]),
            (v.y, [80, 200, 90, 255]),
            (v.z, [80, 130, 240, 255]),
        ]
        .into_iter()
        .enumerate()
        {
            let hgt = ((val.max(0.0) / top) * span as f64) as f32;
            c.fill_rect(x0 + bw * j as f32, base - hgt, bw - 1.0, hgt, col);
        }
        let lx = (x + slot * k as f32 + 2.0) as i32;
        c.text(lx, base as i32 + 3, 1, label, DIM);
    }
}

impl Shown<'_> {
    /// The image fitted into the picture area with the pixel marked;
    /// returns the placement.
    fn image_with_pixel(
        &self,
        c: &mut Canvas,
        area: (f32, f32, f32, f32),
    ) -> Result<(f32, f32, f32)> {
        let placed = draw::draw_image(c, self.image, area)?;
        let (ix, iy, k) = placed;
        let (px, py) = self.t.pixel;
        let (x, y) = (ix + px as f32 * k, iy + py as f32 * k);
        let r = (k * 2.0).max(7.0);
        c.stroke_rect(x, y, k.max(1.0), k.max(1.0), [255, 255, 255, 255], 1.0);
        c.circle(
            x + k / 2.0,
            y + k / 2.0,
            r,
            None,
            Some(([255, 255, 255, 255], 2.0)),
        );
        Ok(placed)
    }

    fn title(&self, what: &str) -> String {
        let (x, y) = self.t.pixel;
        format!("shade: pixel ({x}, {y}): {what}")
    }

    /// Frame 1: the image, the pixel, the visible surface.
    pub(super) fn pixel_frame(&self, out: &mut Frames) -> Result<()> {
        let title = self.title("the visible point");
        let mut c = draw::frame(&title)?;
        let big = (AREA.0, AREA.1, AREA.2, STRIP.1 + STRIP.3 - AREA.1);
        self.image_with_pixel(&mut c, big)?;
        let mut p = Panel::default();
        p.head("scanline explain: the illumination model at a pixel");
        p.text(format!(
            "scene {}: {}x{}",
            self.name, self.t.size.0, self.t.size.1
        ));
        if self.t.supersample > 1 {
            let at = self.t.samples[self.t.detail].at;
            p.dim(format!(
                "supersampling {0}×{0}: the terms are of sample ({1}, {2}) of the {0}·W × {0}·H sample image, the pixel's centre",
                self.t.supersample, at.0, at.1
            ));
        }
        match &self.t.surface {
            Some(s) => {
                for l in surface_lines(s) {
                    p.text(l);
                }
            }
            None => p.text("visible: nothing (the background)"),
        }
        p.head("what follows");
        p.text("I = k_a·S_d·I_a + Σ_L f(d)·I_L·[k_d·S_d·(N·L) + k_s·S_s·(N·H)^s]·mask, then the clamp, transparency, the samples and the display stage");
        out.push(c, p, 2500, &title);
        Ok(())
    }

    /// Frame 2: N, V and each light's L and H drawn at the point, on a
    /// close-up of the image around the pixel.
    pub(super) fn vectors_frame(&self, out: &mut Frames, s: &Surface) -> Result<()> {
        let title = self.title("the vectors at P");
        let mut c = draw::frame(&title)?;
        let big = (AREA.0, AREA.1, AREA.2, STRIP.1 + STRIP.3 - AREA.1);
        let (w, h) = (self.image.width(), self.image.height());
        // The close-up: a third of the image's height each way, inside it.
        let half = (h / 3).max(4).min(w / 2).min(h / 2);
        let (px, py) = self.t.pixel;
        let x0 = px.saturating_sub(half).min(w - 2 * half);
        let y0 = py.saturating_sub(half).min(h - 2 * half);
        let crop = image::imageops::crop_imm(self.image, x0, y0, 2 * half, 2 * half).to_image();
        let (ix, iy, k) = draw::draw_image(&mut c, &crop, big)?;
        let (ix, iy) = (ix - x0 as f32 * k, iy - y0 as f32 * k);
        let (mx, my) = (ix + (px as f32 + 0.5) * k, iy + (py as f32 + 0.5) * k);
        c.circle(
            mx,
            my,
            (k * 0.7).max(5.0),
            None,
            Some(([255, 255, 255, 255], 2.0)),
        );
        let mut one = self.scene.clone();
        one.render.supersample = 1;
        let proj = Projector::new(&one);
        // A quarter of the close-up's height at the point's depth.
        let len = 0.5 * f64::from(half) / f64::from(h)
            * s.w
            * libm::tan(self.scene.camera.fov_y.to_radians() * 0.5)
            * 2.0;
        let arrow = |c: &mut Canvas, dir: DVec3, col: Rgba, label: &str| {
            if let Some((a, b)) = proj.segment(s.at, s.at + dir * len) {
                let pa = (ix + a.screen.x as f32 * k, iy + a.screen.y as f32 * k);
                let pb = (ix + b.screen.x as f32 * k, iy + b.screen.y as f32 * k);
                c.arrow(pa, pb, [0, 0, 0, 200], 6.0, 14.0);
                c.arrow(pa, pb, col, 3.0, 12.0);
                c.label(
                    pb.0 as i32 + 6,
                    pb.1 as i32 - 6,
                    2,
                    label,
                    [col[0], col[1], col[2]],
                );
            }
        };
        arrow(&mut c, s.n, NORMAL, "N");
        arrow(&mut c, s.v, VIEW, "V");
        let mut p = Panel::default();
        p.head("the vectors, drawn at the point and projected");
        p.push(format!("N {} the unit normal", v3(s.n)), [90, 220, 110]);
        p.push(format!("V {} toward the eye", v3(s.v)), [200, 200, 210]);
        p.dim("V points back at the camera, so it projects to little more than a point");
        for (j, l) in s.lights.iter().enumerate() {
            let col = light_color(j);
            if let Some(dir) = l.l {
                arrow(&mut c, dir, col, &format!("L{}", l.light));
                p.push(
                    format!("L{} {}", l.light, v3(dir)),
                    [col[0], col[1], col[2]],
                );
            }
            if let Some(hh) = l.h {
                arrow(&mut c, hh, HALF, &format!("H{}", l.light));
                p.push(
                    format!("H{} {} (L + V normalised)", l.light, v3(hh)),
                    [255, 205, 80],
                );
            }
            if l.emitters > 0 {
                p.dim(format!(
                    "light {}: an area light of {} emitters, each its own L",
                    l.light, l.emitters
                ));
            }
        }
        out.push(c, p, 2500, &title);
        Ok(())
    }

    /// One frame per light: its numbers and a bar per term.
    pub(super) fn light_frame(&self, out: &mut Frames, s: &Surface, k: usize) -> Result<()> {
        let l = &s.lights[k];
        let title = self.title(&format!("light {}", l.light));
        let mut c = draw::frame(&title)?;
        self.image_with_pixel(&mut c, AREA)?;
        let mut items = vec![
            ("diffuse".to_string(), l.diffuse),
            ("specular".to_string(), l.specular),
            (
                "mask".to_string(),
                DVec3::splat(f64::from(l.mask.unwrap_or(1.0))),
            ),
            ("term".to_string(), l.term),
        ];
        if let Some((d, sp)) = l.layer {
            items.push(("layer".to_string(), d + sp));
        }
        bars(&mut c, STRIP, &items);
        let mut p = Panel::default();
        p.head(format!("light {}", l.light));
        for line in light_lines(l).into_iter().skip(1) {
            p.text(line.trim_start().to_string());
        }
        p.dim(format!("I_L {}", v3(l.intensity)));
        out.push(c, p, 3000, &title);
        Ok(())
    }

    /// The sum, the clamp and transparency, a bar per term.
    pub(super) fn sum_frame(&self, out: &mut Frames, s: Option<&Surface>) -> Result<()> {
        let title = self.title("the sum");
        let mut c = draw::frame(&title)?;
        self.image_with_pixel(&mut c, AREA)?;
        let mut items = Vec::new();
        if let Some(s) = s {
            items.push(("ambient".to_string(), s.coeffs.ambient));
            for l in &s.lights {
                items.push((format!("L{}", l.light), l.term));
            }
            items.push(("sum".to_string(), s.sum));
            items.push(("clamp".to_string(), DVec3::from(s.clamped.map(f64::from))));
        }
        for (k, g) in self.t.glass.iter().enumerate().take(2) {
            items.push((format!("I_refl{k}"), DVec3::from(g.reflect.map(f64::from))));
        }
        let sample = self.t.samples[self.t.detail].linear;
        items.push(("renderer".to_string(), DVec3::from(sample.map(f64::from))));
        bars(&mut c, STRIP, &items);
        let mut p = Panel::default();
        p.head("adding up");
        for line in sum_lines(self.t) {
            p.text(line);
        }
        if self.t.supersample > 1 {
            let at = self.t.samples[self.t.detail].at;
            p.text(format!(
                "the renderer's sample ({}, {}) {}",
                at.0,
                at.1,
                c3(sample)
            ));
            p.dim(format!(
                "the pixel is the mean of its {} samples: {}",
                self.t.samples.len(),
                c3(self.t.linear)
            ));
        } else {
            p.text(format!("the renderer's pixel {}", c3(self.t.linear)));
        }
        out.push(c, p, 3000, &title);
        Ok(())
    }

    /// The samples and their average.
    pub(super) fn samples_frame(&self, out: &mut Frames) -> Result<()> {
        let t = self.t;
        let title = self.title("the samples");
        let mut c = draw::frame(&title)?;
        let n = t.supersample as usize;
        let cell = (AREA.3.min(AREA.2) / n as f32).min(120.0).floor();
        let (ox, oy) = (
            AREA.0 + (AREA.2 - cell * n as f32) / 2.0,
            AREA.1 + (AREA.3 - cell * n as f32) / 2.0,
        );
        for (k, s) in t.samples.iter().enumerate() {
            let (i, j) = (k % n, k / n);
            let col = s.linear.map(crate::to_byte);
            let (x, y) = (ox + cell * i as f32, oy + cell * j as f32);
            c.fill_rect(x, y, cell - 2.0, cell - 2.0, [col[0], col[1], col[2], 255]);
            if k == t.detail {
                c.stroke_rect(x, y, cell - 2.0, cell - 2.0, SCAN, 2.0);
            }
        }
        let avg = t.linear.map(crate::to_byte);
        c.fill_rect(
            STRIP.0,
            STRIP.1,
            STRIP.3,
            STRIP.3,
            [avg[0], avg[1], avg[2], 255],
        );
        c.text(
            STRIP.0 as i32 + STRIP.3 as i32 + 10,
            STRIP.1 as i32 + 10,
            2,
            "the average",
            HEAD,
        );
        let mut p = Panel::default();
        p.head(format!("supersampling {n}×{n}: each sample, then the mean"));
        for s in &t.samples {
            p.text(format!("({}, {}) {}", s.at.0, s.at.1, c3(s.linear)));
        }
        p.text(format!("average {}", c3(t.linear)));
        p.dim("outlined: the sample explained term by term");
        p.dim("the squares show the linear values as bytes, before the display stage's levels and gamma");
        out.push(c, p, 2500, &title);
        Ok(())
    }

    /// The display stage and the stored value.
    pub(super) fn display_frame(&self, out: &mut Frames) -> Result<()> {
        let t = self.t;
        let title = self.title("the display stage");
        let mut c = draw::frame(&title)?;
        self.image_with_pixel(&mut c, AREA)?;
        let items: Vec<(String, DVec3)> = vec![
            ("wanted".into(), DVec3::from(t.channels.map(|ch| ch.wanted))),
            ("I_k".into(), DVec3::from(t.channels.map(|ch| ch.intensity))),
            ("V_k".into(), DVec3::from(t.channels.map(|ch| ch.voltage))),
        ];
        bars(&mut c, STRIP, &items);
        let mut p = Panel::default();
        p.head("intensity levels, the gamma table, dithering");
        for line in display_lines(t) {
            p.text(line.trim_start().to_string());
        }
        out.push(c, p, 3500, &title);
        Ok(())
    }
}
