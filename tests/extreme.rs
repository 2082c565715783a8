//! The catalogue of stiff and extreme cases (`tests/extreme/README.md`):
//! one test per row, each on its scene file under `tests/extreme/`.
//!
//! Every case is rendered by `harness::render`, which checks what holds
//! for all of them: no NaN or infinity in any linear buffer (colour,
//! depth, masks, tints, light depth maps, shading layers), the same bits
//! on 1 and 2 threads, at most 30 s. Most are also rendered at 2 × 2
//! supersampling (`render_both`). Closed meshes are checked for cracks by
//! coverage counting (`harness::no_cracks`). Then each case's own
//! expectation: an exact pixel value worked out from the model, an
//! invariant, or agreement with the exact reference renderer.

#[path = "extreme/harness.rs"]
mod harness;

use std::sync::Arc;

use harness::{byte, no_cracks, pixels, render, render_both, scene};
use scanline::glam::DVec3;
use scanline::overlay::project::Projector;
use scanline::{LightKind, Mesh, Object, Shading, Shape};

/// The pixel whose centre a world point projects nearest to.
fn pixel_of(s: &scanline::Scene, p: DVec3) -> (u32, u32) {
    let q = Projector::new(s).world(p).expect("in front of the camera");
    (q.screen.x.floor() as u32, q.screen.y.floor() as u32)
}

#[test]
fn near_plane_crossing_floor() {
    let s = scene("near-plane");
    let (f, ss) = render_both("near-plane", &s);
    // Looking level from 1 unit up, the floor's far edge 1000 units away
    // is 0.05 px below the middle of the image: rows 24.. are floor (their
    // centres look 0.6° and more down, at most 92 units away), rows ..24
    // sky.
    for frame in [&f, &ss] {
        let img = frame.to_rgb8();
        for (x, y, p) in img.enumerate_pixels() {
            let want = if y >= 24 {
                [128, 128, 128]
            } else {
                [51, 102, 204]
            };
            assert_eq!(p.0, want, "pixel ({x}, {y})");
        }
    }
    // The floor's two triangles cross the near plane (and w = 0) and
    // still tile it: each pixel below the horizon is covered exactly once.
    let c = harness::coverage(&s, &[0]);
    for (i, &k) in c.iter().enumerate() {
        assert_eq!(k, i32::from(i / 64 >= 24), "pixel {i}");
    }
}

#[test]
fn geometry_wholly_behind_the_eye_draws_nothing() {
    let s = scene("behind-eye");
    let (f, ss) = render_both("behind-eye", &s);
    for frame in [&f, &ss] {
        assert!(pixels(frame).iter().all(|p| *p == [26, 51, 77]));
        assert!(frame.depth.iter().all(|d| *d == 0.0));
    }
    assert!(harness::coverage(&s, &[0, 1]).iter().all(|&c| c == 0));
}

#[test]
fn a_triangle_straddling_w_0_covers_what_an_exact_ray_caster_sees() {
    let s = scene("straddle");
    let f = render("straddle", &s);
    let exact = scanline::reference::render_exact(&s, 1).unwrap();
    let (w, h) = (s.image.width as usize, s.image.height as usize);
    let hit = |fr: &scanline::Frame, x: usize, y: usize| fr.depth[y * w + x] > 0.0;
    let (mut covered, mut off_edge) = (0, Vec::new());
    for y in 0..h {
        for x in 0..w {
            covered += usize::from(hit(&f, x, y));
            if hit(&f, x, y) == hit(&exact, x, y) {
                continue;
            }
            // A disagreement is allowed only on the exact edge: where the
            // reference itself changes within the 3×3 neighbourhood.
            let edge = (y.saturating_sub(1)..(y + 2).min(h)).any(|yy| {
                (x.saturating_sub(1)..(x + 2).min(w))
                    .any(|xx| hit(&exact, xx, yy) != hit(&exact, x, y))
            });
            if !edge {
                off_edge.push((x, y));
            }
        }
    }
    assert!(covered > 500, "the visible part is large: {covered}");
    assert!(
        off_edge.is_empty(),
        "coverage differs away from the edges at {off_edge:?}"
    );
    // Its colour is flat ambient: 0.8, 0.6, 0.2.
    let odd: Vec<_> = pixels(&f)
        .into_iter()
        .filter(|p| *p != [0, 0, 0] && *p != [204, 153, 51])
        .collect();
    assert!(odd.is_empty(), "{odd:?}");
}

#[test]
fn the_eye_inside_a_closed_sphere() {
    let s = scene("eye-inside");
    let (f, ss) = render_both("eye-inside", &s);
    // One-sided: only back faces face the eye, all culled.
    for frame in [&f, &ss] {
        assert!(pixels(frame).iter().all(|p| *p == [0, 128, 0]));
    }
    // Every ray leaves the sphere once: front − back = −1 at every pixel.
    no_cracks("eye-inside", &s, &[0], -1);
    // Two-sided: every pixel is the sphere.
    let mut two = s.clone();
    two.objects[0].two_sided = true;
    let f = render("eye-inside two-sided", &two);
    assert!(f.depth.iter().all(|d| *d > 0.0));
}

