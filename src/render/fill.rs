//! Pass 2 of the raster stage and its driver: every thread fills a
//! contiguous run of bands of about equal estimated work (fixed by the
//! bins, see [`band_owners`]), each band's polygons chunk by chunk in
//! scene order: coverage by the scanline fill, then, only if a pixel
//! centre is covered, the interpolation setup and the spans (module
//! `span`).
//!
//! What it does not do: binning (module `bin`) or the per-pixel work of a
//! span.

use glam::DVec3;

use crate::clip::MAX_ATTRS;
use crate::parallel;
use crate::raster::interp::{Basis, Plane};
use crate::raster::{fill_polygon, Point, MAX_VERTICES};
use crate::scene::Shading;
use crate::shade::{face_normal, Attrs, ShadeContext, MAX_SHADOWED};
use crate::transparency::{BandLists, Fragment, ShadowFragment};

use super::bin::{chunks_of, Bins, Chunk, Poly, BACK, CLIPPED, INDEX_MASK};
use super::footprint::Footprint;
use super::prepare::Prepared;
use super::span::{span_depth, span_depth_fragments, spans_depth, FLAT, GOURAUD, PHONG};
use super::vertex::{light_needed, Geometry, ScreenVertex, Verts};
use super::BAND_ROWS;

/// Planes a setup holds: Phong's 6, or in the shadow mode the normal plus
/// the base colour and one term per shadow-casting light.
pub(super) const MAX_PLANES: usize = Attrs::MAX_PLANES;

/// Per-polygon interpolation and shading state, made on its first span.
/// One per band, reused: nothing here is cleared per polygon.
pub(super) struct Setup {
    pub(super) basis: Basis,
    pub(super) q: Plane,
    pub(super) attrs: [Plane; MAX_PLANES],
    pub(super) flat: [f32; 3],
    pub(super) face_normal: DVec3,
    pub(super) back: bool,
    /// Flat shading in the shadow mode: the base and the terms.
    pub(super) flat_split: [DVec3; MAX_SHADOWED + 1],
    /// Scratch: the fitted vertices' attributes.
    pub(super) a3: [[f64; MAX_PLANES]; 3],
    /// Scratch: one vertex's attributes.
    pub(super) gather: [f64; MAX_ATTRS],
}

impl Default for Setup {
    fn default() -> Self {
        Setup {
            basis: Basis::default(),
            q: Plane::default(),
            attrs: [Plane::default(); MAX_PLANES],
            flat: [0.0; 3],
            face_normal: DVec3::ZERO,
            back: false,
            flat_split: [DVec3::ZERO; MAX_SHADOWED + 1],
            a3: [[0.0; MAX_PLANES]; 3],
            gather: [0.0; MAX_ATTRS],
        }
    }
}

/// The pixels of one band a polygon is shaded into.
pub(super) struct Target<'b, 'a> {
    pub(super) y0: i32,
    pub(super) color: &'b mut [[f32; 3]],
    pub(super) depth: &'b mut [f32],
    pub(super) normal: &'b mut [[f32; 3]],
    pub(super) terms: &'b mut Vec<&'a mut [[f32; 3]]>,
}

/// What a raster pass writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Mode {
    /// Final colours.
    Color,
    /// The shadow mode: base colour, normal and per-light terms.
    Split,
    /// Depth only (a light's hidden-surface pass): no shading, no culling.
    Depth,
    /// A light's transparency pass: fragments in front of the depth map
    /// are appended to the band's list; no shading, no culling.
    DepthFragments,
    /// The camera's transparency pass: fragments in front of the depth
    /// are shaded (as `Color`, or as `Split` in the shadow mode) and
    /// appended to the band's fragment list; the frame is not written.
    Fragments,
}

impl Mode {
    /// Whether the mode appends to fragment lists rather than writing the
    /// frame (which it then only reads the depth of).
    pub(super) fn appends(self) -> bool {
        matches!(self, Mode::Fragments | Mode::DepthFragments)
    }

    /// Whether the pass is a light's (its hidden-surface or transparency
    /// pass), not the camera's.
    pub(super) fn is_light_pass(self) -> bool {
        matches!(self, Mode::Depth | Mode::DepthFragments)
    }

    /// Whether both faces are drawn whatever the object says.
    pub(super) fn all_faces(self) -> bool {
        matches!(self, Mode::Depth | Mode::DepthFragments)
    }
}

