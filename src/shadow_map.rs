//! Shadows: a hidden-surface pass from each light, stored as per-light
//! masks (pattern arrays) over the camera image.
//!
//! For every light with `shadows = true` the renderer plans one or more
//! *views* ([`LightView`]) and rasterizes the scene into a depth map from
//! each with the same scanline fill and 1/w (or orthographic linear) depth
//! buffer as the camera pass — one rasterizer, two uses (module `render`,
//! mode `Depth`: no shading, no back-face culling, so one-sided surfaces
//! still cast shadows). Then every visible camera pixel is reprojected into
//! the map and compared with the depth stored there:
//!
//! ```text
//!  directional  one orthographic view, fitted to the receivers
//!               (scene bounds ∩ camera frustum), extended toward the light
//!               to take in every caster
//!  spot         one perspective view along the axis (cone ≤ 80°),
//!               else the six faces of a cube
//!  point        six cube faces (90° plus a margin for the PCF kernel)
//!  area         nx × ny point emitters at the cell centres, each with its
//!               own six faces (a rectangle skips faces wholly behind it);
//!               the emitters' visibilities are averaged: a penumbra
//! ```
//!
//! The mask of light K is one value per pixel in [0, 1]: how much of the
//! light reaches the visible point; 0 where the point faces away from the
//! light (N·L ≤ 0), is outside a spot's cone or behind a one-sided
//! rectangle. Lighting reads the masks (the renderer's shadow mode): a
//! shadowed point keeps its ambient term and loses the light's diffuse and
//! specular terms, `I = base + Σ_K mask_K · term_K`.
//!
//! **Gouraud and the pixel-precise boundary.** The mask is per pixel, so a
//! shadow edge may cross a triangle. In the shadow mode Gouraud shading
//! interpolates, per vertex, the base colour (ambient plus the lights that
//! cast no shadow) and each shadow-casting light's unshadowed term
//! separately; the mask multiplies the interpolated term at each pixel, so
//! the boundary is exactly where the mask changes. The sum is clamped per
//! pixel, after the masks (plain Gouraud clamps per vertex).
//!
//! **Bias.** A receiver is first moved [`NORMAL_OFFSET`] (half a texel of
//! the map at its distance) along its normal; then a receiver at view
//! depth d is lit by a texel storing occluder
//! depth d_o when d ≤ d_o + b, with b = t·(c + s·(pcf + 1)·tan θ): t the
//! texel's world size at the receiver, θ the angle between the normal and
//! the light (tan θ capped at 20), c and s the light's `shadow_bias`
//! (default 1 and 1 texel). Within a texel a plane's depth changes by at
//! most (√2/2)·t·tan θ between the texel centre, where the map is sampled,
//! and the receiver, and by (pcf + √2/2)·t·tan θ across a PCF kernel: the
//! slope term covers that, so a plane lit at grazing angles shows no acne;
//! the constant term covers rounding. The gap this leaves where an object
//! stands on a floor is about b along the light, one or two texels at
//! ordinary angles: with the default map of twice the image resolution,
//! under a pixel.
//!
//! **PCF.** `pcf = r` compares (2r+1)² texels around the receiver's texel
//! (nearest, no bilinear weights) and averages: a soft edge of about 2r
//! texels. Everything is deterministic: fixed kernels, fixed emitter grid.
//!
//! **Transparent occluders.** Opaque surfaces go into the depth map;
//! transparent ones (k_t > 0) are kept per texel as fragment lists in
//! front of it (module `transparency`), and a receiver behind them gets
//! the product of their k_t in its mask ([`LightView::transmission`]). The
//! colour they filter the light with is a separate per-light RGB layer
//! beside the scalar mask ([`LightMask::tint`](crate::LightMask::tint)).
//! Shadow rays are not refracted: the light goes straight through.
//!
//! What it does not do: any lighting: it produces masks.

use glam::{DMat4, DVec3, DVec4};
use wide::{f64x4, CmpGt, CmpLe, CmpLt};

use crate::camera::{look_at, perspective};
use crate::scene::{Camera, Light, LightKind};

/// One view a light's depth pass is rendered from (square, `size`²).
#[derive(Debug, Clone, PartialEq)]
pub struct LightView {
    /// World → clip: (x, y, ·, w) with w the depth along the view axis;
    /// for a perspective view x/w, y/w are in [−1, 1] across the map, for
    /// an orthographic one x, y are.
    pub matrix: DMat4,
    /// `Some(far)` for an orthographic view: the map stores 2 − d/far.
    pub ortho_far: Option<f64>,
    /// Near clipping depth.
    pub near: f64,
    /// Far clipping depth.
    pub far: f64,
    /// Texels per side.
    pub size: u32,
    /// World size of one texel: everywhere (orthographic) or at depth 1
    /// (perspective).
    pub texel: f64,
    /// For a cube face, its axis: a point is looked up in the face whose
    /// axis is nearest its direction from the emitter.
    pub axis: Option<DVec3>,
    /// What the view was fitted to, so that it can be rebuilt at another
    /// size ([`LightView::resized`]).
    fit: Fit,
}

/// What a view was fitted to, without its size (the margins for the PCF
/// kernel are whole texels, so they depend on the size).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fit {
    /// A perspective view from `origin` along `axis`, tan of its half
    /// field of view before the margin, and its depth range.
    Perspective {
        origin: DVec3,
        axis: DVec3,
        tan: f64,
        near: f64,
        far: f64,
        face: bool,
    },
    /// An orthographic view: the light-space basis, the receivers'
    /// rectangle across it, and the depth range along `fwd` from the
    /// nearest caster to the farthest receiver.
    Ortho {
        right: DVec3,
        up: DVec3,
        fwd: DVec3,
        x: (f64, f64),
        y: (f64, f64),
        d_cast: f64,
        d1: f64,
    },
}

/// One emitter of a light: where it is and the views of its pass.
#[derive(Debug, Clone, PartialEq)]
pub struct EmitterPlan {
    /// Position (`None` for a directional light).
    pub position: Option<DVec3>,
    /// Unit vector toward a directional light.
    pub to_light: Option<DVec3>,
    /// A one-sided rectangle's emitting side.
    pub one_sided: Option<DVec3>,
    /// A spot light's unit axis and cos of its cone.
    pub spot: Option<(DVec3, f64)>,
    /// The views (one, cube faces, or a directional light's cascades).
    pub views: Vec<LightView>,
    /// A directional light's cascades: which view a point is looked up in
    /// by its depth along the camera's axis.
    pub cascades: Option<Cascades>,
}

/// The depth slices of a directional light's cascaded views: view k takes
/// the receivers whose depth along the camera's view axis lies in
/// `[splits[k−1], splits[k])` (the first from 0, the last to ∞).
#[derive(Debug, Clone, PartialEq)]
pub struct Cascades {
    /// The camera's eye.
    pub eye: DVec3,
    /// The camera's unit view axis.
    pub forward: DVec3,
    /// The depths between consecutive cascades, ascending.
    pub splits: Vec<f64>,
}

/// The most cascades a directional light's view is split into.
pub const MAX_CASCADES: usize = 4;

/// Everything needed to make one light's mask.
#[derive(Debug, Clone, PartialEq)]
pub struct LightPlan {
    /// The light's index in the scene's `[[lights]]`.
    pub light: usize,
    /// PCF kernel radius.
    pub pcf: u32,
    /// Constant and slope bias, in texels.
    pub bias: [f64; 2],
    /// The emitters (one for all but area lights).
    pub emitters: Vec<EmitterPlan>,
    /// Whether the views are sized to their receivers after the camera
    /// pass ([`LightView::size_for`]): the light has no `shadow_map`. The
    /// planned views then have the default size until they are.
    pub sized_to_receivers: bool,
}

/// An axis-aligned box.
pub type Bounds = (DVec3, DVec3);

/// The default map size for an image: 2·max(width, height) in 1024..=8192.
#[must_use]
pub fn default_map_size(width: u32, height: u32) -> u32 {
    (2 * width.max(height)).clamp(1024, 8192)
}

