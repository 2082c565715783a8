//! The screen-space composite: per transparent fragment, which surface its
//! transmitted ray sees (a fragment behind it, an opaque pixel, the
//! object's own back face and then beyond, or nothing at total internal
//! reflection), found by marching the projected ray across the image; then
//! I = (1 − k_t)·I_reflect + k_t·I_trans per fragment, back to front, and
//! each pixel shows its nearest fragment.
//!
//! What it does not do: build the lists (module `lists`) or evaluate the
//! reflected part (the renderer's shading does).

use std::cmp::Ordering;

use glam::DVec3;

use super::lists::{Fragment, FragmentLists, Listed};
use super::optics::{blend, refract, Optics, Refraction};
use crate::camera::Rays;

use crate::parallel;

/// The most pixels a marched ray moves on the screen in one step.
const MAX_STEP_PIXELS: f64 = 16.0;

/// Fragments per run of [`Composite::sources`]'s partition between
/// threads: a few rows of a sphere's fragments at 1080p, long enough
/// that a run's lists stay in cache, short enough that the runs dealt
/// to each thread sample the whole image.
const SOURCE_RUN: usize = 1024;

/// What a transmitted ray sees: a fragment, an opaque pixel, or nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Seen {
    /// Nothing: total internal reflection (the reflected part takes the
    /// weight).
    Reflect,
    /// The opaque colour (or background) of a pixel.
    Opaque(usize),
    /// A fragment's composite (global index), strictly after the one
    /// looking.
    Fragment(usize),
}

/// What a fragment's I_trans is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Source {
    /// What its transmitted ray sees.
    Seen(Seen),
    /// Its ray leaves the object through the object's own back face
    /// fragment `.0` (global index), refracted there, and then sees `.1`:
    /// I_trans = (1 − k_t)·I_reflect(.0) + k_t·I(.1).
    Exit(usize, Seen),
}

/// The buffers of [`Composite::apply`]'s walk, kept between frames: each
/// fragment's composite and whether it is done, and the walk's stack;
/// [`Composite::sources`] borrows them before the walk, with the sources
/// of its last round.
#[derive(Debug, Default)]
pub(crate) struct Walk {
    out: Vec<[f32; 3]>,
    done: Vec<bool>,
    stack: Vec<usize>,
    found: Vec<Source>,
}

/// The camera side: everything the composite reads.
pub(crate) struct Composite<'a> {
    /// The camera's fragments, finished.
    pub lists: &'a FragmentLists<Fragment>,
    /// Per object.
    pub optics: &'a [Optics],
    /// The camera's rays.
    pub rays: &'a Rays,
    /// The camera's far plane: the depth of "behind" over the background.
    pub far: f64,
    /// η of the surrounding medium.
    pub medium_ior: f64,
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Every fragment's (q, surface), in the lists' order
    /// ([`Composite::keys_of`]): what the marches test, eight bytes a
    /// fragment rather than forty, so that a march's probes across the
    /// image read far fewer cache lines.
    pub keys: Vec<(f32, u32)>,
}

