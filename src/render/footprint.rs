//! Where a light view's depth map can matter, so that its pass leaves out
//! what no look-up needs. From the pairs of module `casters` (a caster
//! that may shadow a receiver), both objects' boxes are projected into
//! the view: the caster's rectangle met with the receiver's, widened by a
//! look-up's reach, holds every texel where that caster may shadow that
//! receiver. These *footprints*, widened once more by the reach, are
//! marked on a coarse grid of cells. Then:
//! - a receiver whose look-up lands in no marked cell is lit without
//!   reading the map;
//! - the depth pass draws each object only in the bands of rows its own
//!   footprints cross;
//! - and it leaves out, neither cleared nor filled, the bands that no
//!   look-up in a marked cell reads.
//!
//! Why every look-up finds what the full pass would have found: a texel
//! shadows a receiver of object B only if some object A drew it nearer
//! than the receiver. Then (A, B) is a pair (the separating planes are
//! conservative), A covers the texel's centre (so it lies in A's
//! rectangle), and the texel is in the receiver's kernel (so within
//! B's rectangle widened by the reach): it is in a footprint. No texel
//! outside every footprint shadows anything, whatever is drawn there, and
//! since a nearer depth only shadows more, leaving an object out where it
//! cannot shadow changes no look-up. A receiver outside the marked cells
//! reads only texels outside every footprint: all lit, k/k = 1 exactly.
//!
//! A light of several emitters (an area light with a given map size)
//! also decides once per pixel, before its emitters, which receivers it
//! surely lights unshadowed from all of them ([`SureLit`]): those are
//! left out of every emitter's look-ups and get the emitters' weights
//! one by one, as the look-ups would have added them.
//!
//! The reach, in texels: the PCF radius, the truncation to a texel, and
//! the normal offset of half a texel (at most one texel once projected
//! at a cube face's edge; the receivers' normals are unit or zero), with
//! a texel to spare.
//!
//! A transparent caster is no different: its fragments attenuate a
//! receiver only where they lie nearer the light than it, in a texel of
//! its kernel, so (A, B) is a pair there too; its light lists are drawn
//! in the same bands as the opaque map, and a look-up outside the marked
//! cells finds no fragment in front of it either (transmittance 1).
//!
//! What it does not do: decide whether a light casts at all (module
//! `casters`), or the look-ups themselves (module `shadow_map`). It is
//! used only where nothing reads the maps whole: no depth maps kept for
//! display, no negative bias. [`SureLit`] is also left out in a scene with
//! transparent objects (its weights go to the plain mask alone).

use std::cmp::Ordering::{Greater, Less};

use glam::DVec3;

use crate::shadow_map::{Bounds, LightView};

use super::casters::Pair;
use super::cull::corners;
use super::BAND_ROWS;

/// Grid cells are this many texels on a side.
const CELL: f64 = 16.0;

/// A rectangle of continuous texel coordinates (u to the right, v down,
/// a texel's centre at +0.5), bounds included; infinite where unbounded.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    u: (f64, f64),
    v: (f64, f64),
}

impl Rect {
    const ALL: Rect = Rect {
        u: (f64::NEG_INFINITY, f64::INFINITY),
        v: (f64::NEG_INFINITY, f64::INFINITY),
    };

    fn widen(self, m: f64) -> Rect {
        Rect {
            u: (self.u.0 - m, self.u.1 + m),
            v: (self.v.0 - m, self.v.1 + m),
        }
    }

    /// The intersection, `None` where it is empty.
    fn meet(self, o: Rect) -> Option<Rect> {
        let r = Rect {
            u: (self.u.0.max(o.u.0), self.u.1.min(o.u.1)),
            v: (self.v.0.max(o.v.0), self.v.1.min(o.v.1)),
        };
        (r.u.0 <= r.u.1 && r.v.0 <= r.v.1).then_some(r)
    }
}

