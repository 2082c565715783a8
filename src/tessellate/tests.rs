//! Tests of the spade tessellations: adaptive primitives against uniform
//! grids (error measured here, independently of module `view`), cracks
//! by the renderer's own scan conversion (`raster::fill_polygon`),
//! determinism; terrains; polygons.

use std::collections::BTreeMap;

use glam::{DVec3, DVec4};

use super::object_mesh;
use crate::scene::{Camera, Light, Material, Mesh, Object, Scene, Shape};

/// A scene of one object seen from `eye`, 320 × 240, fov 40°.
fn scene_of(shape: Shape, eye: DVec3, rotate: DVec3) -> Scene {
    let mut s = Scene::default();
    s.image.width = 320;
    s.image.height = 240;
    s.camera = Camera::looking_at(eye, DVec3::ZERO, 40.0);
    s.ambient = DVec3::splat(0.2);
    s.lights.push(Light::point(DVec3::new(2.0, 3.0, 4.0)));
    s.materials
        .push(Material::new("m").with_diffuse(DVec3::splat(0.8)));
    let mut o = Object::new(shape, 0);
    o.rotate = rotate;
    s.objects.push(o);
    s
}

fn sphere(segments: u32, rings: u32) -> Shape {
    Shape::Sphere {
        radius: 1.0,
        segments,
        rings,
    }
}

fn torus(segments: u32, rings: u32) -> Shape {
    Shape::Torus {
        major_radius: 1.0,
        minor_radius: 0.35,
        segments,
        rings,
    }
}

/// The analytic distance of an object-space point to the test shapes.
fn distance(shape: &Shape, p: DVec3) -> f64 {
    match shape {
        Shape::Sphere { radius, .. } => (p.length() - radius).abs(),
        Shape::Torus {
            major_radius,
            minor_radius,
            ..
        } => {
            let ring = (p.x * p.x + p.z * p.z).sqrt() - major_radius;
            ((ring * ring + p.y * p.y).sqrt() - minor_radius).abs()
        }
        Shape::Adaptive(a) => distance(&a.surface, p),
        _ => unreachable!(),
    }
}

/// The measured error of a mesh of `scene`'s object 0: over the triangles
/// the camera sees (facing the eye, centroid in the view), the largest
/// distance to the true surface of 45 points of each (a barycentric
/// lattice of step 1/8), in pixels at that point's depth. Independent of
/// module `view` (other samples, the analytic distance, its own depth).
fn measured_error(scene: &Scene, mesh: &Mesh) -> f64 {
    let o = &scene.objects[0];
    let m = o.model_matrix();
    let cam = &scene.camera;
    let f = (cam.target - cam.eye).normalize();
    let tan = libm::tan(cam.fov_y.to_radians() / 2.0);
    let pixel = |depth: f64| 2.0 * depth * tan / f64::from(scene.image.height);
    let view = crate::camera::view_matrix(cam);
    let proj = crate::camera::projection_matrix(cam, scene.image.width, scene.image.height);
    let mut worst: f64 = 0.0;
    for t in &mesh.triangles {
        let p = t.map(|i| mesh.positions[i as usize]);
        let w = p.map(|q| m.transform_point3(q));
        let c = (w[0] + w[1] + w[2]) / 3.0;
        let normal = (w[1] - w[0]).cross(w[2] - w[0]);
        if normal.dot(cam.eye - c) <= 0.0 {
            continue;
        }
        let clip = proj * view * DVec4::from((c, 1.0));
        if clip.w <= 0.0 || (clip.x / clip.w).abs() > 1.0 || (clip.y / clip.w).abs() > 1.0 {
            continue;
        }
        for i in 0..=8 {
            for j in 0..=8 - i {
                let (a, b) = (f64::from(i) / 8.0, f64::from(j) / 8.0);
                let q = p[0] * (1.0 - a - b) + p[1] * a + p[2] * b;
                let depth = (m.transform_point3(q) - cam.eye).dot(f);
                worst = worst.max(distance(&o.shape, q) / pixel(depth));
            }
        }
    }
    worst
}

