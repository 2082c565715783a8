//! The frames of the shadow explanation, one function each, in the order
//! `explain_shadows` makes them: the camera's view, the light's depth
//! pass, the map band by band, the visible point, the point in the
//! light's view, the PCF look-up, and the light's mask.
//!
//! They show what module `shadows` resolved and computed (the light, the
//! pixel, the look-up): nothing here renders, locates or compares.

use super::super::draw::{self, num, Panel, AREA, FAIL, PASS, RULE, SCAN, STRIP};
use super::super::frames::Frames;
use super::{Lookup, Shown};
use crate::error::Result;
use crate::overlay::Canvas;
use crate::render::BAND_ROWS;
use crate::scene::LightKind;

/// The picture area with the plot strip under it: the images are shown
/// large.
const BIG: (f32, f32, f32, f32) = (AREA.0, AREA.1, AREA.2, STRIP.1 + STRIP.3 - AREA.1);

fn light_name(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Point { .. } => "point",
        LightKind::Directional { .. } => "directional",
        LightKind::Spot { .. } => "spot",
        LightKind::Area { .. } => "area",
    }
}

/// A ring of radius `r` at (x, y) with four ticks around it.
fn marker(c: &mut Canvas, x: f32, y: f32, r: f32) {
    c.circle(x, y, r, None, Some(([255, 255, 255, 255], 2.0)));
    c.segments(
        &[
            ((x - r - 6.0, y), (x - r + 2.0, y)),
            ((x + r - 2.0, y), (x + r + 6.0, y)),
            ((x, y - r - 6.0), (x, y - r + 2.0)),
            ((x, y + r - 2.0), (x, y + r + 6.0)),
        ],
        SCAN,
        2.0,
        None,
    );
}

/// The look-up's neighbourhood, zoomed: the kernel of radius `r` and
/// four texels more around it, centred on texel (u0, v0).
struct Zoom {
    r: i64,
    around: i64,
    cell: f32,
    ox: f32,
    oy: f32,
    u0: i64,
    v0: i64,
}

impl Zoom {
    fn new(pcf: u32, lk: &Lookup) -> Zoom {
        let r = i64::from(pcf);
        let around = r + 4;
        let side = (2 * around + 1) as f32;
        let cell = (AREA.2.min(AREA.3) / side).min(96.0).floor();
        let (u0, v0) = lk.at.map_or((0, 0), |a| (a.u, a.v));
        let ox = AREA.0 + (AREA.2 - cell * side) / 2.0;
        let oy = AREA.1 + (AREA.3 - cell * side) / 2.0;
        Zoom {
            r,
            around,
            cell,
            ox,
            oy,
            u0,
            v0,
        }
    }

    /// The frame position of the cell of texel (u0 + dx, v0 + dy).
    fn cell_at(&self, dx: i64, dy: i64) -> (f32, f32) {
        (
            self.ox + (dx + self.around) as f32 * self.cell,
            self.oy + (dy + self.around) as f32 * self.cell,
        )
    }
}