/// The coordinates case moved by `offset` and scaled by `k` about the
/// origin, camera and lights with it.
fn moved(s: &scanline::Scene, k: f64, offset: DVec3) -> scanline::Scene {
    let mut s = s.clone();
    let at = |p: DVec3| p * k + offset;
    s.camera.eye = at(s.camera.eye);
    s.camera.target = at(s.camera.target);
    s.camera.near *= k;
    s.camera.far *= k;
    for l in &mut s.lights {
        if let LightKind::Point { position } = &mut l.kind {
            *position = at(*position);
        }
    }
    for o in &mut s.objects {
        o.translate = at(o.translate);
        o.scale *= k;
    }
    s
}

#[test]
fn coordinates_of_1e7_and_1e_7() {
    let s = scene("coordinates");
    let base = render("coordinates", &s);
    let far = render("coordinates at 1e7", &moved(&s, 1.0, DVec3::splat(1e7)));
    let small = render("coordinates at 1e-7", &moved(&s, 1e-7, DVec3::ZERO));
    // The stated bound (also the property test's): moved by 1e7 or scaled
    // by 1e-7, at most 1% of the pixels change, none by more than 2 levels
    // except along silhouettes, where a snapped vertex may move by a
    // subpixel step (at most 2% of the pixels, any amount).
    let n = pixels(&base).len();
    for (what, f) in [("moved by 1e7", &far), ("scaled by 1e-7", &small)] {
        let any = harness::differing(&base, f, 0);
        let big = harness::differing(&base, f, 2);
        eprintln!("coordinates {what}: {any} of {n} pixels differ, {big} by more than 2 levels");
        assert!(any * 100 <= n, "{what}: {any} of {n} pixels differ");
        assert!(
            big * 50 <= n,
            "{what}: {big} pixels differ by more than 2 levels"
        );
    }
    no_cracks(
        "coordinates at 1e7",
        &moved(&s, 1.0, DVec3::splat(1e7)),
        &[0, 1],
        0,
    );
    no_cracks(
        "coordinates at 1e-7",
        &moved(&s, 1e-7, DVec3::ZERO),
        &[0, 1],
        0,
    );
}

#[test]
fn far_over_near_of_1e7_keeps_the_nearer_cube_in_front() {
    let s = scene("near-far");
    let (f, ss) = render_both("near-far", &s);
    // The overlap (x in [−0.7, 0.7] at 1000 units) is the nearer, red
    // cube; the far cube alone (x in (0.7, 1.3]) blue; rows inside both
    // cubes' height (|y| < 0.9).
    let z = -999.99;
    let (x0, y0) = pixel_of(&s, DVec3::new(-0.65, 0.9, z));
    let (x1, y1) = pixel_of(&s, DVec3::new(0.65, -0.9, z));
    let (b0, _) = pixel_of(&s, DVec3::new(0.8, 0.0, -1000.0));
    let (b1, _) = pixel_of(&s, DVec3::new(1.2, 0.0, -1000.0));
    assert!(x1 > x0 + 8 && b1 > b0 && y1 > y0 + 8);
    for frame in [&f, &ss] {
        let img = frame.to_rgb8();
        for y in y0..=y1 {
            for x in x0..=x1 {
                assert_eq!(img.get_pixel(x, y).0, [255, 0, 0], "({x}, {y})");
            }
            for x in b0..=b1 {
                assert_eq!(img.get_pixel(x, y).0, [0, 0, 255], "({x}, {y})");
            }
        }
    }
    no_cracks("near-far", &s, &[0, 1], 0);
}

#[test]
fn needles_and_slivers_leave_no_crack() {
    let s = scene("needles");
    render_both("needles", &s);
    no_cracks("needles", &s, &[0, 1], 0);
}

#[test]
fn zero_area_and_repeated_vertex_triangles_change_nothing() {
    let s = scene("degenerate");
    let f = render("degenerate", &s);
    let mut plain = scene("degenerate");
    let cube = scanline::scene::load_obj(&harness::path("cube.obj")).unwrap();
    plain.objects[0].shape = Shape::Mesh(Arc::new(cube.parts[0].mesh.clone()));
    let g = render("degenerate (plain cube)", &plain);
    assert_eq!(
        pixels(&f),
        pixels(&g),
        "the degenerate triangles drew something"
    );
    no_cracks("degenerate", &s, &[0], 0);
}

