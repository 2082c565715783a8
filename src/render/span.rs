//! The spans: depth test and shading of the pixels `x0..x1` of one scan
//! line, in each mode (colour, the shadow mode's split terms, depth only,
//! and the transparency fragment modes).
//!
//! What it does not do: coverage or setup (module `fill`).

use glam::DVec3;

use crate::scene::Shading;
use crate::shade::{clamp_rgb, phong4, split4, Attrs, Batch, LANES, MAX_SHADOWED};
use crate::transparency::{BandLists, Fragment, ShadowFragment};

use super::fill::{Setup, Stage, Target, MAX_PLANES};
use super::prepare::Prepared;

impl Stage<'_> {
    /// Depth-tests and shades the pixels `x0..x1` of scan line `row`.
    /// `SPECULAR` (Phong only): whether the object's material has a
    /// specular term, decided per span by the caller, so the instance
    /// without it carries no specular code (see `shade::phong4`).
    #[inline]
    pub(super) fn span<const SHADING: u8, const SPECULAR: bool>(
        &self,
        band: &mut Target<'_, '_>,
        o: &Prepared,
        s: &Setup,
        row: i32,
        x0: i32,
        x1: i32,
    ) -> u64 {
        let width = self.width;
        let base = ((row - band.y0) * width) as usize;
        let mut q = s.basis.at(&s.q, x0, row);
        let shading = shading_of(SHADING);
        let na = Attrs::planes(shading, 0, false);
        // Attribute interpolants at the span start.
        let mut start = [0.0; 6];
        for (st, plane) in start.iter_mut().zip(&s.attrs).take(na) {
            *st = s.basis.at(plane, x0, row);
        }
        let perspective = self.geo.perspective;
        let depth = &mut band.depth[base + x0 as usize..base + x1 as usize];
        let color = &mut band.color[base + x0 as usize..base + x1 as usize];
        let mut fragments = 0;
        // Phong: the visible pixels are shaded four at a time.
        let mut batch = Batch::new();
        let side = if s.back { -1.0 } else { 1.0 };
        let mut waiting = [0usize; LANES];
        let mut count = 0;
        for i in 0..depth.len() {
            let qf = q as f32;
            if qf > depth[i] {
                depth[i] = qf;
                fragments += 1;
                let fi = i as f64;
                let inv = if perspective { 1.0 / q } else { 1.0 };
                let at = |k: usize| (start[k] + s.attrs[k].gx * fi) * inv;
                let v3 = |k: usize| DVec3::new(at(k), at(k + 1), at(k + 2));
                match shading {
                    Shading::Flat => color[i] = s.flat,
                    Shading::Gouraud => color[i] = clamp_rgb(v3(Attrs::RGB)),
                    Shading::Phong => {
                        // −n exactly, as a product with −1 (no branch).
                        let nrm = v3(Attrs::NORMAL) * side;
                        batch.set(count, v3(Attrs::POSITION), nrm);
                        waiting[count] = i;
                        count += 1;
                        if count == LANES {
                            self.shade_batch::<SPECULAR>(o, s, &batch, &waiting, color);
                            count = 0;
                        }
                    }
                }
            }
            q += s.q.gx;
        }
        if count > 0 {
            // The last, partial batch: the unused lanes repeat lane 0.
            batch.pad(count);
            self.shade_batch::<SPECULAR>(o, s, &batch, &waiting[..count], color);
        }
        fragments
    }

    /// Shades a batch of Phong pixels and stores the first
    /// `pixels.len()` colours at those indices of `color`.
    #[inline(always)]
    fn shade_batch<const SPECULAR: bool>(
        &self,
        o: &Prepared,
        s: &Setup,
        batch: &Batch,
        pixels: &[usize],
        color: &mut [[f32; 3]],
    ) {
        let ctx = self.ctx;
        let c = phong4::<SPECULAR>(
            &ctx.lamps,
            &ctx.lights,
            &o.coeffs,
            ctx.eye,
            s.face_normal,
            batch,
        );
        for (&i, c) in pixels.iter().zip(c) {
            color[i] = c;
        }
    }

    /// The shadow mode's span: depth test, then the base colour (unclamped),
    /// the unit normal facing the viewer and each shadow-casting light's
    /// term, for the masks to be applied later. Flat and Gouraud pixels
    /// one at a time; the fill sends Phong spans to
    /// [`Stage::span_split_phong`], which gives the same bits.
    pub(super) fn span_split(
        &self,
        t: &mut Target<'_, '_>,
        o: &Prepared,
        s: &Setup,
        row: i32,
        x0: i32,
        x1: i32,
    ) -> u64 {
        let width = self.width;
        let ctx = self.ctx;
        let ns = ctx.shadowed;
        let base_idx = ((row - t.y0) * width) as usize;
        let mut q = s.basis.at(&s.q, x0, row);
        // Split mode: Gouraud spans read the normal and the side's block
        // (even with no shadow-casting light, as in the shading layers).
        let np = match ctx.shading {
            Shading::Gouraud => Attrs::SPLIT_BASE + ctx.block(),
            other => Attrs::planes(other, 0, false),
        };
        let mut start = [0.0; MAX_PLANES];
        for (st, plane) in start.iter_mut().zip(&s.attrs).take(np) {
            *st = s.basis.at(plane, x0, row);
        }
        let perspective = self.geo.perspective;
        let mut terms = [DVec3::ZERO; MAX_SHADOWED];
        let mut fragments = 0;
        for (i, x) in (x0..x1).enumerate() {
            let idx = base_idx + x as usize;
            let qf = q as f32;
            if qf > t.depth[idx] {
                t.depth[idx] = qf;
                fragments += 1;
                let fi = i as f64;
                let inv = if perspective { 1.0 / q } else { 1.0 };
                let at = |k: usize| (start[k] + s.attrs[k].gx * fi) * inv;
                let v3 = |k: usize| DVec3::new(at(k), at(k + 1), at(k + 2));
                let (base, nrm) = self.split_pixel(o, s, v3, &mut terms[..ns]);
                t.color[idx] = base.as_vec3().to_array();
                t.normal[idx] = nrm.as_vec3().to_array();
                for (buf, term) in t.terms.iter_mut().zip(&terms[..ns]) {
                    buf[idx] = term.as_vec3().to_array();
                }
            }
            q += s.q.gx;
        }
        fragments
    }

    /// [`Stage::span_split`] for Phong: the visible pixels lit four at a
    /// time (`shade::split4`, the same bits as one at a time), their
    /// base, normal and terms stored once each batch is lit. `SPECULAR`
    /// as in [`Stage::span`].
    pub(super) fn span_split_phong<const SPECULAR: bool>(
        &self,
        t: &mut Target<'_, '_>,
        o: &Prepared,
        s: &Setup,
        row: i32,
        (x0, x1): (i32, i32),
    ) -> u64 {
        let base_idx = ((row - t.y0) * self.width) as usize;
        let mut q = s.basis.at(&s.q, x0, row);
        let mut start = [0.0; 6];
        for (st, plane) in start.iter_mut().zip(&s.attrs) {
            *st = s.basis.at(plane, x0, row);
        }
        let perspective = self.geo.perspective;
        let side = if s.back { -1.0 } else { 1.0 };
        let (mut batch, mut waiting, mut count) = (Batch::new(), [0usize; LANES], 0);
        let mut fragments = 0;
        for (i, x) in (x0..x1).enumerate() {
            let idx = base_idx + x as usize;
            let qf = q as f32;
            if qf > t.depth[idx] {
                t.depth[idx] = qf;
                fragments += 1;
                let fi = i as f64;
                let inv = if perspective { 1.0 / q } else { 1.0 };
                let at = |k: usize| (start[k] + s.attrs[k].gx * fi) * inv;
                let v3 = |k: usize| DVec3::new(at(k), at(k + 1), at(k + 2));
                // −n on a back face exactly, as a product with −1.
                batch.set(count, v3(Attrs::POSITION), v3(Attrs::NORMAL) * side);
                waiting[count] = idx;
                count += 1;
                if count == LANES {
                    self.store_split::<SPECULAR>(t, o, s, &batch, &waiting);
                    count = 0;
                }
            }
            q += s.q.gx;
        }
        if count > 0 {
            batch.pad(count);
            self.store_split::<SPECULAR>(t, o, s, &batch, &waiting[..count]);
        }
        fragments
    }

    /// Lights a batch of the shadow mode's Phong pixels and stores the
    /// first `pixels.len()`: base, normal and each light's term.
    #[inline(always)]
    fn store_split<const SPECULAR: bool>(
        &self,
        t: &mut Target<'_, '_>,
        o: &Prepared,
        s: &Setup,
        batch: &Batch,
        pixels: &[usize],
    ) {
        let ns = self.ctx.shadowed;
        let mut terms = [[[0.0f32; 3]; LANES]; MAX_SHADOWED];
        let [base, normal] =
            split4::<SPECULAR>(self.ctx, &o.coeffs, s.face_normal, batch, &mut terms[..ns]);
        for (lane, &idx) in pixels.iter().enumerate() {
            t.color[idx] = base[lane];
            t.normal[idx] = normal[lane];
            for (buf, term) in t.terms.iter_mut().zip(&terms[..ns]) {
                buf[idx] = term[lane];
            }
        }
    }

    /// The camera's transparency span: every pixel in front of the opaque
    /// depth is shaded (its colour, or in the shadow mode its base and
    /// per-light terms) and appended to the band's fragment list with its
    /// unit normal facing the viewer; the frame is not written.
    #[expect(
        clippy::too_many_arguments,
        reason = "per span, the innermost call before the pixel loop: scalars in registers, no struct built per span"
    )]
    pub(super) fn span_fragments(
        &self,
        y0: i32,
        depth: &[f32],
        list: &mut BandLists<Fragment>,
        o: &Prepared,
        s: &Setup,
        row: i32,
        x0: i32,
        x1: i32,
    ) -> u64 {
        let width = self.width;
        let ctx = self.ctx;
        let ns = ctx.shadowed;
        let split = ns > 0;
        let base_idx = ((row - y0) * width) as usize;
        let first_pixel = (y0 as usize) * (width as usize);
        let mut q = s.basis.at(&s.q, x0, row);
        let np = Attrs::planes(ctx.shading, ns, true);
        let mut start = [0.0; MAX_PLANES];
        for (st, plane) in start.iter_mut().zip(&s.attrs).take(np) {
            *st = s.basis.at(plane, x0, row);
        }
        let perspective = self.geo.perspective;
        let mut terms = [DVec3::ZERO; MAX_SHADOWED];
        let mut terms32 = [[0.0f32; 3]; MAX_SHADOWED];
        let facing = |n: DVec3| facing(s, n);
        let mut fragments = 0;
        for (i, x) in (x0..x1).enumerate() {
            let idx = base_idx + x as usize;
            let qf = q as f32;
            if qf > depth[idx] {
                fragments += 1;
                let fi = i as f64;
                let inv = if perspective { 1.0 / q } else { 1.0 };
                let at = |k: usize| (start[k] + s.attrs[k].gx * fi) * inv;
                let v3 = |k: usize| DVec3::new(at(k), at(k + 1), at(k + 2));
                let (color, nrm) = match (ctx.shading, split) {
                    (_, true) => {
                        let (base, n) = self.split_pixel(o, s, v3, &mut terms[..ns]);
                        (base.as_vec3().to_array(), n)
                    }
                    (Shading::Flat, false) => (s.flat, s.face_normal),
                    (Shading::Gouraud, false) => (
                        clamp_rgb(v3(Attrs::RGB)),
                        facing(v3(Attrs::FRAGMENT_NORMAL)),
                    ),
                    (Shading::Phong, false) => {
                        let n = facing(v3(Attrs::NORMAL));
                        let p = v3(Attrs::POSITION);
                        (ctx.phong_color(&o.coeffs, p, n, s.face_normal), n)
                    }
                };
                for (out, term) in terms32[..ns].iter_mut().zip(&terms[..ns]) {
                    *out = term.as_vec3().to_array();
                }
                let f = Fragment::new(
                    first_pixel + idx,
                    qf,
                    o.id,
                    s.back,
                    o.rank,
                    color,
                    nrm.as_vec3().to_array(),
                );
                list.push(f, &terms32[..ns]);
            }
            q += s.q.gx;
        }
        fragments
    }
}

