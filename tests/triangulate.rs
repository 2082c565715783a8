//! The spade shapes through the command line: bad terrains and polygons
//! exit 2 with one located line; `render --stats` counts the triangles
//! after tessellation; an adaptive scene renders the same bytes for 1 and
//! 2 threads and across runs; the wireframe overlay draws the adaptive
//! mesh (not the uniform starting grid).

#![cfg(feature = "triangulate")]

mod common;

use common::{code, run, stderr, TempDir};

const HEAD: &str =
    "[image]\nwidth = 64\nheight = 48\n[camera]\neye = [0, 1, 4]\ntarget = 0\nfov_y = 40\n\
                    [materials.m]\nkd = 0.8\n[[objects]]\nmaterial = \"m\"\n";

/// Renders `scene` (written to `dir/s.toml`) with `extra` arguments.
fn render(dir: &TempDir, scene: &str, extra: &[&str]) -> std::process::Output {
    let path = dir.join("s.toml");
    std::fs::write(&path, scene).unwrap();
    let mut args = vec!["render", "s.toml", "-o", "out.png"];
    args.extend_from_slice(extra);
    run(dir.path(), &args)
}

#[test]
fn bad_terrains_and_polygons_exit_2_with_a_located_line() {
    let dir = TempDir::new("triangulate", "bad");
    std::fs::write(dir.join("dup.csv"), "0,0,0\n1,0,0\n0,0,1\n1,5,0\n").unwrap();
    let cases = [
        (
            "terrain = { points = [[0, 0, 0], [1, 0, 0]] }\n",
            "s.toml:12:22: objects[0].terrain.points: needs at least 3 points, got 2",
        ),
        (
            "terrain = { points = \"dup.csv\" }\n",
            "dup.csv:4: objects[0].terrain.points[3]: has the same (x, z) as point 1",
        ),
        (
            "polygon = { outer = [[0, 0, 0], [2, 0, 0], [0, 2, 0], [2, 2, 1]] }\n",
            "objects[0].polygon.outer",
        ),
        (
            "polygon = { outer = [[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]], holes = [[[3, 3, 0], [5, 3, 0], [3, 5, 0]]] }\n",
            "s.toml:12:77: objects[0].polygon.holes[0][0]: the edge from point 0 of hole 0 meets the edge from point 1 of outer",
        ),
    ];
    for (shape, expected) in cases {
        let out = render(&dir, &format!("{HEAD}{shape}"), &[]);
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{shape}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(expected), "{shape}: {err}");
        assert!(!dir.join("out.png").exists());
    }
}

#[test]
fn stats_count_the_triangles_after_tessellation() {
    let dir = TempDir::new("triangulate", "stats");
    let scene = format!(
        "{HEAD}sphere = {{ radius = 1, tessellation = \"adaptive\", max_error = 0.3 }}\n\
         [[objects]]\nmaterial = \"m\"\npolygon = {{ outer = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]] }}\n"
    );
    let out = render(&dir, &scene, &["--stats"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let err = stderr(&out);
    let first = err.lines().next().unwrap();
    let (n, rest) = first.split_once(' ').unwrap();
    assert!(rest.starts_with("triangles, "), "{first}");
    let n: usize = n.parse().unwrap_or_else(|_| panic!("{first}"));
    // The library's own tessellation of the same scene: the adaptive
    // sphere (far more than its 8 × 4 start: 2·8·3 = 48) and the square's
    // 2 triangles.
    let s = scanline::Scene::from_file(dir.join("s.toml")).unwrap();
    let expected: usize = (0..2)
        .map(|i| scanline::tessellate::object_mesh(&s, i).triangles.len())
        .sum();
    assert_eq!(n, expected);
    assert!(n > 48 + 2 + 100, "{n}");
}

#[test]
fn adaptive_renders_match_across_threads_and_runs() {
    let dir = TempDir::new("triangulate", "threads");
    let scene = format!(
        "{HEAD}torus = {{ major_radius = 1, minor_radius = 0.3, tessellation = \"adaptive\" }}\n"
    );
    let mut images = Vec::new();
    for threads in ["1", "2", "1"] {
        let out = render(&dir, &scene, &["--threads", threads]);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        images.push(std::fs::read(dir.join("out.png")).unwrap());
    }
    assert_eq!(images[0], images[1]);
    assert_eq!(images[0], images[2]);
}

#[test]
fn the_wireframe_draws_the_adaptive_mesh() {
    let dir = TempDir::new("triangulate", "wire");
    let scene = scanline::Scene::from_toml_str(
        &format!("{HEAD}sphere = {{ radius = 1, tessellation = \"adaptive\", max_error = 0.3 }}\n"),
        dir.path(),
        None,
    )
    .unwrap();
    let proj = scanline::overlay::Projector::new(&scene);
    let all = scanline::overlay::wire_segments(&scene, &proj, None, scanline::overlay::Edges::All);
    let edges = |segs: &[scanline::overlay::Segment]| {
        segs.iter()
            .map(|s| s.edge)
            .collect::<std::collections::BTreeSet<_>>()
            .len()
    };
    // Its edges are the adaptive mesh's (E = 3F/2 for a closed mesh), far
    // more than the 8 × 4 start's 8·3 + 8·4 = 56.
    let mesh = scanline::tessellate::object_mesh(&scene, 0);
    assert_eq!(edges(&all), mesh.triangles.len() * 3 / 2);
    assert!(edges(&all) > 500, "{}", edges(&all));
    let frame = scanline::render(&scene).unwrap();
    let test = scanline::overlay::DepthTest {
        depth: &frame.depth,
        width: frame.width,
        height: frame.height,
    };
    let seen =
        scanline::overlay::wire_segments(&scene, &proj, Some(&test), scanline::overlay::Edges::All);
    assert!(seen.iter().filter(|s| s.visible).count() > 200);
}
