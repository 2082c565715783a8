//! Transparency tests against hand-computed answers: the identities of
//! I = (1 − k_t)·I_reflect + k_t·I_trans (k_t = 0 is the opaque render,
//! k_t = 1 with η = medium is no object at all), the back-to-front blend
//! of two crossing panes whatever their order in the file, the sideways
//! shift of an edge seen through a glass slab (Snell), total internal
//! reflection, shadows through glass with their tint, and the documented
//! bound on layers per pixel.
//!
//! Scenes are built in code with ambient light only where colours must be
//! exact (a flat surface then shows exactly k_a·S_d·I_a), and pixels are
//! judged against f64 ray casts of the same geometry, skipping only those
//! within a pixel of an analytic boundary (an edge, a crossing).

use glam::{DMat4, DVec3};
use scanline::internals::{blend, MAX_FRAGMENTS};
use scanline::{
    Camera, Frame, ImageSettings, Interpolation, Light, Material, Object, RenderSettings, Renderer,
    Scene, Shading, Shape,
};

const W: u32 = 200;
const H: u32 = 150;

fn camera(eye: DVec3, target: DVec3, fov_y: f64) -> Camera {
    Camera {
        eye,
        target,
        up: DVec3::Y,
        fov_y,
        near: 0.1,
        far: 100.0,
    }
}

/// A scene with ambient light 1 and no lights.
fn scene(camera: Camera, materials: Vec<Material>, objects: Vec<Object>) -> Scene {
    Scene {
        image: ImageSettings {
            width: W,
            height: H,
            background: DVec3::new(0.05, 0.05, 0.1),
        },
        camera,
        render: RenderSettings {
            shading: Shading::Flat,
            interpolation: Interpolation::Perspective,
            threads: 2,
            medium_ior: 1.0,
            supersample: 1,
        },
        ambient: DVec3::ONE,
        lights: Vec::new(),
        materials,
        objects,
        check: Default::default(),
        display: Default::default(),
        // Whatever else a scene holds, as the file format's defaults.
        ..Scene::from_toml_str(MINIMAL, std::path::Path::new(""), None).unwrap()
    }
}

/// The smallest scene file: everything else at its default.
const MINIMAL: &str =
    "[image]\nwidth = 1\nheight = 1\n[camera]\neye = [0, 0, 1]\ntarget = 0\nfov_y = 45\n\
                       [materials.m]\n[[objects]]\nsphere = { radius = 1 }\nmaterial = \"m\"\n";

/// A material that shows exactly `color` under ambient light 1.
fn flat(name: &str, color: DVec3) -> Material {
    Material {
        ka: color,
        ..Material::new(name)
    }
}

fn glass(name: &str, color: DVec3, kt: f64, ior: f64) -> Material {
    Material {
        kt,
        ior,
        ..flat(name, color)
    }
}

/// A `sx` × `sy` quad at `at`, facing +Z turned by `yaw` degrees about Y.
fn pane(material: usize, size: [f64; 2], at: DVec3, yaw: f64) -> Object {
    let mut o = Object::new(Shape::Plane { size }, material);
    o.rotate = DVec3::new(90.0, yaw, 0.0);
    o.translate = at;
    o
}

fn render(s: &Scene) -> Frame {
    Renderer::new(s).unwrap().render()
}

fn bits(f: &Frame) -> Vec<[u32; 3]> {
    f.color.iter().map(|c| c.map(f32::to_bits)).collect()
}

/// The unit world ray through the centre of pixel (x, y).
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

/// A quad object's plane, for ray casts.
struct Quad {
    model: DMat4,
    inverse: DMat4,
    normal: DVec3,
    half: [f64; 2],
}

impl Quad {
    fn of(o: &Object) -> Self {
        let Shape::Plane { size } = o.shape else {
            panic!("not a quad")
        };
        let model = o.model_matrix();
        Quad {
            model,
            inverse: model.inverse(),
            normal: model.transform_vector3(DVec3::Y).normalize(),
            half: [size[0] / 2.0, size[1] / 2.0],
        }
    }

    /// Distance along the ray to the quad's plane, and the hit's local
    /// (x, z) in units of the half sizes (|·| ≤ 1 inside).
    fn hit(&self, o: DVec3, d: DVec3) -> Option<(f64, [f64; 2])> {
        let c = self.model.transform_point3(DVec3::ZERO);
        let t = (c - o).dot(self.normal) / d.dot(self.normal);
        if t.is_nan() || t <= 0.0 {
            return None;
        }
        let l = self.inverse.transform_point3(o + d * t);
        Some((t, [l.x / self.half[0], l.z / self.half[1]]))
    }
}

/// Inside with a margin of `m` (in half-size units), outside beyond it, or
/// too close to an edge to judge.
fn inside(local: [f64; 2], m: f64) -> Option<bool> {
    let e = local[0].abs().max(local[1].abs());
    if e < 1.0 - m {
        Some(true)
    } else if e > 1.0 + m {
        Some(false)
    } else {
        None
    }
}