impl Composite<'_> {
    /// The (q, surface) of every fragment of `lists`, for
    /// [`Composite::keys`], in `keys`' buffer (emptied first).
    pub fn keys_of(lists: &FragmentLists<Fragment>, mut keys: Vec<(f32, u32)>) -> Vec<(f32, u32)> {
        keys.clear();
        keys.extend(lists.fragments().iter().map(|f| (f.q, f.surface)));
        keys
    }

    /// What the transmitted rays see (see the module docs), `depth` being
    /// the opaque z-buffer, for every fragment [`Composite::apply`] reads:
    /// each pixel's nearest, and every fragment a source found sees, in
    /// rounds until no new one is seen. The others (most back faces of a
    /// solid, whose light the front face's exit carries) are left as
    /// `Seen::Reflect` and never read. Computed once, applied to the
    /// colour (replacing the opaque colour of every pixel with fragments
    /// by the composite) and, for the shading layers, to each layer.
    /// Written into `sources`' buffer.
    pub fn sources(
        &self,
        depth: &[f32],
        threads: usize,
        mut sources: Vec<Source>,
        walk: &mut Walk,
    ) -> Vec<Source> {
        let n = self.lists.len();
        sources.clear();
        sources.resize(n, Source::Seen(Seen::Reflect));
        // The walk's buffers, free until the walk: which fragments' sources
        // are known or due, this round's and what it found.
        let Walk {
            done: known,
            stack: round,
            found,
            ..
        } = walk;
        known.clear();
        known.resize(n, false);
        self.nearest_fragments(round);
        while !round.is_empty() {
            self.sources_of(round, depth, threads, found);
            for (&i, &s) in round.iter().zip(found.iter()) {
                (sources[i], known[i]) = (s, true);
            }
            // The fragments first seen in this round, ascending.
            round.clear();
            for &s in found.iter() {
                if let Source::Seen(Seen::Fragment(g)) | Source::Exit(_, Seen::Fragment(g)) = s {
                    if !known[g] {
                        known[g] = true;
                        round.push(g);
                    }
                }
            }
            round.sort_unstable();
        }
        sources
    }

    /// Checks [`Composite::sources`]' result `lazy` against every
    /// fragment's source: equal wherever computed, and the composite over
    /// the opaque image `color` the same bits with either.
    #[cfg(test)]
    pub fn check_lazy_sources(&self, lazy: &[Source], depth: &[f32], color: &[[f32; 3]]) {
        let all: Vec<Source> = (0..self.lists.len())
            .map(|i| self.source(i, depth))
            .collect();
        let computed = lazy.iter().zip(&all).filter(|(l, a)| l == a).count();
        let (mut a, mut b) = (color.to_vec(), color.to_vec());
        self.apply(lazy, &mut a, |f| f.color, &mut Walk::default());
        self.apply(&all, &mut b, |f| f.color, &mut Walk::default());
        let bits = |c: &[[f32; 3]]| c.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert!(
            bits(&a) == bits(&b),
            "the lazy sources change the composite"
        );
        // Every fragment a pixel shows has its own source.
        let mut shown = Vec::new();
        self.nearest_fragments(&mut shown);
        assert!(shown.iter().all(|&i| lazy[i] == all[i]));
        assert!(computed >= shown.len());
    }

    /// The global index of every pixel's nearest fragment, ascending, into
    /// `out` (emptied first).
    fn nearest_fragments(&self, out: &mut Vec<usize>) {
        let frags = self.lists.fragments();
        out.clear();
        out.extend((0..frags.len()).filter(|&i| nearest_of_pixel(frags, i)));
    }

    /// [`Composite::source`] of each fragment of `which`, in its order,
    /// into `out` (emptied first).
    fn sources_of(&self, which: &[usize], depth: &[f32], threads: usize, out: &mut Vec<Source>) {
        out.clear();
        let threads = threads.clamp(1, which.len().div_ceil(SOURCE_RUN).max(1));
        if threads == 1 {
            out.extend(which.iter().map(|&i| self.source(i, depth)));
            return;
        }
        // Sources are pure per fragment, so any partition gives the same
        // result. Fragments are sorted by pixel and their marches differ in
        // length from one part of an object to another (one half of a
        // sphere may see far across the floor, the other the sky), so
        // equal contiguous halves left one thread with nearly twice the
        // other's work. Runs of SOURCE_RUN fragments are dealt out in
        // turn instead: a fixed partition, balanced wherever the cost
        // varies slowly across the image.
        out.resize(which.len(), Source::Seen(Seen::Reflect));
        let mut per_thread: Vec<Vec<(&[usize], &mut [Source])>> =
            (0..threads).map(|_| Vec::new()).collect();
        for (k, (run, out)) in which
            .chunks(SOURCE_RUN)
            .zip(out.chunks_mut(SOURCE_RUN))
            .enumerate()
        {
            per_thread[k % threads].push((run, out));
        }
        parallel::map_threads(per_thread, |runs| {
            for (run, out) in runs {
                for (&i, s) in run.iter().zip(out.iter_mut()) {
                    *s = self.source(i, depth);
                }
            }
        });
    }

    /// The composite with the opaque image `color` behind the fragments
    /// and `own(f)` as each fragment's I_reflect, written over `color` where
    /// there are fragments. Linear in `color` and `own` together: the
    /// shading layers seen through the glass (`own` = 0) and the glass's
    /// own reflected light (`color` = 0, `own` = its colour) add up to the
    /// composite of their sums. `walk` holds the walk's buffers.
    pub fn apply(
        &self,
        sources: &[Source],
        color: &mut [[f32; 3]],
        own: impl Fn(&Fragment) -> [f32; 3],
        walk: &mut Walk,
    ) {
        let n = self.lists.len();
        // Each fragment after the one it sees (strictly later in the
        // order, so there is no cycle): a depth-first walk.
        let frags = self.lists.fragments();
        let kt = |f: &Fragment| self.optics[f.object()].kt;
        let Walk {
            out, done, stack, ..
        } = walk;
        out.clear();
        out.resize(n, [0.0f32; 3]);
        done.clear();
        done.resize(n, false);
        stack.clear();
        // Only what a pixel shows is walked from: the sources of the
        // fragments no walk reaches are not computed.
        for i in 0..n {
            if done[i] || !nearest_of_pixel(frags, i) {
                continue;
            }
            stack.push(i);
            while let Some(&t) = stack.last() {
                let seen = match sources[t] {
                    Source::Seen(s) | Source::Exit(_, s) => s,
                };
                if let Seen::Fragment(g) = seen {
                    if !done[g] {
                        stack.push(g);
                        continue;
                    }
                }
                let value = |own: [f32; 3], s: Seen| match s {
                    Seen::Reflect => own,
                    Seen::Opaque(p) => color[p],
                    Seen::Fragment(g) => out[g],
                };
                let f = &frags[t];
                let trans = match sources[t] {
                    Source::Seen(s) => value(own(f), s),
                    Source::Exit(e, s) => {
                        let exit = &frags[e];
                        blend(own(exit), kt(exit), value(own(exit), s))
                    }
                };
                out[t] = blend(own(f), kt(f), trans);
                done[t] = true;
                stack.pop();
            }
        }
        // A pixel shows its nearest fragment's composite.
        for (i, f) in frags.iter().enumerate() {
            if nearest_of_pixel(frags, i) {
                color[f.pixel as usize] = out[i];
            }
        }
    }

    /// The nearest fragment of `pixel` that sorts after `f` and is not of
    /// `f`'s surface, or the pixel's opaque surface.
    fn behind(&self, f: &Fragment, pixel: usize) -> Seen {
        self.behind_xy(f, (pixel % self.width, pixel / self.width))
    }

    /// [`Composite::behind`] at column and row `(x, y)`.
    #[inline]
    fn behind_xy(&self, f: &Fragment, (x, y): (usize, usize)) -> Seen {
        let (first, end) = self.lists.range_xy(x, y);
        for (j, &(q, surface)) in self.keys[first..end].iter().enumerate() {
            if surface == f.surface {
                continue;
            }
            // g.order(f) from the keys: farther (smaller q in the total
            // order) sorts after; only at an equal q does the rest decide.
            // Where `<` or `>` holds, the total order agrees with it.
            let after = if f.q > q {
                true
            } else if f.q < q {
                false
            } else {
                self.sorts_after(first + j, f)
            };
            if after {
                return Seen::Fragment(first + j);
            }
        }
        Seen::Opaque(y * self.width + x)
    }

    /// Whether fragment `g` sorts after `f` (`g.order(f)`), for
    /// [`Composite::behind_xy`] where neither q is below the other: out
    /// of line, so that the common test carries none of `f`'s fields.
    #[cold]
    #[inline(never)]
    fn sorts_after(&self, g: usize, f: &Fragment) -> bool {
        match f.q.total_cmp(&self.keys[g].0) {
            Ordering::Greater => true,
            Ordering::Less => false,
            Ordering::Equal => self.lists.fragments()[g].order(f) == Ordering::Greater,
        }
    }

    /// The view depth of what `seen` is (the far plane for the background).
    fn depth_of(&self, seen: Seen, depth: &[f32]) -> f64 {
        let q = match seen {
            Seen::Fragment(g) => self.keys[g].0,
            Seen::Opaque(p) => depth[p],
            Seen::Reflect => 0.0,
        };
        if q > 0.0 {
            1.0 / f64::from(q)
        } else {
            self.far
        }
    }

    /// What fragment `i`'s transmitted ray sees (see the module docs).
    fn source(&self, i: usize, depth: &[f32]) -> Source {
        let frags = self.lists.fragments();
        let f = &frags[i];
        let pixel = f.pixel as usize;
        // Straight behind: the next fragment of another surface, else the
        // opaque surface (or background).
        let straight = self.behind(f, pixel);
        let optics = &self.optics[f.object()];
        if optics.ior == self.medium_ior {
            return Source::Seen(straight);
        }
        let rays = self.rays;
        let p = rays.point(pixel % self.width, pixel / self.width, f.q);
        let (Some(v), Some(n)) = (
            (rays.eye - p).try_normalize(),
            DVec3::from(f.normal.map(f64::from)).try_normalize(),
        ) else {
            return Source::Seen(straight);
        };
        let eta = if optics.thickness.is_none() && f.back() {
            optics.ior / self.medium_ior
        } else {
            self.medium_ior / optics.ior
        };
        let Refraction::Transmitted { dir, cos_t } = refract(n, v, eta) else {
            return Source::Seen(Seen::Reflect);
        };
        // Entering a solid drawn two-sided (its own back face is straight
        // behind): the ray is followed to where it leaves through that back
        // surface and refracted there again, as through a lens.
        let solid = matches!(straight, Seen::Fragment(g) if frags[g].object() == f.object() && frags[g].back());
        if solid && !f.back() && optics.thickness.is_none() {
            let back = |xy: (usize, usize)| {
                self.back_of(f, xy)
                    .map(|g| (g, 1.0 / f64::from(self.keys[g].0)))
            };
            if let Ok((g, at)) = self.march(p, dir, back) {
                return Source::Exit(g, self.exit(g, at, dir, depth));
            }
        }
        // A thin shell: across it, then on parallel to the view ray; unless
        // the surface behind is nearer than the shell's far side (a pane
        // standing on a floor), where the refracted ray meets it inside.
        let (from, dir) = match optics.thickness {
            Some(h) => {
                let exit = p + dir * (h / cos_t.max(1e-9));
                if self.past_surface(f, exit, depth) {
                    (p, dir)
                } else {
                    (exit, -v)
                }
            }
            None => (p, dir),
        };
        Source::Seen(self.seen_along(f, from, dir, depth).unwrap_or(straight))
    }

    /// What the ray `from + t·dir` behind fragment `f` sees: the fragment
    /// behind `f` (of another surface) where the ray reaches it, marched in
    /// screen space; the background where it leaves the image over it.
    /// `None` (look straight behind) where it leaves the image over
    /// something else, or passes under an opaque surface in front of `f`.
    fn seen_along(&self, f: &Fragment, from: DVec3, dir: DVec3, depth: &[f32]) -> Option<Seen> {
        let surface = |(x, y): (usize, usize)| {
            (depth[y * self.width + x] < f.q).then(|| {
                let seen = self.behind_xy(f, (x, y));
                (seen, self.depth_of(seen, depth))
            })
        };
        match self.march(from, dir, surface) {
            Ok((seen, _)) => Some(seen),
            Err(Some(Seen::Opaque(px))) if depth[px] <= 0.0 => Some(Seen::Opaque(px)),
            Err(_) => None,
        }
    }

    /// Whether the point `at` behind fragment `f` is at or beyond the
    /// surface seen behind `f` at the pixel `at` projects to (false where
    /// it projects outside the image or onto an opaque surface in front of
    /// `f`): then a ray from `f` to `at` met that surface on its way.
    fn past_surface(&self, f: &Fragment, at: DVec3, depth: &[f32]) -> bool {
        let Some((x, y)) = self.rays.pixel_of(at) else {
            return false;
        };
        let px = y * self.width + x;
        depth[px] < f.q && self.rays.depth_of(at) >= self.depth_of(self.behind(f, px), depth)
    }

    /// The first back face of `f`'s object at column and row `(x, y)`
    /// behind `f`.
    #[inline]
    fn back_of(&self, f: &Fragment, (x, y): (usize, usize)) -> Option<usize> {
        let (first, end) = self.lists.range_xy(x, y);
        // g.object() == f.object() && g.back(): g's surface is f's object
        // with the back-face bit.
        let back = f.surface | super::BACK_FACE;
        self.keys[first..end]
            .iter()
            .position(|&(q, surface)| surface == back && q < f.q)
            .map(|j| first + j)
    }

    /// Where the ray `from + t·dir` (t > 0) first reaches the depth surface
    /// `surface(pixel) = (what, view depth)`, found in screen space: the
    /// ray is projected once, and along its image, where the inverse view
    /// depth 1/w is linear, each probe jumps to where the ray reaches the
    /// depth of the surface seen there (at least a pixel, at most
    /// [`MAX_STEP_PIXELS`]), until it is at or beyond it; then the last
    /// step is bisected to a quarter pixel. The surface's `what` there and
    /// the point; `Err` with the last `what` seen if the ray leaves the
    /// image or `surface` gives `None` first. `surface` takes a pixel's
    /// column and row.
    fn march<T: Copy>(
        &self,
        from: DVec3,
        dir: DVec3,
        surface: impl Fn((usize, usize)) -> Option<(T, f64)>,
    ) -> Result<(T, DVec3), Option<T>> {
        let Some(line) = ScreenRay::new(self.rays, from, dir) else {
            return Err(None);
        };
        let (width, height) = (self.width as f64, self.height as f64);
        // What is seen at u ∈ [0, 1] along the projected ray, with the
        // surface's 1/w and the ray's.
        let probe = |u: f64| -> Option<(T, f64, f64)> {
            let (x, y) = line.at(u);
            let inside = x >= 0.0 && y >= 0.0 && x < width && y < height;
            if !inside {
                return None;
            }
            // Within the image, so within u32: a conversion far cheaper
            // than a saturating one to usize.
            let (what, w) = surface((x as u32 as usize, y as u32 as usize))?;
            Some((what, 1.0 / w, line.q(u)))
        };
        let (one, most) = (1.0 / line.pixels, MAX_STEP_PIXELS / line.pixels);
        let max_steps = 4 * (self.width + self.height);
        let (mut lo, mut u) = (0.0, 0.0);
        let mut last = None;
        let mut hit = None;
        for _ in 0..max_steps {
            let Some((what, q_surface, q_ray)) = probe(u) else {
                return Err(last);
            };
            last = Some(what);
            // At or beyond the surface: w_ray ≥ w_surface.
            if q_ray <= q_surface && u > 0.0 {
                hit = Some((u, what));
                break;
            }
            lo = u;
            // Where the ray's 1/w meets the surface's (ahead only where the
            // ray recedes from the eye).
            let to_surface = if line.dq < 0.0 {
                (q_surface - q_ray) / line.dq
            } else {
                f64::INFINITY
            };
            u += to_surface.clamp(one, most);
            if u > 1.0 {
                return Err(last);
            }
        }
        let (mut u_hi, mut what) = hit.ok_or(last)?;
        // Halve the last step (at most 16 pixels) to a quarter pixel: the
        // look-up is at the nearest pixel.
        for _ in 0..8 {
            if u_hi - lo <= 0.25 * one {
                break;
            }
            let mid = 0.5 * (lo + u_hi);
            match probe(mid) {
                Some((at, q_surface, q_ray)) if q_ray <= q_surface => (u_hi, what) = (mid, at),
                Some(_) => lo = mid,
                None => u_hi = mid,
            }
        }
        Ok((what, line.point(u_hi)))
    }

    /// What the ray travelling along `dir` inside the object sees after
    /// leaving it at `at` through back-face fragment `g`.
    fn exit(&self, g: usize, at: DVec3, dir: DVec3, depth: &[f32]) -> Seen {
        let e = &self.lists.fragments()[g];
        let straight = self.behind(e, e.pixel as usize);
        let optics = &self.optics[e.object()];
        let Some(n) = DVec3::from(e.normal.map(f64::from)).try_normalize() else {
            return straight;
        };
        // The normal on the side the ray comes from.
        let back = -dir;
        let n = if n.dot(back) < 0.0 { -n } else { n };
        let Refraction::Transmitted { dir, .. } = refract(n, back, optics.ior / self.medium_ior)
        else {
            return Seen::Reflect;
        };
        self.seen_along(e, at, dir, depth).unwrap_or(straight)
    }
}

