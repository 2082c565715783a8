//! The shadow pass: each shadow-casting light's hidden-surface passes
//! through the same raster stage in depth mode, the per-pixel mask
//! look-ups (module `shadow` does the geometry and filtering), the
//! transparent occluders' transmission, and the resolve of the split
//! shading with the masks.
//!
//! What it does not do: plan the light views (module `shadow_map`).

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;

use crate::clip::ClipVolume;
use crate::parallel;
use crate::scene::Shading;
use crate::shade::{clamp_rgb, ShadeContext};
use crate::shadow_map::{LightView, Located};
use crate::transparency::{Fragment, FragmentLists, ListBuffers, ShadowFragment};
use crate::{shadow_map, transparency};

use super::fill::{raster_stage, Mode, Pass, RasterBuffers, Sinks, Targets, Which};
use super::footprint::{unit_or_less, Footprint};
use super::prepare::Prepared;
use super::vertex::{vertex_stage, Geometry, Verts};
use super::{DepthMap, Frame, LightMask, Renderer, BAND_ROWS};

/// A light's index and the sides of the maps its pass rendered.
type LightSides = (usize, Vec<u32>);

/// Who receives light: the visible opaque point and normal of every
/// pixel, and the transparent fragments with their own points and
/// normals; and, per emitter, N·L at each and which view it is looked up
/// in (reused between emitters and frames).
struct Receivers<'a> {
    points: &'a [Option<DVec3>],
    normal: &'a [[f32; 3]],
    frags: &'a [(DVec3, DVec3)],
    /// Per pixel, N·L (or [`LATER`]); which view is in `by_view`.
    lit: &'a mut Vec<f64>,
    frag_lit: &'a mut Vec<(f64, u8)>,
    /// Per view of the emitter, the fragments looked up in it (N·L > 0
    /// and the view named in `frag_lit`), ascending.
    frags_by_view: &'a mut Vec<Vec<u32>>,
    /// Per view of the emitter, the pixels looked up in it (N·L > 0 and
    /// the view named in `lit`), ascending.
    by_view: &'a mut Vec<Vec<u32>>,
    /// The same per run of rows (one per thread), joined into `by_view`,
    /// with each pixel's view.
    run_lists: &'a mut Vec<RunLists>,
    /// Whether every receiver's normal is unit or shorter, as the
    /// look-ups' reach in module `footprint` assumes.
    unit_normals: bool,
    /// Per pixel, whether the light is surely unshadowed there from every
    /// emitter (`footprint::SureLit`; empty: none is): such pixels are left
    /// out of each emitter's look-ups and get the emitters' weights.
    sure: &'a mut Vec<bool>,
}

/// One light's mask over the pixels and the fragments as it is summed
/// over its emitters and views.
struct MaskSums {
    mask: Vec<f32>,
    light: Light,
    frag_mask: Vec<f32>,
    frag_light: Light,
    depth_maps: Vec<DepthMap>,
    /// One view's look-ups where they are more than a scalar, before
    /// they are added in order.
    got: Vec<(f64, DVec3)>,
}

/// One run of rows' view per pixel and pixels per view (see
/// `Receivers::run_lists`).
type RunLists = (Vec<u8>, Vec<Vec<u32>>);

