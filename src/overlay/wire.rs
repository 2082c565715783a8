//! The wireframe: triangle edges, with hidden lines removed by the
//! renderer's z-buffer.
//!
//! Every object is tessellated as the renderer tessellates it; an edge
//! shared by several triangles (or by triangles whose vertices are
//! distinct but coincide, as on a cube's flat-shaded corners) is drawn
//! once. Each edge is clipped at the near plane, projected
//! (module `project`) and clipped to the image, then sampled every half
//! pixel: a sample is visible when its 1/w is not behind the depth stored
//! at its pixel by more than the depth can change between the sample and
//! that pixel's centre, with margin: 1.5 × the buffer's own gradient there
//! in x plus in y (each the smaller one-sided difference to a covered
//! neighbour, so a depth jump beside the pixel does not count), plus a
//! relative 10⁻⁴ for rounding. Runs of visible samples become strokes.
//! An edge that only back faces of a one-sided object share is hidden
//! without sampling: its own object hides it (which also keeps the last
//! pixel of a back edge from showing where it meets a visible corner).
//!
//! What it does not do: anti-aliased depth (a line one pixel from an
//! occluder's silhouette may show for that pixel), or silhouettes of
//! curved surfaces between vertices.

use std::collections::BTreeMap;

use glam::{DVec2, DVec3};

use super::project::{clip_to_rect, Projector};
use crate::scene::Edges;
use crate::scene::Scene;
use crate::tessellate::object_mesh;

/// One drawn piece of an edge, in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// The object's index in the scene.
    pub object: usize,
    /// The edge this piece belongs to (index in the object's unique edges,
    /// in order of first appearance in its triangles).
    pub edge: usize,
    /// The whole edge's ends in world space.
    pub world: (DVec3, DVec3),
    /// Start, in pixels.
    pub a: DVec2,
    /// End, in pixels.
    pub b: DVec2,
    /// Whether the z-buffer shows it.
    pub visible: bool,
}

impl Segment {
    /// Length in pixels.
    #[must_use]
    pub fn length(&self) -> f64 {
        (self.b - self.a).length()
    }
}

/// The renderer's depth buffer, asked whether a point is seen.
#[derive(Debug, Clone, Copy)]
pub struct DepthTest<'a> {
    /// 1/w per pixel, 0 where nothing was drawn.
    pub depth: &'a [f32],
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl DepthTest<'_> {
    /// Whether the surface point at screen position `s` (pixels) with
    /// 1/w = `q` is the visible one, within the buffer's resolution.
    #[must_use]
    pub fn visible(&self, s: DVec2, q: f64) -> bool {
        let (w, h) = (i64::from(self.width), i64::from(self.height));
        let x = (s.x.floor() as i64).clamp(0, w - 1);
        let y = (s.y.floor() as i64).clamp(0, h - 1);
        let at = |x: i64, y: i64| -> Option<f64> {
            if x < 0 || y < 0 || x >= w || y >= h {
                return None;
            }
            let v = self.depth[(y * w + x) as usize];
            (v > 0.0).then_some(f64::from(v))
        };
        let Some(stored) = at(x, y) else {
            return true; // background: nothing hides the point
        };
        // The smaller one-sided difference in each direction: the slope of
        // the surface at this pixel, not of a depth jump beside it.
        let slope = |d: (i64, i64)| -> f64 {
            let s = [at(x + d.0, y + d.1), at(x - d.0, y - d.1)]
                .into_iter()
                .flatten()
                .map(|v| (v - stored).abs())
                .fold(f64::INFINITY, f64::min);
            if s.is_finite() {
                s
            } else {
                0.0
            }
        };
        let tol = 1e-4 * q.abs() + 1.5 * (slope((1, 0)) + slope((0, 1)));
        q >= stored - tol
    }
}

/// A unique edge of an object: its two world-space ends and the face
/// normals of the triangles that share it.
struct Edge {
    a: DVec3,
    b: DVec3,
    normals: Vec<DVec3>,
    /// Whether some triangle sharing it faces the eye.
    front: bool,
}

fn key(p: DVec3) -> [u64; 3] {
    // +0.0 and −0.0 are the same point.
    [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits)
}

