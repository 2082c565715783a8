//! Pass 1 of the raster stage: fixed chunks of triangles (the partition
//! never depends on the thread count) are trivially rejected, clipped in
//! homogeneous space where they cross the clip volume, culled by their
//! snapped area and sorted into bands of rows, in scene order.
//!
//! What it does not do: coverage or shading (module `fill`).

use crate::clip::{in_range, ClipVertex, MAX_ATTRS, MAX_POLY};
use crate::raster::{first_row, is_front, signed_area2, Point};

use super::fill::{Mode, Stage, Which};
use super::prepare::Prepared;
use super::vertex::Verts;
use super::BAND_ROWS;

/// Triangles per chunk of the binning pass. Fixed, so the partition never
/// depends on the thread count.
pub(super) const CHUNK_TRIS: usize = 8192;

/// Bin entry flag: the polygon is a back face (of a two-sided object).
pub(super) const BACK: u32 = 1 << 31;

/// Bin entry flag: the entry indexes the chunk's clipped polygons.
pub(super) const CLIPPED: u32 = 1 << 30;

/// Bin entry: the bits holding the triangle or clipped-polygon index.
pub(super) const INDEX_MASK: u32 = CLIPPED - 1;

/// A run of one object's triangles, binned together.
#[derive(Debug, Clone, Copy)]
pub(super) struct Chunk {
    pub(super) object: usize,
    pub(super) start: usize,
    pub(super) end: usize,
}

/// A chunk's polygons sorted into bands: entries are triangle indices (or
/// clipped-polygon indices) with flags, in scene order within each band.
#[derive(Default)]
pub(super) struct Bins {
    pub(super) per_band: Vec<Vec<u32>>,
    pub(super) clipped: Vec<(Poly, [u32; 3])>,
}

/// A polygon ready to fill: snapped points, 1/w and raw attributes.
#[derive(Clone, Copy)]
pub(super) struct Poly {
    pub(super) n: usize,
    pub(super) pts: [Point; MAX_POLY],
    pub(super) q: [f64; MAX_POLY],
    pub(super) attrs: [[f64; MAX_ATTRS]; MAX_POLY],
}

/// The chunks of [`CHUNK_TRIS`] triangles of the objects `which` selects,
/// in scene order; a camera pass (`mode` not a light's) leaves out the
/// objects culled as wholly outside the view.
pub(super) fn chunks_of(objects: &[Prepared], which: Which, mode: Mode) -> Vec<Chunk> {
    let mut chunks = Vec::new();
    for (object, o) in objects.iter().enumerate() {
        if !which.takes(o) || o.culled && !mode.is_light_pass() {
            continue;
        }
        let n = o.mesh.triangles.len();
        let mut start = 0;
        while start < n {
            let end = (start + CHUNK_TRIS).min(n);
            chunks.push(Chunk { object, start, end });
            start = end;
        }
    }
    chunks
}

/// Whether a polygon of snapped signed area `area2` is drawn, and if so
/// whether as a back face: `None` for degenerate polygons and culled back
/// faces.
#[inline]
pub(super) fn facing(o: &Prepared, area2: i128, mode: Mode) -> Option<bool> {
    if area2 == 0 {
        return None;
    }
    let back = is_front(area2) == o.mirrored;
    // A light's pass keeps both faces: a one-sided surface still casts a
    // shadow from behind.
    if back && !o.two_sided && !mode.all_faces() {
        None
    } else {
        Some(back)
    }
}

impl Stage<'_> {
    /// Bands `b0..=b1` covered by rows `lo..hi` and columns `cl..ch`
    /// clamped to the image, or `None` when no pixel centre can be covered.
    #[inline]
    pub(super) fn bands_of(&self, pts: &[Point]) -> Option<(usize, usize)> {
        let (mut x0, mut x1, mut y0, mut y1) = (pts[0].x, pts[0].x, pts[0].y, pts[0].y);
        for p in &pts[1..] {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        let lo = first_row(y0).max(0);
        let hi = first_row(y1).min(i64::from(self.height));
        if lo >= hi || first_row(x0).max(0) >= first_row(x1).min(i64::from(self.width)) {
            return None;
        }
        Some((
            (lo / i64::from(BAND_ROWS)) as usize,
            ((hi - 1) / i64::from(BAND_ROWS)) as usize,
        ))
    }

    /// Pass 1 for one chunk: trivial rejection, clipping, back-face culling
    /// and binning.
    pub(super) fn bin(&self, chunk: Chunk, bins: &mut Bins) {
        bins.per_band.resize_with(self.nbands, Vec::new);
        for b in &mut bins.per_band {
            b.clear();
        }
        bins.clipped.clear();
        let o = &self.objects[chunk.object];
        let v = &self.verts[chunk.object];
        let (code, screen) = (&v.code[..], &v.screen[..]);
        let tris = &o.mesh.triangles[chunk.start..chunk.end];
        for (ti, &tri) in (chunk.start..).zip(tris) {
            let [a, b, c] = tri.map(|i| i as usize);
            let (ca, cb, cc) = (code[a], code[b], code[c]);
            if ca | cb | cc == 0 {
                let pts = [screen[a].p, screen[b].p, screen[c].p];
                let Some(back) = facing(o, signed_area2(&pts), self.mode) else {
                    continue;
                };
                let Some((b0, b1)) = self.bands_of(&pts) else {
                    continue;
                };
                let entry = ti as u32 | if back { BACK } else { 0 };
                if b0 == b1 {
                    bins.per_band[b0].push(entry);
                } else {
                    for band in &mut bins.per_band[b0..=b1] {
                        band.push(entry);
                    }
                }
            } else if ca & cb & cc == 0 {
                self.bin_clipped(o, v, tri, ca | cb | cc, bins);
            }
        }
    }

    pub(super) fn bin_clipped(
        &self,
        o: &Prepared,
        v: &Verts,
        tri: [u32; 3],
        planes: u8,
        bins: &mut Bins,
    ) {
        let na = v.n_attrs;
        let input = tri.map(|i| {
            let i = i as usize;
            ClipVertex {
                pos: v.clip(o, i),
                attrs: v.attrs_of(o, self.ctx, i),
            }
        });
        if !input.iter().all(|c| in_range(c, na)) {
            return;
        }
        let mut out = [input[0]; MAX_POLY];
        let n = self.geo.vol.clip(&input, planes, na, &mut out);
        if n < 3 {
            return;
        }
        let mut poly = Poly {
            n,
            pts: [Point::default(); MAX_POLY],
            q: [0.0; MAX_POLY],
            attrs: [[0.0; MAX_ATTRS]; MAX_POLY],
        };
        for (k, v) in out[..n].iter().enumerate() {
            let s = self.geo.project(v.pos);
            poly.pts[k] = s.p;
            poly.q[k] = s.q;
            poly.attrs[k] = v.attrs;
        }
        let Some(back) = facing(o, signed_area2(&poly.pts[..n]), self.mode) else {
            return;
        };
        let Some((b0, b1)) = self.bands_of(&poly.pts[..n]) else {
            return;
        };
        let entry = bins.clipped.len() as u32 | CLIPPED | if back { BACK } else { 0 };
        bins.clipped.push((poly, tri));
        for band in &mut bins.per_band[b0..=b1] {
            band.push(entry);
        }
    }
}