impl Shown<'_> {
    /// The light, its map and kernel, and its views (one or cube faces;
    /// an area light's emitters).
    fn light_lines(&self, p: &mut Panel) {
        let (light, plan, view, emitter) = (self.light, self.plan, self.view, self.emitter);
        p.text(format!(
            "light {}: {}, shadow map {}×{}, pcf {}, bias [{}, {}] texels",
            self.index,
            light_name(&light.kind),
            view.size,
            view.size,
            plan.pcf,
            num(plan.bias[0]),
            num(plan.bias[1])
        ));
        let views = match (&light.kind, emitter.views.len()) {
            (LightKind::Directional { .. }, 1) => {
                "one orthographic view fitted to what the camera sees".to_string()
            }
            (LightKind::Directional { .. }, n) => format!(
                "{n} orthographic cascades by camera depth, each fitted to what the camera sees in its slice; shown: cascade {}",
                self.lookup.as_ref().map_or(0, |l| l.view)
            ),
            (_, 1) => "one perspective view along the spot's axis".to_string(),
            (_, n) => format!("{n} cube faces around the light"),
        };
        p.dim(views);
        if plan.emitters.len() > 1 {
            p.dim(format!(
                "an area light: {} emitters, each with its own views; the mask averages them; shown: emitter {}",
                plan.emitters.len(),
                self.e_index
            ));
        }
    }

    /// Marks the camera pixel on an image of the frame drawn at (ix, iy)
    /// with scale k.
    fn mark_pixel(&self, c: &mut Canvas, (ix, iy, k): (f32, f32, f32)) {
        marker(
            c,
            ix + (self.px as f32 + 0.5) * k,
            iy + (self.py as f32 + 0.5) * k,
            (k * 2.0).max(6.0),
        );
    }

    /// Frame 1: the camera's view, the pixel marked.
    pub(super) fn camera_frame(&self, out: &mut Frames) -> Result<()> {
        let (px, py) = (self.px, self.py);
        let title = format!("shadows: light {}, pixel ({px}, {py})", self.index);
        let mut c = draw::frame(&title)?;
        let placed = draw::draw_image(&mut c, &self.shot, BIG)?;
        self.mark_pixel(&mut c, placed);
        let mut p = Panel::default();
        p.head("scanline explain: a light's shadow pass");
        p.text(format!(
            "scene {}: {}x{}",
            self.name, self.frame.width, self.frame.height
        ));
        self.light_lines(&mut p);
        p.head("what follows");
        p.text("the light's hidden-surface pass: the scene rasterized from the light into a depth map with the camera's own scanline fill; then how the marked camera pixel finds out whether the light reaches it");
        out.push(c, p, 2500, &title);
        Ok(())
    }

    /// Frame 2, the light's depth pass: the map of the view the pixel
    /// uses.
    pub(super) fn depth_pass_frame(&self, out: &mut Frames) -> Result<()> {
        let (view, emitter) = (self.view, self.emitter);
        let title = "the light's depth pass".to_string();
        let mut c = draw::frame(&title)?;
        let (ix, iy, k) = draw::draw_image(&mut c, &self.map_img, BIG)?;
        if let Some(at) = self.lookup.as_ref().and_then(|l| l.at) {
            marker(
                &mut c,
                ix + (at.u as f32 + 0.5) * k,
                iy + (at.v as f32 + 0.5) * k,
                8.0,
            );
        }
        let mut p = Panel::default();
        p.head("the depth pass");
        self.light_lines(&mut p);
        p.text(format!(
            "view {}{}: near {}, far {}, a texel is {} world units{}",
            self.view_k,
            if emitter.views.len() > 1 {
                format!(" of {}", emitter.views.len())
            } else {
                String::new()
            },
            num(view.near),
            num(view.far),
            num(view.texel),
            if view.ortho_far.is_some() {
                ""
            } else {
                " at distance 1"
            }
        ));
        p.text("the same vertex stage, clipping and scanline fill as the camera's pass, in depth mode: no shading, and no back-face culling, so one-sided surfaces cast shadows from behind too");
        p.text(if view.ortho_far.is_some() {
            "stored: 2 − d/far, linear in the distance d (an orthographic view), larger nearer"
        } else {
            "stored: 1/w, w the distance along the view (a perspective view), larger nearer"
        });
        p.dim("shown: black near the light, white far or empty; the marker is the camera pixel's texel");
        out.push(c, p, 3000, &title);
        Ok(())
    }

    /// Frames 3 …: the map filled band by band, in at most four frames.
    pub(super) fn band_frames(&self, out: &mut Frames) -> Result<()> {
        let map = self.map;
        let nb = map.size.div_ceil(BAND_ROWS as u32);
        let per = nb.div_ceil(4).max(1);
        let mut b = 0;
        while b < nb {
            let upto = (b + per).min(nb);
            let title = format!("the depth pass: bands 0..{upto} of {nb}");
            let mut c = draw::frame(&title)?;
            let partial = image::RgbImage::from_fn(map.size, map.size, |x, y| {
                if y < upto * BAND_ROWS as u32 {
                    *self.map_img.get_pixel(x, y)
                } else {
                    image::Rgb([40, 44, 52])
                }
            });
            let (ix, iy, k) = draw::draw_image(&mut c, &partial, BIG)?;
            let yb = iy + (upto * BAND_ROWS as u32).min(map.size) as f32 * k;
            c.segments(
                &[((ix, yb), (ix + map.size as f32 * k, yb))],
                SCAN,
                2.0,
                None,
            );
            let mut p = Panel::default();
            p.head("bands of rows");
            p.text(format!(
                "the raster stage splits the map into fixed bands of {BAND_ROWS} rows; each band is filled with every triangle in scene order (depth test: nearer wins, ties keep the first); bands go to the threads in turn, so the map is the same bits for any thread count"
            ));
            p.dim(format!(
                "filled so far: rows 0..{}",
                (upto * BAND_ROWS as u32).min(map.size)
            ));
            out.push(c, p, 900, &title);
            b = upto;
        }
        Ok(())
    }

    /// Frame n−3, the visible point: P from the pixel's 1/w, N, L and
    /// N·L; or that nothing is drawn there.
    pub(super) fn visible_point_frame(&self, out: &mut Frames) -> Result<()> {
        let (px, py) = (self.px, self.py);
        let mut p = Panel::default();
        let mut c = draw::frame("the visible point")?;
        let placed = draw::draw_image(&mut c, &self.shot, BIG)?;
        self.mark_pixel(&mut c, placed);
        p.head(format!("camera pixel ({px}, {py})"));
        let Some(lk) = &self.lookup else {
            p.push(
                "nothing is drawn at this pixel: the background has no mask (0)",
                FAIL,
            );
            out.push(c, p, 3000, "the visible point");
            return Ok(());
        };
        let q = self.q;
        p.text(format!(
            "1/w = {} from the camera's z-buffer: w = {}",
            num(f64::from(q)),
            num(1.0 / f64::from(q))
        ));
        p.text(format!(
            "P = eye + (forward + right·x + up·y)·w = ({}, {}, {})",
            num(lk.p.x),
            num(lk.p.y),
            num(lk.p.z)
        ));
        p.text(format!(
            "N = ({}, {}, {}), as the shading used it",
            num(lk.n.x),
            num(lk.n.y),
            num(lk.n.z)
        ));
        p.text(format!(
            "L = ({}, {}, {}) toward the light",
            num(lk.l.x),
            num(lk.l.y),
            num(lk.l.z)
        ));
        if lk.ndotl > 0.0 {
            p.text(format!(
                "N·L = {}: facing the light, look it up",
                num(lk.ndotl)
            ));
        } else {
            p.push(
                format!(
                    "N·L = {}: facing away (or outside the light's reach): mask 0, no look-up",
                    num(lk.ndotl)
                ),
                FAIL,
            );
        }
        out.push(c, p, 3000, "the visible point");
        Ok(())
    }

    /// The last two frames for a background pixel: nothing to look up.
    pub(super) fn nothing_to_look_up(&self, out: &mut Frames) -> Result<()> {
        for t in ["into the light's view", "the look-up"] {
            let mut p = Panel::default();
            p.text("no visible point: nothing to look up");
            let c = draw::frame(t)?;
            out.push(c, p, 1500, t);
        }
        Ok(())
    }

    /// Frame n−2, into the light's view: P's texel, its distance and the
    /// bias.
    pub(super) fn light_view_frame(&self, out: &mut Frames, lk: &Lookup) -> Result<()> {
        let (view, plan) = (self.view, self.plan);
        let title = "into the light's view".to_string();
        let mut c = draw::frame(&title)?;
        let (ix, iy, k) = draw::draw_image(&mut c, &self.map_img, BIG)?;
        let mut p = Panel::default();
        p.head("P in the light's view");
        match lk.at {
            Some(at) => {
                marker(
                    &mut c,
                    ix + (at.u as f32 + 0.5) * k,
                    iy + (at.v as f32 + 0.5) * k,
                    8.0,
                );
                p.text(format!(
                    "view {}: texel ({}, {}) of {}×{}, P first moved {} texel along its normal",
                    lk.view,
                    at.u,
                    at.v,
                    view.size,
                    view.size,
                    num(crate::shadow_map::NORMAL_OFFSET)
                ));
                p.text(format!(
                    "distance from the light along the view: d = {}",
                    num(at.d)
                ));
                let tan = ((1.0 - lk.ndotl.clamp(1e-6, 1.0).powi(2)).max(0.0).sqrt()
                    / lk.ndotl.clamp(1e-6, 1.0))
                .min(20.0);
                p.text(format!(
                    "bias b = t·(c + s·(pcf + 1)·tan θ) = {}  (tan θ = {}, c = {}, s = {})",
                    num(at.b),
                    num(tan),
                    num(plan.bias[0]),
                    num(plan.bias[1])
                ));
                p.dim("t is a texel's world size at the receiver: the slope term keeps a surface lit at grazing angles from shadowing itself (acne), the normal offset a curved mesh's faces near the terminator");
            }
            None if lk.ndotl > 0.0 => {
                p.text("outside this view: nothing there was rasterized to shadow it, so it is lit")
            }
            None => p.text("not looked up (N·L ≤ 0)"),
        }
        out.push(c, p, 3000, &title);
        Ok(())
    }

    /// Frame n−1, the look-up: the map around the texel, each texel of the
    /// PCF kernel compared, the visibility and the frame's mask.
    pub(super) fn lookup_frame(&self, out: &mut Frames, lk: &Lookup) -> Result<()> {
        let plan = self.plan;
        let title = "the look-up".to_string();
        let mut c = draw::frame(&title)?;
        let mut p = Panel::default();
        p.head(format!("percentage-closer filtering, pcf = {}", plan.pcf));
        // The map around the texel, zoomed; the kernel outlined.
        let z = Zoom::new(plan.pcf, lk);
        if lk.at.is_some() {
            self.draw_neighbourhood(&mut c, &z);
        }
        let lit = kernel(&mut c, &mut p, &z, lk);
        p.dim(format!(
            "the map around texel ({}, {}), its contrast stretched (dark near the light); outlined: the texels compared, green lit, red shadowed",
            z.u0, z.v0
        ));
        if lk.kernel.len() > 12 {
            p.dim(format!("… {} more texels", lk.kernel.len() - 9));
        }
        if !lk.kernel.is_empty() {
            p.text(format!(
                "{lit} of {} texels lit: visibility {}",
                lk.kernel.len(),
                num(f64::from(lk.visibility))
            ));
        } else {
            p.text(format!("visibility {}", num(f64::from(lk.visibility))));
        }
        if plan.emitters.len() > 1 {
            p.dim(format!(
                "this is emitter {}'s; the mask is the mean over all {} emitters",
                self.e_index,
                plan.emitters.len()
            ));
        }
        p.push(
            format!(
                "the frame's mask at ({}, {}): {}",
                self.px,
                self.py,
                num(f64::from(self.mask.mask[self.i]))
            ),
            [RULE[0], RULE[1], RULE[2]],
        );
        out.push(c, p, 3500, &title);
        Ok(())
    }

    /// The map's texels around the look-up, contrast stretched over the
    /// neighbourhood so that nearby depths differ.
    fn draw_neighbourhood(&self, c: &mut Canvas, z: &Zoom) {
        let map = self.map;
        let (around, cell, u0, v0) = (z.around, z.cell, z.u0, z.v0);
        let n = i64::from(map.size);
        let texel = |dx: i64, dy: i64| {
            map.depth[((v0 + dy).clamp(0, n - 1) * n + (u0 + dx).clamp(0, n - 1)) as usize]
        };
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for dy in -around..=around {
            for dx in -around..=around {
                lo = lo.min(texel(dx, dy));
                hi = hi.max(texel(dx, dy));
            }
        }
        let shade = |v: f32| {
            if hi - lo < 1e-9 {
                128
            } else {
                (40.0 + 180.0 * (v - lo) / (hi - lo) + 0.5) as u8
            }
        };
        for dy in -around..=around {
            for dx in -around..=around {
                let g = shade(texel(dx, dy));
                let (cx, cy) = z.cell_at(dx, dy);
                c.fill_px(
                    cx as i32,
                    cy as i32,
                    cell as i32 - 1,
                    cell as i32 - 1,
                    [g, g, g],
                );
            }
        }
    }

    /// Frame n: the light's mask, the pixel marked, and what it does to
    /// the shading there.
    pub(super) fn mask_frame(&self, out: &mut Frames) -> Result<()> {
        let (mask, i) = (self.mask, self.i);
        let (w, h) = (self.frame.width, self.frame.height);
        let title = format!("light {}'s mask", self.index);
        let mut c = draw::frame(&title)?;
        let m = mask.mask_image(w, h);
        let rgb = image::RgbImage::from_fn(w, h, |x, y| {
            let v = m.get_pixel(x, y).0[0];
            image::Rgb([v, v, v])
        });
        let placed = draw::draw_image(&mut c, &rgb, BIG)?;
        self.mark_pixel(&mut c, placed);
        let mut p = Panel::default();
        p.head("the mask");
        p.text("one value per pixel: how much of the light reaches the visible point (white lit, black shadowed or facing away)");
        p.text("the shading adds the light's diffuse and specular terms times the mask: I = base + Σ mask·term");
        if let Some(layers) = &self.frame.layers {
            if let Some(ll) = layers.lights.iter().find(|l| l.light == self.index) {
                let d = ll.diffuse[i];
                p.text(format!(
                    "here: mask {} → diffuse ({}, {}, {})",
                    num(f64::from(mask.mask[i])),
                    num(f64::from(d[0])),
                    num(f64::from(d[1])),
                    num(f64::from(d[2]))
                ));
            }
        }
        out.push(c, p, 4000, &title);
        Ok(())
    }
}

