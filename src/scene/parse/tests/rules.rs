//! Each rule written once (module `scene::rules`): a scene built in code
//! that breaks a rule gets from [`Scene::validate`] the message and field a
//! scene file breaking it gets from the parser, only without the line and
//! column.

use super::*;

/// `base` (valid) with `mutate` applied, through [`Scene::validate`], and
/// `base` with `from` replaced by `to`, through the parser: the parser's
/// error must be `s.toml:{at}: {expected}` and validate's `expected`.
fn same(
    base: &str,
    mutate: impl FnOnce(&mut Scene),
    from: &str,
    to: &str,
    at: &str,
    expected: &str,
) {
    let mut s = parse(base).unwrap();
    mutate(&mut s);
    let code = s.validate().unwrap_err().to_string();
    assert_eq!(code, expected);
    assert!(base.contains(from), "{from:?} not in the base scene");
    let file = err(&base.replacen(from, to, 1));
    assert_eq!(file, format!("s.toml:{at}: {expected}"));
}

#[test]
fn image_and_camera() {
    same(
        MIN,
        |s| s.image.width = 0,
        "width = 4",
        "width = 0",
        "2:9",
        "image.width: must be in 1..=16384, got 0",
    );
    same(
        MIN,
        |s| s.camera.target = s.camera.eye,
        "target = 0",
        "target = [0, 0, 5]",
        "6:10",
        "camera.target: must differ from camera.eye",
    );
    // Different, but too close for a direction: the old validate let this
    // through with a NaN view direction.
    same(
        MIN,
        |s| s.camera.eye = DVec3::new(0.0, 0.0, 1e-300),
        "eye = [0, 0, 5]",
        "eye = [0, 0, 1e-300]",
        "6:10",
        "camera.target: too close to camera.eye",
    );
    same(
        MIN,
        |s| s.camera.up = DVec3::new(0.0, 0.0, 2.0),
        "up = [0, 1, 0]",
        "up = [0, 0, 2]",
        "7:6",
        "camera.up: must be non-zero and not parallel to the view direction",
    );
    same(
        MIN,
        |s| s.camera.fov_y = 200.0,
        "fov_y = 45",
        "fov_y = 200",
        "9:9",
        "camera.fov_y: must be in (0, 180) degrees, got 200",
    );
    same(
        MIN,
        |s| s.camera.near = 0.0,
        "near = 0.1",
        "near = 0",
        "8:8",
        "camera.near: must be > 0, got 0",
    );
    same(
        MIN,
        |s| (s.camera.near, s.camera.far) = (2.0, 2.0),
        "near = 0.1",
        "near = 2\nfar = 2",
        "9:7",
        "camera.far: must be > near (2), got 2",
    );
}

