//! Hostile input as the command sees it: every case exits 2 with one
//! located line (never an abort, exit 134 with a backtrace, as before the
//! bounds of `scanline::input`), and leaves existing files as they were.
//!
//! - a primitive whose `segments` × `rings` is enormous (each count was
//!   capped alone, their product was not);
//! - a PNG whose header declares an enormous size (`diff`; and on the
//!   golden side of `check`, where that scene fails, the suite goes on and
//!   the report names it);
//! - a scene file too large to be a scene (millions of tables), too many
//!   lights, and a scene or OBJ path that is an endless device;
//! - `compare` with a key varied twice, however it is spelled.

mod common;

use std::path::Path;

use common::{code, run, stderr, stdout, TempDir};

const HEAD: &str = r#"
[image]
width = 24
height = 16
[camera]
eye = [0, 1, 4]
target = [0, 0, 0]
fov_y = 45
[materials.m]
kd = 0.5
"#;

fn scene(objects: &str) -> String {
    format!("{HEAD}{objects}")
}

/// Runs the command, expects exit 2 and one line containing every needle;
/// returns the line.
fn one_line_error(dir: &Path, args: &[&str], needles: &[&str]) -> String {
    let out = run(dir, args);
    let err = stderr(&out);
    assert_eq!(code(&out), 2, "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err}");
    }
    assert!(
        !err.contains("panicked") && !err.contains("memory allocation"),
        "{err}"
    );
    err
}

