//! What happens to one triangle: the renderer's steps for it, computed
//! with the renderer's own pieces.
//!
//! Projection and snapping ([`Projector`], the vertex stage's arithmetic),
//! outcodes and homogeneous clipping (module `clip`), back-face culling on
//! the snapped area (`raster::signed_area2`), the scanline fill itself
//! (`raster::trace_polygon`: the fill with an observer), plane setup
//! (`raster::interp`), the 1/w depth test against the depth buffer as it
//! stood when the triangle was drawn, and the colour of each fragment
//! (module `shade`). The depth buffer "before" is a render of the scene
//! cut off just before this triangle: triangles are filled in scene order,
//! so that is exactly what the depth test saw.
//!
//! Shadows are left out of the fragment colours: the renderer applies the
//! masks after the fill, per pixel (see `explain --stage shadows`).

use std::sync::Arc;

use glam::{DMat3, DVec3};

use crate::clip::{in_range, outcode, ClipVertex, MAX_ATTRS, MAX_POLY};
use crate::error::{Error, Location, Result};
use crate::light::{Coefficients, ShadingLight};
use crate::overlay::Projector;
use crate::raster::interp::{Basis, Plane};
use crate::raster::{is_front, signed_area2, trace_polygon, Point, Trace};
use crate::render::{Frame, Renderer};
use crate::scene::{Interpolation, Mesh, Object, Scene, Shading, Shape};
use crate::shade::{clamp_rgb, face_normal, ShadeContext};

/// What the clipping stage did with the triangle.
#[derive(Debug, Clone, PartialEq)]
pub enum ClipOutcome {
    /// All three vertices inside every plane: no clipping.
    Inside,
    /// All three outside one plane (the outcodes' AND is not 0): rejected
    /// without clipping.
    Rejected {
        /// The planes every vertex is outside of (outcode bits).
        planes: u8,
    },
    /// Clipped against the planes in `planes` into a polygon of `n`
    /// vertices (0: nothing left).
    Clipped {
        /// The planes some vertex is outside of (the outcodes' OR).
        planes: u8,
        /// Vertices after clipping.
        n: usize,
    },
}

/// One pixel the fill produced for the triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fragment {
    /// Scan line.
    pub row: i32,
    /// Column.
    pub x: i32,
    /// 1/w at the centre, stepped along the span as the renderer steps it.
    pub q: f64,
    /// The depth already stored there when the triangle was drawn.
    pub stored: f32,
    /// Whether it passed the depth test (q as f32 > stored).
    pub pass: bool,
    /// Its colour (linear, clamped), as the renderer shades it without
    /// shadows.
    pub color: [f32; 3],
    /// The interpolated value the colour comes from: the Gouraud colour
    /// before clamping, or the Phong normal (not renormalised); zero for
    /// flat shading.
    pub value: DVec3,
}

/// The story of one triangle.
pub struct Story {
    /// Object index.
    pub object: usize,
    /// Triangle index within the object.
    pub triangle: usize,
    /// The triangle's vertex indices.
    pub tri: [u32; 3],
    /// World positions of its vertices.
    pub world: [DVec3; 3],
    /// Clip-space (x, y, w).
    pub clip: [DVec3; 3],
    /// Outcodes.
    pub codes: [u8; 3],
    /// What clipping did.
    pub clipping: ClipOutcome,
    /// The polygon that is filled: snapped vertices, 1/w, and names
    /// (`v0`…, or `c3`… for vertices made by clipping).
    pub poly: Vec<(Point, f64, String)>,
    /// Twice the snapped signed area.
    pub area2: i128,
    /// Drawn as a back face (of a two-sided object).
    pub back: bool,
    /// Culled (a back face of a one-sided object) or degenerate.
    pub culled: Option<&'static str>,
    /// What the fill did, for every polygon that reached it; for a culled
    /// one, what it would have done.
    pub trace: Option<Trace>,
    /// The fragments in fill order (empty unless drawn).
    pub fragments: Vec<Fragment>,
    /// The image as it was before the triangle, and its depth.
    pub before: Frame,
    /// The finished image.
    pub after: Frame,
    /// The shading method.
    pub shading: Shading,
    /// Perspective-correct interpolation.
    pub perspective: bool,
    /// Whether the model matrix mirrors.
    pub mirrored: bool,
    /// Whether the object is two-sided.
    pub two_sided: bool,
}

