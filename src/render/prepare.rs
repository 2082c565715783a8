//! Preparing a scene's objects once per [`Renderer`](super::Renderer):
//! tessellation, matrices (model, normal matrix, mirroring), material
//! coefficients, repaired normals.
//!
//! What it does not do: anything per frame.

use std::sync::Arc;

use glam::{DMat3, DMat4, DVec3};

use crate::light::Coefficients;
use crate::scene::{Mesh, Scene};
use crate::tessellate::object_mesh;

/// An object ready for the pipeline.
#[derive(Clone)]
pub(super) struct Prepared {
    pub(super) mesh: Arc<Mesh>,
    pub(super) model: DMat4,
    pub(super) normal_matrix: DMat3,
    pub(super) coeffs: Coefficients,
    pub(super) two_sided: bool,
    /// The model matrix mirrors (negative determinant): winding flips.
    pub(super) mirrored: bool,
    /// Its index in the scene.
    pub(super) id: usize,
    /// Its material has k_t > 0: drawn by the fragment passes only.
    pub(super) transparent: bool,
    /// `transparency::Optics::rank` of its material.
    pub(super) rank: u32,
    /// For a transparent Gouraud object outside the shadow mode, where its
    /// vertex normal follows the colours among the vertex attributes.
    pub(super) normal_at: Option<usize>,
    /// Wholly outside the camera's view (module `cull`): the camera's
    /// passes leave it out; the light passes still draw it.
    pub(super) culled: bool,
}

pub(super) fn prepare(scene: &Scene) -> Vec<Prepared> {
    scene
        .objects
        .iter()
        .enumerate()
        .map(|(id, o)| {
            let mut mesh = object_mesh(scene, id);
            if mesh.normals.len() != mesh.positions.len() || mesh.normals.contains(&DVec3::ZERO) {
                mesh = Arc::new(repair_normals(&mesh));
            }
            let model = o.model_matrix();
            let m3 = DMat3::from_mat4(model);
            Prepared {
                mesh,
                model,
                normal_matrix: m3.inverse().transpose(),
                coeffs: Coefficients::new(&scene.materials[o.material], scene.ambient),
                two_sided: o.two_sided,
                mirrored: m3.determinant() < 0.0,
                id,
                transparent: scene.materials[o.material].is_transparent(),
                rank: 0,
                normal_at: None,
                culled: false,
            }
        })
        .collect()
}

/// Replaces missing or zero vertex normals by angle-weighted ones.
pub(super) fn repair_normals(mesh: &Mesh) -> Mesh {
    let mut computed = Mesh {
        positions: mesh.positions.clone(),
        normals: Vec::new(),
        triangles: mesh.triangles.clone(),
    };
    computed.compute_normals();
    let mut out = computed.clone();
    for (i, n) in out.normals.iter_mut().enumerate() {
        if let Some(given) = mesh.normals.get(i) {
            if *given != DVec3::ZERO {
                *n = *given;
            }
        }
    }
    out
}