/// The opaque objects, then the same with every material set to k_t = 0
/// but with other optical keys (and a transparent material no object
/// uses): the same frame, bit for bit, and no transparency pass (no
/// fragments, no time in it, no tint layer).
#[test]
fn kt_zero_everywhere_is_the_opaque_render() {
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let mut s = scene(
            camera(DVec3::new(0.5, 2.0, 5.0), DVec3::ZERO, 45.0),
            vec![
                Material {
                    kd: DVec3::new(0.7, 0.4, 0.2),
                    ks: DVec3::splat(0.5),
                    shininess: 20.0,
                    ..flat("a", DVec3::splat(0.2))
                },
                Material {
                    kd: DVec3::splat(0.8),
                    ..flat("floor", DVec3::splat(0.3))
                },
            ],
            vec![
                Object::new(
                    Shape::Sphere {
                        radius: 1.0,
                        segments: 32,
                        rings: 16,
                    },
                    0,
                ),
                Object {
                    translate: DVec3::new(0.0, -1.0, 0.0),
                    ..Object::new(Shape::Plane { size: [8.0, 8.0] }, 1)
                },
            ],
        );
        s.render.shading = shading;
        s.ambient = DVec3::splat(0.3);
        let mut light = Light::point(DVec3::new(2.0, 4.0, 3.0));
        light.shadow.enabled = true;
        s.lights = vec![light, Light::directional(DVec3::new(-1.0, -1.0, 0.0))];
        let opaque = render(&s);
        let mut keyed = s.clone();
        keyed.render.medium_ior = 1.2;
        for m in &mut keyed.materials {
            m.kt = 0.0;
            m.ior = 1.7;
            m.thickness = Some(0.1);
        }
        // A transparent material no object uses makes no transparency pass.
        keyed
            .materials
            .push(glass("unused", DVec3::splat(0.5), 0.5, 1.5));
        let again = render(&keyed);
        assert_eq!(bits(&opaque), bits(&again), "{shading:?}");
        assert_eq!(opaque.depth, again.depth);
        assert_eq!(opaque.masks, again.masks);
        assert_eq!(again.stats.transparent_fragments, 0, "no transparency pass");
        assert_eq!(again.stats.transparency_ms, 0.0);
        assert!(again.masks[0].tint.is_empty(), "no tint layer");
        // The same counters do see a pass when an object is transparent.
        let mut glassy = keyed.clone();
        glassy.materials[0].kt = 0.5;
        glassy.materials[0].diffuse_color = DVec3::new(1.0, 0.5, 0.2);
        let g = render(&glassy);
        assert!(g.stats.transparent_fragments > 1000, "{shading:?}");
        assert!(g.stats.transparency_ms > 0.0);
        assert_eq!(g.masks[0].tint.len(), (W * H) as usize);
    }
}

/// Glass with k_t = 1 and the medium's index changes nothing: the frame
/// is the frame without it, for every shading method and thread count.
#[test]
fn fully_transparent_glass_of_the_medium_is_invisible() {
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        for threads in [1, 2] {
            let mut s = scene(
                camera(DVec3::new(0.3, 1.5, 5.0), DVec3::ZERO, 45.0),
                vec![
                    Material {
                        kd: DVec3::new(0.6, 0.5, 0.3),
                        ks: DVec3::splat(0.4),
                        shininess: 16.0,
                        ..flat("box", DVec3::splat(0.2))
                    },
                    Material {
                        kd: DVec3::new(0.2, 0.4, 0.9),
                        ks: DVec3::ONE,
                        shininess: 50.0,
                        ..glass("glass", DVec3::splat(0.3), 1.0, 1.33)
                    },
                ],
                vec![Object {
                    rotate: DVec3::new(10.0, 30.0, 0.0),
                    ..Object::new(
                        Shape::Cube {
                            size: DVec3::splat(1.2),
                        },
                        0,
                    )
                }],
            );
            s.render.shading = shading;
            s.render.threads = threads;
            s.render.medium_ior = 1.33;
            s.ambient = DVec3::splat(0.2);
            s.lights = vec![Light::point(DVec3::new(2.0, 3.0, 4.0))];
            let without = render(&s);
            let mut with = s.clone();
            with.objects.push(Object {
                translate: DVec3::new(0.4, 0.2, 0.8),
                two_sided: true,
                ..Object::new(
                    Shape::Sphere {
                        radius: 0.8,
                        segments: 24,
                        rings: 12,
                    },
                    1,
                )
            });
            with.objects
                .push(pane(1, [3.0, 2.0], DVec3::new(0.0, 0.0, 1.5), 25.0));
            let frame = render(&with);
            assert!(
                frame.stats.transparent_fragments > 5000,
                "the glass was drawn"
            );
            assert_eq!(
                bits(&without),
                bits(&frame),
                "{shading:?}, {threads} threads"
            );
            assert_eq!(
                without.depth, frame.depth,
                "glass does not write the z-buffer"
            );
        }
    }
}

/// Two panes crossing along a vertical line in front of a wall: on each
/// side of the line the nearer pane is blended over the farther over the
/// wall, exactly as computed here; the order of the objects in the file
/// and the thread count change nothing.
#[test]
fn crossing_panes_blend_back_to_front_whatever_their_order() {
    let cam = camera(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, 40.0);
    let red = DVec3::new(0.9, 0.1, 0.15);
    let blue = DVec3::new(0.1, 0.25, 0.9);
    let green = DVec3::new(0.2, 0.8, 0.3);
    let materials = vec![
        glass("red", red, 0.5, 1.0),
        glass("blue", blue, 0.3, 1.0),
        flat("wall", green),
    ];
    let objects = vec![
        pane(0, [2.4, 2.0], DVec3::ZERO, 35.0),
        pane(1, [2.4, 2.0], DVec3::ZERO, -35.0),
        pane(2, [20.0, 20.0], DVec3::new(0.0, 0.0, -2.0), 0.0),
    ];
    let s = scene(cam.clone(), materials, objects.clone());
    let frame = render(&s);
    let quads: Vec<Quad> = objects.iter().map(Quad::of).collect();
    let f32s = |c: DVec3| c.as_vec3().to_array();
    let (mut judged, mut red_in_front, mut blue_in_front) = (0, 0, 0);
    for y in 0..H {
        for x in 0..W {
            let d = pixel_ray(&cam, x, y);
            // The panes the ray passes through, with their distances.
            let mut layers = Vec::new();
            let mut unsure = false;
            for (k, (q, c, kt)) in [(&quads[0], red, 0.5), (&quads[1], blue, 0.3)]
                .into_iter()
                .enumerate()
            {
                match q.hit(cam.eye, d).map(|(t, l)| (t, inside(l, 0.02))) {
                    Some((t, Some(true))) => layers.push((t, k, c, kt)),
                    Some((_, None)) => unsure = true,
                    _ => {}
                }
            }
            if unsure || (layers.len() == 2 && (layers[0].0 - layers[1].0).abs() < 2e-3) {
                continue;
            }
            judged += 1;
            // Back to front over the wall.
            layers.sort_by(|a, b| b.0.total_cmp(&a.0));
            let mut want = f32s(green);
            for &(_, _, c, kt) in &layers {
                want = blend(f32s(c), kt, want);
            }
            if layers.len() == 2 {
                if layers[1].1 == 0 {
                    red_in_front += 1;
                } else {
                    blue_in_front += 1;
                }
            }
            let got = frame.color[(y * W + x) as usize];
            assert_eq!(
                got,
                want,
                "pixel ({x}, {y}), layers {:?}",
                layers.iter().map(|l| l.1).collect::<Vec<_>>()
            );
        }
    }
    assert!(judged > 25_000, "{judged}");
    assert!(
        red_in_front > 2000 && blue_in_front > 2000,
        "{red_in_front} {blue_in_front}"
    );
    // File order and threads do not matter.
    let mut swapped = s.clone();
    swapped.objects.swap(0, 1);
    swapped.materials.swap(0, 1);
    for o in &mut swapped.objects {
        o.material = match o.material {
            0 => 1,
            1 => 0,
            m => m,
        };
    }
    swapped.objects.rotate_left(1);
    let again = render(&swapped);
    assert_eq!(bits(&frame), bits(&again));
    let mut one = s.clone();
    one.render.threads = 1;
    assert_eq!(bits(&frame), bits(&render(&one)));
    // Shaded the same with every method (colours up to rounding).
    for shading in [Shading::Gouraud, Shading::Phong] {
        let mut t = s.clone();
        t.render.shading = shading;
        let f = render(&t);
        let worst = f
            .color
            .iter()
            .zip(&frame.color)
            .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-5, "{shading:?}: {worst}");
    }
}

