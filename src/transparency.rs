//! Transparency and refraction: per-pixel fragment lists, exact
//! back-to-front blending with I = (1 − k_t)·I_reflect + k_t·I_trans,
//! Snell's law with a screen-space displaced look-up, total internal
//! reflection, and transparent occluders in the lights' depth maps.
//!
//! ```text
//!  opaque pass    objects with k_t = 0 → z-buffer and colour (or, with
//!                 shadows, base + per-light terms), exactly as without
//!                 transparency
//!  fragment pass  objects with k_t > 0 through the same rasterizer (mode
//!                 `Fragments`): every fragment in front of the opaque
//!                 depth is appended to its band's list, nothing is
//!                 written to the z-buffer
//!  finish         per band: sort by (pixel, depth, content); keep the
//!                 MAX_LAYERS nearest per pixel; concatenate the bands
//!  shadows        (shadow mode) every fragment is a receiver too: its own
//!                 masks and tints, then I_reflect = clamp(base + Σ m·t·term)
//!  sources        per fragment, Snell at its normal and a screen-space
//!                 march: which layer its transmitted ray sees (a fragment
//!                 strictly behind it, the opaque surface of some pixel, or
//!                 a lens's back face and then one of those) or none
//!                 (total internal reflection)
//!  composite      I = (1 − k_t)·I_reflect + k_t·I_trans per fragment, each
//!                 after the one it sees; a pixel shows its nearest layer
//! ```
//!
//! **Order and exactness.** A pixel's fragments are sorted nearest first by
//! 1/w (the z-buffer's f32), ties broken by content: a rank of the
//! material's optical values (k_t, η, thickness, tint, ordered by value),
//! the facing, the colour and normal bits; only fragments identical in all
//! of that are ordered by object index, and those blend to the same bits
//! in either order. So the image does not depend on the order of objects in
//! the file nor, as everything is split by fixed bands, on the thread
//! count. Each pixel is resolved exactly, fragment by fragment: objects
//! that interpenetrate are right at every pixel.
//!
//! **Blending.** [`blend`] evaluates (1 − k_t)·R + k_t·T per channel in f64
//! in exactly that form, so k_t = 0 gives R and k_t = 1 gives T bit for
//! bit, and a surface with k_t = 1 and η = `medium_ior` leaves the image
//! unchanged.
//!
//! **Memory.** Fragments are appended to per-band vectors, so memory grows
//! with the number of transparent fragments in front of the opaque depth;
//! finished lists are found by a binary search within their row (one index
//! per row, nothing per pixel). A pathological scene is bounded by
//! [`MAX_LAYERS`]: each pixel keeps its nearest `MAX_LAYERS` fragments (the
//! ones behind them are dropped, so the nearest layer behind the kept ones
//! is the opaque surface). A band holding 2·`MAX_LAYERS` fragments per
//! pixel on average is compacted to at most `MAX_LAYERS` per pixel while it
//! is filled, so a band never holds more than 2·`MAX_LAYERS`·(its pixels)
//! fragments of 40 bytes (plus 12 per shadow-casting light; about twice as
//! much per kept fragment while they are composited). Which fragments are
//! kept depends only on their depth and content, not on when compaction
//! ran. A light view's lists are bounded the same way per texel (16 bytes
//! a fragment) and live only while that view's masks are made.
//!
//! **Refraction.** At a fragment with unit normal N (interpolated as the
//! shading method does, facing the viewer) and unit V toward the eye, the
//! transmitted direction T is Snell's ([`refract`]) with η = η_i/η_r:
//! η_medium/η_material on a front face (entering), the inverse on a back
//! face of a two-sided object (leaving), which is the sign of N·V for the
//! geometric normal. I_trans is taken not straight behind but where T
//! meets the layer behind, in screen space: the ray is projected and
//! marched across the image, from each pixel jumping to the depth of the
//! layer seen there (the nearest fragment of that pixel that sorts after
//! this one and is not of the same object and side, else the opaque
//! surface, or the far plane over the background; the first jump is the
//! refracted ray's offset at the depth of the surface straight behind), at
//! least a pixel and at most 16, until it is at or beyond that depth; the
//! last step is bisected to a quarter pixel, and the layer there (its
//! composite) or the opaque colour there is I_trans. Three cases:
//!
//! - a one-sided object: the glass is taken to fill the space down to the
//!   layer behind (exact when looking into a liquid down to its floor);
//! - a front face of a two-sided object, with its own back face straight
//!   behind: a lens. The ray is marched to the object's back surface,
//!   refracted again there with that face's normal (leaving; TIR gives the
//!   back face's reflected part), and marched on: I_trans is
//!   (1 − k_t)·I_reflect(back) + k_t·(what the second ray sees);
//! - a material `thickness` h: a thin parallel-sided shell; the ray runs
//!   h / cos θ_r through it and leaves in its original direction, shifted
//!   sideways by h·sin(θ_i − θ_r)/cos θ_r (exact for a slab; both of its
//!   interfaces are in the one surface, so which face is seen does not
//!   matter). Where the point it leaves at lies at or beyond the surface
//!   behind (seen at the pixel that point projects to), the ray met that
//!   surface inside the shell (a pane standing on a floor, near the floor):
//!   it is then followed from the fragment along the refracted direction,
//!   as through solid glass.
//!
//! Limits of the approximation: only what is on screen can be seen through
//! glass (a ray that leaves the image falls back to the straight look-up,
//! or shows the background if it left over the background; so does a ray
//! that passes under an opaque surface nearer than the glass); the look-up
//! is nearest-pixel, and layers are known only by the one depth each has
//! per pixel, so the march can pass behind a thin object, or step over
//! one less than 16 pixels wide; apart from a lens's own back, a ray is not
//! bent again by the layers it reaches (each layer refracts the straight
//! view ray of its own pixel); internal reflections are not followed; a
//! self-overlapping surface (the far front faces of a torus) is not seen
//! through itself.
//!
//! **Total internal reflection** when (η_i/η_r)·sin θ_i > 1: no transmitted
//! part; I_trans is the fragment's own I_reflect, which so takes the full
//! weight. Nothing is undefined: cos θ_i is clamped to [0, 1] (grazing
//! angles are TIR or bend toward the normal), a very small η_r gives TIR
//! (or the normal itself at normal incidence), and η_i = η_r gives the view
//! ray itself with no displacement.
//!
//! **Shadows through glass.** In a light's depth pass transparent surfaces
//! are not written to the depth map; their fragments in front of it are
//! kept per texel the same way (`ShadowFragment`). A receiver behind them
//! gets the product of their k_t in its (scalar) mask, and the product of
//! their tints ([`tint`]: the diffuse colour scaled to a maximum channel of
//! 1, so grey glass does not tint) in a separate RGB layer: the light term
//! is multiplied by both.
//!
//! What it does not do: reflections of the surroundings or Fresnel
//! weights (k_t is the material's constant), dispersion, absorption along
//! the path, refracted shadow rays or caustics.