/// Which objects a raster pass draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Which {
    /// Every object (a scene without transparency).
    All,
    /// Those with k_t = 0.
    Opaque,
    /// Those with k_t > 0.
    Transparent,
}

impl Which {
    pub(super) fn takes(self, o: &Prepared) -> bool {
        match self {
            Which::All => true,
            Which::Opaque => !o.transparent,
            Which::Transparent => o.transparent,
        }
    }
}

/// Where the fragment modes append: one list per band.
pub(super) enum Sinks<'s> {
    None,
    Camera(&'s mut [BandLists<Fragment>]),
    Light(&'s mut [BandLists<ShadowFragment>]),
}

impl<'s> Sinks<'s> {
    /// One [`Sink`] per band, in band order.
    pub(super) fn per_band(self) -> Box<dyn Iterator<Item = Sink<'s>> + 's> {
        match self {
            Sinks::None => Box::new(std::iter::repeat_with(|| Sink::None)),
            Sinks::Camera(b) => Box::new(b.iter_mut().map(Sink::Camera)),
            Sinks::Light(b) => Box::new(b.iter_mut().map(Sink::Light)),
        }
    }
}

/// A band's fragment list, if the pass makes fragments.
pub(super) enum Sink<'a> {
    None,
    Camera(&'a mut BandLists<Fragment>),
    Light(&'a mut BandLists<ShadowFragment>),
}

/// The buffers a raster pass writes, each `width × height` (or empty when
/// the mode does not write it).
pub(crate) struct Targets<'f> {
    pub color: &'f mut [[f32; 3]],
    pub depth: &'f mut [f32],
    pub normal: &'f mut [[f32; 3]],
    pub terms: Vec<&'f mut [[f32; 3]]>,
}

/// One band of rows of the frame, with its thread's span buffer.
pub(super) struct Band<'a> {
    pub(super) y0: i32,
    pub(super) y1: i32,
    pub(super) color: &'a mut [[f32; 3]],
    pub(super) depth: &'a mut [f32],
    pub(super) normal: &'a mut [[f32; 3]],
    pub(super) terms: Vec<&'a mut [[f32; 3]]>,
    pub(super) sink: Sink<'a>,
    pub(super) spans: &'a mut [(i32, i32, i32); SPAN_BUFFER],
    pub(super) setup: &'a mut Setup,
}

impl Band<'_> {
    /// The same band writing its depth to `depth` (as long) instead.
    fn with_depth<'b>(&'b mut self, depth: &'b mut [f32]) -> Band<'b> {
        Band {
            y0: self.y0,
            y1: self.y1,
            color: &mut *self.color,
            depth,
            normal: &mut *self.normal,
            terms: self.terms.iter_mut().map(|t| &mut **t).collect(),
            sink: match &mut self.sink {
                Sink::None => Sink::None,
                Sink::Camera(l) => Sink::Camera(l),
                Sink::Light(l) => Sink::Light(l),
            },
            spans: &mut *self.spans,
            setup: &mut *self.setup,
        }
    }
}

/// What the raster stage reads, shared by all threads.
pub(super) struct Stage<'g> {
    pub(super) objects: &'g [Prepared],
    pub(super) verts: &'g [Verts],
    pub(super) ctx: &'g ShadeContext,
    pub(super) geo: &'g Geometry,
    pub(super) width: i32,
    pub(super) height: i32,
    pub(super) nbands: usize,
    pub(super) mode: Mode,
    /// Where a light pass draws (module `footprint`); `None`: everywhere.
    pub(super) limits: Option<&'g Footprint>,
}

/// One run of the raster stage: what is drawn, from where, how.
pub(super) struct Pass<'a> {
    /// The prepared objects, in scene order.
    pub objects: &'a [Prepared],
    /// Their vertex stage output for this view.
    pub verts: &'a [Verts],
    /// The shading the spans evaluate.
    pub ctx: &'a ShadeContext,
    /// The view's clip volume and viewport.
    pub geo: &'a Geometry,
    /// Worker threads.
    pub threads: usize,
    /// The target's width and height in pixels (texels).
    pub size: (u32, u32),
    /// What the spans write.
    pub mode: Mode,
    /// Which objects take part.
    pub which: Which,
    /// The colour of pixels nothing covers.
    pub background: [f32; 3],
    /// Whether each band's depth is stored in tiles once filled (a
    /// light's map, see `shadow_map::tiled_index`); the pass's last.
    pub tile_depth: bool,
    /// A light's depth pass: the bands each object is drawn in and the
    /// bands filled at all (module `footprint`); `None`: all of them.
    pub limits: Option<&'a Footprint>,
}