/// The PCF kernel on the zoomed map: each texel outlined (green lit, red
/// shadowed, labelled with its occluder distance when there is room),
/// the first comparisons listed; returns how many texels are lit.
fn kernel(c: &mut Canvas, p: &mut Panel, z: &Zoom, lk: &Lookup) -> usize {
    let (r, cell) = (z.r, z.cell);
    let mut lit = 0;
    let side_k = 2 * r + 1;
    for (k, &(tx, ty, occ, ok)) in lk.kernel.iter().enumerate() {
        let (dx, dy) = (k as i64 % side_k - r, k as i64 / side_k - r);
        let (cx, cy) = z.cell_at(dx, dy);
        let col = if ok { PASS } else { FAIL };
        c.stroke_rect(
            cx + 1.5,
            cy + 1.5,
            cell - 4.0,
            cell - 4.0,
            [col[0], col[1], col[2], 255],
            3.0,
        );
        if cell >= 40.0 && lk.kernel.len() <= 25 {
            let t = if occ.is_finite() {
                num(occ)
            } else {
                "empty".into()
            };
            c.label(cx as i32 + 5, cy as i32 + 5, 1, &t, [255, 255, 255]);
        }
        lit += usize::from(ok);
        if k < 9 || lk.kernel.len() <= 12 {
            let t = if occ.is_finite() {
                num(occ)
            } else {
                "∞ (empty)".into()
            };
            let d = lk.at.map_or(0.0, |a| a.d);
            let b = lk.at.map_or(0.0, |a| a.b);
            p.push(
                format!(
                    "texel ({tx}, {ty}): d {} {} d_o + b = {t} + {}: {}",
                    num(d),
                    if ok { "≤" } else { ">" },
                    num(b),
                    if ok { "lit" } else { "shadowed" }
                ),
                col,
            );
        }
    }
    lit
}
