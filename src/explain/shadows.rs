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
//!
//! This file resolves what to look up (the light, the pixel, the emitter
//! and view it uses) and computes the look-up; the frames are made by
//! module `steps`, one function each. It renders nothing itself: the
//! frame and its maps are the renderer's.

mod steps;

use glam::DVec3;

use super::frames::Frames;
use super::Explanation;
use crate::camera::Rays;
use crate::error::{Error, Location, Result};
use crate::overlay::scene_bounds;
use crate::render::{DepthMap, Frame, LightMask, Renderer};
use crate::scene::{Light, Scene};
use crate::shadow_map::{self, EmitterPlan, LightPlan, LightView};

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
    (p, n): (DVec3, DVec3),
    ndotl: f64,
    pcf: u32,
    bias: [f64; 2],
) -> (Option<shadow_map::Located>, Vec<Texel>) {
    let Some(at) = view.locate(p, n, ndotl, pcf, bias) else {
        return (None, Vec::new());
    };
    let n = i64::from(view.size);
    let r = i64::from(pcf);
    let mut kernel = Vec::new();
    for dy in -r..=r {
        let ty = (at.v + dy).clamp(0, n - 1);
        for dx in -r..=r {
            let tx = (at.u + dx).clamp(0, n - 1);
            let q = map.q[(ty * n + tx) as usize];
            kernel.push((tx, ty, view.distance(q), at.lit(q)));
        }
    }
    (Some(at), kernel)
}

/// Explains the shadow look-up of one camera pixel. `name` labels the
/// scene. At least five frames.
pub fn explain_shadows(scene: &Scene, probe: &ShadowProbe, name: &str) -> Result<Explanation> {
    scene.validate()?;
    let one = super::story::one_sample(scene);
    let scene: &Scene = &one;
    let index = light_index(scene, probe)?;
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
    let bounds = scene_bounds(scene).unwrap_or((DVec3::ZERO, DVec3::ZERO));
    let plan = shadow_map::plan(light, index, &scene.camera, (w, h), bounds).ok_or_else(|| {
        Error::input(
            Location::default().field("--light"),
            format!("light {index} shadows nothing the camera sees"),
        )
    })?;
    let x = Shown::new(&Resolved {
        scene,
        name,
        index,
        frame: &frame,
        mask,
        plan: &plan,
        pixel: (px, py),
    });
    let mut out = Frames::new();
    x.camera_frame(&mut out)?;
    x.depth_pass_frame(&mut out)?;
    x.band_frames(&mut out)?;
    x.visible_point_frame(&mut out)?;
    let Some(lk) = &x.lookup else {
        x.nothing_to_look_up(&mut out)?;
        return Ok(out.finish());
    };
    x.light_view_frame(&mut out, lk)?;
    x.lookup_frame(&mut out, lk)?;
    x.mask_frame(&mut out)?;
    Ok(out.finish())
}

/// The light asked for, or the first that casts shadows.
fn light_index(scene: &Scene, probe: &ShadowProbe) -> Result<usize> {
    Ok(match probe.light {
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
    })
}

/// What the probe was resolved to: the light, the rendered frame (with
/// its maps and layers), the light's mask and plan, and the pixel.
struct Resolved<'a> {
    scene: &'a Scene,
    name: &'a str,
    index: usize,
    frame: &'a Frame,
    mask: &'a LightMask,
    plan: &'a LightPlan,
    pixel: (u32, u32),
}

/// Everything the frames show.
struct Shown<'a> {
    name: &'a str,
    /// The light's index, and the light.
    index: usize,
    light: &'a Light,
    frame: &'a Frame,
    mask: &'a LightMask,
    plan: &'a LightPlan,
    /// The camera pixel, and its index in the image.
    px: u32,
    py: u32,
    i: usize,
    /// The pixel's 1/w (0: nothing drawn there).
    q: f32,
    /// The emitter shown, by index.
    e_index: usize,
    emitter: &'a EmitterPlan,
    /// The look-up, unless the pixel is background.
    lookup: Option<Lookup>,
    /// The view shown, by index among the emitter's, and its map.
    view_k: usize,
    view: &'a LightView,
    map: &'a DepthMap,
    /// The map as a grey image, and the finished frame.
    map_img: image::RgbImage,
    shot: image::RgbImage,
}

impl<'a> Shown<'a> {
    fn new(r: &Resolved<'a>) -> Shown<'a> {
        let (frame, plan) = (r.frame, r.plan);
        let (px, py) = r.pixel;
        let (w, h) = (frame.width, frame.height);
        let i = (py * w + px) as usize;
        let rays = Rays::new(&r.scene.camera, w, h);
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
        let maps: Vec<&DepthMap> = r
            .mask
            .depth_maps
            .iter()
            .skip(offset)
            .take(emitter.views.len())
            .collect();
        let lookup = (q > 0.0).then(|| {
            let p = rays.point(px as usize, py as usize, q);
            let n = DVec3::from(normals.map(f64::from));
            Lookup::at(emitter, &maps, plan, p, n)
        });
        let view_k = lookup.as_ref().map_or(0, |l| l.view);
        let map = maps[view_k];
        let map_img = image::RgbImage::from_fn(map.size, map.size, |x, y| {
            let v = crate::to_byte(map.depth[(y * map.size + x) as usize]);
            image::Rgb([v, v, v])
        });
        Shown {
            name: r.name,
            index: r.index,
            light: &r.scene.lights[r.index],
            frame,
            mask: r.mask,
            plan,
            px,
            py,
            i,
            q,
            e_index,
            emitter,
            lookup,
            view_k,
            view: &maps[view_k].view,
            map,
            map_img,
            shot: frame.to_rgb8(),
        }
    }
}

impl Lookup {
    /// The look-up of the visible point `p` with normal `n` in the
    /// emitter's view that holds it (`maps`: the emitter's maps, by view).
    fn at(
        emitter: &EmitterPlan,
        maps: &[&DepthMap],
        plan: &LightPlan,
        p: DVec3,
        n: DVec3,
    ) -> Lookup {
        let l = emitter.toward(p);
        let ndotl = l.map_or(0.0, |l| n.dot(l));
        let view = emitter.view_for(p);
        let (at, kernel) = if ndotl > 0.0 {
            look(
                &maps[view].view,
                maps[view],
                (p, n),
                ndotl,
                plan.pcf,
                plan.bias,
            )
        } else {
            (None, Vec::new())
        };
        let visibility = if ndotl > 0.0 {
            maps[view]
                .view
                .visibility(&maps[view].q, (p, n), ndotl, plan.pcf, plan.bias)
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
    }
}
