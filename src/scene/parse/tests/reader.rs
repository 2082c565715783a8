//! The located-TOML reader: unknown and missing keys, types and ranges,
//! numbers, syntax errors, empty files, line and column counting, files.

use super::*;

#[test]
fn unknown_keys() {
    assert_eq!(
        err(&min_with("height = 3", "height = 3\ncolour = 1")),
        "s.toml:4:1: image.colour: unknown key \"colour\" (expected one of: width, height, background)"
    );
    let e = err(&min_plus("[imgae]\n"));
    assert_eq!(
        e,
        format!(
            "s.toml:{AFTER}:2: imgae: unknown key \"imgae\" (expected one of: image, camera, render, ambient, \
             lights, materials, objects, check, display, overlay)"
        )
    );
    let e = err(&min_with("radius = 1 }", "radius = 1, radiu = 2 }"));
    assert_eq!(
        e,
        "s.toml:13:24: objects[0].sphere.radiu: unknown key \"radiu\" (expected one of: radius, segments, rings, tessellation, max_error, max_normal_error)"
    );
    let e = err(&min_with("kd = 1", "kd = 1\nshinyness = 3"));
    assert!(
        e.starts_with("s.toml:12:1: materials.m.shinyness: unknown key \"shinyness\""),
        "{e}"
    );
    let e = err(&min_plus("[[lights]]\nposition = 1\npower = 2\n"));
    assert!(
        e.starts_with(&format!(
            "s.toml:{}:1: lights[0].power: unknown key",
            AFTER + 2
        )),
        "{e}"
    );
    let e = err(&min_plus("[check]\nmax_delta = 1\nfail = 2\n"));
    assert!(
        e.starts_with(&format!("s.toml:{}:1: check.fail: unknown key", AFTER + 2)),
        "{e}"
    );
    let e = err(&min_with(
        "material = \"m\"",
        "material = \"m\"\ntwosided = true",
    ));
    assert!(
        e.starts_with("s.toml:15:1: objects[0].twosided: unknown key"),
        "{e}"
    );
    // A quoted key is quoted in the path.
    let e = err(&min_with(
        "[materials.m]\nkd = 1",
        "[materials.\"my m\"]\nkd = \"x\"",
    ));
    assert_eq!(e, "s.toml:11:6: materials.\"my m\".kd: expected a number or an array of 3 numbers, found a string");
}

#[test]
fn missing_required() {
    assert_eq!(
        err(&min_with("fov_y = 45\n", "")),
        "s.toml:4:1: camera.fov_y: missing required key"
    );
    assert_eq!(
        err(&min_with("width = 4\n", "")),
        "s.toml:1:1: image.width: missing required key"
    );
    assert_eq!(
        err(&min_with("eye = [0, 0, 5]\n", "")),
        "s.toml:4:1: camera.eye: missing required key"
    );
    assert_eq!(
        err(&min_with("target = 0\n", "")),
        "s.toml:4:1: camera.target: missing required key"
    );
    let no_image = min_with("[image]\nwidth = 4\nheight = 3\n", "");
    assert_eq!(
        err(&no_image),
        "s.toml:1:1: image: missing required table [image]"
    );
    assert_eq!(
        err(&min_with("material = \"m\"\n", "")),
        "s.toml:12:1: objects[0].material: missing required key"
    );
    let e = err(&min_with(
        "sphere = { radius = 1 }",
        "sphere = { segments = 4 }",
    ));
    assert_eq!(
        e,
        "s.toml:13:10: objects[0].sphere.radius: missing required key"
    );
    let e = err(&min_plus("[[lights]]\ntype = \"directional\"\n"));
    assert_eq!(
        e,
        format!("s.toml:{AFTER}:1: lights[0].direction: missing required key")
    );
    let e = err(&min_plus("[[lights]]\n"));
    assert_eq!(
        e,
        format!("s.toml:{AFTER}:1: lights[0].position: missing required key")
    );
}

