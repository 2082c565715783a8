//! Adaptive tessellation of a sphere, cylinder or torus for the scene's
//! camera: spade's constrained Delaunay triangulation of the parameter
//! domain (module `surface`), refined where the error (module `view`) is
//! above `max_error`.
//!
//! It starts from the `segments` × `rings` grid of the domain, the
//! domain's boundary made of constraint edges. Each round measures every
//! triangle; for each one whose error is above `max_error` it inserts the
//! point where the error is largest (an edge midpoint or the centroid;
//! never a point of a pole row, which is one point of the surface), then
//! lets spade's refinement restore a 25° angle limit without splitting the
//! boundary. A point on a seam (the column `x = 0`, for the torus also
//! the row `y = 0`) is inserted on both sides of the domain, so both
//! sides always hold the same points and become one row of shared
//! vertices: the mesh is watertight. Rounds end when no triangle is above
//! `max_error`, or after [`MAX_ROUNDS`] rounds, or once the mesh has more
//! than [`MAX_TRIANGLES`] triangles.
//!
//! The points inserted in a round are sorted (by their coordinates' bits)
//! and the mesh is read back sorted, never in spade's face order: the
//! result depends only on the shape, the object and the view.
//!
//! # Vertex and triangle order
//!
//! Vertices in increasing domain `y`, then `x` (module `surface`: a pole
//! and a seam are one vertex): for the sphere, the north pole, then rows of
//! increasing θ, then the south pole; for the torus, rows of increasing
//! tube angle ψ from the outer equator; for the cylinder, its side from
//! the bottom rim up, then the top cap (its centre, then its rim in
//! increasing φ) and the bottom cap likewise. Each triangle starts at its
//! smallest vertex index, keeping its counter-clockwise winding seen from
//! outside, and the triangles are sorted by their three indices (the
//! cylinder's side, then top cap, then bottom cap; each cap is the fan
//! `[centre, rim[j], rim[j+1]]`, `[centre, rim[j+1], rim[j]]` below).
//! Normals are the surface's exact unit normals.
//!
//! What it does not do: tessellate any other shape, or refine where the
//! camera and the shadow-casting lights see nothing (module `view`).

use std::collections::BTreeMap;

use glam::DVec3;
use spade::handles::FixedVertexHandle;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

use super::surface::{Key, Surface};
use super::view::{Measure, View, SAMPLES};
use crate::scene::{Adaptive, Mesh, Object, Scene};

/// At most this many rounds of insertion.
pub const MAX_ROUNDS: usize = 40;
/// Refinement stops once the mesh has more triangles than this.
pub const MAX_TRIANGLES: usize = 4_000_000;
/// The smallest angle spade's refinement keeps, degrees.
const ANGLE_LIMIT: f64 = 25.0;

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// The adaptive tessellation of object `o` (whose shape is `a`) for the
/// scene's camera, in the order documented above. `None` if the shape is
/// not a sphere, cylinder or torus.
pub(super) fn tessellate(scene: &Scene, o: &Object, a: &Adaptive) -> Option<Mesh> {
    let (surface, segments, rings) = Surface::of(&a.surface)?;
    let bounds = match surface {
        Surface::Sphere { r } => (DVec3::ZERO, r),
        Surface::Cylinder { r, h } => (DVec3::ZERO, (r * r + h * h / 4.0).sqrt()),
        Surface::Torus { big, small } => (DVec3::ZERO, big + small),
    };
    let view = View::new(scene, o, a.max_error, a.max_normal_error, bounds);
    let mut cdt = start_grid(&surface, segments, rings);
    let mut cache: Vec<(DVec3, DVec3)> = Vec::new();
    // A triangle's measure depends only on its three corners: each one is
    // measured once, however many rounds it survives.
    let mut measured: BTreeMap<[usize; 3], Measure> = BTreeMap::new();
    for _ in 0..MAX_ROUNDS {
        for v in cdt.vertices().skip(cache.len()) {
            let p = v.position();
            cache.push(surface.eval(p.x, p.y));
        }
        if cdt.num_inner_faces() > MAX_TRIANGLES {
            break;
        }
        let points = bad_points(&cdt, &surface, &view, &cache, &mut measured, a.max_error);
        if points.is_empty() {
            break;
        }
        for p in points {
            // A point spade cannot hold (it never is one: the domain is
            // small and finite) is left out.
            let _ = cdt.insert(Point2::new(p.0, p.1));
        }
        let ratio = 0.5 / libm::sin(ANGLE_LIMIT.to_radians());
        let params = RefinementParameters::<f64>::new()
            .with_angle_limit(AngleLimit::from_radius_to_shortest_edge_ratio(ratio))
            .keep_constraint_edges();
        cdt.refine(params);
    }
    Some(assemble(&cdt, &surface))
}

/// The domain's grid of `s` × `r` cells, its boundary constraint edges.
fn start_grid(surface: &Surface, s: u32, r: u32) -> Cdt {
    let (w, h) = surface.domain();
    let at = |i: u32, n: u32, full: f64| {
        if i == n {
            full
        } else {
            full * f64::from(i) / f64::from(n)
        }
    };
    let mut cdt = Cdt::new();
    let mut handles: Vec<Vec<FixedVertexHandle>> = Vec::new();
    for j in 0..=r {
        let mut row = Vec::new();
        for i in 0..=s {
            if let Ok(v) = cdt.insert(Point2::new(at(i, s, w), at(j, r, h))) {
                row.push(v);
            }
        }
        handles.push(row);
    }
    let mut boundary: Vec<FixedVertexHandle> = Vec::new();
    let (first, last) = (&handles[0], &handles[handles.len() - 1]);
    boundary.extend(first.iter());
    boundary.extend(
        handles[1..handles.len() - 1]
            .iter()
            .filter_map(|row| row.last()),
    );
    boundary.extend(last.iter().rev());
    boundary.extend(
        handles[1..handles.len() - 1]
            .iter()
            .rev()
            .filter_map(|row| row.first()),
    );
    for k in 0..boundary.len() {
        let (a, b) = (boundary[k], boundary[(k + 1) % boundary.len()]);
        if a != b && cdt.can_add_constraint(a, b) {
            cdt.add_constraint(a, b);
        }
    }
    cdt
}

