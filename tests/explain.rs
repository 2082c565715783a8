//! `scanline explain`: the frames of a triangle's fill list the active
//! edges and spans computed by hand here; every kind of triangle (drawn,
//! culled, clipped, rejected, tiny) gets at least five frames that say
//! what happened; the fragments are the renderer's own pixels; the GIF is
//! deterministic and its first and last frames match goldens.

use std::sync::Arc;

use glam::DVec3;
use scanline::explain::{encode_gif, explain_triangle, story, ClipOutcome};
use scanline::golden::{assert_matches, Tolerance};
use scanline::internals::FillPath;
use scanline::{
    Camera, ImageSettings, Light, Material, Mesh, Object, RenderSettings, Scene, Shading, Shape,
};

/// A 16×16 image, a 90° camera at the origin looking down −Z: a point
/// (x, y, −1) lands on pixel coordinates ((x + 1)·8, (1 − y)·8).
fn scene_with(tris: Vec<[DVec3; 3]>, shading: Shading) -> Scene {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for t in tris {
        let b = positions.len() as u32;
        positions.extend(t);
        triangles.push([b, b + 1, b + 2]);
    }
    let mesh = Mesh::with_computed_normals(positions, triangles);
    let mut m = Material::new("m");
    m.ka = DVec3::splat(0.2);
    m.kd = DVec3::new(0.8, 0.5, 0.3);
    Scene {
        image: ImageSettings {
            width: 16,
            height: 16,
            background: DVec3::ZERO,
        },
        camera: Camera {
            eye: DVec3::ZERO,
            target: DVec3::NEG_Z,
            up: DVec3::Y,
            fov_y: 90.0,
            near: 0.1,
            far: 100.0,
        },
        render: RenderSettings {
            shading,
            threads: 1,
            ..RenderSettings::default()
        },
        ambient: DVec3::ONE,
        lights: vec![Light::point(DVec3::new(0.0, 0.0, 1.0))],
        materials: vec![m],
        objects: vec![Object::new(Shape::Mesh(Arc::new(mesh)), 0)],
        check: Default::default(),
        display: Default::default(),
        overlay: Default::default(),
    }
}

/// The world point at z = −1 seen at pixel coordinates (sx, sy).
fn at(sx: f64, sy: f64) -> DVec3 {
    DVec3::new(sx / 8.0 - 1.0, 1.0 - sy / 8.0, -1.0)
}

/// By hand: the DDA state of the edge from `top` to `bottom` (pixel
/// coordinates, exact in 1/256) on scan line `row`: crossing − ½ =
/// q + r/d with d = 256·dy, N = (x0 − 128)·dy + (yc − y0)·dx.
fn by_hand(top: (i64, i64), bottom: (i64, i64), row: i64) -> (i64, i64, i64, i64) {
    let (x0, y0) = (top.0 * 256 / 2, top.1 * 256 / 2);
    let (x1, y1) = (bottom.0 * 256 / 2, bottom.1 * 256 / 2);
    let (dx, dy) = (x1 - x0, y1 - y0);
    let yc = row * 256 + 128;
    let n = (x0 - 128) * dy + (yc - y0) * dx;
    let d = 256 * dy;
    let q = n.div_euclid(d);
    let r = n.rem_euclid(d);
    (q, r, d, q + i64::from(r > 0))
}

