//! The frames of `scanline explain --stage shadows`: a light's depth pass
//! and how one camera pixel looks it up.
//!
//! ```text
//!  1 the camera's view     the finished image, the pixel marked
//!  2 the light's pass      the depth map of the view the pixel uses
//!  3 … the map, by bands   the raster stage fills it band by band
//!  n−3 the visible point   P from the pixel's 1/w, its normal, L, N·L
//!  n−2 into the light      P's texel, its distance d, the bias b
//!  n−1 the look-up         the (2·pcf + 1)² texels: d ≤ d_o + b, lit or not
//!  n the mask              the light's mask, the pixel's value
//! ```
//!
//! Every number is the renderer's: the frame is rendered with
//! [`crate::Renderer::keep_light_depth`] (the maps as stored) and
//! [`crate::Renderer::with_layers`] (the normals the masks used), the
//! visible point comes from the camera's pixel rays as in the shadow
//! pass, the texel and bias from [`crate::shadow_map::LightView::locate`], and
//! the kernel's comparisons are checked against
//! [`crate::shadow_map::LightView::visibility`] and the frame's mask.

use glam::DVec3;

use super::draw::{self, num, Panel, AREA, FAIL, PASS, RULE, SCAN, STRIP};
use super::{ExplainFrame, Explanation};
use crate::camera::Rays;
use crate::error::{Error, Location, Result};
use crate::overlay::{scene_bounds, Canvas};
use crate::render::{DepthMap, Frame, Renderer, BAND_ROWS};
use crate::scene::{LightKind, Scene};
use crate::shadow_map::{self, EmitterPlan, LightView};

/// What to look up.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ShadowProbe {
    /// The light, by its index in `[[lights]]`; default the first that
    /// casts shadows.
    pub light: Option<usize>,
    /// The camera pixel; default the covered pixel nearest the image
    /// centre in the light's penumbra (0 < mask < 1), else in its shadow,
    /// else lit.
    pub pixel: Option<(u32, u32)>,
}

/// One texel of a PCF kernel: column, row, occluder distance, lit.
type Texel = (i64, i64, f64, bool);

/// The look-up, as computed.
struct Lookup {
    p: DVec3,
    n: DVec3,
    l: DVec3,
    ndotl: f64,
    view: usize,
    at: Option<shadow_map::Located>,
    kernel: Vec<Texel>,
    visibility: f32,
}

fn light_name(kind: &LightKind) -> &'static str {
    match kind {
        LightKind::Point { .. } => "point",
        LightKind::Directional { .. } => "directional",
        LightKind::Spot { .. } => "spot",
        LightKind::Area { .. } => "area",
    }
}

fn default_pixel(frame: &Frame, mask: &[f32]) -> Option<(u32, u32)> {
    let (w, h) = (frame.width as i64, frame.height as i64);
    let centre = |i: usize| {
        let (x, y) = (i as i64 % w, i as i64 / w);
        ((2 * x + 1 - w).pow(2) + (2 * y + 1 - h).pow(2), i)
    };
    let covered = |i: &usize| frame.depth[*i] > 0.0;
    let pick = |f: &dyn Fn(f32) -> bool| {
        (0..mask.len())
            .filter(covered)
            .filter(|&i| f(mask[i]))
            .map(centre)
            .min()
    };
    let best = pick(&|m| m > 0.0 && m < 1.0)
        .or_else(|| pick(&|m| m == 0.0))
        .or_else(|| pick(&|_| true))?;
    Some(((best.1 as i64 % w) as u32, (best.1 as i64 / w) as u32))
}

fn look(
    view: &LightView,
    map: &DepthMap,
    p: DVec3,
    ndotl: f64,
    pcf: u32,
    bias: [f64; 2],
) -> (Option<shadow_map::Located>, Vec<Texel>) {
    let Some(at) = view.locate(p, ndotl, pcf, bias) else {
        return (None, Vec::new());
    };
    let n = i64::from(view.size);
    let r = i64::from(pcf);
    let mut kernel = Vec::new();
    for dy in -r..=r {
        let ty = (at.v + dy).clamp(0, n - 1);
        for dx in -r..=r {
            let tx = (at.u + dx).clamp(0, n - 1);
            let occ = view.distance(map.q[(ty * n + tx) as usize]);
            kernel.push((tx, ty, occ, at.d <= occ + at.b));
        }
    }
    (Some(at), kernel)
}

