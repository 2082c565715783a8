//! Per-pixel fragment lists: the camera's transparent [`Fragment`]s and a
//! light view's [`ShadowFragment`]s, appended per band while the band is
//! rasterized ([`BandLists`]), compacted to [`MAX_FRAGMENTS`] per pixel,
//! then sorted by (pixel, depth, content) and joined in band order
//! ([`FragmentLists`]); and the light a light view's list lets through to a
//! receiver ([`transmittance`]).
//!
//! What it does not do: refract or blend (modules `optics`, `composite`).

use std::cmp::Ordering;

use glam::DVec3;

use super::{Optics, BACK_FACE, MAX_FRAGMENTS};
use crate::parallel;
use crate::shadow_map::LightView;

/// A fragment kept in a per-pixel list: [`Fragment`] or [`ShadowFragment`].
pub(crate) trait Listed: Copy + Send + Sync {
    /// Its pixel (texel), row-major over the whole image (map).
    fn pixel(&self) -> u32;
    /// The order of two fragments of one pixel: nearest first, then by
    /// content; `Equal` only for fragments identical in every field.
    fn order(&self, other: &Self) -> Ordering;
}

/// A transparent fragment seen by the camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Fragment {
    /// Pixel index in the image.
    pub pixel: u32,
    /// 1/w (larger nearer), as the z-buffer stores it.
    pub q: f32,
    /// Object index, with [`BACK_FACE`] set for a back face: fragments of
    /// one surface are never seen through each other.
    pub surface: u32,
    /// [`Optics::rank`] of the object.
    pub rank: u32,
    /// I_reflect: the final colour, or in the shadow mode first the
    /// unclamped base and then, once the masks are known, the resolved one.
    pub color: [f32; 3],
    /// Unit shading normal, facing the viewer.
    pub normal: [f32; 3],
}

impl Fragment {
    /// A fragment of object `object` (`back` for a back face).
    #[inline]
    pub fn new(
        pixel: usize,
        q: f32,
        object: usize,
        back: bool,
        rank: u32,
        color: [f32; 3],
        normal: [f32; 3],
    ) -> Self {
        Fragment {
            pixel: pixel as u32,
            q,
            surface: object as u32 | if back { BACK_FACE } else { 0 },
            rank,
            color,
            normal,
        }
    }

    /// The object it belongs to.
    #[inline]
    pub fn object(&self) -> usize {
        (self.surface & !BACK_FACE) as usize
    }

    /// Whether it is a back face (seen from inside a two-sided object).
    #[inline]
    pub fn back(&self) -> bool {
        self.surface & BACK_FACE != 0
    }
}

fn bits3(v: &[f32; 3]) -> [u32; 3] {
    v.map(f32::to_bits)
}

impl Listed for Fragment {
    #[inline]
    fn pixel(&self) -> u32 {
        self.pixel
    }

    #[inline]
    fn order(&self, other: &Self) -> Ordering {
        other
            .q
            .total_cmp(&self.q)
            .then(self.rank.cmp(&other.rank))
            .then(self.back().cmp(&other.back()))
            .then_with(|| bits3(&self.color).cmp(&bits3(&other.color)))
            .then_with(|| bits3(&self.normal).cmp(&bits3(&other.normal)))
            .then(self.surface.cmp(&other.surface))
    }
}

/// A transparent fragment in a light's depth pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ShadowFragment {
    /// Texel index in the map.
    pub texel: u32,
    /// The depth as the map stores it (larger nearer).
    pub q: f32,
    /// [`Optics::rank`] of the object.
    pub rank: u32,
    /// Object index.
    pub object: u32,
}

impl Listed for ShadowFragment {
    #[inline]
    fn pixel(&self) -> u32 {
        self.texel
    }

    #[inline]
    fn order(&self, other: &Self) -> Ordering {
        other
            .q
            .total_cmp(&self.q)
            .then(self.rank.cmp(&other.rank))
            .then(self.object.cmp(&other.object))
    }
}

#[inline]
fn full_order<F: Listed>(a: &F, b: &F) -> Ordering {
    a.pixel().cmp(&b.pixel()).then_with(|| a.order(b))
}

/// The indices, in `idx`'s order (sorted by pixel), of the fragments a
/// compaction keeps: the first [`MAX_FRAGMENTS`] of each pixel.
fn kept<'a, F: Listed>(idx: &'a [u32], frags: &'a [F]) -> impl Iterator<Item = usize> + 'a {
    // The pixel of the current run and how many of it were seen.
    let mut run = (u32::MAX, 0);
    idx.iter().filter_map(move |&i| {
        let p = frags[i as usize].pixel();
        if p != run.0 {
            run = (p, 0);
        }
        run.1 += 1;
        (run.1 <= MAX_FRAGMENTS).then_some(i as usize)
    })
}

