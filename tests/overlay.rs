//! Overlays: the wireframe's hidden-line removal against the z-buffer,
//! mask tints, overlays that change nothing when off, and golden images
//! of a cube's wireframe seen along its diagonal and of a scene with
//! every gizmo.

use std::sync::Arc;

use glam::DVec3;
use scanline::golden::{assert_matches, Tolerance};
use scanline::overlay::{
    self, wire_segments, DepthTest, Edges, HiddenLines, OverlaySettings, Projector,
};
use scanline::{
    Camera, ImageSettings, Light, Material, Object, RenderSettings, Scene, Shading, Shape,
};

fn cube_scene() -> Scene {
    let mut m = Material::new("grey");
    m.ka = DVec3::splat(0.3);
    m.kd = DVec3::splat(0.6);
    let mut cube = Object::new(Shape::Cube { size: DVec3::ONE }, 0);
    cube.translate = DVec3::ZERO;
    Scene {
        image: ImageSettings {
            width: 128,
            height: 128,
            background: DVec3::new(0.05, 0.06, 0.08),
        },
        camera: Camera {
            eye: DVec3::splat(1.9),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 45.0,
            near: 0.1,
            far: 100.0,
        },
        render: RenderSettings {
            shading: Shading::Flat,
            threads: 1,
            ..RenderSettings::default()
        },
        ambient: DVec3::ONE,
        lights: vec![Light::directional(DVec3::new(-0.3, -1.0, -0.6))],
        materials: vec![m],
        objects: vec![cube],
        check: Default::default(),
        display: Default::default(),
        overlay: Default::default(),
    }
}

#[test]
fn a_cube_seen_along_its_diagonal_shows_exactly_its_nine_visible_edges() {
    let scene = cube_scene();
    let frame = scanline::render(&scene).unwrap();
    let proj = Projector::new(&scene);
    let test = DepthTest {
        depth: &frame.depth,
        width: frame.width,
        height: frame.height,
    };
    let segs = wire_segments(&scene, &proj, Some(&test), Edges::Creases);
    // The 12 edges of the cube, each with its visible and hidden length.
    let mut edges: Vec<(usize, (DVec3, DVec3), f64, f64)> = Vec::new();
    for s in &segs {
        match edges.iter_mut().find(|e| e.0 == s.edge) {
            Some(e) => {
                if s.visible {
                    e.2 += s.length();
                } else {
                    e.3 += s.length();
                }
            }
            None => edges.push((
                s.edge,
                s.world,
                if s.visible { s.length() } else { 0.0 },
                if s.visible { 0.0 } else { s.length() },
            )),
        }
    }
    assert_eq!(edges.len(), 12, "a cube has 12 crease edges");
    let far = DVec3::splat(-0.5);
    let mut visible = 0;
    for (_, (a, b), vis, hid) in &edges {
        let total = vis + hid;
        if *a == far || *b == far {
            // Behind the cube: not a pixel of it.
            assert!(
                *vis == 0.0 && *hid > 10.0,
                "hidden edge {a}–{b} shows {vis:.2} of {total:.2} px"
            );
        } else {
            assert!(
                *hid <= 0.5,
                "visible edge {a}–{b} hidden over {hid:.2} of {total:.2} px"
            );
            visible += 1;
        }
    }
    assert_eq!(visible, 9);
    let mut s = OverlaySettings::default();
    s.enable("creases").unwrap();
    let img = overlay::draw(&scene, &frame, &s).unwrap();
    assert_matches(
        "tests/golden/overlay/cube-diagonal-wireframe.png",
        &img,
        Tolerance::EXACT,
    );
    // Dashed hidden lines add the three back edges; "show" skips the test.
    s.hidden_lines = HiddenLines::Dashed;
    let dashed = overlay::draw(&scene, &frame, &s).unwrap();
    assert_ne!(dashed, img);
    let all = wire_segments(&scene, &proj, None, Edges::Creases);
    assert!(all.iter().all(|g| g.visible));
    // Every triangle edge: the six face diagonals too (three of them seen).
    let tri = wire_segments(&scene, &proj, Some(&test), Edges::All);
    let ids: std::collections::BTreeSet<usize> = tri.iter().map(|g| g.edge).collect();
    assert_eq!(ids.len(), 18);
}

#[test]
fn overlays_that_are_off_leave_the_image_alone() {
    let scene = cube_scene();
    let frame = scanline::render(&scene).unwrap();
    let img = overlay::draw(&scene, &frame, &OverlaySettings::default()).unwrap();
    assert_eq!(img, frame.to_rgb8());
}