/// The rectangle box `b` projects into in `view` (texel coordinates as
/// [`LightView::locate`] computes them), `None` where nothing of it is
/// in front of a perspective view. A perspective view projects the part
/// of the box at depth w ≥ near / 2: its corners there and its edges'
/// crossings of that depth, whose bounds hold the projection of the part
/// (a convex solid in front of the origin projects within the hull of its
/// vertices). The depth pass draws nothing nearer than `near`, and with a
/// bias of zero or more nothing shadows a receiver there either.
/// [`Rect::ALL`] where a bound is not finite.
fn project(view: &LightView, b: Bounds) -> Option<Rect> {
    let size = f64::from(view.size);
    let c = corners(b).map(|c| view.matrix * c.extend(1.0));
    let mut r = Rect {
        u: (f64::INFINITY, f64::NEG_INFINITY),
        v: (f64::INFINITY, f64::NEG_INFINITY),
    };
    let mut add = |x: f64, y: f64| {
        let (u, v) = ((x + 1.0) * 0.5 * size, (1.0 - y) * 0.5 * size);
        r.u = (r.u.0.min(u), r.u.1.max(u));
        r.v = (r.v.0.min(v), r.v.1.max(v));
    };
    if view.ortho_far.is_some() {
        for h in &c {
            add(h.x, h.y);
        }
    } else {
        let w = c.map(|h| h.w);
        clip_box(&c, &w, view.near * 0.5, |h, w| add(h.x / w, h.y / w));
    }
    if r.u.0 > r.u.1 {
        return None; // nothing in front
    }
    let finite = [r.u.0, r.u.1, r.v.0, r.v.1].iter().all(|t| t.is_finite());
    Some(if finite { r } else { Rect::ALL })
}

/// Where one view's map matters (see the module doc). Kept between views
/// and frames ([`Footprint::fit`] refills it), so that a frame allocates
/// nothing for it once the first has.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Footprint {
    /// Cells per side; cell (i, j) holds texel coordinates [16·i, 16·i +
    /// 16) × [16·j, 16·j + 16), the last also the map's far edge.
    cells: usize,
    /// Whether a look-up landing in the cell (row-major) may be shadowed.
    marked: Vec<bool>,
    /// Per object, the bands (inclusive) of the rows it may shadow in;
    /// `None`: nowhere (not drawn).
    pub(crate) object_bands: Vec<Option<(usize, usize)>>,
    /// Per band of the map, whether any look-up reads it.
    pub(crate) bands: Vec<bool>,
    /// The marked cells' summed-area table, (cells + 1)² entries: entry
    /// (i, j) counts the marked cells left of column i and above row j.
    summed: Vec<u32>,
    /// Scratch: each object's rectangle, the cells' difference array and
    /// one row's running sums.
    rects: Vec<Option<Rect>>,
    diff: Vec<i32>,
    above: Vec<i32>,
}

impl Footprint {
    /// The footprint of `view` for the caster–receiver `pairs` among
    /// objects with world `boxes`, for a PCF kernel of radius `pcf`.
    #[cfg(test)]
    pub(crate) fn new(
        view: &LightView,
        pairs: &[Pair],
        boxes: &[Option<Bounds>],
        pcf: u32,
    ) -> Footprint {
        let mut f = Footprint::default();
        f.fit(view, pairs, boxes, pcf);
        f
    }