/// [`Order::sort`] in fresh buffers: the indices of `frags` in order.
#[cfg(test)]
pub(super) fn sorted_order<F: Listed>(frags: &[F]) -> Vec<u32> {
    let mut order = Order::default();
    order.sort(frags, &mut Vec::new());
    order.idx
}

/// A band's sort, kept with the band between frames.
#[derive(Debug, Default)]
pub(super) struct Order {
    /// The sorted indices.
    idx: Vec<u32>,
    /// How many of the sorted fragments a compaction keeps (set by
    /// [`BandLists::sort_kept`]).
    kept: usize,
}

impl Order {
    /// The indices of `frags` in [`full_order`], into `self.idx`,
    /// fragments that compare equal (identical ones) in their given order:
    /// a counting sort by pixel, the band's pixels being few and dense,
    /// then each pixel's short run sorted by [`Listed::order`]. The order
    /// is total, so the fragments come out exactly as a comparison sort of
    /// the whole band puts them, in far less time (a band holds tens of
    /// thousands of fragments, a pixel a few).
    /// `counts` is the sort's scratch (one entry a pixel of the band's
    /// range, emptied first), which only the sort itself needs.
    fn sort<F: Listed>(&mut self, frags: &[F], counts: &mut Vec<u32>) {
        let n = frags.len();
        let (lo, hi) = frags.iter().fold((u32::MAX, 0), |(lo, hi), f| {
            (lo.min(f.pixel()), hi.max(f.pixel()))
        });
        let range = if n == 0 { 0 } else { (hi - lo) as usize + 1 };
        let by_index =
            |a: &u32, b: &u32| full_order(&frags[*a as usize], &frags[*b as usize]).then(a.cmp(b));
        let idx = &mut self.idx;
        idx.clear();
        idx.extend(0..n as u32);
        if range > 4 * n + 4096 {
            // Sparse fragments over many pixels: a comparison sort is
            // cheaper than the counts.
            idx.sort_unstable_by(by_index);
            return;
        }
        // ends[p − lo] = the place after pixel p's run (a prefix sum of
        // the counts); dealt from the last fragment back, each run then
        // holds its fragments in index order and ends[p − lo] becomes
        // the first place of p's run.
        let ends = counts;
        ends.clear();
        ends.resize(range, 0);
        for f in frags {
            ends[(f.pixel() - lo) as usize] += 1;
        }
        for p in 1..range {
            ends[p] += ends[p - 1];
        }
        for (i, f) in frags.iter().enumerate().rev() {
            let at = &mut ends[(f.pixel() - lo) as usize];
            *at -= 1;
            idx[*at as usize] = i as u32;
        }
        let starts = &*ends;
        for p in 0..range {
            let end = starts.get(p + 1).map_or(n, |&e| e as usize);
            let run = &mut idx[starts[p] as usize..end];
            if run.len() > 1 {
                // Stable, so equal fragments keep their index order.
                run.sort_by(|a, b| frags[*a as usize].order(&frags[*b as usize]));
            }
        }
    }
}

/// One band's fragments while the band is rasterized: appended in raster
/// order, each with `stride` RGB values of payload (the shadow mode's
/// per-light terms). Kept between frames ([`ListBuffers`]) with its
/// capacity, so a frame appends into memory the last one faulted in.
#[derive(Debug)]
pub(crate) struct BandLists<F> {
    pub(super) frags: Vec<F>,
    extra: Vec<[f32; 3]>,
    stride: usize,
    /// At this many fragments the band is compacted.
    limit: usize,
    /// What [`BandLists::compact`] writes the kept fragments into (then
    /// swapped in), and its sort's buffers.
    spare: (Vec<F>, Vec<[f32; 3]>),
    order: Order,
    /// The scratch of a compaction while filling (see [`Order::sort`]);
    /// empty unless a band has filled to its limit.
    counts: Vec<u32>,
}

impl<F: Listed> BandLists<F> {
    /// An empty list for a band of `pixels` pixels.
    pub fn new(pixels: usize, stride: usize) -> Self {
        BandLists {
            frags: Vec::new(),
            extra: Vec::new(),
            stride,
            limit: 2 * MAX_FRAGMENTS * pixels.max(1),
            spare: (Vec::new(), Vec::new()),
            order: Order::default(),
            counts: Vec::new(),
        }
    }

