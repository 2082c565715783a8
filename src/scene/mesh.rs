//! Triangle meshes in object space, and angle-weighted vertex normals.
//!
//! This module holds the [`Mesh`] data type and a few pure helpers on it:
//! smooth vertex normals ([`Mesh::compute_normals`]), a consistency check
//! ([`Mesh::validate`]) and the bounding box ([`Mesh::bounds`]). It does not
//! read files (module `obj`), tessellate primitives (module `primitives`),
//! transform or render anything.
//!
//! Determinism: every transcendental function goes through `libm`, and all
//! sums run in triangle order, so the same mesh gives bit-identical normals
//! on every platform.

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

impl Mesh {
    /// A mesh from positions and triangles, with angle-weighted smooth
    /// normals computed by [`Mesh::compute_normals`].
    #[must_use]
    pub fn with_computed_normals(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Self {
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            triangles,
        };
        mesh.compute_normals();
        mesh
    }

    /// Replaces `normals` with angle-weighted smooth vertex normals.
    ///
    /// Every triangle adds its unit face normal, weighted by its interior
    /// angle at the vertex, to each of its three vertices; the sums are then
    /// normalised. Degenerate triangles (zero area, or a zero-length edge)
    /// contribute nothing, and so do triangles with an index out of range
    /// (see [`Mesh::validate`]). A vertex with no valid contribution, or
    /// whose contributions cancel out, gets a zero normal. Afterwards
    /// `normals.len() == positions.len()`.
    pub fn compute_normals(&mut self) {
        let n = self.positions.len();
        let mut sums = vec![DVec3::ZERO; n];
        for tri in &self.triangles {
            let [Some(&a), Some(&b), Some(&c)] = tri.map(|i| self.positions.get(i as usize)) else {
                continue;
            };
            let Some(face) = (b - a).cross(c - a).try_normalize() else {
                continue;
            };
            let Some(angles) = interior_angles(a, b, c) else {
                continue;
            };
            for (&i, angle) in tri.iter().zip(angles) {
                sums[i as usize] += face * angle;
            }
        }
        self.normals = sums.into_iter().map(DVec3::normalize_or_zero).collect();
    }

    /// Checks the mesh's invariants: one normal per position, every index in
    /// range, every position and normal finite, and no more vertices than a
    /// `u32` index can address.
    ///
    /// The message names the first offending element, e.g.
    /// `triangle 3 refers to vertex 17 (12 vertices)`.
    pub fn validate(&self) -> Result<(), String> {
        self.check(true)
    }

    /// [`Mesh::validate`] as a scene's mesh is held to it: `normals` may
    /// also be empty, for the renderer computes them then.
    pub(crate) fn validate_in_scene(&self) -> Result<(), String> {
        self.check(false)
    }

    /// The checks of [`Mesh::validate`]; empty `normals` pass unless
    /// `normals_required`.
    fn check(&self, normals_required: bool) -> Result<(), String> {
        let n = self.positions.len();
        // In u64: on a 32-bit target (wasm32) u32::MAX as usize + 1 overflows.
        if n as u64 > u64::from(u32::MAX) + 1 {
            return Err(format!(
                "{n} vertices are more than a u32 index can address"
            ));
        }
        if (normals_required || !self.normals.is_empty()) && self.normals.len() != n {
            return Err(format!("{} normals for {n} vertices", self.normals.len()));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("vertex {i} position is not finite"));
        }
        if let Some(i) = self.normals.iter().position(|v| !v.is_finite()) {
            return Err(format!("vertex {i} normal is not finite"));
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(format!("triangle {t} refers to vertex {i} ({n} vertices)"));
            }
        }
        Ok(())
    }

    /// The axis-aligned bounding box `(min, max)` of all positions (used by
    /// triangles or not). An empty mesh gives `(DVec3::ZERO, DVec3::ZERO)`.
    #[must_use]
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let mut it = self.positions.iter();
        let Some(&first) = it.next() else {
            return (DVec3::ZERO, DVec3::ZERO);
        };
        it.fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)))
    }
}