/// The fewest triangles of a uniform grid (segments = 2·rings for the
/// sphere, 3·rings for the torus) whose measured error is at most `bound`.
fn uniform_triangles_for(
    scene: &Scene,
    make: fn(u32, u32) -> Shape,
    per_ring: u32,
    bound: f64,
) -> usize {
    let mut s = scene.clone();
    for rings in 3..400 {
        s.objects[0].shape = make(per_ring * rings, rings);
        let mesh = object_mesh(&s, 0);
        if measured_error(&s, &mesh) <= bound {
            return mesh.triangles.len();
        }
    }
    panic!("no uniform grid reaches {bound}");
}

#[test]
fn adaptive_sphere_and_torus_need_fewer_triangles_than_uniform() {
    // (adaptive shape, its uniform grid, segments per ring, eye, rotation)
    type Case = (Shape, fn(u32, u32) -> Shape, u32, DVec3, DVec3);
    let cases: [Case; 2] = [
        (
            sphere(8, 4).adaptive(0.5),
            sphere,
            2,
            DVec3::new(0.0, 0.8, 3.2),
            DVec3::ZERO,
        ),
        (
            torus(8, 4).adaptive(0.5),
            torus,
            3,
            DVec3::new(0.0, 1.5, 3.0),
            DVec3::new(0.0, 20.0, 0.0),
        ),
    ];
    for (shape, make, per_ring, eye, rotate) in cases {
        let scene = scene_of(shape, eye, rotate);
        let mesh = object_mesh(&scene, 0);
        assert_eq!(mesh.validate(), Ok(()));
        let error = measured_error(&scene, &mesh);
        // The tessellation's own seven samples bound the error; the dense
        // lattice finds a little more, never much more.
        assert!(error <= 0.5 * 1.25, "measured {error}");
        let uniform = uniform_triangles_for(&scene, make, per_ring, error);
        let adaptive = mesh.triangles.len();
        assert!(
            adaptive < uniform,
            "adaptive {adaptive} triangles, uniform {uniform} for error {error}"
        );
    }
}

/// Screen point of a world point (the renderer's projection and snap).
fn screen(scene: &Scene, p: DVec3) -> crate::raster::Point {
    let view = crate::camera::view_matrix(&scene.camera);
    let proj =
        crate::camera::projection_matrix(&scene.camera, scene.image.width, scene.image.height);
    let c = proj * view * DVec4::from((p, 1.0));
    assert!(c.w > scene.camera.near);
    let (w, h) = (f64::from(scene.image.width), f64::from(scene.image.height));
    crate::raster::Point {
        x: crate::raster::snap((c.x / c.w + 1.0) * 0.5 * w),
        y: crate::raster::snap((1.0 - c.y / c.w) * 0.5 * h),
    }
}

/// Per pixel, how many front-facing and back-facing triangles of object 0
/// the renderer's scan conversion covers it with.
fn coverage(scene: &Scene, mesh: &Mesh) -> (Vec<u32>, Vec<u32>) {
    let (w, h) = (scene.image.width as i32, scene.image.height as i32);
    let m = scene.objects[0].model_matrix();
    let (mut front, mut back) = (vec![0u32; (w * h) as usize], vec![0u32; (w * h) as usize]);
    for t in &mesh.triangles {
        let s = t.map(|i| screen(scene, m.transform_point3(mesh.positions[i as usize])));
        let area = i64::from(s[1].x - s[0].x) * i64::from(s[2].y - s[0].y)
            - i64::from(s[2].x - s[0].x) * i64::from(s[1].y - s[0].y);
        // y points down: a counter-clockwise (front) triangle has area < 0.
        let buf = if area < 0 { &mut front } else { &mut back };
        crate::raster::fill_polygon(&s, (0, h), w, |y, a, b| {
            for x in a..b {
                buf[(y * w + x) as usize] += 1;
            }
        });
    }
    (front, back)
}

