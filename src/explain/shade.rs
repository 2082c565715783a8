//! `scanline explain --stage shade`: the illumination model at one pixel,
//! term by term, down to the value the PNG stores.
//!
//! ```text
//!  1 the pixel          the image, the pixel marked; the visible object,
//!                       point and depth; the shading method and what it
//!                       interpolates (Gouraud: vertex intensities and
//!                       weights; Phong: the normal before and after
//!                       normalising; flat: the face normal at the centroid)
//!  2 the vectors        N, V, and per light L and H drawn at the point
//!  3 … one per light    L, d, f(d) with a0 a1 a2, N·L, H, N·H, (N·H)^s, the
//!                       shadow mask, the diffuse and specular terms in RGB
//!  n−2 the sum          ambient + Σ terms, the clamp, transparency's
//!                       (1 − k_t)·I_reflect + k_t·I_trans, a bar per term
//!  n−1 the samples      with supersampling, each sample and the average
//!  n the display        exposure, the level chosen, the gamma table,
//!                       dithering, and `stored: R G B`
//! ```
//!
//! Where the numbers come from. The frame is the renderer's: rendered with
//! [`Renderer::with_layers`] (its ambient, per-light and normal layers) and,
//! with supersampling, its sample image ([`Renderer::sample_frame`]). The
//! visible point is the pixel ray at the renderer's depth 1/w (the camera's
//! pixel rays, as the shadow pass reconstructs it), the normal the one the
//! renderer shaded with (its normal layer), the shadow mask the renderer's.
//! The terms are evaluated through the renderer's own functions, not a
//! copy: [`ShadingLight::incidence`], [`attenuate`], [`spec_pow`],
//! [`contribution`] (once with the diffuse coefficients alone, once with
//! the specular), [`clamp_rgb`], [`ShadeContext::vertex_attrs`] for Gouraud
//! vertices, [`refract`] for glass. The display stage is the frame's own
//! [`Display`]: its levels, lookup table and dithering; the stored value is
//! what [`Frame::to_display_image`] writes, so it is the PNG's pixel.
//!
//! This is a separate evaluation path: the renderer's span loops know
//! nothing of it and pay nothing for it. What it does not do: find the
//! triangle the renderer drew by the renderer's bins (it searches the
//! scene's triangles for the one the visible point lies on), or trace the
//! transparency march (it shows the refracted direction and what the
//! composite made of it). The frames are drawn by module `steps`.

mod steps;
mod text;

use glam::{DMat3, DVec3};

use super::frames::Frames;
use super::story::prepared_mesh;
use super::Explanation;
use crate::camera::Rays;
use crate::clip::MAX_ATTRS;
use crate::display::{Bayer, Display, DisplayImage, Dither, Exposure};
use crate::error::{Error, Location, Result};
use crate::light::{
    attenuate, contribution, illuminate, spec_pow, Coefficients, Emitter, ShadingLight,
};
use crate::render::{Frame, Renderer};
use crate::scene::{Interpolation, LightKind, Scene, Shading};
use crate::shade::{clamp_rgb, face_normal, ShadeContext};
use crate::transparency::{refract, Refraction};

pub use text::shade_text;

/// One light's terms at the shading point.
#[derive(Debug, Clone, PartialEq)]
pub struct LightTerm {
    /// The light's index in `[[lights]]`.
    pub light: usize,
    /// Its kind: point, directional, spot or area.
    pub kind: &'static str,
    /// I_L (after the display's exposure).
    pub intensity: DVec3,
    /// Unit vector toward the light (`None`: an area light, whose
    /// emitters each have their own, or a light that does not reach).
    pub l: Option<DVec3>,
    /// The distance to the light (point and spot lights).
    pub d: Option<f64>,
    /// a0, a1, a2.
    pub a: [f64; 3],
    /// f(d) = min(1, 1/(a0 + a1·d + a2·d²)); 1 for a directional light.
    pub fd: f64,
    /// A spot light's cone factor (cos θ)^falloff.
    pub spot: Option<f64>,
    /// N·L.
    pub ndotl: f64,
    /// The halfway vector H = (L + V)/‖L + V‖.
    pub h: Option<DVec3>,
    /// N·H, clamped to [0, 1].
    pub ndoth: f64,
    /// (N·H)^s.
    pub powed: f64,
    /// An area light's emitter count (0 for the others).
    pub emitters: usize,
    /// The renderer's shadow mask at the sample (`None`: casts no shadows).
    pub mask: Option<f32>,
    /// The tint transparent occluders filter the light with (1 if none).
    pub tint: [f32; 3],
    /// f(d)·I_L·k_d·S_d·(N·L), before the mask.
    pub diffuse: DVec3,
    /// f(d)·I_L·k_s·S_s·(N·H)^s, before the mask.
    pub specular: DVec3,
    /// (diffuse + specular)·mask·tint: what the light adds.
    pub term: DVec3,
    /// The renderer's layers at the sample: diffuse and specular, mask
    /// applied.
    pub layer: Option<(DVec3, DVec3)>,
}