/// The interior angles of triangle `abc` at `a`, `b` and `c`, or `None` if an
/// edge has zero (or non-finite) length.
fn interior_angles(a: DVec3, b: DVec3, c: DVec3) -> Option<[f64; 3]> {
    let ab = (b - a).try_normalize()?;
    let bc = (c - b).try_normalize()?;
    let ca = (a - c).try_normalize()?;
    let angle = |u: DVec3, v: DVec3| libm::acos(u.dot(v).clamp(-1.0, 1.0));
    Some([angle(ab, -ca), angle(bc, -ab), angle(ca, -bc)])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn single_triangle_normals() {
        let m = Mesh::with_computed_normals(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]);
        assert_eq!(m.normals.len(), 3);
        for n in &m.normals {
            assert!(close(*n, DVec3::Z), "{n}");
        }
    }

    #[test]
    fn interior_angles_sum_to_pi() {
        let [a, b, c] = interior_angles(
            DVec3::ZERO,
            DVec3::new(3.0, 0.0, 0.0),
            DVec3::new(0.5, 2.0, 0.0),
        )
        .unwrap();
        assert!((a + b + c - std::f64::consts::PI).abs() < 1e-12);
        let [r, _, _] = interior_angles(DVec3::ZERO, DVec3::X, DVec3::Y).unwrap();
        assert!((r - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn angle_weighting() {
        // Vertex 0 is the corner of a unit cube shared by three faces; with
        // angle weighting, splitting one face into more triangles does not
        // change the normal there.
        let p = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.5, 0.0, 1.0),
        ];
        // Face z = 0 (normal -Z) split in two triangles 0-2-4 and 0-4-1;
        // face y = 0 (normal -Y) split 0-1-5, 0-5-3; face x = 0 (normal -X)
        // as one triangle 0-3-2.
        let t = vec![[0, 2, 4], [0, 4, 1], [0, 1, 5], [0, 5, 3], [0, 3, 2]];
        let m = Mesh::with_computed_normals(p, t);
        let expected = -DVec3::ONE.normalize();
        assert!(close(m.normals[0], expected), "{}", m.normals[0]);
    }

    #[test]
    fn degenerate_triangles_contribute_nothing() {
        let p = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(9.0, 9.0, 9.0),
        ];
        // 0-1-3 is collinear, 4-4-4 a point; vertex 3 and 4 get no normal.
        let m = Mesh::with_computed_normals(p, vec![[0, 1, 2], [0, 1, 3], [4, 4, 4]]);
        assert!(close(m.normals[0], DVec3::Z));
        assert!(close(m.normals[1], DVec3::Z));
        assert_eq!(m.normals[3], DVec3::ZERO);
        assert_eq!(m.normals[4], DVec3::ZERO);
        assert!(m.normals.iter().all(|n| n.is_finite()));
    }

    #[test]
    fn unused_vertex_and_bad_index_are_harmless() {
        let mut m = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::ONE],
            normals: vec![],
            triangles: vec![[0, 1, 2], [0, 1, 99]],
        };
        m.compute_normals();
        assert_eq!(m.normals.len(), 4);
        assert_eq!(m.normals[3], DVec3::ZERO);
        assert!(close(m.normals[0], DVec3::Z));
        assert_eq!(
            m.validate().unwrap_err(),
            "triangle 1 refers to vertex 99 (4 vertices)"
        );
    }

    #[test]
    fn opposite_faces_cancel_to_zero() {
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let m = Mesh::with_computed_normals(p, vec![[0, 1, 2], [0, 2, 1]]);
        assert!(m.normals.iter().all(|n| *n == DVec3::ZERO));
    }

    #[test]
    fn validate_checks() {
        let mut m =
            Mesh::with_computed_normals(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]);
        assert_eq!(m.validate(), Ok(()));
        m.normals.pop();
        assert_eq!(m.validate().unwrap_err(), "2 normals for 3 vertices");
        m.normals.push(DVec3::NAN);
        assert_eq!(m.validate().unwrap_err(), "vertex 2 normal is not finite");
        m.normals[2] = DVec3::Z;
        m.positions[1].x = f64::INFINITY;
        assert_eq!(m.validate().unwrap_err(), "vertex 1 position is not finite");
        assert_eq!(Mesh::default().validate(), Ok(()));
        // In a scene, a mesh without normals passes; with some, it must
        // have one per position.
        m.positions[1].x = 1.0;
        m.normals.clear();
        assert_eq!(m.validate().unwrap_err(), "0 normals for 3 vertices");
        assert_eq!(m.validate_in_scene(), Ok(()));
        m.normals.push(DVec3::Z);
        assert_eq!(
            m.validate_in_scene().unwrap_err(),
            "1 normals for 3 vertices"
        );
        m.normals.clear();
        m.triangles.push([0, 1, 3]);
        assert_eq!(
            m.validate_in_scene().unwrap_err(),
            "triangle 1 refers to vertex 3 (3 vertices)"
        );
    }

    #[test]
    fn bounds() {
        assert_eq!(Mesh::default().bounds(), (DVec3::ZERO, DVec3::ZERO));
        let m = Mesh {
            positions: vec![
                DVec3::new(1.0, -2.0, 3.0),
                DVec3::new(-1.0, 5.0, 0.0),
                DVec3::new(0.0, 0.0, 7.0),
            ],
            ..Mesh::default()
        };
        assert_eq!(
            m.bounds(),
            (DVec3::new(-1.0, -2.0, 0.0), DVec3::new(1.0, 5.0, 7.0))
        );
    }
}