#[test]
fn subpixel_triangles_and_a_million_on_one_pixel() {
    let s = scene("subpixel");
    let (f, _) = render_both("subpixel", &s);
    // A sphere 7e-6 px across: every vertex snaps to one point.
    assert!(pixels(&f).iter().all(|p| *p == [26, 26, 26]));
    // 1,002,528 triangles of a 709 × 709 grid filling 0.6 × 0.6 px around
    // the centre of pixel (16, 12), facing the camera.
    let mut million = s.clone();
    let proj = Projector::new(&s);
    let centre = DVec3::new(16.5, 12.5, 0.0);
    // World size of a pixel at z = 0, 5 units from the eye (fov 40°).
    let px = 2.0 * 5.0 * libm::tan(20f64.to_radians()) / 24.0;
    let world = |sx: f64, sy: f64| DVec3::new((sx - 16.0) * px, (12.0 - sy) * px, 0.0);
    let n = 709;
    let mut positions = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (u, v) = (i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64);
            positions.push(world(centre.x - 0.3 + 0.6 * u, centre.y - 0.3 + 0.6 * v));
        }
    }
    let mut triangles = Vec::with_capacity(2 * (n - 1) * (n - 1));
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = (j * n + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32 + 1, a + n as u32);
            // Counter-clockwise seen from +z (y up).
            triangles.push([a, d, c]);
            triangles.push([a, c, b]);
        }
    }
    assert!(triangles.len() >= 1_000_000);
    let mesh = Mesh::with_computed_normals(positions, triangles);
    million.objects = vec![Object::new(Shape::Mesh(Arc::new(mesh)), 0)];
    let f = render("a million triangles on one pixel", &million);
    let img = f.to_rgb8();
    for (x, y, p) in img.enumerate_pixels() {
        let want = if (x, y) == (16, 12) {
            [255, 128, 0]
        } else {
            [26, 26, 26]
        };
        assert_eq!(p.0, want, "pixel ({x}, {y})");
    }
    assert_eq!(proj.width, 32);
    // Tiled without a gap or an overlap: the pixel is covered once.
    let c = harness::coverage(&million, &[0]);
    assert_eq!(c[12 * 32 + 16], 1);
    assert_eq!(c.iter().map(|v| v.abs()).sum::<i32>(), 1);
}

#[test]
fn a_triangle_far_larger_than_the_guard_band_fills_the_image() {
    let s = scene("guard-band");
    let (f, ss) = render_both("guard-band", &s);
    for frame in [&f, &ss] {
        assert!(pixels(frame).iter().all(|p| *p == [191, 64, 128]));
    }
    assert!(harness::coverage(&s, &[0]).iter().all(|&c| c == 1));
}

