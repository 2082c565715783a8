//! The exact reference renderer (`scanline::reference`): the illumination
//! model's numbers at chosen pixels, computed by hand here; the
//! rasterizer's error against it falling as tessellation and shadow maps
//! get finer; refraction and total internal reflection against paths
//! traced by hand; every example scene; supersampling, threads and
//! degenerate input.
//!
//! Expected values are derived in the tests from the formulas of
//! `../shared/reference/illumination.md` and the scene geometry, never
//! copied from the reference's own output.

mod common;

use std::path::Path;

use glam::DVec3;
use scanline::reference::{render_exact, Options, Reference};
use scanline::Scene;

fn scene(toml: &str) -> Scene {
    Scene::from_toml_str(toml, Path::new("."), None).expect("test scene parses")
}

/// RMSE and largest difference of two frames' stored 8-bit images, in
/// levels (over all channels).
fn error(a: &scanline::Frame, b: &scanline::Frame) -> (f64, u8) {
    let (a, b) = (a.to_rgb8(), b.to_rgb8());
    let (mut sum, mut max) = (0.0f64, 0u8);
    for (pa, pb) in a.as_raw().iter().zip(b.as_raw()) {
        let d = pa.abs_diff(*pb);
        sum += f64::from(d) * f64::from(d);
        max = max.max(d);
    }
    ((sum / a.as_raw().len() as f64).sqrt(), max)
}

fn pixel(frame: &scanline::Frame, x: u32, y: u32) -> [f32; 3] {
    frame.color[(y * frame.width + x) as usize]
}

fn assert_grey(got: [f32; 3], want: f64, what: &str) {
    for c in got {
        assert!(
            (f64::from(c) - want).abs() < 1e-6,
            "{what}: {got:?}, want {want}"
        );
    }
}