impl Renderer {
    /// Makes every shadow-casting light's mask: the light's depth passes,
    /// then a look-up per visible pixel, and per transparent fragment of
    /// `lists` (into `scratch.fragment_masks`, in the same order as
    /// `frame.masks`). A light nothing can cast a shadow from (module
    /// `casters`) has no depth pass: its look-ups read an empty map, which
    /// is lit. Each light's time is pushed to `light_ms`, the sides of the
    /// maps it rendered to `light_sides`.
    pub(super) fn shadow_pass(
        &self,
        frame: &mut Frame,
        normal: &[[f32; 3]],
        lists: Option<&FragmentLists<Fragment>>,
        scratch: &mut ShadowScratch,
        (light_ms, light_sides): (&mut Vec<(usize, f64)>, &mut Vec<LightSides>),
    ) {
        let (w, h) = (self.width as usize, self.height as usize);
        let ShadowScratch {
            points,
            lit,
            map,
            verts,
            bins,
            spare_masks,
            by_view,
            run_lists,
            light_lists,
            frags,
            frag_lit,
            frags_by_view,
            sums: kept,
            spare_tints,
            fragment_masks,
            footprint: kept_footprint,
            sure,
        } = scratch;
        self.visible_points(&frame.depth, points);
        self.fragment_receivers(lists, frags);
        lit.resize(w * h, 0.0);
        frag_lit.clear();
        frag_lit.resize(frags.len(), (0.0, 0));
        let mut rx = Receivers {
            points,
            normal,
            frags,
            frag_lit,
            frags_by_view,
            lit,
            by_view,
            run_lists,
            unit_normals: true,
            sure,
        };
        // The previous frame's fragment masks, to be filled again.
        let mut spare_fragment_masks = std::mem::take(fragment_masks);
        for (k, (plan, casting)) in self.shadows.iter().zip(&self.casting).enumerate() {
            let t0 = crate::clock::Instant::now();
            let casts = *casting == super::Casting::Casters;
            let mut mask = spare_masks.pop().unwrap_or_default();
            mask.clear();
            mask.resize(w * h, 0.0);
            let nf = rx.frags.len();
            let (mut light, mut frag_light) = std::mem::take(&mut kept.0);
            let FragmentMask {
                mask: mut frag_mask,
                tint: frag_tint,
            } = spare_fragment_masks.pop().unwrap_or_default();
            frag_mask.clear();
            frag_mask.resize(nf, 0.0);
            // Tinted scenes: Σ weight·(light through) and Σ weight·(RGB
            // through), per pixel and per fragment; the tint is the ratio.
            light.reset(if self.tinted { w * h } else { 0 });
            frag_light.reset(if self.tinted { nf } else { 0 });
            let mut sums = MaskSums {
                mask,
                light,
                frag_mask,
                frag_light,
                depth_maps: Vec::new(),
                got: std::mem::take(&mut kept.1),
            };
            let weight = 1.0 / plan.emitters.len().max(1) as f32;
            self.sure_pixels(k, casts, &mut rx);
            let mut sides = Vec::new();
            for emitter in &plan.emitters {
                self.incidence(emitter, &mut rx);
                let used = views_used(&rx);
                let sized;
                let views = if plan.sized_to_receivers {
                    sized = self.sized_views(emitter, plan.pcf, &rx);
                    &sized
                } else {
                    &emitter.views
                };
                for (vi, view) in views.iter().enumerate() {
                    // A view no receiver is looked up in (a cube face
                    // toward the sky) is left out: its look-ups would add
                    // nothing. Kept when its depth map is asked for.
                    if !self.keep_depth && used & (1u64 << vi) == 0 {
                        continue;
                    }
                    // Where the map matters, when only the plain look-ups
                    // read it (module `footprint`).
                    let lean = casts && rx.unit_normals;
                    let footprint = self.view_footprint(k, lean, view, kept_footprint);
                    let deep = if casts {
                        sides.push(view.size);
                        depth_pass(
                            &self.objects,
                            view,
                            self.threads,
                            (self.transparent, footprint),
                            (map, verts, bins, light_lists),
                        )
                    } else {
                        map.clear(); // empty: every look-up is lit
                        None
                    };
                    let at = ViewLookup {
                        plan,
                        emitter,
                        view,
                        index: vi,
                        map,
                        deep: deep.as_ref().filter(|d| !d.is_empty()),
                        weight,
                        footprint,
                    };
                    self.look_up_view(&at, &rx, &mut sums);
                    if let Some(lists) = deep {
                        light_lists.recycle(lists); // for the next view's pass
                    }
                }
            }
            add_sure(
                &mut sums.mask,
                rx.sure,
                weight,
                plan.emitters.len(),
                self.threads,
            );
            let tint = sums.light.tint(spare_tints.pop().unwrap_or_default());
            frame.masks.push(LightMask {
                light: plan.light,
                mask: sums.mask,
                depth_maps: sums.depth_maps,
                tint,
            });
            fragment_masks.push(FragmentMask {
                mask: sums.frag_mask,
                tint: sums.frag_light.tint(frag_tint),
            });
            *kept = ((sums.light, sums.frag_light), sums.got);
            light_ms.push((plan.light, t0.elapsed().as_secs_f64() * 1e3));
            light_sides.push((plan.light, sides));
        }
    }