/// Plans the views of light `index` of a scene whose geometry lies in
/// `bounds`, seen by `camera` at `width`×`height`. `None` when the light
/// has nothing to shadow (the camera sees none of the scene).
#[must_use]
pub fn plan(
    light: &Light,
    index: usize,
    camera: &Camera,
    (width, height): (u32, u32),
    bounds: Bounds,
) -> Option<LightPlan> {
    let size = light
        .shadow
        .map_size
        .unwrap_or_else(|| default_map_size(width, height));
    let pcf = light.shadow.pcf;
    let emitters = match &light.kind {
        LightKind::Directional { direction } => {
            let (views, cascades) = if light.shadow.map_size.is_none() {
                let (views, c) =
                    fit_cascades(camera, (width, height), bounds, *direction, size, pcf)?;
                (views, Some(c))
            } else {
                let view = fit_directional(camera, (width, height), bounds, *direction, size, pcf)?;
                (vec![view], None)
            };
            vec![EmitterPlan {
                position: None,
                to_light: (-*direction).try_normalize(),
                one_sided: None,
                spot: None,
                views,
                cascades,
            }]
        }
        LightKind::Point { position } => vec![point_emitter(*position, bounds, size, pcf, None)],
        LightKind::Spot {
            position,
            direction,
            cone,
            ..
        } => {
            let axis = direction.try_normalize()?;
            let cos_cone = libm::cos(cone.to_radians());
            let views = if *cone <= 80.0 {
                vec![spot_view(*position, axis, *cone, bounds, size, pcf)]
            } else {
                cube_views(*position, bounds, size, pcf, None)
            };
            vec![EmitterPlan {
                position: Some(*position),
                to_light: None,
                one_sided: None,
                spot: Some((axis, cos_cone)),
                views,
                cascades: None,
            }]
        }
        LightKind::Area {
            position,
            u,
            v,
            samples,
        } => {
            let normal = v.and_then(|v| u.cross(v).try_normalize());
            LightKind::area_emitters(*position, *u, *v, *samples)
                .into_iter()
                .map(|e| point_emitter(e, bounds, size, pcf, normal))
                .collect()
        }
    };
    Some(LightPlan {
        light: index,
        pcf,
        bias: light.shadow.bias,
        emitters,
        sized_to_receivers: light.shadow.map_size.is_none(),
    })
}

/// A point emitter at `position` with its cube's views of `bounds`.
pub(crate) fn point_emitter(
    position: DVec3,
    bounds: Bounds,
    size: u32,
    pcf: u32,
    one_sided: Option<DVec3>,
) -> EmitterPlan {
    EmitterPlan {
        position: Some(position),
        to_light: None,
        one_sided,
        spot: None,
        views: cube_views(position, bounds, size, pcf, one_sided),
        cascades: None,
    }
}

/// tan of the half field of view widened by the PCF kernel plus a texel,
/// so look-ups near a view's edge still find their neighbours.
fn widened(t: f64, size: u32, pcf: u32) -> f64 {
    t * (1.0 + 2.0 * f64::from(pcf + 2) / f64::from(size))
}

/// Depth range from `origin` covering every corner of `bounds`.
fn depth_range(origin: DVec3, bounds: Bounds) -> (f64, f64) {
    let far = corners(bounds)
        .iter()
        .map(|c| (*c - origin).length())
        .fold(0.0, f64::max);
    let far = far * 1.01 + 1e-9;
    (far * 1e-6, far)
}

