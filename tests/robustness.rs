//! Fixed-seed property tests: bad input never panics, extreme geometry
//! never produces a NaN or out-of-range pixel.
//!
//! - Mutated scene files (bytes deleted, duplicated, replaced by TOML
//!   punctuation, numbers made huge or non-finite) either parse or fail with
//!   a one-line error; they never panic.
//! - Triangle soups with coordinates from 1e-7 to 1e12, vertices behind the
//!   eye, on the eye, slivers and zero normals, lit by every kind of light,
//!   render in every shading mode with every pixel finite and in [0, 1].

mod common;

use std::path::Path;
use std::sync::Arc;

use common::Rng;
use glam::DVec3;
use scanline::{
    Camera, ImageSettings, Interpolation, Light, LightKind, Material, Mesh, Object, RenderSettings,
    Renderer, Scene, Shading, Shape,
};

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut s: Vec<char> = text.chars().collect();
    const PIECES: [&str; 14] = [
        "=",
        "[",
        "]",
        "{",
        "}",
        ",",
        "\"",
        "\n",
        "1e39",
        "-0",
        "nan",
        "inf",
        "[[lights]]",
        "1e300",
    ];
    for _ in 0..1 + rng.below(4) {
        if s.is_empty() {
            break;
        }
        let at = rng.below(s.len());
        match rng.below(4) {
            0 => {
                let len = 1 + rng.below(8.min(s.len() - at));
                s.drain(at..at + len);
            }
            1 => {
                let piece = PIECES[rng.below(PIECES.len())];
                for (k, c) in piece.chars().enumerate() {
                    s.insert(at + k, c);
                }
            }
            2 => {
                let piece = PIECES[rng.below(PIECES.len())];
                s[at] = piece.chars().next().unwrap_or('x');
            }
            _ => {
                let len = 1 + rng.below(16.min(s.len() - at));
                let copy: Vec<char> = s[at..at + len].to_vec();
                for (k, c) in copy.into_iter().enumerate() {
                    s.insert(at + k, c);
                }
            }
        }
    }
    s.into_iter().collect()
}

#[test]
fn mutated_scene_files_never_panic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    let mut rng = Rng(0x5eed_cafe_f00d_0001);
    let (mut ok, mut errors) = (0, 0);
    for path in &names {
        let text = std::fs::read_to_string(path).unwrap();
        for _ in 0..150 {
            let mutated = mutate(&text, &mut rng);
            let result =
                std::panic::catch_unwind(|| Scene::from_toml_str(&mutated, &dir, Some(path)));
            match result {
                Ok(Ok(_)) => ok += 1,
                Ok(Err(e)) => {
                    let msg = e.to_string();
                    assert!(!msg.contains('\n'), "multi-line error: {msg}");
                    assert!(!msg.is_empty());
                    errors += 1;
                }
                Err(_) => panic!("the parser panicked on:\n{mutated}"),
            }
        }
    }
    assert!(
        errors > 100 && ok > 10,
        "mutations should both break and keep scenes: {ok} ok, {errors} errors"
    );
}

fn material() -> Material {
    let mut m = Material::new("m");
    m.ka = DVec3::splat(0.3);
    m.kd = DVec3::new(0.9, 0.6, 0.3);
    m.ks = DVec3::splat(0.8);
    m.shininess = 50.0;
    m
}

fn soup(rng: &mut Rng, scale: f64, n: usize) -> Mesh {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut triangles = Vec::new();
    for t in 0..n {
        let base = positions.len() as u32;
        let centre = DVec3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() * 2.0 - 1.5) * scale;
        for k in 0..3 {
            let jitter =
                DVec3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5) * scale * 0.3;
            // Every seventh triangle is a sliver: two vertices almost equal.
            let p = if t % 7 == 0 && k == 2 {
                positions[positions.len() - 1] + DVec3::splat(scale * 1e-9)
            } else {
                centre + jitter
            };
            positions.push(p);
            // Some normals are zero, some point anywhere.
            normals.push(if t % 5 == 0 {
                DVec3::ZERO
            } else {
                jitter.normalize_or_zero()
            });
        }
        triangles.push([base, base + 1, base + 2]);
    }
    Mesh {
        positions,
        normals,
        triangles,
    }
}

fn lights() -> Vec<Light> {
    let mut spot = Light::point(DVec3::ZERO);
    spot.kind = LightKind::Spot {
        position: DVec3::new(0.0, 0.0, 0.0),
        direction: DVec3::new(0.0, 0.0, -1.0),
        cone: 90.0,
        falloff: 1e4,
    };
    let mut area = Light::point(DVec3::ZERO);
    area.kind = LightKind::Area {
        position: DVec3::new(0.0, 0.5, -0.5),
        u: DVec3::X,
        v: Some(DVec3::Z),
        samples: [2, 2],
    };
    area.shadow.enabled = true;
    area.shadow.map_size = Some(64);
    let mut at_eye = Light::point(DVec3::ZERO); // exactly at the eye
    at_eye.attenuation = [0.0, 0.0, 1.0];
    at_eye.shadow.enabled = true;
    at_eye.shadow.map_size = Some(64);
    vec![
        at_eye,
        Light::directional(DVec3::new(0.2, -1.0, 0.1)),
        spot,
        area,
    ]
}

#[test]
fn extreme_geometry_gives_finite_pixels() {
    let mut rng = Rng(0xdead_beef_0042_0007);
    for (k, scale) in [1e-7, 1e-3, 1.0, 1e3, 1e6, 1e12].iter().enumerate() {
        for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            let mesh = soup(&mut rng, *scale, 40);
            let mut object = Object::new(Shape::Mesh(Arc::new(mesh)), 0);
            object.two_sided = k % 2 == 0;
            let scene = Scene {
                image: ImageSettings {
                    width: 48,
                    height: 36,
                    background: DVec3::splat(0.1),
                },
                camera: Camera {
                    eye: DVec3::ZERO,
                    target: DVec3::new(0.0, 0.0, -1.0),
                    up: DVec3::Y,
                    fov_y: 170.0,
                    near: 1e-9_f64.max(scale * 1e-6),
                    far: scale * 10.0,
                },
                render: RenderSettings {
                    shading,
                    interpolation: if k % 3 == 0 {
                        Interpolation::Screen
                    } else {
                        Interpolation::Perspective
                    },
                    threads: 2,
                    ..Scene::default_scene().render
                },
                ambient: DVec3::splat(0.2),
                lights: lights(),
                materials: vec![material()],
                objects: vec![object],
                ..Scene::default_scene()
            };
            let frame = Renderer::new(&scene).unwrap().render();
            for c in &frame.color {
                for v in c {
                    assert!(
                        v.is_finite() && (0.0..=1.0).contains(v),
                        "scale {scale} {shading:?}: {c:?}"
                    );
                }
            }
            for m in &frame.masks {
                assert!(m.mask.iter().all(|v| (0.0..=1.0).contains(v)));
            }
        }
    }
}