/// The raster stage's buffers, kept between passes and frames so that a
/// pass fills memory an earlier one faulted in: each chunk's bins, each
/// band's span buffer and set-up, and each thread's rows of a light's
/// band.
#[derive(Default)]
pub(super) struct RasterBuffers {
    pub(super) bins: Vec<Bins>,
    spans: Vec<[(i32, i32, i32); SPAN_BUFFER]>,
    setups: Vec<Setup>,
    rows: Vec<Vec<f32>>,
}

/// One thread's bands (with their indices) and its buffer of a light
/// band's rows.
type ThreadBands<'b, 'r> = (Vec<(usize, Band<'b>)>, &'r mut Vec<f32>);

/// Rasterizes the objects `which` selects into `targets` (or, in the
/// fragment modes, into `sinks`, reading the targets' depth): bins in
/// parallel, then fills the bands. Returns the number of fragments that
/// passed the depth test.
pub(super) fn raster_stage(
    pass: &Pass<'_>,
    targets: Targets<'_>,
    sinks: Sinks<'_>,
    buffers: &mut RasterBuffers,
) -> u64 {
    let RasterBuffers {
        bins,
        spans: span_buffers,
        setups,
        rows: thread_rows,
    } = buffers;
    let &Pass {
        objects,
        verts,
        ctx,
        geo,
        threads,
        size: (w, h),
        mode,
        which,
        background,
        tile_depth,
        limits,
    } = pass;
    let nbands = (h as usize).div_ceil(BAND_ROWS as usize);
    let stage = Stage {
        objects,
        verts,
        ctx,
        geo,
        width: w as i32,
        height: h as i32,
        nbands,
        mode,
        limits,
    };
    // Pass 1: cull, clip and bin every chunk of triangles.
    let chunks = chunks_of(objects, which, mode);
    // Bins of chunks beyond this pass's (an earlier pass had more) are
    // kept with their buffers, unused.
    if bins.len() < chunks.len() {
        bins.resize_with(chunks.len(), Bins::default);
    }
    let bins = &mut bins[..chunks.len()];
    let mut work: Vec<(Chunk, &mut Bins)> = chunks.iter().copied().zip(bins.iter_mut()).collect();
    parallel::for_each(&mut work, threads, |(chunk, b)| stage.bin(*chunk, b));
    drop(work);
    // The vertices the bins use, lit four at a time where batched.
    light_needed(objects, verts, ctx, threads);
    // Pass 2: every thread fills its bands, chunk by chunk in scene order.
    let t = threads.clamp(1, nbands.max(1));
    let band_px = BAND_ROWS as usize * w as usize;
    if thread_rows.len() < t {
        thread_rows.resize_with(t, Vec::new);
    }
    let mut per_thread: Vec<ThreadBands<'_, '_>> = thread_rows
        .iter_mut()
        .take(t)
        .map(|rows| (Vec::new(), rows))
        .collect();
    let filled = limits.map(|l| &l.bands[..]);
    let per_pixel = pixel_cost(mode, ctx.shading);
    let owner = band_owners(bins, (nbands, filled), w as usize, t, per_pixel);
    // Every pass starts from the same state as with fresh buffers.
    span_buffers.clear();
    span_buffers.resize(nbands, [(0, 0, 0); SPAN_BUFFER]);
    setups.clear();
    setups.resize_with(nbands, Setup::default);
    let Targets {
        color,
        depth,
        normal,
        terms,
    } = targets;
    let mut color = color.chunks_mut(band_px);
    let mut normal = normal.chunks_mut(band_px);
    let mut terms: Vec<_> = terms.into_iter().map(|t| t.chunks_mut(band_px)).collect();
    let mut sinks = sinks.per_band();
    let bands = depth
        .chunks_mut(band_px)
        .zip(span_buffers.iter_mut())
        .zip(setups.iter_mut());
    for (b, ((d, spans), setup)) in bands.enumerate() {
        let y0 = b as i32 * BAND_ROWS;
        let band = Band {
            y0,
            y1: (y0 + BAND_ROWS).min(h as i32),
            color: color.next().unwrap_or_default(),
            depth: d,
            normal: normal.next().unwrap_or_default(),
            terms: terms
                .iter_mut()
                .map(|t| t.next().unwrap_or_default())
                .collect(),
            sink: sinks.next().unwrap_or(Sink::None),
            spans,
            setup,
        };
        per_thread[owner[b]].0.push((b, band));
    }
    let bins = &*bins;
    let chunks = &chunks;
    let stage = &stage;
    let work = |(mut bands, rows): ThreadBands<'_, '_>| -> u64 {
        let mut fragments = 0;
        for (b, band) in &mut bands {
            // A band no look-up reads is left as it is (module `footprint`).
            if left_out(filled, *b) {
                continue;
            }
            // The fragment modes read the depth of an earlier pass.
            let appends = stage.mode.appends();
            if !appends {
                clear_rows(band.color, w as usize, background);
                if !tile_depth {
                    band.depth.fill(0.0);
                }
                // The shadow mode's normals and terms are not cleared: they
                // are read only where the depth shows a pixel covered, and
                // a covered pixel's are written with its depth.
            }
            if !tile_depth {
                fragments += stage.fill_band(chunks, bins, *b, band);
                continue;
            }
            // A light's map: the band is filled row by row in a buffer of
            // its own (in cache), then written to the map in tiles once.
            rows.clear();
            if appends {
                rows.extend_from_slice(band.depth);
            } else {
                rows.resize(band.depth.len(), 0.0);
            }
            fragments += stage.fill_band(chunks, bins, *b, &mut band.with_depth(rows));
            crate::shadow_map::tile_rows(rows, band.depth, w as usize);
        }
        fragments
    };
    if t == 1 {
        return per_thread.into_iter().map(work).sum();
    }
    crate::parallel::map_threads(per_thread, work)
        .into_iter()
        .sum()
}

/// Which thread fills each band: `threads` contiguous runs of bands of
/// about equal estimated work. A band's work is counted in units of one
/// pixel cleared: each pixel its polygons cover (the bins' area
/// estimate) costs `per_pixel`, which is larger where every pixel
/// evaluates the lighting (see [`pixel_cost`]); each polygon binned into
/// it 64 for its set-up plus 32 pixels' worth for its spans' ends (a
/// Phong span's last batch of four is mostly padding). With 64 alone the
/// default scene's band of objects went to the thread with the floor:
/// 29.4 against 26.0 ms of one thread's band times. The estimate comes
/// from the bins alone, so the partition is fixed by the scene, never by
/// timing; and a band's pixels do not depend on which thread fills it.
/// A band left out (`filled` false) costs nothing.
/// Contiguous runs keep each thread's vertices and rows apart (bands
/// dealt out in turn made both threads work on neighbouring vertex data
/// and cost about a fifth more time on two threads).
fn band_owners(
    bins: &[Bins],
    (nbands, filled): (usize, Option<&[bool]>),
    width: usize,
    threads: usize,
    per_pixel: u64,
) -> Vec<usize> {
    let px = (BAND_ROWS as usize * width) as u64;
    let cost: Vec<u64> = (0..nbands)
        .map(|b| {
            if left_out(filled, b) {
                return 0;
            }
            let polys: usize = bins
                .iter()
                .map(|c| c.per_band.get(b).map_or(0, Vec::len))
                .sum();
            let covered: u64 = bins
                .iter()
                .map(|c| c.area.get(b).copied().unwrap_or(0))
                .sum();
            let per_polygon = 64 + 32 * per_pixel;
            px + per_polygon * polys as u64 + per_pixel.saturating_mul(covered)
        })
        .collect();
    let total: u64 = cost.iter().sum();
    let mut done = 0u64;
    let t = threads as u128;
    cost.iter()
        .map(|&c| {
            // The run holding this band's midpoint of work.
            let mid = done + c / 2;
            done += c;
            (u128::from(mid) * t / u128::from(total.max(1))).min(t - 1) as usize
        })
        .collect()
}

/// Whether band `b` is left out of a light pass limited to the bands its
/// look-ups read (`filled`, module `footprint`).
fn left_out(filled: Option<&[bool]>, b: usize) -> bool {
    filled.is_some_and(|f| !f.get(b).copied().unwrap_or(true))
}

/// The estimated cost of one covered pixel, in pixels cleared, for
/// [`band_owners`]: the lighting model evaluated per pixel (Phong in a
/// camera pass) costs about 30 clears; interpolating a colour about 2; a
/// light's depth pass about 2. Fitted by least squares to one thread's
/// time per band (default.toml: 31.6 for Phong; the two spheres over a
/// floor: 2.2 for Gouraud, where 4 had left one thread with 5.3 ms of
/// bands against the other's 3.3).
fn pixel_cost(mode: Mode, shading: Shading) -> u64 {
    match (mode.is_light_pass(), shading) {
        (true, _) => 2,
        (false, Shading::Phong) => 32,
        (false, _) => 2,
    }
}

/// Sets every pixel of a band of rows `width` wide to `value`: the first
/// row element by element, the others copied from it (a block copy, several
/// times faster than storing 12-byte pixels one by one).
pub(super) fn clear_rows(buf: &mut [[f32; 3]], width: usize, value: [f32; 3]) {
    if width == 0 || buf.is_empty() {
        return;
    }
    let (first, rest) = buf.split_at_mut(width.min(buf.len()));
    first.fill(value);
    for row in rest.chunks_mut(width) {
        row.copy_from_slice(&first[..row.len()]);
    }
}

/// Spans buffered per polygon and band before shading: one per scan line
/// of a band for the convex polygons the pipeline makes, and room for the
/// even-odd rule's worst case.
pub(super) const SPAN_BUFFER: usize = BAND_ROWS as usize * MAX_VERTICES / 2;

/// Where a polygon's vertices come from: an unclipped triangle of the
/// vertex stage's output, or a clipped polygon.
pub(super) enum Source<'p> {
    Tri {
        idx: [usize; 3],
        s: [ScreenVertex; 3],
    },
    Poly(&'p Poly),
}

/// The attribute indices a setup interpolates, as (first, count) runs.
pub(super) fn setup_runs(
    ctx: &ShadeContext,
    mode: Mode,
    o: &Prepared,
    back: bool,
) -> [(usize, usize); 2] {
    let flip = back && o.two_sided;
    let rgb = if flip { Attrs::BACK_RGB } else { Attrs::RGB };
    match (mode, ctx.shading) {
        (Mode::Depth | Mode::DepthFragments, _) | (_, Shading::Flat) => [(0, 0), (0, 0)],
        (_, Shading::Phong) => [(Attrs::POSITION, 6), (0, 0)],
        (Mode::Color, Shading::Gouraud) => [(rgb, 3), (0, 0)],
        // The colour, then the normal after all colours.
        (Mode::Fragments, Shading::Gouraud) if ctx.shadowed == 0 => {
            [(rgb, 3), (o.normal_at.unwrap_or(0), 3)]
        }
        (Mode::Split | Mode::Fragments, Shading::Gouraud) => {
            let side = Attrs::split_side(usize::from(flip), ctx.shadowed);
            [(Attrs::SPLIT_NORMAL, 3), (side, ctx.block())]
        }
    }
}

/// Interpolation planes and per-polygon shading for a polygon, made in
/// place. `false` for a polygon with no area. Inlined into each fill, as
/// when it had one caller.
#[expect(
    clippy::too_many_arguments,
    reason = "called per polygon on the fill's hot path and inlined into each fill: a struct of borrowed inputs would be built and torn down per polygon"
)]
#[inline(always)]
pub(super) fn make_setup(
    src: &Source<'_>,
    o: &Prepared,
    v: &Verts,
    tri: [u32; 3],
    back: bool,
    geo: &Geometry,
    ctx: &ShadeContext,
    mode: Mode,
    out: &mut Setup,
) -> bool {
    let runs = setup_runs(ctx, mode, o, back);
    let count = runs[0].1 + runs[1].1;
    // The three vertices the planes are fitted through: 1/w and the
    // attributes in use.
    let mut q3 = [0.0; 3];
    let basis = match src {
        Source::Tri { idx, s } => {
            let Some(basis) = Basis::new(&[s[0].p, s[1].p, s[2].p]) else {
                return false;
            };
            let na = v.n_attrs;
            // The common case (Gouraud colour of a one-sided object, Phong):
            // every attribute in order, written straight into place.
            let whole = runs[0] == (0, na) && runs[1].1 == 0 && na <= MAX_PLANES;
            for k in 0..3 {
                q3[k] = s[k].q;
                if whole {
                    v.attrs_into(o, ctx, idx[k], &mut out.a3[k][..na]);
                } else if count > 0 {
                    v.attrs_into(o, ctx, idx[k], &mut out.gather[..v.n_attrs]);
                    let mut at = 0;
                    for &(first, len) in &runs {
                        out.a3[k][at..at + len].copy_from_slice(&out.gather[first..first + len]);
                        at += len;
                    }
                }
            }
            basis
        }
        Source::Poly(p) => {
            let Some(basis) = Basis::new(&p.pts[..p.n]) else {
                return false;
            };
            for (k, &i) in basis.idx.iter().enumerate() {
                q3[k] = p.q[i];
                let mut at = 0;
                for &(first, len) in &runs {
                    out.a3[k][at..at + len].copy_from_slice(&p.attrs[i][first..first + len]);
                    at += len;
                }
            }
            basis
        }
    };
    out.q = basis.plane(q3[0], q3[1], q3[2]);
    let w = if geo.perspective { q3 } else { [1.0; 3] };
    let a3 = &out.a3;
    let fit = |k: usize| basis.plane(a3[0][k] * w[0], a3[1][k] * w[1], a3[2][k] * w[2]);
    if count == 3 {
        // A colour (the common case), unrolled.
        out.attrs[..3].copy_from_slice(&[fit(0), fit(1), fit(2)]);
    } else {
        for (k, plane) in out.attrs.iter_mut().enumerate().take(count) {
            *plane = fit(k);
        }
    }
    out.basis = basis;
    out.back = back;
    if mode.all_faces() || (mode == Mode::Color && ctx.shading == Shading::Gouraud) {
        return true;
    }
    let p = tri.map(|i| Verts::world(o, i as usize));
    let mut fnrm = face_normal(p);
    if o.mirrored != back {
        fnrm = -fnrm;
    }
    out.face_normal = fnrm;
    if ctx.shading == Shading::Flat {
        if mode == Mode::Split || (mode == Mode::Fragments && ctx.shadowed > 0) {
            let centroid = (p[0] + p[1] + p[2]) / 3.0;
            let view = (ctx.eye - centroid).try_normalize().unwrap_or(fnrm);
            let (head, tail) = out.flat_split.split_at_mut(1);
            head[0] =
                ctx.split_illuminate(&o.coeffs, centroid, fnrm, view, &mut tail[..ctx.shadowed]);
        } else {
            out.flat = ctx.flat_color(&o.coeffs, fnrm, p);
        }
    }
    true
}