    /// Light `k`'s footprint in `view`, made in `kept`, where `lean` (the
    /// light casts and its receivers' normals are unit) and what the
    /// footprint leaves out is never read: no kept depth maps, no negative
    /// bias.
    fn view_footprint<'f>(
        &self,
        k: usize,
        lean: bool,
        view: &LightView,
        kept: &'f mut Footprint,
    ) -> Option<&'f Footprint> {
        let plan = &self.shadows[k];
        let apply = lean && self.footprints_apply(plan);
        let pairs = self.pairs.get(k)?.as_ref().filter(|_| apply)?;
        kept.fit(view, pairs, &self.boxes, plan.pcf);
        Some(kept)
    }

    /// Whether what module `footprint` leaves out of light `plan`'s maps
    /// is never read: no depth maps kept for display, no negative bias.
    /// (A transparent occluder shadows, in part, only what an opaque one
    /// in its place would: its fragments in front of a receiver make the
    /// same pair, so the footprints hold for its light lists too.)
    fn footprints_apply(&self, plan: &shadow_map::LightPlan) -> bool {
        !self.keep_depth && plan.bias.iter().all(|&b| b >= 0.0)
    }

    /// Which pixels light `k` (`casts` or not) surely lights from every
    /// emitter, nothing shadowing them (`footprint::SureLit`), into
    /// `rx.sure`; left empty where the light is not one of several
    /// emitters with a given map size, where the footprints do not apply
    /// (kept depth maps, a negative bias), in a scene with transparent
    /// objects (the sure weights are added to the plain mask alone, not
    /// to the tinted sums), or where a receiver's normal is longer than
    /// unit.
    fn sure_pixels(&self, k: usize, casts: bool, rx: &mut Receivers<'_>) {
        rx.sure.clear();
        let plan = &self.shadows[k];
        let Some(sure_lit) = self.sure_lit.get(k).and_then(Option::as_ref) else {
            return;
        };
        if !casts || self.transparent || !self.footprints_apply(plan) {
            return;
        }
        let w = self.width as usize;
        let (points, normal) = (rx.points, rx.normal);
        let long = AtomicBool::new(false);
        rx.sure.resize(points.len(), false);
        parallel::rows(rx.sure, w, self.threads, |y0, out| {
            for (k, o) in out.iter_mut().enumerate() {
                let i = y0 * w + k;
                let Some(p) = points[i] else { continue };
                let n = DVec3::from(normal[i].map(f64::from));
                if !unit_or_less(n) {
                    long.store(true, Ordering::Relaxed);
                }
                *o = sure_lit.lit(p, n);
            }
        });
        if long.into_inner() {
            rx.sure.clear();
        }
    }

    /// The visible point of every covered pixel (from its 1/w), once, in
    /// parallel rows; `None` on the background.
    fn visible_points(&self, depth: &[f32], points: &mut Vec<Option<DVec3>>) {
        let w = self.width as usize;
        points.resize(w * self.height as usize, None);
        parallel::rows(points, w, self.threads, |y0, out| {
            for (k, p) in out.iter_mut().enumerate() {
                let i = y0 * w + k;
                let q = depth[i];
                *p = (q > 0.0).then(|| self.rays.point(i % w, i / w, q));
            }
        });
    }

    /// The transparent fragments' points and normals, into `out`
    /// (emptied first): they are receivers too.
    fn fragment_receivers(
        &self,
        lists: Option<&FragmentLists<Fragment>>,
        out: &mut Vec<(DVec3, DVec3)>,
    ) {
        let w = self.width as usize;
        out.clear();
        if let Some(l) = lists {
            out.extend(l.fragments().iter().map(|f| {
                let i = f.pixel as usize;
                (
                    self.rays.point(i % w, i / w, f.q),
                    DVec3::from(f.normal.map(f64::from)),
                )
            }));
        }
    }

    /// N·L at each receiver (0 where the emitter cannot light the point)
    /// and which of the emitter's views it is looked up in. A pixel the
    /// emitter surely lights ([`shadow_map::EmitterPlan::lights_surely`])
    /// gets [`LATER`] in place of N·L, which [`exact_ndotl`] computes only
    /// if the pixel is looked up (most are not, module `footprint`).
    fn incidence(&self, emitter: &shadow_map::EmitterPlan, rx: &mut Receivers<'_>) {
        let w = self.width as usize;
        let faces = emitter.faces();
        let lit_at = |p: DVec3, n: DVec3| {
            emitter
                .toward(p)
                .map_or((0.0, 0), |l| (n.dot(l), faces.view_for(p) as u8))
        };
        let sure = &**rx.sure;
        let pixel_at = |p: DVec3, n: DVec3| match emitter.lights_surely(p, n) {
            Some(true) => (LATER, faces.view_for(p) as u8),
            Some(false) => (0.0, 0),
            None => lit_at(p, n),
        };
        let (points, normal) = (rx.points, rx.normal);
        let long = AtomicBool::new(false);
        let nviews = emitter.views.len();
        // Runs of whole rows, one per thread (as `parallel::rows` splits
        // them), each listing its own pixels per view, joined in order.
        let h = self.height as usize;
        let t = self.threads.clamp(1, h.max(1));
        let per = (h.div_ceil(t).max(1) * w).max(1);
        rx.run_lists.resize_with(t, Default::default);
        let mut runs: Vec<_> = rx
            .lit
            .chunks_mut(per)
            .zip(rx.run_lists.iter_mut())
            .enumerate()
            .map(|(r, (out, lists))| (r * per, out, lists))
            .collect();
        parallel::for_each(&mut runs, t, |(start, out, (faces, lists))| {
            faces.clear();
            faces.resize(out.len(), 0);
            let mut longer = false;
            for (k, (o, f)) in out.iter_mut().zip(faces.iter_mut()).enumerate() {
                let i = *start + k;
                if sure.get(i) == Some(&true) {
                    *o = 0.0; // the weights are added apart
                    continue;
                }
                (*o, *f) = points[i].map_or((0.0, 0), |p| {
                    let n = DVec3::from(normal[i].map(f64::from));
                    longer |= !unit_or_less(n);
                    pixel_at(p, n)
                });
            }
            if longer {
                long.store(true, Ordering::Relaxed);
            }
            lists.resize_with(nviews, Vec::new);
            lists.iter_mut().for_each(Vec::clear);
            for (k, (&ndotl, &face)) in out.iter().zip(faces.iter()).enumerate() {
                if ndotl > 0.0 {
                    if let Some(list) = lists.get_mut(usize::from(face)) {
                        list.push((*start + k) as u32);
                    }
                }
            }
        });
        let used = runs.len();
        drop(runs);
        // The fragments' N·L and view in parallel runs (each on its own:
        // the same values on any split), then their per-view lists.
        let frags = rx.frags;
        parallel::rows(rx.frag_lit, 1, self.threads, |k0, out| {
            let mut longer = false;
            for (o, &(p, n)) in out.iter_mut().zip(&frags[k0..]) {
                longer |= !unit_or_less(n);
                *o = lit_at(p, n);
            }
            if longer {
                long.store(true, Ordering::Relaxed);
            }
        });
        rx.unit_normals = !long.into_inner();
        rx.frags_by_view.resize_with(nviews, Vec::new);
        rx.frags_by_view.iter_mut().for_each(Vec::clear);
        for (i, &(ndotl, face)) in rx.frag_lit.iter().enumerate() {
            if ndotl > 0.0 {
                if let Some(list) = rx.frags_by_view.get_mut(usize::from(face)) {
                    list.push(i as u32);
                }
            }
        }
        rx.by_view.resize_with(nviews, Vec::new);
        for (v, list) in rx.by_view.iter_mut().enumerate() {
            list.clear();
            for (_, run) in &rx.run_lists[..used] {
                list.extend_from_slice(&run[v]);
            }
        }
    }

    /// The emitter's views, each rebuilt at the size its receivers need:
    /// [`shadow_map::TEXELS_PER_PIXEL`] texels across the camera pixel's
    /// footprint at every receiver looked up in it (the pixel's world size
    /// at the receiver's depth, 2·tan(fov/2)·depth / height), from
    /// [`shadow_map::RECEIVER_SIZES`]' floor up to the image's
    /// [`shadow_map::receiver_ceiling`].
    /// A view no receiver is looked up in gets the smallest size. The
    /// maximum is taken per row in parallel, then over the rows: exact,
    /// so the same on any number of threads.
    fn sized_views(
        &self,
        emitter: &shadow_map::EmitterPlan,
        pcf: u32,
        rx: &Receivers<'_>,
    ) -> Vec<LightView> {
        const MAX_VIEWS: usize = 6;
        debug_assert!(emitter.views.len() <= MAX_VIEWS);
        let (eye, forward) = (self.rays.eye, self.rays.forward);
        let pixel_at_1 = 2.0 * self.rays.up.length() / f64::from(self.height);
        let need = |p: DVec3, face: u8| -> f64 {
            let footprint = pixel_at_1 * (p - eye).dot(forward) / shadow_map::TEXELS_PER_PIXEL;
            emitter
                .views
                .get(usize::from(face))
                .map_or(0.0, |v| v.size_for(p, footprint))
        };
        let points = rx.points;
        let ceiling = shadow_map::receiver_ceiling(self.width, self.height);
        let mut most = [0.0f64; MAX_VIEWS];
        for (face, list) in rx.by_view.iter().enumerate().take(MAX_VIEWS) {
            // side × texel, as `size_for` multiplies them.
            let ortho = emitter
                .views
                .get(face)
                .filter(|v| v.ortho_far.is_some())
                .map(|v| f64::from(v.size) * v.texel);
            // The largest of a run of the list: in an orthographic view
            // (a texel the same size everywhere) the need falls as the
            // camera depth d grows, each step of its arithmetic rounding
            // monotonically, so the nearest receiver's is the largest:
            // the same bits without a division per receiver (d = +0
            // needs an infinite map, d < 0 or NaN nothing, as `need`
            // gives them).
            let largest = |run: &[u32]| -> f64 {
                let Some(size_texel) = ortho else {
                    let mut m = 0.0f64;
                    for &i in run {
                        if let Some(p) = points[i as usize] {
                            m = m.max(need(p, face as u8));
                        }
                    }
                    return m;
                };
                let depths = run
                    .iter()
                    .filter_map(|&i| points[i as usize])
                    .map(|p| (p - eye).dot(forward));
                ortho_need(size_texel, pixel_at_1, depths)
            };
            // The largest per chunk of the list in parallel, then over
            // the chunks: exact, whatever the split.
            let mut chunks = vec![0.0f64; self.threads.clamp(1, list.len().max(1))];
            let per = list.len().div_ceil(chunks.len()).max(1);
            parallel::rows(&mut chunks, 1, self.threads, |c0, out| {
                for (k, m) in out.iter_mut().enumerate() {
                    let start = ((c0 + k) * per).min(list.len());
                    let end = (start + per).min(list.len());
                    *m = largest(&list[start..end]);
                }
            });
            most[face] = chunks.iter().copied().fold(0.0, f64::max);
        }
        for (&(ndotl, face), &(p, _)) in rx.frag_lit.iter().zip(rx.frags) {
            if ndotl > 0.0 {
                let f = usize::from(face) % MAX_VIEWS;
                most[f] = most[f].max(need(p, face));
            }
        }
        emitter
            .views
            .iter()
            .zip(most)
            .map(|(v, m)| v.resized(LightView::receiver_size(m, ceiling), pcf))
            .collect()
    }

    /// One view's look-ups, added with the emitter's weight to the light's
    /// sums: every pixel and fragment whose point this view covers.
    fn look_up_view(&self, at: &ViewLookup<'_>, rx: &Receivers<'_>, sums: &mut MaskSums) {
        let (plan, view, vi, map) = (at.plan, at.view, at.index, at.map);
        // Light through a receiver located in the map: the scalar and the
        // RGB fraction.
        let through = |located: &Located| -> (f64, DVec3) {
            match at.deep {
                Some(deep) => view.transmission_tiled_at(map, located, plan.pcf, |t, d, b| {
                    transparency::transmittance(deep, &self.optics, view, t, d, b)
                }),
                None => {
                    let v = f64::from(view.visibility_tiled_at(map, located, plan.pcf));
                    (v, DVec3::splat(v))
                }
            }
        };
        // An empty map (no depth pass: nothing casts) is lit everywhere,
        // as the kernel finds a map nothing was drawn into: k/k = 1. So is
        // a receiver whose look-up lands outside the footprint (every
        // texel it would read lets all the light through, module
        // `footprint`).
        let look = |p: DVec3, n: DVec3, ndotl: f64| -> (f64, DVec3) {
            if map.is_empty() {
                return (1.0, DVec3::ONE);
            }
            match view.locate(p, n, ndotl, plan.pcf, plan.bias) {
                Some(l) if at.footprint.is_none_or(|f| f.reads(l.texel())) => through(&l),
                _ => (1.0, DVec3::ONE),
            }
        };
        let (points, lit) = (rx.points, &**rx.lit);
        let normal = |i: usize| DVec3::from(rx.normal[i].map(f64::from));
        let ndotl = |i: usize| exact_ndotl(at.emitter, lit[i], points[i], normal(i));
        let point = |i: usize| points[i].unwrap_or(DVec3::ZERO);
        // Four pixels located side by side (`LightView::project4`: the same
        // results as one at a time); `None` where the pixel is lit without
        // reading the map (as in `look`).
        let located4 = |idx: [usize; 4]| -> [Option<Located>; 4] {
            if map.is_empty() {
                return [None; 4];
            }
            let (p, n) = (idx.map(point), idx.map(normal));
            let projected = view.project4((&p, &n));
            let read = match at.footprint {
                None => [true; 4],
                Some(f) => {
                    let texels = projected.texels();
                    let read = texels.map(|t| t.is_some_and(|t| f.reads(t)));
                    if read == [false; 4] {
                        return [None; 4];
                    }
                    read
                }
            };
            let located = view.locate_projected4(&projected, idx.map(ndotl), plan.pcf, plan.bias);
            std::array::from_fn(|k| located[k].filter(|_| read[k]))
        };
        // Whether every pixel of a strip is lit without its own test: no
        // look-up from the box of their points reads the footprint.
        let all_lit = |strip: &[u32]| -> bool {
            let Some(f) = at.footprint.filter(|_| strip.len() >= MIN_STRIP) else {
                return false;
            };
            let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            for &i in strip {
                let p = point(i as usize);
                if !p.is_finite() {
                    return false;
                }
                (lo, hi) = (lo.min(p), hi.max(p));
            }
            !f.may_read_from(view, (lo, hi))
        };
        // The pixels looked up in this view, ascending; each value is
        // computed in parallel chunks of the list, then added in order.
        let list: &[u32] = rx.by_view.get(vi).map_or(&[], Vec::as_slice);
        if at.deep.is_none() && !self.tinted {
            // Nothing transparent in this view: the plain masks, each run
            // of the (ascending) list adding into its own part of the mask.
            let weight = at.weight;
            let mut parts = mask_parts(&mut sums.mask, list, self.threads);
            let four = |idx: [usize; 4]| -> [f32; 4] {
                located4(idx)
                    .map(|l| l.map_or(1.0, |l| view.visibility_tiled_at(map, &l, plan.pcf)))
            };
            parallel::for_each(&mut parts, self.threads, |(run, mask, first)| {
                by_strips(run, (1.0, &all_lit, &four), |strip, v| {
                    for (&i, v) in strip.iter().zip(v) {
                        mask[i as usize - *first] += weight * v;
                    }
                });
            });
        } else {
            let got = &mut sums.got;
            got.clear();
            got.resize(list.len(), (0.0f64, DVec3::ZERO));
            let four = |idx: [usize; 4]| -> [(f64, DVec3); 4] {
                located4(idx).map(|l| l.map_or((1.0, DVec3::ONE), |l| through(&l)))
            };
            parallel::rows(got, 1, self.threads, |k0, out| {
                let mut at = 0;
                let lit = (1.0, DVec3::ONE);
                by_strips(
                    &list[k0..k0 + out.len()],
                    (lit, &all_lit, &four),
                    |strip, v| {
                        out[at..at + strip.len()].copy_from_slice(v);
                        at += strip.len();
                    },
                );
            });
            sums.light.add_at(&mut sums.mask, list, got, at.weight);
        }
        // The fragments looked up in this view, ascending, as the pixels.
        let list: &[u32] = rx.frags_by_view.get(vi).map_or(&[], Vec::as_slice);
        if !list.is_empty() {
            let got = &mut sums.got;
            got.clear();
            got.resize(list.len(), (0.0f64, DVec3::ZERO));
            let each = |start: usize, out: &mut [(f64, DVec3)]| {
                for (&i, g) in list[start..].iter().zip(out.iter_mut()) {
                    let (p, n) = rx.frags[i as usize];
                    *g = look(p, n, rx.frag_lit[i as usize].0);
                }
            };
            parallel::rows(got, 1, self.threads, each);
            sums.frag_light
                .add_at(&mut sums.frag_mask, list, got, at.weight);
        }
        if self.keep_depth {
            let empty = vec![
                0.0;
                if map.is_empty() {
                    (view.size as usize).pow(2)
                } else {
                    0
                }
            ];
            let map = if map.is_empty() { &empty } else { map };
            sums.depth_maps.push(display_depth(view, map));
        }
    }

    /// colour = clamp(base + Σ mask · tint · term) per pixel, in parallel
    /// rows (each pixel on its own: the same bits on any split).
    pub(super) fn resolve(&self, frame: &mut Frame, terms: &[Vec<[f32; 3]>]) {
        let (depth, masks) = (&frame.depth, &frame.masks);
        let w = self.width as usize;
        parallel::rows(&mut frame.color, w, self.threads, |y0, out| {
            for (k, c) in out.iter_mut().enumerate() {
                let i = y0 * w + k;
                if depth[i] <= 0.0 {
                    continue;
                }
                let mut sum = DVec3::from(c.map(f64::from));
                for (m, t) in masks.iter().zip(terms) {
                    let term = DVec3::from(t[i].map(f64::from)) * f64::from(m.mask[i]);
                    sum += match m.tint.get(i) {
                        Some(tint) => term * DVec3::from(tint.map(f64::from)),
                        None => term,
                    };
                }
                *c = clamp_rgb(sum);
            }
        });
    }
}

