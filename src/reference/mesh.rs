//! Meshes for the reference: world-space triangles with their vertex
//! normals, a bounding-volume hierarchy over them, and exact ray–triangle
//! intersection with the normal interpolated at the hit.
//!
//! Each triangle is intersected in f64 (Möller–Trumbore) in world space;
//! the shading normal at the hit is the barycentric interpolation of the
//! three world vertex normals (each `normalize_or_zero(N·n)` with N the
//! normal matrix, as the rasterizer lights them), renormalised; where it
//! vanishes, the triangle's geometric normal. Barycentric interpolation in
//! world space is exactly what the rasterizer's perspective-correct
//! interpolation approximates at a pixel. The geometric normal (from the
//! winding, counter-clockwise front, flipped for a mirroring transform)
//! decides front and back. Degenerate (zero-area) triangles are skipped,
//! as the rasterizer skips them. A hit exactly on an edge shared by two
//! triangles is found by both (the barycentric test has a tolerance of
//! 1e−12), so no ray slips through a crack between neighbours.
//!
//! The hierarchy is a binary tree of axis-aligned boxes, split at the
//! median centroid along the longest axis, ties broken by triangle index,
//! with at most [`LEAF_SIZE`] triangles a leaf: built the same way every
//! time. It only prunes; which hit is returned depends on the triangles
//! alone (nearest, ties to the lower triangle index).
//!
//! What it does not do: decide which hits are visible (the caller's
//! `accept`), or shade.

use glam::{DMat3, DMat4, DVec3};

use crate::scene::Mesh;

use super::camera::Ray;

/// Triangles per leaf of the hierarchy, at most.
pub const LEAF_SIZE: usize = 4;

/// Barycentric tolerance of the triangle test.
const BARY_TOL: f64 = 1e-12;

/// A world-space triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tri {
    p0: DVec3,
    e1: DVec3,
    e2: DVec3,
    /// World vertex normals (unit or zero).
    n: [DVec3; 3],
    /// Outward unit geometric normal.
    face: DVec3,
}

/// A node: a box and either two children or a run of triangles.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    /// Leaf: first triangle and count; inner: left child index and 0
    /// (the right child follows the left's subtree).
    first: u32,
    count: u32,
    right: u32,
}

/// A mesh in world space, ready for rays.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldMesh {
    tris: Vec<Tri>,
    nodes: Vec<Node>,
    /// Bounding sphere: centre and radius.
    pub bound: (DVec3, f64),
}

/// A ray's hit on a mesh triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshHit {
    /// Ray parameter.
    pub t: f64,
    /// Interpolated, renormalised vertex normal (the face normal where it
    /// vanishes), not yet turned to face anything.
    pub normal: DVec3,
    /// Outward geometric normal of the triangle.
    pub face: DVec3,
}

impl WorldMesh {
    /// The mesh placed in the world by `model`, its normals by
    /// `normal_matrix`; `mirrored` when the model matrix has a negative
    /// determinant (the winding, and so the front, flips). Missing or zero
    /// vertex normals are repaired as the rasterizer repairs them:
    /// angle-weighted normals of the mesh, keeping every non-zero given one.
    #[must_use]
    pub fn new(mesh: &Mesh, model: &DMat4, normal_matrix: &DMat3, mirrored: bool) -> Self {
        let normals = repaired_normals(mesh);
        let world: Vec<DVec3> = mesh
            .positions
            .iter()
            .map(|p| model.transform_point3(*p))
            .collect();
        let wn: Vec<DVec3> = normals
            .iter()
            .map(|n| (*normal_matrix * *n).normalize_or_zero())
            .collect();
        let mut tris = Vec::with_capacity(mesh.triangles.len());
        for tri in &mesh.triangles {
            let [a, b, c] = tri.map(|i| i as usize);
            let (Some(&p0), Some(&p1), Some(&p2)) = (world.get(a), world.get(b), world.get(c))
            else {
                continue;
            };
            let (e1, e2) = (p1 - p0, p2 - p0);
            let Some(face) = e1.cross(e2).try_normalize() else {
                continue; // degenerate: never drawn
            };
            let n = [a, b, c].map(|i| wn.get(i).copied().unwrap_or(DVec3::ZERO));
            tris.push(Tri {
                p0,
                e1,
                e2,
                n,
                face: if mirrored { -face } else { face },
            });
        }
        let mut out = WorldMesh {
            tris,
            nodes: Vec::new(),
            bound: (DVec3::ZERO, 0.0),
        };
        out.build();
        out
    }