fn corners((lo, hi): Bounds) -> [DVec3; 8] {
    std::array::from_fn(|i| {
        DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// An up vector not parallel to `axis`.
fn up_for(axis: DVec3) -> DVec3 {
    if axis.y.abs() < 0.9 {
        DVec3::Y
    } else {
        DVec3::X
    }
}

fn perspective_view(
    origin: DVec3,
    axis: DVec3,
    tan: f64,
    bounds: Bounds,
    (size, pcf): (u32, u32),
    face: bool,
) -> LightView {
    let (near, far) = depth_range(origin, bounds);
    build(
        Fit::Perspective {
            origin,
            axis,
            tan,
            near,
            far,
            face,
        },
        size,
        pcf,
    )
}

/// The view of `fit` at `size`² texels, its margins widened for a PCF
/// kernel of radius `pcf`.
fn build(fit: Fit, size: u32, pcf: u32) -> LightView {
    match fit {
        Fit::Perspective {
            origin,
            axis,
            tan,
            near,
            far,
            face,
        } => {
            let t = widened(tan, size, pcf);
            LightView {
                matrix: perspective(t, 1.0) * look_at(origin, axis, up_for(axis)),
                ortho_far: None,
                near,
                far,
                size,
                texel: 2.0 * t / f64::from(size),
                axis: face.then_some(axis),
                fit,
            }
        }
        Fit::Ortho {
            right,
            up,
            fwd,
            x: (x0, x1),
            y: (y0, y1),
            d_cast,
            d1,
        } => ortho_view(
            fit,
            (right, up, fwd),
            (x0, x1, y0, y1),
            (d_cast, d1),
            (size, pcf),
        ),
    }
}

/// The six faces of a cube around `origin` (+X, −X, +Y, −Y, +Z, −Z),
/// leaving out faces wholly behind a one-sided emitter.
fn cube_views(
    origin: DVec3,
    bounds: Bounds,
    size: u32,
    pcf: u32,
    one_sided: Option<DVec3>,
) -> Vec<LightView> {
    let t = widened(1.0, size, pcf);
    let axes = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ];
    axes.iter()
        .filter(|axis| {
            one_sided.is_none_or(|n| {
                let (r, u) = (axis.cross(up_for(**axis)), up_for(**axis));
                [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                    .iter()
                    .any(|(a, b)| (**axis + (r * *a + u * *b) * t).dot(n) > 0.0)
            })
        })
        .map(|axis| perspective_view(origin, *axis, 1.0, bounds, (size, pcf), true))
        .collect()
}

fn spot_view(
    origin: DVec3,
    axis: DVec3,
    cone: f64,
    bounds: Bounds,
    size: u32,
    pcf: u32,
) -> LightView {
    let t = libm::tan(cone.to_radians());
    perspective_view(origin, axis, t, bounds, (size, pcf), false)
}

/// A convex polygon clipped to the half-space n·x + d ≥ 0.
fn clip_polygon(poly: &[DVec3], plane: (DVec3, f64)) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    let dist = |p: DVec3| plane.0.dot(p) + plane.1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (da, db) = (dist(a), dist(b));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

/// The faces of a convex hexahedron given as 8 corners in `corners()`
/// order (bit 0 = x, bit 1 = y, bit 2 = z).
fn box_faces(c: &[DVec3; 8]) -> [[DVec3; 4]; 6] {
    [
        [c[0], c[2], c[6], c[4]],
        [c[1], c[5], c[7], c[3]],
        [c[0], c[4], c[5], c[1]],
        [c[2], c[3], c[7], c[6]],
        [c[0], c[1], c[3], c[2]],
        [c[4], c[6], c[7], c[5]],
    ]
}

/// Inward half-spaces of a convex hexahedron's faces.
fn half_spaces(c: &[DVec3; 8]) -> Vec<(DVec3, f64)> {
    let centre = c.iter().copied().sum::<DVec3>() / 8.0;
    box_faces(c)
        .iter()
        .filter_map(|f| {
            let n = (f[1] - f[0]).cross(f[2] - f[0]).try_normalize()?;
            let n = if n.dot(centre - f[0]) < 0.0 { -n } else { n };
            Some((n, -n.dot(f[0])))
        })
        .collect()
}

/// The vertices of the intersection of two convex hexahedra.
fn intersection(a: &[DVec3; 8], b: &[DVec3; 8]) -> Vec<DVec3> {
    let mut out = Vec::new();
    for (faces, planes) in [
        (box_faces(a), half_spaces(b)),
        (box_faces(b), half_spaces(a)),
    ] {
        for f in faces {
            let mut poly = f.to_vec();
            for p in &planes {
                poly = clip_polygon(&poly, *p);
                if poly.is_empty() {
                    break;
                }
            }
            out.extend(poly);
        }
    }
    out
}

/// The camera frustum's corners (near/far, corners() order), its far
/// plane pulled in to the farthest corner of `bounds`.
fn frustum_corners(
    camera: &Camera,
    (width, height): (u32, u32),
    bounds: Bounds,
) -> Option<[DVec3; 8]> {
    let f = (camera.target - camera.eye).try_normalize()?;
    f.cross(camera.up).try_normalize()?;
    let deepest = corners(bounds)
        .iter()
        .map(|c| (*c - camera.eye).dot(f))
        .fold(f64::NEG_INFINITY, f64::max);
    let far = camera.far.min(deepest);
    if far <= camera.near {
        return None;
    }
    Some(slice_corners(camera, (width, height), (camera.near, far)))
}

/// The corners (near/far, corners() order) of the camera frustum's slice
/// between the view depths `near` and `far`.
fn slice_corners(
    camera: &Camera,
    (width, height): (u32, u32),
    (near, far): (f64, f64),
) -> [DVec3; 8] {
    let f = (camera.target - camera.eye).normalize_or_zero();
    let r = f.cross(camera.up).normalize_or_zero();
    let u = r.cross(f);
    let t = libm::tan(camera.fov_y.to_radians() * 0.5);
    let a = f64::from(width) / f64::from(height);
    std::array::from_fn(|i| {
        let d = if i & 4 == 0 { near } else { far };
        let x = if i & 1 == 0 { -1.0 } else { 1.0 };
        let y = if i & 2 == 0 { -1.0 } else { 1.0 };
        camera.eye + (f + r * (x * a * t) + u * (y * t)) * d
    })
}

/// The orthographic view of a directional light travelling along
/// `direction`, fitted to what the camera can see of the scene.
fn fit_directional(
    camera: &Camera,
    image: (u32, u32),
    bounds: Bounds,
    direction: DVec3,
    size: u32,
    pcf: u32,
) -> Option<LightView> {
    let fwd = direction.try_normalize()?;
    let frustum = frustum_corners(camera, image, bounds)?;
    let receivers = intersection(&corners(bounds), &frustum);
    if receivers.is_empty() {
        return None;
    }
    Some(fit_ortho(&receivers, bounds, fwd, size, pcf))
}

/// A directional light's views split by the camera's view depth: the
/// receivers the camera can see (scene bounds ∩ frustum) span the depths
/// d_min..d_max; K = ⌈log₂(d_max/d_min)⌉ cascades (1 to
/// [`MAX_CASCADES`]) split that range geometrically, so each covers a
/// depth ratio of at most 2 where K allows (a camera pixel's footprint
/// grows with depth, so one map fitted to all receivers and fine enough
/// for the nearest is far too fine for the rest). Each cascade is fitted
/// to the receivers in its slice and takes every caster toward the light.
fn fit_cascades(
    camera: &Camera,
    image: (u32, u32),
    bounds: Bounds,
    direction: DVec3,
    size: u32,
    pcf: u32,
) -> Option<(Vec<LightView>, Cascades)> {
    let fwd = direction.try_normalize()?;
    let frustum = frustum_corners(camera, image, bounds)?;
    let box_corners = corners(bounds);
    let receivers = intersection(&box_corners, &frustum);
    if receivers.is_empty() {
        return None;
    }
    let forward = (camera.target - camera.eye).normalize_or_zero();
    let depth = |p: &DVec3| (*p - camera.eye).dot(forward);
    let d_min = receivers
        .iter()
        .map(depth)
        .fold(f64::INFINITY, f64::min)
        .max(camera.near);
    let d_max = receivers.iter().map(depth).fold(d_min, f64::max);
    let ratio = d_max / d_min;
    let k = if ratio.is_finite() && ratio > 1.0 {
        (libm::ceil(libm::log2(ratio)) as usize).clamp(1, MAX_CASCADES)
    } else {
        1
    };
    let at = |i: usize| d_min * libm::pow(ratio, i as f64 / k as f64);
    let mut views = Vec::with_capacity(k);
    for i in 0..k {
        let (near, far) = (
            if i == 0 { d_min } else { at(i) },
            if i + 1 == k { d_max } else { at(i + 1) },
        );
        let slice = slice_corners(camera, image, (near, far.max(near)));
        let mut mine = intersection(&box_corners, &slice);
        if mine.is_empty() {
            mine = slice.to_vec(); // no receiver here: any fit will do
        }
        views.push(fit_ortho(&mine, bounds, fwd, size, pcf));
    }
    let cascades = Cascades {
        eye: camera.eye,
        forward,
        splits: (1..k).map(at).collect(),
    };
    Some((views, cascades))
}

/// The orthographic view along `fwd` fitted to the points `receivers`,
/// reaching toward the light to every caster in `bounds`.
fn fit_ortho(receivers: &[DVec3], bounds: Bounds, fwd: DVec3, size: u32, pcf: u32) -> LightView {
    let up = fwd.cross(up_for(fwd)).cross(fwd).normalize();
    let right = fwd.cross(up);
    let (mut x0, mut x1, mut y0, mut y1, mut d1) =
        (f64::MAX, f64::MIN, f64::MAX, f64::MIN, f64::MIN);
    for p in receivers {
        x0 = x0.min(p.dot(right));
        x1 = x1.max(p.dot(right));
        y0 = y0.min(p.dot(up));
        y1 = y1.max(p.dot(up));
        d1 = d1.max(p.dot(fwd));
    }
    // Toward the light: every caster in the scene bounds.
    let d_cast = corners(bounds)
        .iter()
        .map(|c| c.dot(fwd))
        .fold(f64::MAX, f64::min);
    let fit = Fit::Ortho {
        right,
        up,
        fwd,
        x: (x0, x1),
        y: (y0, y1),
        d_cast,
        d1,
    };
    build(fit, size, pcf)
}

/// The orthographic view over the receivers' rectangle `x0..x1` ×
/// `y0..y1` across (`right`, `up`), widened by the PCF kernel plus two
/// texels, from the nearest caster `d_cast` to the farthest receiver `d1`
/// along `fwd`.
fn ortho_view(
    fit: Fit,
    (right, up, fwd): (DVec3, DVec3, DVec3),
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    (d_cast, d1): (f64, f64),
    (size, pcf): (u32, u32),
) -> LightView {
    let extent = (x1 - x0).max(y1 - y0).max(1e-12);
    let margin = extent * f64::from(pcf + 2) / f64::from(size);
    let (hx, hy) = ((x1 - x0) * 0.5 + margin, (y1 - y0) * 0.5 + margin);
    let (cx, cy) = ((x0 + x1) * 0.5, (y0 + y1) * 0.5);
    let depth_span = (d1 - d_cast).max(extent * 1e-6);
    let d0 = d_cast - depth_span * 0.01 - 1e-9;
    let far = (d1 - d0) + depth_span * 0.01 + 1e-9;
    let rows = [
        (right / hx, -cx / hx),
        (up / hy, -cy / hy),
        (DVec3::ZERO, 0.0),
        (fwd, -d0),
    ];
    let m = DMat4::from_cols(
        DVec4::new(rows[0].0.x, rows[1].0.x, rows[2].0.x, rows[3].0.x),
        DVec4::new(rows[0].0.y, rows[1].0.y, rows[2].0.y, rows[3].0.y),
        DVec4::new(rows[0].0.z, rows[1].0.z, rows[2].0.z, rows[3].0.z),
        DVec4::new(rows[0].1, rows[1].1, rows[2].1, rows[3].1),
    );
    LightView {
        matrix: m,
        ortho_far: Some(far),
        near: 0.0,
        far,
        size,
        texel: 2.0 * hx.max(hy) / f64::from(size),
        axis: None,
        fit,
    }
}

impl EmitterPlan {
    /// Unit vector from `p` toward the emitter, and whether the emitter
    /// can light `p` at all (in the cone, in front of a rectangle).
    #[must_use]
    pub fn toward(&self, p: DVec3) -> Option<DVec3> {
        let l = match (self.position, self.to_light) {
            (Some(e), _) => (e - p).try_normalize()?,
            (None, Some(l)) => l,
            (None, None) => return None,
        };
        if let Some(n) = self.one_sided {
            if l.dot(n) >= 0.0 {
                return None; // p is behind the emitting side
            }
        }
        if let Some((axis, cos_cone)) = self.spot {
            if -l.dot(axis) < cos_cone {
                return None;
            }
        }
        Some(l)
    }

    /// The index of the view that `p` is looked up in.
    #[must_use]
    pub fn view_for(&self, p: DVec3) -> usize {
        self.faces().view_for(p)
    }

    /// What [`EmitterPlan::view_for`] reads, gathered once for many points.
    pub(crate) fn faces(&self) -> Faces<'_> {
        let mut axes = [None; MAX_FACES];
        for (a, v) in axes.iter_mut().zip(&self.views) {
            *a = v.axis;
        }
        Faces {
            cascades: self.cascades.as_ref(),
            position: self.position.filter(|_| self.views.len() > 1),
            axes,
            n: self.views.len().min(MAX_FACES),
        }
    }

    /// Whether this emitter lights the receiver at `p` with normal `n`
    /// (N·L > 0 with L the unit vector [`EmitterPlan::toward`] gives),
    /// decided without the unit vector: `Some` where the sign of N·d (d
    /// from `p` to the emitter, and d against a rectangle's side) is beyond
    /// its rounding by far (10⁻¹² of the sum of its terms' sizes, where
    /// both dot products' errors are below 10⁻¹⁵ of it), so that N·L has
    /// the same sign; `None` where it is not, for a spot light or a
    /// directional one, and where d's length is near underflow or overflow.
    #[inline]
    #[must_use]
    pub(crate) fn lights_surely(&self, p: DVec3, n: DVec3) -> Option<bool> {
        let (Some(e), None) = (self.position, self.spot) else {
            return None;
        };
        let d = e - p;
        let dd = d.dot(d);
        if !(dd > 1e-200 && dd < 1e200) {
            return None;
        }
        let sign = |v: DVec3| {
            let s = v.dot(d);
            let b = 1e-12 * ((v.x * d.x).abs() + (v.y * d.y).abs() + (v.z * d.z).abs());
            if s > b {
                Some(true)
            } else if s < -b {
                Some(false)
            } else {
                None
            }
        };
        if let Some(side) = self.one_sided {
            // Behind the emitting side (L·side ≥ 0): not lit.
            if sign(side)? {
                return Some(false);
            }
        }
        sign(n)
    }
}

/// The most views an emitter has: a cube's faces.
const MAX_FACES: usize = 6;

/// An emitter's views as [`EmitterPlan::view_for`] chooses among them.
pub(crate) struct Faces<'a> {
    cascades: Option<&'a Cascades>,
    /// The emitter's position, where it has more than one view.
    position: Option<DVec3>,
    axes: [Option<DVec3>; MAX_FACES],
    n: usize,
}

impl Faces<'_> {
    /// [`EmitterPlan::view_for`].
    #[inline]
    pub(crate) fn view_for(&self, p: DVec3) -> usize {
        if let Some(c) = self.cascades {
            let d = (p - c.eye).dot(c.forward);
            return c.splits.iter().filter(|&&s| d >= s).count();
        }
        let Some(e) = self.position else {
            return 0;
        };
        let d = p - e;
        let mut best = (0, f64::MIN);
        for (i, a) in self.axes[..self.n].iter().enumerate() {
            let s = a.map_or(f64::MIN, |a| a.dot(d));
            if s > best.1 {
                best = (i, s);
            }
        }
        best.0
    }
}