#[test]
fn value_types_and_ranges() {
    assert_eq!(
        err(&min_with("width = 4", "width = 0")),
        "s.toml:2:9: image.width: must be in 1..=16384, got 0"
    );
    assert_eq!(
        err(&min_with("height = 3", "height = 16385")),
        "s.toml:3:10: image.height: must be in 1..=16384, got 16385"
    );
    assert_eq!(
        err(&min_with("width = 4", "width = \"4\"")),
        "s.toml:2:9: image.width: expected an integer, found a string"
    );
    assert_eq!(
        err(&min_with("width = 4", "width = 4.0")),
        "s.toml:2:9: image.width: expected an integer, found a float"
    );
    assert_eq!(
        err(&min_with("fov_y = 45", "fov_y = \"45\"")),
        "s.toml:9:9: camera.fov_y: expected a number, found a string"
    );
    assert_eq!(
        err(&min_with("eye = [0, 0, 5]", "eye = [0, 5]")),
        "s.toml:5:7: camera.eye: expected 3 numbers, found 2"
    );
    assert_eq!(
        err(&min_with("eye = [0, 0, 5]", "eye = [0, true, 5]")),
        "s.toml:5:11: camera.eye[1]: expected a number, found a boolean"
    );
    assert_eq!(
        err(&min_with("eye = [0, 0, 5]", "eye = { x = 1 }")),
        "s.toml:5:7: camera.eye: expected a number or an array of 3 numbers, found a table"
    );
    assert_eq!(
        err(&min_plus("[render]\nthreads = -1\n")),
        format!(
            "s.toml:{}:11: render.threads: must be >= 0, got -1",
            AFTER + 1
        )
    );
    assert_eq!(
        err(&min_plus("[render]\nthreads = 99999999999999999999\n")),
        format!(
            "s.toml:{}:11: render.threads: integer out of range (must fit in 64 bits)",
            AFTER + 1
        )
    );
    assert_eq!(
        err(&min_plus("[check]\nfail_over = -3\n")),
        format!(
            "s.toml:{}:13: check.fail_over: must be >= 0, got -3",
            AFTER + 1
        )
    );
    let e = err(&min_with(
        "material = \"m\"",
        "material = \"m\"\ntwo_sided = 1",
    ));
    assert_eq!(
        e,
        "s.toml:15:13: objects[0].two_sided: expected a boolean, found an integer"
    );
    assert!(parse(&min_plus("[render]\n")).is_ok());
}

#[test]
fn not_finite_as_f32() {
    assert_eq!(
        err(&min_with("near = 0.1", "near = 1e39")),
        "s.toml:8:8: camera.near: not finite as f32"
    );
    assert_eq!(
        err(&min_with("eye = [0, 0, 5]", "eye = [0, inf, 5]")),
        "s.toml:5:11: camera.eye[1]: not finite as f32"
    );
    assert_eq!(
        err(&min_with("eye = [0, 0, 5]", "eye = [0, 0, -nan]")),
        "s.toml:5:14: camera.eye[2]: not finite as f32"
    );
    assert_eq!(
        err(&min_with("kd = 1", "kd = +inf")),
        "s.toml:11:6: materials.m.kd: not finite as f32"
    );
    // Large but finite as f32 is fine.
    assert!(parse(&min_with("kd = 1", "kd = 3e38")).is_ok());
}

#[test]
fn syntax_errors_are_one_line() {
    let e = err(&min_with("width = 4", "width = "));
    assert!(e.starts_with("s.toml:2:9: invalid TOML: "), "{e}");
    assert!(!e.contains('\n'), "{e}");
    let e = err(&min_with("width = 4", "width = 4\nwidth = 5"));
    assert_eq!(e, "s.toml:3:1: invalid TOML: duplicate key");
    let e = err("[image]\nwidth = [1, 2\n");
    assert!(e.starts_with("s.toml:2:14: invalid TOML: "), "{e}");
    assert!(!e.contains('\n'), "{e}");
}

#[test]
fn empty_file() {
    assert_eq!(err(""), "s.toml: the scene file is empty");
    assert_eq!(
        err("  \n# only a comment\n\n"),
        "s.toml: the scene file is empty"
    );
    let e = Scene::from_toml_str("", Path::new(""), None).unwrap_err();
    assert_eq!(e.to_string(), "<input>: the scene file is empty");
}

#[test]
fn line_col_counts_characters() {
    assert_eq!(line_col("aé = x", 6), (1, 6));
    assert_eq!(line_col("a\nbé\nxyz", 7), (3, 2));
    assert_eq!(line_col("ab", 99), (1, 3));
    assert_eq!(line_col("é", 1), (1, 1));
    assert_eq!(line_col("\u{feff}a = 1", 7), (1, 5));
}

#[test]
fn from_file_and_errors() {
    let dir = temp_dir("from-file");
    let file = dir.join("scene.toml");
    std::fs::write(&file, MIN.replace("fov_y = 45", "fov_y = 500")).unwrap();
    let e = Scene::from_file(&file).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}:9:9: camera.fov_y: must be in (0, 180) degrees, got 500",
            file.display()
        )
    );
    std::fs::write(&file, MIN).unwrap();
    assert_eq!(Scene::from_file(&file).unwrap(), parse(MIN).unwrap());
    let missing = dir.join("nope.toml");
    assert!(matches!(Scene::from_file(&missing), Err(Error::Io { path, .. }) if path == missing));
    std::fs::write(&file, b"[image]\nwidth = \xff\n").unwrap();
    let e = Scene::from_file(&file).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}:2:9: the scene file is not valid UTF-8", file.display())
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