/// Whether fragment `i` of `frags` (sorted by pixel, nearest first) is
/// its pixel's nearest.
#[inline]
fn nearest_of_pixel(frags: &[Fragment], i: usize) -> bool {
    i == 0 || frags[i - 1].pixel != frags[i].pixel
}

/// A ray `from + t·dir` as the camera sees it: its image from the start to
/// where it leaves the view volume (far ahead, or just short of the eye
/// plane behind), parameterised by u ∈ [0, 1] along the image, where the
/// image position and the inverse view depth 1/w are both linear.
struct ScreenRay {
    /// Image position at u = 0 and its change to u = 1.
    s0: (f64, f64),
    ds: (f64, f64),
    /// 1/w at u = 0 and its change to u = 1.
    q0: f64,
    dq: f64,
    /// Length of the image in pixels (at least one).
    pixels: f64,
    from: DVec3,
    dir: DVec3,
    /// t at u = 1.
    t_end: f64,
}

impl ScreenRay {
    fn new(rays: &Rays, from: DVec3, dir: DVec3) -> Option<ScreenRay> {
        let w0 = rays.depth_of(from);
        let along = dir.dot(rays.forward);
        if !(w0 > 0.0 && w0.is_finite()) {
            return None;
        }
        // Far enough to leave any image: to 10⁶ times the start depth
        // ahead (or sideways), or nearly to the eye plane behind.
        let t_end = if along < 0.0 {
            -0.999 * w0 / along
        } else {
            w0 * 1e6 / along.max(1e-6)
        };
        let end = from + dir * t_end;
        let (a, b) = (rays.screen_of(from)?, rays.screen_of(end)?);
        let ds = (b.0 - a.0, b.1 - a.1);
        let pixels = (ds.0 * ds.0 + ds.1 * ds.1).sqrt().max(1.0);
        let q0 = 1.0 / w0;
        Some(ScreenRay {
            s0: a,
            ds,
            q0,
            dq: 1.0 / rays.depth_of(end) - q0,
            pixels,
            from,
            dir,
            t_end,
        })
    }

    /// The image position at `u`.
    #[inline]
    fn at(&self, u: f64) -> (f64, f64) {
        (self.s0.0 + self.ds.0 * u, self.s0.1 + self.ds.1 * u)
    }

    /// 1/w at `u`.
    #[inline]
    fn q(&self, u: f64) -> f64 {
        self.q0 + self.dq * u
    }

    /// The world point at `u`. t/w is linear in u as 1/w is (the
    /// perspective-correct interpolation of t), so t = u·(t_end/w_end)/(1/w).
    fn point(&self, u: f64) -> DVec3 {
        let t = u * self.t_end * (self.q0 + self.dq) / self.q(u);
        self.from + self.dir * t
    }
}