    /// This footprint made that of `view` for the caster–receiver `pairs`
    /// among objects with world `boxes`, for a PCF kernel of radius `pcf`
    /// (its buffers reused).
    pub(crate) fn fit(
        &mut self,
        view: &LightView,
        pairs: &[Pair],
        boxes: &[Option<Bounds>],
        pcf: u32,
    ) {
        let size = f64::from(view.size);
        let side = view.size as usize;
        let r = f64::from(pcf);
        // The reach of a look-up from its receiver's projected point.
        let reach = r + 3.0;
        let cells = ((size + 1.0) / CELL).ceil() as usize;
        let nbands = side.div_ceil(BAND_ROWS as usize);
        let Footprint {
            cells: cells_out,
            marked,
            object_bands,
            bands,
            summed,
            rects,
            diff,
            above,
        } = self;
        *cells_out = cells;
        rects.clear();
        rects.extend(boxes.iter().map(|b| b.and_then(|b| project(view, b))));
        // Cell counts by a 2-D difference array: one rectangle in O(1).
        diff.clear();
        diff.resize((cells + 1) * (cells + 1), 0);
        let cell_of = |t: f64| ((t / CELL).max(0.0) as usize).min(cells - 1);
        let band_of = |t: f64| ((t.max(0.0) as usize).min(side - 1)) / BAND_ROWS as usize;
        object_bands.clear();
        object_bands.resize(boxes.len(), None);
        for &Pair {
            caster: a, part, ..
        } in pairs
        {
            let (Some(Some(ra)), Some(rb)) = (rects.get(a), project(view, part)) else {
                continue;
            };
            // A covers a texel only if its centre is in A's rectangle (a
            // texel to spare for the snapped vertices).
            let Some(f) = ra.widen(1.0).meet(rb.widen(reach)) else {
                continue;
            };
            if f.v.1 < -1.0 || f.v.0 > size + 1.0 || f.u.1 < -1.0 || f.u.0 > size + 1.0 {
                continue; // beside the map
            }
            let rows = (band_of(f.v.0 - 1.0), band_of(f.v.1 + 1.0));
            if let Some(slot) = object_bands.get_mut(a) {
                *slot = Some(slot.map_or(rows, |(lo, hi)| (lo.min(rows.0), hi.max(rows.1))));
            }
            // Look-ups landing within the reach of the footprint.
            let m = f.widen(r + 1.0);
            let (c0, c1) = (cell_of(m.u.0), cell_of(m.u.1));
            let (r0, r1) = (cell_of(m.v.0), cell_of(m.v.1));
            let at = |i: usize, j: usize| j * (cells + 1) + i;
            diff[at(c0, r0)] += 1;
            diff[at(c1 + 1, r0)] -= 1;
            diff[at(c0, r1 + 1)] -= 1;
            diff[at(c1 + 1, r1 + 1)] += 1;
        }
        marked.clear();
        marked.resize(cells * cells, false);
        bands.clear();
        bands.resize(nbands, false);
        above.clear();
        above.resize(cells + 1, 0);
        for j in 0..cells {
            let mut run = 0;
            let mut any = false;
            for i in 0..cells {
                run += diff[j * (cells + 1) + i];
                above[i] += run;
                let on = above[i] > 0;
                marked[j * cells + i] = on;
                any |= on;
            }
            if any {
                // The rows a look-up in this row of cells reads.
                let v0 = j as f64 * CELL - r - 2.0;
                let v1 = (j + 1) as f64 * CELL + r + 2.0;
                bands[band_of(v0)..=band_of(v1)].fill(true);
            }
        }
        summed.clear();
        summed.resize((cells + 1) * (cells + 1), 0);
        for j in 0..cells {
            let mut row = 0;
            for i in 0..cells {
                row += u32::from(marked[j * cells + i]);
                summed[(j + 1) * (cells + 1) + i + 1] = summed[j * (cells + 1) + i + 1] + row;
            }
        }
    }

    /// Whether a look-up from some point of box `b` may find a shadow:
    /// `false` only where none can, so that each of them is lit without
    /// its own test ([`Footprint::reads`] would say `false` for every
    /// one). A look-up lands within a texel of its point's projection (the
    /// normal offset, unit normals), which lies in the box's rectangle
    /// (`project`) unless it is nearer the light than half the view's near
    /// distance: nothing shadows it there. So the rectangle, widened by
    /// two texels, holds every look-up that can be shadowed.
    pub(crate) fn may_read_from(&self, view: &LightView, b: Bounds) -> bool {
        let Some(r) = project(view, b) else {
            return false;
        };
        let r = r.widen(2.0);
        if !r.u.0.is_finite() || !r.u.1.is_finite() || !r.v.0.is_finite() || !r.v.1.is_finite() {
            return true;
        }
        let cells = self.cells;
        let cell_of = |t: f64| ((t / CELL).max(0.0) as usize).min(cells - 1);
        let (i0, i1) = (cell_of(r.u.0), cell_of(r.u.1));
        let (j0, j1) = (cell_of(r.v.0), cell_of(r.v.1));
        let at = |i: usize, j: usize| self.summed[j * (cells + 1) + i];
        at(i1 + 1, j1 + 1) + at(i0, j0) > at(i0, j1 + 1) + at(i1 + 1, j0)
    }