#[test]
fn lights() {
    let point = min_plus("[[lights]]\nposition = 1\nattenuation = [1, 0, 0]\n");
    let at = |line: usize, column: usize| format!("{}:{column}", AFTER + line);
    same(
        &point,
        |s| s.lights[0].attenuation = [1.0, -0.5, 0.0],
        "attenuation = [1, 0, 0]",
        "attenuation = [1, -0.5, 0]",
        &at(2, 19),
        "lights[0].attenuation[1]: must be >= 0, got -0.5",
    );
    same(
        &point,
        |s| s.lights[0].attenuation = [0.0; 3],
        "attenuation = [1, 0, 0]",
        "attenuation = [0, 0, 0]",
        &at(2, 15),
        "lights[0].attenuation: must not be all 0",
    );
    same(
        &point,
        |s| s.lights[0].shadow.map_size = Some(3),
        "attenuation = [1, 0, 0]",
        "shadow_map = 3",
        &at(2, 14),
        "lights[0].shadow_map: must be in 16..=8192, got 3",
    );
    same(
        &point,
        |s| s.lights[0].shadow.pcf = 17,
        "attenuation = [1, 0, 0]",
        "pcf = 17",
        &at(2, 7),
        "lights[0].pcf: must be in 0..=16, got 17",
    );
    same(
        &point,
        |s| s.lights[0].shadow.bias = [1.0, -1.0],
        "attenuation = [1, 0, 0]",
        "shadow_bias = [1, -1]",
        &at(2, 19),
        "lights[0].shadow_bias[1]: must be >= 0, got -1",
    );
    let directional = min_plus("[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\n");
    same(
        &directional,
        |s| {
            s.lights[0].kind = LightKind::Directional {
                direction: DVec3::ZERO,
            }
        },
        "direction = [0, -1, 0]",
        "direction = [0, 0, 0]",
        &at(2, 13),
        "lights[0].direction: must be non-zero",
    );
    let spot = min_plus(
        "[[lights]]\ntype = \"spot\"\nposition = 1\ndirection = [0, -1, 0]\ncone = 30\nfalloff = 2\n",
    );
    let set_spot = |cone: f64, falloff: f64| {
        move |s: &mut Scene| {
            if let LightKind::Spot {
                cone: c,
                falloff: f,
                ..
            } = &mut s.lights[0].kind
            {
                (*c, *f) = (cone, falloff);
            }
        }
    };
    same(
        &spot,
        set_spot(95.0, 2.0),
        "cone = 30",
        "cone = 95",
        &at(4, 8),
        "lights[0].cone: must be in (0, 90] degrees (the cone's half-angle), got 95",
    );
    same(
        &spot,
        set_spot(30.0, -1.0),
        "falloff = 2",
        "falloff = -1",
        &at(5, 11),
        "lights[0].falloff: must be >= 0, got -1",
    );
    let area = min_plus(
        "[[lights]]\ntype = \"area\"\nposition = 1\nu = [1, 0, 0]\nv = [0, 0, 1]\nsamples = [4, 4]\n",
    );
    let set_area = |u: DVec3, v: Option<DVec3>, samples: [u32; 2]| {
        move |s: &mut Scene| {
            if let LightKind::Area {
                u: a,
                v: b,
                samples: n,
                ..
            } = &mut s.lights[0].kind
            {
                (*a, *b, *n) = (u, v, samples);
            }
        }
    };
    same(
        &area,
        set_area(DVec3::ZERO, Some(DVec3::Z), [4, 4]),
        "u = [1, 0, 0]",
        "u = 0",
        &at(3, 5),
        "lights[0].u: must be non-zero",
    );
    same(
        &area,
        set_area(DVec3::X, Some(DVec3::X * 2.0), [4, 4]),
        "v = [0, 0, 1]",
        "v = [2, 0, 0]",
        &at(4, 5),
        "lights[0].v: must be non-zero and not parallel to u",
    );
    same(
        &area,
        set_area(DVec3::X, Some(DVec3::Z), [0, 4]),
        "samples = [4, 4]",
        "samples = [0, 4]",
        &at(5, 12),
        "lights[0].samples[0]: must be > 0, got 0",
    );
    same(
        &area,
        set_area(DVec3::X, Some(DVec3::Z), [65, 4]),
        "samples = [4, 4]",
        "samples = [65, 4]",
        &at(5, 11),
        "lights[0].samples: must be two integers in 1..=64",
    );
    same(
        &area,
        set_area(DVec3::X, None, [4, 2]),
        "v = [0, 0, 1]\nsamples = [4, 4]",
        "samples = [4, 2]",
        &at(4, 11),
        "lights[0].samples: a segment light (no `v`) has one row: samples = [n, 1]",
    );
}

#[test]
fn render_materials_objects() {
    same(
        MIN,
        |s| s.render.medium_ior = -1.0,
        "kd = 1",
        "kd = 1\n[render]\nmedium_ior = -1",
        "13:14",
        "render.medium_ior: must be > 0, got -1",
    );
    for (key, value, column, message, set) in [
        (
            "shininess",
            "-1",
            13,
            "must be >= 0, got -1",
            (|m: &mut Material| m.shininess = -1.0) as fn(&mut Material),
        ),
        ("kt", "1.5", 6, "must be in [0, 1], got 1.5", |m| m.kt = 1.5),
        ("ior", "0", 7, "must be > 0, got 0", |m| m.ior = 0.0),
        ("thickness", "-1", 13, "must be >= 0, got -1", |m| {
            m.thickness = Some(-1.0)
        }),
    ] {
        same(
            MIN,
            |s| set(&mut s.materials[0]),
            "kd = 1",
            &format!("kd = 1\n{key} = {value}"),
            &format!("12:{column}"),
            &format!("materials.m.{key}: {message}"),
        );
    }
    same(
        MIN,
        |s| s.objects[0].scale = DVec3::new(1.0, 0.0, 1.0),
        "material = \"m\"",
        "material = \"m\"\nscale = [1, 0, 1]",
        "15:13",
        "objects[0].scale[1]: must be non-zero",
    );
    // Rules only a scene in code can break.
    let mut s = parse(MIN).unwrap();
    s.lights.push(Light::point(DVec3::splat(f64::NAN)));
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "lights[0].position: must be finite"
    );
    s.lights[0] = Light::point(DVec3::ZERO);
    s.lights[0].intensity.y = f64::INFINITY;
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "lights[0].intensity: must be finite"
    );
    s.lights.clear();
    s.camera.near = f64::INFINITY;
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "camera.near: must be finite, got inf"
    );
    s.camera.near = 0.1;
    s.objects[0].material = 7;
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "objects[0].material: no material with index 7"
    );
    s.objects[0].material = 0;
    s.objects[0].shape = Shape::Mesh(std::sync::Arc::new(crate::scene::Mesh {
        positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
        normals: vec![],
        triangles: vec![[0, 1, 3]],
    }));
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "objects[0].mesh: triangle 0 refers to vertex 3 (3 vertices)"
    );
    s.objects.clear();
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "objects: the scene needs at least one object"
    );
}