#[test]
fn the_frames_list_the_active_edges_and_spans_computed_by_hand() {
    // Screen vertices (2, 1), (4, 11), (12.5, 6): counter-clockwise in the
    // world, so a front face. Coordinates below are in half pixels.
    let (a, b, c) = ((4, 2), (8, 22), (25, 12));
    let scene = scene_with(
        vec![[at(2.0, 1.0), at(4.0, 11.0), at(12.5, 6.0)]],
        Shading::Gouraud,
    );
    let ex = explain_triangle(&scene, 0, 0, "hand").unwrap();
    let titles: Vec<&str> = ex.frames.iter().map(|f| f.title.as_str()).collect();
    assert_eq!(
        titles[..3],
        [
            "the scene: object 0, triangle 0",
            "projection, clipping and culling",
            "the edge table"
        ]
    );
    assert_eq!(titles.last(), Some(&"summary"));
    // The edge table, by first scan line: v0→v1 and v2→v0 start on row 1,
    // v1→v2 on row 6 (the centre of row 6 is below y = 6).
    let table = &ex.frames[2].text;
    let line_with = |lines: &[String], s: &str| lines.iter().any(|l| l.contains(s));
    assert!(line_with(table, "e0 v0→v1  rows 1..11"), "{table:#?}");
    assert!(line_with(table, "e1 v2→v0  rows 1..6"), "{table:#?}");
    assert!(line_with(table, "e2 v1→v2  rows 6..11"), "{table:#?}");
    assert!(line_with(table, "the walk"));
    // Rows 1..=10, one frame each, each listing its active edges with the
    // exact crossing q + r/d and the span between them.
    for row in 1..=10i64 {
        let f = ex
            .frames
            .iter()
            .find(|f| f.title.starts_with(&format!("scan line {row} (")))
            .unwrap_or_else(|| panic!("no frame for scan line {row}: {titles:?}"));
        let left = by_hand(a, b, row);
        let (right, name) = if row < 6 {
            (by_hand(a, c, row), "e1 v2→v0")
        } else {
            (by_hand(c, b, row), "e2 v1→v2")
        };
        for ((q, r, d, first), edge) in [(left, "e0 v0→v1"), (right, name)] {
            let want = format!("{edge}: x = {q} + {r}/{d} + 0.5 = ");
            let shown = f.text.iter().find(|l| l.contains(&want));
            assert!(
                shown.is_some(),
                "row {row}: no line with {want:?} in {:#?}",
                f.text
            );
            let first_line = f.text.iter().position(|l| l.contains(&want)).unwrap();
            let rest = f.text[first_line..first_line + 2]
                .join(" ")
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            assert!(
                rest.contains(&format!("first centre {first}")),
                "row {row}: {rest}"
            );
        }
        let span = format!("span [{}, {}): {} pixel", left.3, right.3, right.3 - left.3);
        assert!(
            line_with(&f.text, &span),
            "row {row}: no {span:?} in {:#?}",
            f.text
        );
    }
    // The summary counts what the fill covered: the spans by hand.
    let pixels = (1..=10i64)
        .map(|r| {
            let right = if r < 6 {
                by_hand(a, c, r)
            } else {
                by_hand(c, b, r)
            };
            right.3 - by_hand(a, b, r).3
        })
        .sum::<i64>();
    assert!(line_with(
        &ex.frames.last().unwrap().text,
        &format!("10 scan lines, 10 spans, {pixels} pixels covered")
    ));
}

#[test]
fn every_kind_of_triangle_gets_five_frames_that_say_what_happened() {
    let tri = [at(2.0, 1.0), at(4.0, 11.0), at(12.5, 6.0)];
    let back = [tri[0], tri[2], tri[1]];
    // One vertex behind the eye: clipped against the near plane.
    let clipped = [at(3.0, 3.0), at(13.0, 5.0), DVec3::new(0.2, 0.1, 0.5)];
    // Everything behind the eye: rejected.
    let behind = [
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::new(1.0, 0.0, 1.0),
        DVec3::new(0.0, 1.0, 2.0),
    ];
    let tiny = [at(5.2, 5.1), at(6.1, 7.9), at(8.3, 6.2)];
    let scene = scene_with(vec![tri, back, clipped, behind, tiny], Shading::Phong);
    let text = |k: usize| {
        let ex = explain_triangle(&scene, 0, k, "kinds").unwrap();
        assert!(
            ex.frames.len() >= 5,
            "triangle {k}: {} frames",
            ex.frames.len()
        );
        // Wrapped lines joined again.
        let all: Vec<String> = ex.frames.iter().flat_map(|f| f.text.clone()).collect();
        all.join(" ")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    assert!(text(0).contains("→ drawn"));
    let culled = text(1);
    assert!(
        culled.contains("a back face of a one-sided object: culled before scan conversion"),
        "{culled}"
    );
    assert!(culled.contains("had it been drawn, the fill would have covered"));
    let clip = text(2);
    assert!(
        clip.contains("clipped in homogeneous space (before the divide) against near,"),
        "{clip}"
    );
    assert!(clip.contains(": 3 → 4 vertices"), "{clip}");
    assert!(clip.contains("behind the eye (w < 0): outside near"));
    let rejected = text(3);
    assert!(
        rejected.contains("all three vertices are outside the near plane"),
        "{rejected}"
    );
    let small = text(4);
    assert!(small.contains("the small path"), "{small}");
    assert!(small.contains("(by testing columns)"));
    let s = story(&scene, 0, 2).unwrap();
    assert_eq!(s.clipping, ClipOutcome::Clipped { planes: 61, n: 4 });
    assert_eq!(s.poly.iter().filter(|p| p.2.starts_with('c')).count(), 2);
    assert_eq!(
        story(&scene, 0, 4).unwrap().trace.unwrap().path,
        FillPath::Small
    );
    // Out of range: located input errors.
    let e = explain_triangle(&scene, 0, 5, "kinds")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "--triangle: no triangle 5: object 0 has 5 after tessellation (0..=4)"
    );
    let e = explain_triangle(&scene, 1, 0, "kinds")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("--object: no object 1"), "{e}");
}

