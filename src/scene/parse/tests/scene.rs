//! Whole scenes: every key decoded, the defaults, scalars for triples,
//! TOML number forms.

use super::*;

/// Every table and key of the format, each given a non-default value.
const FULL_SCENE: &str = r#"
[image]
width = 800
height = 600
background = [0.1, 0.2, 0.3]
[camera]
eye = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov_y = 45.0
near = 0.5
far = 50.0
[render]
shading = "phong"
interpolation = "screen"
threads = 3
[ambient]
intensity = [0.2, 0.3, 0.4]
[check]
max_delta = 2
fail_over = 10
[[lights]]
position = [2.0, 4.0, 3.0]
intensity = [1.0, 0.5, 0.25]
attenuation = [1.0, 0.5, 0.25]
[[lights]]
type = "directional"
direction = [0, -1, 0]
[materials.red]
ka = 0.2
kd = [0.8, 0.1, 0.1]
ks = 0.5
shininess = 32.0
diffuse_color = [1, 0.5, 1]
specular_color = [0.5, 1, 1]
[materials.blue]
kd = [0, 0, 1]
[[objects]]
sphere = { radius = 1.5, segments = 16, rings = 8 }
material = "blue"
translate = [1, 2, 3]
rotate = [10, 20, 30]
scale = [1, 2, 3]
two_sided = true
[[objects]]
plane = { size = [10.0, 20.0] }
material = "red"
[[objects]]
cube = {}
material = "red"
[[objects]]
cylinder = { radius = 0.5, height = 2, segments = 12 }
material = "red"
[[objects]]
torus = { major_radius = 1.0, minor_radius = 0.25, segments = 10, rings = 5 }
material = "red"
"#;