/// What one view's look-ups need: the light's plan, the view, its index
/// among the emitter's views, its depth map and transparent occluders'
/// lists, and the emitter's weight.
struct ViewLookup<'a> {
    plan: &'a shadow_map::LightPlan,
    emitter: &'a shadow_map::EmitterPlan,
    view: &'a LightView,
    index: usize,
    map: &'a [f32],
    deep: Option<&'a FragmentLists<ShadowFragment>>,
    weight: f32,
    /// Where the map may shadow (module `footprint`): a look-up outside
    /// is lit without reading it. `None`: read everywhere.
    footprint: Option<&'a Footprint>,
}

/// Adds each of `emitters` emitters' `weight` in turn to the mask of every
/// pixel marked `sure` (as each emitter's look-up, finding it lit, would
/// have added it), in parallel rows.
fn add_sure(mask: &mut [f32], sure: &[bool], weight: f32, emitters: usize, threads: usize) {
    if sure.is_empty() {
        return;
    }
    const RUN: usize = 1 << 12;
    parallel::rows(mask, RUN, threads, |row, out| {
        for (m, &s) in out.iter_mut().zip(&sure[row * RUN..]) {
            if s {
                for _ in 0..emitters {
                    *m += weight;
                }
            }
        }
    });
}

/// In place of N·L in the receivers' incidence: the emitter surely lights
/// the pixel, N·L to be computed where it is looked up.
const LATER: f64 = f64::INFINITY;