/// The renderer's normal repair, mirrored: missing or zero normals are
/// replaced by angle-weighted ones.
pub(super) fn prepared_mesh(mesh: Arc<Mesh>) -> Arc<Mesh> {
    if mesh.normals.len() == mesh.positions.len() && !mesh.normals.contains(&DVec3::ZERO) {
        return mesh;
    }
    let mut computed = Mesh {
        positions: mesh.positions.clone(),
        normals: Vec::new(),
        triangles: mesh.triangles.clone(),
    };
    computed.compute_normals();
    for (i, n) in computed.normals.iter_mut().enumerate() {
        if let Some(given) = mesh.normals.get(i) {
            if *given != DVec3::ZERO {
                *n = *given;
            }
        }
    }
    Arc::new(computed)
}

/// The scene at one sample a pixel (the fill and the shadow look-up are
/// explained at pixel centres, whatever `[render] supersample` says).
pub(super) fn one_sample(scene: &Scene) -> std::borrow::Cow<'_, Scene> {
    if scene.render.supersample == 1 {
        return std::borrow::Cow::Borrowed(scene);
    }
    let mut s = scene.clone();
    s.render.supersample = 1;
    std::borrow::Cow::Owned(s)
}

/// Runs the triangle's story. `object` and `triangle` are 0-based, the
/// triangle in the documented order of the object's triangles after
/// tessellation.
pub fn story(scene: &Scene, object: usize, triangle: usize) -> Result<Story> {
    scene.validate()?;
    // The fill is told at one sample a pixel, the pixel centre.
    let one = one_sample(scene);
    let scene: &Scene = &one;
    let (obj, mesh, tri) = find(scene, object, triangle)?;
    // The depth test sees what was drawn before: the scene cut off here.
    let mut cut = scene.clone();
    cut.objects.truncate(object + 1);
    let mut head = (*mesh).clone();
    head.triangles.truncate(triangle);
    cut.objects[object].shape = Shape::Mesh(Arc::new(head));
    let before = Renderer::new(&cut)?.render();
    let after = Renderer::new(scene)?.render();

    let v = Vertices::new(scene, obj, &mesh, tri);
    let mut s = Story {
        object,
        triangle,
        tri,
        world: v.world,
        clip: v.clip,
        codes: v.codes,
        clipping: ClipOutcome::Inside,
        poly: Vec::new(),
        area2: 0,
        back: false,
        culled: None,
        trace: None,
        fragments: Vec::new(),
        before,
        after,
        shading: scene.render.shading,
        perspective: scene.render.interpolation == Interpolation::Perspective,
        mirrored: v.mirrored,
        two_sided: obj.two_sided,
    };
    // The polygon: the triangle, or what clipping leaves of it.
    let Some(poly_attrs) = v.polygon(&mut s) else {
        return Ok(s);
    };
    let pts: Vec<Point> = s.poly.iter().map(|p| p.0).collect();
    s.area2 = signed_area2(&pts);
    let (w, h) = (scene.image.width as i32, scene.image.height as i32);
    let trace = trace_polygon(&pts, (0, h), w);
    if s.area2 == 0 {
        s.culled = Some("its snapped area is zero: a degenerate polygon is dropped");
        s.trace = Some(trace);
        return Ok(s);
    }
    s.back = is_front(s.area2) == v.mirrored;
    if s.back && !obj.two_sided {
        s.culled = Some("a back face of a one-sided object: culled before scan conversion");
        s.trace = Some(trace);
        return Ok(s);
    }
    if let Some(basis) = Basis::new(&pts) {
        v.fill(&mut s, &basis, &poly_attrs, &trace);
    }
    s.trace = Some(trace);
    Ok(s)
}