impl Stage<'_> {
    /// The shadow mode's values at one pixel, from the interpolated
    /// attributes `v3(k)` (components k..k+3): the base colour (ambient,
    /// unclamped), the unit normal facing the viewer, and each
    /// shadow-casting light's term into `terms`, for the masks to weigh.
    #[inline(always)]
    fn split_pixel(
        &self,
        o: &Prepared,
        s: &Setup,
        v3: impl Fn(usize) -> DVec3,
        terms: &mut [DVec3],
    ) -> (DVec3, DVec3) {
        match self.ctx.shading {
            Shading::Flat => {
                terms.copy_from_slice(&s.flat_split[1..=terms.len()]);
                (s.flat_split[0], s.face_normal)
            }
            Shading::Gouraud => {
                for (k, term) in terms.iter_mut().enumerate() {
                    *term = v3(Attrs::SPLIT_BASE + Attrs::split_term(k));
                }
                let n = facing(s, v3(Attrs::SPLIT_NORMAL));
                (v3(Attrs::SPLIT_BASE), n)
            }
            Shading::Phong => {
                let (p, n) = (v3(Attrs::POSITION), facing(s, v3(Attrs::NORMAL)));
                let view = (self.ctx.eye - p).try_normalize().unwrap_or(n);
                (self.ctx.split_illuminate(&o.coeffs, p, n, view, terms), n)
            }
        }
    }
}