    /// Empties the band for a band of `pixels` pixels, keeping its buffers.
    fn reset(&mut self, pixels: usize, stride: usize) {
        self.frags.clear();
        self.extra.clear();
        self.stride = stride;
        self.limit = 2 * MAX_FRAGMENTS * pixels.max(1);
    }

    /// Appends a fragment with its payload (`stride` values of `extra`).
    #[inline]
    pub fn push(&mut self, f: F, extra: &[[f32; 3]]) {
        // A band kept from a larger view's pass may have room beyond its
        // limit: the limit still decides when it is compacted.
        if self.frags.len() >= self.frags.capacity().min(self.limit) {
            self.grow();
        }
        self.frags.push(f);
        self.extra.extend_from_slice(&extra[..self.stride]);
    }

    /// Makes room for one more fragment without letting the capacity
    /// exceed the limit: compacts when the limit is reached (which leaves
    /// at most half of it, [`MAX_FRAGMENTS`] a pixel).
    #[cold]
    fn grow(&mut self) {
        if self.frags.len() >= self.limit {
            self.compact();
        }
        let len = self.frags.len();
        if len < self.frags.capacity() {
            return;
        }
        let want = (2 * len).max(64).min(self.limit).max(len + 1);
        self.frags.reserve_exact(want - len);
        self.extra.reserve_exact((want - len) * self.stride);
    }

    /// Sorts by (pixel, order) and keeps the [`MAX_FRAGMENTS`] nearest
    /// fragments of each pixel.
    fn compact(&mut self) {
        self.order.sort(&self.frags, &mut self.counts);
        let (frags, extra) = &mut self.spare;
        frags.clear();
        extra.clear();
        // As much room as the band has, so that swapping the two never
        // leaves it less (a kept band then grows only once); no more, so
        // its capacity stays within its limit.
        frags.reserve_exact(self.frags.capacity());
        extra.reserve_exact(self.extra.capacity());
        for i in kept(&self.order.idx, &self.frags) {
            frags.push(self.frags[i]);
            let at = i * self.stride;
            extra.extend_from_slice(&self.extra[at..at + self.stride]);
        }
        std::mem::swap(&mut self.frags, frags);
        std::mem::swap(&mut self.extra, extra);
    }

    /// Sorts the band (into its order's buffers) for
    /// [`BandLists::write_kept`]: how many fragments it keeps.
    fn sort_kept(&mut self, counts: &mut Vec<u32>) -> usize {
        self.order.sort(&self.frags, counts);
        self.order.kept = kept(&self.order.idx, &self.frags).count();
        self.order.kept
    }

    /// The fragments [`BandLists::compact`] would keep, in its order, into
    /// `frags` and their payload into `extra` (exactly their lengths),
    /// after [`BandLists::sort_kept`]; the band itself is left as it is.
    fn write_kept(&self, frags: &mut [F], extra: &mut [[f32; 3]]) {
        let stride = self.stride;
        for (k, i) in kept(&self.order.idx, &self.frags).enumerate() {
            frags[k] = self.frags[i];
            extra[k * stride..(k + 1) * stride]
                .copy_from_slice(&self.extra[i * stride..(i + 1) * stride]);
        }
    }

    /// How many fragments the band holds.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.frags.len()
    }
}

/// Every band's fragments, sorted and concatenated: per-pixel lists,
/// nearest first, found in constant time. Each row keeps the span of
/// pixels from its first to its last pixel with fragments and, for each
/// pixel of that span, the index of its first fragment: memory grows with
/// the rows' spans of transparent fragments (4 bytes a pixel of span), not
/// with the image.
#[derive(Debug)]
pub(crate) struct FragmentLists<F> {
    frags: Vec<F>,
    extra: Vec<[f32; 3]>,
    stride: usize,
    width: usize,
    /// Per row: the first pixel of its span (column) and where the span's
    /// offsets start in `offsets`; rows without fragments have an empty
    /// span (their next row's offsets start at the same place).
    rows: Vec<(u32, u32)>,
    /// Per pixel of each row's span, the index of its first fragment; one
    /// more after each span (the end of its last pixel's list).
    offsets: Vec<u32>,
}

impl<F: Listed> FragmentLists<F> {
    /// [`FragmentLists::finish_with`] with fresh scratch.
    #[cfg(test)]
    pub fn finish(
        bands: &mut [BandLists<F>],
        size: (usize, usize),
        threads: usize,
        into: Self,
    ) -> Self {
        Self::finish_with(bands, size, threads, into, &mut Vec::new())
    }