/// The object, its mesh (normals repaired) and the triangle's vertex
/// indices; located input errors when either index is out of range.
pub(super) fn find(
    scene: &Scene,
    object: usize,
    triangle: usize,
) -> Result<(&Object, Arc<Mesh>, [u32; 3])> {
    let Some(obj) = scene.objects.get(object) else {
        return Err(Error::input(
            Location::default().field("--object"),
            format!(
                "no object {object}: the scene has {} (0..={})",
                scene.objects.len(),
                scene.objects.len().saturating_sub(1)
            ),
        ));
    };
    let mesh = prepared_mesh(crate::tessellate::object_mesh(scene, object));
    let Some(&tri) = mesh.triangles.get(triangle) else {
        return Err(Error::input(
            Location::default().field("--triangle"),
            format!(
                "no triangle {triangle}: object {object} has {} after tessellation (0..={})",
                mesh.triangles.len(),
                mesh.triangles.len().saturating_sub(1)
            ),
        ));
    };
    Ok((obj, mesh, tri))
}

/// The vertex stage for the triangle: its vertices in world and clip
/// space with their outcodes and shading attributes, and what shading
/// its fragments needs.
struct Vertices {
    proj: Projector,
    world: [DVec3; 3],
    clip: [DVec3; 3],
    codes: [u8; 3],
    attrs: [[f64; MAX_ATTRS]; 3],
    /// How many of `attrs` are used.
    na: usize,
    mirrored: bool,
    two_sided: bool,
    /// The image's width in pixels.
    width: usize,
    ctx: ShadeContext,
    coeffs: Coefficients,
}

impl Vertices {
    fn new(scene: &Scene, obj: &Object, mesh: &Mesh, tri: [u32; 3]) -> Vertices {
        let exposed = crate::display::expose(scene);
        let scene_x = &*exposed;
        let proj = Projector::new(scene);
        let model = obj.model_matrix();
        let m3 = DMat3::from_mat4(model);
        let normal_matrix = m3.inverse().transpose();
        let mirrored = m3.determinant() < 0.0;
        let mvp = proj.mvp(obj);
        let idx = tri.map(|i| i as usize);
        let world = idx.map(|i| model.transform_point3(mesh.positions[i]));
        let clip = idx.map(|i| Projector::clip_of(&mvp, mesh.positions[i]));
        let codes = clip.map(|c| proj.vol.outcode(c));

        let shading = scene.render.shading;
        let ctx = ShadeContext::new(
            scene_x
                .lights
                .iter()
                .filter_map(ShadingLight::resolve)
                .collect(),
            scene.camera.eye,
            shading,
            vec![None; scene_x.lights.len()],
            0,
        );
        let coeffs = Coefficients::new(&scene_x.materials[obj.material], scene_x.ambient);
        let na = ctx.vertex_attr_count(obj.two_sided);
        let attrs = idx.map(|i| {
            let mut a = [0.0; MAX_ATTRS];
            let n = (normal_matrix * mesh.normals[i]).normalize_or_zero();
            ctx.vertex_attrs(
                &coeffs,
                model.transform_point3(mesh.positions[i]),
                n,
                obj.two_sided,
                &mut a[..na],
            );
            a
        });
        Vertices {
            proj,
            world,
            clip,
            codes,
            attrs,
            na,
            mirrored,
            two_sided: obj.two_sided,
            width: scene.image.width as usize,
            ctx,
            coeffs,
        }
    }

    /// The polygon that reaches the fill, into `s.poly` (what clipping did
    /// into `s.clipping`), and its vertices' attributes; `None` when
    /// clipping rejects the triangle or leaves less than a triangle.
    fn polygon(&self, s: &mut Story) -> Option<Vec<[f64; MAX_ATTRS]>> {
        let (proj, clip, codes, attrs) = (&self.proj, self.clip, self.codes, self.attrs);
        let mut poly_attrs: Vec<[f64; MAX_ATTRS]> = Vec::new();
        let (and, or) = (
            codes[0] & codes[1] & codes[2],
            codes[0] | codes[1] | codes[2],
        );
        if and != 0 {
            s.clipping = ClipOutcome::Rejected { planes: and };
            return None;
        }
        if or == 0 {
            for k in 0..3 {
                let p = proj.to_screen(clip[k]);
                s.poly.push((proj.snapped(clip[k]), p.q, format!("v{k}")));
                poly_attrs.push(attrs[k]);
            }
        } else {
            let input: [ClipVertex; 3] = std::array::from_fn(|k| ClipVertex {
                pos: clip[k],
                attrs: attrs[k],
            });
            let mut out = [input[0]; MAX_POLY];
            let n = if !input.iter().all(|c| in_range(c, self.na)) {
                0
            } else {
                proj.vol.clip(&input, or, self.na, &mut out)
            };
            s.clipping = ClipOutcome::Clipped { planes: or, n };
            if n < 3 {
                return None;
            }
            let mut made = 3;
            for v in &out[..n] {
                let name = match (0..3).find(|&k| clip[k] == v.pos) {
                    Some(k) => format!("v{k}"),
                    None => {
                        made += 1;
                        format!("c{}", made - 1)
                    }
                };
                let p = proj.to_screen(v.pos);
                s.poly.push((proj.snapped(v.pos), p.q, name));
                poly_attrs.push(v.attrs);
            }
        }
        Some(poly_attrs)
    }

