//! The spans: depth test and shading of the pixels `x0..x1` of one scan
//! line, in each mode (colour, the shadow mode's split terms, depth only,
//! and the transparency fragment modes).
//!
//! What it does not do: coverage or setup (module `fill`).

use glam::DVec3;

use crate::scene::Shading;
use crate::shade::{clamp_rgb, phong4, Attrs, Batch, LANES, MAX_SHADOWED};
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
    /// term, for the masks to be applied later.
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
