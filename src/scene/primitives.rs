//! Tessellation of the built-in primitives into triangle meshes.
//!
//! [`tessellate`] turns a [`Shape`] into an indexed [`Mesh`] in object
//! space: triangles wind counter-clockwise seen from outside (the front),
//! and every vertex carries its exact analytic unit normal. Sines and
//! cosines go through `libm` (never `f64::sin`/`f64::cos`), so the meshes
//! are bit-identical on every platform. Closed primitives are watertight:
//! a seam reuses the same vertex indices, and edges where differently
//! normalled vertices meet (cube edges, cylinder rims) have bit-identical
//! positions on both sides. Nothing here validates the shape's parameters
//! (the scene parser does): a count below its minimum is raised to the
//! minimum, a count above `MAX_COUNT` (65535) is lowered to it (so every index
//! fits a `u32`; such meshes are far too big to render anyway), and a
//! non-positive size gives a degenerate or inside-out mesh.
//!
//! # Vertex and triangle order
//!
//! Later features index triangles "in the documented order of the object's
//! triangles after tessellation"; that order is the following and is part of
//! the API. Angles: `φ_j = 2π·j/segments` is measured about +Y from +X,
//! counter-clockwise seen from above (a right-handed rotation about +Y, so
//! the point at angle φ on the unit circle is `(cos φ, 0, −sin φ)`).
//!
//! * **Sphere** `{radius: r, segments: S, rings: R}`: latitude
//!   `θ_i = π·i/R` from the +Y pole. Vertex 0 is the north pole `(0, r, 0)`;
//!   then, ring by ring for `i = 1..R−1` (top to bottom), `S` vertices
//!   `j = 0..S−1`, vertex `1 + (i−1)·S + j` at
//!   `r·(sin θ_i cos φ_j, cos θ_i, −sin θ_i sin φ_j)`; the last vertex,
//!   `1 + (R−1)·S`, is the south pole `(0, −r, 0)`. Normal = position / r.
//!   Triangles (`2·S·(R−1)` in all): first the north fan, for each `j`
//!   `[pole, ring1[j], ring1[j+1]]`; then for each band between rings `i`
//!   and `i+1` (top to bottom), for each `j`, the two triangles
//!   `[a_j, b_j, b_{j+1}]` and `[a_j, b_{j+1}, a_{j+1}]` (`a` the upper ring,
//!   `b` the lower; `j+1` wraps to 0); last the south fan, for each `j`
//!   `[last[j], pole, last[j+1]]`.
//! * **Plane** `{size: [sx, sz]}`: 4 vertices, `(−sx/2, 0, −sz/2)`,
//!   `(−sx/2, 0, sz/2)`, `(sx/2, 0, sz/2)`, `(sx/2, 0, −sz/2)`, normal +Y;
//!   triangles `[0, 1, 2]`, `[0, 2, 3]`, front face +Y.
//! * **Cube** `{size}`: 24 vertices, 4 per face, faces in the order +X, −X,
//!   +Y, −Y, +Z, −Z. Face `f` with outward axis `n` and tangents `u`, `v`
//!   (`u × v = n`: +X: Y,Z; −X: Z,Y; +Y: Z,X; −Y: X,Z; +Z: X,Y; −Z: Y,X) has
//!   vertices `4f + k` at `size/2 ⊙ (n + s_k·u + t_k·v)` with
//!   `(s, t) = (−1,−1), (1,−1), (1,1), (−1,1)`, normal `n`; its triangles are
//!   `2f`: `[4f, 4f+1, 4f+2]` and `2f+1`: `[4f, 4f+2, 4f+3]`.
//! * **Cylinder** `{radius: r, height: h, segments: S}`: `4S + 2` vertices:
//!   `[0, S)` the side's top ring at `(r cos φ_j, h/2, −r sin φ_j)` and
//!   `[S, 2S)` its bottom ring at `y = −h/2`, both with radial normals
//!   `(cos φ_j, 0, −sin φ_j)`; `2S` the top cap centre and `[2S+1, 3S+1)` the
//!   top cap ring (same positions as the side's top ring), normal +Y;
//!   `3S+1` the bottom cap centre and `[3S+2, 4S+2)` its ring, normal −Y.
//!   Triangles (`4S`): the side, for each `j`, `[a_j, b_j, b_{j+1}]` and
//!   `[a_j, b_{j+1}, a_{j+1}]` (`a` top ring, `b` bottom ring); then the top
//!   fan `[centre, ring[j], ring[j+1]]`; then the bottom fan
//!   `[centre, ring[j+1], ring[j]]`.
//! * **Torus** `{major_radius: R, minor_radius: r, segments: S, rings: T}`:
//!   `S·T` vertices; segment `i` (angle `φ_i` about +Y) holds the tube's
//!   cross-section ring, tube angle `ψ_k = 2π·k/T` from the outer equator
//!   towards +Y; vertex `i·T + k` has normal
//!   `n = (cos ψ_k cos φ_i, sin ψ_k, −cos ψ_k sin φ_i)` and position
//!   `R·(cos φ_i, 0, −sin φ_i) + r·n`. Triangles (`2·S·T`): for each `i`,
//!   for each `k`, with `a = (i, k)`, `b = (i+1, k)`, `c = (i+1, k+1)`,
//!   `d = (i, k+1)` (indices wrapping), `[a, b, c]` then `[a, c, d]`.
//! * **Mesh**: the mesh itself (the same `Arc`), in its own order.
//!
//! Adaptive primitives, terrains and polygons are triangulated by module
//! `tessellate` (whose documentation gives their order).

