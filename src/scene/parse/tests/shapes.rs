//! The shapes spade triangulates: `tessellation` keys, `terrain`,
//! `polygon`; each bad value located at the offending point (its TOML
//! element or its CSV line); without the `triangulate` feature, an error
//! naming it.

use super::*;

/// MIN with its sphere replaced by `shape`.
fn shape(s: &str) -> String {
    min_with("sphere = { radius = 1 }", s)
}

#[cfg(feature = "triangulate")]
#[test]
fn adaptive_tessellation_keys() {
    let s = parse(&shape(
        "sphere = { radius = 2, tessellation = \"adaptive\" }",
    ))
    .unwrap();
    let Shape::Adaptive(a) = &s.objects[0].shape else {
        panic!("{:?}", s.objects[0].shape)
    };
    assert_eq!(
        *a.surface,
        Shape::Sphere {
            radius: 2.0,
            segments: 8,
            rings: 4
        }
    );
    assert_eq!((a.max_error, a.max_normal_error), (0.5, 2.0));
    let s = parse(&shape(
        "torus = { major_radius = 1, minor_radius = 0.2, tessellation = \"adaptive\", segments = 6, max_error = 0.25, max_normal_error = 5 }",
    ))
    .unwrap();
    assert!(matches!(&s.objects[0].shape, Shape::Adaptive(a)
        if a.max_error == 0.25 && a.max_normal_error == 5.0
        && matches!(*a.surface, Shape::Torus { segments: 6, rings: 4, .. })));
    // Uniform (the default) keeps the file format's counts and accepts
    // (ignores) max_error, so one scene can be switched between the two.
    let s = parse(&shape(
        "cylinder = { radius = 1, height = 1, tessellation = \"uniform\", max_error = 2 }",
    ))
    .unwrap();
    assert_eq!(
        s.objects[0].shape,
        Shape::Cylinder {
            radius: 1.0,
            height: 1.0,
            segments: 64
        }
    );
    assert_eq!(
        err(&shape("sphere = { radius = 1, tessellation = \"fine\" }")),
        "s.toml:13:39: objects[0].sphere.tessellation: unknown tessellation \"fine\" (expected one of: uniform, adaptive)"
    );
    assert_eq!(
        err(&shape(
            "sphere = { radius = 1, tessellation = \"adaptive\", max_error = 0 }"
        )),
        "s.toml:13:63: objects[0].sphere.max_error: must be > 0, got 0"
    );
    assert_eq!(
        err(&shape("sphere = { radius = 1, max_normal_error = 90 }")),
        "s.toml:13:43: objects[0].sphere.max_normal_error: must be in (0, 90) degrees, got 90"
    );
    assert_eq!(
        err(&shape("cube = { tessellation = \"adaptive\" }")),
        "s.toml:13:10: objects[0].cube.tessellation: unknown key \"tessellation\" (expected one of: size)"
    );
}

#[cfg(feature = "triangulate")]
#[test]
fn terrains_inline() {
    let s = parse(&shape(
        "terrain = { points = [[0, 0, 0], [1, 0.5, 0], [0, 1, 1]] }",
    ))
    .unwrap();
    assert_eq!(
        s.objects[0].shape,
        Shape::Terrain {
            points: vec![
                DVec3::ZERO,
                DVec3::new(1.0, 0.5, 0.0),
                DVec3::new(0.0, 1.0, 1.0)
            ]
        }
    );
    // Column of the offending element: `terrain = { points = [` is 22
    // characters, each `[a, b, c], ` element after it is counted by hand.
    assert_eq!(
        err(&shape("terrain = { points = [[0, 0, 0], [1, 0, 0]] }")),
        "s.toml:13:22: objects[0].terrain.points: needs at least 3 points, got 2"
    );
    assert_eq!(
        err(&shape("terrain = { points = [[0, 0, 0], [1, 0, 0], [0, 5, 0]] }")),
        "s.toml:13:45: objects[0].terrain.points[2]: has the same (x, z) as point 0: a terrain has one height per place"
    );
    assert_eq!(
        err(&shape(
            "terrain = { points = [[0, 0, 0], [1, 0, 1], [2, 3, 2]] }"
        )),
        "s.toml:13:22: objects[0].terrain.points: all points lie on one line in x–z: no triangle"
    );
    assert_eq!(
        err(&shape(
            "terrain = { points = [[0, 0, 0], [1, nan, 1], [2, 3, 0]] }"
        )),
        "s.toml:13:38: objects[0].terrain.points[1][1]: not finite as f32"
    );
    assert_eq!(
        err(&shape(
            "terrain = { points = [[0, 0], [1, 0, 1], [2, 3, 0]] }"
        )),
        "s.toml:13:23: objects[0].terrain.points[0]: expected 3 numbers [x, y, z], found 2"
    );
}