    /// The nearest hit with `tmin < t ≤ tmax` that `accept` takes (ties to
    /// the lower triangle index).
    pub fn first(
        &self,
        ray: &Ray,
        tmin: f64,
        tmax: f64,
        mut accept: impl FnMut(&MeshHit) -> bool,
    ) -> Option<MeshHit> {
        let mut best: Option<(MeshHit, usize)> = None;
        let mut limit = tmax;
        let mut stack = [0u32; 64];
        let mut sp = 0;
        if self.nodes.is_empty() {
            return None;
        }
        stack[sp] = 0;
        sp += 1;
        while sp > 0 {
            sp -= 1;
            let node = &self.nodes[stack[sp] as usize];
            if !slab(ray, node.lo, node.hi, tmin, limit) {
                continue;
            }
            if node.count > 0 {
                let start = node.first as usize;
                for k in start..start + node.count as usize {
                    if let Some(hit) = intersect(&self.tris[k], ray, tmin, limit) {
                        let better = match &best {
                            None => true,
                            Some((b, bk)) => hit.t < b.t || (hit.t == b.t && k < *bk),
                        };
                        if better && accept(&hit) {
                            limit = hit.t;
                            best = Some((hit, k));
                        }
                    }
                }
            } else if sp + 2 <= stack.len() {
                stack[sp] = node.right;
                stack[sp + 1] = node.first;
                sp += 2;
            }
        }
        best.map(|(h, _)| h)
    }

    /// Calls `f` on every hit with `tmin < t < tmax`, in no particular order
    /// (the tree's), until it returns `false`; returns whether it ran to the
    /// end.
    pub fn each(
        &self,
        ray: &Ray,
        tmin: f64,
        tmax: f64,
        mut f: impl FnMut(&MeshHit) -> bool,
    ) -> bool {
        let mut stack = [0u32; 64];
        let mut sp = 0;
        if self.nodes.is_empty() {
            return true;
        }
        stack[sp] = 0;
        sp += 1;
        while sp > 0 {
            sp -= 1;
            let node = &self.nodes[stack[sp] as usize];
            if !slab(ray, node.lo, node.hi, tmin, tmax) {
                continue;
            }
            if node.count > 0 {
                let start = node.first as usize;
                for tri in &self.tris[start..start + node.count as usize] {
                    if let Some(hit) = intersect(tri, ray, tmin, tmax) {
                        if hit.t < tmax && !f(&hit) {
                            return false;
                        }
                    }
                }
            } else if sp + 2 <= stack.len() {
                stack[sp] = node.right;
                stack[sp + 1] = node.first;
                sp += 2;
            }
        }
        true
    }

    /// Builds the hierarchy (reordering `tris`) and the bounding sphere.
    fn build(&mut self) {
        let n = self.tris.len();
        if n == 0 {
            return;
        }
        let centroid = |t: &Tri| t.p0 + (t.e1 + t.e2) / 3.0;
        let mut order: Vec<(DVec3, usize)> = self
            .tris
            .iter()
            .enumerate()
            .map(|(i, t)| (centroid(t), i))
            .collect();
        let mut nodes = Vec::with_capacity(2 * n / LEAF_SIZE + 1);
        build_node(&self.tris, &mut order, 0, &mut nodes, 0);
        self.tris = order.iter().map(|&(_, i)| self.tris[i]).collect();
        self.nodes = nodes;
        let (lo, hi) = (self.nodes[0].lo, self.nodes[0].hi);
        let centre = (lo + hi) * 0.5;
        let mut radius: f64 = 0.0;
        for t in &self.tris {
            for p in [t.p0, t.p0 + t.e1, t.p0 + t.e2] {
                radius = radius.max((p - centre).length());
            }
        }
        self.bound = (centre, radius * (1.0 + 1e-9) + 1e-12);
    }
}

/// Builds the node for `order` (a run of the triangle order starting at
/// `first`), appending it and its subtree to `nodes`; returns its index.
/// The tree's depth is bounded by ~log2(n) + 1 (median splits), far below
/// the traversal stack's 64.
fn build_node(
    tris: &[Tri],
    order: &mut [(DVec3, usize)],
    first: usize,
    nodes: &mut Vec<Node>,
    depth: u32,
) -> u32 {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let (mut clo, mut chi) = (lo, hi);
    for &(c, i) in order.iter() {
        let t = &tris[i];
        for p in [t.p0, t.p0 + t.e1, t.p0 + t.e2] {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        clo = clo.min(c);
        chi = chi.max(c);
    }
    // Pad the box by a relative hair: the slab test must not miss a hit
    // that the triangle test (with its tolerance) finds.
    let pad = (hi - lo).max_element().max(1e-300) * 1e-9 + 1e-12;
    let (lo, hi) = (lo - DVec3::splat(pad), hi + DVec3::splat(pad));
    let index = nodes.len() as u32;
    nodes.push(Node {
        lo,
        hi,
        first: first as u32,
        count: order.len() as u32,
        right: 0,
    });
    if order.len() <= LEAF_SIZE || depth >= 48 {
        return index;
    }
    let extent = chi - clo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |a, b| {
        a.0[axis].total_cmp(&b.0[axis]).then(a.1.cmp(&b.1))
    });
    let (left, right) = order.split_at_mut(mid);
    let l = build_node(tris, left, first, nodes, depth + 1);
    let r = build_node(tris, right, first + mid, nodes, depth + 1);
    let node = &mut nodes[index as usize];
    node.count = 0;
    node.first = l;
    node.right = r;
    index
}