/// A transparent surface in front of the visible point.
#[derive(Debug, Clone, PartialEq)]
pub struct Glass {
    /// The object.
    pub object: usize,
    /// k_t and η.
    pub kt: f64,
    /// See `kt`.
    pub ior: f64,
    /// Where the ray meets it.
    pub point: DVec3,
    /// Its normal, facing the viewer.
    pub normal: DVec3,
    /// The refracted direction (`None`: total internal reflection).
    pub refracted: Option<DVec3>,
    /// I_reflect: the model at that point, clamped.
    pub reflect: [f32; 3],
}

/// The visible opaque surface at a sample, and its shading.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// The object and triangle (in the documented order after
    /// tessellation).
    pub object: usize,
    /// See `object`.
    pub triangle: usize,
    /// The material's name.
    pub material: String,
    /// The renderer's 1/w at the sample, and w.
    pub q: f32,
    /// See `q`.
    pub w: f64,
    /// The visible point (the pixel ray at depth w).
    pub point: DVec3,
    /// The shading method.
    pub method: Shading,
    /// The triangle's world vertices.
    pub vertices: [DVec3; 3],
    /// Their unit world normals.
    pub vertex_normals: [DVec3; 3],
    /// The interpolation weights of the triangle's vertices: the point's
    /// barycentric coordinates (perspective-correct interpolation), or the
    /// sample centre's in the projected triangle (screen-linear).
    pub weights: [f64; 3],
    /// Whether the weights are screen-linear.
    pub screen_linear: bool,
    /// Gouraud: the vertex intensities (clamped at the vertices; in the
    /// shadow mode unclamped, each light's term times its mask).
    pub vertex_colors: Option<[DVec3; 3]>,
    /// Whether the scene is in the shadow mode (a light casts shadows).
    pub split: bool,
    /// Gouraud: Σ weight·vertex intensity.
    pub interpolated_color: DVec3,
    /// Phong: the interpolated normal before normalising.
    pub raw_normal: DVec3,
    /// Where the model is evaluated: the point (Phong, Gouraud for
    /// reference) or the triangle's centroid (flat).
    pub at: DVec3,
    /// The unit normal the model uses, facing the viewer (the renderer's
    /// normal layer where it has one).
    pub n: DVec3,
    /// Unit vector toward the eye.
    pub v: DVec3,
    /// The material's coefficients (after exposure).
    pub coeffs: Coefficients,
    /// k_a, k_d, k_s (per channel) and the colours.
    pub ka: DVec3,
    /// See `ka`.
    pub kd: DVec3,
    /// See `ka`.
    pub ks: DVec3,
    /// S_d.
    pub sd: DVec3,
    /// S_s.
    pub ss: DVec3,
    /// Every light that lights anything, in scene order.
    pub lights: Vec<LightTerm>,
    /// The renderer's ambient layer at the sample.
    pub ambient_layer: Option<DVec3>,
    /// ambient + Σ terms (Gouraud: the interpolated vertex intensities).
    pub sum: DVec3,
    /// The sum clamped to [0, 1].
    pub clamped: [f32; 3],
}

/// One sample of the pixel (the pixel itself without supersampling).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Its position on the sample grid.
    pub at: (u32, u32),
    /// The renderer's linear colour there.
    pub linear: [f32; 3],
}