/// Explains the shadow look-up of one camera pixel. `name` labels the
/// scene. At least five frames.
pub fn explain_shadows(scene: &Scene, probe: &ShadowProbe, name: &str) -> Result<Explanation> {
    scene.validate()?;
    let index = match probe.light {
        Some(k) => {
            let l = scene.lights.get(k).ok_or_else(|| {
                Error::input(
                    Location::default().field("--light"),
                    format!("no light {k}: the scene has {}", scene.lights.len()),
                )
            })?;
            if !l.shadow.enabled {
                return Err(Error::input(
                    Location::default().field("--light"),
                    format!("light {k} casts no shadows (set shadows = true)"),
                ));
            }
            k
        }
        None => scene
            .lights
            .iter()
            .position(|l| l.shadow.enabled)
            .ok_or_else(|| {
                Error::input(
                    Location::default().field("--light"),
                    "no light casts shadows (set shadows = true on one)",
                )
            })?,
    };
    let light = &scene.lights[index];
    let frame = Renderer::new(scene)?
        .keep_light_depth(true)
        .with_layers(true)
        .render();
    let (w, h) = (frame.width, frame.height);
    let Some(mask) = frame.masks.iter().find(|m| m.light == index) else {
        return Err(Error::input(
            Location::default().field("--light"),
            format!("light {index} shadows nothing the camera sees"),
        ));
    };
    let (px, py) = match probe.pixel {
        Some((x, y)) if x < w && y < h => (x, y),
        Some((x, y)) => {
            return Err(Error::input(
                Location::default().field("--pixel"),
                format!("({x}, {y}) is outside the {w}x{h} image"),
            ));
        }
        None => default_pixel(&frame, &mask.mask).ok_or_else(|| {
            Error::input(
                Location::default().field("--pixel"),
                "no pixel of the image is covered",
            )
        })?,
    };
    let i = (py * w + px) as usize;
    let bounds = scene_bounds(scene).unwrap_or((DVec3::ZERO, DVec3::ZERO));
    let plan = shadow_map::plan(light, index, &scene.camera, (w, h), bounds).ok_or_else(|| {
        Error::input(
            Location::default().field("--light"),
            format!("light {index} shadows nothing the camera sees"),
        )
    })?;
    let rays = Rays::new(&scene.camera, w, h);
    let q = frame.depth[i];
    let normals = frame
        .layers
        .as_ref()
        .map(|l| l.normal[i])
        .unwrap_or([0.0; 3]);
    // The emitter shown: the first that can light the point (an area
    // light has many; the others have one).
    let seen = (q > 0.0).then(|| rays.point(px as usize, py as usize, q));
    let n_here = DVec3::from(normals.map(f64::from));
    let e_index = seen
        .and_then(|p| {
            plan.emitters
                .iter()
                .position(|e| e.toward(p).is_some_and(|l| n_here.dot(l) > 0.0))
        })
        .unwrap_or(0);
    let emitter: &EmitterPlan = &plan.emitters[e_index];
    // Its maps: the frame keeps every emitter's views in order.
    let offset: usize = plan.emitters[..e_index].iter().map(|e| e.views.len()).sum();
    let maps: Vec<&DepthMap> = mask
        .depth_maps
        .iter()
        .skip(offset)
        .take(emitter.views.len())
        .collect();
    let lookup = (q > 0.0).then(|| {
        let p = rays.point(px as usize, py as usize, q);
        let n = DVec3::from(normals.map(f64::from));
        let l = emitter.toward(p);
        let ndotl = l.map_or(0.0, |l| n.dot(l));
        let view = emitter.view_for(p);
        let (at, kernel) = if ndotl > 0.0 {
            look(
                &emitter.views[view],
                maps[view],
                p,
                ndotl,
                plan.pcf,
                plan.bias,
            )
        } else {
            (None, Vec::new())
        };
        let visibility = if ndotl > 0.0 {
            emitter.views[view].visibility(&maps[view].q, p, ndotl, plan.pcf, plan.bias)
        } else {
            0.0
        };
        Lookup {
            p,
            n,
            l: l.unwrap_or(DVec3::ZERO),
            ndotl,
            view,
            at,
            kernel,
            visibility,
        }
    });
    let view_k = lookup.as_ref().map_or(0, |l| l.view);
    let view = &emitter.views[view_k];
    let map = maps[view_k];
    let map_img = image::RgbImage::from_fn(map.size, map.size, |x, y| {
        let v = crate::to_byte(map.depth[(y * map.size + x) as usize]);
        image::Rgb([v, v, v])
    });
    let shot = frame.to_rgb8();
    let mut out: Vec<ExplainFrame> = Vec::new();
    let mut push = |c: Canvas, p: Panel, delay: u32, title: &str| {
        let mut c = c;
        draw::draw_panel(&mut c, &p);
        out.push(ExplainFrame {
            title: title.to_string(),
            text: p.lines.iter().map(|l| l.text.clone()).collect(),
            image: c.into_opaque_rgba(),
            delay_ms: delay,
        });
    };
    let big = (AREA.0, AREA.1, AREA.2, STRIP.1 + STRIP.3 - AREA.1);
    let light_lines = |p: &mut Panel| {
        p.text(format!(
            "light {index}: {}, shadow map {}×{}, pcf {}, bias [{}, {}] texels",
            light_name(&light.kind),
            view.size,
            view.size,
            plan.pcf,
            num(plan.bias[0]),
            num(plan.bias[1])
        ));
        let views = match (&light.kind, emitter.views.len()) {
            (LightKind::Directional { .. }, _) => {
                "one orthographic view fitted to what the camera sees".to_string()
            }
            (_, 1) => "one perspective view along the spot's axis".to_string(),
            (_, n) => format!("{n} cube faces around the light"),
        };
        p.dim(views);
        if plan.emitters.len() > 1 {
            p.dim(format!(
                "an area light: {} emitters, each with its own views; the mask averages them; shown: emitter {e_index}",
                plan.emitters.len()
            ));
        }
    };
    let marker = |c: &mut Canvas, x: f32, y: f32, r: f32| {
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
    };

    // 1. The camera's view.
    {
        let title = format!("shadows: light {index}, pixel ({px}, {py})");
        let mut c = draw::frame(&title)?;
        let (ix, iy, k) = draw::draw_image(&mut c, &shot, big)?;
        marker(
            &mut c,
            ix + (px as f32 + 0.5) * k,
            iy + (py as f32 + 0.5) * k,
            (k * 2.0).max(6.0),
        );
        let mut p = Panel::default();
        p.head("scanline explain: a light's shadow pass");
        p.text(format!("scene {name}: {w}x{h}"));
        light_lines(&mut p);
        p.head("what follows");
        p.text("the light's hidden-surface pass: the scene rasterized from the light into a depth map with the camera's own scanline fill; then how the marked camera pixel finds out whether the light reaches it");
        push(c, p, 2500, &title);
    }
    // 2. The light's depth pass.
    {
        let title = "the light's depth pass".to_string();
        let mut c = draw::frame(&title)?;
        let (ix, iy, k) = draw::draw_image(&mut c, &map_img, big)?;
        if let Some(at) = lookup.as_ref().and_then(|l| l.at) {
            marker(
                &mut c,
                ix + (at.u as f32 + 0.5) * k,
                iy + (at.v as f32 + 0.5) * k,
                8.0,
            );
        }
        let mut p = Panel::default();
        p.head("the depth pass");
        light_lines(&mut p);
        p.text(format!(
            "view {view_k}{}: near {}, far {}, a texel is {} world units{}",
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
        push(c, p, 3000, &title);
    }
    // 3. The map, band by band.
    {
        let nb = map.size.div_ceil(BAND_ROWS as u32);
        let per = nb.div_ceil(4).max(1);
        let mut b = 0;
        while b < nb {
            let upto = (b + per).min(nb);
            let title = format!("the depth pass: bands 0..{upto} of {nb}");
            let mut c = draw::frame(&title)?;
            let partial = image::RgbImage::from_fn(map.size, map.size, |x, y| {
                if y < upto * BAND_ROWS as u32 {
                    *map_img.get_pixel(x, y)
                } else {
                    image::Rgb([40, 44, 52])
                }
            });
            let (ix, iy, k) = draw::draw_image(&mut c, &partial, big)?;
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
            push(c, p, 900, &title);
            b = upto;
        }
    }
    let mut p = Panel::default();
    let mut c = draw::frame("the visible point")?;
    let (ix, iy, k) = draw::draw_image(&mut c, &shot, big)?;
    marker(
        &mut c,
        ix + (px as f32 + 0.5) * k,
        iy + (py as f32 + 0.5) * k,
        (k * 2.0).max(6.0),
    );
    p.head(format!("camera pixel ({px}, {py})"));
    let Some(lk) = &lookup else {
        p.push(
            "nothing is drawn at this pixel: the background has no mask (0)",
            FAIL,
        );
        push(c, p, 3000, "the visible point");
        for t in ["into the light's view", "the look-up"] {
            let mut p = Panel::default();
            p.text("no visible point: nothing to look up");
            let c = draw::frame(t)?;
            push(c, p, 1500, t);
        }
        return Ok(Explanation { frames: out });
    };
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
    push(c, p, 3000, "the visible point");

    // Into the light's view.
    {
        let title = "into the light's view".to_string();
        let mut c = draw::frame(&title)?;
        let (ix, iy, k) = draw::draw_image(&mut c, &map_img, big)?;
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
                    "view {}: texel ({}, {}) of {}×{}",
                    lk.view, at.u, at.v, view.size, view.size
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
                p.dim("t is a texel's world size at the receiver: the slope term keeps a surface lit at grazing angles from shadowing itself (acne)");
            }
            None if lk.ndotl > 0.0 => {
                p.text("outside this view: nothing there was rasterized to shadow it, so it is lit")
            }
            None => p.text("not looked up (N·L ≤ 0)"),
        }
        push(c, p, 3000, &title);
    }
    // The look-up.
    {
        let title = "the look-up".to_string();
        let mut c = draw::frame(&title)?;
        let mut p = Panel::default();
        p.head(format!("percentage-closer filtering, pcf = {}", plan.pcf));
        // The map around the texel, zoomed; the kernel outlined.
        let r = i64::from(plan.pcf);
        let around = r + 4;
        let side = (2 * around + 1) as f32;
        let cell = (AREA.2.min(AREA.3) / side).min(96.0).floor();
        let (u0, v0) = lk.at.map_or((0, 0), |a| (a.u, a.v));
        let ox = AREA.0 + (AREA.2 - cell * side) / 2.0;
        let oy = AREA.1 + (AREA.3 - cell * side) / 2.0;
        let n = i64::from(map.size);
        if lk.at.is_some() {
            // Contrast stretched over the neighbourhood, so nearby depths differ.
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
                    let (cx, cy) = (
                        ox + (dx + around) as f32 * cell,
                        oy + (dy + around) as f32 * cell,
                    );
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
        let mut lit = 0;
        let side_k = 2 * r + 1;
        for (k, &(tx, ty, occ, ok)) in lk.kernel.iter().enumerate() {
            let (dx, dy) = (k as i64 % side_k - r, k as i64 / side_k - r);
            let (cx, cy) = (
                ox + (dx + around) as f32 * cell,
                oy + (dy + around) as f32 * cell,
            );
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
        p.dim(format!(
            "the map around texel ({u0}, {v0}), its contrast stretched (dark near the light); outlined: the texels compared, green lit, red shadowed"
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
                "this is emitter {e_index}'s; the mask is the mean over all {} emitters",
                plan.emitters.len()
            ));
        }
        p.push(
            format!(
                "the frame's mask at ({px}, {py}): {}",
                num(f64::from(mask.mask[i]))
            ),
            [RULE[0], RULE[1], RULE[2]],
        );
        push(c, p, 3500, &title);
    }
    // The mask.
    {
        let title = format!("light {index}'s mask");
        let mut c = draw::frame(&title)?;
        let m = mask.mask_image(w, h);
        let rgb = image::RgbImage::from_fn(w, h, |x, y| {
            let v = m.get_pixel(x, y).0[0];
            image::Rgb([v, v, v])
        });
        let (ix, iy, k) = draw::draw_image(&mut c, &rgb, big)?;
        marker(
            &mut c,
            ix + (px as f32 + 0.5) * k,
            iy + (py as f32 + 0.5) * k,
            (k * 2.0).max(6.0),
        );
        let mut p = Panel::default();
        p.head("the mask");
        p.text("one value per pixel: how much of the light reaches the visible point (white lit, black shadowed or facing away)");
        p.text("the shading adds the light's diffuse and specular terms times the mask: I = base + Σ mask·term");
        if let Some(layers) = &frame.layers {
            if let Some(ll) = layers.lights.iter().find(|l| l.light == index) {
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
        push(c, p, 4000, &title);
    }
    Ok(Explanation { frames: out })
}