/// Whether the ray meets the box [lo, hi] for some t in [tmin, tmax].
#[inline]
fn slab(ray: &Ray, lo: DVec3, hi: DVec3, tmin: f64, tmax: f64) -> bool {
    let (mut t0, mut t1) = (tmin, tmax);
    for k in 0..3 {
        let (o, d) = (ray.origin[k], ray.dir[k]);
        if d == 0.0 {
            if o < lo[k] || o > hi[k] {
                return false;
            }
            continue;
        }
        let inv = 1.0 / d;
        let (mut a, mut b) = ((lo[k] - o) * inv, (hi[k] - o) * inv);
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        t0 = t0.max(a);
        t1 = t1.min(b);
        if t0 > t1 || t0.is_nan() || t1.is_nan() {
            return false;
        }
    }
    true
}

/// Möller–Trumbore with a barycentric tolerance; the hit with
/// `tmin < t ≤ tmax`.
#[inline]
fn intersect(tri: &Tri, ray: &Ray, tmin: f64, tmax: f64) -> Option<MeshHit> {
    let p = ray.dir.cross(tri.e2);
    let det = tri.e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None; // parallel to the triangle's plane
    }
    let inv = 1.0 / det;
    let s = ray.origin - tri.p0;
    let u = s.dot(p) * inv;
    if !(-BARY_TOL..=1.0 + BARY_TOL).contains(&u) {
        return None;
    }
    let q = s.cross(tri.e1);
    let v = ray.dir.dot(q) * inv;
    if !(v >= -BARY_TOL && u + v <= 1.0 + BARY_TOL) {
        return None;
    }
    let t = tri.e2.dot(q) * inv;
    if !(t > tmin && t <= tmax) {
        return None;
    }
    let n = tri.n[0] * (1.0 - u - v) + tri.n[1] * u + tri.n[2] * v;
    Some(MeshHit {
        t,
        normal: n.try_normalize().unwrap_or(tri.face),
        face: tri.face,
    })
}