    /// Whether a look-up at texel coordinates (u, v) (as
    /// `Projected4::texels` gives them) may find a shadow.
    #[inline]
    pub(crate) fn reads(&self, (u, v): (f64, f64)) -> bool {
        let cell = |t: f64| ((t / CELL) as usize).min(self.cells - 1);
        self.marked[cell(v) * self.cells + cell(u)]
    }
}

/// The receivers a light of several emitters surely lights from every
/// emitter, unshadowed: for an area light, decided once per pixel rather
/// than once per emitter. A point is one where
/// - N·(m − p) exceeds |N|·σ with room for rounding, for the emitters'
///   centre m and the radius σ of the ball holding them (N·(e − p) is then
///   positive for every emitter e, and so is N·L with L from
///   `EmitterPlan::toward`), and likewise in front of a one-sided
///   rectangle;
/// - and for every pair whose receiver part holds the point (within the
///   reach: points rebuilt from the depth buffer stray), the segment
///   from the point to m misses the caster's box widened by σ and the
///   pair's reach: every segment from the point to an emitter lies within
///   σ of that one, so none meets the caster's box widened by the reach,
///   and (module `casters`) nothing can shadow the point.
///
/// Where the segment to m does not clear a caster and the emitters lie on
/// one plane (a rectangle's), a second test: the caster's box widened by
/// the reach alone, projected from the point onto that plane, misses the
/// rectangle holding the emitters ([`EmitterPlane`]).
///
/// Each emitter's look-up of such a point would find it lit: its mask is
/// the emitters' weights added one by one, as the look-ups add them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SureLit {
    centre: DVec3,
    sigma: f64,
    one_sided: Option<DVec3>,
    /// Per pair: its receiver part widened by the reach, the caster's box
    /// widened by σ and the reach, and by the reach alone.
    tests: Vec<(Bounds, Bounds, Bounds)>,
    plane: Option<EmitterPlane>,
}

/// The plane the emitters lie on: through their centre `m` with unit
/// normal `n` and unit axes `e1`, `e2` in it, and the rectangle of their
/// coordinates along the axes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EmitterPlane {
    m: DVec3,
    n: DVec3,
    e1: DVec3,
    e2: DVec3,
    u: (f64, f64),
    v: (f64, f64),
    /// The farthest emitter's distance from `m`.
    sigma: f64,
}

impl EmitterPlane {
    /// The plane of emitters `at` (centre `m`) with normal along `side`,
    /// and how far from it the farthest emitter lies; `None` if the
    /// normal or its axes are degenerate.
    fn new(at: &[DVec3], m: DVec3, side: DVec3) -> Option<(EmitterPlane, f64)> {
        let n = side.try_normalize()?;
        let e1 = n.any_orthonormal_vector();
        let e2 = n.cross(e1).try_normalize()?;
        let (mut u, mut v) = (
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, f64::NEG_INFINITY),
        );
        let (mut off, mut sigma): (f64, f64) = (0.0, 0.0);
        for &e in at {
            let d = e - m;
            sigma = sigma.max(d.length() * (1.0 + 1e-9));
            let (a, b) = (d.dot(e1), d.dot(e2));
            (u, v) = ((u.0.min(a), u.1.max(a)), (v.0.min(b), v.1.max(b)));
            off = off.max(d.dot(n).abs());
        }
        let plane = EmitterPlane {
            m,
            n,
            e1,
            e2,
            u,
            v,
            sigma,
        };
        [u.0, u.1, v.0, v.1, off, sigma]
            .iter()
            .all(|x| x.is_finite())
            .then_some((plane, off))
    }

    /// Whether a segment from `p` to a point of the emitters' rectangle
    /// may meet box `b`. A segment's point at fraction t of the way to the
    /// plane (t = (x − p)·n / (m − p)·n) lies within t·(|m − p| + σ) of
    /// `p`, so below t₀ = ½·dist(p, b) / (|m − p| + σ) none is in the box;
    /// the part of the box at t ≥ t₀ (its corners there and its edges'
    /// crossings of t₀) projected from `p` onto the plane bounds where a
    /// segment meeting it ends (a convex solid in front of `p` projects
    /// within the hull of its vertices). `true` where that bound meets the
    /// emitters' rectangle, and where rounding leaves it in doubt.
    fn meets(&self, p: DVec3, b: Bounds) -> bool {
        let hp = (self.m - p).dot(self.n);
        let dist = (p - p.clamp(b.0, b.1)).length();
        let t0 = 0.5 * dist / ((self.m - p).length() + self.sigma);
        if !(t0 > 1e-9 && hp.abs() > 0.0) {
            return true;
        }
        let c = corners(b);
        let t = c.map(|c| (c - p).dot(self.n) / hp);
        let (mut u, mut v) = (
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, f64::NEG_INFINITY),
        );
        let mut size: f64 = 0.0;
        clip_box(&c, &t, t0, |x, tx| {
            let e = p + (x - p) / tx - self.m;
            let (a, w) = (e.dot(self.e1), e.dot(self.e2));
            (u, v) = ((u.0.min(a), u.1.max(a)), (v.0.min(w), v.1.max(w)));
            size = size.max(a.abs()).max(w.abs());
        });
        if u.0 > u.1 {
            return false; // nothing of the box at t ≥ t₀
        }
        let room = 1e-9 * (size + (p - self.m).length());
        let apart = u.1 + room < self.u.0
            || u.0 - room > self.u.1
            || v.1 + room < self.v.0
            || v.0 - room > self.v.1;
        // NaN compares false: not apart, meets.
        !apart
    }
}