/// The smallest and largest side of a map sized to its receivers. The
/// floor is the old default's, 1024: below it a map costs next to nothing
/// (4 MiB, a few milliseconds to fill), and a small image then gets its
/// shadow edges placed far finer than half a pixel, as it did before. The
/// ceiling is the most any image may have; an image's own is
/// [`receiver_ceiling`].
pub const RECEIVER_SIZES: (u32, u32) = (1024, 8192);

/// The largest side of a map sized to its receivers for an image of
/// `width`×`height`: the fixed default's, [`default_map_size`], but at
/// least 2048. Where the receivers need more (a floor seen at a grazing
/// angle from the camera asks for texels far smaller along one axis than
/// across), a map of up to 8192² texels cost up to four times the fixed
/// map's time (measured on glass-sphere at 1080p: maps of 7776² against
/// 3840², 2.3 times the shadow pass). The 2048 keeps small images as
/// close to `render --exact` as the receivers' sizes make them (at 480 ×
/// 320, RMSE in levels: shadows-point 0.74, shadows-spot 1.47,
/// shadows-directional 2.41; capped at the fixed 1024 the last was 2.74).
#[must_use]
pub fn receiver_ceiling(width: u32, height: u32) -> u32 {
    default_map_size(width, height)
        .max(2048)
        .min(RECEIVER_SIZES.1)
}

/// Texels across a camera pixel's footprint at the receiver that needs
/// the finest map, where a view is sized to its receivers: 2, so a shadow
/// edge is placed to half a pixel. Measured against the exact shadow
/// rays of `render --exact` (RMSE in levels, 480 × 320): with 1 texel a
/// pixel shadows-point came out at 1.06, shadows-spot 1.75,
/// shadows-directional 2.52; with 2 at 0.74, 1.47 and 2.08, as good as or
/// better than the fixed 1024² maps these scenes had before (0.76, 1.47,
/// 2.52).
pub const TEXELS_PER_PIXEL: f64 = 2.0;

impl LightView {
    /// World size of one texel at `p`: everywhere the same in an
    /// orthographic view, proportional to the depth along the view in a
    /// perspective one (`None` behind its origin).
    #[inline]
    #[must_use]
    pub fn texel_at(&self, p: DVec3) -> Option<f64> {
        match self.ortho_far {
            Some(_) => Some(self.texel),
            None => {
                let w = self.depth_of(p);
                (w > 0.0).then_some(self.texel * w)
            }
        }
    }

    /// The depth of `p` along a perspective view: its clip w, the
    /// matrix's last row only.
    #[inline]
    fn depth_of(&self, p: DVec3) -> f64 {
        let m = &self.matrix;
        m.x_axis.w * p.x + m.y_axis.w * p.y + m.z_axis.w * p.z + m.w_axis.w
    }

    /// The side a map of this view needs so that a texel is no larger
    /// than `footprint` (the camera pixel's world size) at `p`, unclamped
    /// (0 where `p` is behind the view's origin).
    #[inline]
    #[must_use]
    pub fn size_for(&self, p: DVec3, footprint: f64) -> f64 {
        self.texel_at(p)
            .map_or(0.0, |t| f64::from(self.size) * t / footprint)
    }

    /// The side to render: the largest [`LightView::size_for`] of the
    /// view's receivers, rounded up to a multiple of 8, at least
    /// [`RECEIVER_SIZES`]' floor and at most `ceiling` (the image's
    /// [`receiver_ceiling`]).
    #[must_use]
    pub fn receiver_size(needed: f64, ceiling: u32) -> u32 {
        let lo = RECEIVER_SIZES.0;
        let hi = ceiling.clamp(lo, RECEIVER_SIZES.1);
        if needed.is_nan() || needed > f64::from(hi) {
            return hi; // NaN or beyond: the largest
        }
        let n = (needed.ceil() as u32).div_ceil(8) * 8;
        n.clamp(lo, hi)
    }

    /// This view rebuilt at `size`² texels (its margins for a PCF kernel
    /// of radius `pcf` in whole texels of the new size).
    #[must_use]
    pub fn resized(&self, size: u32, pcf: u32) -> LightView {
        if size == self.size {
            return self.clone();
        }
        build(self.fit, size, pcf)
    }

    /// How much of the light reaches the receiver at `p` with unit normal
    /// `n` through this view's depth `map` (row by row), in [0, 1], for
    /// N·L = `ndotl` > 0. A point outside the view is lit (nothing there
    /// was rasterized to shadow it).
    #[must_use]
    pub fn visibility(
        &self,
        map: &[f32],
        (p, n): (DVec3, DVec3),
        ndotl: f64,
        pcf: u32,
        bias: [f64; 2],
    ) -> f32 {
        let size = self.size as usize;
        match self.locate(p, n, ndotl, pcf, bias) {
            Some(at) => self.visibility_at(map, |x, y| y * size + x, &at, pcf),
            None => 1.0,
        }
    }

    /// [`LightView::visibility`] in a map stored in tiles (see
    /// [`tiled_index`]), as the shadow pass keeps it: the same values. A
    /// kernel within one tile (most of them) is read as rows from one
    /// index. (The shadow pass locates first, then calls
    /// [`LightView::visibility_tiled_at`].)
    #[cfg(test)]
    #[must_use]
    pub(crate) fn visibility_tiled(
        &self,
        map: &[f32],
        (p, n): (DVec3, DVec3),
        ndotl: f64,
        pcf: u32,
        bias: [f64; 2],
    ) -> f32 {
        match self.locate(p, n, ndotl, pcf, bias) {
            Some(at) => self.visibility_tiled_at(map, &at, pcf),
            None => 1.0,
        }
    }

    /// [`LightView::visibility_tiled`] of a receiver already located.
    #[inline]
    #[must_use]
    pub(crate) fn visibility_tiled_at(&self, map: &[f32], at: &Located, pcf: u32) -> f32 {
        let size = self.size as usize;
        let (side, r) = (i64::from(self.size), i64::from(pcf));
        if at.u >= r && at.v >= r && at.u + r < side && at.v + r < side {
            let (x0, x1) = ((at.u - r) as usize, (at.u + r) as usize);
            let (y0, y1) = ((at.v - r) as usize, (at.v + r) as usize);
            if x0 / TILE_COLS == x1 / TILE_COLS && y0 / TILE_ROWS == y1 / TILE_ROWS {
                // One tile: its rows are `cols` apart.
                let cols = TILE_COLS.min(size - (x0 - x0 % TILE_COLS));
                let first = tiled_index(size, x0, y0);
                let mut lit = 0u32;
                for row in 0..=y1 - y0 {
                    let start = first + row * cols;
                    for &q in &map[start..=start + (x1 - x0)] {
                        lit += u32::from(at.lit(q));
                    }
                }
                let k = (2 * r + 1) * (2 * r + 1);
                return lit as f32 / k as f32;
            }
        }
        self.visibility_at(map, |x, y| tiled_index(size, x, y), at, pcf)
    }