/// N·L of a pixel from its `incidence` entry `value` ([`LATER`]: computed
/// now, as `incidence` would have; N·L itself is finite), for the point
/// `p` and normal `n`.
#[inline]
fn exact_ndotl(emitter: &shadow_map::EmitterPlan, value: f64, p: Option<DVec3>, n: DVec3) -> f64 {
    match p {
        Some(p) if value == LATER => emitter.toward(p).map_or(0.0, |l| n.dot(l)),
        _ => value,
    }
}

/// The largest texel count an orthographic view needs over receivers at
/// camera depths `depths`, a view of `size_texel` = side × texel (≥ 0):
/// the largest `size_texel / footprint(d)`, footprint(d) = `pixel_at_1` ·
/// d / [`shadow_map::TEXELS_PER_PIXEL`], bit for bit, starting from 0 and
/// skipping NaN as `f64::max` does. Each step of footprint(d) rounds
/// monotonically, so the need falls as d grows and the nearest depth of
/// those at or above +0 has the largest; d < 0, −0 and NaN give a need
/// below 0 or NaN, which the maximum skips.
fn ortho_need(size_texel: f64, pixel_at_1: f64, depths: impl Iterator<Item = f64>) -> f64 {
    let mut nearest = f64::INFINITY;
    for d in depths {
        if d > 0.0 || (d == 0.0 && d.is_sign_positive()) {
            nearest = nearest.min(d);
        }
    }
    if nearest == f64::INFINITY {
        return 0.0; // no receiver at or beyond the eye
    }
    0.0f64.max(size_texel / (pixel_at_1 * nearest / shadow_map::TEXELS_PER_PIXEL))
}