/// The display stage of one channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel {
    /// The wanted intensity: the linear value clipped to [0, 1].
    pub wanted: f64,
    /// The threshold the level is chosen with: ½ nearest, a Bayer
    /// threshold; `None` for error diffusion.
    pub threshold: Option<f64>,
    /// The level chosen, k.
    pub level: usize,
    /// I_k.
    pub intensity: f64,
    /// The gamma-corrected drive value V_k from the lookup table.
    pub voltage: f64,
    /// The stored value.
    pub code: u16,
}

/// One pixel's shading, from the model to the stored value.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadeTrace {
    /// The pixel.
    pub pixel: (u32, u32),
    /// The image size.
    pub size: (u32, u32),
    /// Samples per pixel side.
    pub supersample: u32,
    /// Each sample, row by row.
    pub samples: Vec<Sample>,
    /// The sample explained term by term (the one at the pixel's centre).
    pub detail: usize,
    /// What the ray sees there (`None`: the background).
    pub surface: Option<Surface>,
    /// Transparent surfaces in front of it, nearest first.
    pub glass: Vec<Glass>,
    /// The background colour (exposed).
    pub background: [f32; 3],
    /// The pixel's linear colour: the renderer's (the samples' mean).
    pub linear: [f32; 3],
    /// The display's exposure.
    pub exposure: Exposure,
    /// Its dithering.
    pub dither: Dither,
    /// Levels per channel, and their spacing (`Some(r)`: I_k = r^k·I_0).
    pub levels: usize,
    /// See `levels`.
    pub ratio: Option<f64>,
    /// I_0.
    pub min_intensity: [f64; 3],
    /// The response curves, as named in the table.
    pub transfer: [String; 3],
    /// Bits per stored value.
    pub bit_depth: u32,
    /// The display stage per channel.
    pub channels: [Channel; 3],
    /// The stored value, as the PNG has it.
    pub stored: [u16; 3],
}

/// Traces pixel `pixel` (x, y from the top left, 0-based) of the scene's
/// image.
pub fn shade_trace(scene: &Scene, pixel: (u32, u32)) -> Result<ShadeTrace> {
    let mut t = shade_traces(scene, &[pixel])?;
    t.pop()
        .ok_or_else(|| Error::input(Location::default().field("--pixel"), "no pixel"))
}

/// Traces several pixels of one render of the scene, in the order given.
pub fn shade_traces(scene: &Scene, pixels: &[(u32, u32)]) -> Result<Vec<ShadeTrace>> {
    scene.validate()?;
    let (w, h) = (scene.image.width, scene.image.height);
    for &(px, py) in pixels {
        if px >= w || py >= h {
            return Err(Error::input(
                Location::default().field("--pixel"),
                format!("({px}, {py}) is outside the {w}x{h} image"),
            ));
        }
    }
    let renderer = Renderer::new(scene)?.with_layers(true);
    let frame = renderer.render();
    let samples_frame = renderer.sample_frame();
    let sf: &Frame = samples_frame.as_ref().unwrap_or(&frame);
    let image = frame.to_display_image();
    let exposed = crate::display::expose(scene);
    let meshes: Vec<WorldMesh> = (0..scene.objects.len())
        .map(|k| world_mesh(scene, k))
        .collect();
    let rendered = Rendered {
        scene: &exposed,
        meshes: &meshes,
        frame: &frame,
        samples: sf,
        image: &image,
    };
    Ok(pixels.iter().map(|&p| rendered.trace(p)).collect())
}

/// One render, as the traces read it.
struct Rendered<'a> {
    /// The scene after the display's exposure.
    scene: &'a Scene,
    /// Every object's triangles in world space.
    meshes: &'a [WorldMesh],
    frame: &'a Frame,
    /// The sample image (the frame itself at one sample a pixel).
    samples: &'a Frame,
    /// The stored image.
    image: &'a DisplayImage,
}

