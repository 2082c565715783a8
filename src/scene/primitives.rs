//! Tessellation of the built-in primitives (placeholder until written).
use super::{Mesh, Shape};
/// Tessellates a shape into a mesh in object space.
pub fn tessellate(shape: &Shape) -> std::sync::Arc<Mesh> {
    match shape {
        Shape::Mesh(m) => m.clone(),
        _ => std::sync::Arc::new(Mesh::default()),
    }
}