/// One shadow-casting light's mask and tint over the transparent
/// fragments (in the order of their lists).
#[derive(Default)]
pub(super) struct FragmentMask {
    pub(super) mask: Vec<f32>,
    /// Empty when the scene has no tinted transparency.
    pub(super) tint: Vec<[f32; 3]>,
}

/// Whether every pixel of a strip is lit without its own look-up.
type AllLit<'a> = dyn Fn(&[u32]) -> bool + 'a;

/// Four pixels' look-ups.
type Four<'a, T> = dyn Fn([usize; 4]) -> [T; 4] + 'a;

/// Pixels are tested for the footprint a strip of this many of a row at a
/// time (`Footprint::may_read_from`) before one by one.
const STRIP: usize = 64;

/// Strips with fewer pixels looked up than this are tested one by one.
const MIN_STRIP: usize = 8;

/// The look-ups of the pixels of `run` (ascending), handed to `put` strip
/// by strip (the pixels of a run within one [`STRIP`] of the image, with
/// their values): `lit` for every pixel of a strip `all_lit` clears, else
/// `four`'s, four pixels at a time (the rest one at a time as the first
/// lane of four: each lane's value is its own pixel's alone).
fn by_strips<T: Copy + Default>(
    run: &[u32],
    (lit, all_lit, four): (T, &AllLit<'_>, &Four<'_, T>),
    mut put: impl FnMut(&[u32], &[T]),
) {
    let mut values = [T::default(); STRIP];
    let mut rest = run;
    while let Some(&first) = rest.first() {
        let key = first as usize / STRIP;
        let n = rest
            .iter()
            .take_while(|&&i| i as usize / STRIP == key)
            .count();
        let (strip, tail) = rest.split_at(n);
        let v = &mut values[..n];
        if all_lit(strip) {
            v.fill(lit);
        } else {
            let mut quads = strip.chunks_exact(4);
            let mut k = 0;
            for q in quads.by_ref() {
                v[k..k + 4].copy_from_slice(&four([q[0], q[1], q[2], q[3]].map(|i| i as usize)));
                k += 4;
            }
            for &i in quads.remainder() {
                v[k] = four([i as usize; 4])[0];
                k += 1;
            }
        }
        put(strip, v);
        rest = tail;
    }
}

/// `list` (ascending pixel indices) split into up to `threads` runs, each
/// with the part of `mask` its pixels fall in and that part's first index.
fn mask_parts<'a>(
    mask: &'a mut [f32],
    list: &'a [u32],
    threads: usize,
) -> Vec<(&'a [u32], &'a mut [f32], usize)> {
    let per = list.len().div_ceil(threads.max(1)).max(1);
    let mut parts = Vec::new();
    let (mut rest, mut first) = (mask, 0usize);
    for run in list.chunks(per) {
        // This run's pixels lie in [first, end); the next run's after.
        let end = run.last().map_or(first, |&i| i as usize + 1);
        let (mine, tail) = std::mem::take(&mut rest).split_at_mut(end - first);
        parts.push((run, mine, first));
        (rest, first) = (tail, end);
    }
    parts
}