impl Rendered<'_> {
    fn trace(&self, pixel: (u32, u32)) -> ShadeTrace {
        let (xs, frame, sf) = (self.scene, self.frame, self.samples);
        let (px, py) = pixel;
        let n = xs.render.supersample.max(1);
        let mut samples = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let at = (px * n + i, py * n + j);
                let k = (at.1 * sf.width + at.0) as usize;
                samples.push(Sample {
                    at,
                    linear: sf.color[k],
                });
            }
        }
        // The sample at the centre (for even n, the one right and below it).
        let detail = ((n / 2) * n + n / 2) as usize;
        let (sx, sy) = samples[detail].at;
        let rays = Rays::new(&xs.camera, sf.width, sf.height);
        let q = sf.depth[(sy * sf.width + sx) as usize];
        let surface = if q > 0.0 {
            surface_at(xs, self.meshes, sf, &rays, (sx, sy), q)
        } else {
            None
        };
        let far = surface.as_ref().map_or(f64::INFINITY, |s| s.w);
        let glass = glass_in_front(xs, self.meshes, &rays, (sx, sy), far);
        let linear = frame.color[(py * frame.width + px) as usize];
        let display = &frame.display;
        let stored = stored_at(self.image, px, py);
        let settings = display.settings();
        ShadeTrace {
            pixel,
            size: (frame.width, frame.height),
            supersample: n,
            samples,
            detail,
            surface,
            glass,
            background: clamp_rgb(xs.image.background),
            linear,
            exposure: settings.exposure,
            dither: settings.dither,
            levels: display.levels()[0].count(),
            ratio: display.levels()[0].ratio(),
            min_intensity: [0, 1, 2].map(|c| display.levels()[c].min()),
            transfer: display.transfer().map(|t| format!("{t:?}")),
            bit_depth: display.bit_depth(),
            channels: channels(display, linear, (px, py), stored),
            stored,
        }
    }
}

/// The stored value of pixel (x, y).
fn stored_at(img: &DisplayImage, x: u32, y: u32) -> [u16; 3] {
    match img {
        DisplayImage::Rgb8(i) => i.get_pixel(x, y).0.map(u16::from),
        DisplayImage::Rgb16(i) => i.get_pixel(x, y).0,
    }
}

/// The display stage per channel, through the display's own levels and
/// table. With error diffusion the level is the one the stored value
/// names (the diffused error depends on the pixels before).
fn channels(
    display: &Display,
    linear: [f32; 3],
    (x, y): (u32, u32),
    stored: [u16; 3],
) -> [Channel; 3] {
    let levels = display.levels();
    let lut = display.lut();
    let threshold = match display.settings().dither {
        Dither::None => Some(0.5),
        Dither::Ordered { size } => Bayer::new(size).map(|b| b.threshold(x as usize, y as usize)),
        Dither::FloydSteinberg => None,
    };
    [0, 1, 2].map(|c| {
        let v = f64::from(linear[c]);
        let wanted = if v > 0.0 { v.min(1.0) } else { 0.0 };
        let level = match threshold {
            Some(t) => levels[c].level(wanted, t),
            None => lut
                .codes(c)
                .iter()
                .position(|&k| k == stored[c])
                .unwrap_or(0),
        };
        Channel {
            wanted,
            threshold,
            level,
            intensity: levels[c].values()[level],
            voltage: lut.voltages(c)[level],
            code: lut.code(c, level),
        }
    })
}

/// An object's mesh in world space: positions, unit normals, triangles.
struct WorldMesh {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    mirrored: bool,
}

fn world_mesh(scene: &Scene, object: usize) -> WorldMesh {
    let obj = &scene.objects[object];
    let mesh = prepared_mesh(crate::tessellate::object_mesh(scene, object));
    let model = obj.model_matrix();
    let m3 = DMat3::from_mat4(model);
    let nm = m3.inverse().transpose();
    WorldMesh {
        positions: mesh
            .positions
            .iter()
            .map(|p| model.transform_point3(*p))
            .collect(),
        normals: mesh
            .normals
            .iter()
            .map(|n| (nm * *n).normalize_or_zero())
            .collect(),
        triangles: mesh.triangles.clone(),
        mirrored: m3.determinant() < 0.0,
    }
}