/// The camera, a white-right/black-left wall at z = 0 seen head on, and a
/// glass slab (a pane with `thickness`) turned `yaw` degrees in front.
fn slab_scene(yaw: f64, thickness: f64, ior: f64) -> (Scene, Quad) {
    let cam = camera(DVec3::new(0.0, 0.0, 6.0), DVec3::ZERO, 30.0);
    let mut glass = glass("glass", DVec3::splat(0.5), 1.0, ior);
    glass.thickness = Some(thickness);
    let slab = pane(0, [3.0, 3.0], DVec3::new(0.0, 0.0, 2.0), yaw);
    let quad = Quad::of(&slab);
    let s = scene(
        cam,
        vec![glass, flat("black", DVec3::ZERO), flat("white", DVec3::ONE)],
        vec![
            slab,
            pane(1, [6.0, 6.0], DVec3::new(-3.0, 0.0, 0.0), 0.0),
            pane(2, [6.0, 6.0], DVec3::new(3.0, 0.0, 0.0), 0.0),
        ],
    );
    (s, quad)
}

/// Where the traced ray through pixel (x, y) meets the wall z = 0, through
/// a slab of the given thickness (entered at the quad, left parallel to
/// the ray after h / cos θ_r).
fn slab_trace(c: &Camera, q: &Quad, x: u32, y: u32, h: f64, ior: f64) -> DVec3 {
    let d = pixel_ray(c, x, y);
    let mut o = c.eye;
    if let Some((t, l)) = q.hit(c.eye, d) {
        if inside(l, 0.0) == Some(true) {
            let p = c.eye + d * t;
            let n = if q.normal.dot(d) < 0.0 {
                q.normal
            } else {
                -q.normal
            };
            let cos_i = -n.dot(d);
            let eta = 1.0 / ior;
            let cos_t = (1.0 - eta * eta * (1.0 - cos_i * cos_i)).sqrt();
            let inside_dir = d * eta + n * (eta * cos_i - cos_t);
            o = p + inside_dir * (h / cos_t);
        }
    }
    o + d * (-o.z / d.z)
}

/// Snell: the image of the wall's edge through a tilted slab is shifted
/// sideways by h·sin(θ_i − θ_r)/cos θ_r; the rendered edge is within a
/// pixel of the traced one, several pixels away from where it is without
/// the slab.
#[test]
fn slab_shifts_an_edge_by_the_analytic_amount() {
    for (yaw, h) in [(40.0, 0.6), (-55.0, 0.4), (20.0, 1.2)] {
        let ior = 1.5;
        let (s, quad) = slab_scene(yaw, h, ior);
        let frame = render(&s);
        for y in [H / 2 - 20, H / 2, H / 2 + 30] {
            let row = |x: u32| frame.color[(y * W + x) as usize][0];
            // The first white column, rendered and traced.
            let rendered = (0..W).find(|&x| row(x) > 0.5).unwrap();
            let traced = (0..W)
                .find(|&x| slab_trace(&s.camera, &quad, x, y, h, ior).x > 0.0)
                .unwrap();
            let straight = (0..W)
                .find(|&x| slab_trace(&s.camera, &quad, x, y, 0.0, ior).x > 0.0)
                .unwrap();
            assert!(
                rendered.abs_diff(traced) <= 1,
                "yaw {yaw}, row {y}: rendered {rendered}, traced {traced}"
            );
            assert!(
                traced.abs_diff(straight) >= 5,
                "yaw {yaw}: the shift must be visible: {traced} vs {straight}"
            );
            // And the analytic lateral shift agrees with the trace.
            let theta_i = yaw.abs().to_radians();
            let theta_r = (theta_i.sin() / ior).asin();
            let shift = h * (theta_i - theta_r).sin() / theta_r.cos();
            let d = pixel_ray(&s.camera, straight, y);
            let px = s.camera.eye.z * 2.0 * (s.camera.fov_y.to_radians() / 2.0).tan()
                / f64::from(H)
                / d.z.abs()
                * d.length();
            let predicted = shift / px;
            assert!(
                (f64::from(traced.abs_diff(straight)) - predicted).abs() <= 1.5,
                "yaw {yaw}: traced shift {} px, formula {predicted:.2} px",
                traced.abs_diff(straight)
            );
        }
    }
}