/// A unit sphere seen head-on from z = 5 on an odd image, so that the
/// centre pixel's ray is the view axis and meets the sphere at (0, 0, 1)
/// with N = V = +Z.
const HEAD_ON: &str = r#"
[image]
width = 33
height = 33
[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
fov_y = 30.0
[render]
shading = "flat"
[ambient]
intensity = 0.25
# L at 60° from N in the XZ plane: to_light = (sin 60°, 0, cos 60°).
[[lights]]
type = "directional"
direction = [-0.8660254037844386, 0.0, -0.5]
# On the axis, 3 from the surface: f(3) = 1/(1 + 3²) = 0.1; L = N = V = H.
[[lights]]
type = "point"
position = [0.0, 0.0, 4.0]
attenuation = [1.0, 0.0, 1.0]
[materials.m]
ka = 0.2
kd = 0.8
ks = 0.5
shininess = 10.0
[[objects]]
sphere = { radius = 1.0, segments = 6, rings = 3 }
material = "m"
"#;

#[test]
fn sphere_head_on_centre_pixel_is_the_model_by_hand() {
    let frame = render_exact(&scene(HEAD_ON), 1).unwrap();
    // ambient k_a·I_a = 0.2·0.25; the directional light: Lambert at 60°
    // k_d·cos 60° = 0.8·0.5 = 0.4 (illumination.md), and H halfway
    // between L and V at 30° from N: k_s·cos³⁰°^10 = 0.5·(3/4)^5; the point
    // light: f(3)·(k_d + k_s) = 0.1·1.3 (specular with N = H is k_s·I_L).
    let want = 0.2 * 0.25 + 0.8 * 0.5 + 0.5 * 0.75f64.powi(5) + 0.1 * (0.8 + 0.5);
    assert_grey(pixel(&frame, 16, 16), want, "centre");
    // Stored: round(255·I).
    let stored = frame.to_rgb8();
    assert_eq!(
        stored.get_pixel(16, 16).0,
        [(255.0 * want).round() as u8; 3]
    );
    // Depth 1/w at the sphere's front: w = 5 − 1 = 4. A corner sees the
    // background (black, depth 0).
    assert_eq!(frame.depth[16 * 33 + 16], 0.25);
    assert_eq!(frame.depth[0], 0.0);
    assert_eq!(pixel(&frame, 0, 0), [0.0; 3]);
    // The `shading` and `segments` of the scene do not matter.
    let phong = scene(
        &HEAD_ON
            .replace("\"flat\"", "\"phong\"")
            .replace("segments = 6", "segments = 200"),
    );
    assert_eq!(render_exact(&phong, 1).unwrap().color, frame.color);
}

/// A spot light 2 above a floor, pointing down with a 30° cone and
/// Warn exponent 2, seen by a camera straight above (the image's up is
/// −Z): on the centre row the pixel at column c sees the floor at
/// x = 6·tan 20°·((c + ½)/100.5 − 1), z = 0.
const SPOT: &str = r#"
[image]
width = 201
height = 201
[camera]
eye = [0.0, 6.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov_y = 40.0
[ambient]
intensity = 0.5
[[lights]]
type = "spot"
position = [0.0, 2.0, 0.0]
direction = [0.0, -1.0, 0.0]
cone = 30.0
falloff = 2.0
shadows = true
[materials.floor]
ka = 0.1
kd = 0.8
[[objects]]
plane = { size = [20.0, 20.0] }
material = "floor"
"#;

#[test]
fn spot_cone_edge_by_hand() {
    let frame = render_exact(&scene(SPOT), 1).unwrap();
    let t = libm::tan(20f64.to_radians());
    let floor_x = |c: u32| 6.0 * t * ((f64::from(c) + 0.5) / 100.5 - 1.0);
    // Inside the cone when −L·D = 2/d ≥ cos 30°, d = √(4 + x²): up to
    // x = 2·tan 30°.
    let edge = 2.0 * libm::tan(30f64.to_radians());
    let inside = (100..201)
        .take_while(|&c| floor_x(c) <= edge)
        .last()
        .unwrap();
    let outside = inside + 1;
    assert!(edge - floor_x(inside) > 1e-6 && floor_x(outside) - edge > 1e-6);
    let mask = &frame.masks[0].mask;
    for c in [100, inside - 10, inside] {
        let x = floor_x(c);
        let d = (4.0 + x * x).sqrt();
        let cos = 2.0 / d; // −L·D, and N·L (N = +Y)
                           // k_a·I_a + f·I_L·(−L·D)^p·k_d·(N·L), f = 1.
        let want = 0.1 * 0.5 + cos * cos * 0.8 * cos;
        assert_grey(pixel(&frame, c, 100), want, &format!("inside, column {c}"));
        assert_eq!(mask[(100 * 201 + c) as usize], 1.0, "lit inside");
    }
    for c in [outside, outside + 10, 200] {
        assert_grey(
            pixel(&frame, c, 100),
            0.1 * 0.5,
            &format!("outside, column {c}"),
        );
        assert_eq!(
            mask[(100 * 201 + c) as usize],
            0.0,
            "outside the cone: mask 0"
        );
    }
}

/// A rectangular area light 2 above the floor over [−½, ½]², emitting
/// down, and a one-sided opaque half-plane at height 1 over x < 0 facing
/// down (so the camera above sees its back: culled, but it casts shadows).
/// From the floor point (0, 0, 0) the segment to an emitter at x = e
/// crosses height 1 at x = e/2: exactly the emitters with e < 0 are hidden.
const PENUMBRA: &str = r#"
[image]
width = 33
height = 33
[camera]
eye = [0.0, 3.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov_y = 30.0
[ambient]
intensity = 0.5
[[lights]]
type = "area"
position = [0.0, 2.0, 0.0]
u = [1.0, 0.0, 0.0]
v = [0.0, 0.0, 1.0]
samples = [3, 2]
attenuation = [1.0, 0.0, 0.5]
intensity = 1.5
shadows = true
[materials.floor]
ka = 0.2
kd = 0.8
[[objects]]
plane = { size = [10.0, 10.0] }
material = "floor"
[[objects]]
plane = { size = [4.0, 4.0] }
material = "floor"
translate = [-2.0, 1.0, 0.0]
rotate = [180.0, 0.0, 0.0]
"#;

#[test]
fn area_light_penumbra_centre_by_hand() {
    let frame = render_exact(&scene(PENUMBRA), 1).unwrap();
    let centre = (16 * 33 + 16) as usize;
    // 32 × 32 emitters at cell centres, none at e = 0: half are hidden.
    assert_eq!(frame.masks[0].mask[centre], 0.5);
    // The unshadowed term: every emitter of I_L/1024 with its own
    // attenuation (u × v = −Y: it emits down, to the floor), times the mask.
    let mut term = 0.0;
    for j in 0..32 {
        for i in 0..32 {
            let a = (f64::from(i) + 0.5) / 32.0 - 0.5;
            let b = (f64::from(j) + 0.5) / 32.0 - 0.5;
            let e = DVec3::new(a, 2.0, b);
            let d = e.length();
            let f = (1.0 / (1.0 + 0.5 * d * d)).min(1.0);
            term += 1.5 / 1024.0 * f * 0.8 * (e.y / d);
        }
    }
    let want = 0.2 * 0.5 + 0.5 * term;
    assert_grey(frame.color[centre], want, "penumbra centre");
    // The light's `samples` do not matter.
    let coarse = scene(&PENUMBRA.replace("samples = [3, 2]", "samples = [1, 1]"));
    assert_eq!(render_exact(&coarse, 1).unwrap().color, frame.color);
}

/// The shading-phong example's sphere at a smaller size, tessellated with
/// `segments` around and `segments/2` rings. Not 160 × 120: there, by the
/// symmetry of the set-up, eight pixel centres lie 0.003 pixel inside the
/// silhouette (radius 42.7172 px), within the inscribed polygon's sagitta
/// up to 256 segments, so the rasterizer leaves them out at every
/// tessellation tried (a plateau of 1.4 levels that says nothing about
/// shading).
fn phong_sphere(segments: u32) -> Scene {
    let mut s = Scene::from_file("examples/scenes/shading-phong.toml").unwrap();
    s.image.width = 200;
    s.image.height = 150;
    if let scanline::Shape::Sphere {
        segments: sg,
        rings,
        ..
    } = &mut s.objects[0].shape
    {
        *sg = segments;
        *rings = segments / 2;
    }
    s
}

#[test]
fn phong_error_falls_with_tessellation_and_is_below_a_level_at_256() {
    let exact = render_exact(&phong_sphere(24), 1).unwrap();
    let mut last = f64::INFINITY;
    let mut figures = Vec::new();
    for segments in [8, 16, 32, 64, 128, 256] {
        let raster = scanline::render(&phong_sphere(segments)).unwrap();
        let (rmse, max) = error(&raster, &exact);
        figures.push((segments, rmse, max));
        assert!(rmse < last, "RMSE must fall: {figures:?}");
        last = rmse;
    }
    eprintln!("(segments, RMSE, max) against the reference: {figures:?}");
    assert!(last < 1.0, "256 segments: {figures:?}");
    assert!(figures[0].1 > 10.0 * last, "{figures:?}");
}

/// A sphere over a floor under a shadow-casting point light.
fn shadowed(map: u32) -> Scene {
    scene(&format!(
        r#"
[image]
width = 200
height = 150
[camera]
eye = [0.0, 3.0, 5.0]
target = [0.0, 0.5, 0.0]
fov_y = 40.0
[render]
shading = "phong"
[ambient]
intensity = 0.3
[[lights]]
type = "point"
position = [1.5, 4.0, 1.0]
shadows = true
shadow_map = {map}
[materials.m]
ka = 0.3
kd = 0.7
[[objects]]
plane = {{ size = [8.0, 8.0] }}
material = "m"
[[objects]]
sphere = {{ radius = 0.7, segments = 128, rings = 64 }}
material = "m"
translate = [0.0, 0.9, 0.0]
"#
    ))
}

/// The fraction of pixels visible in both frames whose lit state
/// (mask ≥ 0.5) differs.
fn mask_disagreement(a: &scanline::Frame, b: &scanline::Frame) -> f64 {
    let (ma, mb) = (&a.masks[0].mask, &b.masks[0].mask);
    let (mut differ, mut visible) = (0usize, 0usize);
    for i in 0..ma.len() {
        if a.depth[i] > 0.0 && b.depth[i] > 0.0 {
            visible += 1;
            differ += usize::from((ma[i] >= 0.5) != (mb[i] >= 0.5));
        }
    }
    differ as f64 / visible as f64
}

#[test]
fn shadow_mask_disagreement_falls_with_the_map_size() {
    let exact = render_exact(&shadowed(1024), 1).unwrap();
    let mut figures = Vec::new();
    for map in [16, 64, 256, 1024, 4096] {
        let raster = scanline::render(&shadowed(map)).unwrap();
        figures.push((map, mask_disagreement(&raster, &exact)));
    }
    eprintln!("mask disagreement by shadow_map: {figures:?}");
    for w in figures.windows(2) {
        assert!(w[1].1 < w[0].1, "must fall: {figures:?}");
    }
    // At 4096 texels only pixels at the shadow's edge may differ.
    assert!(figures[4].1 < 0.002, "{figures:?}");
    assert!(figures[0].1 > 10.0 * figures[4].1, "{figures:?}");
}

/// A two-sided glass sphere (k_t 0.8, η 1.5) at the origin, seen from
/// z = 5, before a matte wall at z = −3 lit by a point light in front of
/// it. The glass has only an ambient term, so its I_reflect is k_a·I_a
/// at both faces whatever the light; the wall's colour depends on where
/// the ray meets it.
const LENS: &str = r#"
[image]
width = 65
height = 65
[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
fov_y = 30.0
[ambient]
intensity = 0.5
[[lights]]
type = "point"
position = [0.3, 0.2, -1.0]
attenuation = [1.0, 0.0, 1.0]
[materials.glass]
ka = 0.1
kt = 0.8
ior = 1.5
[materials.wall]
ka = 0.2
kd = [0.9, 0.6, 0.3]
[[objects]]
sphere = { radius = 1.0 }
material = "glass"
two_sided = true
[[objects]]
plane = { size = [40.0, 40.0] }
material = "wall"
translate = [0.0, 0.0, -3.0]
rotate = [90.0, 0.0, 0.0]
"#;

/// Snell by hand, vector form: `d` unit incoming, `n` unit normal facing
/// the incoming side, `eta` = η_i/η_r.
fn refract_by_hand(d: DVec3, n: DVec3, eta: f64) -> DVec3 {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    assert!(sin2_t <= 1.0, "no TIR on this path");
    (d * eta + n * (eta * cos_i - (1.0 - sin2_t).sqrt())).normalize()
}

/// The far intersection of a ray from inside the unit sphere.
fn exit_unit_sphere(p: DVec3, d: DVec3) -> DVec3 {
    let b = p.dot(d);
    let t = -b + (b * b - p.length_squared() + 1.0).sqrt();
    p + d * t
}

#[test]
fn glass_sphere_refracts_as_snell_says() {
    let frame = render_exact(&scene(LENS), 1).unwrap();
    let (kt, glass) = (0.8, 0.1 * 0.5);
    // The wall's colour at (x, y, −3): k_a·I_a + k_d·f(d)·(N·L), N = +Z.
    let wall = |q: DVec3| {
        let to = DVec3::new(0.3, 0.2, -1.0) - q;
        let d = to.length();
        let f = (1.0 / (1.0 + d * d)).min(1.0);
        DVec3::new(0.9, 0.6, 0.3) * (f * to.z / d) + DVec3::splat(0.1)
    };
    let through = |w: DVec3| {
        let back = DVec3::splat(glass) * (1.0 - kt) + w * kt;
        DVec3::splat(glass) * (1.0 - kt) + back * kt
    };
    // The centre ray meets both faces at normal incidence: straight through
    // to the wall's point (0, 0, −3).
    let centre = frame.color[32 * 65 + 32];
    let want = through(wall(DVec3::new(0.0, 0.0, -3.0)));
    for k in 0..3 {
        assert!(
            (f64::from(centre[k]) - want[k]).abs() < 1e-6,
            "{centre:?} vs {want}"
        );
    }
    // Off-centre pixels: the ray through the pixel centre, refracted in
    // (1 → 1.5) and out (1.5 → 1) by hand, to the wall.
    let t = libm::tan(15f64.to_radians());
    for (x, y) in [(40u32, 32u32), (36, 27), (29, 41)] {
        let nx = (f64::from(x) + 0.5) / 32.5 - 1.0;
        let ny = 1.0 - (f64::from(y) + 0.5) / 32.5;
        let eye = DVec3::new(0.0, 0.0, 5.0);
        let d = DVec3::new(nx * t, ny * t, -1.0).normalize();
        let b = eye.dot(d);
        let p = eye + d * (-b - (b * b - eye.length_squared() + 1.0).sqrt());
        let inside = refract_by_hand(d, p, 1.0 / 1.5);
        let q = exit_unit_sphere(p, inside);
        let out = refract_by_hand(inside, -q, 1.5);
        let w = q + out * ((-3.0 - q.z) / out.z);
        let want = through(wall(w));
        let got = frame.color[(y * 65 + x) as usize];
        for k in 0..3 {
            assert!(
                (f64::from(got[k]) - want[k]).abs() < 1e-6,
                "pixel {x},{y}: {got:?} vs {want}"
            );
        }
        // And it is not what the straight ray would see.
        let straight = through(wall(eye + d * ((-3.0 - 5.0) / d.z)));
        assert!(
            (straight - want).abs().max_element() > 1e-3,
            "pixel {x},{y} bends"
        );
    }
}

/// An air bubble (η 1) in a medium of η 1.5: entering it, a ray beyond the
/// critical angle asin(1/1.5) is totally reflected. The bubble is seen on
/// the background only, with an ambient-only I_reflect.
const BUBBLE: &str = r#"
[image]
width = 101
height = 101
background = [0.0, 0.4, 1.0]
[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
fov_y = 30.0
[render]
medium_ior = 1.5
[ambient]
intensity = 1.0
[materials.air]
ka = [0.6, 0.3, 0.1]
kt = 0.9
ior = 1.0
[[objects]]
sphere = { radius = 1.0 }
material = "air"
two_sided = true
"#;

#[test]
fn total_internal_reflection_where_the_formula_says() {
    let frame = render_exact(&scene(BUBBLE), 1).unwrap();
    let (kt, r, bg) = (0.9, DVec3::new(0.6, 0.3, 0.1), DVec3::new(0.0, 0.4, 1.0));
    let t = libm::tan(15f64.to_radians());
    let eye = DVec3::new(0.0, 0.0, 5.0);
    let (mut tir, mut through) = (0, 0);
    for x in 50..101u32 {
        let nx = (f64::from(x) + 0.5) / 50.5 - 1.0;
        let d = DVec3::new(nx * t, 0.0, -1.0).normalize();
        // The ray's distance from the centre b = r·sin θ_i.
        let b = (eye - d * eye.dot(d)).length();
        let got = DVec3::from(frame.color[(50 * 101 + x) as usize].map(f64::from));
        if b >= 1.0 - 1e-6 {
            continue; // misses (or grazes) the bubble
        }
        let sin_i = b;
        if 1.5 * sin_i > 1.0 + 1e-6 {
            // TIR: I_trans = I_reflect, so I = I_reflect = k_a·I_a.
            assert!((got - r).abs().max_element() < 1e-6, "column {x}: {got}");
            tir += 1;
        } else if 1.5 * sin_i < 1.0 - 1e-6 {
            // Into the bubble, out of its back (η 1/1.5, never TIR), on to
            // the background.
            let back = r * (1.0 - kt) + bg * kt;
            let want = r * (1.0 - kt) + back * kt;
            assert!((got - want).abs().max_element() < 1e-6, "column {x}: {got}");
            through += 1;
        }
    }
    assert!(tir >= 4 && through >= 8, "tir {tir}, through {through}");
}

#[test]
fn every_example_scene_renders_exactly_without_nan_and_close_where_expected() {
    // (scene, image divisor, largest RMSE in 8-bit levels against the
    // rasterizer, why). The sizes are divided to keep the test quick; the
    // bounds are about 1.5× the figures measured at that size.
    let cases: &[(&str, u32, f64, &str)] = &[
        (
            "default",
            4,
            2.5,
            "Phong; silhouettes and the 24-ring torus",
        ),
        ("display-exposure-srgb", 4, 3.5, "Gouraud, 48 segments"),
        (
            "display-log8",
            4,
            3.2,
            "Phong through 8 levels: a level is ~30",
        ),
        ("display-log8-ordered", 4, 3.0, "as display-log8, dithered"),
        (
            "display-log8-floyd-steinberg",
            4,
            27.0,
            "error diffusion: chaotic",
        ),
        (
            "explain-clip",
            1,
            36.0,
            "Gouraud over the floor's two large triangles",
        ),
        ("explain-fill", 1, 7.0, "Gouraud on a small image"),
        (
            "explain-shade",
            2,
            4.0,
            "Phong through 64 levels, a PCF shadow edge",
        ),
        (
            "glass-panes",
            4,
            4.5,
            "screen-space shift through the slabs",
        ),
        (
            "glass-sphere",
            4,
            19.0,
            "the screen-space march through the lens",
        ),
        (
            "obj-lights",
            4,
            0.5,
            "Phong on meshes: exact but for rounding",
        ),
        ("overlay-gizmos", 4, 6.5, "a 12-segment sphere"),
        (
            "perspective-interpolation",
            4,
            70.0,
            "Gouraud over two triangles",
        ),
        (
            "polygon-holes",
            4,
            7.5,
            "edges of the extruded letter at 80 × 60",
        ),
        ("screen-interpolation", 4, 98.0, "Gouraud, screen-linear"),
        ("shading-flat", 4, 14.0, "flat facets"),
        ("shading-gouraud", 4, 11.0, "Gouraud, 24 segments"),
        ("shading-phong", 4, 8.5, "Phong, 24 segments"),
        ("shadows-area", 8, 1.5, "6×6 emitters against 32×32"),
        (
            "shadows-directional",
            4,
            3.6,
            "Gouraud highlight, shadow edges",
        ),
        ("shadows-point", 4, 1.0, "shadow edges"),
        ("shadows-spot", 4, 2.6, "silhouettes, shadow edges"),
        ("spectral-lamps", 4, 0.5, "Phong on spheres under two lamps"),
        (
            "spectrum-strip",
            2,
            0.5,
            "flat bars under ambient light: exact",
        ),
        (
            "terrain",
            4,
            6.0,
            "the terrain's own mesh, shaded per vertex",
        ),
        (
            "tessellation-adaptive",
            4,
            7.5,
            "adaptive for the full size, seen at 80 × 60",
        ),
        ("two-sided", 4, 0.5, "Phong; the 24-segment lantern"),
    ];
    let dir = Path::new("examples/scenes");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut listed: Vec<String> = cases.iter().map(|c| c.0.to_string()).collect();
    listed.sort();
    assert_eq!(names, listed, "every example scene has a case");
    let mut report = Vec::new();
    for &(name, div, bound, why) in cases {
        let mut s = Scene::from_file(dir.join(format!("{name}.toml"))).unwrap();
        s.image.width /= div;
        s.image.height /= div;
        let exact = render_exact(&s, 1).unwrap();
        for (i, c) in exact.color.iter().enumerate() {
            assert!(
                c.iter().all(|v| (0.0..=1.0).contains(v)),
                "{name}: colour {c:?} at {i}"
            );
        }
        assert!(
            exact.depth.iter().all(|q| q.is_finite() && *q >= 0.0),
            "{name}: depth"
        );
        for m in &exact.masks {
            assert!(
                m.mask.iter().all(|v| (0.0..=1.0).contains(v)),
                "{name}: mask"
            );
        }
        let raster = scanline::render(&s).unwrap();
        assert_eq!(
            exact.masks.len(),
            raster.masks.len(),
            "{name}: one mask per casting light"
        );
        let (rmse, max) = error(&raster, &exact);
        report.push(format!("{name}: RMSE {rmse:.3}, max {max}"));
        assert!(
            rmse <= bound,
            "{name} ({why}): RMSE {rmse} > {bound}; {report:?}"
        );
    }
    eprintln!("{}", report.join("\n"));
}

#[test]
fn the_limit_of_the_rasterizer_is_the_reference() {
    // With the approximations taken away — per-pixel shading and a very
    // fine tessellation — the rasterizer agrees with the reference within
    // one level everywhere but at a few silhouette pixels.
    let mut s = Scene::from_file("examples/scenes/default.toml").unwrap();
    s.image.width = 320;
    s.image.height = 240;
    for o in &mut s.objects {
        match &mut o.shape {
            scanline::Shape::Sphere {
                segments, rings, ..
            }
            | scanline::Shape::Torus {
                segments, rings, ..
            } => {
                *segments = 512;
                *rings = 256;
            }
            _ => {}
        }
    }
    let (a, b) = (scanline::render(&s).unwrap(), render_exact(&s, 1).unwrap());
    let (ia, ib) = (a.to_rgb8(), b.to_rgb8());
    let over = ia
        .pixels()
        .zip(ib.pixels())
        .filter(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > 1))
        .count();
    let (rmse, _) = error(&a, &b);
    assert!(over <= 20, "{over} pixels more than a level apart");
    assert!(rmse < 0.3, "RMSE {rmse}");
    // The perspective-interpolation floor is two triangles: Phong makes it
    // exact.
    let mut s = Scene::from_file("examples/scenes/perspective-interpolation.toml").unwrap();
    s.image.width = 200;
    s.image.height = 150;
    s.render.shading = scanline::Shading::Phong;
    let (rmse, _) = error(
        &scanline::render(&s).unwrap(),
        &render_exact(&s, 1).unwrap(),
    );
    assert!(rmse < 0.3, "RMSE {rmse}");
}

/// A wall covering x ≥ 0 seen head-on on an odd image: its edge runs
/// through the middle of column 16.
const HALF: &str = r#"
[image]
width = 33
height = 9
background = [0.2, 0.2, 0.2]
[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
fov_y = 20.0
[ambient]
intensity = 1.0
[materials.m]
ka = [1.0, 0.6, 0.0]
[[objects]]
plane = { size = [8.0, 8.0] }
material = "m"
translate = [4.0, 0.0, 0.0]
rotate = [90.0, 0.0, 0.0]
"#;

#[test]
fn supersampling_averages_an_ordered_grid() {
    let s = scene(HALF);
    let one = render_exact(&s, 1).unwrap();
    // n = 1: the centre ray of column 16 lies on the edge (inclusive).
    assert_eq!(pixel(&one, 16, 4), [1.0, 0.6, 0.0]);
    assert_eq!(pixel(&one, 15, 4), [0.2; 3]);
    // n = 2 and 4: half the samples of column 16 are left of the edge.
    for n in [2, 4] {
        let f = render_exact(&s, n).unwrap();
        let want = [0.6, 0.4, 0.1];
        for (g, w) in pixel(&f, 16, 4).iter().zip(want) {
            assert!((f64::from(*g) - w).abs() < 1e-7, "n = {n}");
        }
        assert_eq!(pixel(&f, 17, 4), [1.0, 0.6, 0.0]);
        assert_eq!(pixel(&f, 15, 4), [0.2; 3]);
        // The depth is the nearest of the samples', 1/5.
        assert_eq!(f.depth[4 * 33 + 16], 0.2);
    }
    assert!(render_exact(&s, 0).is_err());
    assert!(Reference::new(&s, Options::DEFAULT.with_area_grid(8)).is_err());
}

#[test]
fn the_frame_does_not_depend_on_the_thread_count() {
    let mut s = Scene::from_file("examples/scenes/glass-panes.toml").unwrap();
    s.image.width = 96;
    s.image.height = 64;
    let one = Reference::new(&s, Options::DEFAULT)
        .unwrap()
        .with_threads(1)
        .render();
    let three = Reference::new(&s, Options::DEFAULT)
        .unwrap()
        .with_threads(3)
        .render();
    assert_eq!(one.color, three.color);
    assert_eq!(one.depth, three.depth);
    assert_eq!(one.masks, three.masks);
}

#[test]
fn degenerate_scenes_give_no_nan() {
    let text = r#"
[image]
width = 24
height = 18
[camera]
eye = [0.0, 0.5, 0.0]
target = [0.0, 0.5, -1.0]
fov_y = 120.0
near = 0.01
[ambient]
intensity = 0.3
[[lights]]
type = "point"
position = [0.0, 0.0, 0.0]
attenuation = [0.0, 0.0, 1.0]
shadows = true
[[lights]]
type = "area"
position = [0.0, 0.0, -2.0]
u = [1.0, 0.0, 0.0]
shadows = true
samples = [4, 1]
[[lights]]
type = "directional"
direction = [0.0, -1.0, 0.0]
shadows = true
[materials.m]
ka = 0.5
kd = 0.8
ks = 1.0
shininess = 0.0
[materials.g]
kd = 0.3
kt = 0.5
ior = 0.01
thickness = 0.0
[[objects]]
sphere = { radius = 2.0 }
material = "m"
two_sided = true
[[objects]]
plane = { size = [3.0, 3.0] }
material = "g"
two_sided = true
[[objects]]
torus = { major_radius = 0.2, minor_radius = 0.4 }
material = "g"
translate = [0.0, 0.5, -1.2]
[[objects]]
cylinder = { radius = 0.3, height = 0.0001 }
material = "m"
translate = [0.5, 0.0, -1.0]
scale = [1.0, -1.0, 1.0]
[[objects]]
cube = { size = [0.5, 1e-9, 0.5] }
material = "g"
translate = [-0.5, 0.5, -1.0]
"#;
    // The eye inside a two-sided sphere, a light on the floor plane (and on
    // the sphere's centre), a segment light, glass with η near 0 and zero
    // thickness, a spindle torus, a mirrored flat cylinder, a flat box.
    let frame = render_exact(&scene(text), 2).unwrap();
    assert!(frame
        .color
        .iter()
        .flatten()
        .all(|v| (0.0..=1.0).contains(v)));
    assert!(frame.depth.iter().all(|q| q.is_finite()));
    assert!(frame
        .masks
        .iter()
        .all(|m| m.mask.iter().all(|v| v.is_finite())));
    // Inside the two-sided sphere every ray meets something.
    assert!(frame.depth.iter().all(|q| *q > 0.0));
}

#[test]
fn a_mesh_with_missing_and_zero_normals() {
    use std::sync::Arc;
    let mut s = scene(HEAD_ON);
    let mesh = scanline::Mesh {
        positions: vec![
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(-1.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 0.0),
        ],
        normals: vec![DVec3::ZERO; 5],
        triangles: vec![[0, 1, 2], [0, 2, 3], [4, 4, 4]],
    };
    s.objects[0].shape = scanline::Shape::Mesh(Arc::new(mesh));
    let frame = render_exact(&s, 1).unwrap();
    // A flat square facing +Z at z = 0: the normals are repaired to +Z and
    // the centre sees it at depth 1/5 with N = +Z, as on the sphere but
    // with the point light 4 away: f(4) = 1/17.
    let want = 0.2 * 0.25 + 0.8 * 0.5 + 0.5 * 0.75f64.powi(5) + (0.8 + 0.5) / 17.0;
    assert_grey(pixel(&frame, 16, 16), want, "mesh centre");
    assert_eq!(frame.depth[16 * 33 + 16], 0.2);
}

#[test]
fn cli_render_exact_writes_the_reference_through_the_display_stage() {
    let dir = common::TempDir::new("reference", "cli");
    let scene_path = dir.join("scene.toml");
    std::fs::write(&scene_path, SPOT.replace("201", "41")).unwrap();
    let out = common::run(
        dir.path(),
        &[
            "render",
            "scene.toml",
            "--exact",
            "-o",
            "exact.png",
            "--masks",
            "masks",
        ],
    );
    assert_eq!(common::code(&out), 0, "{}", common::stderr(&out));
    let written = image::open(dir.join("exact.png")).unwrap().to_rgb8();
    let s = Scene::from_file(&scene_path).unwrap();
    let frame = render_exact(&s, 1).unwrap();
    assert_eq!(
        written,
        frame.to_rgb8(),
        "the same pixels as the library's reference"
    );
    let mask = image::open(dir.join("masks/light-0.png"))
        .unwrap()
        .to_luma8();
    assert_eq!(mask, frame.masks[0].mask_image(41, 41));
    // Not the rasterizer's image: the spot's cone edge is polygonal there
    // (two triangles, Gouraud).
    let out = common::run(dir.path(), &["render", "scene.toml", "-o", "raster.png"]);
    assert_eq!(common::code(&out), 0);
    let raster = image::open(dir.join("raster.png")).unwrap().to_rgb8();
    assert_ne!(raster, written);
    // The reference has no shading layers: asking for them is an error.
    let out = common::run(
        dir.path(),
        &[
            "render",
            "scene.toml",
            "--exact",
            "--layers",
            "l",
            "-o",
            "x.png",
        ],
    );
    assert_eq!(common::code(&out), 2);
    assert_eq!(
        common::stderr(&out).trim().lines().count(),
        1,
        "{}",
        common::stderr(&out)
    );
    assert!(!dir.join("x.png").exists());
}