#[test]
fn adaptive_meshes_have_no_cracks() {
    // A closed surface: the ray through every pixel centre enters it as
    // often as it leaves it, so front and back coverage agree at every
    // pixel; a crack (or an overlap) would break that where it lies.
    for (shape, eye) in [
        (sphere(8, 4).adaptive(0.3), DVec3::new(0.3, 1.9, 3.1)),
        (torus(8, 4).adaptive(0.3), DVec3::new(0.0, 2.2, 2.6)),
        (
            Shape::Cylinder {
                radius: 0.8,
                height: 1.5,
                segments: 8,
            }
            .adaptive(0.3),
            DVec3::new(0.5, 2.0, 3.0),
        ),
    ] {
        let scene = scene_of(shape, eye, DVec3::new(10.0, 25.0, 0.0));
        let mesh = object_mesh(&scene, 0);
        let (front, back) = coverage(&scene, &mesh);
        assert_eq!(front, back, "{:?}", scene.objects[0].shape);
        let covered = front.iter().filter(|&&c| c > 0).count();
        assert!(covered > 5000, "{covered}");
        // Convex: the sphere's and cylinder's silhouette interiors are
        // covered exactly once by front faces.
        if !matches!(&scene.objects[0].shape, Shape::Adaptive(a) if matches!(*a.surface, Shape::Torus { .. }))
        {
            assert!(front.iter().all(|&c| c <= 1));
        }
    }
}

/// Every directed edge (by index) once, with its reverse.
fn watertight(m: &Mesh) -> bool {
    let mut edges = BTreeMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    edges
        .iter()
        .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
}

#[test]
fn adaptive_seams_share_vertices_and_back_stays_coarse() {
    let scene = scene_of(
        sphere(8, 4).adaptive(0.25),
        DVec3::new(0.0, 0.0, 3.0),
        DVec3::ZERO,
    );
    let mesh = object_mesh(&scene, 0);
    assert!(watertight(&mesh));
    // One vertex per pole.
    let poles = mesh
        .positions
        .iter()
        .filter(|p| p.x == 0.0 && p.z == 0.0)
        .count();
    assert_eq!(poles, 2);
    // Seen from +Z, the front half holds most of the triangles.
    let centroid_z = |t: &[u32; 3]| t.iter().map(|&i| mesh.positions[i as usize].z).sum::<f64>();
    let front = mesh
        .triangles
        .iter()
        .filter(|t| centroid_z(t) > 0.0)
        .count();
    assert!(
        front > 4 * (mesh.triangles.len() - front),
        "{front} of {}",
        mesh.triangles.len()
    );
    // Two-sided: both halves refined alike.
    let mut two = scene.clone();
    two.objects[0].two_sided = true;
    let mesh2 = object_mesh(&two, 0);
    let front2 = mesh2
        .triangles
        .iter()
        .filter(|t| {
            t.iter()
                .map(|&i| mesh2.positions[i as usize].z)
                .sum::<f64>()
                > 0.0
        })
        .count();
    assert!(mesh2.triangles.len() > mesh.triangles.len() * 3 / 2);
    assert!(front2 * 3 < mesh2.triangles.len() * 2);
    let t = scene_of(
        torus(8, 4).adaptive(0.4),
        DVec3::new(0.0, 1.0, 3.0),
        DVec3::ZERO,
    );
    assert!(watertight(&object_mesh(&t, 0)));
}

#[test]
fn adaptive_output_is_the_same_every_time() {
    // (Identical renders for 1 and 2 threads: tests/triangulate.rs.)
    let scene = scene_of(
        torus(8, 4).adaptive(0.5),
        DVec3::new(0.0, 1.5, 3.0),
        DVec3::ZERO,
    );
    let a = object_mesh(&scene, 0);
    let b = object_mesh(&scene.clone(), 0);
    assert_eq!(a, b);
    assert!(a.triangles.len() > 500);
}