use std::cmp::Ordering;

use glam::DVec3;

use crate::camera::Rays;
use crate::parallel;
use crate::shadow_map::LightView;

/// The most transparent layers kept per pixel (and per shadow-map texel).
pub const MAX_LAYERS: usize = 16;

/// Bit of [`Fragment::surface`] marking a back face.
const BACK_FACE: u32 = 1 << 31;

/// The outcome of Snell's law at a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Refraction {
    /// A transmitted ray.
    Transmitted {
        /// Unit direction of travel, away from the viewer.
        dir: DVec3,
        /// cos θ_r, the angle between `dir` and −N, in [0, 1].
        cos_t: f64,
    },
    /// Total internal reflection: no transmitted ray.
    Total,
}

/// Refracts the view ray by Snell's law: `n` the unit normal on the
/// viewer's side, `v` the unit vector toward the viewer, `eta` = η_i/η_r
/// (incident over refracting index).
///
/// T = (η·cos θ_i − cos θ_r)·N − η·V with cos θ_i = N·V clamped to [0, 1]
/// and sin² θ_r = η²·sin² θ_i; [`Refraction::Total`] when that exceeds 1.
/// η = 1 gives −V exactly; η not finite or not > 0 is read as "only the
/// normal direction passes" (normal incidence) and TIR elsewhere, so no
/// input gives NaN.
///
/// ```
/// use glam::DVec3;
/// use scanline::internals::{refract, Refraction};
/// // Air into glass at 45°.
/// let v = DVec3::new(-1.0, 1.0, 0.0).normalize();
/// let Refraction::Transmitted { dir, .. } = refract(DVec3::Y, v, 1.0 / 1.5) else { panic!() };
/// let sin_r = dir.x;
/// assert!((sin_r - (45f64.to_radians().sin() / 1.5)).abs() < 1e-12);
/// // Glass into air beyond the critical angle (41.8°): total reflection.
/// let v = DVec3::new(-0.8, 0.6, 0.0);
/// assert_eq!(refract(DVec3::Y, v, 1.5), Refraction::Total);
/// ```
#[must_use]
pub fn refract(n: DVec3, v: DVec3, eta: f64) -> Refraction {
    let cos_i = n.dot(v).clamp(0.0, 1.0);
    if eta == 1.0 {
        return Refraction::Transmitted {
            dir: -v,
            cos_t: cos_i,
        };
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    if !(eta > 0.0 && eta.is_finite()) {
        return if sin2_i == 0.0 {
            Refraction::Transmitted {
                dir: -n,
                cos_t: 1.0,
            }
        } else {
            Refraction::Total
        };
    }
    // η² may overflow to infinity: then TIR unless at normal incidence.
    let sin2_t = if sin2_i == 0.0 {
        0.0
    } else {
        eta * eta * sin2_i
    };
    if sin2_t.is_nan() || sin2_t > 1.0 {
        return Refraction::Total;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let t = n * (eta * cos_i - cos_t) - v * eta;
    match t.try_normalize() {
        Some(dir) => Refraction::Transmitted { dir, cos_t },
        None => Refraction::Transmitted { dir: -n, cos_t },
    }
}

/// I = (1 − k_t)·I_reflect + k_t·I_trans per channel, in f64, in exactly
/// that form: for colours in [0, 1], k_t = 0 returns `reflect` and k_t = 1
/// returns `trans`, bit for bit.
///
/// ```
/// use scanline::internals::blend;
/// let (r, t) = ([0.2, 0.4, 0.6], [1.0, 0.5, 0.0]);
/// assert_eq!(blend(r, 0.0, t), r);
/// assert_eq!(blend(r, 1.0, t), t);
/// assert_eq!(blend(r, 0.5, t), [0.6, 0.45, 0.3]);
/// ```
#[inline]
#[must_use]
pub fn blend(reflect: [f32; 3], kt: f64, trans: [f32; 3]) -> [f32; 3] {
    std::array::from_fn(|k| ((1.0 - kt) * f64::from(reflect[k]) + kt * f64::from(trans[k])) as f32)
}

/// The colour a transparent surface filters light with: its effective
/// diffuse colour (k_d·S_d) scaled so its largest channel is 1; white for
/// a surface without diffuse colour. A grey pane does not tint (its k_t
/// alone dims the light); a red one passes red and cuts green and blue.
///
/// ```
/// use glam::DVec3;
/// use scanline::internals::tint;
/// assert_eq!(tint(DVec3::new(0.8, 0.4, 0.2)), DVec3::new(1.0, 0.5, 0.25));
/// assert_eq!(tint(DVec3::splat(0.3)), DVec3::ONE);
/// assert_eq!(tint(DVec3::ZERO), DVec3::ONE);
/// ```
#[must_use]
pub fn tint(diffuse: DVec3) -> DVec3 {
    let m = diffuse.max_element();
    if m > 0.0 && m.is_finite() {
        (diffuse / m).clamp(DVec3::ZERO, DVec3::ONE)
    } else {
        DVec3::ONE
    }
}

/// A transparent object's optical values, resolved once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Optics {
    /// k_t in (0, 1] (0 for opaque objects, which never make fragments).
    pub kt: f64,
    /// η of the material.
    pub ior: f64,
    /// Thin-shell thickness.
    pub thickness: Option<f64>,
    /// [`tint`] of its diffuse colour.
    pub tint: DVec3,
    /// The rank of (k_t, η, thickness, tint) among the scene's objects,
    /// ordered by value: the content tie-break of the sort.
    pub rank: u32,
}

impl Optics {
    /// The optics of each object, ranked by value (see [`Optics::rank`]).
    pub fn ranked(mut optics: Vec<Optics>) -> Vec<Optics> {
        let key = |o: &Optics| {
            [
                o.kt.to_bits(),
                o.ior.to_bits(),
                o.thickness.map_or(0, |t| t.to_bits() | 1 << 63),
                o.tint.x.to_bits(),
                o.tint.y.to_bits(),
                o.tint.z.to_bits(),
            ]
        };
        let mut keys: Vec<_> = optics.iter().map(key).collect();
        keys.sort_unstable();
        keys.dedup();
        for o in &mut optics {
            o.rank = keys.binary_search(&key(o)).unwrap_or(0) as u32;
        }
        optics
    }
}

/// A fragment kept in a per-pixel list: [`Fragment`] or [`ShadowFragment`].
pub(crate) trait Layer: Copy + Send + Sync {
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

impl Layer for Fragment {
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

impl Layer for ShadowFragment {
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
fn full_order<F: Layer>(a: &F, b: &F) -> Ordering {
    a.pixel().cmp(&b.pixel()).then_with(|| a.order(b))
}

/// One band's fragments while the band is rasterized: appended in raster
/// order, each with `stride` RGB values of payload (the shadow mode's
/// per-light terms).
#[derive(Debug)]
pub(crate) struct BandLayers<F> {
    frags: Vec<F>,
    extra: Vec<[f32; 3]>,
    stride: usize,
    /// At this many fragments the band is compacted.
    limit: usize,
}

impl<F: Layer> BandLayers<F> {
    /// An empty list for a band of `pixels` pixels.
    pub fn new(pixels: usize, stride: usize) -> Self {
        BandLayers {
            frags: Vec::new(),
            extra: Vec::new(),
            stride,
            limit: 2 * MAX_LAYERS * pixels.max(1),
        }
    }

    /// Appends a fragment with its payload (`stride` values of `extra`).
    #[inline]
    pub fn push(&mut self, f: F, extra: &[[f32; 3]]) {
        if self.frags.len() == self.frags.capacity() {
            self.grow();
        }
        self.frags.push(f);
        self.extra.extend_from_slice(&extra[..self.stride]);
    }

    /// Makes room for one more fragment without letting the capacity
    /// exceed the limit: compacts when the limit is reached.
    #[cold]
    fn grow(&mut self) {
        if self.frags.len() >= self.limit {
            self.compact();
            if self.frags.len() < self.frags.capacity() {
                return;
            }
        }
        let len = self.frags.len();
        let want = (2 * len).max(64).min(self.limit).max(len + 1);
        self.frags.reserve_exact(want - len);
        self.extra.reserve_exact((want - len) * self.stride);
    }

    /// Sorts by (pixel, order) and keeps the [`MAX_LAYERS`] nearest
    /// fragments of each pixel.
    fn compact(&mut self) {
        let keep = |frags: &[F], i: usize, run: &mut (u32, usize)| {
            let p = frags[i].pixel();
            if p != run.0 {
                *run = (p, 0);
            }
            run.1 += 1;
            run.1 <= MAX_LAYERS
        };
        let mut run = (u32::MAX, 0);
        if self.stride == 0 {
            self.frags.sort_unstable_by(full_order);
            let sorted = std::mem::take(&mut self.frags);
            let mut out = Vec::with_capacity(sorted.len());
            for i in 0..sorted.len() {
                if keep(&sorted, i, &mut run) {
                    out.push(sorted[i]);
                }
            }
            self.frags = out;
            return;
        }
        let mut idx: Vec<u32> = (0..self.frags.len() as u32).collect();
        idx.sort_unstable_by(|&a, &b| full_order(&self.frags[a as usize], &self.frags[b as usize]));
        let sorted: Vec<F> = idx.iter().map(|&i| self.frags[i as usize]).collect();
        let mut frags = Vec::with_capacity(sorted.len());
        let mut extra = Vec::with_capacity(sorted.len() * self.stride);
        for (k, &i) in idx.iter().enumerate() {
            if keep(&sorted, k, &mut run) {
                frags.push(sorted[k]);
                let at = i as usize * self.stride;
                extra.extend_from_slice(&self.extra[at..at + self.stride]);
            }
        }
        self.frags = frags;
        self.extra = extra;
    }

    /// How many fragments the band holds.
    pub fn len(&self) -> usize {
        self.frags.len()
    }
}

/// Every band's fragments, sorted and concatenated: per-pixel lists,
/// nearest first, found by a binary search within their row (a start
/// index per row, none per pixel).
#[derive(Debug)]
pub(crate) struct Layers<F> {
    frags: Vec<F>,
    extra: Vec<[f32; 3]>,
    stride: usize,
    width: usize,
    /// Index of the first fragment of each row, and the total at the end.
    rows: Vec<usize>,
}

impl<F: Layer> Layers<F> {
    /// Finishes the bands (sorted, at most [`MAX_LAYERS`] per pixel; in
    /// parallel, each band on its own) and joins them in band order. The
    /// bands hold consecutive rows of an image `width` × `height`, so the
    /// result is sorted.
    pub fn finish(
        mut bands: Vec<BandLayers<F>>,
        (width, height): (usize, usize),
        threads: usize,
    ) -> Self {
        parallel::for_each(&mut bands, threads, |b| {
            if b.len() > 0 {
                b.compact();
            }
        });
        let stride = bands.first().map_or(0, |b| b.stride);
        let total = bands.iter().map(BandLayers::len).sum();
        let mut frags = Vec::with_capacity(total);
        let mut extra = Vec::with_capacity(total * stride);
        for b in bands {
            frags.extend_from_slice(&b.frags);
            extra.extend_from_slice(&b.extra);
        }
        let width = width.max(1);
        let rows = (0..=height)
            .map(|y| frags.partition_point(|f: &F| (f.pixel() as usize) < y * width))
            .collect();
        Layers {
            frags,
            extra,
            stride,
            width,
            rows,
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

    /// The layers of `pixel`, nearest first, and the index of the first.
    #[inline]
    pub fn at(&self, pixel: usize) -> (usize, &[F]) {
        let y = pixel / self.width;
        let (Some(&start), Some(&end)) = (self.rows.get(y), self.rows.get(y + 1)) else {
            return (self.frags.len(), &[]);
        };
        let row = &self.frags[start..end];
        let p = pixel as u32;
        let lo = row.partition_point(|f| f.pixel() < p);
        let n = row[lo..].partition_point(|f| f.pixel() == p);
        (start + lo, &row[lo..lo + n])
    }
}

/// What a transmitted ray sees: a layer, an opaque pixel, or nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Seen {
    /// Nothing: total internal reflection (the reflected part takes the
    /// weight).
    Reflect,
    /// The opaque colour (or background) of a pixel.
    Opaque(usize),
    /// A fragment's composite (global index), strictly after the one
    /// looking.
    Layer(usize),
}

/// What a fragment's I_trans is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    /// What its transmitted ray sees.
    Seen(Seen),
    /// Its ray leaves the object through the object's own back face
    /// fragment `.0` (global index), refracted there, and then sees `.1`:
    /// I_trans = (1 − k_t)·I_reflect(.0) + k_t·I(.1).
    Exit(usize, Seen),
}

/// The camera side: everything the composite reads.
pub(crate) struct Composite<'a> {
    /// The camera's fragments, finished.
    pub layers: &'a Layers<Fragment>,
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
}

impl Composite<'_> {
    /// Blends every pixel that has transparent layers, replacing its
    /// opaque `color` by the composite. `depth` is the opaque z-buffer.
    pub fn run(&self, color: &mut [[f32; 3]], depth: &[f32], threads: usize) {
        let n = self.layers.len();
        if n == 0 {
            return;
        }
        // Sources: pure per fragment, so in parallel over fixed runs.
        let mut sources = vec![Source::Seen(Seen::Reflect); n];
        let per = n.div_ceil(threads.max(1)).max(1);
        let mut runs: Vec<(usize, &mut [Source])> = sources
            .chunks_mut(per)
            .enumerate()
            .map(|(k, s)| (k * per, s))
            .collect();
        parallel::for_each(&mut runs, threads, |(start, out)| {
            for (k, s) in out.iter_mut().enumerate() {
                *s = self.source(*start + k, depth);
            }
        });
        drop(runs);
        // Each fragment after the one it sees (strictly later in the
        // order, so there is no cycle): a depth-first walk.
        let frags = self.layers.fragments();
        let kt = |f: &Fragment| self.optics[f.object()].kt;
        let mut out = vec![[0.0f32; 3]; n];
        let mut done = vec![false; n];
        let mut stack = Vec::new();
        for i in 0..n {
            if done[i] {
                continue;
            }
            stack.push(i);
            while let Some(&t) = stack.last() {
                let seen = match sources[t] {
                    Source::Seen(s) | Source::Exit(_, s) => s,
                };
                if let Seen::Layer(g) = seen {
                    if !done[g] {
                        stack.push(g);
                        continue;
                    }
                }
                let value = |own: [f32; 3], s: Seen| match s {
                    Seen::Reflect => own,
                    Seen::Opaque(p) => color[p],
                    Seen::Layer(g) => out[g],
                };
                let f = &frags[t];
                let trans = match sources[t] {
                    Source::Seen(s) => value(f.color, s),
                    Source::Exit(e, s) => {
                        let exit = &frags[e];
                        blend(exit.color, kt(exit), value(exit.color, s))
                    }
                };
                out[t] = blend(f.color, kt(f), trans);
                done[t] = true;
                stack.pop();
            }
        }
        // A pixel shows its nearest layer's composite.
        for (i, f) in frags.iter().enumerate() {
            if i == 0 || frags[i - 1].pixel != f.pixel {
                color[f.pixel as usize] = out[i];
            }
        }
    }

    /// The nearest layer of `pixel` that sorts after `f` and is not of
    /// `f`'s surface, or the pixel's opaque surface.
    fn behind(&self, f: &Fragment, pixel: usize) -> Seen {
        let (first, run) = self.layers.at(pixel);
        run.iter()
            .position(|g| g.surface != f.surface && g.order(f) == Ordering::Greater)
            .map_or(Seen::Opaque(pixel), |j| Seen::Layer(first + j))
    }

    /// The view depth of what `seen` is (the far plane for the background).
    fn depth_of(&self, seen: Seen, depth: &[f32]) -> f64 {
        let q = match seen {
            Seen::Layer(g) => self.layers.fragments()[g].q,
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
        let frags = self.layers.fragments();
        let f = &frags[i];
        let pixel = f.pixel as usize;
        // Straight behind: the next layer of another surface, else the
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
        let solid = matches!(straight, Seen::Layer(g) if frags[g].object() == f.object() && frags[g].back());
        if solid && !f.back() && optics.thickness.is_none() {
            let back = |px: usize| {
                self.back_of(f, px)
                    .map(|g| (g, 1.0 / f64::from(frags[g].q)))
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

    /// What the ray `from + t·dir` behind fragment `f` sees: the layer
    /// behind `f` (of another surface) where the ray reaches it, marched in
    /// screen space; the background where it leaves the image over it.
    /// `None` (look straight behind) where it leaves the image over
    /// something else, or passes under an opaque surface in front of `f`.
    fn seen_along(&self, f: &Fragment, from: DVec3, dir: DVec3, depth: &[f32]) -> Option<Seen> {
        let surface = |px: usize| {
            (depth[px] < f.q).then(|| {
                let seen = self.behind(f, px);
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

    /// The first back face of `f`'s object at `pixel` behind `f`.
    fn back_of(&self, f: &Fragment, pixel: usize) -> Option<usize> {
        let (first, run) = self.layers.at(pixel);
        run.iter()
            .position(|g| g.object() == f.object() && g.back() && g.q < f.q)
            .map(|j| first + j)
    }

    /// Where the ray `from + t·dir` (t > 0) first reaches the depth surface
    /// `surface(pixel) = (what, view depth)`, found in screen space: from
    /// each probe the ray jumps to the depth of the surface seen there (at
    /// least a pixel, at most 16), until it is at or beyond it; then the
    /// last step is bisected. The surface's `what` there and the point;
    /// `Err` with the last `what` seen if the ray leaves the image or
    /// `surface` gives `None` first.
    fn march<T: Copy>(
        &self,
        from: DVec3,
        dir: DVec3,
        surface: impl Fn(usize) -> Option<(T, f64)>,
    ) -> Result<(T, DVec3), Option<T>> {
        let rays = self.rays;
        let probe = |t: f64| -> Option<(T, f64, f64)> {
            let r = from + dir * t;
            let (x, y) = rays.pixel_of(r)?;
            let (what, w) = surface(y * self.width + x)?;
            Some((what, w, rays.depth_of(r)))
        };
        let along = dir.dot(rays.forward);
        // A ray crossing the whole image takes about width + height steps.
        let max_steps = 4 * (self.width + self.height);
        let (mut lo, mut t) = (0.0, 0.0);
        let mut last = None;
        let mut hit = None;
        for _ in 0..max_steps {
            let Some((what, w_surface, w_ray)) = probe(t) else {
                return Err(last);
            };
            last = Some(what);
            if w_ray >= w_surface && t > 0.0 {
                hit = Some((t, what));
                break;
            }
            lo = t;
            let px = rays.pixel_size(w_ray.max(0.0)).max(1e-12);
            let to_surface = if along > 0.0 {
                (w_surface - w_ray) / along
            } else {
                f64::INFINITY
            };
            t += to_surface.clamp(px, 16.0 * px);
        }
        let (mut t_hi, mut what) = hit.ok_or(last)?;
        // Halve the last step (at most 16 pixels) to a quarter pixel: the
        // look-up is at the nearest pixel.
        let quarter = 0.25 * rays.pixel_size(rays.depth_of(from + dir * lo).max(0.0));
        for _ in 0..8 {
            if t_hi - lo <= quarter {
                break;
            }
            let mid = 0.5 * (lo + t_hi);
            match probe(mid) {
                Some((at, w_surface, w_ray)) if w_ray >= w_surface => (t_hi, what) = (mid, at),
                Some(_) => lo = mid,
                None => t_hi = mid,
            }
        }
        Ok((what, from + dir * t_hi))
    }

    /// What the ray travelling along `dir` inside the object sees after
    /// leaving it at `at` through back-face fragment `g`.
    fn exit(&self, g: usize, at: DVec3, dir: DVec3, depth: &[f32]) -> Seen {
        let e = &self.layers.fragments()[g];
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

/// The light a light view's transparent layers at `texel` let through to
/// a receiver at distance `d` with bias `b`: the products of k_t and of
/// k_t·tint over the layers nearer than d − b.
pub(crate) fn transmittance(
    layers: &Layers<ShadowFragment>,
    optics: &[Optics],
    view: &LightView,
    texel: usize,
    d: f64,
    b: f64,
) -> (f64, DVec3) {
    let (_, run) = layers.at(texel);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(a: f64) -> f64 {
        a.to_radians()
    }

    /// V at `theta` degrees from the normal +Y, in the XY plane.
    fn view_at(theta: f64) -> DVec3 {
        DVec3::new(-libm::sin(deg(theta)), libm::cos(deg(theta)), 0.0)
    }

    #[test]
    fn snell_angles() {
        for (theta, eta) in [
            (0.0, 1.0 / 1.5),
            (30.0, 1.0 / 1.5),
            (60.0, 1.0 / 1.33),
            (89.9, 0.5),
            (20.0, 1.5),
            (41.0, 1.5),
        ] {
            let Refraction::Transmitted { dir, cos_t } = refract(DVec3::Y, view_at(theta), eta)
            else {
                panic!("{theta}° at η {eta}: unexpected TIR");
            };
            let sin_t = eta * libm::sin(deg(theta));
            assert!((dir.length() - 1.0).abs() < 1e-12);
            assert!((dir.x - sin_t).abs() < 1e-12, "{theta}: {dir}");
            assert!(dir.y < 0.0 && (-dir.y - cos_t).abs() < 1e-12);
            assert!((cos_t - (1.0 - sin_t * sin_t).sqrt()).abs() < 1e-12);
        }
    }

    #[test]
    fn total_internal_reflection_beyond_the_critical_angle() {
        // Glass to air: critical angle asin(1/1.5) = 41.81°.
        let critical = libm::asin(1.0 / 1.5).to_degrees();
        assert!(matches!(
            refract(DVec3::Y, view_at(critical - 0.01), 1.5),
            Refraction::Transmitted { .. }
        ));
        assert_eq!(
            refract(DVec3::Y, view_at(critical + 0.01), 1.5),
            Refraction::Total
        );
        assert_eq!(refract(DVec3::Y, view_at(80.0), 1.5), Refraction::Total);
        // Entering a denser medium never reflects totally.
        assert!(matches!(
            refract(DVec3::Y, view_at(89.999), 1.0 / 1.5),
            Refraction::Transmitted { .. }
        ));
    }

    #[test]
    fn equal_indices_keep_the_view_ray() {
        for theta in [0.0, 10.0, 75.0, 90.0] {
            let v = view_at(theta);
            assert_eq!(
                refract(DVec3::Y, v, 1.0),
                Refraction::Transmitted {
                    dir: -v,
                    cos_t: DVec3::Y.dot(v).clamp(0.0, 1.0)
                }
            );
        }
    }

    #[test]
    fn no_nan_at_the_edges() {
        let grazing = [
            view_at(90.0),
            DVec3::X,
            view_at(89.9999999),
            DVec3::new(1.0, 1e-300, 0.0).normalize(),
        ];
        let etas = [
            1e-300,
            1e-12,
            0.5,
            1.0 - 1e-16,
            1.0,
            1.0 + 1e-16,
            1.5,
            1e12,
            1e300,
            f64::MAX,
            f64::INFINITY,
            0.0,
            f64::NAN,
        ];
        for v in grazing
            .iter()
            .copied()
            .chain([DVec3::Y, view_at(30.0), -DVec3::Y])
        {
            for eta in etas {
                match refract(DVec3::Y, v, eta) {
                    Refraction::Total => {}
                    Refraction::Transmitted { dir, cos_t } => {
                        assert!(
                            dir.is_finite() && cos_t.is_finite(),
                            "v {v} η {eta}: {dir} {cos_t}"
                        );
                        assert!((dir.length() - 1.0).abs() < 1e-9, "v {v} η {eta}: {dir}");
                        assert!((0.0..=1.0).contains(&cos_t));
                    }
                }
            }
        }
        // η_r → 0 (η huge): only normal incidence passes, along −N.
        assert_eq!(
            refract(DVec3::Y, DVec3::Y, 1e300),
            Refraction::Transmitted {
                dir: -DVec3::Y,
                cos_t: 1.0
            }
        );
        assert_eq!(refract(DVec3::Y, view_at(1.0), 1e300), Refraction::Total);
    }

    #[test]
    fn blend_identities_hold_bit_for_bit() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..10_000 {
            let mut c = || {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 40) as f32 / (1u64 << 24) as f32
            };
            let r = [c(), c(), c()];
            let t = [c(), c(), c()];
            assert_eq!(blend(r, 0.0, t).map(f32::to_bits), r.map(f32::to_bits));
            assert_eq!(blend(r, 1.0, t).map(f32::to_bits), t.map(f32::to_bits));
        }
        assert_eq!(blend([1.0; 3], 0.25, [0.0; 3]), [0.75; 3]);
    }

    #[test]
    fn ranks_follow_values_not_order() {
        let o = |kt: f64| Optics {
            kt,
            ior: 1.5,
            thickness: None,
            tint: DVec3::ONE,
            rank: 0,
        };
        let a = Optics::ranked(vec![o(0.5), o(0.2), o(0.5), o(0.9)]);
        let b = Optics::ranked(vec![o(0.9), o(0.5), o(0.2), o(0.5)]);
        assert_eq!(a.iter().map(|o| o.rank).collect::<Vec<_>>(), [1, 0, 1, 2]);
        assert_eq!(b.iter().map(|o| o.rank).collect::<Vec<_>>(), [2, 1, 0, 1]);
    }

    fn frag(pixel: usize, q: f32, object: usize, c: f32) -> Fragment {
        Fragment::new(pixel, q, object, false, 0, [c; 3], [0.0, 0.0, 1.0])
    }

    #[test]
    fn band_lists_sort_and_keep_the_nearest() {
        let mut band = BandLayers::new(4, 0);
        // Pixel 2 gets MAX_LAYERS + 5 fragments in a scrambled order.
        for k in 0..MAX_LAYERS + 5 {
            let q = ((k * 5) % (MAX_LAYERS + 5)) as f32 + 1.0;
            band.push(frag(2, q, k, 0.5), &[]);
        }
        band.push(frag(0, 0.5, 99, 0.1), &[]);
        let layers = Layers::finish(vec![band], (2, 2), 1);
        assert_eq!(layers.len(), MAX_LAYERS + 1);
        let (first, run) = layers.at(2);
        assert_eq!((first, run.len()), (1, MAX_LAYERS));
        // Nearest (largest q) first; the farthest five were dropped.
        let qs: Vec<f32> = run.iter().map(|f| f.q).collect();
        let want: Vec<f32> = (0..MAX_LAYERS)
            .map(|k| (MAX_LAYERS + 5 - k) as f32)
            .collect();
        assert_eq!(qs, want);
        assert_eq!(layers.at(1).1.len(), 0);
        assert_eq!(layers.at(0).1[0].object(), 99);
    }

    #[test]
    fn compaction_bounds_memory_and_keeps_the_same_fragments() {
        // One pixel, many more fragments than the band's limit (2·16·1):
        // the band compacts while filling; the result is the nearest 16
        // whatever the order of arrival.
        let make = |order: &mut dyn Iterator<Item = usize>| {
            let mut band = BandLayers::new(1, 1);
            let mut most = 0;
            for k in order {
                band.push(frag(0, k as f32, k, k as f32), &[[k as f32; 3]]);
                most = most.max(band.frags.capacity());
            }
            assert!(most <= 2 * MAX_LAYERS, "capacity {most}");
            Layers::finish(vec![band], (1, 1), 1)
        };
        let a = make(&mut (0..1000));
        let b = make(&mut (0..1000).rev());
        let c = make(&mut (0..1000).map(|k| (k * 389) % 1000));
        assert_eq!(a.fragments(), b.fragments());
        assert_eq!(a.fragments(), c.fragments());
        assert_eq!(a.len(), MAX_LAYERS);
        assert_eq!(a.fragments()[0].q, 999.0);
        for i in 0..a.len() {
            assert_eq!(
                a.extra(i),
                &[[a.fragments()[i].q; 3]],
                "payload follows its fragment"
            );
        }
    }

    #[test]
    fn ties_are_broken_by_content() {
        // Equal depth: the order is by colour whatever the object index.
        let (x, y) = (frag(0, 1.0, 5, 0.2), frag(0, 1.0, 1, 0.7));
        assert_eq!(x.order(&y), Ordering::Less);
        assert_eq!(y.order(&x), Ordering::Greater);
        // Only identical content falls back to the object index.
        let (x, y) = (frag(0, 1.0, 5, 0.2), frag(0, 1.0, 1, 0.2));
        assert_eq!(x.order(&y), Ordering::Greater);
        assert_eq!(x.order(&x), Ordering::Equal);
    }
}
