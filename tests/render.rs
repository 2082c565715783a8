//! Whole-pipeline tests through the library: scenes built in code, checked
//! against values computed independently here (ray casts, barycentrics, the
//! reference numbers of the illumination model), plus determinism across
//! thread counts and extreme inputs.

use std::sync::Arc;

use glam::DVec3;
use scanline::{
    Camera, Frame, ImageSettings, Interpolation, Light, LightKind, Material, Mesh, Object,
    RenderSettings, Scene, Shading, Shape,
};

const SHADINGS: [Shading; 3] = [Shading::Flat, Shading::Gouraud, Shading::Phong];
const INTERPOLATIONS: [Interpolation; 2] = [Interpolation::Perspective, Interpolation::Screen];

// ---------------------------------------------------------------------------
// Helpers

/// A scene with one material and no objects or lights: the camera at the
/// origin looking down −Z.
fn empty_scene(width: u32, height: u32, material: Material) -> Scene {
    Scene {
        image: ImageSettings {
            width,
            height,
            background: DVec3::ZERO,
        },
        camera: Camera {
            eye: DVec3::ZERO,
            target: DVec3::NEG_Z,
            up: DVec3::Y,
            fov_y: 60.0,
            near: 0.1,
            far: 100.0,
        },
        render: RenderSettings {
            shading: Shading::Gouraud,
            interpolation: Interpolation::Perspective,
            threads: 1,
            medium_ior: 1.0,
            supersample: 1,
        },
        ambient: DVec3::ZERO,
        lights: Vec::new(),
        materials: vec![material],
        objects: Vec::new(),
        check: Default::default(),
        display: Default::default(),
        overlay: Default::default(),
    }
}

fn diffuse(kd: DVec3) -> Material {
    Material {
        kd,
        ..Material::new("diffuse")
    }
}

fn directional(direction: DVec3, intensity: f64) -> Light {
    Light {
        kind: LightKind::Directional { direction },
        intensity: DVec3::splat(intensity),
        attenuation: [1.0, 0.0, 0.0],
        shadow: Default::default(),
    }
}

fn point(position: DVec3, intensity: f64, attenuation: [f64; 3]) -> Light {
    Light {
        kind: LightKind::Point { position },
        intensity: DVec3::splat(intensity),
        attenuation,
        shadow: Default::default(),
    }
}

fn mesh_object(mesh: Mesh) -> Object {
    Object::new(Shape::Mesh(Arc::new(mesh)), 0)
}

fn render(scene: &Scene) -> Frame {
    scanline::render(scene).expect("the scene renders")
}

fn pixel(frame: &Frame, x: u32, y: u32) -> [f32; 3] {
    frame.color[(y * frame.width + x) as usize]
}

fn depth(frame: &Frame, x: u32, y: u32) -> f32 {
    frame.depth[(y * frame.width + x) as usize]
}

/// Every colour channel finite and in [0, 1], every depth finite and ≥ 0.
fn assert_sane(frame: &Frame, what: &str) {
    assert_eq!(
        frame.color.len(),
        (frame.width * frame.height) as usize,
        "{what}"
    );
    assert_eq!(frame.depth.len(), frame.color.len(), "{what}");
    for (i, c) in frame.color.iter().enumerate() {
        assert!(
            c.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
            "{what}: pixel {i} has colour {c:?}"
        );
    }
    for (i, d) in frame.depth.iter().enumerate() {
        assert!(
            d.is_finite() && *d >= 0.0,
            "{what}: pixel {i} has depth {d}"
        );
    }
}

/// The number of pixels something was drawn into.
fn drawn(frame: &Frame) -> usize {
    frame.depth.iter().filter(|d| **d > 0.0).count()
}

/// Renders `scene` with every shading method and interpolation mode, and
/// checks each frame with [`assert_sane`]. Returns the frames.
fn render_all_modes(scene: &Scene, what: &str) -> Vec<(Shading, Interpolation, Frame)> {
    let mut frames = Vec::new();
    for shading in SHADINGS {
        for interpolation in INTERPOLATIONS {
            let mut s = scene.clone();
            s.render.shading = shading;
            s.render.interpolation = interpolation;
            let frame = render(&s);
            assert_sane(&frame, &format!("{what} ({shading:?}, {interpolation:?})"));
            frames.push((shading, interpolation, frame));
        }
    }
    frames
}

/// The camera's view ray through the point (sx, sy) of the image, in
/// pixels from the top left (a pixel's centre is at +0.5): the same
/// look-at basis and projection as the renderer's, built independently.
fn ray(scene: &Scene, sx: f64, sy: f64) -> DVec3 {
    let c = &scene.camera;
    let f = (c.target - c.eye).normalize();
    let s = f.cross(c.up).normalize();
    let u = s.cross(f);
    let (w, h) = (f64::from(scene.image.width), f64::from(scene.image.height));
    let t = (c.fov_y.to_radians() / 2.0).tan();
    let x = sx / (w / 2.0) - 1.0;
    let y = 1.0 - sy / (h / 2.0);
    (f + s * (x * t * w / h) + u * (y * t)).normalize()
}