/// The emitter's views some receiver (pixel or fragment) is looked up
/// in, as bits: those where N·L > 0 named the view (see `incidence`).
fn views_used(rx: &Receivers<'_>) -> u64 {
    // From the per-view lists (no second scan of `lit` or `frag_lit`).
    let mut used = 0u64;
    for lists in [&*rx.by_view, &*rx.frags_by_view] {
        for (face, list) in lists.iter().enumerate().take(64) {
            if !list.is_empty() {
                used |= 1u64 << face;
            }
        }
    }
    used
}

/// Σ weight·(scalar) and Σ weight·(RGB) per receiver. Empty otherwise.
#[derive(Default)]
pub(super) struct Light {
    pub(super) plain: Vec<f64>,
    pub(super) rgb: Vec<DVec3>,
}

impl Light {
    /// Zero sums for `n` receivers, in the buffers it has.
    pub(super) fn reset(&mut self, n: usize) {
        self.plain.clear();
        self.plain.resize(n, 0.0);
        self.rgb.clear();
        self.rgb.resize(n, DVec3::ZERO);
    }

    /// Adds one view's look-ups `got` of the receivers `at` with `weight`
    /// to `mask` (rounded as the plain masks are) and, when tinted, to the
    /// sums. The others' look-ups would add +0, which changes no sum
    /// (each starts at +0 and only grows).
    pub(super) fn add_at(
        &mut self,
        mask: &mut [f32],
        at: &[u32],
        got: &[(f64, DVec3)],
        weight: f32,
    ) {
        let w64 = f64::from(weight);
        for (&i, (t, rgb)) in at.iter().zip(got) {
            let i = i as usize;
            mask[i] += weight * (*t as f32);
            if let (Some(p), Some(c)) = (self.plain.get_mut(i), self.rgb.get_mut(i)) {
                *p += w64 * t;
                *c += *rgb * w64;
            }
        }
    }

    /// The tint layer: RGB over scalar (1 where no light got through);
    /// exactly 1 wherever no tinted surface was in the way. In `into`'s
    /// buffer (emptied first).
    pub(super) fn tint(&self, mut into: Vec<[f32; 3]>) -> Vec<[f32; 3]> {
        into.clear();
        into.extend(self.plain.iter().zip(&self.rgb).map(|(p, c)| {
            if *p > 0.0 {
                (*c / *p)
                    .clamp(DVec3::ZERO, DVec3::ONE)
                    .as_vec3()
                    .to_array()
            } else {
                [1.0; 3]
            }
        }));
        into
    }
}

/// The shadow mode's I_reflect of every transparent fragment:
/// clamp(base + Σ mask · tint · term), replacing the stored base.
pub(super) fn resolve_fragments(lists: &mut FragmentLists<Fragment>, masks: &[FragmentMask]) {
    for i in 0..lists.len() {
        let mut sum = DVec3::from(lists.fragments()[i].color.map(f64::from));
        for (m, t) in masks.iter().zip(lists.extra(i)) {
            let term = DVec3::from(t.map(f64::from)) * f64::from(m.mask[i]);
            sum += match m.tint.get(i) {
                Some(tint) => term * DVec3::from(tint.map(f64::from)),
                None => term,
            };
        }
        lists.fragments_mut()[i].color = clamp_rgb(sum);
    }
}

/// A light view's depth map (stored in tiles, as the pass leaves it)
/// row by row, with depths as 0 (near) .. 1 (far or empty).
pub(super) fn display_depth(view: &LightView, map: &[f32]) -> DepthMap {
    let map = &shadow_map::untiled(map, view.size as usize)[..];
    let depth = map
        .iter()
        .map(|&q| {
            if q <= 0.0 {
                return 1.0;
            }
            let d = match view.ortho_far {
                Some(far) => (2.0 - f64::from(q)) * far,
                None => 1.0 / f64::from(q),
            };
            ((d - view.near) / (view.far - view.near)).clamp(0.0, 1.0) as f32
        })
        .collect();
    DepthMap {
        view: view.clone(),
        q: map.to_vec(),
        size: view.size,
        depth,
    }
}