/// Total internal reflection: seen from inside glass (medium η 1.5)
/// through an air gap (η 1), a pane turned beyond the critical angle
/// (41.8°) passes nothing and shows only its own colour, though k_t = 1;
/// one turned less lets the wall through.
#[test]
fn beyond_the_critical_angle_the_reflected_part_takes_the_weight() {
    let cam = camera(DVec3::new(0.0, 0.0, 6.0), DVec3::ZERO, 30.0);
    let gap = DVec3::new(0.8, 0.6, 0.2);
    for (yaw, total) in [(65.0, true), (-55.0, true), (20.0, false), (-15.0, false)] {
        let mut s = scene(
            cam.clone(),
            vec![
                glass("air", gap, 1.0, 1.0),
                flat("wall", DVec3::new(0.1, 0.3, 0.9)),
            ],
            vec![
                pane(0, [1.5, 1.5], DVec3::new(0.0, 0.0, 2.0), yaw),
                pane(1, [20.0, 20.0], DVec3::ZERO, 0.0),
            ],
        );
        s.render.medium_ior = 1.5;
        let frame = render(&s);
        let quad = Quad::of(&s.objects[0]);
        let mut covered = 0;
        for y in 0..H {
            for x in 0..W {
                let d = pixel_ray(&cam, x, y);
                let Some((_, l)) = quad.hit(cam.eye, d) else {
                    continue;
                };
                if inside(l, 0.02) != Some(true) {
                    continue;
                }
                covered += 1;
                let c = frame.color[(y * W + x) as usize];
                let own = gap.as_vec3().to_array();
                if total {
                    assert_eq!(c, own, "yaw {yaw}: ({x}, {y}) must reflect totally");
                } else {
                    assert_ne!(c, own, "yaw {yaw}: ({x}, {y}) must transmit");
                }
            }
        }
        assert!(covered > 1000);
    }
}

/// Nothing breaks at the edges: an edge-on pane, η of the material near 0
/// and huge, η equal to the medium's.
#[test]
fn no_nan_at_grazing_angles_and_extreme_indices() {
    let cam = camera(DVec3::new(0.0, 0.3, 6.0), DVec3::ZERO, 30.0);
    for ior in [1e-6, 0.5, 1.0, 1.5, 1e6] {
        for yaw in [0.0, 89.9, 89.999, 90.0, -89.99] {
            for shading in [Shading::Flat, Shading::Phong, Shading::Gouraud] {
                let mut glass = glass("g", DVec3::splat(0.4), 0.7, ior);
                if yaw == 89.9 {
                    glass.thickness = Some(0.2);
                }
                let mut s = scene(
                    cam.clone(),
                    vec![glass, flat("wall", DVec3::new(0.9, 0.5, 0.1))],
                    vec![
                        Object {
                            two_sided: true,
                            ..pane(0, [2.0, 2.0], DVec3::new(0.0, 0.0, 1.0), yaw)
                        },
                        Object {
                            translate: DVec3::new(0.5, 0.0, 0.0),
                            two_sided: true,
                            ..Object::new(
                                Shape::Sphere {
                                    radius: 0.7,
                                    segments: 24,
                                    rings: 12,
                                },
                                0,
                            )
                        },
                        pane(1, [20.0, 20.0], DVec3::new(0.0, 0.0, -1.0), 0.0),
                    ],
                );
                s.render.shading = shading;
                let frame = render(&s);
                assert!(
                    frame
                        .color
                        .iter()
                        .flatten()
                        .all(|c| c.is_finite() && (0.0..=1.0).contains(c)),
                    "η {ior}, yaw {yaw}, {shading:?}"
                );
            }
        }
    }
}

