//! Shading layers: the background, the ambient term, each light's diffuse
//! and specular terms and the light transparent surfaces reflect, per
//! pixel, add up to the frame's colour where nothing clips — within 1e-6
//! in f32 (2e-6 through glass), and within 2/255 once each layer is
//! stored in 8 bits and tiny-skia adds them (3/255 with glass).

use glam::DVec3;
use scanline::overlay::composite_layers;
use scanline::{
    Camera, ImageSettings, Light, Material, Object, RenderSettings, Renderer, Scene, Shading, Shape,
};

fn scene(shading: Shading, lights: Vec<Light>) -> Scene {
    let mut m = Material::new("m");
    m.ka = DVec3::new(0.2, 0.15, 0.1);
    m.kd = DVec3::new(0.35, 0.3, 0.25);
    m.ks = DVec3::splat(0.2);
    m.shininess = 12.0;
    let mut floor = Object::new(Shape::Plane { size: [6.0, 6.0] }, 0);
    floor.translate = DVec3::new(0.0, -1.0, 0.0);
    Scene {
        image: ImageSettings {
            width: 64,
            height: 48,
            background: DVec3::ZERO,
        },
        camera: Camera {
            eye: DVec3::new(0.5, 1.5, 4.5),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 45.0,
            near: 0.1,
            far: 100.0,
        },
        render: RenderSettings {
            shading,
            threads: 2,
            ..RenderSettings::default()
        },
        ambient: DVec3::splat(0.8),
        lights,
        materials: vec![m],
        objects: vec![
            Object::new(
                Shape::Sphere {
                    radius: 0.9,
                    segments: 16,
                    rings: 8,
                },
                0,
            ),
            floor,
        ],
        check: Default::default(),
        display: Default::default(),
        overlay: Default::default(),
    }
}

fn point(p: DVec3, i: f64) -> Light {
    Light {
        intensity: DVec3::splat(i),
        ..Light::point(p)
    }
}

#[test]
fn layers_add_up_to_the_colour_in_f32() {
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        for shadows in [false, true] {
            let mut lights = vec![
                point(DVec3::new(2.0, 3.0, 2.0), 0.5),
                Light::directional(DVec3::new(-0.4, -1.0, -0.3)),
            ];
            lights[1].intensity = DVec3::splat(0.4);
            lights[1].shadow.enabled = shadows;
            lights[1].shadow.map_size = Some(256);
            let s = scene(shading, lights);
            let frame = Renderer::new(&s).unwrap().with_layers(true).render();
            let layers = frame.layers.as_ref().expect("asked for");
            assert_eq!(
                layers.lights.iter().map(|l| l.light).collect::<Vec<_>>(),
                [0, 1]
            );
            let mut covered = 0;
            for (i, c) in frame.color.iter().enumerate() {
                if frame.depth[i] <= 0.0 {
                    assert_eq!(layers.ambient[i], [0.0; 3]);
                    continue;
                }
                assert!(
                    c.iter().all(|v| *v < 1.0),
                    "{shading:?}: the test scene must not clip"
                );
                covered += 1;
                for (k, &ck) in c.iter().enumerate() {
                    let sum = layers.ambient[i][k]
                        + layers
                            .lights
                            .iter()
                            .map(|l| l.diffuse[i][k] + l.specular[i][k])
                            .sum::<f32>();
                    assert!(
                        (sum - ck).abs() <= 1e-6,
                        "{shading:?} shadows {shadows}: pixel {i} channel {k}: {sum} vs {ck}"
                    );
                }
                let n = layers.normal[i];
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                assert!((len - 1.0).abs() < 1e-5, "normal {n:?}");
            }
            assert!(covered > 1000);
            if shadows {
                // The shadowed light's layers are dark where its mask is 0.
                let m = &frame.masks[0].mask;
                let i = (0..m.len())
                    .find(|&i| frame.depth[i] > 0.0 && m[i] == 0.0)
                    .expect("a shadow");
                assert_eq!(layers.lights[1].diffuse[i], [0.0; 3]);
            }
        }
    }
}

#[test]
fn layers_composited_in_8_bits_are_the_stored_colour_within_two_levels() {
    for shading in [Shading::Gouraud, Shading::Phong] {
        let s = scene(shading, vec![point(DVec3::new(2.0, 3.0, 2.0), 0.6)]);
        let frame = Renderer::new(&s).unwrap().with_layers(true).render();
        let layers = frame.layers.as_ref().unwrap();
        let composite = composite_layers(layers, frame.width, frame.height).unwrap();
        let stored = frame.to_rgb8();
        let mut worst = 0;
        for (a, b) in composite.pixels().zip(stored.pixels()) {
            for k in 0..3 {
                worst = worst.max(a.0[k].abs_diff(b.0[k]));
            }
        }
        assert!(worst <= 2, "{shading:?}: off by {worst}/255");
    }
}

#[test]
fn no_layers_unless_asked_for() {
    let s = scene(Shading::Phong, vec![point(DVec3::new(2.0, 3.0, 2.0), 0.6)]);
    assert!(Renderer::new(&s).unwrap().render().layers.is_none());
    assert!(scanline::render(&s).unwrap().layers.is_none());
}