/// An interpolated normal turned to face the viewer (flipped on a back
/// face) and made unit; where it vanishes, the face normal (which the
/// setup has already turned to face the viewer).
#[inline(always)]
fn facing(s: &Setup, n: DVec3) -> DVec3 {
    let n = if s.back { -n } else { n };
    n.try_normalize().unwrap_or(s.face_normal)
}

/// [`Shading`] as a const generic parameter of [`Stage::span`], so that
/// each method's span loop is compiled on its own.
pub(super) const FLAT: u8 = 0;

pub(super) const GOURAUD: u8 = 1;

pub(super) const PHONG: u8 = 2;

#[inline(always)]
pub(super) fn shading_of(k: u8) -> Shading {
    match k {
        FLAT => Shading::Flat,
        GOURAUD => Shading::Gouraud,
        _ => Shading::Phong,
    }
}

/// Spans [`spans_depth`] fills together.
const DEPTH_LANES: usize = 4;

/// Depth only, every span of a polygon: [`span_depth`] on each, the same
/// bits, but [`DEPTH_LANES`] spans of different rows at a time, so that
/// their chains of additions (each texel's depth is the previous one's
/// plus the step, one addition's latency a texel) run side by side.
pub(super) fn spans_depth(
    t: &mut Target<'_, '_>,
    s: &Setup,
    width: i32,
    spans: &[(i32, i32, i32)],
) -> u64 {
    let mut groups = spans.chunks_exact(DEPTH_LANES);
    let mut fragments = 0;
    for group in &mut groups {
        fragments += match lanes_of(t.y0, width, group) {
            Some(lanes) => lanes_depth(t.depth, s, lanes),
            None => group
                .iter()
                .map(|&(row, x0, x1)| span_depth(t, s, width, row, x0, x1))
                .sum(),
        };
    }
    for &(row, x0, x1) in groups.remainder() {
        fragments += span_depth(t, s, width, row, x0, x1);
    }
    fragments
}