use std::f64::consts::{PI, TAU};
use std::sync::Arc;

use glam::DVec3;

use super::{Mesh, Shape};

/// Tessellates a shape into a mesh in object space, in the vertex and
/// triangle order documented in the module documentation.
/// `Shape::Mesh(m)` returns `m` itself (no copy).
///
/// This is the camera-free tessellation: a [`Shape::Adaptive`] gives its
/// uniform starting grid, and a [`Shape::Terrain`] or [`Shape::Polygon`]
/// (triangulated by spade) an empty mesh. What the renderer, the overlays
/// and `explain` draw is `scanline::tessellate::object_mesh`, which
/// calls this for every other shape.
#[must_use]
pub fn tessellate(shape: &Shape) -> Arc<Mesh> {
    match shape {
        Shape::Mesh(m) => m.clone(),
        &Shape::Sphere {
            radius,
            segments,
            rings,
        } => Arc::new(sphere(radius, segments, rings)),
        &Shape::Plane { size } => Arc::new(plane(size)),
        &Shape::Cube { size } => Arc::new(cube(size)),
        &Shape::Cylinder {
            radius,
            height,
            segments,
        } => Arc::new(cylinder(radius, height, segments)),
        &Shape::Torus {
            major_radius,
            minor_radius,
            segments,
            rings,
        } => Arc::new(torus(major_radius, minor_radius, segments, rings)),
        // Without a camera: the starting grid.
        Shape::Adaptive(a) => tessellate(&a.surface),
        // Triangulated by spade in module `tessellate`, not here.
        Shape::Terrain { .. } | Shape::Polygon { .. } => Arc::new(Mesh::default()),
    }
}

/// The keys of a primitive's table that `scanline compare --vary` takes
/// bare (they apply to every sphere, cylinder and torus of the scene), as
/// `(key, the primitives that have it)`.
pub const PRIMITIVE_KEYS: &[(&str, &[&str])] = &[
    ("segments", &["sphere", "cylinder", "torus"]),
    ("rings", &["sphere", "torus"]),
    ("tessellation", &["sphere", "cylinder", "torus"]),
    ("max_error", &["sphere", "cylinder", "torus"]),
    ("max_normal_error", &["sphere", "cylinder", "torus"]),
];

/// The largest `segments` or `rings` count used; larger values are lowered
/// to it. With it every vertex index fits a `u32`. A scene file's larger
/// count is an error (`Scene::validate`), as is a primitive of more than
/// [`crate::input::MAX_PRIMITIVE_TRIANGLES`] triangles.
pub(crate) const MAX_COUNT: u32 = 65535;