impl SureLit {
    /// For a light of `emitters` (`None` unless there are several, each a
    /// point without a cone) and its `pairs` among objects with `boxes`.
    pub(crate) fn new(
        emitters: &[crate::shadow_map::EmitterPlan],
        pairs: &[Pair],
        boxes: &[Option<Bounds>],
    ) -> Option<SureLit> {
        if emitters.len() < 2 || emitters.iter().any(|e| e.spot.is_some()) {
            return None;
        }
        let at: Vec<DVec3> = emitters.iter().map(|e| e.position).collect::<Option<_>>()?;
        let one_sided = emitters[0].one_sided;
        if emitters.iter().any(|e| e.one_sided != one_sided) {
            return None;
        }
        let centre = at.iter().fold(DVec3::ZERO, |s, p| s + *p) / at.len() as f64;
        let sigma = at
            .iter()
            .map(|p| (*p - centre).length())
            .fold(0.0, f64::max)
            * (1.0 + 1e-9);
        // A rectangle's emitters on its plane (a segment's have none).
        let plane = one_sided.and_then(|side| EmitterPlane::new(&at, centre, side));
        let mut tests = Vec::with_capacity(pairs.len());
        for pair in pairs {
            let (lo, hi) = boxes.get(pair.caster).copied().flatten()?;
            // The caster's box widened by σ and the reach (a box holding
            // every point that near it), with room for rounding; and by
            // the reach and twice the emitters' distance off their plane.
            let room = 1e-9 * (lo.abs().max_element() + hi.abs().max_element());
            let grow = (sigma + pair.reach) * (1.0 + 1e-9) + room;
            let caster = (lo - DVec3::splat(grow), hi + DVec3::splat(grow));
            let off = plane.map_or(0.0, |(_, off)| off);
            let near = (pair.reach + 2.0 * off) * (1.0 + 1e-9) + room;
            let near = (lo - DVec3::splat(near), hi + DVec3::splat(near));
            // Points rebuilt from the depth buffer stray from their
            // surface (rounding, snapped vertices): within the reach.
            let reach = DVec3::splat(pair.reach);
            let part = (pair.part.0 - reach, pair.part.1 + reach);
            tests.push((part, caster, near));
        }
        let finite = centre.is_finite() && sigma.is_finite();
        finite.then_some(SureLit {
            centre,
            sigma,
            one_sided,
            tests,
            plane: plane.map(|(p, _)| p),
        })
    }