#[test]
fn a_shadow_casting_light_behind_or_transparency_refines_the_back() {
    let eye = DVec3::new(0.0, 0.0, 3.0);
    let plain = scene_of(sphere(8, 4).adaptive(0.5), eye, DVec3::ZERO);
    let mut lit = plain.clone();
    lit.lights = vec![Light::point(DVec3::new(0.0, 0.0, -4.0)).with_shadows()];
    let mut glass = plain.clone();
    glass.materials[0].kt = 0.5;
    let (a, b) = (object_mesh(&plain, 0), object_mesh(&lit, 0));
    // Transparent: the far side shows through, so it is refined too.
    let c = object_mesh(&glass, 0);
    assert!(
        c.triangles.len() > a.triangles.len() * 3 / 2,
        "{} {}",
        a.triangles.len(),
        c.triangles.len()
    );
    assert!(
        b.triangles.len() > a.triangles.len() * 3 / 2,
        "{} {}",
        a.triangles.len(),
        b.triangles.len()
    );
}

/// V − E + F with vertices merged by position.
fn euler(m: &Mesh) -> i64 {
    let key = |i: u32| m.positions[i as usize].to_array().map(f64::to_bits);
    let mut vertices = std::collections::BTreeSet::new();
    let mut edges = std::collections::BTreeSet::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (key(t[k]), key(t[(k + 1) % 3]));
            vertices.insert(a);
            edges.insert(if a < b { (a, b) } else { (b, a) });
        }
    }
    vertices.len() as i64 - edges.len() as i64 + m.triangles.len() as i64
}

/// Every directed edge by position once, with its reverse: closed.
fn closed_by_position(m: &Mesh) -> bool {
    let key = |i: u32| m.positions[i as usize].to_array().map(f64::to_bits);
    let mut edges = BTreeMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *edges.entry((key(t[k]), key(t[(k + 1) % 3]))).or_insert(0) += 1;
        }
    }
    edges
        .iter()
        .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
}

/// Scattered samples of a bumpy height field (a fixed xorshift).
fn terrain_points(n: usize) -> Vec<DVec3> {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let (x, z) = (next() * 4.0 - 2.0, next() * 4.0 - 2.0);
            DVec3::new(x, 0.3 * libm::sin(2.0 * x) * libm::cos(1.5 * z), z)
        })
        .collect()
}

#[test]
fn terrain_is_the_delaunay_disc_of_its_points() {
    let points = terrain_points(300);
    let mut s = scene_of(
        Shape::Terrain {
            points: points.clone(),
        },
        DVec3::new(0.0, 3.0, 4.0),
        DVec3::ZERO,
    );
    let m = object_mesh(&s, 0);
    assert_eq!(m.positions, points);
    assert_eq!(m.validate(), Ok(()));
    // Every point is a vertex of some triangle.
    let mut used = vec![false; points.len()];
    for t in &m.triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    assert!(used.iter().all(|&u| u));
    // A disc: V − E + F = 1.
    assert_eq!(euler(&m), 1);
    // Facing +Y, normals up.
    for t in &m.triangles {
        let p = t.map(|i| m.positions[i as usize]);
        assert!((p[1] - p[0]).cross(p[2] - p[0]).y > 0.0);
    }
    assert!(m
        .normals
        .iter()
        .all(|n| n.y > 0.0 && (n.length() - 1.0).abs() < 1e-12));
    // Delaunay: no point strictly inside any triangle's circumcircle in
    // x–z (every 7th triangle against every point).
    for t in m.triangles.iter().step_by(7) {
        let [a, b, c] =
            t.map(|i| glam::DVec2::new(m.positions[i as usize].x, m.positions[i as usize].z));
        let d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
        let centre = glam::DVec2::new(
            (a.length_squared() * (b.y - c.y)
                + b.length_squared() * (c.y - a.y)
                + c.length_squared() * (a.y - b.y))
                / d,
            (a.length_squared() * (c.x - b.x)
                + b.length_squared() * (a.x - c.x)
                + c.length_squared() * (b.x - a.x))
                / d,
        );
        let r2 = centre.distance_squared(a);
        for p in &points {
            let q = glam::DVec2::new(p.x, p.z);
            assert!(q.distance_squared(centre) >= r2 * (1.0 - 1e-9), "{t:?}");
        }
    }
    // The same mesh every time, whatever the camera.
    s.camera.eye = DVec3::new(5.0, 1.0, 0.0);
    assert_eq!(object_mesh(&s, 0), m);
}

