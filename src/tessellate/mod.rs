//! The triangles of an object as the renderer draws them: the one entry
//! point, [`object_mesh`], used by the renderer, the overlays and
//! `explain`, so all of them see the same mesh in the same order.
//!
//! Most shapes are tessellated without a camera by
//! [`crate::scene::tessellate`] (module `primitives`, whose documentation
//! gives their order). The shapes spade triangulates (feature
//! `triangulate`) are here:
//!
//! * [`Shape::Adaptive`]: a sphere, cylinder or torus refined for the
//!   scene's camera (module `adaptive`: the parameter domain and its
//!   surfaces in `surface`, the error and what needs refining in `view`);
//! * [`Shape::Terrain`]: the Delaunay mesh of its samples (`terrain`);
//! * [`Shape::Polygon`]: a constrained Delaunay triangulation with holes,
//!   optionally extruded (`polygon`).
//!
//! # Vertex and triangle order
//!
//! The order `scanline explain --object N --triangle M` indexes:
//!
//! * **Adaptive** sphere, cylinder, torus: vertices sorted by their point
//!   of the parameter domain, row (`y`) first, then column (`x`): the
//!   sphere's north pole first (a pole is one vertex, the seam column one
//!   column), then rows of increasing θ, then the south pole; the torus's
//!   rows of increasing tube angle ψ from the outer equator; the
//!   cylinder's side from the bottom rim up, then the top cap (its centre,
//!   then its rim in increasing φ), then the bottom cap likewise. Each
//!   triangle starts at its smallest vertex index (winding kept:
//!   counter-clockwise seen from outside) and the triangles are sorted by
//!   their three indices (for the cylinder: the side, then the top fan
//!   `[centre, rim[j], rim[j+1]]`, then the bottom fan
//!   `[centre, rim[j+1], rim[j]]`). Normals are the exact surface normals.
//! * **Terrain**: vertex `i` is sample `i`; triangles face +Y, each from
//!   its smallest index, sorted.
//! * **Polygon**: vertex `k` is the k-th point of `outer`, then of
//!   `holes[0]`, `holes[1]`, …; triangles face the front, each from its
//!   smallest index, sorted. Extruded: the bottom (those vertices and
//!   triangles, reversed, normal −n), the top (the same moved by h·n, the
//!   triangles offset by the vertex count), then for each ring (outer,
//!   then the holes, turned clockwise seen from the front) and each edge
//!   a→b a wall of four vertices `a, b, b + h·n, a + h·n` and two
//!   triangles `[0, 1, 2]`, `[0, 2, 3]`.
//!
//! Without the
//! feature those shapes cannot be in a scene (the parser and
//! [`Scene::validate`] refuse them, naming the feature); given one anyway,
//! an adaptive primitive is its uniform starting grid and a terrain or
//! polygon is empty.
//!
//! What it does not do: validate shapes (module `rules`), transform to
//! world space, or cache: every call tessellates again (the result is the
//! same every time).

use std::sync::Arc;

#[cfg(feature = "triangulate")]
use crate::scene::Shape;
use crate::scene::{Mesh, Scene};

#[cfg(feature = "triangulate")]
mod adaptive;
#[cfg(feature = "triangulate")]
mod polygon;
#[cfg(feature = "triangulate")]
mod surface;
#[cfg(feature = "triangulate")]
mod terrain;
#[cfg(feature = "triangulate")]
mod view;

#[cfg(all(test, feature = "triangulate"))]
mod tests;

#[cfg(feature = "triangulate")]
pub use adaptive::{MAX_ROUNDS, MAX_TRIANGLES};

/// The object-space mesh of object `index` of `scene`, as the renderer
/// draws it (an adaptive primitive for the scene's camera, image size and
/// shadow-casting lights); an empty mesh for an index out of range.
#[must_use]
pub fn object_mesh(scene: &Scene, index: usize) -> Arc<Mesh> {
    let Some(o) = scene.objects.get(index) else {
        return Arc::new(Mesh::default());
    };
    #[cfg(feature = "triangulate")]
    match &o.shape {
        Shape::Adaptive(a) => {
            if let Some(mesh) = adaptive::tessellate(scene, o, a) {
                return Arc::new(mesh);
            }
        }
        Shape::Terrain { points } => return Arc::new(terrain::tessellate(points)),
        Shape::Polygon {
            outer,
            holes,
            extrude,
        } => return Arc::new(polygon::tessellate(outer, holes, *extrude)),
        _ => {}
    }
    crate::scene::tessellate(&o.shape)
}
