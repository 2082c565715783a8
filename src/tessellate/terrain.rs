//! A terrain: the Delaunay triangulation (spade) of scattered samples in
//! the X–Z plane, lifted to their heights.
//!
//! The samples are the surface: vertex `i` is sample `i` (the rules of
//! module `rules` have already refused fewer than 3 samples, repeats of an
//! (x, z) and samples all on one line), its normal the angle-weighted mean
//! of its triangles' ([`Mesh::compute_normals`]). Triangles face +Y
//! (counter-clockwise seen from above), each starting at its smallest
//! vertex index, sorted by their indices. What it does not do: refine or
//! smooth (a terrain is exactly its Delaunay mesh).

use spade::{DelaunayTriangulation, Point2, Triangulation};

use glam::DVec3;

use super::adaptive::rotate_smallest_first;
use crate::scene::Mesh;

/// The terrain through `points`, in the order documented above.
pub(super) fn tessellate(points: &[DVec3]) -> Mesh {
    let mut dt = DelaunayTriangulation::<Point2<f64>>::new();
    let mut handles = Vec::with_capacity(points.len());
    for p in points {
        // Seen from +Y with screen up −Z: (x, −z) is counter-clockwise
        // where the terrain faces up.
        handles.push(dt.insert(Point2::new(flush(p.x), flush(-p.z))).ok());
    }
    // Vertex handle → sample (the same unless spade merged a repeat,
    // which the rules rule out).
    let mut sample = vec![u32::MAX; dt.num_vertices()];
    for (i, h) in handles.iter().enumerate() {
        if let Some(h) = h {
            if sample[h.index()] == u32::MAX {
                sample[h.index()] = i as u32;
            }
        }
    }
    let mut triangles: Vec<[u32; 3]> = dt
        .inner_faces()
        .map(|f| rotate_smallest_first(f.vertices().map(|v| sample[v.fix().index()])))
        .filter(|t| t.iter().all(|&i| i != u32::MAX))
        .collect();
    triangles.sort_unstable();
    Mesh::with_computed_normals(points.to_vec(), triangles)
}

/// A coordinate spade accepts: magnitudes below 10⁻¹⁰⁰ (which it refuses)
/// are 0.
pub(super) fn flush(v: f64) -> f64 {
    if v.abs() < 1e-100 {
        0.0
    } else {
        v
    }
}
