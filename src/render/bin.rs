//! Pass 1 of the raster stage: fixed chunks of triangles (the partition
//! never depends on the thread count) are trivially rejected, clipped in
//! homogeneous space where they cross the clip volume, culled by their
//! snapped area and sorted into bands of rows, in scene order.
//!
//! What it does not do: coverage or shading (module `fill`).

use crate::clip::{in_range, ClipVertex, MAX_ATTRS, MAX_POLY};
use crate::raster::{first_row, is_front, signed_area2, Point, SUBPIXEL_BITS};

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
    /// Per band, the pixels its polygons cover, estimated (only to
    /// balance the bands among threads; no pixel depends on it).
    pub(super) area: Vec<u64>,
}

impl Bins {
    /// Adds a polygon of snapped signed area `area2` spanning bands
    /// `b0..=b1` of an image of `size` pixels to the area estimate. In one
    /// band, its area up to the band's pixels; across bands inside the
    /// image, its area shared as its bounding box's rows fall in them;
    /// reaching beyond the image, its area clipped to each band's rows and
    /// the image's columns.
    #[inline]
    fn add_area(&mut self, pts: &[Point], area2: i128, (b0, b1): (usize, usize), size: (i32, i32)) {
        let px = area2.unsigned_abs() >> (2 * SUBPIXEL_BITS + 1);
        if b0 == b1 {
            let band = (size.0 as u64) * BAND_ROWS as u64;
            self.area[b0] += px.min(u128::from(band)) as u64;
            return;
        }
        self.add_area_across(pts, px, (b0, b1), size);
    }

    /// [`Bins::add_area`] of a polygon of `px` pixels across bands.
    fn add_area_across(
        &mut self,
        pts: &[Point],
        px: u128,
        (b0, b1): (usize, usize),
        size: (i32, i32),
    ) {
        let (mut y0, mut y1) = (pts[0].y, pts[0].y);
        let mut inside = true;
        for p in pts {
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
            inside &= p.x >= 0 && p.x <= size.0 << SUBPIXEL_BITS;
        }
        inside &= y0 >= 0 && y1 <= size.1 << SUBPIXEL_BITS;
        let band = BAND_ROWS << SUBPIXEL_BITS;
        let tall = u128::from((y1 - y0).max(1).unsigned_abs());
        for (b, a) in (b0..).zip(&mut self.area[b0..=b1]) {
            *a += if inside {
                let top = (b as i32 * band).max(y0);
                let bottom = ((b as i32 + 1) * band).min(y1);
                let rows = u128::from((bottom - top).max(0).unsigned_abs());
                (px * rows / tall) as u64
            } else {
                let rows = (
                    b as f64 * f64::from(BAND_ROWS),
                    (b + 1) as f64 * f64::from(BAND_ROWS),
                );
                area_within(pts, (0.0, f64::from(size.0)), rows).round() as u64
            };
        }
    }
}

