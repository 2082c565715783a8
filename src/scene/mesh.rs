//! Triangle meshes in object space, and angle-weighted vertex normals.

use glam::DVec3;

/// An indexed triangle mesh in object space.
///
/// Triangles wind counter-clockwise seen from their front. `normals` has one
/// entry per position; an entry may be zero where no normal is defined (the
/// shader then falls back to the face normal).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Vertex normals, one per position (unit length or zero).
    pub normals: Vec<DVec3>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}