#[cfg(feature = "triangulate")]
#[test]
fn terrains_from_csv() {
    let dir = temp_dir("terrain-csv");
    std::fs::write(dir.join("ok.csv"), "# x,y,z\n0,0,0\n1, 0.5 ,0\n\n0,1,1\n").unwrap();
    std::fs::write(dir.join("dup.csv"), "0,0,0\n1,0,0\n# a comment\n1,2,0\n").unwrap();
    std::fs::write(dir.join("bad.csv"), "0,0,0\n1,x,0\n").unwrap();
    std::fs::write(dir.join("nan.csv"), "0,0,0\n1,2,NaN\n").unwrap();
    std::fs::write(dir.join("two.csv"), "0,0\n").unwrap();
    let run = |file: &str| {
        let text = shape(&format!("terrain = {{ points = \"{file}\" }}"));
        Scene::from_toml_str(&text, &dir, Some(Path::new("s.toml")))
    };
    let s = run("ok.csv").unwrap();
    assert!(
        matches!(&s.objects[0].shape, Shape::Terrain { points } if points.len() == 3 && points[1] == DVec3::new(1.0, 0.5, 0.0))
    );
    let csv = |name: &str| dir.join(name).display().to_string();
    assert_eq!(
        run("dup.csv").unwrap_err().to_string(),
        format!("{}:4: objects[0].terrain.points[2]: has the same (x, z) as point 1: a terrain has one height per place", csv("dup.csv"))
    );
    assert_eq!(
        run("bad.csv").unwrap_err().to_string(),
        format!(
            "{}:2:3: objects[0].terrain.points: not a number: \"x\"",
            csv("bad.csv")
        )
    );
    assert_eq!(
        run("nan.csv").unwrap_err().to_string(),
        format!(
            "{}:2:5: objects[0].terrain.points: not finite as f32",
            csv("nan.csv")
        )
    );
    assert_eq!(
        run("two.csv").unwrap_err().to_string(),
        format!(
            "{}:1:1: objects[0].terrain.points: expected x,y,z (3 numbers), found 2 fields",
            csv("two.csv")
        )
    );
    let e = run("none.csv").unwrap_err().to_string();
    assert!(
        e.starts_with("s.toml:13:22: objects[0].terrain.points: cannot read"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(feature = "triangulate")]
#[test]
fn polygons() {
    let square = "[[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]]";
    let s = parse(&shape(&format!(
        "polygon = {{ outer = {square}, holes = [[[1, 1, 0], [2, 1, 0], [2, 2, 0]]], extrude = 0.5 }}"
    )))
    .unwrap();
    assert!(
        matches!(&s.objects[0].shape, Shape::Polygon { outer, holes, extrude: Some(h) }
        if outer.len() == 4 && holes.len() == 1 && *h == 0.5)
    );
    // A bow tie: the edge from point 3 back to point 0 crosses the one
    // from point 1 at (1.5, 2.5).
    assert_eq!(
        err(&shape("polygon = { outer = [[0, 0, 0], [4, 0, 0], [0, 4, 0], [3, 5, 0]] }")),
        "s.toml:13:55: objects[0].polygon.outer[3]: the edge from point 3 of outer meets the edge from point 1 of outer"
    );
    // The hole's first edge crosses outer's edge x = 4 (from point 1).
    assert_eq!(
        err(&shape(&format!("polygon = {{ outer = {square}, holes = [[[1, 1, 0], [5, 1, 0], [2, 2, 0]]] }}"))),
        "s.toml:13:77: objects[0].polygon.holes[0][0]: the edge from point 0 of hole 0 meets the edge from point 1 of outer"
    );
    assert_eq!(
        err(&shape(&format!(
            "polygon = {{ outer = {square}, holes = [[[5, 5, 0], [6, 5, 0], [6, 6, 0]]] }}"
        ))),
        "s.toml:13:76: objects[0].polygon.holes[0]: reaches outside outer"
    );
    // Two holes sharing a corner touch.
    assert_eq!(
        err(&shape(&format!(
            "polygon = {{ outer = {square}, holes = [[[1, 1, 0], [2, 1, 0], [2, 2, 0]], [[2, 2, 0], [3, 2, 0], [3, 3, 0]]] }}"
        ))),
        "s.toml:13:112: objects[0].polygon.holes[1][0]: the edge from point 0 of hole 1 meets the edge from point 1 of hole 0"
    );
    assert_eq!(
        err(&shape("polygon = { outer = [[0, 0, 0], [4, 0, 0], [4, 4, 0.001], [0, 4, 0]] }")),
        // The plane of outer has Newell's normal (of all four points) and
        // passes through point 0: the first point off it is point 1.
        "s.toml:13:33: objects[0].polygon.outer[1]: is 5.000e-4 off the plane of outer (more than 1e-6 × its size 5.6569)"
    );
    assert_eq!(
        err(&shape(
            "polygon = { outer = [[0, 0, 0], [1, 1, 1], [2, 2, 2]] }"
        )),
        "s.toml:13:21: objects[0].polygon.outer: has zero area (no front)"
    );
    assert_eq!(
        err(&shape(&format!(
            "polygon = {{ outer = {square}, extrude = 0 }}"
        ))),
        "s.toml:13:77: objects[0].polygon.extrude: must be > 0, got 0"
    );
    assert_eq!(
        err(&shape("polygon = { holes = [] }")),
        "s.toml:13:11: objects[0].polygon.outer: missing required key"
    );
}

#[cfg(not(feature = "triangulate"))]
#[test]
fn spade_shapes_need_the_triangulate_feature() {
    assert_eq!(
        err(&shape("sphere = { radius = 1, tessellation = \"adaptive\" }")),
        "s.toml:13:39: objects[0].sphere.tessellation: tessellation = \"adaptive\" needs the `triangulate` feature (spade), which this build of scanline leaves out"
    );
    assert_eq!(
        err(&shape("terrain = { points = [[0, 0, 0], [1, 0, 0], [0, 0, 1]] }")),
        "s.toml:13:11: objects[0].terrain: a terrain needs the `triangulate` feature (spade), which this build of scanline leaves out"
    );
    assert_eq!(
        err(&shape("polygon = { outer = [[0, 0, 0], [1, 0, 0], [0, 0, 1]] }")),
        "s.toml:13:11: objects[0].polygon: a polygon needs the `triangulate` feature (spade), which this build of scanline leaves out"
    );
    // A uniform grid is fine.
    assert!(parse(&shape(
        "sphere = { radius = 1, tessellation = \"uniform\" }"
    ))
    .is_ok());
    // Scenes built in code are told the same by validate.
    let mut s = parse(MIN).unwrap();
    s.objects[0].shape = Shape::sphere(1.0).adaptive(0.5);
    assert_eq!(
        s.validate().unwrap_err().to_string(),
        "objects[0].sphere.tessellation: tessellation = \"adaptive\" needs the `triangulate` feature (spade), which this build of scanline leaves out"
    );
}
