//! Shadow tests against analytic answers: the shadow of a sphere and of a
//! box on a floor, acne at grazing light, contact without a gap, a point
//! light shut in a box, and the penumbra of area lights.
//!
//! Every test looks at the light's mask (`Frame::masks`): 1 lit, 0
//! shadowed. Pixels are classified against the exact geometry, computed
//! here with f64 ray casts; a disagreement is allowed only within one pixel
//! of the analytic boundary (the mask is sampled at pixel centres, the
//! boundary passes between them).

use std::sync::Arc;

use glam::DVec3;
use scanline::{
    Camera, ImageSettings, Interpolation, Light, LightKind, Material, Mesh, Object, RenderSettings,
    Renderer, Scene, Shading, Shape,
};

const W: u32 = 256;
const H: u32 = 256;

fn floor_material() -> Material {
    let mut m = Material::new("floor");
    m.ka = DVec3::splat(0.2);
    m.kd = DVec3::splat(0.8);
    m
}

/// A camera looking straight down at the floor from `height`.
fn top_camera(height: f64, fov: f64) -> Camera {
    Camera {
        eye: DVec3::new(0.0, height, 0.0),
        target: DVec3::ZERO,
        up: DVec3::new(0.0, 0.0, -1.0),
        fov_y: fov,
        near: 0.1,
        far: 100.0,
    }
}

fn scene(camera: Camera, lights: Vec<Light>, objects: Vec<Object>, shading: Shading) -> Scene {
    Scene {
        image: ImageSettings {
            width: W,
            height: H,
            background: DVec3::ZERO,
        },
        camera,
        render: RenderSettings {
            shading,
            interpolation: Interpolation::Perspective,
            threads: 2,
            medium_ior: 1.0,
            supersample: 1,
        },
        ambient: DVec3::splat(0.2),
        lights,
        materials: vec![floor_material()],
        objects,
        check: Default::default(),
        display: Default::default(),
        overlay: Default::default(),
    }
}

fn floor(size: f64) -> Object {
    Object::new(Shape::Plane { size: [size, size] }, 0)
}

fn casting(mut light: Light) -> Light {
    light.shadow.enabled = true;
    light
}

/// The world ray through the centre of pixel (x, y).
fn pixel_ray(c: &Camera, x: u32, y: u32) -> DVec3 {
    let f = (c.target - c.eye).normalize();
    let r = f.cross(c.up).normalize();
    let u = r.cross(f);
    let t = (c.fov_y.to_radians() * 0.5).tan();
    let a = f64::from(W) / f64::from(H);
    let nx = (f64::from(x) + 0.5) / (f64::from(W) * 0.5) - 1.0;
    let ny = 1.0 - (f64::from(y) + 0.5) / (f64::from(H) * 0.5);
    (f + r * (nx * a * t) + u * (ny * t)).normalize()
}

/// Where the pixel's ray meets the floor y = 0.
fn floor_point(c: &Camera, x: u32, y: u32) -> Option<DVec3> {
    let d = pixel_ray(c, x, y);
    (d.y < 0.0).then(|| c.eye + d * (-c.eye.y / d.y))
}

/// Whether the ray from `o` along unit `d` hits the sphere (centre, r) at
/// a positive distance.
fn hits_sphere(o: DVec3, d: DVec3, centre: DVec3, r: f64) -> bool {
    let oc = centre - o;
    let along = oc.dot(d);
    along > 0.0 && (oc - d * along).length_squared() <= r * r
}

/// Whether the ray hits the axis-aligned box [lo, hi] at a positive distance.
fn hits_box(o: DVec3, d: DVec3, lo: DVec3, hi: DVec3) -> bool {
    let (mut t0, mut t1) = (1e-9f64, f64::INFINITY);
    for k in 0..3 {
        let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    t0 <= t1
}

/// Classes of a pixel for the comparison.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Truth {
    /// Not a floor pixel we judge (covered by the object, off the floor).
    Skip,
    Lit,
    Shadow,
}

/// Compares a mask with the analytic truth: every disagreement must have a
/// neighbour (8-connected) of the other analytic class. Returns the number
/// of disagreements and of judged pixels.
fn compare(mask: &[f32], truth: &[Truth]) -> (usize, usize) {
    let idx = |x: i64, y: i64| (y * i64::from(W) + x) as usize;
    let mut bad_far = Vec::new();
    let (mut disagree, mut judged) = (0, 0);
    for y in 0..i64::from(H) {
        for x in 0..i64::from(W) {
            let t = truth[idx(x, y)];
            if t == Truth::Skip {
                continue;
            }
            judged += 1;
            let shadowed = mask[idx(x, y)] < 0.5;
            if shadowed == (t == Truth::Shadow) {
                continue;
            }
            disagree += 1;
            let near_boundary = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    nx >= 0
                        && ny >= 0
                        && nx < i64::from(W)
                        && ny < i64::from(H)
                        && !matches!(truth[idx(nx, ny)], Truth::Skip)
                        && truth[idx(nx, ny)] != t
                })
            });
            if !near_boundary {
                bad_far.push((x, y, t, mask[idx(x, y)]));
            }
        }
    }
    assert!(
        bad_far.is_empty(),
        "{} pixels disagree with the analytic shadow away from its boundary, e.g. {:?}",
        bad_far.len(),
        &bad_far[..bad_far.len().min(8)]
    );
    (disagree, judged)
}