/// A light's hidden-surface pass: the scene rasterized from `view` into a
/// depth map with the camera pass's rasterizer (depth only, both faces),
/// left stored in tiles (`shadow_map::tiled_index`).
/// With `transparent` objects in the scene, only the opaque ones are
/// written to the map; the transparent ones' fragments in front of it are
/// returned as per-texel lists.
pub(super) fn depth_pass(
    objects: &[Prepared],
    view: &LightView,
    threads: usize,
    (transparent, limits): (bool, Option<&Footprint>),
    (map, verts, bins, lists): (
        &mut Vec<f32>,
        &mut Vec<Verts>,
        &mut RasterBuffers,
        &mut ListBuffers<ShadowFragment>,
    ),
) -> Option<FragmentLists<ShadowFragment>> {
    let size = view.size;
    let mut vol = ClipVolume::new(view.near, view.far, size, size);
    vol.ortho = view.ortho_far.is_some();
    let geo = Geometry {
        vol,
        half_w: f64::from(size) * 0.5,
        half_h: f64::from(size) * 0.5,
        perspective: true,
        ortho_far: view.ortho_far,
    };
    let ctx = ShadeContext::new(Vec::new(), DVec3::ZERO, Shading::Flat, Vec::new(), 0);
    verts.resize_with(objects.len(), Verts::default);
    for (o, v) in objects.iter().zip(verts.iter_mut()) {
        vertex_stage(o, 0, &view.matrix, &geo, threads, v);
    }
    // Cleared band by band by the raster stage. A map larger than any
    // before is allocated zeroed (fresh pages the system maps on first
    // touch) rather than written: the bands the footprints leave out are
    // then never touched at all.
    let texels = size as usize * size as usize;
    if map.capacity() < texels {
        *map = vec![0.0; texels];
    } else {
        map.resize(texels, 0.0);
    }
    raster_stage(
        &Pass {
            objects,
            verts,
            ctx: &ctx,
            geo: &geo,
            threads,
            size: (size, size),
            mode: Mode::Depth,
            which: if transparent {
                Which::Opaque
            } else {
                Which::All
            },
            background: [0.0; 3],
            // Tiled by the last pass: the transparent fragments' pass
            // reads the map row by row.
            tile_depth: !transparent,
            limits,
        },
        Targets {
            color: &mut [],
            depth: map,
            normal: &mut [],
            terms: Vec::new(),
        },
        Sinks::None,
        bins,
    );
    if !transparent {
        return None;
    }
    let band_px = BAND_ROWS as usize * size as usize;
    let nbands = (size as usize).div_ceil(BAND_ROWS as usize);
    let bands = lists.bands(nbands, band_px, 0);
    raster_stage(
        &Pass {
            objects,
            verts,
            ctx: &ctx,
            geo: &geo,
            threads,
            size: (size, size),
            mode: Mode::DepthFragments,
            which: Which::Transparent,
            background: [0.0; 3],
            tile_depth: true,
            // The same bands as the opaque pass: a band it left out holds
            // no depth to test the fragments against, and is never read.
            limits,
        },
        Targets {
            color: &mut [],
            depth: map,
            normal: &mut [],
            terms: Vec::new(),
        },
        Sinks::Light(bands),
        bins,
    );
    Some(lists.finish((size as usize, size as usize), threads))
}

/// Buffers of the shadow pass kept between frames (in the renderer's
/// scratch), so that a frame does not fault in fresh pages for them: the
/// visible points, N·L and view per pixel, one light view's depth map
/// and its pass's vertices, bins and transparent fragments' lists, and the
/// masks' buffers.
#[derive(Default)]
pub(super) struct ShadowScratch {
    points: Vec<Option<DVec3>>,
    lit: Vec<f64>,
    map: Vec<f32>,
    verts: Vec<Verts>,
    bins: RasterBuffers,
    /// The previous frame's mask buffers, to be filled again.
    pub(super) spare_masks: Vec<Vec<f32>>,
    by_view: Vec<Vec<u32>>,
    run_lists: Vec<RunLists>,
    light_lists: ListBuffers<ShadowFragment>,
    /// The transparent fragments as receivers: point and normal, N·L and
    /// view.
    frags: Vec<(DVec3, DVec3)>,
    frag_lit: Vec<(f64, u8)>,
    frags_by_view: Vec<Vec<u32>>,
    /// A light's tinted sums (pixels, fragments) and one view's look-ups.
    sums: ((Light, Light), Vec<(f64, DVec3)>),
    /// The previous frame's tint layers, to be filled again.
    pub(super) spare_tints: Vec<Vec<[f32; 3]>>,
    /// Per shadow-casting light, its mask over the transparent fragments.
    pub(super) fragment_masks: Vec<FragmentMask>,
    /// One view's footprint, refilled view after view.
    footprint: Footprint,
    /// Per pixel, whether the light being looked up surely lights it.
    sure: Vec<bool>,
}

/// The world-space bounds of every object's vertices.
pub(super) fn world_bounds(objects: &[Prepared]) -> shadow_map::Bounds {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for o in objects {
        for p in &o.mesh.positions {
            let w = o.model.transform_point3(*p);
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    if lo.x > hi.x {
        (DVec3::ZERO, DVec3::ZERO)
    } else {
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The need as the sizing computed it before: per receiver, then the
    /// largest.
    fn each(size_texel: f64, pixel_at_1: f64, depths: &[f64]) -> f64 {
        depths.iter().fold(0.0f64, |m, &d| {
            let footprint = pixel_at_1 * d / shadow_map::TEXELS_PER_PIXEL;
            m.max(size_texel / footprint)
        })
    }

    fn depth() -> impl Strategy<Value = f64> {
        prop_oneof![
            0.0f64..1e-300,
            1e-3f64..1e3,
            1e300f64..f64::MAX,
            Just(0.0),
            Just(-0.0),
            Just(-1.0),
            Just(f64::NAN),
            Just(f64::MIN_POSITIVE / 4.0),
        ]
    }

    proptest! {
        #[test]
        fn the_nearest_receivers_need_is_the_largest(
            size_texel in prop_oneof![1e-6f64..1e6, Just(0.0), Just(f64::MAX)],
            pixel_at_1 in 1e-9f64..10.0,
            depths in proptest::collection::vec(depth(), 0..40),
        ) {
            let fast = ortho_need(size_texel, pixel_at_1, depths.iter().copied());
            let slow = each(size_texel, pixel_at_1, &depths);
            prop_assert!(
                fast.to_bits() == slow.to_bits() || (fast.is_nan() && slow.is_nan()),
                "{fast} against {slow}"
            );
        }
    }
}