/// Barycentric weights of `p` projected onto triangle `t`'s plane, and
/// its distance to the plane; `None` for a degenerate triangle.
fn barycentric(t: [DVec3; 3], p: DVec3) -> Option<([f64; 3], f64)> {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let n = e1.cross(e2);
    let n2 = n.length_squared();
    if n2 <= 0.0 || !n2.is_finite() {
        return None;
    }
    let d = p - t[0];
    let b1 = d.cross(e2).dot(n) / n2;
    let b2 = e1.cross(d).dot(n) / n2;
    Some(([1.0 - b1 - b2, b1, b2], (d.dot(n) / n2.sqrt()).abs()))
}

/// The opaque triangle the visible point `p` lies on: the nearest plane
/// among those whose triangle contains its projection (a small margin
/// for the snapping), else the nearest overall.
fn find_triangle(
    scene: &Scene,
    meshes: &[WorldMesh],
    p: DVec3,
    tol: f64,
) -> Option<(usize, usize, [f64; 3])> {
    let mut best: Option<(f64, usize, usize, [f64; 3])> = None;
    for (oi, obj) in scene.objects.iter().enumerate() {
        if scene.materials[obj.material].kt > 0.0 {
            continue;
        }
        let m = &meshes[oi];
        for (ti, tri) in m.triangles.iter().enumerate() {
            let t = tri.map(|i| m.positions[i as usize]);
            let Some((b, dist)) = barycentric(t, p) else {
                continue;
            };
            let outside = (-b[0]).max(-b[1]).max(-b[2]).max(0.0);
            let size = (t[1] - t[0]).length().max((t[2] - t[0]).length());
            let score = dist + outside * size + if outside * size > tol { 1e3 } else { 0.0 };
            if best.as_ref().is_none_or(|(s, ..)| score < *s) {
                best = Some((score, oi, ti, b));
            }
        }
    }
    best.map(|(_, o, t, b)| (o, t, b))
}