#[test]
fn the_fragments_are_the_renderers_pixels() {
    // The wall of the example is drawn after the cube: some of its depth
    // tests fail, and every pixel it still shows at the end has exactly
    // the colour explain computed for it.
    let scene = Scene::from_file("examples/scenes/explain-fill.toml").unwrap();
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let mut scene = scene.clone();
        scene.render.shading = shading;
        let s = story(&scene, 1, 0).unwrap();
        let (pass, fail) =
            s.fragments.iter().fold(
                (0, 0),
                |(p, f), g| if g.pass { (p + 1, f) } else { (p, f + 1) },
            );
        assert!(pass > 20 && fail > 20, "{pass} passed, {fail} failed");
        let w = s.after.width as usize;
        let mut checked = 0;
        for f in &s.fragments {
            let i = f.row as usize * w + f.x as usize;
            assert_eq!(
                f.pass,
                s.after.depth[i] >= f.q as f32 && f.pass,
                "depth at ({}, {})",
                f.x,
                f.row
            );
            if f.pass && s.after.depth[i] == f.q as f32 {
                assert_eq!(
                    s.after.color[i], f.color,
                    "{shading:?} at ({}, {})",
                    f.x, f.row
                );
                checked += 1;
            }
            if !f.pass {
                assert!(f.stored >= f.q as f32);
            }
        }
        assert!(checked > 20);
    }
}

#[test]
fn the_gif_is_deterministic_and_its_first_and_last_frames_match_goldens() {
    let scene = Scene::from_file("examples/scenes/explain-fill.toml").unwrap();
    let ex = explain_triangle(&scene, 1, 0, "explain-fill.toml").unwrap();
    let a = encode_gif(&ex.frames).unwrap();
    use image::AnimationDecoder;
    let frames: Vec<image::Frame> = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&a))
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), ex.frames.len());
    for (name, f) in [("first", &frames[0]), ("last", &frames[frames.len() - 1])] {
        let rgba = f.buffer();
        assert_eq!(
            (rgba.width(), rgba.height()),
            (scanline::explain::FRAME_W, scanline::explain::FRAME_H)
        );
        assert_matches(
            format!("tests/golden/explain/fill-{name}.png"),
            rgba,
            Tolerance::EXACT,
        );
    }
    let (ms, _) = frames[1].delay().numer_denom_ms();
    assert_eq!(ms, ex.frames[1].delay_ms);
}

#[test]
fn the_command_writes_a_gif_and_frames() {
    let dir = std::env::temp_dir().join(format!("scanline-explain-{}", std::process::id()));
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_scanline"))
            .args(args)
            .output()
            .unwrap()
    };
    let gif = dir.join("t.gif");
    std::fs::create_dir_all(&dir).unwrap();
    let frames = dir.join("frames");
    let o = run(&[
        "explain",
        "examples/scenes/explain-fill.toml",
        "--object",
        "0",
        "--triangle",
        "3",
        "-o",
        gif.to_str().unwrap(),
        "--frames",
        frames.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&gif).unwrap().starts_with(b"GIF89a"));
    let n = std::fs::read_dir(&frames).unwrap().count();
    assert!(n >= 5);
    assert!(frames.join("frame-000.png").exists());
    let o = run(&[
        "explain",
        "examples/scenes/explain-fill.toml",
        "--object",
        "0",
        "-o",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr).trim(),
        "--triangle: --stage fill needs --object N and --triangle M"
    );
    let o = run(&[
        "explain",
        "examples/scenes/shadows-spot.toml",
        "--stage",
        "shadows",
        "--pixel",
        "5",
        "-o",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr).trim(),
        "--pixel: expected X,Y, got \"5\""
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_shadow_look_up_is_the_masks() {
    use scanline::explain::{explain_shadows, ShadowProbe};
    for (file, frames_at_least) in [
        ("examples/scenes/shadows-point.toml", 8),
        ("examples/scenes/shadows-spot.toml", 8),
    ] {
        let mut scene = Scene::from_file(file).unwrap();
        scene
            .lights
            .iter_mut()
            .for_each(|l| l.shadow.map_size = Some(128));
        scene.image.width /= 4;
        scene.image.height /= 4;
        let ex = explain_shadows(&scene, &ShadowProbe::default(), "s").unwrap();
        assert!(
            ex.frames.len() >= frames_at_least,
            "{file}: {} frames",
            ex.frames.len()
        );
        let lookup = ex.frames.iter().find(|f| f.title == "the look-up").unwrap();
        let text = lookup.text.join(" ");
        // "… visibility V" and "the frame's mask at (x, y): V" agree.
        let vis = text
            .split("visibility ")
            .nth(1)
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap();
        let mask = text
            .split("the frame's mask at ")
            .nth(1)
            .unwrap()
            .split(": ")
            .nth(1)
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap();
        assert_eq!(vis, mask, "{file}: {text}");
    }
    let scene = Scene::from_file("examples/scenes/explain-fill.toml").unwrap();
    let e = explain_shadows(&scene, &ShadowProbe::default(), "s")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "--light: no light casts shadows (set shadows = true on one)"
    );
}