impl Stage<'_> {
    /// Fills band `b` with every chunk's polygons binned into it, in
    /// scene order; the number of fragments appended.
    fn fill_band(&self, chunks: &[Chunk], bins: &[Bins], b: usize, band: &mut Band<'_>) -> u64 {
        let mut fragments = 0;
        for (chunk, cb) in chunks.iter().zip(bins) {
            fragments += if self.mode.appends() {
                self.fill_band_from::<true>(*chunk, cb, b, band)
            } else {
                self.fill_band_from::<false>(*chunk, cb, b, band)
            };
        }
        fragments
    }

    /// Pass 2: fills one chunk's polygons binned into band `b` (`FRAGMENTS`:
    /// in a fragment mode, appending to the band's list).
    pub(super) fn fill_band_from<const FRAGMENTS: bool>(
        &self,
        chunk: Chunk,
        bins: &Bins,
        b: usize,
        band: &mut Band<'_>,
    ) -> u64 {
        let Some(entries) = bins.per_band.get(b) else {
            return 0;
        };
        let o = &self.objects[chunk.object];
        let v = &self.verts[chunk.object];
        let mut fragments = 0;
        for &e in entries {
            let back = e & BACK != 0;
            let index = (e & INDEX_MASK) as usize;
            if e & CLIPPED != 0 {
                let (poly, tri) = &bins.clipped[index];
                let (pts, src) = (&poly.pts[..poly.n], Source::Poly(poly));
                fragments += if FRAGMENTS {
                    self.fill_fragments(band, o, v, *tri, back, pts, src)
                } else {
                    self.fill(band, o, v, *tri, back, pts, src)
                };
            } else {
                let tri = o.mesh.triangles[index];
                let idx = tri.map(|i| i as usize);
                let s = idx.map(|i| v.screen[i]);
                let pts = [s[0].p, s[1].p, s[2].p];
                let src = Source::Tri { idx, s };
                fragments += if FRAGMENTS {
                    self.fill_fragments(band, o, v, tri, back, &pts, src)
                } else {
                    self.fill(band, o, v, tri, back, &pts, src)
                };
            }
        }
        fragments
    }

    /// Scan-converts a polygon into one band: coverage first, into a small
    /// span buffer (inlined into the loop over the band's polygons: most
    /// polygons of a fine mesh cover nothing); the interpolation setup and
    /// shading run only if a pixel is covered.
    #[expect(
        clippy::too_many_arguments,
        reason = "per polygon on the hot path, inlined; its inputs are the band, the polygon and the stage's buffers, which share no owner a struct could borrow once"
    )]
    #[inline(always)]
    pub(super) fn fill(
        &self,
        band: &mut Band<'_>,
        o: &Prepared,
        v: &Verts,
        tri: [u32; 3],
        back: bool,
        pts: &[Point],
        src: Source<'_>,
    ) -> u64 {
        let spans = &mut *band.spans;
        let mut n = 0;
        fill_polygon(pts, (band.y0, band.y1), self.width, |row, x0, x1| {
            // A convex polygon has at most one span per scan line of the
            // band; the even-odd rule at most MAX_VERTICES / 2.
            if n < SPAN_BUFFER {
                spans[n] = (row, x0, x1);
                n += 1;
            }
        });
        if n == 0 {
            return 0;
        }
        self.shade_spans(band, n, o, v, tri, back, src)
    }

    /// The second half of [`Stage::fill`]: the setup and the `n` buffered
    /// spans.
    #[expect(
        clippy::too_many_arguments,
        reason = "per polygon: the band's buffers and the polygon's setup are borrowed separately (a struct would need them in one borrow)"
    )]
    #[inline(never)]
    pub(super) fn shade_spans(
        &self,
        band: &mut Band<'_>,
        n: usize,
        o: &Prepared,
        v: &Verts,
        tri: [u32; 3],
        back: bool,
        src: Source<'_>,
    ) -> u64 {
        let Band {
            y0,
            color,
            depth,
            normal,
            terms,
            spans,
            setup,
            ..
        } = band;
        if !make_setup(&src, o, v, tri, back, self.geo, self.ctx, self.mode, setup) {
            return 0;
        }
        let mut target = Target {
            y0: *y0,
            color,
            depth,
            normal,
            terms,
        };
        if self.mode == Mode::Depth {
            return spans_depth(&mut target, setup, self.width, &spans[..n]);
        }
        let mut fragments = 0;
        for &(row, x0, x1) in &spans[..n] {
            fragments += match (self.mode, self.ctx.shading) {
                (Mode::Color, Shading::Flat) => {
                    self.span::<FLAT, false>(&mut target, o, setup, row, x0, x1)
                }
                (Mode::Color, Shading::Gouraud) => {
                    self.span::<GOURAUD, false>(&mut target, o, setup, row, x0, x1)
                }
                // The plan's specular decision picks the span's instance.
                (Mode::Color, Shading::Phong) if o.coeffs.has_specular => {
                    self.span::<PHONG, true>(&mut target, o, setup, row, x0, x1)
                }
                (Mode::Color, Shading::Phong) => {
                    self.span::<PHONG, false>(&mut target, o, setup, row, x0, x1)
                }
                (Mode::Split, Shading::Phong) if o.coeffs.has_specular => {
                    self.span_split_phong::<true>(&mut target, o, setup, row, (x0, x1))
                }
                (Mode::Split, Shading::Phong) => {
                    self.span_split_phong::<false>(&mut target, o, setup, row, (x0, x1))
                }
                (Mode::Split, _) => self.span_split(&mut target, o, setup, row, x0, x1),
                (Mode::Depth, _) => span_depth(&mut target, setup, self.width, row, x0, x1),
                (Mode::Fragments | Mode::DepthFragments, _) => 0,
            };
        }
        fragments
    }

    /// [`Stage::fill`] for the fragment modes: the same coverage and setup,
    /// the fragments appended to the band's list instead of written.
    #[expect(
        clippy::too_many_arguments,
        reason = "the fragment-mode twin of `fill`, kept apart so the opaque path's instance stays small; the same inputs"
    )]
    #[inline(never)]
    pub(super) fn fill_fragments(
        &self,
        band: &mut Band<'_>,
        o: &Prepared,
        v: &Verts,
        tri: [u32; 3],
        back: bool,
        pts: &[Point],
        src: Source<'_>,
    ) -> u64 {
        // A closure of its own that also counts the covered pixels, so
        // that it is not folded into the opaque fill's (which then stays
        // inlined where it was).
        let spans = &mut *band.spans;
        let (mut n, mut covered) = (0, 0);
        fill_polygon(pts, (band.y0, band.y1), self.width, |row, x0, x1| {
            if n < SPAN_BUFFER {
                spans[n] = (row, x0, x1);
                n += 1;
                covered += x1 - x0;
            }
        });
        if covered == 0 {
            return 0;
        }
        let Band {
            y0,
            depth,
            sink,
            spans,
            setup,
            ..
        } = band;
        if !make_setup(&src, o, v, tri, back, self.geo, self.ctx, self.mode, setup) {
            return 0;
        }
        let mut fragments = 0;
        for &(row, x0, x1) in &spans[..n] {
            fragments += match sink {
                Sink::Camera(list) => self.span_fragments(*y0, depth, list, o, setup, row, x0, x1),
                Sink::Light(list) => {
                    span_depth_fragments(*y0, depth, list, o, setup, self.width, row, x0, x1)
                }
                Sink::None => 0,
            };
        }
        fragments
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bins(per_band: &[usize]) -> Vec<Bins> {
        vec![Bins {
            per_band: per_band.iter().map(|&n| vec![0; n]).collect(),
            clipped: Vec::new(),
            area: vec![0; per_band.len()],
        }]
    }

    #[test]
    fn band_owners_are_contiguous_runs_of_equal_work() {
        // Uniform work: halves, thirds.
        let uniform = bins(&[100; 12]);
        assert_eq!(band_owners(&uniform, (12, None), 64, 1, 4), vec![0; 12]);
        assert_eq!(
            band_owners(&uniform, (12, None), 64, 2, 4),
            [vec![0; 6], vec![1; 6]].concat()
        );
        assert_eq!(
            band_owners(&uniform, (12, None), 64, 3, 4),
            [vec![0; 4], vec![1; 4], vec![2; 4]].concat()
        );
        // All the work in the last quarter: the second thread takes only
        // the busiest bands, the first the empty ones and the rest.
        let mut skewed = vec![0; 12];
        skewed[9..].fill(1000);
        let own = band_owners(&bins(&skewed), (12, None), 64, 2, 4);
        assert!(own.windows(2).all(|w| w[0] <= w[1]), "contiguous: {own:?}");
        assert_eq!(own[..10], [0; 10], "{own:?}");
        assert_eq!(own[10..], [1; 2], "{own:?}");
        // More threads than bands: every owner in range.
        let own = band_owners(&bins(&[5, 5]), (2, None), 64, 8, 4);
        assert!(own.iter().all(|&t| t < 8), "{own:?}");
        // No bands at all.
        assert!(band_owners(&[], (0, None), 64, 2, 4).is_empty());
    }

    #[test]
    fn covered_pixels_weigh_in_the_split() {
        // The polygons in the first half, the pixels they cover in the
        // second (a few large polygons, a floor, under many small ones):
        // with the pixels at no cost the split follows the polygons; at
        // a Phong pixel's cost it follows the pixels.
        let mut b = bins(&[20, 20, 20, 20, 2, 2, 2, 2]);
        b[0].area = vec![100, 100, 100, 100, 2048, 2048, 2048, 2048];
        // Costs 2048 + 20·64 a band, then 2048 + 2·64: the second thread
        // takes from the fourth band on.
        let own = band_owners(&b, (8, None), 64, 2, 0);
        assert_eq!(own, [0, 0, 0, 1, 1, 1, 1, 1]);
        // Costs 2048 + 20·(64 + 32·32) + 32·100, then 2048 + 2·(64 +
        // 32·32) + 32·2048: the first thread takes the polygons' bands
        // and one of the floor's.
        let own = band_owners(
            &b,
            (8, None),
            64,
            2,
            pixel_cost(Mode::Color, Shading::Phong),
        );
        assert_eq!(own, [0, 0, 0, 0, 0, 1, 1, 1]);
    }
}