    /// Finishes the bands (sorted, at most [`MAX_FRAGMENTS`] per pixel; in
    /// parallel, each band on its own) and joins them in band order, into
    /// `into`'s buffers (overwritten). The bands hold consecutive rows of
    /// an image `width` × `height`, so the result is sorted. `counts`
    /// keeps each thread's sort scratch (between frames: see
    /// [`ListBuffers`]); the bands keep their fragments, unsorted.
    fn finish_with(
        bands: &mut [BandLists<F>],
        (width, height): (usize, usize),
        threads: usize,
        into: Self,
        counts: &mut Vec<Vec<u32>>,
    ) -> Self {
        // Each band sorted in parallel (the bands in contiguous runs, one
        // a thread, each run with its thread's scratch), then its kept
        // fragments written straight into its part of the joined lists
        // (no compacted copy of the band in between).
        let per = bands.len().div_ceil(threads.max(1)).max(1);
        counts.resize_with(bands.len().div_ceil(per), Vec::new);
        let mut runs: Vec<_> = bands.chunks_mut(per).zip(counts.iter_mut()).collect();
        parallel::for_each(&mut runs, threads, |(run, counts)| {
            for b in run.iter_mut() {
                b.sort_kept(counts);
            }
        });
        let stride = bands.first().map_or(0, |b| b.stride);
        let total: usize = bands.iter().map(|b| b.order.kept).sum();
        let FragmentLists {
            mut frags,
            mut extra,
            mut rows,
            mut offsets,
            ..
        } = into;
        // Last frame's storage is overwritten where it reaches; only
        // beyond it are the places filled first (with any fragment).
        frags.truncate(total);
        extra.truncate(total * stride);
        if let Some(&any) = bands.iter().find_map(|b| b.frags.first()) {
            frags.reserve_exact(total - frags.len());
            frags.resize(total, any);
        }
        extra.reserve_exact(total * stride - extra.len());
        extra.resize(total * stride, [0.0; 3]);
        let mut parts = Vec::with_capacity(bands.len());
        let (mut f_rest, mut e_rest) = (&mut frags[..], &mut extra[..]);
        for b in bands.iter() {
            let k = b.order.kept;
            let (f, f_tail) = std::mem::take(&mut f_rest).split_at_mut(k);
            let (e, e_tail) = std::mem::take(&mut e_rest).split_at_mut(k * stride);
            parts.push((b, f, e));
            (f_rest, e_rest) = (f_tail, e_tail);
        }
        parallel::for_each(&mut parts, threads, |(b, f, e)| b.write_kept(f, e));
        let width = width.max(1);
        spans(&frags, width, height, (&mut rows, &mut offsets));
        FragmentLists {
            frags,
            extra,
            stride,
            width,
            rows,
            offsets,
        }
    }

    /// No fragments, and no buffers yet.
    pub fn empty() -> Self {
        FragmentLists {
            frags: Vec::new(),
            extra: Vec::new(),
            stride: 0,
            width: 1,
            rows: Vec::new(),
            offsets: Vec::new(),
        }
    }

    /// Number of fragments.
    pub fn len(&self) -> usize {
        self.frags.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.frags.is_empty()
    }

    /// All fragments, sorted by pixel then nearest first.
    pub fn fragments(&self) -> &[F] {
        &self.frags
    }

    /// Mutable access to the fragments (their order must not change).
    pub fn fragments_mut(&mut self) -> &mut [F] {
        &mut self.frags
    }

    /// The payload of fragment `i`.
    pub fn extra(&self, i: usize) -> &[[f32; 3]] {
        &self.extra[i * self.stride..(i + 1) * self.stride]
    }

    /// The fragments of `pixel`, nearest first, and the index of the first.
    #[inline]
    pub fn at(&self, pixel: usize) -> (usize, &[F]) {
        self.at_xy(pixel % self.width, pixel / self.width)
    }

    /// [`FragmentLists::at`] of the pixel in column `x` (less than the
    /// width) and row `y`, without dividing.
    #[inline]
    pub fn at_xy(&self, x: usize, y: usize) -> (usize, &[F]) {
        let (first, end) = self.range_xy(x, y);
        (first, &self.frags[first..end])
    }

    /// The global indices `first..end` of the fragments of the pixel in
    /// column `x` (less than the width) and row `y` (empty at the end
    /// where it has none).
    #[inline]
    pub fn range_xy(&self, x: usize, y: usize) -> (usize, usize) {
        let none = (self.frags.len(), self.frags.len());
        let (Some(&(x0, at)), Some(&(_, next))) = (self.rows.get(y), self.rows.get(y + 1)) else {
            return none;
        };
        // The row's span holds next − at − 1 pixels from x0.
        let (k, span) = (x.wrapping_sub(x0 as usize), (next - at) as usize);
        if span == 0 || k >= span - 1 {
            return none;
        }
        let i = at as usize + k;
        (self.offsets[i] as usize, self.offsets[i + 1] as usize)
    }
}