fn sphere_object(centre: DVec3, r: f64) -> Object {
    let mut o = Object::new(
        Shape::Sphere {
            radius: r,
            segments: 128,
            rings: 64,
        },
        0,
    );
    o.translate = centre;
    o
}

#[test]
fn sphere_shadow_is_the_analytic_ellipse() {
    let (centre, r) = (DVec3::new(0.0, 1.5, 0.0), 1.0);
    let dir = DVec3::new(0.5, -1.0, 0.3);
    let l = -dir.normalize();
    let cam = top_camera(9.0, 50.0);
    for shading in [Shading::Gouraud, Shading::Phong, Shading::Flat] {
        let s = scene(
            cam.clone(),
            vec![casting(Light::directional(dir))],
            vec![floor(30.0), sphere_object(centre, r)],
            shading,
        );
        let frame = Renderer::new(&s).unwrap().render();
        assert_eq!(frame.masks.len(), 1);
        // The mask is at least twice the image's resolution by default.
        let truth: Vec<Truth> = (0..W * H)
            .map(|i| {
                let (x, y) = (i % W, i / W);
                let d = pixel_ray(&cam, x, y);
                // Pixels whose ray passes near the sphere see the sphere (or
                // its tessellated silhouette): not judged.
                if hits_sphere(cam.eye, d, centre, r * 1.02) {
                    return Truth::Skip;
                }
                match floor_point(&cam, x, y) {
                    Some(p) if hits_sphere(p, l, centre, r) => Truth::Shadow,
                    Some(_) => Truth::Lit,
                    None => Truth::Skip,
                }
            })
            .collect();
        let shadow_px = truth.iter().filter(|t| **t == Truth::Shadow).count();
        assert!(
            shadow_px > 800,
            "the test needs a sizeable shadow: {shadow_px}"
        );
        let (disagree, judged) = compare(&frame.masks[0].mask, &truth);
        assert!(judged > 40_000);
        // The boundary is ~300 px long; disagreements stay on it.
        assert!(
            disagree < 400,
            "{shading:?}: {disagree} boundary pixels disagree"
        );
    }
}

/// A box resting on the floor under a light 45° from the vertical: the
/// shadow starts right at the box's base (no peter-panning gap) and matches
/// the analytic shadow everywhere else.
#[test]
fn box_on_the_floor_casts_from_its_base_without_a_gap() {
    let (lo, hi) = (DVec3::new(-0.8, 0.0, -0.6), DVec3::new(0.8, 1.2, 0.6));
    let dir = DVec3::new(1.0, -1.0, 0.35);
    let l = -dir.normalize();
    // From the shadow side, so the floor at the base is in view.
    let cam = Camera {
        eye: DVec3::new(5.0, 5.0, 1.5),
        target: DVec3::new(1.0, 0.0, 0.0),
        up: DVec3::Y,
        fov_y: 50.0,
        near: 0.1,
        far: 100.0,
    };
    let mut cube = Object::new(Shape::Cube { size: hi - lo }, 0);
    cube.translate = (lo + hi) * 0.5;
    let s = scene(
        cam.clone(),
        vec![casting(Light::directional(dir))],
        vec![floor(30.0), cube],
        Shading::Phong,
    );
    let frame = Renderer::new(&s).unwrap().render();
    let truth: Vec<Truth> = (0..W * H)
        .map(|i| {
            let (x, y) = (i % W, i / W);
            if hits_box(cam.eye, pixel_ray(&cam, x, y), lo - 0.01, hi + 0.01) {
                return Truth::Skip;
            }
            match floor_point(&cam, x, y) {
                Some(p) if hits_box(p, l, lo, hi) => Truth::Shadow,
                Some(_) => Truth::Lit,
                None => Truth::Skip,
            }
        })
        .collect();
    compare(&frame.masks[0].mask, &truth);
    // Right at the base on the shadow side, the floor is dark.
    let mut checked = 0;
    for y in 0..H {
        for x in 0..W {
            let Some(p) = floor_point(&cam, x, y) else {
                continue;
            };
            // The light travels toward +x: the shadow side is +x.
            let at_base = p.x > hi.x + 0.03 && p.x < hi.x + 0.12 && p.z.abs() < 0.4;
            if at_base && truth[(y * W + x) as usize] == Truth::Shadow {
                checked += 1;
                assert!(
                    frame.masks[0].mask[(y * W + x) as usize] < 0.5,
                    "gap at the contact: pixel ({x}, {y})"
                );
            }
        }
    }
    assert!(checked > 20, "{checked}");
}