/// The number of triangles [`tessellate`] makes of `shape` (the counts
/// raised and lowered as it does), computed without tessellating.
#[must_use]
pub(crate) fn triangle_count(shape: &Shape) -> u64 {
    let c = |n: u32, min: u32| u64::from(clamp_count(n, min));
    match shape {
        Shape::Mesh(m) => m.triangles.len() as u64,
        &Shape::Sphere {
            segments, rings, ..
        } => 2 * c(segments, 3) * (c(rings, 2) - 1),
        Shape::Plane { .. } => 2,
        Shape::Cube { .. } => 12,
        &Shape::Cylinder { segments, .. } => 4 * c(segments, 3),
        &Shape::Torus {
            segments, rings, ..
        } => 2 * c(segments, 3) * c(rings, 3),
        // The starting grid; refinement has its own bound.
        Shape::Adaptive(a) => triangle_count(&a.surface),
        // A Delaunay triangulation of n points has fewer than 2n triangles.
        Shape::Terrain { points } => 2 * points.len() as u64,
        // A constrained triangulation of n corners has fewer than 2n
        // triangles; an extrusion adds a second cap and 2n side triangles.
        Shape::Polygon {
            outer,
            holes,
            extrude,
        } => {
            let n = (outer.len() + holes.iter().map(Vec::len).sum::<usize>()) as u64;
            if extrude.is_some() {
                6 * n
            } else {
                2 * n
            }
        }
    }
}

/// `count` raised to `min` and lowered to [`MAX_COUNT`].
fn clamp_count(count: u32, min: u32) -> u32 {
    count.clamp(min, MAX_COUNT)
}

/// `(sin, cos)` of `k·full/n` for `k = 0..n`, through libm.
fn sin_cos_table(n: u32, full: f64) -> Vec<(f64, f64)> {
    (0..n)
        .map(|k| {
            let a = full * f64::from(k) / f64::from(n);
            (libm::sin(a), libm::cos(a))
        })
        .collect()
}

/// The index of the `j`-th vertex of a ring of `n` starting at `base`,
/// wrapping around.
fn ring(base: u32, j: u32, n: u32) -> u32 {
    base + if j == n { 0 } else { j }
}

/// A UV sphere; see the module documentation for the order.
fn sphere(radius: f64, segments: u32, rings: u32) -> Mesh {
    let s = clamp_count(segments, 3);
    let r = clamp_count(rings, 2);
    let around = sin_cos_table(s, TAU);
    // Latitudes θ_i for i = 1..r−1 (the poles are set exactly).
    let lat: Vec<(f64, f64)> = (1..r)
        .map(|i| {
            let t = PI * f64::from(i) / f64::from(r);
            (libm::sin(t), libm::cos(t))
        })
        .collect();
    let n_vertices = 2 + s as usize * (r as usize - 1);
    let mut normals = Vec::with_capacity(n_vertices);
    normals.push(DVec3::Y);
    for &(sin_t, cos_t) in &lat {
        normals.extend(
            around
                .iter()
                .map(|&(sin_p, cos_p)| DVec3::new(sin_t * cos_p, cos_t, -sin_t * sin_p)),
        );
    }
    normals.push(DVec3::NEG_Y);
    let positions = normals.iter().map(|&n| n * radius).collect();

    let mut triangles = Vec::with_capacity(2 * s as usize * (r as usize - 1));
    let south = 1 + (r - 1) * s;
    for j in 0..s {
        triangles.push([0, ring(1, j, s), ring(1, j + 1, s)]);
    }
    for band in 0..r - 2 {
        let a = 1 + band * s;
        let b = a + s;
        for j in 0..s {
            let (a0, a1, b0, b1) = (
                ring(a, j, s),
                ring(a, j + 1, s),
                ring(b, j, s),
                ring(b, j + 1, s),
            );
            triangles.push([a0, b0, b1]);
            triangles.push([a0, b1, a1]);
        }
    }
    let last = south - s;
    for j in 0..s {
        triangles.push([ring(last, j, s), south, ring(last, j + 1, s)]);
    }
    Mesh {
        positions,
        normals,
        triangles,
    }
}