/// Twice the signed area of a ring in the XZ plane seen from +Y.
fn area_xz(ring: &[DVec3]) -> f64 {
    (0..ring.len())
        .map(|k| {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            a.x * (-b.z) - b.x * (-a.z)
        })
        .sum::<f64>()
        / 2.0
}

fn square(c: (f64, f64), r: f64, y: f64) -> Vec<DVec3> {
    vec![
        DVec3::new(c.0 - r, y, c.1 + r),
        DVec3::new(c.0 + r, y, c.1 + r),
        DVec3::new(c.0 + r, y, c.1 - r),
        DVec3::new(c.0 - r, y, c.1 - r),
    ]
}

#[test]
fn polygon_with_holes_leaves_them_open() {
    // An outer octagon-ish ring (counter-clockwise from +Y) and two holes,
    // one given each way round.
    let outer: Vec<DVec3> = (0..12)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 12.0;
            DVec3::new(2.0 * libm::cos(a), 0.5, -2.0 * libm::sin(a))
        })
        .collect();
    let mut hole_b = square((0.6, 0.1), 0.3, 0.5);
    hole_b.reverse();
    let holes = vec![square((-0.7, 0.0), 0.4, 0.5), hole_b];
    let shape = Shape::Polygon {
        outer: outer.clone(),
        holes: holes.clone(),
        extrude: None,
    };
    let s = scene_of(shape, DVec3::new(0.0, 4.0, 2.0), DVec3::ZERO);
    s.validate().unwrap();
    let m = object_mesh(&s, 0);
    let mut total = 0.0;
    for t in &m.triangles {
        let p = t.map(|i| m.positions[i as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        assert!(n.y > 0.0 && n.x.abs() < 1e-12 && n.z.abs() < 1e-12);
        total += n.length() / 2.0;
        let c = (p[0] + p[1] + p[2]) / 3.0;
        for h in &holes {
            let flat: Vec<glam::DVec2> = h.iter().map(|q| glam::DVec2::new(q.x, q.z)).collect();
            assert!(
                !crate::scene::rules::inside_ring(glam::DVec2::new(c.x, c.z), &flat),
                "{t:?} in a hole"
            );
        }
    }
    let expected = area_xz(&outer) - holes.iter().map(|h| area_xz(h).abs()).sum::<f64>();
    assert!((total - expected).abs() < 1e-12, "{total} vs {expected}");
    assert!(m.normals.iter().all(|&n| n == DVec3::Y));
}

#[test]
fn extruded_polygons_are_closed_solids() {
    // An "L" (genus 0) and a washer (genus 1).
    let l = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(2.0, 0.5, 0.0),
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::new(0.5, 2.0, 0.0),
        DVec3::new(0.0, 2.0, 0.0),
    ];
    let ring = |r: f64| -> Vec<DVec3> {
        (0..16)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 16.0;
                DVec3::new(r * libm::cos(a), r * libm::sin(a), 0.0)
            })
            .collect()
    };
    for (outer, holes, chi) in [(l, vec![], 2), (ring(1.0), vec![ring(0.5)], 0)] {
        let shape = Shape::Polygon {
            outer,
            holes,
            extrude: Some(0.3),
        };
        let s = scene_of(shape, DVec3::new(1.0, 1.0, 4.0), DVec3::ZERO);
        let m = object_mesh(&s, 0);
        assert_eq!(m.validate(), Ok(()));
        assert!(closed_by_position(&m));
        assert_eq!(euler(&m), chi);
        // Front normal +Z (the rings run counter-clockwise seen from +Z):
        // the top is at z = 0.3, facing +Z.
        let top = m
            .triangles
            .iter()
            .filter(|t| t.iter().all(|&i| m.positions[i as usize].z == 0.3));
        for t in top {
            let p = t.map(|i| m.positions[i as usize]);
            assert!((p[1] - p[0]).cross(p[2] - p[0]).z > 0.0);
        }
        // Rendered, its coverage is closed too.
        let (front, back) = coverage(&s, &m);
        assert_eq!(front, back);
    }
}