/// A floor under glass panes lit straight from above: the light mask is
/// the product of the panes' k_t, the tint layer the product of their
/// tints, and the floor's colour is base + mask·tint·term.
#[test]
fn shadows_through_glass_pass_kt_and_the_tint() {
    let cam = Camera {
        eye: DVec3::new(0.0, 8.0, 0.0),
        target: DVec3::ZERO,
        up: DVec3::new(0.0, 0.0, -1.0),
        fov_y: 40.0,
        near: 0.1,
        far: 100.0,
    };
    let floor = Material {
        kd: DVec3::splat(0.8),
        ..flat("floor", DVec3::splat(0.2))
    };
    let amber = Material {
        kd: DVec3::new(0.9, 0.45, 0.0),
        ..glass("amber", DVec3::splat(0.1), 0.6, 1.5)
    };
    let grey = Material {
        kd: DVec3::splat(0.5),
        ..glass("grey", DVec3::splat(0.1), 0.5, 1.5)
    };
    let at = |x: f64, y: f64, m: usize| Object {
        translate: DVec3::new(x, y, 0.0),
        ..Object::new(Shape::Plane { size: [1.5, 1.5] }, m)
    };
    let mut s = scene(
        cam.clone(),
        vec![floor, amber, grey],
        vec![
            Object::new(Shape::Plane { size: [20.0, 20.0] }, 0),
            at(-1.2, 1.0, 1), // amber alone
            at(1.2, 1.0, 2),  // grey alone
            at(0.0, 1.5, 1),  // amber over grey, where they overlap
            at(0.0, 1.0, 2),
        ],
    );
    s.ambient = DVec3::splat(0.5);
    let mut sun = Light::directional(DVec3::new(0.0, -1.0, 0.0));
    sun.shadow.enabled = true;
    s.lights = vec![sun];
    // Look at the floor under the panes from below them: the panes are
    // seen from above too, so judge the floor through the mask itself.
    let frame = render(&s);
    let m = &frame.masks[0];
    assert_eq!(
        m.tint.len(),
        (W * H) as usize,
        "a tinted scene has a tint layer"
    );
    let pixel_of = |p: DVec3| {
        // The camera looks down −Y with up −Z: x right, z down the image.
        let t = (cam.fov_y.to_radians() / 2.0).tan() * cam.eye.y;
        let a = f64::from(W) / f64::from(H);
        let px = ((p.x / (t * a) + 1.0) * f64::from(W) / 2.0) as u32;
        let py = ((p.z / t + 1.0) * f64::from(H) / 2.0) as u32;
        (py * W + px) as usize
    };
    let cases = [
        (DVec3::new(-1.2, 0.0, 0.4), 0.6, [1.0, 0.5, 0.0]),
        (DVec3::new(1.2, 0.0, 0.4), 0.5, [1.0; 3]),
        (DVec3::new(0.0, 0.0, 0.4), 0.6 * 0.5, [1.0, 0.5, 0.0]),
        (DVec3::new(0.0, 0.0, 2.5), 1.0, [1.0; 3]),
    ];
    for (p, kt, tint) in cases {
        let i = pixel_of(p);
        assert!(
            (m.mask[i] - kt as f32).abs() < 1e-6,
            "{p}: mask {} ≠ {kt}",
            m.mask[i]
        );
        let t = m.tint[i];
        for k in 0..3 {
            assert!((t[k] - tint[k]).abs() < 1e-6, "{p}: tint {t:?} ≠ {tint:?}");
        }
    }
    // A clear, colourless occluder with k_t = 1 leaves the masks as they
    // are without it.
    let mut clear = s.clone();
    clear.materials[1].kt = 1.0;
    clear.materials[1].kd = DVec3::ZERO;
    clear.materials[2].kt = 1.0;
    let with = render(&clear);
    let mut none = s.clone();
    none.objects.truncate(1);
    let without = render(&none);
    assert!(with.masks[0].tint.is_empty(), "nothing tints");
    let bits_of = |f: &Frame| {
        f.masks[0]
            .mask
            .iter()
            .map(|m| m.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits_of(&with), bits_of(&without));
}

/// The floor's colour under the amber pane, from the frame: ambient base
/// plus mask · tint · the diffuse term, by hand.
#[test]
fn tinted_shadow_colour_is_base_plus_tinted_term() {
    let cam = Camera {
        up: DVec3::new(0.0, 0.0, -1.0),
        ..camera(DVec3::new(0.0, 6.0, 0.0), DVec3::ZERO, 40.0)
    };
    let floor = Material {
        kd: DVec3::splat(0.8),
        ..flat("floor", DVec3::splat(0.2))
    };
    let amber = Material {
        kd: DVec3::new(0.9, 0.45, 0.0),
        ..glass("amber", DVec3::splat(0.1), 0.6, 1.5)
    };
    let mut s = scene(
        cam,
        vec![floor, amber],
        vec![
            Object::new(Shape::Plane { size: [20.0, 20.0] }, 0),
            // Seen edge-on from above: a vertical pane shadowing the floor
            // beside it under a slanted sun.
            Object {
                translate: DVec3::new(0.0, 1.0, 0.0),
                rotate: DVec3::new(0.0, 0.0, 90.0),
                ..Object::new(Shape::Plane { size: [2.0, 3.0] }, 1)
            },
        ],
    );
    s.ambient = DVec3::splat(0.5);
    let dir = DVec3::new(1.0, -1.0, 0.0);
    let mut sun = Light::directional(dir);
    sun.shadow.enabled = true;
    s.lights = vec![sun];
    let frame = render(&s);
    let ndotl = (-dir.normalize()).dot(DVec3::Y);
    // Floor points in the pane's shadow: x in (0.1, 0.9) at z = 0 (the
    // pane spans y 0..2 at x = 0; the sun comes from −x, +y).
    let mut checked = 0;
    for (i, c) in frame.color.iter().enumerate() {
        let m = frame.masks[0].mask[i];
        if (m - 0.6).abs() > 1e-6 {
            continue;
        }
        checked += 1;
        let t = frame.masks[0].tint[i];
        for k in 0..3 {
            let want = 0.2 * 0.5 + 0.6 * f64::from(t[k]) * 0.8 * ndotl;
            assert!(
                (f64::from(c[k]) - want).abs() < 1e-6,
                "channel {k}: {} vs {want}",
                c[k]
            );
        }
        for (got, want) in t.iter().zip([1.0, 0.5, 0.0]) {
            assert!((got - want).abs() < 1e-6, "tint {t:?}");
        }
    }
    assert!(checked > 500, "{checked}");
}

/// More layers than MAX_FRAGMENTS over a pixel: the nearest MAX_FRAGMENTS are
/// kept, so the image is that of the nearest MAX_FRAGMENTS panes alone, and
/// the lists never hold more.
#[test]
fn layers_beyond_the_cap_are_dropped_deterministically() {
    let cam = camera(DVec3::new(0.0, 0.0, 6.0), DVec3::ZERO, 30.0);
    let n = MAX_FRAGMENTS + 8;
    let materials: Vec<Material> = (0..n)
        .map(|k| {
            let c = DVec3::new(k as f64 / n as f64, 1.0 - k as f64 / n as f64, 0.5);
            glass(&format!("g{k}"), c, 0.8, 1.0)
        })
        .chain([flat("wall", DVec3::splat(0.9))])
        .collect();
    let panes: Vec<Object> = (0..n)
        .map(|k| {
            pane(
                k,
                [3.0, 2.0],
                DVec3::new(0.0, 0.0, 2.0 - 0.1 * k as f64),
                0.0,
            )
        })
        .collect();
    let wall = pane(n, [20.0, 20.0], DVec3::new(0.0, 0.0, -3.0), 0.0);
    let all = scene(
        cam.clone(),
        materials.clone(),
        panes.iter().cloned().chain([wall.clone()]).collect(),
    );
    let nearest = scene(
        cam.clone(),
        materials,
        panes[..MAX_FRAGMENTS]
            .iter()
            .cloned()
            .chain([wall])
            .collect(),
    );
    let a = render(&all);
    let b = render(&nearest);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.stats.transparent_fragments, b.stats.transparent_fragments);
    assert!(a.stats.transparent_fragments <= (MAX_FRAGMENTS as u64) * u64::from(W * H));
    // Any order in the file.
    let mut reversed = all.clone();
    reversed.objects.reverse();
    assert_eq!(bits(&a), bits(&render(&reversed)));
}