#[test]
fn the_command_writes_the_layers() {
    let dir = std::env::temp_dir().join(format!("scanline-layers-{}", std::process::id()));
    let out = dir.join("out.png");
    std::fs::create_dir_all(&dir).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_scanline"))
        .args([
            "render",
            "examples/scenes/explain-fill.toml",
            "-o",
            out.to_str().unwrap(),
            "--layers",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "color.png",
        "depth.png",
        "ambient.png",
        "light-0-diffuse.png",
        "light-0-specular.png",
        "normal.png",
        "composite.png",
    ] {
        let img = image::open(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!((img.width(), img.height()), (40, 30));
    }
    // The colour layer is the stored image itself.
    let color = image::open(dir.join("color.png")).unwrap().to_rgb8();
    assert_eq!(color, image::open(&out).unwrap().to_rgb8());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The test scene on a grey-blue background, with a glass sphere (k_t,
/// index of refraction `ior`, two-sided: a lens) in front of the lit one.
fn glass_scene(shading: Shading, ior: f64, shadows: bool) -> Scene {
    let mut light = point(DVec3::new(2.0, 3.0, 2.0), 0.5);
    light.shadow.enabled = shadows;
    light.shadow.map_size = Some(128);
    let mut s = scene(shading, vec![light]);
    s.image.background = DVec3::new(0.2, 0.3, 0.4);
    let mut glass = Material::new("glass");
    glass.ka = DVec3::splat(0.05);
    glass.kd = DVec3::new(0.1, 0.2, 0.3);
    glass.ks = DVec3::splat(0.3);
    glass.shininess = 30.0;
    glass.kt = 0.6;
    glass.ior = ior;
    s.materials.push(glass);
    let mut o = Object::new(
        Shape::Sphere {
            radius: 0.6,
            segments: 16,
            rings: 8,
        },
        1,
    );
    o.translate = DVec3::new(0.7, 0.3, 1.5);
    o.two_sided = true;
    s.objects.push(o);
    s
}

/// Every layer summed per pixel: the colour where nothing clips.
fn sum_of(layers: &scanline::ShadingLayers, i: usize, k: usize) -> f32 {
    layers.background[i][k]
        + layers.ambient[i][k]
        + layers
            .lights
            .iter()
            .map(|l| l.diffuse[i][k] + l.specular[i][k])
            .sum::<f32>()
        + layers.transparent[i][k]
}

#[test]
fn the_background_and_glass_are_layers_too() {
    // Before: the layer passes drew the background black and left the
    // transparent objects out, so composite.png was black around the
    // objects and showed the surfaces behind glass as if it were not there.
    for shading in [Shading::Gouraud, Shading::Phong] {
        for (ior, shadows) in [(1.0, false), (1.5, false), (1.5, true)] {
            let s = glass_scene(shading, ior, shadows);
            let frame = Renderer::new(&s).unwrap().with_layers(true).render();
            let layers = frame.layers.as_ref().unwrap();
            let (mut background, mut behind_glass) = (0, 0);
            for (i, c) in frame.color.iter().enumerate() {
                assert!(c.iter().all(|v| *v < 1.0), "the scene must not clip");
                for (k, &ck) in c.iter().enumerate() {
                    let sum = sum_of(layers, i, k);
                    assert!(
                        (sum - ck).abs() <= 2e-6,
                        "{shading:?} ior {ior} shadows {shadows}: pixel {i} channel {k}: {sum} vs {ck}"
                    );
                }
                background += usize::from(layers.background[i] != [0.0; 3]);
                behind_glass += usize::from(layers.transparent[i] != [0.0; 3]);
            }
            assert!(
                background > 500 && behind_glass > 100,
                "{background} {behind_glass}"
            );
            // And in 8 bits, through tiny-skia: within a level per layer.
            let composite = composite_layers(layers, frame.width, frame.height).unwrap();
            let stored = frame.to_rgb8();
            let worst = composite
                .pixels()
                .zip(stored.pixels())
                .flat_map(|(a, b)| (0..3).map(move |k| a.0[k].abs_diff(b.0[k])))
                .max()
                .unwrap();
            assert!(
                worst <= 3,
                "{shading:?} ior {ior}: composite off by {worst}/255"
            );
        }
    }
}

#[test]
fn without_glass_the_transparent_layer_is_empty_and_the_background_exact() {
    let mut s = scene(Shading::Phong, vec![point(DVec3::new(2.0, 3.0, 2.0), 0.6)]);
    s.image.background = DVec3::new(0.25, 0.5, 0.75);
    let frame = Renderer::new(&s).unwrap().with_layers(true).render();
    let layers = frame.layers.as_ref().unwrap();
    assert!(layers.transparent.iter().all(|t| *t == [0.0; 3]));
    for (i, c) in frame.color.iter().enumerate() {
        if frame.depth[i] <= 0.0 {
            assert_eq!(layers.background[i], [0.25, 0.5, 0.75]);
            assert_eq!(*c, [0.25, 0.5, 0.75]);
        } else {
            assert_eq!(layers.background[i], [0.0; 3]);
        }
    }
}