    /// The PCF average of the kernel of radius `pcf` around `at`, texel
    /// (x, y) at `map[index(x, y)]`, clamped to the map's edges.
    #[inline]
    fn visibility_at(
        &self,
        map: &[f32],
        index: impl Fn(usize, usize) -> usize,
        at: &Located,
        pcf: u32,
    ) -> f32 {
        let n = i64::from(self.size);
        let r = i64::from(pcf);
        let mut lit = 0u32;
        if at.u >= r && at.v >= r && at.u + r < n && at.v + r < n {
            // The kernel inside the map: no clamping.
            let (x0, x1) = ((at.u - r) as usize, (at.u + r) as usize);
            for ty in (at.v - r) as usize..=(at.v + r) as usize {
                for tx in x0..=x1 {
                    lit += u32::from(at.lit(map[index(tx, ty)]));
                }
            }
        } else {
            for dy in -r..=r {
                let ty = (at.v + dy).clamp(0, n - 1) as usize;
                for dx in -r..=r {
                    let tx = (at.u + dx).clamp(0, n - 1) as usize;
                    lit += u32::from(at.lit(map[index(tx, ty)]));
                }
            }
        }
        let k = (2 * r + 1) * (2 * r + 1);
        lit as f32 / k as f32
    }

    /// [`LightView::visibility`] through transparent occluders: where the
    /// opaque map lets the light reach `p`, `through(texel, d, b)` says
    /// what fraction passes the transparent surfaces stored for that
    /// texel (its row-by-row index) nearer than d − b (d the receiver's
    /// distance along the view, b its bias): a scalar and per channel.
    /// Returns the PCF averages of both; the scalar rounded to f32 is the
    /// mask value. Where `through` always gives (1, 1), that is the same
    /// bits as `visibility`'s.
    #[must_use]
    pub fn transmission(
        &self,
        map: &[f32],
        (p, n): (DVec3, DVec3),
        ndotl: f64,
        pcf: u32,
        bias: [f64; 2],
        through: impl Fn(usize, f64, f64) -> (f64, DVec3),
    ) -> (f64, DVec3) {
        let size = self.size as usize;
        self.transmission_by(
            map,
            |x, y| y * size + x,
            (p, n),
            ndotl,
            (pcf, bias),
            through,
        )
    }

    /// [`LightView::transmission`] of a receiver already located
    /// ([`LightView::locate`]) in a map stored in tiles (see
    /// [`tiled_index`]); `through` still takes the row-by-row index.
    #[must_use]
    pub(crate) fn transmission_tiled_at(
        &self,
        map: &[f32],
        at: &Located,
        pcf: u32,
        through: impl Fn(usize, f64, f64) -> (f64, DVec3),
    ) -> (f64, DVec3) {
        let size = self.size as usize;
        self.transmission_at(map, |x, y| tiled_index(size, x, y), at, pcf, through)
    }

    /// [`LightView::transmission`] with texel (x, y) at `map[index(x, y)]`.
    #[inline]
    fn transmission_by(
        &self,
        map: &[f32],
        index: impl Fn(usize, usize) -> usize,
        (p, n): (DVec3, DVec3),
        ndotl: f64,
        (pcf, bias): (u32, [f64; 2]),
        through: impl Fn(usize, f64, f64) -> (f64, DVec3),
    ) -> (f64, DVec3) {
        match self.locate(p, n, ndotl, pcf, bias) {
            Some(at) => self.transmission_at(map, index, &at, pcf, through),
            None => (1.0, DVec3::ONE),
        }
    }

    /// The PCF averages of [`LightView::transmission`] over the kernel of
    /// radius `pcf` around `at`, texel (x, y) at `map[index(x, y)]`,
    /// clamped to the map's edges.
    #[inline]
    fn transmission_at(
        &self,
        map: &[f32],
        index: impl Fn(usize, usize) -> usize,
        at: &Located,
        pcf: u32,
        through: impl Fn(usize, f64, f64) -> (f64, DVec3),
    ) -> (f64, DVec3) {
        let n = i64::from(self.size);
        let r = i64::from(pcf);
        let (mut lit, mut rgb) = (0.0f64, DVec3::ZERO);
        for dy in -r..=r {
            let ty = (at.v + dy).clamp(0, n - 1);
            for dx in -r..=r {
                let tx = (at.u + dx).clamp(0, n - 1);
                if at.lit(map[index(tx as usize, ty as usize)]) {
                    let (t, c) = through((ty * n + tx) as usize, at.d, at.b);
                    lit += t;
                    rgb += c;
                }
            }
        }
        let k = ((2 * r + 1) * (2 * r + 1)) as f64;
        // lit / k in f64, rounded once to f32 by the caller: for whole
        // texel counts the same bits as `visibility`'s f32 division
        // (53 ≥ 2·24 + 2 bits, so the double rounding is exact).
        (lit / k, rgb / k)
    }

    /// The distance along the view of a depth stored in the map: infinite
    /// where nothing was drawn (q ≤ 0).
    #[inline]
    #[must_use]
    pub fn distance(&self, q: f32) -> f64 {
        match self.ortho_far {
            _ if q <= 0.0 => f64::INFINITY,
            Some(far) => (2.0 - f64::from(q)) * far,
            None => 1.0 / f64::from(q),
        }
    }

    /// Where `p` falls in the map (its texel and distance) and its bias;
    /// `None` outside the view. The first step of every look-up
    /// ([`LightView::visibility`]), public so that `scanline explain` can
    /// show it.
    #[inline]
    #[must_use]
    pub fn locate(
        &self,
        p: DVec3,
        n: DVec3,
        ndotl: f64,
        pcf: u32,
        bias: [f64; 2],
    ) -> Option<Located> {
        // Normal offset: the receiver is looked up NORMAL_OFFSET texels
        // (of its own distance) along its normal.
        let at = match self.ortho_far {
            Some(_) => self.texel,
            None => {
                let w = self.depth_of(p);
                if w.is_nan() || w <= 0.0 {
                    return None;
                }
                self.texel * w
            }
        };
        let c = self.matrix * (p + n * (NORMAL_OFFSET * at)).extend(1.0);
        let d = c.w;
        let (x, y, texel) = match self.ortho_far {
            Some(_) => (c.x, c.y, self.texel),
            None if d > 0.0 => (c.x / d, c.y / d, self.texel * d),
            None => return None,
        };
        if !(x.abs() <= 1.0 && y.abs() <= 1.0) {
            return None;
        }
        let u = ((x + 1.0) * 0.5 * self.size as f64) as i64;
        let v = ((1.0 - y) * 0.5 * self.size as f64) as i64;
        let ndotl = ndotl.clamp(1e-6, 1.0);
        let tan = ((1.0 - ndotl * ndotl).max(0.0).sqrt() / ndotl).min(20.0);
        let b = texel * (bias[0] + bias[1] * f64::from(pcf + 1) * tan);
        // d ≤ distance(q) + b as one comparison of the stored q (see
        // `Located::lit`): distance is 1/q, or (2 − q)·far orthographic.
        let e = d - b;
        let q_max = match self.ortho_far {
            _ if e <= 0.0 => f64::INFINITY,
            Some(far) => 2.0 - e / far,
            None => 1.0 / e,
        };
        // Nothing drawn (q ≤ 0) is always lit: the threshold is at least 0.
        let q_max = f32_at_most(q_max).max(0.0);
        Some(Located { u, v, d, b, q_max })
    }