/// The barycentric weights of sample `at`'s centre in the triangle
/// projected onto the sample grid; `None` when a vertex is behind the eye
/// or the projection is degenerate.
fn screen_weights(rays: &Rays, t: [DVec3; 3], at: (u32, u32)) -> Option<[f64; 3]> {
    let s: Vec<(f64, f64)> = t
        .iter()
        .map(|p| rays.screen_of(*p))
        .collect::<Option<_>>()?;
    let (x, y) = (f64::from(at.0) + 0.5, f64::from(at.1) + 0.5);
    let area = (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (s[1].1 - s[0].1);
    if area == 0.0 || !area.is_finite() {
        return None;
    }
    let w1 = ((x - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (y - s[0].1)) / area;
    let w2 = ((s[1].0 - s[0].0) * (y - s[0].1) - (x - s[0].0) * (s[1].1 - s[0].1)) / area;
    Some([1.0 - w1 - w2, w1, w2])
}

/// The visible opaque surface at sample `at` with the renderer's 1/w `q`.
fn surface_at(
    scene: &Scene,
    meshes: &[WorldMesh],
    sf: &Frame,
    rays: &Rays,
    at: (u32, u32),
    q: f32,
) -> Option<Surface> {
    let p = rays.point(at.0 as usize, at.1 as usize, q);
    let w = 1.0 / f64::from(q);
    let tol = 2.0 * rays.pixel_size(w);
    let (object, triangle, world_weights) = find_triangle(scene, meshes, p, tol)?;
    let obj = &scene.objects[object];
    let m = &meshes[object];
    let tri = m.triangles[triangle].map(|i| i as usize);
    let vertices = tri.map(|i| m.positions[i]);
    // Perspective-correct weights are the point's barycentric coordinates
    // in the triangle; screen-linear ones are those of the sample centre
    // in the projected triangle.
    let screen = scene.render.interpolation == Interpolation::Screen;
    let weights = if screen {
        screen_weights(rays, vertices, at).unwrap_or(world_weights)
    } else {
        world_weights
    };
    let vertex_normals = tri.map(|i| m.normals[i]);
    let mat = &scene.materials[obj.material];
    let coeffs = Coefficients::new(mat, scene.ambient);
    let lights: Vec<(usize, ShadingLight)> = scene
        .lights
        .iter()
        .enumerate()
        .filter_map(|(k, l)| ShadingLight::resolve(l).map(|r| (k, r)))
        .collect();
    let eye = scene.camera.eye;
    let si = (at.1 * sf.width + at.0) as usize;
    let layers = sf.layers.as_ref();
    let raw_normal = (0..3).fold(DVec3::ZERO, |a, k| a + vertex_normals[k] * weights[k]);
    // Facing the viewer, as the renderer shades a visible face.
    let mut fnrm = face_normal(vertices);
    if m.mirrored {
        fnrm = -fnrm;
    }
    let back = fnrm.dot(eye - p) < 0.0;
    let side = if back { -1.0 } else { 1.0 };
    let layer_n = layers
        .map(|l| DVec3::from(l.normal[si].map(f64::from)))
        .filter(|n| *n != DVec3::ZERO);
    let (at_p, n) = match scene.render.shading {
        Shading::Flat => ((vertices[0] + vertices[1] + vertices[2]) / 3.0, fnrm * side),
        // Screen-linear Phong interpolates the position too.
        _ => (
            if screen {
                (0..3).fold(DVec3::ZERO, |a, k| a + vertices[k] * weights[k])
            } else {
                p
            },
            layer_n.unwrap_or_else(|| (raw_normal * side).try_normalize().unwrap_or(fnrm * side)),
        ),
    };
    let v = (eye - at_p).try_normalize().unwrap_or(n);
    let terms: Vec<LightTerm> = lights
        .iter()
        .map(|(k, l)| light_term(scene, sf, si, *k, l, &coeffs, at_p, n, v))
        .collect();
    let ambient = coeffs.ambient;
    let model_sum = terms.iter().fold(ambient, |a, t| a + t.term);
    // Gouraud: without shadows the vertex colours are clamped at the
    // vertices; in the shadow mode each light's vertex term is
    // interpolated and its mask applied per pixel (the same as masking
    // the vertex terms, the mask being one number per pixel).
    let split = !sf.masks.is_empty();
    let vertex_colors = (scene.render.shading == Shading::Gouraud).then(|| {
        let factors: Vec<DVec3> = terms
            .iter()
            .map(|t| DVec3::from(t.tint.map(f64::from)) * f64::from(t.mask.unwrap_or(1.0)))
            .collect();
        gouraud_vertices(
            scene,
            &lights,
            &coeffs,
            (vertices, vertex_normals, side),
            split.then_some(factors.as_slice()),
        )
    });
    let interpolated = vertex_colors.map_or(DVec3::ZERO, |vc| {
        (0..3).fold(DVec3::ZERO, |a, k| a + vc[k] * weights[k])
    });
    let sum = if vertex_colors.is_some() {
        interpolated
    } else {
        model_sum
    };
    Some(Surface {
        object,
        triangle,
        material: material_name(scene, obj.material),
        q,
        w,
        point: p,
        method: scene.render.shading,
        vertices,
        vertex_normals,
        weights,
        screen_linear: screen,
        vertex_colors,
        split,
        interpolated_color: interpolated,
        raw_normal,
        at: at_p,
        n,
        v,
        coeffs,
        ka: mat.ka,
        kd: mat.kd,
        ks: mat.ks,
        sd: mat.diffuse_color,
        ss: mat.specular_color,
        lights: terms,
        ambient_layer: layers.map(|l| DVec3::from(l.ambient[si].map(f64::from))),
        sum,
        clamped: clamp_rgb(sum),
    })
}

fn material_name(scene: &Scene, index: usize) -> String {
    scene.materials[index].name.clone()
}

/// Gouraud: the vertex intensities, as the vertex stage computes them
/// (through [`ShadeContext::vertex_attrs`], clamped at the vertex); in the
/// shadow mode (`factors`: each light's mask and tint at the pixel) the
/// base plus each light's vertex term times its factor, unclamped
/// ([`ShadeContext::split_illuminate`] with every light apart).
fn gouraud_vertices(
    scene: &Scene,
    lights: &[(usize, ShadingLight)],
    coeffs: &Coefficients,
    (vertices, normals, side): ([DVec3; 3], [DVec3; 3], f64),
    factors: Option<&[DVec3]>,
) -> [DVec3; 3] {
    let ls: Vec<ShadingLight> = lights.iter().map(|(_, l)| l.clone()).collect();
    let n = ls.len();
    let eye = scene.camera.eye;
    match factors {
        None => {
            let ctx = ShadeContext::new(ls, eye, Shading::Gouraud, vec![None; n], 0);
            [0, 1, 2].map(|k| {
                let mut a = [0.0; MAX_ATTRS];
                ctx.vertex_attrs(coeffs, vertices[k], normals[k] * side, false, &mut a[..3]);
                DVec3::new(a[0], a[1], a[2])
            })
        }
        Some(f) => {
            let ctx = ShadeContext::new(ls, eye, Shading::Gouraud, (0..n).map(Some).collect(), n);
            [0, 1, 2].map(|k| {
                let nv = normals[k] * side;
                let v = (eye - vertices[k]).try_normalize().unwrap_or(nv);
                let mut terms = vec![DVec3::ZERO; n];
                let base = ctx.split_illuminate(coeffs, vertices[k], nv, v, &mut terms);
                terms.iter().zip(f).fold(base, |a, (t, m)| a + *t * *m)
            })
        }
    }
}

/// One light's terms at point `p` with unit normal `n`, toward-eye `v`.
#[expect(
    clippy::too_many_arguments,
    reason = "the scene, the sample and the shading point, each plain inputs of one evaluation"
)]
fn light_term(
    scene: &Scene,
    sf: &Frame,
    si: usize,
    k: usize,
    light: &ShadingLight,
    c: &Coefficients,
    p: DVec3,
    n: DVec3,
    v: DVec3,
) -> LightTerm {
    let src = &scene.lights[k];
    let kind = match &src.kind {
        LightKind::Point { .. } => "point",
        LightKind::Directional { .. } => "directional",
        LightKind::Spot { .. } => "spot",
        LightKind::Area { .. } => "area",
    };
    let emitters = match &light.emitter {
        Emitter::Area { emitters, .. } => emitters.len(),
        _ => 0,
    };
    let position = match &src.kind {
        LightKind::Point { position } | LightKind::Spot { position, .. } => Some(*position),
        _ => None,
    };
    let inc = light.incidence(p);
    let l = inc.map(|(l, _)| l);
    let d = position.map(|q| (q - p).length());
    let fd = d.map_or(1.0, |d| attenuate(src.attenuation, d));
    let spot = match (&src.kind, inc) {
        (LightKind::Spot { .. }, Some((_, il))) => {
            let base = light.intensity * fd;
            Some(if base.x != 0.0 { il.x / base.x } else { 0.0 })
        }
        _ => None,
    };
    let ndotl = l.map_or(0.0, |l| n.dot(l));
    let h = l.and_then(|l| (l + v).try_normalize());
    let ndoth = h.map_or(0.0, |h| n.dot(h).clamp(0.0, 1.0));
    let powed = spec_pow(ndoth, c.shininess);
    let only = |diffuse: bool| Coefficients {
        diffuse: if diffuse { c.diffuse } else { DVec3::ZERO },
        specular: if diffuse { DVec3::ZERO } else { c.specular },
        has_diffuse: diffuse && c.has_diffuse,
        has_specular: !diffuse && c.has_specular,
        ..*c
    };
    let diffuse = contribution(light, &only(true), p, n, v);
    let specular = contribution(light, &only(false), p, n, v);
    let m = sf.masks.iter().find(|m| m.light == k);
    let mask = m.map(|m| m.mask[si]);
    let tint = m.and_then(|m| m.tint.get(si).copied()).unwrap_or([1.0; 3]);
    let factor = DVec3::from(tint.map(f64::from)) * f64::from(mask.unwrap_or(1.0));
    let layer = sf.layers.as_ref().and_then(|ls| {
        ls.lights.iter().find(|x| x.light == k).map(|x| {
            (
                DVec3::from(x.diffuse[si].map(f64::from)),
                DVec3::from(x.specular[si].map(f64::from)),
            )
        })
    });
    LightTerm {
        light: k,
        kind,
        intensity: light.intensity,
        l,
        d,
        a: src.attenuation,
        fd,
        spot,
        ndotl,
        h,
        ndoth,
        powed,
        emitters,
        mask,
        tint,
        diffuse,
        specular,
        term: (diffuse + specular) * factor,
        layer,
    }
}