/// The points to insert this round: for each triangle above `max_error`,
/// where its error is largest (mirrored across a seam), sorted and
/// without repeats.
fn bad_points(
    cdt: &Cdt,
    surface: &Surface,
    view: &View,
    cache: &[(DVec3, DVec3)],
    measured: &mut BTreeMap<[usize; 3], Measure>,
    max_error: f64,
) -> Vec<(f64, f64)> {
    let (w, h) = surface.domain();
    let mut out: Vec<(f64, f64)> = Vec::new();
    for face in cdt.inner_faces() {
        let vs = face.vertices();
        let uv = vs.map(|v| v.position());
        let ids = vs.map(|v| v.fix().index());
        let m = *measured.entry(ids).or_insert_with(|| {
            let at = ids.map(|i| cache[i]);
            view.measure(surface, at.map(|x| x.0), at.map(|x| x.1))
        });
        if m.error <= max_error {
            continue;
        }
        let mut point = if m.worst < 3 {
            let (a, b) = (uv[m.worst], uv[(m.worst + 1) % 3]);
            ((a.x + b.x) * 0.5, (a.y + b.y) * 0.5)
        } else {
            let b = SAMPLES[3];
            (
                uv[0].x * b[0] + uv[1].x * b[1] + uv[2].x * b[2],
                uv[0].y * b[0] + uv[1].y * b[1] + uv[2].y * b[2],
            )
        };
        let on_pole_row = surface.has_poles() && (point.1 <= 0.0 || point.1 >= h);
        if on_pole_row {
            let b = SAMPLES[3];
            point = (
                uv[0].x * b[0] + uv[1].x * b[1] + uv[2].x * b[2],
                uv[0].y * b[0] + uv[1].y * b[1] + uv[2].y * b[2],
            );
        }
        out.push(point);
        if point.0 <= 0.0 || point.0 >= w {
            out.push((if point.0 <= 0.0 { w } else { 0.0 }, point.1));
        }
        if surface.wraps_y() && (point.1 <= 0.0 || point.1 >= h) {
            out.push((point.0, if point.1 <= 0.0 { h } else { 0.0 }));
        }
    }
    out.sort_by_key(|p| (p.0.to_bits(), p.1.to_bits()));
    out.dedup();
    out
}

/// The mesh of the refined domain: vertices merged by their canonical
/// point and sorted, degenerate (pole) triangles dropped, triangles
/// sorted; a cylinder gets its caps.
fn assemble(cdt: &Cdt, surface: &Surface) -> Mesh {
    // Each domain vertex's canonical key; the sorted distinct keys are
    // the mesh's vertices.
    let vertex_keys: Vec<Key> = cdt
        .vertices()
        .map(|v| surface.key(v.position().x, v.position().y))
        .collect();
    let mut keys = vertex_keys.clone();
    keys.sort_unstable();
    keys.dedup();
    let index: Vec<u32> = vertex_keys
        .iter()
        .map(|k| keys.binary_search(k).map_or(0, |i| i as u32))
        .collect();
    let points: Vec<(f64, f64)> = keys
        .iter()
        .map(|&(y, x)| (f64::from_bits(x), f64::from_bits(y)))
        .collect();
    let mut mesh = Mesh::default();
    for &(x, y) in &points {
        let (p, n) = surface.eval(x, y);
        mesh.positions.push(p);
        mesh.normals.push(n);
    }
    for face in cdt.inner_faces() {
        let t = face.vertices().map(|v| index[v.fix().index()]);
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        let t = if surface.flips() {
            [t[0], t[2], t[1]]
        } else {
            t
        };
        mesh.triangles.push(rotate_smallest_first(t));
    }
    mesh.triangles.sort_unstable();
    if let Surface::Cylinder { h, .. } = *surface {
        add_caps(&mut mesh, &points, h);
    }
    mesh
}

/// The triangle rotated (winding kept) so that its smallest index is first.
pub(super) fn rotate_smallest_first(t: [u32; 3]) -> [u32; 3] {
    let k = (0..3).fold(0, |k, i| if t[i] < t[k] { i } else { k });
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

/// A cylinder's flat caps, fans over the side's rim vertices (the same
/// positions, normals ±Y).
fn add_caps(mesh: &mut Mesh, points: &[(f64, f64)], h: f64) {
    for (rim_y, normal) in [(h, DVec3::Y), (0.0, DVec3::NEG_Y)] {
        let rim: Vec<u32> = points
            .iter()
            .zip(0u32..)
            .filter(|((_, y), _)| *y == rim_y)
            .map(|(_, i)| i)
            .collect();
        let centre = mesh.positions.len() as u32;
        let y = if normal.y > 0.0 { h / 2.0 } else { -h / 2.0 };
        mesh.positions.push(DVec3::new(0.0, y, 0.0));
        mesh.normals.push(normal);
        for &i in &rim {
            mesh.positions.push(mesh.positions[i as usize]);
            mesh.normals.push(normal);
        }
        let n = rim.len() as u32;
        for j in 0..n {
            let (a, b) = (centre + 1 + j, centre + 1 + (j + 1) % n);
            mesh.triangles.push(if normal.y > 0.0 {
                [centre, a, b]
            } else {
                [centre, b, a]
            });
        }
    }
}