/// A plane lit at 85° from its normal, at the default resolution: no acne.
#[test]
fn grazing_light_gives_no_acne() {
    let a = 85f64.to_radians();
    for (dir, shading) in [
        (DVec3::new(-a.sin(), -a.cos(), 0.0), Shading::Phong),
        (
            DVec3::new(0.3 * a.sin(), -a.cos(), -0.95 * a.sin()),
            Shading::Gouraud,
        ),
    ] {
        let cam = Camera {
            eye: DVec3::new(0.0, 4.0, 6.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 50.0,
            near: 0.1,
            far: 100.0,
        };
        let s = scene(
            cam,
            vec![casting(Light::directional(dir))],
            vec![floor(20.0)],
            shading,
        );
        let frame = Renderer::new(&s).unwrap().render();
        let mask = &frame.masks[0].mask;
        let mut floor_px = 0;
        for (m, d) in mask.iter().zip(&frame.depth) {
            if *d > 0.0 {
                floor_px += 1;
                assert_eq!(*m, 1.0, "acne: a floor pixel with mask {m}");
            }
        }
        assert!(floor_px > 20_000);
    }
}

/// A point light inside a closed box: every interior wall point is lit (no
/// false self-shadowing), and none of its light gets out: the floor
/// around the box, seen from outside, is fully shadowed.
#[test]
fn point_light_shut_in_a_box() {
    let mut room = Object::new(
        Shape::Cube {
            size: DVec3::splat(4.0),
        },
        0,
    );
    room.two_sided = true;
    room.translate = DVec3::new(0.0, 2.5, 0.0);
    let light = casting(Light::point(DVec3::new(0.3, 2.7, -0.2)));
    // Inside, looking into a corner: walls everywhere, all lit.
    let inside = Camera {
        eye: DVec3::new(-1.5, 4.0, 1.5),
        target: DVec3::new(1.0, 1.5, -1.0),
        up: DVec3::Y,
        fov_y: 90.0,
        near: 0.05,
        far: 50.0,
    };
    let s = scene(
        inside,
        vec![light.clone()],
        vec![room.clone(), floor(30.0)],
        Shading::Phong,
    );
    let frame = Renderer::new(&s).unwrap().render();
    let mask = &frame.masks[0].mask;
    let walls = frame.depth.iter().filter(|d| **d > 0.0).count();
    assert_eq!(
        walls,
        (W * H) as usize,
        "the camera inside sees walls everywhere"
    );
    for (i, m) in mask.iter().enumerate() {
        assert_eq!(
            *m,
            1.0,
            "interior wall pixel ({}, {}) not lit",
            i as u32 % W,
            i as u32 / W
        );
    }
    // Outside, looking down at the box on its floor (0.5 below its base).
    let outside = Camera {
        eye: DVec3::new(5.0, 9.0, 7.0),
        target: DVec3::new(0.0, 1.0, 0.0),
        up: DVec3::Y,
        fov_y: 60.0,
        near: 0.1,
        far: 100.0,
    };
    let s = scene(
        outside.clone(),
        vec![light],
        vec![room, floor(30.0)],
        Shading::Gouraud,
    );
    let frame = Renderer::new(&s).unwrap().render();
    let mut floor_px = 0;
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            let Some(p) = floor_point(&outside, x, y) else {
                continue;
            };
            let d = pixel_ray(&outside, x, y);
            let lo = DVec3::new(-2.0, 0.5, -2.0);
            if frame.depth[i] <= 0.0
                || hits_box(outside.eye, d, lo - 0.01, lo + 4.01)
                || p.x.abs() > 14.0
                || p.z.abs() > 14.0
            {
                continue;
            }
            floor_px += 1;
            assert_eq!(
                frame.masks[0].mask[i], 0.0,
                "light leaks out onto the floor at ({x}, {y})"
            );
        }
    }
    assert!(floor_px > 20_000, "{floor_px}");
}