    /// The first half of [`LightView::locate4`]: four receivers moved
    /// along their normals and projected, on lanes.
    #[inline]
    pub(crate) fn project4(&self, (p, n): (&[DVec3; 4], &[DVec3; 4])) -> Projected4 {
        let sp = f64x4::splat;
        let lanes = |v: &[DVec3; 4], c: usize| f64x4::new(v.map(|v| v.to_array()[c]));
        let (px, py, pz) = (lanes(p, 0), lanes(p, 1), lanes(p, 2));
        let (nx, ny, nz) = (lanes(n, 0), lanes(n, 1), lanes(n, 2));
        let m = &self.matrix;
        let ortho = self.ortho_far.is_some();
        // `depth_of`: ((x·px + y·py) + z·pz) + w.
        let w =
            ((sp(m.x_axis.w) * px + sp(m.y_axis.w) * py) + sp(m.z_axis.w) * pz) + sp(m.w_axis.w);
        let at = if ortho {
            sp(self.texel)
        } else {
            sp(self.texel) * w
        };
        let k = sp(NORMAL_OFFSET) * at;
        let (qx, qy, qz) = (px + nx * k, py + ny * k, pz + nz * k);
        let row = |r: DVec4| ((sp(r.x) * qx + sp(r.y) * qy) + sp(r.z) * qz) + sp(r.w) * sp(1.0);
        let t = m.transpose();
        let (cx, cy, d) = (row(t.x_axis), row(t.y_axis), row(t.w_axis));
        let (x, y, texel) = if ortho {
            (cx, cy, sp(self.texel))
        } else {
            (cx / d, cy / d, sp(self.texel) * d)
        };
        let size = sp(self.size as f64);
        let u = (x + sp(1.0)) * sp(0.5) * size;
        let v = (sp(1.0) - y) * sp(0.5) * size;
        let (wa, xa, ya, da) = (w.to_array(), x.to_array(), y.to_array(), d.to_array());
        let inside = std::array::from_fn(|k| {
            let behind = !ortho && (wa[k].is_nan() || wa[k] <= 0.0 || da[k] <= 0.0);
            !behind && xa[k].abs() <= 1.0 && ya[k].abs() <= 1.0
        });
        Projected4 {
            d,
            texel,
            u: u.to_array(),
            v: v.to_array(),
            inside,
        }
    }

    /// [`LightView::locate`] of four receivers side by side: each lane
    /// runs the same IEEE operations in the same order (the normal offset,
    /// glam's matrix product with w = 1, the divide, the bias with its
    /// clamps and the threshold), the scalar code's branches turned into
    /// per-lane selects, and each lane's result assembled as `locate`
    /// assembles it, so the results are the same. Four divisions and a
    /// square root a receiver, two lanes to an SSE2 instruction.
    #[cfg(test)]
    #[must_use]
    pub(crate) fn locate4(
        &self,
        pn: (&[DVec3; 4], &[DVec3; 4]),
        ndotl: [f64; 4],
        pcf: u32,
        bias: [f64; 2],
    ) -> [Option<Located>; 4] {
        self.locate_projected4(&self.project4(pn), ndotl, pcf, bias)
    }

    /// [`LightView::locate4`] of receivers already projected (by
    /// [`LightView::project4`]).
    #[must_use]
    pub(crate) fn locate_projected4(
        &self,
        at: &Projected4,
        ndotl: [f64; 4],
        pcf: u32,
        bias: [f64; 2],
    ) -> [Option<Located>; 4] {
        let sp = f64x4::splat;
        let &Projected4 {
            d,
            texel,
            u,
            v,
            inside,
        } = at;
        // `f64::clamp(1e-6, 1)`, `f64::max(·, 0)` and `f64::min(·, 20)`
        // as selects (NaN as they treat it).
        let nl = f64x4::new(ndotl);
        let nl = nl.cmp_lt(sp(1e-6)).blend(sp(1e-6), nl);
        let nl = nl.cmp_gt(sp(1.0)).blend(sp(1.0), nl);
        let s2 = sp(1.0) - nl * nl;
        let s2 = s2.cmp_gt(sp(0.0)).blend(s2, sp(0.0));
        let tan = s2.sqrt() / nl;
        let tan = tan.cmp_lt(sp(20.0)).blend(tan, sp(20.0));
        let b = texel * (sp(bias[0]) + sp(bias[1] * f64::from(pcf + 1)) * tan);
        let e = d - b;
        let q = match self.ortho_far {
            Some(far) => sp(2.0) - e / sp(far),
            None => sp(1.0) / e,
        };
        let q = e.cmp_le(sp(0.0)).blend(sp(f64::INFINITY), q).to_array();
        let (d, b) = (d.to_array(), b.to_array());
        std::array::from_fn(|k| {
            inside[k].then(|| Located {
                u: u[k] as i64,
                v: v[k] as i64,
                d: d[k],
                b: b[k],
                q_max: f32_at_most(q[k]).max(0.0),
            })
        })
    }
}

/// Four receivers projected into a view ([`LightView::project4`]): their
/// distance along the view and texel size there (lanes), their continuous
/// texel coordinates, and whether each has a texel at all.
#[derive(Clone, Copy)]
pub(crate) struct Projected4 {
    d: f64x4,
    texel: f64x4,
    u: [f64; 4],
    v: [f64; 4],
    inside: [bool; 4],
}

impl Projected4 {
    /// Where each receiver is looked up: the continuous texel coordinates
    /// (u right, v down, in [0, size]) [`LightView::locate`] truncates to
    /// its texel, `None` where it finds none (behind the view's origin or
    /// outside the map).
    pub(crate) fn texels(&self) -> [Option<(f64, f64)>; 4] {
        std::array::from_fn(|k| self.inside[k].then_some((self.u[k], self.v[k])))
    }
}

/// Rows of a tile of a depth map as the shadow pass stores it: one band
/// of the raster stage's rows.
pub(crate) const TILE_ROWS: usize = 32;

/// Columns of a tile: 32 × 32 f32 texels are one 4 KiB page, so that the
/// look-ups of neighbouring receivers, which fall on neighbouring texels
/// in any direction, stay within a few pages of a map of hundreds of
/// megabytes (row by row, a step down the map is a new page each time).
pub(crate) const TILE_COLS: usize = 32;

/// The index of texel (x, y) of a map `size` texels a side stored in
/// tiles: bands of [`TILE_ROWS`] rows one after another; in a band (of
/// `rows` rows, fewer in the last), tiles of [`TILE_COLS`] columns left to
/// right (of `cols`, fewer in the last), each row by row.
#[inline]
#[must_use]
pub(crate) fn tiled_index(size: usize, x: usize, y: usize) -> usize {
    let band = y / TILE_ROWS;
    let rows = TILE_ROWS.min(size - band * TILE_ROWS);
    let x0 = x - x % TILE_COLS;
    let cols = TILE_COLS.min(size - x0);
    band * TILE_ROWS * size + x0 * rows + (y % TILE_ROWS) * cols + (x - x0)
}

/// Rearranges one band of a map (`size` texels a row, row by row) into
/// tiles in place, as [`tiled_index`] reads them; `scratch` is reused.
#[cfg(test)]
pub(crate) fn tile_band(band: &mut [f32], size: usize, scratch: &mut Vec<f32>) {
    scratch.clear();
    scratch.extend_from_slice(band);
    tile_rows(scratch, band, size);
}

/// Writes one band of a map held row by row (`rows`, `size` texels a row)
/// into `band` (as long) in tiles, as [`tiled_index`] reads them.
pub(crate) fn tile_rows(rows: &[f32], band: &mut [f32], size: usize) {
    if size == 0 || band.is_empty() {
        return;
    }
    let n = band.len() / size;
    for x0 in (0..size).step_by(TILE_COLS) {
        let cols = TILE_COLS.min(size - x0);
        let tile = &mut band[x0 * n..(x0 + cols) * n];
        if cols == TILE_COLS {
            // Whole tile rows as arrays: a copy of known length is a few
            // vector moves, where a slice's is a call to `memcpy`.
            for (r, out) in tile.chunks_exact_mut(TILE_COLS).enumerate() {
                let from = &rows[r * size + x0..][..TILE_COLS];
                if let (Ok(out), Ok(from)) = (
                    <&mut [f32; TILE_COLS]>::try_from(out),
                    <&[f32; TILE_COLS]>::try_from(from),
                ) {
                    *out = *from;
                }
            }
            continue;
        }
        for (r, out) in tile.chunks_exact_mut(cols).enumerate() {
            out.copy_from_slice(&rows[r * size + x0..r * size + x0 + cols]);
        }
    }
}

/// A map stored in tiles back row by row.
#[must_use]
pub(crate) fn untiled(map: &[f32], size: usize) -> Vec<f32> {
    let mut out = vec![0.0; map.len()];
    for y in 0..map.len() / size.max(1) {
        for x in 0..size {
            out[y * size + x] = map[tiled_index(size, x, y)];
        }
    }
    out
}