    /// Whether every emitter surely lights the point `p` with normal `n`,
    /// nothing shadowing it.
    #[inline]
    pub(crate) fn lit(&self, p: DVec3, n: DVec3) -> bool {
        let d = self.centre - p;
        let dd = d.length_squared();
        if !(dd > 1e-200 && dd < 1e200) {
            return false;
        }
        let room = |len: f64| len * self.sigma + 1e-9 * len * dd.sqrt();
        // NaN anywhere compares as no order: not sure.
        if n.dot(d).partial_cmp(&room(n.length())) != Some(Greater) {
            return false;
        }
        if let Some(side) = self.one_sided {
            // In front of the emitting side of every emitter: L·side < 0.
            if side.dot(d).partial_cmp(&-room(side.length())) != Some(Less) {
                return false;
            }
        }
        self.tests.iter().all(|&((lo, hi), caster, near)| {
            let inside = p.cmpge(lo).all() && p.cmple(hi).all();
            !inside
                || !segment_meets(p, self.centre, caster)
                || self.plane.is_some_and(|plane| !plane.meets(p, near))
        })
    }
}

/// The vertices of a box cut to where a linear function `t` of its points
/// is at least `cut`, given its `corners` (in the order of [`corners`], or
/// any linear image of them) and `t` at each: each corner there and each
/// of the twelve edges' crossings of `cut`, handed to `add` with its `t`
/// (`cut` at a crossing).
fn clip_box<T>(corners: &[T; 8], t: &[f64; 8], cut: f64, mut add: impl FnMut(T, f64))
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    for k in 0..8 {
        if t[k] >= cut {
            add(corners[k], t[k]);
        }
    }
    // The box's twelve edges: corners one bit apart.
    for k in 0..8 {
        for bit in [1, 2, 4] {
            let j = k | bit;
            if j != k && (t[k] < cut) != (t[j] < cut) {
                let s = (cut - t[k]) / (t[j] - t[k]);
                add(corners[k] + (corners[j] - corners[k]) * s, cut);
            }
        }
    }
}