/// Where the ray from the eye through (sx, sy) meets the plane y = `y0`,
/// if it does in front of the eye.
fn hit_plane_y(scene: &Scene, sx: f64, sy: f64, y0: f64) -> Option<DVec3> {
    let d = ray(scene, sx, sy);
    let e = scene.camera.eye;
    let t = (y0 - e.y) / d.y;
    (t.is_finite() && t > 0.0).then(|| e + d * t)
}

/// Barycentric coordinates of `p` in triangle `abc`, in the XZ plane.
fn barycentric_xz(p: DVec3, [a, b, c]: [DVec3; 3]) -> [f64; 3] {
    let det = (b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z);
    let l1 = ((p.x - a.x) * (c.z - a.z) - (c.x - a.x) * (p.z - a.z)) / det;
    let l2 = ((b.x - a.x) * (p.z - a.z) - (p.x - a.x) * (b.z - a.z)) / det;
    [1.0 - l1 - l2, l1, l2]
}

/// Barycentric coordinates of 2D point `p` in 2D triangle `abc`.
fn barycentric_2d(p: (f64, f64), [a, b, c]: [(f64, f64); 3]) -> [f64; 3] {
    let det = (b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1);
    let l1 = ((p.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (p.1 - a.1)) / det;
    let l2 = ((b.0 - a.0) * (p.1 - a.1) - (p.0 - a.0) * (b.1 - a.1)) / det;
    [1.0 - l1 - l2, l1, l2]
}

/// Where a world point lands on the image, in pixels (camera at the origin
/// looking down −Z with +Y up, as in [`empty_scene`]).
fn project(scene: &Scene, p: DVec3) -> (f64, f64) {
    assert_eq!(scene.camera.eye, DVec3::ZERO);
    assert_eq!(scene.camera.target, DVec3::NEG_Z);
    assert_eq!(scene.camera.up, DVec3::Y);
    let (w, h) = (f64::from(scene.image.width), f64::from(scene.image.height));
    let t = (scene.camera.fov_y.to_radians() / 2.0).tan();
    let (x, y) = (p.x / -p.z / (t * w / h), p.y / -p.z / t);
    ((x + 1.0) * w / 2.0, (1.0 - y) * h / 2.0)
}

// ---------------------------------------------------------------------------
// Perspective-correct interpolation against computed values

/// A quad on the floor y = −1 receding from z = −1.5 to z = −20, with a
/// different vertex normal at each corner so that Gouraud's vertex colours
/// are kd·cos θ_i under a light from straight above.
struct Floor {
    scene: Scene,
    positions: [DVec3; 4],
    triangles: [[usize; 3]; 2],
    /// Gouraud vertex colours (kd·N·L), per vertex.
    colors: [DVec3; 4],
}

fn floor_scene() -> Floor {
    let kd = DVec3::new(1.0, 0.9, 0.7);
    let mut scene = empty_scene(96, 72, diffuse(kd));
    scene.lights.push(directional(DVec3::NEG_Y, 1.0));
    // Far-left, near-left, near-right, far-right: the plane primitive's
    // order, front face +Y.
    let positions = [
        DVec3::new(-3.0, -1.0, -20.0),
        DVec3::new(-3.0, -1.0, -1.5),
        DVec3::new(3.0, -1.0, -1.5),
        DVec3::new(3.0, -1.0, -20.0),
    ];
    let cosines = [1.0, 0.15, 0.55, 0.9];
    // Tilt each normal away from +Y (in different directions) by acos(c).
    let tilts = [DVec3::X, DVec3::Z, DVec3::NEG_X, DVec3::NEG_Z];
    let normals: Vec<DVec3> = cosines
        .iter()
        .zip(tilts)
        .map(|(&c, t): (&f64, DVec3)| DVec3::Y * c + t * (1.0 - c * c).sqrt())
        .collect();
    let triangles = [[0, 1, 2], [0, 2, 3]];
    let mesh = Mesh {
        positions: positions.to_vec(),
        normals,
        triangles: triangles.map(|t| t.map(|i| i as u32)).to_vec(),
    };
    scene.objects.push(mesh_object(mesh));
    Floor {
        scene,
        positions,
        triangles,
        colors: cosines.map(|c| kd * c),
    }
}

/// The colour at pixel (x, y) expected from both interpolation modes, and
/// the world point the pixel centre sees; `None` for pixels not safely
/// inside the quad.
fn floor_expected(floor: &Floor, x: u32, y: u32) -> Option<(DVec3, DVec3, DVec3)> {
    let (sx, sy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
    let p = hit_plane_y(&floor.scene, sx, sy, -1.0)?;
    // Safely inside the quad: away from its outer edges.
    if !(p.x.abs() < 2.9 && p.z > -19.5 && p.z < -1.6) {
        return None;
    }
    for tri in floor.triangles {
        let world = tri.map(|i| floor.positions[i]);
        let l = barycentric_xz(p, world);
        if l.iter().all(|v| *v >= -1e-12) {
            let perspective: DVec3 = (0..3).map(|k| floor.colors[tri[k]] * l[k]).sum();
            let screen_pts = world.map(|v| project(&floor.scene, v));
            let m = barycentric_2d((sx, sy), screen_pts);
            let screen: DVec3 = (0..3).map(|k| floor.colors[tri[k]] * m[k]).sum();
            return Some((p, perspective, screen));
        }
    }
    None
}

fn max_channel_error(c: [f32; 3], expected: DVec3) -> f64 {
    (0..3)
        .map(|k| (f64::from(c[k]) - expected[k]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn perspective_correct_gouraud_matches_world_space_barycentrics() {
    let floor = floor_scene();
    let frame = render(&floor.scene);
    let mut screen_scene = floor.scene.clone();
    screen_scene.render.interpolation = Interpolation::Screen;
    let screen_frame = render(&screen_scene);
    assert_sane(&frame, "perspective");
    assert_sane(&screen_frame, "screen");

    let (mut checked, mut worst, mut worst_screen) = (0, 0.0f64, 0.0f64);
    // The pixel where the two modes should differ most.
    let mut most_different: Option<(u32, u32, f64)> = None;
    for y in 0..floor.scene.image.height {
        for x in 0..floor.scene.image.width {
            let Some((p, perspective, screen)) = floor_expected(&floor, x, y) else {
                continue;
            };
            checked += 1;
            let e = max_channel_error(pixel(&frame, x, y), perspective);
            assert!(
                e < 1.0 / 255.0,
                "pixel ({x}, {y}): {:?}, expected {perspective} (error {e})",
                pixel(&frame, x, y)
            );
            worst = worst.max(e);
            let es = max_channel_error(pixel(&screen_frame, x, y), screen);
            assert!(
                es < 1.0 / 255.0,
                "screen mode, pixel ({x}, {y}): {:?}, expected {screen} (error {es})",
                pixel(&screen_frame, x, y)
            );
            worst_screen = worst_screen.max(es);
            // Depth is 1/w, w the distance along the view axis (−z here);
            // 1/w is interpolated from vertices snapped to 1/256 pixel, so
            // near the horizon (where 1/w → 0) it is off by a little more.
            let q = f64::from(depth(&frame, x, y));
            assert!(
                ((q * -p.z) - 1.0).abs() < 1e-3,
                "pixel ({x}, {y}): depth {q}, w {}",
                -p.z
            );
            let gap = (perspective - screen).abs().max_element();
            if most_different.is_none_or(|(_, _, g)| gap > g) {
                most_different = Some((x, y, gap));
            }
        }
    }
    assert!(checked > 1000, "only {checked} pixels checked");
    eprintln!("{checked} pixels; worst error perspective {worst:.2e}, screen {worst_screen:.2e}");

    // At the chosen pixel the classic screen-linear mode is measurably
    // wrong, and the renderer's two modes differ there by as much.
    let (x, y, gap) = most_different.unwrap();
    eprintln!("largest analytic gap {gap:.3} at ({x}, {y})");
    assert!(
        gap > 0.1,
        "the modes should differ at ({x}, {y}), analytic gap {gap}"
    );
    let (_, perspective, _) = floor_expected(&floor, x, y).unwrap();
    let rendered_gap = max_channel_error(pixel(&screen_frame, x, y), perspective);
    assert!(
        rendered_gap > 0.1,
        "screen mode at ({x}, {y}) is {:?}, perspective-correct {perspective}",
        pixel(&screen_frame, x, y)
    );
}

#[test]
fn phong_positions_are_perspective_correct() {
    // Phong interpolates world positions: a point light close above the
    // floor gives a colour that depends on the position, so a wrongly
    // interpolated position shows. Normals are all +Y here (the plane
    // primitive), so the expected colour is exact for the hit point.
    let mut scene = empty_scene(96, 72, diffuse(DVec3::ONE));
    let light = DVec3::new(0.5, -0.5, -4.0);
    scene.lights.push(point(light, 1.0, [1.0, 0.0, 0.0]));
    scene.render.shading = Shading::Phong;
    let mut plane = Object::new(Shape::Plane { size: [6.0, 18.5] }, 0);
    plane.translate = DVec3::new(0.0, -1.0, -10.75);
    scene.objects.push(plane);
    let frame = render(&scene);
    assert_sane(&frame, "phong floor");
    let mut checked = 0;
    for y in 0..scene.image.height {
        for x in 0..scene.image.width {
            let Some(p) = hit_plane_y(&scene, f64::from(x) + 0.5, f64::from(y) + 0.5, -1.0) else {
                continue;
            };
            if !(p.x.abs() < 2.9 && p.z > -19.5 && p.z < -1.6) {
                continue;
            }
            checked += 1;
            let l = light - p;
            let expected = (l.y / l.length()).max(0.0);
            let e = max_channel_error(pixel(&frame, x, y), DVec3::splat(expected));
            assert!(
                e < 1.0 / 255.0,
                "pixel ({x}, {y}) {:?}, expected {expected}",
                pixel(&frame, x, y)
            );
        }
    }
    assert!(checked > 1000, "only {checked} pixels checked");
}

// ---------------------------------------------------------------------------
// Clipping

/// Whether the ray through (sx, sy) meets the floor triangle `tri` at a
/// point in front of the near plane.
fn sees_triangle(scene: &Scene, tri: [DVec3; 3], sx: f64, sy: f64) -> bool {
    let Some(p) = hit_plane_y(scene, sx, sy, tri[0].y) else {
        return false;
    };
    let w = (p - scene.camera.eye).dot((scene.camera.target - scene.camera.eye).normalize());
    w >= scene.camera.near
        && w <= scene.camera.far
        && barycentric_xz(p, tri).iter().all(|v| *v >= 0.0)
}

#[test]
fn triangle_crossing_the_near_plane_is_clipped_exactly() {
    // A floor triangle with one vertex behind the eye: the part in front of
    // the near plane is drawn, nothing else (a naive divide would flip the
    // vertex behind the eye to the other side of the image).
    let mut scene = empty_scene(64, 48, diffuse(DVec3::splat(0.8)));
    scene.ambient = DVec3::splat(0.2);
    scene.materials[0].ka = DVec3::ONE;
    scene
        .lights
        .push(directional(DVec3::new(0.3, -1.0, 0.2), 1.0));
    let tri = [
        DVec3::new(-2.0, -1.0, -3.0),
        DVec3::new(0.5, -1.0, 2.0),
        DVec3::new(2.0, -1.0, -3.0),
    ];
    let mesh = Mesh::with_computed_normals(tri.to_vec(), vec![[0, 1, 2]]);
    assert!(mesh.normals[0].y > 0.99, "front face up");
    scene.objects.push(mesh_object(mesh));
    for (shading, interpolation, frame) in render_all_modes(&scene, "near-crossing triangle") {
        let mut inside = 0;
        for y in 0..scene.image.height {
            for x in 0..scene.image.width {
                let (cx, cy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                // Classify by the centre and a ring around it, so that pixels
                // whose centre is within snapping distance of an edge are
                // left out.
                let samples: Vec<bool> = std::iter::once((0.0, 0.0))
                    .chain((0..8).map(|k| {
                        let a = f64::from(k) * std::f64::consts::FRAC_PI_4;
                        (0.02 * a.cos(), 0.02 * a.sin())
                    }))
                    .map(|(dx, dy)| sees_triangle(&scene, tri, cx + dx, cy + dy))
                    .collect();
                let is_drawn = depth(&frame, x, y) > 0.0;
                if samples.iter().all(|s| *s) {
                    inside += 1;
                    assert!(
                        is_drawn,
                        "{shading:?}/{interpolation:?}: ({x}, {y}) should be drawn"
                    );
                } else if samples.iter().all(|s| !*s) {
                    assert!(
                        !is_drawn,
                        "{shading:?}/{interpolation:?}: ({x}, {y}) should not be drawn"
                    );
                }
            }
        }
        assert!(inside > 300, "{inside} pixels inside");
        // The lit colour is the same everywhere on this flat triangle.
        let l = -DVec3::new(0.3, -1.0, 0.2).normalize();
        let expected = 0.2 + 0.8 * l.y;
        let c = pixel(&frame, 32, 47);
        assert!(
            max_channel_error(c, DVec3::splat(expected)) < 1.0 / 255.0,
            "{shading:?}/{interpolation:?}: {c:?}, expected {expected}"
        );
    }
}

#[test]
fn triangle_wholly_behind_the_eye_draws_nothing() {
    let mut scene = empty_scene(64, 48, diffuse(DVec3::splat(0.8)));
    scene.image.background = DVec3::new(0.1, 0.2, 0.3);
    scene.lights.push(directional(DVec3::NEG_ONE, 1.0));
    // Behind the eye (z > 0), inside the mirrored view cone: dividing by a
    // negative w would put it on screen.
    let behind = Mesh::with_computed_normals(
        vec![
            DVec3::new(-1.0, -1.0, 2.0),
            DVec3::new(1.0, -1.0, 2.0),
            DVec3::new(0.0, 1.0, 2.0),
        ],
        vec![[0, 1, 2], [0, 2, 1]],
    );
    let mut object = mesh_object(behind);
    object.two_sided = true;
    scene.objects.push(object);
    // And one touching the eye: a vertex exactly at it (w = 0), the others
    // behind it.
    let touching = Mesh::with_computed_normals(
        vec![
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
        ],
        vec![[0, 1, 2], [0, 2, 1]],
    );
    scene.objects.push(mesh_object(touching));
    let background = scene.image.background.as_vec3().to_array();
    for (shading, interpolation, frame) in render_all_modes(&scene, "behind the eye") {
        assert_eq!(frame.stats.fragments, 0, "{shading:?}/{interpolation:?}");
        assert_eq!(drawn(&frame), 0, "{shading:?}/{interpolation:?}");
        assert!(
            frame.color.iter().all(|c| *c == background),
            "{shading:?}/{interpolation:?}"
        );
    }
}

#[test]
fn degenerate_clip_cases_are_finite() {
    let mut scene = empty_scene(48, 36, diffuse(DVec3::splat(0.7)));
    scene.materials[0].ks = DVec3::splat(0.5);
    scene.materials[0].shininess = 20.0;
    scene
        .lights
        .push(point(DVec3::new(0.0, 2.0, -1.0), 1.0, [1.0, 0.0, 0.1]));
    let near = scene.camera.near;
    let meshes = [
        // A vertex exactly on the near plane, one exactly at the eye.
        vec![
            DVec3::new(-1.0, -1.0, -near),
            DVec3::ZERO,
            DVec3::new(1.0, -1.0, -3.0),
        ],
        // Huge, crossing the eye plane far to both sides.
        vec![
            DVec3::new(-1e6, -1.0, -1e6),
            DVec3::new(0.0, -1.0, 1e6),
            DVec3::new(1e6, -1.0, -1e6),
        ],
        // Beyond the far plane on one side, behind the eye on the other.
        vec![
            DVec3::new(-1.0, -0.5, -500.0),
            DVec3::new(0.0, -0.5, 5.0),
            DVec3::new(1.0, -0.5, -500.0),
        ],
        // Crossing the guard band sideways.
        vec![
            DVec3::new(-1e9, 0.2, -2.0),
            DVec3::new(1e9, 0.1, -2.0),
            DVec3::new(0.0, -1.0, -2.0),
        ],
    ];
    for (i, positions) in meshes.into_iter().enumerate() {
        let mut s = scene.clone();
        let mut object = mesh_object(Mesh::with_computed_normals(positions, vec![[0, 1, 2]]));
        object.two_sided = true;
        s.objects.push(object);
        render_all_modes(&s, &format!("clip case {i}"));
    }
}

// ---------------------------------------------------------------------------
// The reference numbers (shared/reference/illumination.md) through a render

/// A 33×33 image looking straight down at a plane facing +Y: the centre
/// pixel's centre is exactly on the view axis and sees the origin.
fn looking_down(material: Material, lights: Vec<Light>) -> Scene {
    let mut scene = empty_scene(33, 33, material);
    scene.camera.eye = DVec3::new(0.0, 5.0, 0.0);
    scene.camera.target = DVec3::ZERO;
    scene.camera.up = DVec3::NEG_Z;
    scene.camera.fov_y = 40.0;
    scene.lights = lights;
    scene
        .objects
        .push(Object::new(Shape::Plane { size: [4.0, 4.0] }, 0));
    scene
}

/// The centre pixel of `scene` in every listed shading method: its linear
/// value (all channels equal) within 1e-6 of `expected` and its byte
/// `byte`.
fn assert_centre(scene: &Scene, shadings: &[Shading], expected: f64, byte: u8, what: &str) {
    for &shading in shadings {
        let mut s = scene.clone();
        s.render.shading = shading;
        let frame = render(&s);
        assert_sane(&frame, what);
        let c = pixel(&frame, 16, 16);
        for v in c {
            assert!(
                (f64::from(v) - expected).abs() < 1e-6,
                "{what}, {shading:?}: {c:?}, expected {expected}"
            );
        }
        let img = frame.to_rgb8();
        assert_eq!(img.get_pixel(16, 16).0, [byte; 3], "{what}, {shading:?}");
    }
}

#[test]
fn lambert_at_normal_incidence_is_0_8() {
    let scene = looking_down(
        diffuse(DVec3::splat(0.8)),
        vec![directional(DVec3::NEG_Y, 1.0)],
    );
    assert_centre(&scene, &SHADINGS, 0.8, 204, "Lambert, N·L = 1");
    // Flat: the whole plane has that one colour.
    let mut s = scene.clone();
    s.render.shading = Shading::Flat;
    let frame = render(&s);
    let lit: Vec<_> = frame
        .color
        .iter()
        .zip(&frame.depth)
        .filter(|(_, d)| **d > 0.0)
        .collect();
    assert!(lit.len() > 500);
    assert!(lit.iter().all(|(c, _)| **c == [0.8f32; 3]));
}

#[test]
fn lambert_at_sixty_degrees_is_0_4() {
    let (s, c) = (60f64.to_radians().sin(), 60f64.to_radians().cos());
    // Travelling down and sideways at 60° from the normal.
    let light = directional(-DVec3::new(s, c, 0.0), 1.0);
    let scene = looking_down(diffuse(DVec3::splat(0.8)), vec![light]);
    assert_centre(&scene, &SHADINGS, 0.4, 102, "Lambert, 60°");
}

#[test]
fn attenuation_at_distance_3_is_0_1() {
    // f(3) = 1/(1 + 3²) = 0.1, straight above the centre: I = kd·f = 0.1.
    let light = point(DVec3::new(0.0, 3.0, 0.0), 1.0, [1.0, 0.0, 1.0]);
    let scene = looking_down(diffuse(DVec3::ONE), vec![light]);
    // Phong evaluates the model at the pixel's own point (the origin).
    assert_centre(&scene, &[Shading::Phong], 0.1, 26, "f(3)");
    // f(0.5) with a0 = a1 = 0, a2 = 1 is min(1, 4) = 1.
    let light = point(DVec3::new(0.0, 0.5, 0.0), 1.0, [0.0, 0.0, 1.0]);
    let scene = looking_down(diffuse(DVec3::splat(0.8)), vec![light]);
    assert_centre(&scene, &[Shading::Phong], 0.8, 204, "f(0.5)");
}

#[test]
fn specular_with_n_equal_h_is_ks_for_any_exponent() {
    // The eye straight above the centre, the light from straight above:
    // L = V = N there, so H = N and the term is ks·I_L whatever s is.
    for s in [0.0, 1.0, 7.0, 48.0, 1000.0] {
        let mut m = Material::new("shiny");
        m.ks = DVec3::splat(0.5);
        m.shininess = s;
        let scene = looking_down(m, vec![directional(DVec3::NEG_Y, 1.0)]);
        assert_centre(
            &scene,
            &[Shading::Phong],
            0.5,
            128,
            &format!("specular, s = {s}"),
        );
    }
}

#[test]
fn ambient_only() {
    let mut m = Material::new("matte");
    m.ka = DVec3::splat(0.5);
    let mut scene = looking_down(m, Vec::new());
    scene.ambient = DVec3::splat(0.4);
    assert_centre(&scene, &SHADINGS, 0.2, 51, "ka·Ia");
}

// ---------------------------------------------------------------------------
// Determinism

fn color_bits(frame: &Frame) -> Vec<[u32; 3]> {
    frame.color.iter().map(|c| c.map(f32::to_bits)).collect()
}

fn depth_bits(frame: &Frame) -> Vec<u32> {
    frame.depth.iter().map(|d| d.to_bits()).collect()
}

#[test]
fn default_scene_is_identical_for_every_thread_count() {
    let base = Scene::default_scene();
    for (shading, interpolation) in [
        (base.render.shading, base.render.interpolation),
        (Shading::Gouraud, Interpolation::Screen),
        (Shading::Flat, Interpolation::Perspective),
    ] {
        let mut reference: Option<Frame> = None;
        for threads in [1, 2, 3, 7] {
            let mut scene = base.clone();
            scene.render.shading = shading;
            scene.render.interpolation = interpolation;
            scene.render.threads = threads;
            let frame = render(&scene);
            assert_eq!(frame.stats.threads, threads);
            match &reference {
                None => {
                    assert_sane(&frame, "default scene");
                    assert!(drawn(&frame) > 100_000);
                    reference = Some(frame);
                }
                Some(r) => {
                    let what = format!("{shading:?}/{interpolation:?}, {threads} threads");
                    assert!(
                        color_bits(&frame) == color_bits(r),
                        "{what}: colour differs from 1 thread"
                    );
                    assert!(
                        depth_bits(&frame) == depth_bits(r),
                        "{what}: depth differs from 1 thread"
                    );
                    assert_eq!(frame.stats.fragments, r.stats.fragments, "{what}");
                    assert_eq!(frame.stats.triangles, r.stats.triangles, "{what}");
                }
            }
        }
    }
}

#[test]
fn rendering_twice_gives_the_same_bits() {
    let scene = Scene::default_scene();
    let renderer = scanline::Renderer::new(&scene).unwrap();
    let a = renderer.render();
    let b = renderer.render();
    assert!(color_bits(&a) == color_bits(&b));
    assert!(color_bits(&a) == color_bits(&render(&scene)));
}

// ---------------------------------------------------------------------------
// Extreme inputs: no panic, every value finite

fn sphere(radius: f64, segments: u32, rings: u32) -> Object {
    Object::new(
        Shape::Sphere {
            radius,
            segments,
            rings,
        },
        0,
    )
}

fn lit_material() -> Material {
    Material {
        ka: DVec3::splat(0.2),
        kd: DVec3::new(0.7, 0.5, 0.3),
        ks: DVec3::splat(0.6),
        shininess: 30.0,
        ..Material::new("lit")
    }
}

#[test]
fn huge_sphere_seen_from_far_away() {
    let mut scene = empty_scene(48, 36, lit_material());
    scene.ambient = DVec3::splat(0.3);
    scene.camera.eye = DVec3::new(0.0, 0.0, 4e6);
    scene.camera.target = DVec3::ZERO;
    scene.camera.near = 1000.0;
    scene.camera.far = 1e7;
    scene
        .lights
        .push(point(DVec3::new(3e6, 3e6, 4e6), 1.0, [1.0, 0.0, 1e-14]));
    scene
        .lights
        .push(directional(DVec3::new(-1.0, -1.0, -1.0), 0.5));
    scene.objects.push(sphere(1e6, 32, 16));
    for (shading, interpolation, frame) in render_all_modes(&scene, "huge sphere") {
        assert!(
            depth(&frame, 24, 18) > 0.0,
            "{shading:?}/{interpolation:?}: centre not drawn"
        );
        assert!(drawn(&frame) > 200, "{shading:?}/{interpolation:?}");
    }
}

#[test]
fn tiny_sphere_close_up() {
    let mut scene = empty_scene(48, 36, lit_material());
    scene.ambient = DVec3::splat(0.3);
    scene.camera.eye = DVec3::new(0.0, 0.0, 4e-4);
    scene.camera.target = DVec3::ZERO;
    scene.camera.near = 1e-5;
    scene.camera.far = 1.0;
    scene
        .lights
        .push(point(DVec3::new(3e-4, 3e-4, 4e-4), 1.0, [1.0, 0.0, 1.0]));
    scene.objects.push(sphere(1e-4, 32, 16));
    for (shading, interpolation, frame) in render_all_modes(&scene, "tiny sphere") {
        assert!(
            depth(&frame, 24, 18) > 0.0,
            "{shading:?}/{interpolation:?}: centre not drawn"
        );
        assert!(drawn(&frame) > 200, "{shading:?}/{interpolation:?}");
    }
}

#[test]
fn sliver_and_degenerate_triangles() {
    let mut scene = empty_scene(64, 48, lit_material());
    scene.camera.eye = DVec3::new(0.0, 0.0, 3.0);
    scene.camera.target = DVec3::ZERO;
    scene
        .lights
        .push(point(DVec3::new(1.0, 1.0, 3.0), 1.0, [1.0, 0.0, 0.0]));
    let positions = vec![
        // A long sliver across the whole image, 1e-6 high.
        DVec3::new(-10.0, 0.0, 0.0),
        DVec3::new(10.0, 0.0, 0.0),
        DVec3::new(10.0, 1e-6, 0.0),
        // Collinear points.
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(0.0, -0.5, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        // A needle into depth.
        DVec3::new(0.0, 0.5, 0.0),
        DVec3::new(0.0, 0.5 + 1e-9, -50.0),
        DVec3::new(1e-9, 0.5, 2.5),
    ];
    let triangles = vec![[0, 1, 2], [3, 4, 5], [6, 7, 8], [3, 3, 3], [0, 0, 1]];
    let mesh = Mesh::with_computed_normals(positions, triangles);
    let mut object = mesh_object(mesh);
    object.two_sided = true;
    scene.objects.push(object);
    render_all_modes(&scene, "slivers");
}

#[test]
fn zero_vertex_normal_is_replaced_by_the_angle_weighted_one() {
    let mut scene = empty_scene(64, 48, lit_material());
    scene.camera.eye = DVec3::new(0.3, 0.4, 3.0);
    scene.camera.target = DVec3::ZERO;
    scene
        .lights
        .push(point(DVec3::new(1.0, 2.0, 2.0), 1.0, [1.0, 0.0, 0.0]));
    // A little pyramid; vertex 0 (the apex) has a zero normal.
    let positions = vec![
        DVec3::new(0.0, 0.0, 0.8),
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(-1.0, 1.0, 0.0),
    ];
    let triangles = vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]];
    let computed = Mesh::with_computed_normals(positions.clone(), triangles.clone());
    let mut normals = vec![DVec3::ZERO, DVec3::NEG_ONE, DVec3::X, DVec3::ONE, DVec3::Y];
    for n in &mut normals[1..] {
        *n = n.normalize();
    }
    let with_zero = Mesh {
        positions: positions.clone(),
        normals: normals.clone(),
        triangles: triangles.clone(),
    };
    normals[0] = computed.normals[0];
    assert!(normals[0].is_normalized());
    let repaired = Mesh {
        positions,
        normals,
        triangles,
    };
    let mut a = scene.clone();
    a.objects.push(mesh_object(with_zero));
    let mut b = scene.clone();
    b.objects.push(mesh_object(repaired));
    let frames_a = render_all_modes(&a, "zero normal");
    let frames_b = render_all_modes(&b, "computed normal");
    for ((shading, interpolation, fa), (_, _, fb)) in frames_a.iter().zip(&frames_b) {
        assert!(drawn(fa) > 300);
        assert!(
            color_bits(fa) == color_bits(fb),
            "{shading:?}/{interpolation:?}: a zero normal should shade like the computed one"
        );
    }
    // A mesh whose normals cancel out everywhere (a triangle and its
    // reverse) and one without normals at all.
    let mut c = scene.clone();
    let tri = vec![
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    ];
    c.objects.push(mesh_object(Mesh::with_computed_normals(
        tri.clone(),
        vec![[0, 1, 2], [0, 2, 1]],
    )));
    c.objects.push(mesh_object(Mesh {
        positions: tri.iter().map(|p| *p + DVec3::new(0.5, 0.0, 0.1)).collect(),
        normals: Vec::new(),
        triangles: vec![[0, 1, 2]],
    }));
    for (_, _, frame) in render_all_modes(&c, "cancelled and missing normals") {
        assert!(drawn(&frame) > 300);
    }
}

#[test]
fn light_exactly_on_the_surface() {
    let mut scene = empty_scene(48, 36, lit_material());
    scene.camera.eye = DVec3::new(0.0, 3.0, 3.0);
    scene.camera.target = DVec3::ZERO;
    scene
        .objects
        .push(Object::new(Shape::Plane { size: [2.0, 2.0] }, 0));
    // At the plane's centre, at a corner (a vertex), and at a centroid of
    // one of its triangles, with attenuation that would be infinite at d = 0.
    let centroid =
        (DVec3::new(-1.0, 0.0, -1.0) + DVec3::new(-1.0, 0.0, 1.0) + DVec3::new(1.0, 0.0, 1.0))
            / 3.0;
    for at in [DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0), centroid] {
        let mut s = scene.clone();
        s.lights = vec![
            point(at, 1.0, [0.0, 0.0, 1.0]),
            point(at, 1.0, [0.0, 1.0, 0.0]),
        ];
        for (_, _, frame) in render_all_modes(&s, &format!("light at {at}")) {
            assert!(drawn(&frame) > 100);
        }
    }
    // And the eye exactly on the surface's plane, looking along it.
    let mut s = scene.clone();
    s.camera.eye = DVec3::new(0.0, 0.0, 3.0);
    s.lights = vec![point(DVec3::ZERO, 1.0, [1.0, 0.0, 0.0])];
    render_all_modes(&s, "eye in the plane");
}

#[test]
fn shininess_zero_and_ten_thousand() {
    let mut scene = empty_scene(48, 36, lit_material());
    scene.camera.eye = DVec3::new(0.0, 0.0, 3.5);
    scene.camera.target = DVec3::ZERO;
    scene
        .lights
        .push(point(DVec3::new(1.0, 1.0, 3.0), 1.0, [1.0, 0.0, 0.0]));
    scene
        .lights
        .push(directional(DVec3::new(0.0, 0.0, -1.0), 0.5));
    scene.objects.push(sphere(1.0, 24, 12));
    for s in [0.0, 1e-3, 1.0, 63.5, 64.0, 65.0, 1e4] {
        let mut sc = scene.clone();
        sc.materials[0].shininess = s;
        for (_, _, frame) in render_all_modes(&sc, &format!("shininess {s}")) {
            assert!(drawn(&frame) > 200, "{}", drawn(&frame));
        }
    }
    // With s = 0 the specular term is ks wherever the light reaches (N·L >
    // 0): a directional light from the eye's side makes the sphere's centre
    // pixel exactly ks + kd·1 (clamped).
    let mut m = Material::new("s0");
    m.ks = DVec3::splat(0.25);
    m.kd = DVec3::splat(0.5);
    m.shininess = 0.0;
    let mut sc = empty_scene(49, 37, m);
    sc.camera.eye = DVec3::new(0.0, 0.0, 3.5);
    sc.camera.target = DVec3::ZERO;
    sc.lights.push(directional(DVec3::NEG_Z, 1.0));
    sc.render.shading = Shading::Phong;
    sc.objects.push(sphere(1.0, 64, 32));
    let frame = render(&sc);
    let c = pixel(&frame, 24, 18);
    assert!(max_channel_error(c, DVec3::splat(0.75)) < 1e-3, "{c:?}");
}

#[test]
fn mesh_with_an_index_out_of_range_is_an_error_not_a_panic() {
    // Scene::validate documents that it checks a scene made in code; the
    // renderer calls it. A mesh referring to a vertex it does not have must
    // come back as an error.
    let mut scene = empty_scene(16, 12, lit_material());
    scene.camera.eye = DVec3::new(0.0, 0.0, 3.0);
    scene.camera.target = DVec3::ZERO;
    let mut mesh = Mesh::with_computed_normals(
        vec![
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    mesh.triangles.push([0, 1, 7]);
    scene.objects.push(mesh_object(mesh));
    let result = std::panic::catch_unwind(|| scanline::render(&scene).map(|_| ()));
    match result {
        Ok(Err(e)) => assert!(e.to_string().contains('7'), "{e}"),
        Ok(Ok(())) => panic!("rendered a mesh with a triangle referring to vertex 7 of 3"),
        Err(_) => panic!("scanline::render panicked on a mesh with an index out of range"),
    }
}