/// The area in pixels of the polygon `pts` within the rectangle of
/// columns `xs` and rows `ys` (Sutherland–Hodgman against its four sides,
/// then the shoelace formula).
fn area_within(pts: &[Point], xs: (f64, f64), ys: (f64, f64)) -> f64 {
    // Each side adds at most one vertex to a convex or simple polygon's
    // crossing count; the room is the most vertices plus the four sides.
    const ROOM: usize = MAX_POLY + 4;
    let scale = 1.0 / f64::from(1u32 << SUBPIXEL_BITS);
    let mut poly = [(0.0f64, 0.0f64); ROOM];
    let mut n = pts.len().min(MAX_POLY);
    for (o, p) in poly.iter_mut().zip(&pts[..n]) {
        *o = (f64::from(p.x) * scale, f64::from(p.y) * scale);
    }
    let sides: [(bool, f64, f64); 4] = [
        (true, xs.0, 1.0),
        (true, xs.1, -1.0),
        (false, ys.0, 1.0),
        (false, ys.1, -1.0),
    ];
    for (is_x, at, sign) in sides {
        let dist = |p: (f64, f64)| sign * (if is_x { p.0 } else { p.1 } - at);
        let mut out = [(0.0f64, 0.0f64); ROOM];
        let mut m = 0;
        for k in 0..n {
            let (p, q) = (poly[k], poly[(k + 1) % n]);
            let (dp, dq) = (dist(p), dist(q));
            if dp >= 0.0 && m < ROOM {
                out[m] = p;
                m += 1;
            }
            if (dp >= 0.0) != (dq >= 0.0) && m < ROOM {
                let t = dp / (dp - dq);
                out[m] = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
                m += 1;
            }
        }
        (poly, n) = (out, m);
        if n < 3 {
            return 0.0;
        }
    }
    let mut twice = 0.0;
    for k in 0..n {
        let (p, q) = (poly[k], poly[(k + 1) % n]);
        twice += p.0 * q.1 - q.0 * p.1;
    }
    (twice * 0.5).abs()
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
        // Lists of bands beyond this pass's are kept with their buffers.
        if bins.per_band.len() < self.nbands {
            bins.per_band.resize_with(self.nbands, Vec::new);
        }
        for b in &mut bins.per_band {
            b.clear();
        }
        bins.area.clear();
        bins.area.resize(self.nbands, 0);
        bins.clipped.clear();
        let o = &self.objects[chunk.object];
        let v = &self.verts[chunk.object];
        // A light pass limited to where the object may shadow (module
        // `footprint`): its polygons are binned only into those bands.
        let (lo, hi) = match self.limits {
            None => (0, usize::MAX),
            Some(l) => match l.object_bands.get(chunk.object).copied().flatten() {
                Some(bands) => bands,
                None => return,
            },
        };
        let (code, screen) = (&v.code[..], &v.screen[..]);
        let tris = &o.mesh.triangles[chunk.start..chunk.end];
        for (ti, &tri) in (chunk.start..).zip(tris) {
            let [a, b, c] = tri.map(|i| i as usize);
            let (ca, cb, cc) = (code[a], code[b], code[c]);
            if ca | cb | cc == 0 {
                let pts = [screen[a].p, screen[b].p, screen[c].p];
                let area2 = signed_area2(&pts);
                let Some(back) = facing(o, area2, self.mode) else {
                    continue;
                };
                let Some((b0, b1)) = self.bands_of(&pts) else {
                    continue;
                };
                let (b0, b1) = (b0.max(lo), b1.min(hi));
                if b0 > b1 {
                    continue;
                }
                bins.add_area(&pts, area2, (b0, b1), (self.width, self.height));
                v.mark([a, b, c]);
                let entry = ti as u32 | if back { BACK } else { 0 };
                if b0 == b1 {
                    bins.per_band[b0].push(entry);
                } else {
                    for band in &mut bins.per_band[b0..=b1] {
                        band.push(entry);
                    }
                }
            } else if ca & cb & cc == 0 {
                self.bin_clipped(o, v, tri, ca | cb | cc, (lo, hi), bins);
            }
        }
    }

    pub(super) fn bin_clipped(
        &self,
        o: &Prepared,
        v: &Verts,
        tri: [u32; 3],
        planes: u8,
        (lo, hi): (usize, usize),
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
        let area2 = signed_area2(&poly.pts[..n]);
        let Some(back) = facing(o, area2, self.mode) else {
            return;
        };
        let Some((b0, b1)) = self.bands_of(&poly.pts[..n]) else {
            return;
        };
        let (b0, b1) = (b0.max(lo), b1.min(hi));
        if b0 > b1 {
            return;
        }
        bins.add_area(&poly.pts[..n], area2, (b0, b1), (self.width, self.height));
        let entry = bins.clipped.len() as u32 | CLIPPED | if back { BACK } else { 0 };
        bins.clipped.push((poly, tri));
        for band in &mut bins.per_band[b0..=b1] {
            band.push(entry);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(x: f64, y: f64) -> Point {
        Point {
            x: (x * 256.0) as i32,
            y: (y * 256.0) as i32,
        }
    }

    #[test]
    fn the_area_within_a_rectangle_is_the_clipped_polygons() {
        let tri = [pt(0.0, 0.0), pt(10.0, 0.0), pt(0.0, 10.0)];
        // Wholly inside: the triangle's own area.
        assert_eq!(area_within(&tri, (0.0, 100.0), (0.0, 100.0)), 50.0);
        // The rows 0..5 of it: a trapezoid of 5·(10 + 5)/2.
        assert_eq!(area_within(&tri, (0.0, 100.0), (0.0, 5.0)), 37.5);
        // The columns 0..5 the same by symmetry.
        assert_eq!(area_within(&tri, (0.0, 5.0), (0.0, 100.0)), 37.5);
        // Beside it: nothing.
        assert_eq!(area_within(&tri, (20.0, 30.0), (0.0, 100.0)), 0.0);
        // A square far larger than the rectangle: the rectangle's area.
        let big = [pt(-1e6, -1e6), pt(1e6, -1e6), pt(1e6, 1e6), pt(-1e6, 1e6)];
        assert_eq!(
            area_within(&big, (0.0, 1920.0), (32.0, 64.0)),
            1920.0 * 32.0
        );
    }

    #[test]
    fn a_band_counts_the_pixels_of_the_polygons_in_it() {
        let mut bins = Bins {
            area: vec![0; 4],
            ..Bins::default()
        };
        // A small triangle in band 0: its area (rounded down).
        let tri = [pt(1.0, 1.0), pt(11.0, 1.0), pt(1.0, 11.0)];
        bins.add_area(&tri, signed_area2(&tri), (0, 0), (64, 128));
        assert_eq!(bins.area, [50, 0, 0, 0]);
        // A quad over the whole image and beyond, in every band: each
        // band's own 64 × 32 pixels, not the quad's huge area shared out.
        let big = [pt(-1e5, -1e5), pt(1e5, -1e5), pt(1e5, 1e5), pt(-1e5, 1e5)];
        bins.add_area(&big, signed_area2(&big), (0, 3), (64, 128));
        assert_eq!(bins.area, [50 + 2048, 2048, 2048, 2048]);
        // A 64 × 48 rectangle inside the image from row 16: its pixels
        // shared as its rows fall in bands 0 and 1.
        let rect = [pt(0.0, 16.0), pt(64.0, 16.0), pt(64.0, 64.0), pt(0.0, 64.0)];
        bins.add_area(&rect, signed_area2(&rect), (0, 1), (64, 128));
        assert_eq!(bins.area, [50 + 2048 + 1024, 2048 + 2048, 2048, 2048]);
    }
}