/// How far along its normal a receiver is looked up, in texels of the
/// map at the receiver's distance: half a texel. The depth map holds the
/// flat faces of a mesh while a receiver's normal is interpolated; on a
/// finely tessellated curved surface (a scan) the two disagree by more
/// than the slope term allows near the terminator, and isolated texels
/// shadowed the surface they came from. Half a texel along the normal
/// takes the look-up off its own face there (measured on
/// `tests/extreme/scan.obj`: 20–65 such pixels at 800 × 600 without it,
/// none with it) and moves a shadow's edge by at most half a texel.
pub const NORMAL_OFFSET: f64 = 0.5;

/// A receiver's place in a light view: texel column and row, distance
/// along the view and depth bias. The receiver is lit through texel t
/// when `d <= distance(map[t]) + b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Located {
    /// Texel column.
    pub u: i64,
    /// Texel row (top first).
    pub v: i64,
    /// The receiver's distance along the view.
    pub d: f64,
    /// Its depth bias, world units.
    pub b: f64,
    /// The largest stored depth q that lets the light through: `d <=
    /// distance(q) + b` solved for q once (q = 1/distance, or 2 −
    /// distance/far orthographic, falls as the distance grows), as the
    /// largest f32 not above it (so comparing an f32 q with it is the same
    /// as comparing in f64), and at least 0 (nothing drawn, q ≤ 0, is
    /// always lit). A texel is one f32 comparison.
    pub q_max: f32,
}

impl Located {
    /// Whether a texel storing `q` lets the light reach the receiver.
    #[inline]
    #[must_use]
    pub fn lit(&self, q: f32) -> bool {
        q <= self.q_max
    }

    /// The texel's coordinates as continuous ones (its top-left corner):
    /// in the same 16-, or any whole-, texel cell as the continuous
    /// coordinates it was truncated from (`Projected4::texels`).
    #[inline]
    #[must_use]
    pub(crate) fn texel(&self) -> (f64, f64) {
        (self.u as f64, self.v as f64)
    }
}