/// A lane of [`lanes_depth`]: the span's row and first column, where it
/// starts in the band and how many texels it covers.
type Lane = (i32, i32, usize, usize);

/// The spans of `group` as lanes, if they lie one after another in the
/// band without overlapping (the rows of one polygon, top down); `None`
/// otherwise, to be filled one by one.
fn lanes_of(y0: i32, width: i32, group: &[(i32, i32, i32)]) -> Option<[Lane; DEPTH_LANES]> {
    let mut lanes = [(0, 0, 0, 0); DEPTH_LANES];
    let mut end = 0usize;
    for (lane, &(row, x0, x1)) in lanes.iter_mut().zip(group) {
        let at = ((row - y0) * width + x0) as usize;
        let len = (x1 - x0).max(0) as usize;
        if at < end {
            return None;
        }
        end = at + len;
        *lane = (row, x0, at, len);
    }
    Some(lanes)
}

/// The depth writes of [`span_depth`] for each lane, the lanes' texels
/// interleaved: each lane's depths are its own chain of additions, as
/// there, and the lanes never share a texel, so every texel ends with the
/// same value and the count of writes is the same.
fn lanes_depth(depth: &mut [f32], s: &Setup, lanes: [Lane; DEPTH_LANES]) -> u64 {
    let gx = s.q.gx;
    let mut q = lanes.map(|(row, x0, _, _)| s.basis.at(&s.q, x0, row));
    // Each lane's texels, cut from the band in order.
    let mut rest = depth;
    let mut done = 0;
    let mut rows: [&mut [f32]; DEPTH_LANES] = Default::default();
    for (row, &(_, _, at, len)) in rows.iter_mut().zip(&lanes) {
        let (_, tail) = std::mem::take(&mut rest).split_at_mut(at - done);
        let (mine, tail) = tail.split_at_mut(len);
        (*row, rest, done) = (mine, tail, at + len);
    }
    let common = rows.iter().map(|r| r.len()).min().unwrap_or(0);
    let mut fragments = 0u64;
    let mut write = |d: &mut f32, q: &mut f64| {
        let qf = *q as f32;
        let nearer = qf > *d;
        *d = if nearer { qf } else { *d };
        fragments += u64::from(nearer);
        *q += gx;
    };
    for i in 0..common {
        for (row, q) in rows.iter_mut().zip(&mut q) {
            write(&mut row[i], q);
        }
    }
    for (row, q) in rows.iter_mut().zip(&mut q) {
        for d in &mut row[common..] {
            write(d, q);
        }
    }
    fragments
}