#[test]
fn full_scene_settings_and_lights() {
    let s = parse(FULL_SCENE).unwrap();
    assert_eq!(
        s.image,
        ImageSettings {
            width: 800,
            height: 600,
            background: DVec3::new(0.1, 0.2, 0.3)
        }
    );
    assert_eq!(
        s.camera,
        Camera {
            eye: DVec3::new(0.0, 1.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 45.0,
            near: 0.5,
            far: 50.0
        }
    );
    assert_eq!(
        s.render,
        RenderSettings {
            shading: Shading::Phong,
            interpolation: Interpolation::Screen,
            threads: 3,
            medium_ior: 1.0,
            supersample: 1,
        }
    );
    assert_eq!(s.ambient, DVec3::new(0.2, 0.3, 0.4));
    assert_eq!(
        s.check,
        CheckSettings {
            max_delta: Some(2),
            fail_over: Some(10),
            ..CheckSettings::default()
        }
    );
    assert_eq!(
        s.lights,
        vec![
            Light {
                kind: LightKind::Point {
                    position: DVec3::new(2.0, 4.0, 3.0)
                },
                intensity: DVec3::new(1.0, 0.5, 0.25),
                attenuation: [1.0, 0.5, 0.25],
                shadow: Default::default(),
            },
            Light {
                kind: LightKind::Directional {
                    direction: DVec3::new(0.0, -1.0, 0.0)
                },
                intensity: DVec3::ONE,
                attenuation: [1.0, 0.0, 0.0],
                shadow: Default::default(),
            },
        ]
    );
}

#[test]
fn full_scene_materials_and_objects() {
    let s = parse(FULL_SCENE).unwrap();
    // File order, not key order.
    let red = Material {
        ka: DVec3::splat(0.2),
        kd: DVec3::new(0.8, 0.1, 0.1),
        ks: DVec3::splat(0.5),
        shininess: 32.0,
        diffuse_color: DVec3::new(1.0, 0.5, 1.0),
        specular_color: DVec3::new(0.5, 1.0, 1.0),
        ..Material::new("red")
    };
    let blue = Material {
        kd: DVec3::Z,
        ..Material::new("blue")
    };
    assert_eq!(s.materials, vec![red, blue]);
    let first = Object {
        translate: DVec3::new(1.0, 2.0, 3.0),
        rotate: DVec3::new(10.0, 20.0, 30.0),
        scale: DVec3::new(1.0, 2.0, 3.0),
        two_sided: true,
        ..Object::new(
            Shape::Sphere {
                radius: 1.5,
                segments: 16,
                rings: 8,
            },
            1,
        )
    };
    let expected = vec![
        first,
        Object::new(Shape::Plane { size: [10.0, 20.0] }, 0),
        Object::new(Shape::Cube { size: DVec3::ONE }, 0),
        Object::new(
            Shape::Cylinder {
                radius: 0.5,
                height: 2.0,
                segments: 12,
            },
            0,
        ),
        Object::new(
            Shape::Torus {
                major_radius: 1.0,
                minor_radius: 0.25,
                segments: 10,
                rings: 5,
            },
            0,
        ),
    ];
    assert_eq!(s.objects, expected);
}

#[test]
fn defaults() {
    let s = parse(MIN).unwrap();
    assert_eq!(s.image.background, DVec3::ZERO);
    assert_eq!(
        (s.camera.up, s.camera.near, s.camera.far),
        (DVec3::Y, 0.1, 100.0)
    );
    assert_eq!(s.render, default_render());
    assert_eq!(s.ambient, DVec3::ZERO);
    assert!(s.lights.is_empty());
    let m = &s.materials[0];
    assert_eq!((m.ka, m.ks, m.shininess), (DVec3::ZERO, DVec3::ZERO, 1.0));
    assert_eq!(
        (m.diffuse_color, m.specular_color),
        (DVec3::ONE, DVec3::ONE)
    );
    let o = &s.objects[0];
    assert_eq!(
        o.shape,
        Shape::Sphere {
            radius: 1.0,
            segments: 64,
            rings: 32
        }
    );
    assert_eq!(
        (o.translate, o.rotate, o.scale, o.two_sided),
        (DVec3::ZERO, DVec3::ZERO, DVec3::ONE, false)
    );
    let s = parse(&min_plus("[[lights]]\nposition = 1\n[[objects]]\ncylinder = { radius = 1, height = 1 }\nmaterial = \"m\"\n[[objects]]\ntorus = { major_radius = 1, minor_radius = 0.5 }\nmaterial = \"m\"\n")).unwrap();
    assert_eq!(s.lights[0].intensity, DVec3::ONE);
    assert_eq!(s.lights[0].attenuation, [1.0, 0.0, 0.0]);
    assert_eq!(
        s.objects[1].shape,
        Shape::Cylinder {
            radius: 1.0,
            height: 1.0,
            segments: 64
        }
    );
    assert_eq!(
        s.objects[2].shape,
        Shape::Torus {
            major_radius: 1.0,
            minor_radius: 0.5,
            segments: 64,
            rings: 32
        }
    );
}

#[test]
fn scalar_for_triple() {
    let text = min_with("eye = [0, 0, 5]", "eye = 5")
        .replace("up = [0, 1, 0]", "up = [0, 1, 0]\nfar = 7")
        + "[ambient]\nintensity = 0.25\n[[lights]]\nposition = 2\nintensity = 3\nattenuation = 1\n"
        + "[[objects]]\ncube = { size = 2 }\nmaterial = \"m\"\nscale = -2\n";
    let s = parse(&text).unwrap();
    assert_eq!(s.camera.eye, DVec3::splat(5.0));
    assert_eq!(s.ambient, DVec3::splat(0.25));
    assert_eq!(
        s.lights[0].kind,
        LightKind::Point {
            position: DVec3::splat(2.0)
        }
    );
    assert_eq!(s.lights[0].intensity, DVec3::splat(3.0));
    assert_eq!(s.lights[0].attenuation, [1.0; 3]);
    assert_eq!(s.materials[0].kd, DVec3::ONE);
    assert_eq!(
        s.objects[1].shape,
        Shape::Cube {
            size: DVec3::splat(2.0)
        }
    );
    assert_eq!(s.objects[1].scale, DVec3::splat(-2.0));
    let s = parse(&min_plus(
        "[[objects]]\nplane = { size = 3 }\nmaterial = \"m\"\n",
    ))
    .unwrap();
    assert_eq!(s.objects[1].shape, Shape::Plane { size: [3.0, 3.0] });
}

#[test]
fn toml_number_forms() {
    let text = min_with("width = 4", "width = 0x10")
        .replace(
            "height = 3",
            "height = 0o17\nbackground = [1_0.5e-1, +2, 0b11]",
        )
        .replace("near = 0.1", "near = 1_0e-2\nfar = 1_000");
    let s = parse(&text).unwrap();
    assert_eq!((s.image.width, s.image.height), (16, 15));
    assert_eq!(s.image.background, DVec3::new(1.05, 2.0, 3.0));
    assert_eq!((s.camera.near, s.camera.far), (0.1, 1000.0));
}
