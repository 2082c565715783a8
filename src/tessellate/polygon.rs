//! A planar polygon with holes: spade's constrained Delaunay triangulation
//! of its rings in their plane, the faces inside the outer ring and
//! outside every hole kept; optionally extruded into a prism.
//!
//! The plane, its front normal n (the side from which `outer` runs
//! counter-clockwise: Newell's normal of `outer`) and its 2-D basis are
//! the rules' (module `rules`, which has already refused rings that cross,
//! touch, leave the plane or lie outside `outer`). No point is added: the
//! vertices are the rings' points.
//!
//! # Vertex and triangle order
//!
//! Flat (no `extrude`): vertex `k` is the k-th point of `outer`, then of
//! `holes[0]`, `holes[1]`, …, each with normal n; the triangles face n,
//! each starting at its smallest index, sorted by their indices.
//!
//! Extruded by h: the flat polygon's vertices and triangles reversed
//! (the bottom, normal −n); then the same vertices moved by h·n (the top,
//! normal n) with the flat triangles offset by the vertex count; then, for
//! each ring in order (`outer`, then each hole, the holes turned
//! clockwise seen from the front) and each of its edges a→b in ring
//! order, a wall of four vertices `a, b, b + h·n, a + h·n` with the wall's
//! outward unit normal and the triangles `[0, 1, 2]`, `[0, 2, 3]` of it.
//! The solid is closed: every edge of it is shared by exactly two
//! triangles (by position).
//!
//! What it does not do: check the polygon (module `rules`), or curve or
//! bevel anything.

use std::collections::VecDeque;

use glam::DVec3;
use spade::handles::{FixedFaceHandle, FixedVertexHandle, InnerTag};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::adaptive::rotate_smallest_first;
use super::terrain::flush;
use crate::scene::rules::{plane_basis, ring_normal};
use crate::scene::Mesh;

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// The polygon's mesh, in the order documented above.
pub(super) fn tessellate(outer: &[DVec3], holes: &[Vec<DVec3>], extrude: Option<f64>) -> Mesh {
    let n = ring_normal(outer).unwrap_or(DVec3::Y);
    let flat = flat_polygon(outer, holes, n);
    match extrude {
        Some(h) => prism(outer, holes, &flat, n, h),
        None => flat,
    }
}

/// The flat polygon, facing `n`.
fn flat_polygon(outer: &[DVec3], holes: &[Vec<DVec3>], n: DVec3) -> Mesh {
    let (e1, e2) = plane_basis(n);
    let rings: Vec<&[DVec3]> = std::iter::once(outer)
        .chain(holes.iter().map(Vec::as_slice))
        .collect();
    let mut cdt = Cdt::new();
    // Vertex handle → the polygon's vertex index.
    let mut index_of: Vec<u32> = Vec::new();
    let mut next = 0u32;
    for ring in &rings {
        let mut handles: Vec<FixedVertexHandle> = Vec::new();
        for p in *ring {
            let q = Point2::new(flush(p.dot(e1)), flush(p.dot(e2)));
            if let Ok(h) = cdt.insert(q) {
                if h.index() >= index_of.len() {
                    index_of.resize(h.index() + 1, u32::MAX);
                    index_of[h.index()] = next;
                }
                handles.push(h);
            }
            next += 1;
        }
        for k in 0..handles.len() {
            let (a, b) = (handles[k], handles[(k + 1) % handles.len()]);
            // The rules refuse crossing rings; a constraint spade still
            // finds crossing (at the limit of precision) is left out.
            let _ = cdt.try_add_constraint(a, b);
        }
    }
    let mut triangles: Vec<[u32; 3]> = inside_faces(&cdt)
        .into_iter()
        .map(|t| rotate_smallest_first(t.map(|v| index_of[v])))
        .filter(|t| t.iter().all(|&i| i != u32::MAX))
        .collect();
    triangles.sort_unstable();
    let positions: Vec<DVec3> = rings.iter().flat_map(|r| r.iter().copied()).collect();
    Mesh {
        normals: vec![n; positions.len()],
        positions,
        triangles,
    }
}

/// The faces with an odd number of constraint edges between them and the
/// outside (inside `outer`, outside the holes), as vertex handle indices:
/// a flood fill from the convex hull that flips parity across a
/// constraint edge.
fn inside_faces(cdt: &Cdt) -> Vec<[usize; 3]> {
    let mut parity: Vec<Option<bool>> = vec![None; cdt.num_all_faces()];
    let mut queue: VecDeque<(FixedFaceHandle<InnerTag>, bool)> = VecDeque::new();
    for edge in cdt.convex_hull() {
        // The hull's edges run with the outer face on their left; the
        // inner face is on the other side.
        let inner = edge.rev();
        if let Some(face) = inner.face().as_inner() {
            queue.push_back((face.fix(), inner.is_constraint_edge()));
        }
    }
    while let Some((f, inside)) = queue.pop_front() {
        if parity[f.index()].is_some() {
            continue;
        }
        parity[f.index()] = Some(inside);
        for edge in cdt.face(f).adjacent_edges() {
            if let Some(g) = edge.rev().face().as_inner() {
                if parity[g.fix().index()].is_none() {
                    queue.push_back((g.fix(), inside != edge.is_constraint_edge()));
                }
            }
        }
    }
    cdt.inner_faces()
        .filter(|f| parity[f.fix().index()] == Some(true))
        .map(|f| f.vertices().map(|v| v.fix().index()))
        .collect()
}

/// The polygon extruded by `h` along `n`: bottom, top and walls.
fn prism(outer: &[DVec3], holes: &[Vec<DVec3>], flat: &Mesh, n: DVec3, h: f64) -> Mesh {
    let count = flat.positions.len() as u32;
    let lift = n * h;
    let mut mesh = Mesh::default();
    mesh.positions.extend(flat.positions.iter().copied());
    mesh.normals
        .extend(std::iter::repeat_n(-n, flat.positions.len()));
    mesh.triangles.extend(
        flat.triangles
            .iter()
            .map(|t| rotate_smallest_first([t[0], t[2], t[1]])),
    );
    mesh.positions
        .extend(flat.positions.iter().map(|&p| p + lift));
    mesh.normals
        .extend(std::iter::repeat_n(n, flat.positions.len()));
    mesh.triangles
        .extend(flat.triangles.iter().map(|t| t.map(|i| i + count)));
    let (e1, e2) = plane_basis(n);
    let clockwise = |ring: &[DVec3]| {
        let area: f64 = (0..ring.len())
            .map(|k| {
                let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                a.dot(e1) * b.dot(e2) - b.dot(e1) * a.dot(e2)
            })
            .sum();
        area < 0.0
    };
    let mut rings: Vec<Vec<DVec3>> = vec![outer.to_vec()];
    for hole in holes {
        let mut ring = hole.clone();
        if !clockwise(&ring) {
            ring.reverse();
        }
        rings.push(ring);
    }
    for ring in &rings {
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            let normal = (b - a).cross(n).try_normalize().unwrap_or(n);
            let base = mesh.positions.len() as u32;
            mesh.positions.extend([a, b, b + lift, a + lift]);
            mesh.normals.extend([normal; 4]);
            mesh.triangles.push([base, base + 1, base + 2]);
            mesh.triangles.push([base, base + 2, base + 3]);
        }
    }
    mesh
}