/// Depth only: the light passes.
pub(super) fn span_depth(
    t: &mut Target<'_, '_>,
    s: &Setup,
    width: i32,
    row: i32,
    x0: i32,
    x1: i32,
) -> u64 {
    let base = ((row - t.y0) * width) as usize;
    let mut q = s.basis.at(&s.q, x0, row);
    let mut fragments = 0;
    for d in &mut t.depth[base + x0 as usize..base + x1 as usize] {
        let qf = q as f32;
        if qf > *d {
            *d = qf;
            fragments += 1;
        }
        q += s.q.gx;
    }
    fragments
}

/// A light's transparency span: texels in front of the depth map are
/// appended to the band's list.
#[expect(
    clippy::too_many_arguments,
    reason = "per span of a light's depth pass, the innermost call before the pixel loop"
)]
pub(super) fn span_depth_fragments(
    y0: i32,
    depth: &[f32],
    list: &mut BandLists<ShadowFragment>,
    o: &Prepared,
    s: &Setup,
    width: i32,
    row: i32,
    x0: i32,
    x1: i32,
) -> u64 {
    let base = ((row - y0) * width) as usize;
    let first = (y0 as usize) * (width as usize) + base;
    let mut q = s.basis.at(&s.q, x0, row);
    let mut fragments = 0;
    for x in x0 as usize..x1 as usize {
        let qf = q as f32;
        if qf > depth[base + x] {
            let f = ShadowFragment {
                texel: (first + x) as u32,
                q: qf,
                rank: o.rank,
                object: o.id as u32,
            };
            list.push(f, &[]);
            fragments += 1;
        }
        q += s.q.gx;
    }
    fragments
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::interp::Plane;

    /// A band of `rows` × `width` with scattered depths, a setup whose
    /// depth plane has steps of awkward bits, and spans one a row (some
    /// empty, some at the band's edges) or, with `repeat`, rows repeated.
    fn case(
        seed: u64,
        width: i32,
        rows: i32,
        repeat: bool,
    ) -> (Vec<f32>, Setup, Vec<(i32, i32, i32)>) {
        let mut state = seed | 1;
        let mut next = move |m: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state % m
        };
        let depth: Vec<f32> = (0..width * rows)
            .map(|_| next(1000) as f32 / 1000.0 * 0.7)
            .collect();
        let setup = Setup {
            q: Plane {
                v0: 0.3 + next(1000) as f64 / 3000.0,
                gx: (next(2001) as f64 - 1000.0) / 7.0e5 / 3.0,
                gy: (next(2001) as f64 - 1000.0) / 9.0e5 / 7.0,
            },
            ..Setup::default()
        };
        let spans = (0..rows)
            .map(|r| {
                let row = if repeat { r / 2 } else { r };
                let a = next(width as u64 + 1) as i32;
                let b = next(width as u64 + 1) as i32;
                (row, a.min(b), a.max(b))
            })
            .collect();
        (depth, setup, spans)
    }

    #[test]
    fn spans_filled_side_by_side_are_filled_one_by_one() {
        for seed in 0..40 {
            let (width, rows) = (37 + seed as i32, 11);
            let repeat = seed % 5 == 4;
            let (start, setup, spans) = case(seed * 7919 + 3, width, rows, repeat);
            let fill = |each: bool| {
                let mut depth = start.clone();
                let mut terms = Vec::new();
                let mut t = Target {
                    y0: 5,
                    color: &mut [],
                    depth: &mut depth,
                    normal: &mut [],
                    terms: &mut terms,
                };
                let spans: Vec<_> = spans.iter().map(|&(r, a, b)| (r + 5, a, b)).collect();
                let n = if each {
                    spans
                        .iter()
                        .map(|&(r, a, b)| span_depth(&mut t, &setup, width, r, a, b))
                        .sum()
                } else {
                    spans_depth(&mut t, &setup, width, &spans)
                };
                (depth, n)
            };
            let (one, n1) = fill(true);
            let (lanes, n2) = fill(false);
            assert_eq!(n1, n2, "seed {seed}: count of writes");
            assert!(n1 > 0, "seed {seed}: the case writes");
            let bits = |d: &[f32]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&one), bits(&lanes), "seed {seed}");
        }
    }
}