/// The unique world-space edges of object `o`, in first-appearance order,
/// each with whether a triangle that faces the eye shares it (always, for
/// a two-sided object).
fn object_edges(scene: &Scene, o: usize, which: Edges) -> Vec<(DVec3, DVec3, bool)> {
    let object = &scene.objects[o];
    let mesh = object_mesh(scene, o);
    let model = object.model_matrix();
    let mirrored = glam::DMat3::from_mat4(model).determinant() < 0.0;
    let eye = scene.camera.eye;
    let world: Vec<DVec3> = mesh
        .positions
        .iter()
        .map(|p| model.transform_point3(*p))
        .collect();
    let mut index: BTreeMap<([u64; 3], [u64; 3]), usize> = BTreeMap::new();
    let mut edges: Vec<Edge> = Vec::new();
    for t in &mesh.triangles {
        let p = t.map(|i| world[i as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        let front = object.two_sided || ((n.dot(eye - p[0]) > 0.0) != mirrored);
        for k in 0..3 {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            let (ka, kb) = (key(a), key(b));
            if ka == kb {
                continue;
            }
            let id = if ka < kb { (ka, kb) } else { (kb, ka) };
            let e = *index.entry(id).or_insert_with(|| {
                edges.push(Edge {
                    a,
                    b,
                    normals: Vec::new(),
                    front: false,
                });
                edges.len() - 1
            });
            edges[e].normals.push(n);
            edges[e].front |= front;
        }
    }
    // cos 0.5°: faces closer to coplanar than this make no crease.
    const CREASE_COS: f64 = 0.999_961_923_064;
    edges
        .into_iter()
        .filter(|e| {
            which == Edges::All
                || e.normals.len() < 2
                || e.normals.iter().any(|n| n.dot(e.normals[0]) < CREASE_COS)
        })
        .map(|e| (e.a, e.b, e.front))
        .collect()
}

/// The wireframe of every object as visible and hidden pieces.
/// `depth_test`: `None` to skip the test (every piece visible).
#[must_use]
pub fn wire_segments(
    scene: &Scene,
    proj: &Projector,
    depth_test: Option<&DepthTest<'_>>,
    which: Edges,
) -> Vec<Segment> {
    let mut out = Vec::new();
    for o in 0..scene.objects.len() {
        for (edge, (a, b, front)) in object_edges(scene, o, which).into_iter().enumerate() {
            let Some((pa, pb)) = proj.segment(a, b) else {
                continue;
            };
            // An edge between back faces only is hidden by its own object
            // (which is one-sided, so closed or never seen from behind).
            let back_only = !front && depth_test.is_some();
            let test = if back_only { None } else { depth_test };
            split_by_depth(
                proj,
                test,
                (pa.screen, pa.q),
                (pb.screen, pb.q),
                &mut |s0, s1, visible| {
                    out.push(Segment {
                        object: o,
                        edge,
                        world: (a, b),
                        a: s0,
                        b: s1,
                        visible: visible && !back_only,
                    });
                },
            );
        }
    }
    out
}

/// Splits the screen segment (s0, q0)–(s1, q1) (1/w linear along it)
/// into visible and hidden runs within the image, calling `f` for each.
pub(crate) fn split_by_depth(
    proj: &Projector,
    test: Option<&DepthTest<'_>>,
    (s0, q0): (DVec2, f64),
    (s1, q1): (DVec2, f64),
    f: &mut impl FnMut(DVec2, DVec2, bool),
) {
    let hi = DVec2::new(f64::from(proj.width), f64::from(proj.height));
    let Some((t0, t1)) = clip_to_rect(s0, s1, DVec2::ZERO, hi) else {
        return;
    };
    let at = |t: f64| s0 + (s1 - s0) * t;
    let Some(test) = test else {
        f(at(t0), at(t1), true);
        return;
    };
    let len = (s1 - s0).length() * (t1 - t0);
    let n = ((len / 0.5).ceil() as usize).clamp(1, 1 << 16);
    let step = (t1 - t0) / n as f64;
    let mut run_start = t0;
    let mut run_vis = None;
    for i in 0..n {
        let t = t0 + (i as f64 + 0.5) * step;
        let vis = test.visible(at(t), q0 + (q1 - q0) * t);
        match run_vis {
            None => run_vis = Some(vis),
            Some(v) if v != vis => {
                let cut = t0 + i as f64 * step;
                f(at(run_start), at(cut), v);
                run_start = cut;
                run_vis = Some(vis);
            }
            _ => {}
        }
    }
    if let Some(v) = run_vis {
        f(at(run_start), at(t1), v);
    }
}