#[test]
fn coordinates_up_to_the_clippers_bound_clip_exactly_and_beyond_it_draw_nothing() {
    // A square 1e280 across in the plane z = 0 facing the eye, built
    // exactly (a rotated plane would tilt by cos 90° ≈ 6e-17, 3e263 units
    // at its corners: through the eye). Its clip-space coordinates (about
    // 1e280) are within the clipper's ±2^990, so it clips onto the band
    // and fills the image as the 2e9 square does.
    let square = |h: f64| Mesh {
        positions: vec![
            DVec3::new(-h, -h, 0.0),
            DVec3::new(h, -h, 0.0),
            DVec3::new(h, h, 0.0),
            DVec3::new(-h, h, 0.0),
        ],
        normals: vec![DVec3::Z; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    };
    let mut s = scene("guard-band");
    s.objects[0].shape = Shape::Mesh(Arc::new(square(5e279)));
    s.objects[0].rotate = DVec3::ZERO;
    let (f, ss) = render_both("guard-band-1e280", &s);
    for frame in [&f, &ss] {
        assert!(pixels(frame).iter().all(|p| *p == [191, 64, 128]));
    }
    assert!(harness::coverage(&s, &[0]).iter().all(|&c| c == 1));
    // 1e300 across, its corners about 1e300 in clip space, beyond 2^990:
    // the clipper would overflow, so the renderer does not draw it (a
    // defined result, like a non-finite coordinate): the background
    // everywhere, no NaN, no panic.
    s.objects[0].shape = Shape::Mesh(Arc::new(square(5e299)));
    let (f, ss) = render_both("guard-band-1e300", &s);
    for frame in [&f, &ss] {
        assert!(pixels(frame).iter().all(|p| *p == [0, 0, 255]));
    }
}

#[test]
fn a_field_of_view_of_1e_25_degrees_is_one_colour() {
    let s = scene("tiny-fov");
    let (f, ss) = render_both("tiny-fov", &s);
    for frame in [&f, &ss] {
        assert!(pixels(frame).iter().all(|p| *p == [255, 0, 0]));
    }
}

/// A level-of-detail seam: the square [−1, 1]² with its lower half in
/// `coarse` columns and its upper half in `fine` columns × 4 rows; the
/// fine vertices on y = 0 lie on the coarse triangles' top edges: a
/// T-junction at each that is not a coarse vertex.
fn seam(coarse: u32, fine: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut grid = |cols: u32, rows: u32, y0: f64, y1: f64| {
        let base = positions.len() as u32;
        for j in 0..=rows {
            for i in 0..=cols {
                let (u, v) = (
                    f64::from(i) / f64::from(cols),
                    f64::from(j) / f64::from(rows),
                );
                positions.push(DVec3::new(-1.0 + 2.0 * u, y0 + (y1 - y0) * v, 0.0));
            }
        }
        for j in 0..rows {
            for i in 0..cols {
                let a = base + j * (cols + 1) + i;
                let (b, c, d) = (a + 1, a + cols + 2, a + cols + 1);
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
    };
    grid(coarse, 1, -1.0, 0.0);
    grid(fine, 4, 0.0, 1.0);
    Mesh::with_computed_normals(positions, triangles)
}

#[test]
fn t_junctions_crack_only_along_the_junction() {
    // The scene's square of three triangles (one T-junction on its
    // diagonal), then a seam of 7 coarse against 61 fine columns (54
    // T-junctions along y = 0) at 256 × 192, seen slightly obliquely.
    let s = scene("t-junction");
    render("t-junction", &s);
    let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    let square = Mesh::with_computed_normals(
        vec![p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)],
        vec![[0, 1, 3], [1, 2, 3]],
    );
    let mut plain = s.clone();
    plain.objects[0].shape = Shape::Mesh(Arc::new(square));
    let mut seamed = s.clone();
    seamed.image.width = 256;
    seamed.image.height = 192;
    seamed.camera.eye = DVec3::new(0.35, 0.2, 2.9);
    seamed.objects[0].shape = Shape::Mesh(Arc::new(seam(7, 61)));
    render("t-junction seam", &seamed);
    let mut seamed_plain = plain.clone();
    seamed_plain.image = seamed.image.clone();
    seamed_plain.camera = seamed.camera.clone();
    for (case, junction, (a, b)) in [
        (&s, &plain, (p(1.0, -1.0), p(-1.0, 1.0))),
        (&seamed, &seamed_plain, (p(-1.0, 0.0), p(1.0, 0.0))),
    ] {
        // The square as two triangles: exactly once everywhere inside.
        let once = harness::coverage(junction, &[0]);
        let t = harness::coverage(case, &[0]);
        // Where a junction's vertex does not snap onto the edge it lies
        // on, a pixel whose centre falls in the sliver between is missed
        // or hit twice: only along that edge (within 1.5 px).
        let proj = Projector::new(case);
        let (a, b) = (proj.world(a).unwrap().screen, proj.world(b).unwrap().screen);
        let w = case.image.width as usize;
        let mut off = 0;
        for (i, (&x, &y)) in once.iter().zip(&t).enumerate() {
            assert!((0..=1).contains(&x));
            if x == y {
                continue;
            }
            let q = scanline::glam::DVec2::new((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
            let e = b - a;
            let dist = ((q - a).perp_dot(e) / e.length()).abs();
            assert!(
                dist <= 1.5,
                "pixel {i} ({x} vs {y}) is {dist} px from the junction edge"
            );
            off += 1;
        }
        // How many (recorded in the README): at most the edge's length.
        eprintln!(
            "t-junction: {off} pixels differ along a {:.1}-px junction edge",
            (b - a).length()
        );
        assert!(off as f64 <= (b - a).length(), "{off}");
    }
}

#[test]
fn coplanar_surfaces_have_a_documented_winner() {
    let s = scene("coplanar");
    let cover: Vec<Vec<bool>> = (0..6).map(|o| harness::covered(&s, &[o])).collect();
    let both = |a: usize, b: usize, i: usize| cover[a][i] && cover[b][i];
    let check = |s: &scanline::Scene, tie_winner: [u8; 3]| -> Vec<[u8; 3]> {
        let f = render("coplanar", s);
        let px = pixels(&f);
        let (mut ties, mut fights, mut near) = (0, 0, 0);
        for (i, p) in px.iter().enumerate() {
            if both(0, 1, i) {
                assert_eq!(*p, tie_winner, "exact tie at {i}");
                ties += 1;
            }
            if both(2, 3, i) {
                assert!(*p == [0, 255, 255] || *p == [255, 0, 255], "{p:?} at {i}");
                fights += 1;
            }
            if both(4, 5, i) {
                assert_eq!(*p, [0, 0, 255], "nearly coplanar at {i}");
                near += 1;
            }
        }
        assert!(
            ties > 30 && fights > 30 && near > 30,
            "{ties} {fights} {near}"
        );
        px
    };
    let first = check(&s, [255, 0, 0]);
    // Swapped in the file: the exact tie goes to the new first (green);
    // the rounding-decided pairs do not depend on the order.
    let mut swapped = s.clone();
    swapped.objects.swap(0, 1);
    swapped.objects.swap(2, 3);
    swapped.objects.swap(4, 5);
    let second = check(&swapped, [0, 255, 0]);
    for i in 0..first.len() {
        if both(2, 3, i) || both(4, 5, i) {
            assert_eq!(first[i], second[i], "pixel {i} depends on the order");
        }
    }
}

#[test]
fn zero_and_nan_normals_are_repaired_from_the_geometry() {
    let (s, warnings) =
        scanline::Scene::from_file_with_warnings(harness::path("bad-normals.toml")).unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("bad-normals.obj:") && warnings[0].contains("vn"),
        "{warnings:?}"
    );
    let f = render("bad-normals", &s);
    let mut good = s.clone();
    let plain = scanline::scene::load_obj(&harness::path("no-normals.obj")).unwrap();
    assert!(plain.warnings.is_empty());
    good.objects[0].shape = Shape::Mesh(Arc::new(plain.parts[0].mesh.clone()));
    let g = render("no-normals", &good);
    assert_eq!(pixels(&f), pixels(&g));
    no_cracks("bad-normals", &s, &[0], 0);
}

#[test]
fn specular_edge_cases_match_the_model_by_hand() {
    // 31 × 23: the middle pixel's centre is on the view axis, the point
    // straight below the eye, where N·L = 1 and N·H = 1 up to rounding.
    let mut s = scene("specular");
    s.image.width = 31;
    s.image.height = 23;
    let (ka, ia, kd, ks, il) = (0.2, 0.25, 0.3, 0.4, 0.5);
    let lit = ka * ia + kd * il; // + the specular term
                                 // Shininess 1e6: a highlight only at N·H = 1 (N·H a hair above 1 would
                                 // be clamped): the centre gets k_s·I, its neighbours (N·H ≈ 1 − 1e-5)
                                 // nothing.
    let f = render("shininess 1e6", &s);
    let img = f.to_rgb8();
    assert_eq!(img.get_pixel(15, 11).0, [byte(lit + ks * il); 3]);
    for (x, y) in [(14, 11), (16, 11), (15, 10), (15, 12), (0, 0)] {
        assert_eq!(img.get_pixel(x, y).0, [byte(lit); 3], "({x}, {y})");
    }
    // Shininess 0: (N·H)^0 = 1 wherever the light reaches: uniform.
    s.materials[0].shininess = 0.0;
    let f = render("shininess 0", &s);
    assert!(pixels(&f).iter().all(|p| *p == [byte(lit + ks * il); 3]));
    // Intensity 1e30: clamped to 1, finite in every buffer.
    s.materials[0].shininess = 1e6;
    s.lights[0].intensity = DVec3::splat(1e30);
    let (f, ss) = render_both("intensity 1e30", &s);
    for frame in [&f, &ss] {
        assert!(frame.color.iter().all(|c| *c == [1.0; 3]));
    }
    // Two lights of 3e38 each: their sum overflows f32 but not the f64 the
    // model is evaluated in.
    s.lights[0].intensity = DVec3::splat(3e38);
    s.lights.push(s.lights[0].clone());
    let f = render("two lights of 3e38", &s);
    assert!(f.color.iter().all(|c| *c == [1.0; 3]));
    // N·H a hair above 1 straight into the power function: bounded.
    let x = 1.0 + 4.0 * f64::EPSILON;
    assert!(scanline::internals::spec_pow(x, 1e6) < 1.0 + 1e-8);
}

/// Every covered pixel of the single-sample frame `f` is `want` (at
/// least `min` of them), and so is every covered pixel of the
/// supersampled `ss` away from the silhouettes.
fn uniform_where_covered(
    f: &scanline::Frame,
    ss: &scanline::Frame,
    want: [u8; 3],
    min: usize,
    what: &str,
) {
    let (p1, p2) = (pixels(f), pixels(ss));
    let inner = harness::interior(f);
    let mut n = 0;
    for i in 0..p1.len() {
        if f.depth[i] <= 0.0 {
            continue;
        }
        n += 1;
        assert_eq!(p1[i], want, "{what}: pixel {i}");
        if inner[i] {
            assert_eq!(p2[i], want, "{what}: pixel {i}, supersampled");
        }
    }
    assert!(n >= min, "{what}: {n} covered pixels");
}

#[test]
fn a_light_in_a_surfaces_plane_leaves_it_ambient_only() {
    // The point light lies in the floor's plane and the directional light
    // runs parallel to it: N·L = 0, so ambient only (0.5 · 0.2 = 0.1, byte
    // 26), uniform, no specular, in every shading mode; the parallel light
    // casts shadows, and they may not speckle the floor.
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let mut s = scene("light-in-plane");
        s.render.shading = shading;
        let (f, ss) = render_both("light-in-plane", &s);
        uniform_where_covered(&f, &ss, [26; 3], 500, &format!("{shading:?} floor"));
        // The floor rotated into a wall (normal +X, its rotation's cos 90°
        // off by 6e-17), the lights moved into its plane.
        let mut wall = s.clone();
        wall.objects[0].rotate = DVec3::new(0.0, 0.0, -90.0);
        wall.lights[0].kind = LightKind::Point {
            position: DVec3::new(0.0, 0.25, 0.5),
        };
        wall.lights[1].kind = LightKind::Directional {
            direction: DVec3::new(0.0, -1.0, 0.0),
        };
        wall.camera.eye = DVec3::new(3.0, 0.3, 4.0);
        let (f, ss) = render_both("light-in-plane wall", &wall);
        uniform_where_covered(&f, &ss, [26; 3], 300, &format!("{shading:?} wall"));
    }
}

#[test]
fn a_light_inside_a_closed_sphere_lights_nothing() {
    let s = scene("light-inside");
    let (f, ss) = render_both("light-inside", &s);
    // Ambient only: 0.4 · 0.5 = 0.2 (byte 51) on the sphere and the floor.
    uniform_where_covered(&f, &ss, [51; 3], 800, "light-inside");
    no_cracks("light-inside", &s, &[0], 0);
}

#[test]
fn a_point_light_at_1e9_is_the_directional_light() {
    let s = scene("light-far");
    let f = render("light-far", &s);
    let mut d = s.clone();
    let LightKind::Point { position } = s.lights[0].kind else {
        unreachable!()
    };
    d.lights[0].kind = LightKind::Directional {
        direction: -position,
    };
    let g = render("light-far (directional)", &d);
    // The same shading to within a level; the shadow maps differ (six
    // cube faces 1e9 away against one fitted orthographic view), so a
    // shadow's edge may move by a texel: at most 2% of the pixels.
    let n = pixels(&f).len();
    let off = harness::differing(&f, &g, 1);
    eprintln!("light at 1e9: {off} of {n} pixels differ from the directional light's by more than a level");
    assert!(
        off * 50 <= n,
        "{off} of {n} pixels differ by more than a level"
    );
    assert!(f.masks[0].mask.contains(&0.0), "the cube casts a shadow");
}

#[test]
fn grazing_shadows_agree_with_exact_shadow_rays() {
    let s = scene("grazing");
    let (f, _) = render_both("grazing", &s);
    let exact = scanline::reference::render_exact(&s, 1).unwrap();
    let acne = harness::acne(&f, &exact, 0);
    assert!(acne.is_empty(), "dark pixels on the lit floor at {acne:?}");
    // The long shadow is there and agrees but for its edges.
    let (m, e) = (&f.masks[0].mask, &exact.masks[0].mask);
    let shadowed = e.iter().filter(|v| **v < 0.5).count();
    let wrong = m
        .iter()
        .zip(e)
        .filter(|(a, b)| (**a < 0.5) != (**b < 0.5))
        .count();
    eprintln!("grazing: {wrong} mask pixels disagree with exact shadow rays, {shadowed} shadowed");
    assert!(shadowed > 100, "{shadowed}");
    assert!(wrong * 5 <= shadowed, "{wrong} of {shadowed}");
}

#[test]
fn an_occluder_at_the_light() {
    let s = scene("occluder-at-light");
    let (f, _) = render_both("occluder-at-light", &s);
    // Light 0 sits on the sphere's top: every ray from it steeper than
    // the polar fan's 7.5° enters the sphere, and the whole floor in view
    // lies steeper: in shadow. Light 1 sits on the cube's top corner: a
    // ray with every component negative enters the cube, any other
    // leaves it. The exact reference agrees but for shadow edges.
    let w = s.image.width as usize;
    let at = |p: DVec3| {
        let (x, y) = pixel_of(&s, p);
        y as usize * w + x as usize
    };
    let (below, far) = (
        at(DVec3::new(0.0, 0.0, 0.0)),
        at(DVec3::new(-2.5, 0.0, 1.0)),
    );
    let floor = harness::covered(&s, &[2]);
    let spheres = harness::covered(&s, &[0, 1]);
    for i in 0..floor.len() {
        if floor[i] && !spheres[i] {
            assert_eq!(f.masks[0].mask[i], 0.0, "floor pixel {i} lit by light 0");
        }
    }
    assert_eq!(f.masks[1].mask[below], 0.0);
    assert_eq!(f.masks[1].mask[far], 1.0);
    let exact = scanline::reference::render_exact(&s, 1).unwrap();
    assert!(harness::acne(&f, &exact, 1).is_empty());
    no_cracks("occluder-at-light", &s, &[0, 1], 0);
}

#[test]
fn no_shadow_acne_on_a_scanned_mesh() {
    // scan.obj: 5120 small triangles, normals from the faces. At 800 × 600
    // under the default shadow settings, before the normal offset, 20–65
    // pixels were dark on lit surfaces (exact shadow rays reach the light
    // and no true shadow is within 2 px), in dots along the terminator.
    let mut s = scene("scan-acne");
    s.image.width = 800;
    s.image.height = 600;
    for (direction, shading) in [
        (DVec3::new(-1.0, -0.3, 0.2), Shading::Phong),
        (DVec3::new(0.0, -1.0, 0.0), Shading::Flat),
        (DVec3::new(-1.0, -1.0, 1.0), Shading::Gouraud),
    ] {
        s.lights[0].kind = LightKind::Directional { direction };
        s.render.shading = shading;
        // The full checks (threads, layers) once; the others plain.
        let f = if shading == Shading::Phong {
            render("scan-acne", &s)
        } else {
            let f = scanline::render(&s).unwrap();
            harness::finite_everywhere("scan-acne", &f);
            f
        };
        let exact = scanline::reference::render_exact(&s, 1).unwrap();
        let acne = harness::acne(&f, &exact, 0);
        assert!(
            acne.is_empty(),
            "{direction} {shading:?}: {} acne pixels, at {:?}",
            acne.len(),
            &acne[..acne.len().min(8)]
        );
    }
    no_cracks("scan-acne", &s, &[0], 0);
}

#[test]
fn extreme_indices_of_refraction() {
    for ior in [1e-3, 1e3] {
        let mut s = scene("glass-eta");
        s.materials[0].ior = ior;
        let (f, _) = render_both("glass-eta", &s);
        let mut opaque = s.clone();
        opaque.materials[0].kt = 0.0;
        let g = render("glass-eta opaque", &opaque);
        let glass = harness::covered(&s, &[0]);
        let covered = glass.iter().filter(|c| **c).count();
        let same = pixels(&f)
            .iter()
            .zip(pixels(&g))
            .zip(&glass)
            .filter(|((a, b), c)| **c && (0..3).all(|k| a[k].abs_diff(b[k]) <= 1))
            .count();
        eprintln!("ior {ior}: {same} of {covered} glass pixels as if opaque");
        if ior == 1e-3 {
            // Entering, sin θt = 1000·sin θi: total internal reflection but
            // within 0.06° of the normal, where the reflected part takes
            // the whole weight: the glass looks opaque.
            assert!(same * 100 >= covered * 99, "{same} of {covered}");
        } else {
            // sin θt = sin θi / 1000: the ray goes on along the inward
            // normal; it sees what is behind, so it does not look opaque.
            assert!(same * 2 < covered, "{same} of {covered}");
        }
    }
}

#[test]
fn total_internal_reflection_at_the_critical_angle() {
    use scanline::internals::{refract, Refraction};
    // From η = 1.5 into η = 1: θc = asin(1/1.5).
    let eta = 1.5;
    let tc = libm::asin(1.0 / eta);
    let v = |t: f64| DVec3::new(libm::sin(t), libm::cos(t), 0.0);
    match refract(DVec3::Y, v(tc - 1e-6), eta) {
        Refraction::Transmitted { dir, cos_t } => {
            // cos θt = √(1 − η² sin² θi) ≈ √(2η² sin θc cos θc · 1e-6).
            let want = (2.0 * eta * eta * libm::sin(tc) * libm::cos(tc) * 1e-6).sqrt();
            assert!((cos_t - want).abs() < 1e-6, "{cos_t} vs {want}");
            assert!(dir.is_finite() && (dir.length() - 1.0).abs() < 1e-12);
        }
        Refraction::Total => panic!("below the critical angle it transmits"),
    }
    assert_eq!(refract(DVec3::Y, v(tc + 1e-6), eta), Refraction::Total);
    // A scene across the critical angle: finite, some pixels see through
    // the pane and some reflect (the pane's own colour, as if opaque).
    let s = scene("critical-angle");
    let f = render("critical-angle", &s);
    let mut opaque = s.clone();
    opaque.materials[0].kt = 0.0;
    let g = render("critical-angle opaque", &opaque);
    let n = pixels(&f).len();
    let same = n - harness::differing(&f, &g, 1);
    assert!(same > n / 10 && same < n * 9 / 10, "{same} of {n} reflect");
}

#[test]
fn three_hundred_transparent_layers_on_a_pixel() {
    let mut s = scene("many-layers");
    let pane = s.objects[0].clone();
    s.objects = (0..300)
        .map(|k| {
            let mut o = pane.clone();
            o.translate.z = -0.01 * f64::from(k);
            o
        })
        .collect();
    let (f, ss) = render_both("many-layers", &s);
    // The 16 nearest panes, each I = 0.1·c + 0.9·I_behind, over the blue
    // background (the panes behind are dropped): worked in f64.
    let (c, bg) = ([1.0, 0.5, 0.0], [0.0, 0.0, 1.0]);
    let mut want = bg;
    for _ in 0..16 {
        for k in 0..3 {
            want[k] = 0.1 * c[k] + 0.9 * want[k];
        }
    }
    for frame in [&f, &ss] {
        for px in &frame.color {
            for k in 0..3 {
                assert!(
                    (f64::from(px[k]) - want[k]).abs() < 1e-5,
                    "{px:?} vs {want:?}"
                );
            }
        }
    }
    let npix = (s.image.width * s.image.height) as u64;
    assert!(f.stats.transparent_fragments <= 16 * npix);
}

/// Stored values never decrease as the linear intensity grows (per
/// channel), and black and white go to the ends of the range.
fn monotone(f: &scanline::Frame) {
    let img = f.to_rgb8();
    let mut pairs: Vec<(f32, u8)> = f
        .color
        .iter()
        .zip(img.pixels())
        .map(|(c, p)| (c[0], p.0[0]))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for w in pairs.windows(2) {
        assert!(w[0].1 <= w[1].1, "{:?} then {:?}", w[0], w[1]);
    }
}

#[test]
fn display_stage_at_its_limits() {
    // Two levels: every stored channel is one of two values.
    let s = scene("display");
    let (f, ss) = render_both("display levels 2", &s);
    for frame in [&f, &ss] {
        let mut values: Vec<u8> = pixels(frame).iter().map(|p| p[0]).collect();
        values.sort_unstable();
        values.dedup();
        assert!(values.len() <= 2, "{values:?}");
        monotone(frame);
    }
    // I_0 = 1e-6, gamma 0.1 and 10: finite (the render checks it) and
    // monotone along the ramp.
    let mut tiny = s.clone();
    tiny.display.levels = Some(256);
    tiny.display.min_intensity = Some([1e-6; 3]);
    let f = render("display I_0 1e-6", &tiny);
    monotone(&f);
    for gamma in [0.1, 10.0] {
        let mut g = s.clone();
        g.display = scanline::scene::DisplaySettings::default();
        g.display.gamma = scanline::scene::Gamma::Power([gamma; 3]);
        let f = render("display gamma", &g);
        monotone(&f);
        let d = scanline::display::Display::new(&g.display).unwrap();
        let ends = d.apply(2, 1, &[[0.0; 3], [1.0; 3]]).to_rgb8();
        assert_eq!(ends.get_pixel(0, 0).0, [0; 3], "gamma {gamma}");
        assert_eq!(ends.get_pixel(1, 0).0, [255; 3], "gamma {gamma}");
    }
}

/// Every catalogue case with a sphere, cylinder or torus, with each of
/// them tessellated adaptively for the case's camera (the defaults: an
/// 8 × 4 start, `max_error` 0.5 px): the checks every case gets (finite buffers, the
/// same bits on 1 and 2 threads, the time bound), and no crack in any of
/// these closed surfaces: front − back coverage 0 at every pixel, or −1
/// everywhere for the eye inside the sphere.
#[test]
fn adaptive_tessellation_of_every_case_with_a_primitive() {
    use scanline::scene::{Adaptive, Shape};
    let cases = [
        "behind-eye",
        "coordinates",
        "eye-inside",
        "glass-eta",
        "light-inside",
        "needles",
        "occluder-at-light",
        "subpixel",
    ];
    for case in cases {
        let mut s = scene(case);
        let mut adaptive = Vec::new();
        for (i, o) in s.objects.iter_mut().enumerate() {
            if matches!(
                o.shape,
                Shape::Sphere { .. } | Shape::Cylinder { .. } | Shape::Torus { .. }
            ) {
                // The file format's starting grid for adaptive (8 × 4):
                // refinement makes the triangles (a needle grid as a start
                // is refined into well-shaped triangles: 4096 needles give
                // 167k triangles, see the README's row).
                let mut surface = Box::new(o.shape.clone());
                match surface.as_mut() {
                    Shape::Sphere {
                        segments, rings, ..
                    }
                    | Shape::Torus {
                        segments, rings, ..
                    } => (*segments, *rings) = (8, 4),
                    Shape::Cylinder { segments, .. } => *segments = 8,
                    _ => {}
                }
                o.shape = Shape::Adaptive(Adaptive {
                    surface,
                    max_error: 0.5,
                    max_normal_error: 2.0,
                });
                adaptive.push(i);
            }
        }
        assert!(!adaptive.is_empty(), "{case}: no primitive to tessellate");
        render(&format!("{case} (adaptive)"), &s);
        let expected = if case == "eye-inside" { -1 } else { 0 };
        for i in adaptive {
            no_cracks(&format!("{case} (adaptive) object {i}"), &s, &[i], expected);
        }
    }
}