    /// The fragments of the drawn polygon, into `s.fragments`: plane setup
    /// as the renderer's (module `render`, make_setup), then along every
    /// span of `trace` 1/w stepped, the depth test against the buffer
    /// before, and the colour.
    fn fill(&self, s: &mut Story, basis: &Basis, poly_attrs: &[[f64; MAX_ATTRS]], trace: &Trace) {
        let (ctx, coeffs, world) = (&self.ctx, &self.coeffs, self.world);
        let shading = s.shading;
        let q3 = basis.idx.map(|i| s.poly[i].1);
        let qplane = basis.plane(q3[0], q3[1], q3[2]);
        let flip = s.back && self.two_sided;
        let (first, count) = match shading {
            Shading::Flat => (0, 0),
            Shading::Gouraud => (if flip { 3 } else { 0 }, 3),
            Shading::Phong => (0, 6),
        };
        let wq = if s.perspective { q3 } else { [1.0; 3] };
        let planes: Vec<Plane> = (0..count)
            .map(|k| {
                let a = basis.idx.map(|i| poly_attrs[i][first + k]);
                basis.plane(a[0] * wq[0], a[1] * wq[1], a[2] * wq[2])
            })
            .collect();
        let mut fnrm = face_normal(world);
        if self.mirrored != s.back {
            fnrm = -fnrm;
        }
        let flat = ctx.flat_color(coeffs, fnrm, world);
        let width = self.width;
        for line in &trace.lines {
            for &(x0, x1) in &line.spans {
                let row = line.row as i32;
                let mut q = basis.at(&qplane, x0, row);
                let start: Vec<f64> = planes.iter().map(|p| basis.at(p, x0, row)).collect();
                for (i, x) in (x0..x1).enumerate() {
                    let stored = s.before.depth[row as usize * width + x as usize];
                    let pass = (q as f32) > stored;
                    let inv = if s.perspective { 1.0 / q } else { 1.0 };
                    let at = |k: usize| (start[k] + planes[k].gx * i as f64) * inv;
                    let (color, value) = match shading {
                        Shading::Flat => (flat, DVec3::ZERO),
                        Shading::Gouraud => {
                            let c = DVec3::new(at(0), at(1), at(2));
                            (clamp_rgb(c), c)
                        }
                        Shading::Phong => {
                            let p = DVec3::new(at(0), at(1), at(2));
                            let mut n = DVec3::new(at(3), at(4), at(5));
                            if s.back {
                                n = -n;
                            }
                            (ctx.phong_color(coeffs, p, n, fnrm), n)
                        }
                    };
                    s.fragments.push(Fragment {
                        row,
                        x,
                        q,
                        stored,
                        pass,
                        color,
                        value,
                    });
                    q += qplane.gx;
                }
            }
        }
    }
}

/// The names of the planes in an outcode, in bit order.
#[must_use]
pub fn plane_names(code: u8) -> Vec<&'static str> {
    [
        (outcode::NEAR, "near"),
        (outcode::FAR, "far"),
        (outcode::LEFT, "left guard band"),
        (outcode::RIGHT, "right guard band"),
        (outcode::BOTTOM, "bottom guard band"),
        (outcode::TOP, "top guard band"),
    ]
    .iter()
    .filter(|(b, _)| code & b != 0)
    .map(|(_, n)| *n)
    .collect()
}