/// A PNG header declaring `w`×`h` RGBA8 pixels, with a tiny IDAT.
fn png_header(w: u32, h: u32) -> Vec<u8> {
    fn crc(data: &[u8]) -> u32 {
        // CRC-32 (IEEE), bit by bit: PNG's chunk checksum.
        let mut c = 0xffff_ffffu32;
        for &b in data {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let chunk = |kind: &[u8], data: &[u8]| {
        let mut out = (data.len() as u32).to_be_bytes().to_vec();
        let mut body = kind.to_vec();
        body.extend_from_slice(data);
        out.extend_from_slice(&body);
        out.extend_from_slice(&crc(&body).to_be_bytes());
        out
    };
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(chunk(b"IHDR", &ihdr));
    // A stored (uncompressed) deflate block of 8 zero bytes in a zlib wrapper.
    png.extend(chunk(
        b"IDAT",
        &[
            0x78, 0x01, 0x01, 0x08, 0x00, 0xf7, 0xff, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1,
        ],
    ));
    png.extend(chunk(b"IEND", &[]));
    png
}

#[test]
fn segments_times_rings_beyond_the_bound_is_a_located_error() {
    let t = TempDir::new("hostile", "segments");
    for (shape, needle) in [
        (
            "sphere = { radius = 1, segments = 65535, rings = 65535 }",
            "8589541380 triangles, more than the 16777216",
        ),
        (
            "torus = { major_radius = 1, minor_radius = 0.2, segments = 60000, rings = 60000 }",
            "more than the 16777216",
        ),
        (
            "sphere = { radius = 1, segments = 70000, rings = 4 }",
            "segments must be at most 65535, got 70000",
        ),
        (
            "cylinder = { radius = 1, height = 1, segments = 4294967295 }",
            "at most 65535",
        ),
    ] {
        std::fs::write(
            t.join("s.toml"),
            scene(&format!("[[objects]]\n{shape}\nmaterial = \"m\"\n")),
        )
        .unwrap();
        let e = one_line_error(t.path(), &["render", "s.toml", "-o", "x.png"], &[needle]);
        assert!(
            e.starts_with("s.toml:12:"),
            "located at the shape's line: {e}"
        );
        assert!(!t.join("x.png").exists());
    }
    // Within the bound it renders (4096 × 2049 is exactly 2^24 triangles:
    // the largest sphere; not rendered here, only parsed).
    let big = scanline::Scene::from_toml_str(
        &scene("[[objects]]\nsphere = { radius = 1, segments = 4096, rings = 2049 }\nmaterial = \"m\"\n"),
        Path::new("."),
        None,
    );
    assert!(big.is_ok(), "{big:?}");
    let over = scanline::Scene::from_toml_str(
        &scene("[[objects]]\nsphere = { radius = 1, segments = 4096, rings = 2050 }\nmaterial = \"m\"\n"),
        Path::new("."),
        None,
    );
    assert!(over.is_err());
}

#[test]
fn a_scene_in_code_gets_the_same_rules() {
    let mut s = scanline::Scene::from_toml_str(
        &scene("[[objects]]\ncube = {}\nmaterial = \"m\"\n"),
        Path::new("."),
        None,
    )
    .unwrap();
    s.objects[0].shape = scanline::Shape::Sphere {
        radius: 1.0,
        segments: 65535,
        rings: 65535,
    };
    let e = s.validate().unwrap_err().to_string();
    assert!(e.starts_with("objects[0]: 8589541380 triangles"), "{e}");
    assert!(scanline::render(&s).is_err());
    // Too many objects and lights.
    let mut many = s.clone();
    many.objects = vec![
        scanline::Object::new(
            scanline::Shape::Cube {
                size: scanline::glam::DVec3::ONE
            },
            0
        );
        scanline::input::MAX_OBJECTS + 1
    ];
    assert!(many.validate().unwrap_err().to_string().contains("objects"));
    let mut lights = many.clone();
    lights.objects.truncate(1);
    lights.lights =
        vec![scanline::Light::point(scanline::glam::DVec3::Y); scanline::input::MAX_LIGHTS + 1];
    assert!(lights
        .validate()
        .unwrap_err()
        .to_string()
        .starts_with("lights: 1025 lights"));
}

#[test]
fn a_png_declaring_an_enormous_size_is_an_error_in_diff_and_one_failing_scene_in_check() {
    let t = TempDir::new("hostile", "png");
    std::fs::write(t.join("huge.png"), png_header(1_000_000, 1_000_000)).unwrap();
    std::fs::write(t.join("wide.png"), png_header(u32::MAX >> 1, 3)).unwrap();
    for (a, b) in [("huge.png", "huge.png"), ("wide.png", "huge.png")] {
        one_line_error(
            t.path(),
            &["diff", a, b],
            &[a, "pixels, more than the 268435456"],
        );
    }
    // The golden side of check: that scene fails, the others run, the
    // report names it.
    std::fs::create_dir_all(t.join("suite")).unwrap();
    std::fs::create_dir_all(t.join("golden")).unwrap();
    let body =
        scene("[[objects]]\nsphere = { radius = 1, segments = 8, rings = 4 }\nmaterial = \"m\"\n");
    std::fs::write(t.join("suite/a.toml"), &body).unwrap();
    std::fs::write(t.join("suite/b.toml"), &body).unwrap();
    let blessed = run(
        t.path(),
        &[
            "check", "suite", "--golden", "golden", "--bless", "--report", "r0",
        ],
    );
    assert_eq!(code(&blessed), 0, "{}", stderr(&blessed));
    std::fs::write(t.join("golden/a.png"), png_header(1_000_000, 1_000_000)).unwrap();
    let out = run(
        t.path(),
        &["check", "suite", "--golden", "golden", "--report", "report"],
    );
    let text = stdout(&out);
    assert_eq!(code(&out), 1, "{text}{}", stderr(&out));
    assert!(
        text.contains("FAIL  a") && text.contains("PASS  b"),
        "{text}"
    );
    assert!(text.contains("1 passed, 1 failed"), "{text}");
    let page = std::fs::read_to_string(t.join("report/index.html")).unwrap();
    assert!(
        page.contains("golden/a.png: the PNG declares 1000000x1000000 pixels"),
        "the report names it"
    );
    // The golden was left as it was.
    assert_eq!(
        std::fs::read(t.join("golden/a.png")).unwrap(),
        png_header(1_000_000, 1_000_000)
    );
}

#[test]
fn oversized_scene_files_and_endless_devices_are_errors() {
    let t = TempDir::new("hostile", "sizes");
    // Millions of tables: a file beyond the scene bound, rejected from its
    // size before it is read.
    let table = "[[objects]]\ncube = {}\nmaterial = \"m\"\n";
    let n = (scanline::input::MAX_SCENE_BYTES as usize) / table.len() + 1;
    std::fs::write(t.join("big.toml"), scene(&table.repeat(n))).unwrap();
    one_line_error(
        t.path(),
        &["render", "big.toml", "-o", "x.png"],
        &[
            "big.toml: the file has",
            "more than the 16777216 bytes a scene file may have",
        ],
    );
    // Within the size, more objects than a scene may have.
    std::fs::write(
        t.join("objects.toml"),
        scene(&table.repeat(scanline::input::MAX_OBJECTS + 1)),
    )
    .unwrap();
    one_line_error(
        t.path(),
        &["render", "objects.toml", "-o", "x.png"],
        &["objects.toml:", "objects[65536]: more than 65536 objects"],
    );
    // More lights than a scene may have.
    let light = "[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\n";
    std::fs::write(
        t.join("lights.toml"),
        scene(&format!("{}{table}", light.repeat(2000))),
    )
    .unwrap();
    one_line_error(
        t.path(),
        &["render", "lights.toml", "-o", "x.png"],
        &["lights.toml: lights: 2000 lights, more than 1024"],
    );
    // An endless device as the scene and as the OBJ.
    #[cfg(unix)]
    {
        one_line_error(
            t.path(),
            &["render", "/dev/zero", "-o", "x.png"],
            &["/dev/zero: not a text file"],
        );
        std::fs::write(
            t.join("mesh.toml"),
            scene("[[objects]]\nmesh = \"/dev/zero\"\nmaterial = \"m\"\n"),
        )
        .unwrap();
        one_line_error(
            t.path(),
            &["render", "mesh.toml", "-o", "x.png"],
            &["/dev/zero: not a text file"],
        );
        one_line_error(
            t.path(),
            &["diff", "/dev/zero", "/dev/zero"],
            &["/dev/zero: not a PNG file"],
        );
    }
    assert!(!t.join("x.png").exists());
}

#[test]
fn a_key_varied_twice_is_rejected_in_one_line() {
    let t = TempDir::new("hostile", "vary");
    std::fs::write(
        t.join("s.toml"),
        scene("[[objects]]\ncube = {}\nmaterial = \"m\"\n"),
    )
    .unwrap();
    for (args, key) in [
        (
            vec!["--vary", "fov_y=30,40", "--vary", "camera.fov_y=50"],
            "camera.fov_y",
        ),
        (
            vec!["--vary", "fov_y=30,40", "--vary", "fov_y=50"],
            "camera.fov_y",
        ),
        (
            vec![
                "--shading",
                "flat,phong",
                "--vary",
                "render.shading=gouraud",
            ],
            "render.shading",
        ),
    ] {
        let mut all = vec!["compare", "s.toml", "-o", "sheet.png"];
        all.extend(args);
        one_line_error(t.path(), &all, &[key, "vary each key once"]);
        assert!(!t.join("sheet.png").exists());
    }
}

/// Standard output that cannot be written: a full device is one line and
/// exit 2; a reader that closed its end (`| head`) ends the output
/// quietly, never a panic.
#[test]
fn standard_output_that_cannot_be_written() {
    use std::process::{Command, Stdio};
    let bin = env!("CARGO_BIN_EXE_scanline");
    if std::path::Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(bin)
            .args(["lut", "--format", "csv"])
            .stdout(full)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("standard output: "), "{err}");
    }
    for args in [
        &["lut", "--format", "csv"][..],
        &["lut", "--format", "table"],
    ] {
        let mut child = Command::new(bin)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(out.status.code(), Some(0), "{err}");
    }
}