#[test]
fn mask_tint_marks_only_shadowed_pixels() {
    let mut scene = cube_scene();
    scene.objects.push({
        let mut floor = Object::new(Shape::Plane { size: [6.0, 6.0] }, 0);
        floor.translate = DVec3::new(0.0, -0.5, 0.0);
        floor
    });
    scene.lights[0] = Light::directional(DVec3::new(0.9, -1.0, -0.1));
    scene.lights[0].shadow.enabled = true;
    scene.lights[0].shadow.map_size = Some(256);
    let frame = scanline::render(&scene).unwrap();
    let mut s = OverlaySettings::default();
    s.enable("masks").unwrap();
    s.labels = false;
    let img = overlay::draw(&scene, &frame, &s).unwrap();
    let plain = frame.to_rgb8();
    let mask = &frame.masks[0].mask;
    let (mut tinted, mut lit_same) = (0, 0);
    for (i, (a, b)) in img.pixels().zip(plain.pixels()).enumerate() {
        if frame.depth[i] > 0.0 && mask[i] == 0.0 {
            tinted += usize::from(a != b);
        }
        if mask[i] == 1.0 {
            assert_eq!(a, b, "a lit pixel changed");
            lit_same += 1;
        }
    }
    assert!(
        tinted > 100 && lit_same > 100,
        "{tinted} tinted, {lit_same} lit"
    );
}

#[test]
fn the_overlay_scene_matches_its_golden() {
    let scene = Scene::from_file("examples/scenes/overlay-gizmos.toml").unwrap();
    assert!(scene.overlay.any());
    let frame = scanline::render(&scene).unwrap();
    let img = overlay::draw(&scene, &frame, &scene.overlay).unwrap();
    assert_matches(
        "tests/golden/overlay/overlay-gizmos.png",
        &img,
        Tolerance::EXACT,
    );
}

#[test]
fn depth_visualisation_orders_near_and_far() {
    let scene = cube_scene();
    let frame = scanline::render(&scene).unwrap();
    let img = overlay::depth_image(&frame);
    let (lo, hi) = overlay::depth_range(&frame).unwrap();
    assert!(lo < hi);
    // The nearest covered pixel gets the ramp's near colour.
    let (i, _) = frame
        .depth
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    assert_eq!(img.as_raw()[i * 3..i * 3 + 3], overlay::ramp(0.0));
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
}

#[test]
fn the_projector_snaps_like_the_renderer() {
    // One triangle: the pixels the renderer covers are the spans the fill
    // gives for the projector's snapped vertices.
    let mut scene = cube_scene();
    let mesh = scanline::Mesh::with_computed_normals(
        vec![
            DVec3::new(-0.71, 0.33, 0.1),
            DVec3::new(0.52, -0.61, 0.3),
            DVec3::new(0.43, 0.77, -0.2),
        ],
        vec![[0, 1, 2]],
    );
    scene.objects = vec![Object::new(Shape::Mesh(Arc::new(mesh.clone())), 0)];
    scene.objects[0].two_sided = true;
    let frame = scanline::render(&scene).unwrap();
    let proj = Projector::new(&scene);
    let mvp = proj.mvp(&scene.objects[0]);
    let pts: Vec<_> = mesh
        .positions
        .iter()
        .map(|p| proj.snapped(Projector::clip_of(&mvp, *p)))
        .collect();
    let mut covered = vec![false; frame.depth.len()];
    scanline::internals::fill_polygon(&pts, (0, 128), 128, |y, a, b| {
        for x in a..b {
            covered[(y * 128 + x) as usize] = true;
        }
    });
    let drawn: Vec<bool> = frame.depth.iter().map(|d| *d > 0.0).collect();
    assert!(covered.iter().filter(|c| **c).count() > 500);
    assert_eq!(covered, drawn);
}

#[test]
fn a_directional_light_on_a_large_floor_still_gets_its_gizmo() {
    // The 12 × 12 floor made the arrows start far outside the picture, so
    // nothing was drawn; they are shortened until they start inside it.
    let mut scene = Scene::from_file("examples/scenes/shadows-directional.toml").unwrap();
    scene.image.width = 240;
    scene.image.height = 160;
    let frame = scanline::render(&scene).unwrap();
    let mut s = OverlaySettings::default();
    s.enable_list("lights,no-labels").unwrap();
    let img = overlay::draw(&scene, &frame, &s).unwrap();
    let plain = frame.to_rgb8();
    // The arrows are the lights' colour (L0: red): count strongly red
    // pixels that were not red before.
    let red = |p: &image::Rgb<u8>| p.0[0] > 200 && p.0[1] < 140 && p.0[2] < 120;
    let drawn = img
        .pixels()
        .zip(plain.pixels())
        .filter(|(a, b)| red(a) && !red(b))
        .count();
    assert!(drawn > 40, "{drawn} gizmo pixels");
}