/// Whether the segment from `a` to `b` may meet box `b` (the slab test;
/// `true` wherever rounding leaves it in doubt: the caller's box has room
/// for it, and a segment along a face's plane counts as meeting it).
fn segment_meets(a: DVec3, b: DVec3, (lo, hi): Bounds) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        if d[k] == 0.0 {
            if a[k] < lo[k] || a[k] > hi[k] {
                return false;
            }
            continue;
        }
        let (ta, tb) = ((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]);
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
        // NaN (an infinite box) leaves the bounds as they were: meets.
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Whether `n` is within the unit length the reach assumes (with room
/// for rounding).
#[inline]
pub(crate) fn unit_or_less(n: DVec3) -> bool {
    n.length_squared() <= 1.0 + 1e-3
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shadow_map::{point_emitter, EmitterPlan};

    /// A point emitter at the origin with cube faces of `size` texels.
    fn emitter_at_origin(size: u32) -> EmitterPlan {
        point_emitter(
            DVec3::ZERO,
            (DVec3::splat(-4.0), DVec3::splat(4.0)),
            size,
            1,
            None,
        )
    }

    #[test]
    fn a_box_projects_within_its_rectangle_where_it_is_in_front() {
        // Boxes around a point emitter, many straddling a cube face's
        // origin plane: every point of a box at depth w ≥ near / 2
        // projects into the box's rectangle.
        let e = emitter_at_origin(256);
        let mut state = 0x7F4A_7C15_u64;
        let mut rnd = move || crate::testing::xorshift(&mut state) * 2.0 - 1.0;
        let mut inside = 0;
        for _ in 0..200 {
            let c = DVec3::new(rnd(), rnd(), rnd()) * 3.0;
            let half = DVec3::new(rnd().abs(), rnd().abs(), rnd().abs()) * 2.0 + DVec3::splat(0.01);
            let b = (c - half, c + half);
            for view in &e.views {
                let r = project(view, b);
                for _ in 0..50 {
                    let t = DVec3::new(rnd(), rnd(), rnd()) * 0.5 + DVec3::splat(0.5);
                    let p = b.0 + (b.1 - b.0) * t;
                    let h = view.matrix * p.extend(1.0);
                    if h.w < view.near * 0.5 {
                        continue;
                    }
                    let r = r.expect("a point in front: the rectangle exists");
                    let size = f64::from(view.size);
                    let (u, v) = (
                        (h.x / h.w + 1.0) * 0.5 * size,
                        (1.0 - h.y / h.w) * 0.5 * size,
                    );
                    let tol = 1e-9 * (1.0 + u.abs() + v.abs());
                    assert!(
                        u >= r.u.0 - tol
                            && u <= r.u.1 + tol
                            && v >= r.v.0 - tol
                            && v <= r.v.1 + tol,
                        "({u}, {v}) outside {r:?}"
                    );
                    inside += 1;
                }
            }
        }
        assert!(inside > 10_000, "{inside}");
    }

    #[test]
    fn a_sure_pixel_is_lit_by_every_emitter() {
        // Emitters in a row and in a square, with and without an emitting
        // side; receivers all around them with normals of every
        // direction: wherever `lit` says sure, each emitter's N·L (from
        // `toward`) is positive, and it says so for a fair share.
        let bounds = (DVec3::splat(-4.0), DVec3::splat(4.0));
        let mut state = 0x0DDB_1A5E_u64;
        let mut rnd = move || crate::testing::xorshift(&mut state) * 2.0 - 1.0;
        let down = Some(DVec3::new(0.0, -1.0, 0.0));
        let grids: [(&[(f64, f64)], _); 3] = [
            (&[(-0.5, 0.0), (0.0, 0.0), (0.5, 0.0)], None),
            (&[(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)], None),
            (&[(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)], down),
        ];
        let (mut sure, mut checked) = (0, 0);
        for (grid, side) in grids {
            let emitters: Vec<_> = grid
                .iter()
                .map(|&(x, z)| point_emitter(DVec3::new(x, 1.0, z), bounds, 16, 0, side))
                .collect();
            let s = SureLit::new(&emitters, &[], &[]).expect("several point emitters");
            for _ in 0..20_000 {
                let p = DVec3::new(rnd(), rnd(), rnd()) * 3.0;
                let n = DVec3::new(rnd(), rnd(), rnd()).normalize_or_zero();
                checked += 1;
                if s.lit(p, n) {
                    sure += 1;
                    for e in &emitters {
                        assert!(e.toward(p).is_some_and(|l| n.dot(l) > 0.0), "p {p} n {n}");
                    }
                }
            }
        }
        assert!(sure > checked / 10, "{sure} of {checked}");
    }

    #[test]
    fn a_box_the_emitter_plane_clears_meets_no_segment_to_an_emitter() {
        // A 1.5 × 1.5 rectangle of emitters facing down at height 3.5 and
        // boxes of every size between it and receivers on and above the
        // floor: wherever `meets` says no, the segment from the receiver to
        // each of many points of the emitters' rectangle misses the box (the slab
        // test, exact but for rounding), and it says no for a fair share.
        let corner = DVec3::new(-0.25, 3.5, -0.25);
        let grid: Vec<DVec3> = (0..6)
            .flat_map(|i| (0..6).map(move |j| (i, j)))
            .map(|(i, j)| {
                corner
                    + DVec3::new(
                        0.25 * (f64::from(i) + 0.5),
                        0.0,
                        0.25 * (f64::from(j) + 0.5),
                    )
            })
            .collect();
        let m = grid.iter().fold(DVec3::ZERO, |s, e| s + *e) / grid.len() as f64;
        let (plane, off) =
            EmitterPlane::new(&grid, m, DVec3::new(0.0, -2.25, 0.0)).expect("a plane");
        assert!(off < 1e-12);
        let mut state = 0x5EED_F00D_u64;
        let mut rnd = move || crate::testing::xorshift(&mut state);
        let (mut cleared, mut tried) = (0, 0);
        for _ in 0..4000 {
            let p = DVec3::new(rnd() * 10.0 - 5.0, rnd() * 1.5, rnd() * 10.0 - 5.0);
            let lo = DVec3::new(rnd() * 6.0 - 3.0, rnd() * 3.0, rnd() * 6.0 - 3.0);
            let b = (lo, lo + DVec3::new(rnd(), rnd() * 2.0, rnd()) * 0.8);
            tried += 1;
            if plane.meets(p, b) {
                continue;
            }
            cleared += 1;
            for _ in 0..64 {
                // Within the emitters' own rectangle (the cells' centres).
                let e = corner + DVec3::new(0.125 + 1.25 * rnd(), 0.0, 0.125 + 1.25 * rnd());
                assert!(!segment_meets(p, e, b), "p {p} to {e} meets {b:?}");
            }
        }
        assert!(cleared > tried / 5, "{cleared} of {tried}");
    }

    /// A point emitter at the origin (512-texel faces), a small caster
    /// below it over a floor, and the footprint of the pair in the face
    /// looking down (−Y, view 3) for PCF radius `pcf`.
    fn caster_over_floor(pcf: u32) -> (EmitterPlan, Bounds, Footprint) {
        let e = emitter_at_origin(512);
        let caster = (DVec3::new(-0.2, -1.2, -0.2), DVec3::new(0.2, -1.0, 0.2));
        let floor = (DVec3::new(-3.0, -2.0, -3.0), DVec3::new(3.0, -2.0, 3.0));
        let pair = Pair {
            caster: 0,
            receiver: 1,
            part: floor,
            reach: 0.1,
        };
        let f = Footprint::new(&e.views[3], &[pair], &[Some(caster), Some(floor)], pcf);
        (e, caster, f)
    }

    #[test]
    fn a_footprint_marks_the_cells_around_its_pairs() {
        // One caster over one receiver: look-ups near the caster's
        // rectangle are read, far ones are not; the caster is drawn in
        // its own bands only, the receiver (casting on nothing) nowhere.
        let (e, caster, f) = caster_over_floor(1);
        let view = &e.views[3];
        let r = project(view, caster).unwrap();
        let centre = ((r.u.0 + r.u.1) * 0.5, (r.v.0 + r.v.1) * 0.5);
        assert!(f.reads(centre));
        assert!(f.reads((r.u.0 - 3.0, centre.1)), "within the reach");
        assert!(!f.reads((r.u.0 - 40.0, centre.1)));
        assert!(!f.reads((0.0, 0.0)) && !f.reads((512.0, 512.0)));
        let (lo, hi) = f.object_bands[0].unwrap();
        let band = |v: f64| v as usize / BAND_ROWS as usize;
        assert!(lo <= band(r.v.0) && hi >= band(r.v.1) && hi - lo <= band(r.v.1) - band(r.v.0) + 2);
        assert_eq!(f.object_bands[1], None);
        assert!(f.bands[band(centre.1)] && !f.bands[0] && !f.bands[f.bands.len() - 1]);
    }

    #[test]
    fn a_box_no_look_up_from_which_reads_holds_only_unread_look_ups() {
        // Boxes of floor points around a caster's shadow, some clearing it,
        // some not: where `may_read_from` says no, every point of the box,
        // with any unit normal, is looked up in an unmarked cell (or
        // outside the map).
        let (e, _, f) = caster_over_floor(0);
        let view = &e.views[3];
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut rnd = move || crate::testing::xorshift(&mut state);
        let (mut cleared, mut kept) = (0, 0);
        for _ in 0..400 {
            let (x, z) = (rnd() * 4.0 - 2.0, rnd() * 4.0 - 2.0);
            let half = 0.02 + rnd() * 0.1;
            let b = (
                DVec3::new(x - half, -2.0, z - half),
                DVec3::new(x + half, -2.0, z + half),
            );
            if f.may_read_from(view, b) {
                kept += 1;
                continue;
            }
            cleared += 1;
            for _ in 0..16 {
                let p = DVec3::new(b.0.x + rnd() * 2.0 * half, -2.0, b.0.z + rnd() * 2.0 * half);
                let n = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5)
                    .try_normalize()
                    .unwrap_or(DVec3::Y);
                let at = view.project4((&[p; 4], &[n; 4])).texels()[0];
                assert!(
                    at.is_none_or(|t| !f.reads(t)),
                    "{p} in a cleared box is read"
                );
            }
        }
        assert!(cleared > 100 && kept > 10, "cleared {cleared}, kept {kept}");
    }
}