/// The mesh's vertex normals as the rasterizer uses them: the given ones
/// where present and non-zero, angle-weighted computed ones elsewhere.
fn repaired_normals(mesh: &Mesh) -> Vec<DVec3> {
    let complete =
        mesh.normals.len() == mesh.positions.len() && !mesh.normals.contains(&DVec3::ZERO);
    if complete {
        return mesh.normals.clone();
    }
    let computed = Mesh::with_computed_normals(mesh.positions.clone(), mesh.triangles.clone());
    computed
        .normals
        .iter()
        .enumerate()
        .map(|(i, n)| match mesh.normals.get(i) {
            Some(given) if *given != DVec3::ZERO => *given,
            _ => *n,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> Mesh {
        // The plane primitive's two triangles, 2 × 2, normal +Y.
        Mesh {
            positions: vec![
                DVec3::new(-1.0, 0.0, -1.0),
                DVec3::new(-1.0, 0.0, 1.0),
                DVec3::new(1.0, 0.0, 1.0),
                DVec3::new(1.0, 0.0, -1.0),
            ],
            normals: vec![DVec3::Y; 4],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    fn placed(mesh: &Mesh) -> WorldMesh {
        WorldMesh::new(mesh, &DMat4::IDENTITY, &DMat3::IDENTITY, false)
    }

    #[test]
    fn a_ray_on_the_shared_diagonal_hits() {
        let m = placed(&quad());
        for x in [-0.5, 0.0, 0.25, 0.999_999_999] {
            let ray = Ray {
                origin: DVec3::new(x, 2.0, x),
                dir: DVec3::NEG_Y,
            };
            let hit = m.first(&ray, 0.0, f64::INFINITY, |_| true).unwrap();
            assert!((hit.t - 2.0).abs() < 1e-15);
            assert_eq!(hit.face, DVec3::Y);
        }
    }

    #[test]
    fn mirroring_flips_the_front() {
        let mirror = DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0));
        let n3 = DMat3::from_mat4(mirror).inverse().transpose();
        let m = WorldMesh::new(&quad(), &mirror, &n3, true);
        let ray = Ray {
            origin: DVec3::new(0.3, 2.0, 0.1),
            dir: DVec3::NEG_Y,
        };
        let hit = m.first(&ray, 0.0, f64::INFINITY, |_| true).unwrap();
        assert!((hit.face - DVec3::Y).length() < 1e-15, "{}", hit.face);
        assert!((hit.normal - DVec3::Y).length() < 1e-15);
    }

    #[test]
    fn interpolated_normal_and_repair() {
        // One triangle with normals tilted at two corners; and a mesh
        // without normals gets computed ones.
        let mesh = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Z],
            normals: vec![
                DVec3::NEG_Y,
                DVec3::new(1.0, -1.0, 0.0).normalize(),
                DVec3::ZERO,
            ],
            triangles: vec![[0, 2, 1]],
        };
        let m = placed(&mesh);
        // Triangle [0, 2, 1] winds 0 → Z → X: face normal Z × X = +Y. The
        // zero normal (of the vertex at Z) is repaired to the angle-weighted
        // normal, which for a lone triangle is its face normal.
        let ray = Ray {
            origin: DVec3::new(0.0, -1.0, 1.0 - 1e-9),
            dir: DVec3::Y,
        };
        let hit = m.first(&ray, 0.0, f64::INFINITY, |_| true).unwrap();
        assert!((hit.normal - DVec3::Y).length() < 1e-6, "{}", hit.normal);
        assert_eq!(hit.face, DVec3::Y);
        let ray = Ray {
            origin: DVec3::new(0.5, -1.0, 0.0),
            dir: DVec3::Y,
        };
        let hit = m.first(&ray, 0.0, f64::INFINITY, |_| true).unwrap();
        let want = (DVec3::NEG_Y * 0.5 + DVec3::new(1.0, -1.0, 0.0).normalize() * 0.5).normalize();
        assert!((hit.normal - want).length() < 1e-12);
    }

    #[test]
    fn the_tree_finds_what_brute_force_finds() {
        // A bumpy grid of 40 × 40 quads; rays in a fixed pattern. The tree's
        // nearest hit equals a linear scan's; `each` sees every hit.
        let n = 40;
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (x, z) = (f64::from(i) / 10.0 - 2.0, f64::from(j) / 10.0 - 2.0);
                positions.push(DVec3::new(
                    x,
                    libm::sin(3.0 * x) * libm::cos(2.0 * z) * 0.3,
                    z,
                ));
            }
        }
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = j * (n + 1) + i;
                triangles.push([a, a + n + 1, a + n + 2]);
                triangles.push([a, a + n + 2, a + 1]);
            }
        }
        let mesh = Mesh::with_computed_normals(positions, triangles);
        let m = placed(&mesh);
        let all: Vec<Tri> = m.tris.clone();
        for k in 0..400 {
            let a = f64::from(k) * 0.37;
            let ray = Ray {
                origin: DVec3::new(libm::cos(a) * 3.0, 1.5, libm::sin(a) * 2.5),
                dir: DVec3::new(-libm::cos(a * 1.3), -0.8, -libm::sin(a * 0.7)),
            };
            let got = m.first(&ray, 0.0, f64::INFINITY, |_| true).map(|h| h.t);
            let want = all
                .iter()
                .filter_map(|t| intersect(t, &ray, 0.0, f64::INFINITY))
                .map(|h| h.t)
                .fold(None, |acc: Option<f64>, t| {
                    Some(acc.map_or(t, |a| a.min(t)))
                });
            assert_eq!(got, want, "ray {k}");
            let mut count = 0;
            m.each(&ray, 0.0, f64::INFINITY, |_| {
                count += 1;
                true
            });
            let brute = all
                .iter()
                .filter(|t| intersect(t, &ray, 0.0, f64::INFINITY).is_some())
                .count();
            assert_eq!(count, brute, "ray {k}");
        }
    }

    #[test]
    fn degenerate_input_is_harmless() {
        let mesh = Mesh {
            positions: vec![DVec3::ZERO, DVec3::ZERO, DVec3::X],
            normals: vec![],
            triangles: vec![[0, 1, 2]],
        };
        let m = placed(&mesh);
        let ray = Ray {
            origin: DVec3::new(0.1, 1.0, 0.0),
            dir: DVec3::NEG_Y,
        };
        assert!(m.first(&ray, 0.0, f64::INFINITY, |_| true).is_none());
        assert!(m.each(&ray, 0.0, f64::INFINITY, |_| false));
        let empty = placed(&Mesh::default());
        assert!(empty.first(&ray, 0.0, 1.0, |_| true).is_none());
    }
}