/// A thick pane standing on a striped floor (as in `glass-panes.toml`):
/// near its foot the refracted ray meets the floor inside the slab,
/// before it can leave through the far side; higher up it leaves the slab
/// and goes on parallel to the view ray. Each pixel seen through the pane
/// shows the stripe the exact trace of its ray ends on (away from the
/// stripes' edges), in both cases.
#[test]
fn a_pane_on_a_floor_shows_the_floor_under_it_near_its_foot() {
    let cam = camera(DVec3::new(0.0, 2.5, 5.0), DVec3::new(0.0, 0.5, 0.0), 30.0);
    // Stripes 0.25 deep across z from 0 back to −4: even ones white.
    let stripe = 0.25;
    let stripes = 16;
    for (h, shading) in [(1.0, Shading::Flat), (0.6, Shading::Phong)] {
        let mut glass = glass("glass", DVec3::splat(0.5), 1.0, 1.5);
        glass.thickness = Some(h);
        let standing = pane(0, [3.0, 2.0], DVec3::new(0.0, 1.0, 0.0), 0.0);
        let quad = Quad::of(&standing);
        let strip = |z: f64, depth: f64, m: usize| Object {
            translate: DVec3::new(0.0, 0.0, z),
            ..Object::new(
                Shape::Plane {
                    size: [200.0, depth],
                },
                m,
            )
        };
        let mut objects = vec![standing, strip(50.0, 100.0, 2)];
        for k in 0..stripes {
            let z = -(f64::from(k) + 0.5) * stripe;
            objects.push(strip(z, stripe, 1 + (k as usize % 2)));
        }
        objects.push(strip(-54.0, 100.0, 3));
        let mut s = scene(
            cam.clone(),
            vec![
                glass,
                flat("white", DVec3::ONE),
                flat("black", DVec3::ZERO),
                flat("grey", DVec3::splat(0.5)),
            ],
            objects,
        );
        s.render.shading = shading;
        let frame = render(&s);
        let (mut judged, mut inside_slab) = (0, 0);
        for y in 0..H {
            for x in 0..W {
                let d = pixel_ray(&cam, x, y);
                let Some((t, l)) = quad.hit(cam.eye, d) else {
                    continue;
                };
                if inside(l, 0.03) != Some(true) {
                    continue;
                }
                // The exact trace: refracted at the front face, to the
                // floor inside the slab or, having crossed it, on along d.
                let p = cam.eye + d * t;
                let (cos_i, eta) = (-d.z, 1.0 / 1.5);
                let cos_t = (1.0 - eta * eta * (1.0 - cos_i * cos_i)).sqrt();
                let bent = d * eta + DVec3::Z * (eta * cos_i - cos_t);
                let exit = p + bent * (h / cos_t);
                let on_floor = if exit.y < 0.0 {
                    p + bent * (-p.y / bent.y)
                } else {
                    exit + d * (-exit.y / d.y)
                };
                let k = -on_floor.z / stripe;
                // Judge only well inside a stripe: the look-up is to the
                // nearest pixel, a floor pixel here is about 0.05 deep.
                if !(0.0..f64::from(stripes)).contains(&k) || (k - k.round()).abs() < 0.3 {
                    continue;
                }
                judged += 1;
                let met_inside = exit.y < 0.0;
                inside_slab += usize::from(met_inside);
                let want = if (k as u32) % 2 == 0 { 1.0 } else { 0.0 };
                let c = frame.color[(y * W + x) as usize];
                assert_eq!(
                    c, [want; 3],
                    "h {h}: ({x}, {y}) must see stripe {k:.2} (inside the slab: {met_inside})"
                );
            }
        }
        assert!(judged > 2000, "{judged}");
        assert!(
            inside_slab > 300,
            "h {h}: {inside_slab} rays meet the floor inside"
        );
    }
}

/// Snell without a thickness: the glass fills the space down to the
/// surface behind (looking into a block of glass whose back is the wall):
/// the edge is where the refracted ray from the pane meets the wall.
#[test]
fn solid_glass_bends_the_ray_down_to_the_surface_behind() {
    for yaw in [35.0, -50.0] {
        let (mut s, quad) = slab_scene(yaw, 0.0, 1.5);
        s.materials[0].thickness = None;
        let frame = render(&s);
        let cam = &s.camera;
        for y in [H / 2 - 25, H / 2 + 10] {
            let traced = (0..W)
                .find(|&x| {
                    let d = pixel_ray(cam, x, y);
                    let Some((t, l)) = quad
                        .hit(cam.eye, d)
                        .filter(|(_, l)| inside(*l, 0.0) == Some(true))
                    else {
                        return d.x > 0.0;
                    };
                    let _ = l;
                    let n = if quad.normal.dot(d) < 0.0 {
                        quad.normal
                    } else {
                        -quad.normal
                    };
                    let (cos_i, eta) = (-n.dot(d), 1.0 / 1.5);
                    let cos_t = (1.0 - eta * eta * (1.0 - cos_i * cos_i)).sqrt();
                    let bent = d * eta + n * (eta * cos_i - cos_t);
                    let p = cam.eye + d * t;
                    (p + bent * (-p.z / bent.z)).x > 0.0
                })
                .unwrap();
            let rendered = (0..W)
                .find(|&x| frame.color[(y * W + x) as usize][0] > 0.5)
                .unwrap();
            assert!(
                rendered.abs_diff(traced) <= 1,
                "yaw {yaw}, row {y}: rendered {rendered}, traced {traced}"
            );
            assert!(
                traced.abs_diff(W / 2) >= 10,
                "yaw {yaw}: the bend must be visible ({traced})"
            );
        }
    }
}