/// The transparent surfaces the ray through sample `at` meets before
/// depth `far`, nearest first.
fn glass_in_front(
    scene: &Scene,
    meshes: &[WorldMesh],
    rays: &Rays,
    at: (u32, u32),
    far: f64,
) -> Vec<Glass> {
    let eye = scene.camera.eye;
    // The ray at w = 1: eye + dir·w reaches view depth w.
    let dir = rays.point(at.0 as usize, at.1 as usize, 1.0) - eye;
    let lights: Vec<ShadingLight> = scene
        .lights
        .iter()
        .filter_map(ShadingLight::resolve)
        .collect();
    let mut out: Vec<(f64, Glass)> = Vec::new();
    for (oi, obj) in scene.objects.iter().enumerate() {
        let mat = &scene.materials[obj.material];
        if mat.kt <= 0.0 {
            continue;
        }
        let m = &meshes[oi];
        for tri in &m.triangles {
            let idx = tri.map(|i| i as usize);
            let t = idx.map(|i| m.positions[i]);
            let Some(wd) = ray_triangle(eye, dir, t) else {
                continue;
            };
            if wd >= far || wd <= scene.camera.near {
                continue;
            }
            let p = eye + dir * wd;
            let Some((b, _)) = barycentric(t, p) else {
                continue;
            };
            let raw = (0..3).fold(DVec3::ZERO, |a, k| a + m.normals[idx[k]] * b[k]);
            let v = (eye - p).try_normalize().unwrap_or(DVec3::Z);
            let mut n = raw.try_normalize().unwrap_or(face_normal(t));
            let entering = n.dot(v) >= 0.0;
            if !entering {
                n = -n;
            }
            let eta = if entering {
                scene.render.medium_ior / mat.ior
            } else {
                mat.ior / scene.render.medium_ior
            };
            let refracted = match refract(n, v, eta) {
                Refraction::Transmitted { dir, .. } => Some(dir),
                Refraction::Total => None,
            };
            let c = Coefficients::new(mat, scene.ambient);
            out.push((
                wd,
                Glass {
                    object: oi,
                    kt: mat.kt,
                    ior: mat.ior,
                    point: p,
                    normal: n,
                    refracted,
                    reflect: clamp_rgb(illuminate(&lights, &c, p, n, v)),
                },
            ));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.into_iter().map(|(_, g)| g).collect()
}

/// Möller–Trumbore: the ray parameter of `o + t·d` on triangle `t`.
fn ray_triangle(o: DVec3, d: DVec3, t: [DVec3; 3]) -> Option<f64> {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-300 {
        return None;
    }
    let s = o - t[0];
    let u = s.dot(pv) / det;
    let qv = s.cross(e1);
    let v = d.dot(qv) / det;
    if !(0.0..=1.0).contains(&u) || v < 0.0 || u + v > 1.0 {
        return None;
    }
    let r = e2.dot(qv) / det;
    (r > 0.0).then_some(r)
}

/// Explains pixel `pixel` of the scene's image. `name` labels the scene.
pub fn explain_shade(scene: &Scene, pixel: (u32, u32), name: &str) -> Result<Explanation> {
    let t = shade_trace(scene, pixel)?;
    let frame = Renderer::new(scene)?.render();
    let image = frame.to_rgb8();
    let x = steps::Shown {
        t: &t,
        scene,
        name,
        image: &image,
    };
    let mut out = Frames::new();
    x.pixel_frame(&mut out)?;
    if let Some(s) = &t.surface {
        x.vectors_frame(&mut out, s)?;
        for k in 0..s.lights.len() {
            x.light_frame(&mut out, s, k)?;
        }
        x.sum_frame(&mut out, Some(s))?;
    } else if !t.glass.is_empty() {
        x.sum_frame(&mut out, None)?;
    }
    if t.supersample > 1 {
        x.samples_frame(&mut out)?;
    }
    x.display_frame(&mut out)?;
    Ok(out.finish())
}