/// Per row of `frags` (sorted by pixel, rows of `width`), the span from
/// its first to its last pixel with fragments and each span pixel's first
/// fragment index (see [`FragmentLists`]), into `rows` and `offsets`
/// (emptied first); `height + 1` row entries, the last an empty span at
/// the end.
fn spans<F: Listed>(
    frags: &[F],
    width: usize,
    height: usize,
    (rows, offsets): (&mut Vec<(u32, u32)>, &mut Vec<u32>),
) {
    rows.clear();
    rows.reserve(height + 1);
    offsets.clear();
    let mut i = 0;
    for y in 0..height {
        let row_end = (y + 1) * width;
        let start = i;
        while i < frags.len() && (frags[i].pixel() as usize) < row_end {
            i += 1;
        }
        let at = offsets.len() as u32;
        if start == i {
            rows.push((0, at));
            continue;
        }
        let x0 = frags[start].pixel() as usize - y * width;
        let x1 = frags[i - 1].pixel() as usize - y * width;
        rows.push((x0 as u32, at));
        let mut f = start;
        for x in x0..=x1 {
            offsets.push(f as u32);
            while f < i && frags[f].pixel() as usize == y * width + x {
                f += 1;
            }
        }
        offsets.push(i as u32);
    }
    rows.push((0, offsets.len() as u32));
}

/// One kind of fragment list's buffers, kept between frames: the bands
/// appended to while rasterizing, and the last finished lists' storage.
/// A frame then fills memory the previous one faulted in, rather than
/// fresh pages (the glass scenes' lists are tens of megabytes).
#[derive(Debug)]
pub(crate) struct ListBuffers<F> {
    /// Every band any pass has had (a smaller pass leaves the rest
    /// idle, with their buffers), the first `active` in use.
    bands: Vec<BandLists<F>>,
    active: usize,
    spare: Option<FragmentLists<F>>,
    /// Each finishing thread's sort scratch.
    counts: Vec<Vec<u32>>,
}

impl<F> Default for ListBuffers<F> {
    fn default() -> Self {
        ListBuffers {
            bands: Vec::new(),
            active: 0,
            spare: None,
            counts: Vec::new(),
        }
    }
}

impl<F: Listed> ListBuffers<F> {
    /// `n` empty bands of `pixels` pixels each, `stride` payload values a
    /// fragment, in the buffers of earlier frames.
    pub fn bands(&mut self, n: usize, pixels: usize, stride: usize) -> &mut [BandLists<F>] {
        if self.bands.len() < n {
            self.bands.resize_with(n, || BandLists::new(pixels, stride));
        }
        self.active = n;
        let bands = &mut self.bands[..n];
        for b in bands.iter_mut() {
            b.reset(pixels, stride);
        }
        bands
    }

    /// The bands finished (sorted, at most [`MAX_FRAGMENTS`] a pixel, and
    /// joined in band order) into the storage
    /// last given back by [`ListBuffers::recycle`].
    pub fn finish(&mut self, size: (usize, usize), threads: usize) -> FragmentLists<F> {
        let into = self.spare.take().unwrap_or_else(FragmentLists::empty);
        let bands = &mut self.bands[..self.active];
        FragmentLists::finish_with(bands, size, threads, into, &mut self.counts)
    }

    /// Keeps a finished list's storage for the next [`ListBuffers::finish`].
    pub fn recycle(&mut self, lists: FragmentLists<F>) {
        self.spare = Some(lists);
    }
}

/// The light a light view's transparent fragments at `texel` let through to
/// a receiver at distance `d` with bias `b`: the products of k_t and of
/// k_t·tint over the fragments nearer than d − b.
pub(crate) fn transmittance(
    lists: &FragmentLists<ShadowFragment>,
    optics: &[Optics],
    view: &LightView,
    texel: usize,
    d: f64,
    b: f64,
) -> (f64, DVec3) {
    let (_, run) = lists.at(texel);
    let (mut t, mut rgb) = (1.0, DVec3::ONE);
    for f in run {
        if d <= view.distance(f.q) + b {
            break; // nearest first: the rest are not in front either
        }
        let o = &optics[f.object as usize];
        t *= o.kt;
        rgb *= o.tint * o.kt;
    }
    (t, rgb)
}