/// A glass ball drawn two-sided is a lens: the ray is refracted where it
/// enters and again where it leaves through the ball's back, so the edge
/// behind it is seen the other way round. Compared with an exact trace
/// through the sphere, away from the traced image of the edge.
#[test]
fn a_two_sided_glass_ball_inverts_what_is_behind_it() {
    let (mut s, _) = slab_scene(0.0, 0.0, 1.5);
    let r = 0.9;
    let centre = DVec3::new(0.0, 0.0, 2.0);
    s.objects[0] = Object {
        translate: centre,
        two_sided: true,
        ..Object::new(
            Shape::Sphere {
                radius: r,
                segments: 128,
                rings: 64,
            },
            0,
        )
    };
    s.materials[0].thickness = None;
    s.render.shading = Shading::Phong;
    let frame = render(&s);
    let cam = s.camera.clone();
    let refract = |d: DVec3, n: DVec3, eta: f64| -> Option<DVec3> {
        let cos_i = -n.dot(d);
        let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
        (k >= 0.0).then(|| d * eta + n * (eta * cos_i - k.sqrt()))
    };
    // The traced wall x through the ball (None where it misses the ball's
    // middle or reflects totally).
    let trace = |x: u32, y: u32| -> Option<f64> {
        let d = pixel_ray(&cam, x, y);
        let oc = cam.eye - centre;
        let b = oc.dot(d);
        let disc = b * b - (oc.length_squared() - r * r);
        if disc <= 0.0 {
            return None;
        }
        let p = cam.eye + d * (-b - disc.sqrt());
        let n = (p - centre) / r;
        if -n.dot(d) < 0.5 {
            return None; // near the rim: not judged
        }
        let inner = refract(d, n, 1.0 / 1.5)?.normalize();
        let t = -2.0 * (p - centre).dot(inner);
        let q = p + inner * t;
        let out = refract(inner, -(q - centre) / r, 1.5)?.normalize();
        Some((q + out * (-q.z / out.z)).x)
    };
    let wall_pixel = cam.eye.z * 2.0 * (cam.fov_y.to_radians() / 2.0).tan() / f64::from(H);
    let (mut judged, mut inverted) = (0, 0);
    for y in (H / 2 - 15)..(H / 2 + 15) {
        for x in 0..W {
            let Some(wx) = trace(x, y) else { continue };
            // The wall is looked up at the nearest pixel, and the ball
            // shrinks the wall many times: judge only rays landing more
            // than 1.5 wall pixels from the edge.
            if wx.abs() < 1.5 * wall_pixel {
                continue;
            }
            judged += 1;
            let white = frame.color[(y * W + x) as usize][0] > 0.5;
            assert_eq!(white, wx > 0.0, "({x}, {y}): traced wall x {wx}");
            let straight = pixel_ray(&cam, x, y).x > 0.0;
            inverted += usize::from(white != straight);
        }
    }
    assert!(judged > 1000, "{judged}");
    assert!(
        inverted > judged / 2,
        "the image is inverted: {inverted} of {judged}"
    );
}

/// Fixed-seed soups of glass triangles (random k_t, η, thickness, facing,
/// two-sided or not) over an opaque floor, lit with shadows: every pixel
/// finite and in range, and the same bits for 1 and 2 threads and for the
/// objects in reverse order.
#[test]
fn glass_soups_are_deterministic_and_finite() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for round in 0..4 {
        let mut materials = vec![Material {
            kd: DVec3::splat(0.7),
            ..flat("floor", DVec3::splat(0.2))
        }];
        let mut objects = vec![Object {
            translate: DVec3::new(0.0, -1.0, 0.0),
            ..Object::new(Shape::Plane { size: [8.0, 8.0] }, 0)
        }];
        for k in 0..12 {
            let mut m = Material {
                kd: DVec3::new(rnd(), rnd(), rnd()),
                ks: DVec3::splat(rnd()),
                shininess: 20.0,
                ..glass(
                    &format!("g{k}"),
                    DVec3::splat(0.1 * rnd()),
                    0.05 + 0.95 * rnd(),
                    0.5 + 1.5 * rnd(),
                )
            };
            if k % 3 == 0 {
                m.thickness = Some(0.3 * rnd());
            }
            materials.push(m);
            let mut mesh = scanline::Mesh {
                positions: Vec::new(),
                normals: Vec::new(),
                triangles: Vec::new(),
            };
            for t in 0..6u32 {
                for _ in 0..3 {
                    mesh.positions.push(DVec3::new(
                        4.0 * rnd() - 2.0,
                        3.0 * rnd() - 1.0,
                        4.0 * rnd() - 2.0,
                    ));
                }
                mesh.triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
            }
            mesh.compute_normals();
            objects.push(Object {
                two_sided: k % 2 == 0,
                ..Object::new(Shape::Mesh(std::sync::Arc::new(mesh)), k + 1)
            });
        }
        let mut s = scene(
            camera(DVec3::new(0.5, 2.5, 6.0), DVec3::ZERO, 45.0),
            materials,
            objects,
        );
        (s.image.width, s.image.height) = (120, 90);
        s.render.shading = [
            Shading::Flat,
            Shading::Gouraud,
            Shading::Phong,
            Shading::Phong,
        ][round];
        s.render.medium_ior = [1.0, 1.0, 1.33, 1.0][round];
        s.ambient = DVec3::splat(0.3);
        let mut light = Light::point(DVec3::new(2.0, 5.0, 3.0));
        light.shadow.enabled = true;
        light.shadow.pcf = round as u32 % 2;
        light.shadow.map_size = Some(256);
        s.lights = vec![light];
        let frame = render(&s);
        assert!(frame.stats.transparent_fragments > 500);
        assert!(
            frame
                .color
                .iter()
                .flatten()
                .all(|c| (0.0..=1.0).contains(c)),
            "round {round}"
        );
        let mut one = s.clone();
        one.render.threads = 1;
        assert_eq!(bits(&frame), bits(&render(&one)), "round {round}: threads");
        let mut reversed = s.clone();
        reversed.objects.reverse();
        let again = render(&reversed);
        assert_eq!(bits(&frame), bits(&again), "round {round}: file order");
        assert_eq!(frame.masks[0].mask, again.masks[0].mask);
        assert_eq!(frame.masks[0].tint, again.masks[0].tint);
    }
}

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(std::path::PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "scanline-transparency-{}-{n}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    /// Writes a file into the directory and returns its path.
    fn write(&self, name: &str, contents: &str) -> std::path::PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, contents).unwrap();
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A tilted glass quad from an OBJ file in front of a wall whose left half
/// is dark and right half green; `material` is the quad's `material = …`
/// line (empty: its MTL material), `glass` the TOML material `glass`.
fn obj_scene(mtl: &str, material: &str, glass: &str) -> Scene {
    let dir = TempDir::new("mtl");
    dir.write("pane.mtl", &format!("newmtl glass\nKa 1 0 0\n{mtl}"));
    dir.write(
        "pane.obj",
        "mtllib pane.mtl\nv -0.8 -0.8 0.6\nv 0.8 -0.8 -0.6\nv 0.8 0.8 -0.6\nv -0.8 0.8 0.6\n\
         usemtl glass\nf 1 2 3 4\n",
    );
    let toml = format!(
        "[image]\nwidth = 120\nheight = 90\nbackground = [0.05, 0.05, 0.1]\n\
         [camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y = 40\n\
         [render]\nshading = \"flat\"\n[ambient]\nintensity = 1.0\n\
         [materials.dark]\nka = 0.1\n[materials.green]\nka = [0.2, 0.8, 0.3]\n\
         [materials.glass]\nka = [1, 0, 0]\n{glass}\n\
         [[objects]]\nmesh = \"pane.obj\"\n{material}\ntranslate = [0, 0, 1]\n\
         [[objects]]\nplane = {{ size = [10, 20] }}\nmaterial = \"dark\"\n\
         rotate = [90, 0, 0]\ntranslate = [-5, 0, -1]\n\
         [[objects]]\nplane = {{ size = [10, 20] }}\nmaterial = \"green\"\n\
         rotate = [90, 0, 0]\ntranslate = [5, 0, -1]\n"
    );
    let path = dir.write("s.toml", &toml);
    // The mesh is read while parsing, before the directory goes.
    Scene::from_file(&path).unwrap()
}