/// The largest f32 not above `x` (−∞ for NaN): for every f32 q,
/// `f64::from(q) <= x` exactly when `q <= f32_at_most(x)`.
fn f32_at_most(x: f64) -> f32 {
    if x.is_nan() {
        return f32::NEG_INFINITY;
    }
    let t = x as f32; // nearest, saturating
    if f64::from(t) <= x {
        return t;
    }
    // One step down.
    if t == 0.0 {
        -f32::from_bits(1)
    } else if t > 0.0 {
        f32::from_bits(t.to_bits() - 1)
    } else {
        f32::from_bits(t.to_bits() + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_hold_every_texel_once_and_untile_back() {
        // Sides below, at and across tile and band multiples, with a short
        // last band and a narrow last tile.
        for size in [1usize, 7, 31, 32, 33, 64, 70, 100] {
            let rows: Vec<f32> = (0..size * size).map(|i| i as f32).collect();
            let mut tiled = rows.clone();
            let mut scratch = Vec::new();
            for band in tiled.chunks_mut(TILE_ROWS * size) {
                tile_band(band, size, &mut scratch);
            }
            let mut seen = vec![false; size * size];
            for y in 0..size {
                for x in 0..size {
                    let i = tiled_index(size, x, y);
                    assert!(!seen[i], "size {size}: ({x}, {y}) shares {i}");
                    seen[i] = true;
                    assert_eq!(tiled[i], rows[y * size + x], "size {size}: ({x}, {y})");
                }
            }
            assert_eq!(untiled(&tiled, size), rows, "size {size}");
        }
    }

    /// A point emitter at the origin in the box [−1, 1]³.
    fn unit_emitter(size: u32, pcf: u32, one_sided: Option<DVec3>) -> EmitterPlan {
        point_emitter(
            DVec3::ZERO,
            (DVec3::splat(-1.0), DVec3::splat(1.0)),
            size,
            pcf,
            one_sided,
        )
    }

    #[test]
    fn a_sure_incidence_agrees_with_the_unit_vectors() {
        // Random receivers around emitters with and without an emitting
        // side, normals of every length down to zero, points near the
        // emitter and on the side's plane: where `lights_surely` decides,
        // it decides as N·L with L from `toward` does.
        let mut state = 0x51ED_2701_u64;
        let mut rnd = move || crate::testing::xorshift(&mut state) * 2.0 - 1.0;
        let (mut decided, mut lit) = (0, 0);
        for side in [None, Some(DVec3::new(0.0, -1.0, 0.0))] {
            let e = unit_emitter(64, 0, side);
            for k in 0..20_000 {
                let scale = [1e-3, 1.0, 1e3][k % 3];
                let mut p = DVec3::new(rnd(), rnd(), rnd()) * scale;
                if k % 7 == 0 {
                    p.y = 0.0; // on the emitting side's plane
                }
                let n = match k % 5 {
                    0 => DVec3::ZERO,
                    1 => DVec3::new(rnd(), 0.0, 0.0),
                    _ => DVec3::new(rnd(), rnd(), rnd()).normalize_or_zero(),
                };
                let exact = e.toward(p).is_some_and(|l| n.dot(l) > 0.0);
                if let Some(sure) = e.lights_surely(p, n) {
                    assert_eq!(sure, exact, "p {p} n {n} side {side:?}");
                    decided += 1;
                    lit += usize::from(sure);
                }
            }
        }
        assert!(
            decided > 30_000 && lit > 5_000,
            "{decided} decided, {lit} lit"
        );
        // A spot or a directional light is never decided this way.
        let dir = EmitterPlan {
            position: None,
            to_light: Some(DVec3::Y),
            one_sided: None,
            spot: None,
            views: Vec::new(),
            cascades: None,
        };
        assert_eq!(dir.lights_surely(DVec3::ZERO, DVec3::Y), None);
    }

    /// A directional light's view fitted to a 10 × 10 floor seen by
    /// [`camera`] at 400 × 300.
    fn floor_view() -> LightView {
        let bounds = (DVec3::new(-5.0, 0.0, -5.0), DVec3::new(5.0, 1.0, 5.0));
        fit_directional(
            &camera(),
            (400, 300),
            bounds,
            DVec3::new(0.3, -1.0, 0.2),
            1024,
            1,
        )
        .unwrap()
    }

    fn camera() -> Camera {
        Camera {
            eye: DVec3::new(0.0, 3.0, 6.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }

    #[test]
    fn the_f32_threshold_compares_as_the_f64_one_does() {
        for x in [
            0.5,
            1.0 / 3.0,
            2.0 - 1e-9,
            1e-40,
            -1e-40,
            -0.3,
            0.0,
            f64::INFINITY,
            1e39,
        ] {
            let t = f32_at_most(x);
            assert!(f64::from(t) <= x, "{x}");
            for q in [t, f32::from_bits(t.to_bits().wrapping_add(1))] {
                if q.is_finite() {
                    assert_eq!(f64::from(q) <= x, q <= t, "{x} {q}");
                }
            }
        }
        assert_eq!(f32_at_most(f64::NAN), f32::NEG_INFINITY);
    }

    #[test]
    fn receiver_sizes_round_up_to_eight_within_the_bounds() {
        let most = RECEIVER_SIZES.1;
        assert_eq!(LightView::receiver_size(0.0, most), RECEIVER_SIZES.0);
        assert_eq!(LightView::receiver_size(1000.2, most), RECEIVER_SIZES.0);
        assert_eq!(LightView::receiver_size(2000.2, most), 2008);
        assert_eq!(LightView::receiver_size(1e9, most), RECEIVER_SIZES.1);
        assert_eq!(LightView::receiver_size(f64::NAN, most), RECEIVER_SIZES.1);
        // An image's ceiling: the fixed default's side, at least 2048.
        let hd = receiver_ceiling(1920, 1080);
        assert_eq!(hd, 3840);
        assert_eq!(LightView::receiver_size(2000.2, hd), 2008);
        assert_eq!(LightView::receiver_size(7776.0, hd), 3840);
        assert_eq!(LightView::receiver_size(f64::NAN, hd), 3840);
        assert_eq!(receiver_ceiling(120, 80), 2048);
        assert_eq!(
            LightView::receiver_size(5000.0, receiver_ceiling(120, 80)),
            2048
        );
        assert_eq!(receiver_ceiling(8000, 10), 8192);
    }

    #[test]
    fn a_resized_view_keeps_its_fit_and_its_texel_scales() {
        let e = unit_emitter(1024, 1, None);
        let v = &e.views[0];
        assert_eq!(v.resized(1024, 1), *v);
        let small = v.resized(256, 1);
        assert_eq!((small.size, small.axis), (256, v.axis));
        // About four times the texel (the PCF margin is whole texels).
        assert!((small.texel / v.texel - 4.0).abs() < 0.1);
        let p = DVec3::new(0.9, 0.1, 0.2);
        let need = v.size_for(p, v.texel_at(p).unwrap());
        assert!((need - 1024.0).abs() < 1e-9, "{need}");
    }

    #[test]
    fn default_map_size_is_clamped() {
        assert_eq!(default_map_size(320, 240), 1024);
        assert_eq!(default_map_size(1920, 1080), 3840);
        assert_eq!(default_map_size(8000, 10), 8192);
    }

    #[test]
    fn directional_fit_contains_the_visible_receivers() {
        let view = floor_view();
        // The centre of the floor is visible and must map inside the view.
        let c = view.matrix * DVec4::new(0.0, 0.0, 0.0, 1.0);
        assert!(c.x.abs() < 1.0 && c.y.abs() < 1.0);
        assert!(c.w > 0.0 && c.w < view.far);
        // A caster high above, toward the light, is in front of the map's near plane.
        let top = view.matrix * DVec4::new(0.0, 1.0, 0.0, 1.0);
        assert!(top.w >= 0.0);
    }

    #[test]
    fn cascades_split_the_receivers_by_depth_and_each_holds_its_own() {
        let bounds = (DVec3::new(-6.0, 0.0, -6.0), DVec3::new(6.0, 1.0, 6.0));
        let cam = camera();
        let dir = DVec3::new(0.3, -1.0, 0.2);
        let (views, c) = fit_cascades(&cam, (400, 300), bounds, dir, 1024, 1).unwrap();
        assert!((2..=MAX_CASCADES).contains(&views.len()), "{}", views.len());
        assert_eq!(c.splits.len() + 1, views.len());
        assert!(c.splits.windows(2).all(|w| w[0] < w[1]));
        let e = EmitterPlan {
            position: None,
            to_light: Some(-dir.normalize()),
            one_sided: None,
            spot: None,
            views,
            cascades: Some(c.clone()),
        };
        // Floor points the camera sees: each in the cascade of its depth,
        // and inside that cascade's map.
        for p in [
            DVec3::new(0.0, 0.0, 4.0),
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(-2.0, 0.0, -3.0),
            DVec3::new(0.5, 0.0, -5.5),
        ] {
            let k = e.view_for(p);
            let d = (p - c.eye).dot(c.forward);
            if k > 0 {
                assert!(d >= c.splits[k - 1]);
            }
            if k < c.splits.len() {
                assert!(d < c.splits[k]);
            }
            let q = e.views[k].matrix * p.extend(1.0);
            assert!(
                q.x.abs() < 1.0 && q.y.abs() < 1.0,
                "{p} in cascade {k}: {q}"
            );
        }
        // A near cascade covers less of the floor than a far one.
        assert!(e.views[0].texel < e.views[e.views.len() - 1].texel);
    }

    #[test]
    fn tiled_look_ups_are_the_row_by_row_ones() {
        // A side that is no multiple of a tile, random depths, receivers
        // all over a face (kernels inside tiles, across them, at edges).
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut rnd = move || crate::testing::xorshift(&mut state);
        for (size, pcf) in [(100u32, 0u32), (100, 1), (70, 2), (1024, 1)] {
            let e = unit_emitter(size, pcf, None);
            let rows: Vec<f32> = (0..size * size).map(|_| (0.5 + rnd()) as f32).collect();
            let mut tiled = rows.clone();
            let mut scratch = Vec::new();
            for band in tiled.chunks_mut(TILE_ROWS * size as usize) {
                tile_band(band, size as usize, &mut scratch);
            }
            let (mut sum, mut count) = (0.0f64, 0u32);
            for _ in 0..4000 {
                let p = DVec3::new(rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, -(1.0 + rnd() * 0.6));
                let n = DVec3::Z;
                let view = &e.views[e.view_for(p)];
                for bias in [[0.0, 0.0], [1.0, 1.0]] {
                    let want = view.visibility(&rows, (p, n), 0.8, pcf, bias);
                    assert_eq!(
                        want.to_bits(),
                        view.visibility_tiled(&tiled, (p, n), 0.8, pcf, bias)
                            .to_bits(),
                        "size {size} pcf {pcf} at {p}"
                    );
                    sum += f64::from(want);
                    count += 1;
                }
            }
            // Both lit and shadowed texels were met.
            let mean = sum / f64::from(count);
            assert!(mean > 0.1 && mean < 0.9, "size {size}: mean {mean}");
        }
    }

    #[test]
    fn four_receivers_are_located_as_one_at_a_time() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut rnd = move || crate::testing::xorshift(&mut state);
        let ortho = floor_view();
        let cube = unit_emitter(512, 2, None);
        let mut views = vec![ortho];
        views.extend(cube.views.iter().cloned());
        for view in &views {
            let (mut found, mut outside) = (0, 0);
            for _ in 0..2000 {
                // Points around the view (some outside it, some behind a
                // perspective view's origin), normals of any length (some
                // zero), N·L from below the clamp to above 1.
                let mut p: [DVec3; 4] = std::array::from_fn(|_| {
                    DVec3::new(rnd() * 12.0 - 6.0, rnd() * 4.0 - 2.0, rnd() * 12.0 - 6.0)
                });
                let mut n: [DVec3; 4] = std::array::from_fn(|k| {
                    DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5)
                        * if k == 3 { 0.0 } else { 2.0 }
                });
                if let Some(axis) = view.axis.filter(|_| rnd() < 0.1) {
                    // Just in front of a cube face's origin, the normal
                    // offset taking the point behind it.
                    p[2] = axis * 1e-9 + axis.any_orthogonal_vector() * (rnd() * 1e-9);
                    n[2] = -axis * 1e10;
                }
                let ndotl: [f64; 4] = std::array::from_fn(|k| match k {
                    0 => rnd() * 1e-6,
                    1 => 1.0 + rnd() * 1e-9,
                    _ => rnd(),
                });
                for (pcf, bias) in [(0, [0.0, 0.0]), (2, [1.0, 1.5])] {
                    let got = view.locate4((&p, &n), ndotl, pcf, bias);
                    for k in 0..4 {
                        let want = view.locate(p[k], n[k], ndotl[k], pcf, bias);
                        let bits = |l: Option<Located>| {
                            l.map(|l| (l.u, l.v, l.d.to_bits(), l.b.to_bits(), l.q_max.to_bits()))
                        };
                        assert_eq!(bits(got[k]), bits(want), "{p:?} lane {k}");
                        if want.is_some() {
                            found += 1;
                        } else {
                            outside += 1;
                        }
                    }
                }
            }
            assert!(
                found > 100 && outside > 100,
                "{found} located, {outside} not"
            );
        }
    }

    #[test]
    fn cube_faces_cover_every_direction_once() {
        let e = unit_emitter(256, 0, None);
        assert_eq!(e.views.len(), 6);
        for d in [
            DVec3::X,
            DVec3::new(0.3, -0.9, 0.1),
            DVec3::new(-0.5, 0.5, 0.7),
        ] {
            let v = &e.views[e.view_for(d)];
            let c = v.matrix * d.extend(1.0);
            assert!(
                c.w > 0.0 && (c.x / c.w).abs() <= 1.0 && (c.y / c.w).abs() <= 1.0,
                "{d}"
            );
        }
    }

    #[test]
    fn one_sided_rectangle_skips_the_face_behind() {
        let e = unit_emitter(256, 0, Some(-DVec3::Y));
        assert_eq!(e.views.len(), 5);
        assert!(e.toward(DVec3::new(0.0, 1.0, 0.0)).is_none());
        assert!(e.toward(DVec3::new(0.0, -1.0, 0.0)).is_some());
    }

    #[test]
    fn empty_map_is_lit_and_a_near_occluder_shadows() {
        let e = unit_emitter(64, 0, None);
        let view = &e.views[e.view_for(-DVec3::Y)];
        let mut map = vec![0.0f32; 64 * 64];
        let p = DVec3::new(0.0, -1.0, 0.0);
        assert_eq!(
            view.visibility(&map, (p, DVec3::Y), 1.0, 0, [1.0, 1.0]),
            1.0
        );
        map.fill(1.0 / 0.5); // an occluder at depth 0.5
        assert_eq!(
            view.visibility(&map, (p, DVec3::Y), 1.0, 0, [1.0, 1.0]),
            0.0
        );
    }
}