/// A square in the XZ plane, front +Y.
fn plane([sx, sz]: [f64; 2]) -> Mesh {
    let (hx, hz) = (sx / 2.0, sz / 2.0);
    Mesh {
        positions: vec![
            DVec3::new(-hx, 0.0, -hz),
            DVec3::new(-hx, 0.0, hz),
            DVec3::new(hx, 0.0, hz),
            DVec3::new(hx, 0.0, -hz),
        ],
        normals: vec![DVec3::Y; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// An axis-aligned box with flat faces.
fn cube(size: DVec3) -> Mesh {
    let h = size / 2.0;
    // (outward normal n, tangent u, tangent v) with u × v = n.
    let faces = [
        (DVec3::X, DVec3::Y, DVec3::Z),
        (DVec3::NEG_X, DVec3::Z, DVec3::Y),
        (DVec3::Y, DVec3::Z, DVec3::X),
        (DVec3::NEG_Y, DVec3::X, DVec3::Z),
        (DVec3::Z, DVec3::X, DVec3::Y),
        (DVec3::NEG_Z, DVec3::Y, DVec3::X),
    ];
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let mut mesh = Mesh::default();
    for (f, (n, u, v)) in (0u32..).zip(faces) {
        for (s, t) in corners {
            // Every component is exactly ±h, so shared corners are bit-identical.
            mesh.positions.push(h * (n + u * s + v * t));
            mesh.normals.push(n);
        }
        let b = 4 * f;
        mesh.triangles.push([b, b + 1, b + 2]);
        mesh.triangles.push([b, b + 2, b + 3]);
    }
    mesh
}

/// A cylinder along Y with flat caps.
fn cylinder(radius: f64, height: f64, segments: u32) -> Mesh {
    let s = clamp_count(segments, 3);
    let around = sin_cos_table(s, TAU);
    let h = height / 2.0;
    let rim = |y: f64| {
        around
            .iter()
            .map(move |&(sin_p, cos_p)| DVec3::new(radius * cos_p, y, -radius * sin_p))
    };
    let radial = around
        .iter()
        .map(|&(sin_p, cos_p)| DVec3::new(cos_p, 0.0, -sin_p));
    let n_vertices = 4 * s as usize + 2;
    let mut positions = Vec::with_capacity(n_vertices);
    let mut normals = Vec::with_capacity(n_vertices);
    positions.extend(rim(h));
    positions.extend(rim(-h));
    normals.extend(radial.clone());
    normals.extend(radial);
    for (y, n) in [(h, DVec3::Y), (-h, DVec3::NEG_Y)] {
        positions.push(DVec3::new(0.0, y, 0.0));
        positions.extend(rim(y));
        normals.extend(std::iter::repeat_n(n, s as usize + 1));
    }

    let mut triangles = Vec::with_capacity(4 * s as usize);
    for j in 0..s {
        let (a0, a1, b0, b1) = (
            ring(0, j, s),
            ring(0, j + 1, s),
            ring(s, j, s),
            ring(s, j + 1, s),
        );
        triangles.push([a0, b0, b1]);
        triangles.push([a0, b1, a1]);
    }
    let top = 2 * s;
    for j in 0..s {
        triangles.push([top, ring(top + 1, j, s), ring(top + 1, j + 1, s)]);
    }
    let bottom = 3 * s + 1;
    for j in 0..s {
        triangles.push([bottom, ring(bottom + 1, j + 1, s), ring(bottom + 1, j, s)]);
    }
    Mesh {
        positions,
        normals,
        triangles,
    }
}

/// A torus around the Y axis.
fn torus(major: f64, minor: f64, segments: u32, rings: u32) -> Mesh {
    let s = clamp_count(segments, 3);
    let t = clamp_count(rings, 3);
    let around = sin_cos_table(s, TAU);
    let tube = sin_cos_table(t, TAU);
    let n_vertices = s as usize * t as usize;
    let mut positions = Vec::with_capacity(n_vertices);
    let mut normals = Vec::with_capacity(n_vertices);
    for &(sin_p, cos_p) in &around {
        let centre = DVec3::new(major * cos_p, 0.0, -major * sin_p);
        for &(sin_q, cos_q) in &tube {
            let n = DVec3::new(cos_q * cos_p, sin_q, -cos_q * sin_p);
            normals.push(n);
            positions.push(centre + n * minor);
        }
    }
    let mut triangles = Vec::with_capacity(2 * n_vertices);
    for i in 0..s {
        let here = i * t;
        let next = if i + 1 == s { 0 } else { here + t };
        for k in 0..t {
            let (a, b) = (ring(here, k, t), ring(next, k, t));
            let (c, d) = (ring(next, k + 1, t), ring(here, k + 1, t));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Mesh {
        positions,
        normals,
        triangles,
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    fn sphere_shape(segments: u32, rings: u32) -> Shape {
        Shape::Sphere {
            radius: 2.5,
            segments,
            rings,
        }
    }

    fn all_shapes() -> Vec<(&'static str, Shape)> {
        vec![
            ("sphere", sphere_shape(7, 5)),
            ("sphere-2-rings", sphere_shape(3, 2)),
            ("plane", Shape::Plane { size: [3.0, 1.5] }),
            (
                "cube",
                Shape::Cube {
                    size: DVec3::new(1.0, 2.0, 3.0),
                },
            ),
            (
                "cylinder",
                Shape::Cylinder {
                    radius: 0.7,
                    height: 2.0,
                    segments: 9,
                },
            ),
            (
                "torus",
                Shape::Torus {
                    major_radius: 2.0,
                    minor_radius: 0.5,
                    segments: 11,
                    rings: 6,
                },
            ),
        ]
    }

    fn face_normal(m: &Mesh, t: [u32; 3]) -> DVec3 {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        (b - a).cross(c - a)
    }

    #[test]
    fn counts() {
        for (s, r) in [(3, 2), (7, 5), (64, 32)] {
            let m = tessellate(&sphere_shape(s, r));
            assert_eq!(m.triangles.len(), (2 * s * (r - 1)) as usize);
            assert_eq!(m.positions.len(), (2 + s * (r - 1)) as usize);
        }
        let shapes = all_shapes();
        let count = |name: &str| {
            let m = tessellate(&shapes.iter().find(|(n, _)| *n == name).unwrap().1);
            (m.positions.len(), m.triangles.len())
        };
        assert_eq!(count("plane"), (4, 2));
        assert_eq!(count("cube"), (24, 12));
        assert_eq!(count("cylinder"), (4 * 9 + 2, 4 * 9));
        assert_eq!(count("torus"), (11 * 6, 2 * 11 * 6));
    }

    #[test]
    fn meshes_are_valid_with_unit_normals() {
        for (name, shape) in all_shapes() {
            let m = tessellate(&shape);
            assert_eq!(m.validate(), Ok(()), "{name}");
            for n in &m.normals {
                assert!((n.length() - 1.0).abs() < 1e-12, "{name}: {n}");
            }
        }
    }

    #[test]
    fn geometric_normals_agree_with_vertex_normals() {
        for (name, shape) in all_shapes() {
            let m = tessellate(&shape);
            for (i, &t) in m.triangles.iter().enumerate() {
                let g = face_normal(&m, t);
                assert!(g.length() > 1e-9, "{name}: triangle {i} degenerate");
                for v in t {
                    assert!(g.dot(m.normals[v as usize]) > 0.0, "{name}: triangle {i}");
                }
            }
        }
    }

    #[test]
    fn winding_is_ccw_from_outside() {
        // For the convex shapes (centred at the origin) every triangle's
        // geometric normal points away from the centre.
        for (name, shape) in all_shapes() {
            if name == "plane" || name == "torus" {
                continue;
            }
            let m = tessellate(&shape);
            for &t in &m.triangles {
                let centroid = t.iter().map(|&i| m.positions[i as usize]).sum::<DVec3>() / 3.0;
                assert!(face_normal(&m, t).dot(centroid) > 0.0, "{name}: {t:?}");
            }
        }
        // The torus: away from the tube's centre line.
        let m = tessellate(&Shape::Torus {
            major_radius: 2.0,
            minor_radius: 0.5,
            segments: 11,
            rings: 6,
        });
        for &t in &m.triangles {
            let c = t.iter().map(|&i| m.positions[i as usize]).sum::<DVec3>() / 3.0;
            let axis = DVec3::new(c.x, 0.0, c.z).normalize() * 2.0;
            assert!(face_normal(&m, t).dot(c - axis) > 0.0, "{t:?}");
        }
    }

    #[test]
    fn plane_front_is_up() {
        let m = tessellate(&Shape::Plane { size: [3.0, 1.5] });
        for &t in &m.triangles {
            let g = face_normal(&m, t);
            assert!(g.x == 0.0 && g.z == 0.0 && g.y > 0.0, "{g}");
            // Seen from +Y looking down (screen x = world x, screen up = −z),
            // the projected triangle is counter-clockwise.
            let p = t.map(|i| m.positions[i as usize]);
            let q = p.map(|v| (v.x, -v.z));
            let area =
                (q[1].0 - q[0].0) * (q[2].1 - q[0].1) - (q[2].0 - q[0].0) * (q[1].1 - q[0].1);
            assert!(area > 0.0);
        }
        assert_eq!(
            m.bounds(),
            (DVec3::new(-1.5, 0.0, -0.75), DVec3::new(1.5, 0.0, 0.75))
        );
        assert!(m.normals.iter().all(|&n| n == DVec3::Y));
    }

    #[test]
    fn sphere_geometry() {
        let m = tessellate(&sphere_shape(16, 9));
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!((p.length() - 2.5).abs() < 1e-12);
            assert!((*p / 2.5 - *n).length() < 1e-15);
        }
        assert_eq!(m.positions[0], DVec3::new(0.0, 2.5, 0.0));
        assert_eq!(*m.positions.last().unwrap(), DVec3::new(0.0, -2.5, 0.0));
        // Vertex 1 is ring 1, segment 0, in the +X half of the XY plane.
        let v = m.positions[1];
        assert!(v.x > 0.0 && v.y > 0.0 && v.z == 0.0);
        // Vertex 2 is at φ = 2π/16: counter-clockwise from above, towards −Z.
        assert!(m.positions[2].z < 0.0);
    }

    #[test]
    fn cube_and_cylinder_geometry() {
        let m = tessellate(&Shape::Cube {
            size: DVec3::new(1.0, 2.0, 3.0),
        });
        assert_eq!(
            m.bounds(),
            (DVec3::new(-0.5, -1.0, -1.5), DVec3::new(0.5, 1.0, 1.5))
        );
        let axes = [
            DVec3::X,
            DVec3::NEG_X,
            DVec3::Y,
            DVec3::NEG_Y,
            DVec3::Z,
            DVec3::NEG_Z,
        ];
        for (f, axis) in axes.iter().enumerate() {
            assert!(m.normals[4 * f..4 * f + 4].iter().all(|n| n == axis));
        }
        let m = tessellate(&Shape::Cylinder {
            radius: 0.7,
            height: 2.0,
            segments: 9,
        });
        assert_eq!(m.bounds().0.y, -1.0);
        assert_eq!(m.bounds().1.y, 1.0);
        for (p, n) in m.positions[..18].iter().zip(&m.normals) {
            assert!((DVec3::new(p.x, 0.0, p.z).length() - 0.7).abs() < 1e-12);
            assert_eq!(n.y, 0.0);
        }
        assert_eq!(m.positions[18], DVec3::new(0.0, 1.0, 0.0));
        assert_eq!(m.positions[28], DVec3::new(0.0, -1.0, 0.0));
    }

    /// Every directed edge (by index) occurs once, with its reverse.
    fn watertight_by_index(m: &Mesh) -> bool {
        let mut edges = HashMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }

    /// Every directed edge (by exact position bits) occurs once, with its
    /// reverse.
    fn watertight_by_position(m: &Mesh) -> bool {
        let key = |i: u32| m.positions[i as usize].to_array().map(f64::to_bits);
        let mut edges = HashMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                *edges.entry((key(t[k]), key(t[(k + 1) % 3]))).or_insert(0) += 1;
            }
        }
        edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }

    #[test]
    fn closed_meshes_are_watertight() {
        for (name, shape) in all_shapes() {
            let m = tessellate(&shape);
            match name {
                "plane" => assert!(!watertight_by_position(&m)),
                "sphere" | "sphere-2-rings" | "torus" => {
                    assert!(watertight_by_index(&m), "{name}");
                    assert!(watertight_by_position(&m), "{name}");
                }
                _ => assert!(watertight_by_position(&m), "{name}"),
            }
        }
    }

    #[test]
    fn mesh_shape_is_shared() {
        let m = Arc::new(Mesh::default());
        assert!(Arc::ptr_eq(&tessellate(&Shape::Mesh(m.clone())), &m));
    }

    #[test]
    fn deterministic_and_minimum_counts() {
        let a = tessellate(&sphere_shape(5, 4));
        let b = tessellate(&sphere_shape(5, 4));
        assert_eq!(a, b);
        let low = tessellate(&sphere_shape(0, 0));
        assert_eq!(low.triangles.len(), 2 * 3);
        let low = tessellate(&Shape::Torus {
            major_radius: 1.0,
            minor_radius: 0.25,
            segments: 1,
            rings: 1,
        });
        assert_eq!(low.triangles.len(), 2 * 9);
    }

    #[test]
    fn million_triangle_sphere() {
        let m = tessellate(&sphere_shape(1000, 501));
        assert_eq!(m.triangles.len(), 1_000_000);
        assert_eq!(m.validate(), Ok(()));
    }
}