/// MTL `d` (k_t = 1 − d), `Tr` (k_t = Tr, used only without `d`) and `Ni`
/// (η) reach the renderer: the OBJ's own material renders bit for bit as
/// the same quad with the equivalent TOML material, and the values matter
/// (another k_t or η gives another frame).
#[test]
fn mtl_transparency_renders_as_the_equivalent_toml_material() {
    let override_line = "material = \"glass\"";
    for (mtl, toml) in [
        ("d 0.25\nNi 1.5\n", "kt = 0.75\nior = 1.5"),
        ("Tr 0.375\nNi 1.25\n", "kt = 0.375\nior = 1.25"),
        // Both: `d` wins; no `Ni`: η 1.
        ("d 0.5\nTr 0.875\n", "kt = 0.5"),
    ] {
        let from_mtl = obj_scene(mtl, "", "");
        let m = &from_mtl.materials[from_mtl.objects[0].material];
        assert!(m.name.ends_with("glass") && m.name != "glass", "{}", m.name);
        let from_toml = obj_scene("", override_line, toml);
        let a = render(&from_mtl);
        let b = render(&from_toml);
        assert!(
            a.stats.transparent_fragments > 1000,
            "{mtl:?}: drawn as glass"
        );
        assert_eq!(bits(&a), bits(&b), "{mtl:?} vs {toml:?}");
    }
    // The values are used: another η (or an opaque quad) changes the frame.
    let glass = render(&obj_scene("d 0.25\nNi 1.5\n", "", ""));
    for other in ["d 0.25\nNi 1.0\n", "d 0.5\nNi 1.5\n", "d 1\nNi 1.5\n"] {
        assert_ne!(
            bits(&glass),
            bits(&render(&obj_scene(other, "", ""))),
            "{other:?}"
        );
    }
}

/// Bad transparency values in a scene file: the command prints one line,
/// `FILE:LINE:COL: FIELD: message`, and exits 2, writing nothing.
#[test]
fn bad_transparency_values_are_located_errors_with_exit_2() {
    let dir = TempDir::new("cli");
    let head =
        "[image]\nwidth = 8\nheight = 8\n[camera]\neye = [0, 0, 5]\ntarget = 0\nfov_y = 40\n";
    let tail = "[[objects]]\nsphere = { radius = 1 }\nmaterial = \"m\"\n";
    for (bad, want) in [
        (
            "[materials.m]\nkt = 1.5\n",
            ":9:6: materials.m.kt: must be in [0, 1], got 1.5",
        ),
        (
            "[materials.m]\nkt = -0.25\n",
            ":9:6: materials.m.kt: must be in [0, 1], got -0.25",
        ),
        (
            "[materials.m]\nior = 0\n",
            ":9:7: materials.m.ior: must be > 0, got 0",
        ),
        (
            "[materials.m]\nior = -1.5\n",
            ":9:7: materials.m.ior: must be > 0, got -1.5",
        ),
        (
            "[materials.m]\nthickness = -0.1\n",
            ":9:13: materials.m.thickness: must be >= 0, got -0.1",
        ),
        (
            "[render]\nmedium_ior = 0.0\n[materials.m]\n",
            ":9:14: render.medium_ior: must be > 0, got 0",
        ),
    ] {
        let scene = dir.write("bad.toml", &format!("{head}{bad}{tail}"));
        let out_png = dir.0.join("out.png");
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_scanline"))
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(&out_png)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{bad:?}: {err}");
        assert_eq!(
            err.trim_end(),
            format!("{}{want}", scene.display()),
            "{bad:?}"
        );
        assert!(!out_png.exists(), "no output on bad input");
    }
}