/// The width of the penumbra behind a tall thin wall grows with the size of
/// the area light (a segment here), monotonically.
#[test]
fn penumbra_widens_with_the_light() {
    let cam = top_camera(6.0, 40.0);
    let mut wall = Object::new(
        Shape::Cube {
            size: DVec3::new(0.1, 1.5, 3.0),
        },
        0,
    );
    wall.translate = DVec3::new(0.0, 0.75, 0.0);
    let mut widths = Vec::new();
    for length in [0.25, 0.6, 1.2, 2.0] {
        let mut light = casting(Light {
            kind: LightKind::Area {
                position: DVec3::new(-1.5, 3.0, 0.0),
                u: DVec3::new(length, 0.0, 0.0),
                v: None,
                samples: [16, 1],
            },
            ..Light::point(DVec3::ZERO)
        });
        light.shadow.map_size = Some(1024);
        let s = scene(
            cam.clone(),
            vec![light],
            vec![floor(20.0), wall.clone()],
            Shading::Phong,
        );
        let frame = Renderer::new(&s).unwrap().render();
        let mask = &frame.masks[0].mask;
        // Along the middle row, count pixels strictly inside the penumbra.
        let y = H / 2;
        let partial = (0..W)
            .filter(|&x| {
                let m = mask[(y * W + x) as usize];
                m > 0.02 && m < 0.98
            })
            .count();
        widths.push(partial);
    }
    assert!(
        widths.windows(2).all(|w| w[0] < w[1]),
        "penumbra widths {widths:?}"
    );
    assert!(widths[0] >= 1, "{widths:?}");
}

/// A light without `shadows` costs no pass and no mask.
#[test]
fn lights_without_shadows_make_no_mask() {
    let s = scene(
        top_camera(6.0, 40.0),
        vec![Light::directional(DVec3::new(0.0, -1.0, 0.1))],
        vec![floor(10.0), sphere_object(DVec3::new(0.0, 1.0, 0.0), 0.5)],
        Shading::Gouraud,
    );
    let frame = Renderer::new(&s).unwrap().render();
    assert!(frame.masks.is_empty());
    assert_eq!(frame.stats.shadow_ms, 0.0);
}

/// Meshes built in code cast shadows too, and a degenerate (zero-area)
/// triangle in the caster is harmless.
#[test]
fn mesh_caster_with_a_degenerate_triangle() {
    let mesh = Mesh::with_computed_normals(
        vec![
            DVec3::new(-1.0, 1.0, -1.0),
            DVec3::new(1.0, 1.0, -1.0),
            DVec3::new(0.0, 1.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
        ],
        vec![[0, 2, 1], [0, 2, 3]],
    );
    let mut tri = Object::new(Shape::Mesh(Arc::new(mesh)), 0);
    tri.two_sided = true;
    let s = scene(
        top_camera(6.0, 40.0),
        vec![casting(Light::directional(DVec3::new(0.8, -1.0, 0.0)))],
        vec![floor(10.0), tri],
        Shading::Phong,
    );
    let frame = Renderer::new(&s).unwrap().render();
    assert!(frame.color.iter().all(|c| c.iter().all(|v| v.is_finite())));
    assert!(frame.masks[0].mask.contains(&0.0));
}

/// The shadow pass keeps its buffers (points, depth maps, masks) between
/// frames of one renderer: frames after the first, into the same `Frame`
/// or a fresh one, are the same bits as the first, with lights whose maps
/// differ in size (so a kept map must be resized) and whose views differ
/// in number (one for the directional light, six for the point light).
#[test]
fn repeated_frames_reuse_the_shadow_buffers_without_changing_a_bit() {
    let mut small = casting(Light::directional(DVec3::new(-1.0, -2.0, -0.5)));
    small.shadow.map_size = Some(128);
    let mut big = casting(Light::point(DVec3::new(1.5, 3.0, 1.0)));
    big.shadow.map_size = Some(512);
    big.shadow.pcf = 1;
    let s = scene(
        top_camera(6.0, 60.0),
        vec![small, big],
        vec![floor(8.0), sphere_object(DVec3::new(0.0, 1.0, 0.0), 0.7)],
        Shading::Gouraud,
    );
    let r = Renderer::new(&s).unwrap();
    let bits = |f: &scanline::Frame| -> (Vec<u32>, Vec<Vec<u32>>) {
        (
            f.color.iter().flatten().map(|v| v.to_bits()).collect(),
            f.masks
                .iter()
                .map(|m| m.mask.iter().map(|v| v.to_bits()).collect())
                .collect(),
        )
    };
    let mut frame = r.render();
    let first = bits(&frame);
    assert_eq!(first.1.len(), 2, "two masks");
    for (k, m) in first.1.iter().enumerate() {
        let lit = m.iter().filter(|&&v| v == 1.0f32.to_bits()).count();
        let dark = m.iter().filter(|&&v| v == 0).count();
        assert!(lit > 0 && dark > 0, "mask {k} has light and shadow");
    }
    for _ in 0..2 {
        r.render_into(&mut frame);
        assert!(bits(&frame) == first, "render_into changed a bit");
    }
    assert!(bits(&r.render()) == first, "a fresh frame changed a bit");
}
