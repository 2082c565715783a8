//! `scanline study`: the three files, the CSV's numbers recomputed here
//! from renders of our own, `--target-error`, bad keys, `segments`, the
//! per-stage columns; and `compare --reference exact`.
//!
//! Everything runs on tiny images with one timed run and a 2 × 2 exact
//! reference, so that the debug build stays quick.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{code, run, stderr, stdout, TempDir};
use scanline::{Scene, Shading, Shape};

/// A small scene with every tessellated primitive and a shadow-casting
/// light.
const SCENE: &str = r#"
[image]
width = 32
height = 24
background = [0.2, 0.3, 0.4]

[camera]
eye = [0.0, 2.0, 5.0]
target = [0.0, 0.4, 0.0]
fov_y = 45.0

[render]
shading = "gouraud"
threads = 1

[ambient]
intensity = 0.2

[[lights]]
type = "directional"
direction = [-0.5, -1.0, -0.4]
shadows = true

[materials.m]
kd = [0.7, 0.4, 0.2]
ks = 0.3
shininess = 20.0

[[objects]]
plane = { size = [6.0, 6.0] }
material = "m"

[[objects]]
sphere = { radius = 0.6 }
material = "m"
translate = [-1.0, 0.6, 0.0]

[[objects]]
cylinder = { radius = 0.3, height = 0.8 }
material = "m"
translate = [0.6, 0.4, -0.5]

[[objects]]
torus = { major_radius = 0.4, minor_radius = 0.12 }
material = "m"
translate = [0.8, 0.3, 0.9]
"#;

/// The CSV as a header and rows of named fields.
fn read_csv(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            let fields: Vec<&str> = l.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{l}");
            header
                .iter()
                .cloned()
                .zip(fields.iter().map(|f| (*f).to_string()))
                .collect()
        })
        .collect()
}

fn scene(dir: &TempDir) -> std::path::PathBuf {
    let path = dir.join("tiny.toml");
    std::fs::write(&path, SCENE).unwrap();
    path
}

/// The scene with `shading` and every primitive at `segments` (rings
/// `segments / 2`, at least 2 for a sphere and 3 for a torus), set here
/// on the scene itself, not through the study's machinery.
fn variant(shading: Shading, segments: u32) -> Scene {
    let mut s = Scene::from_toml_str(SCENE, Path::new("."), None).unwrap();
    s.render.shading = shading;
    for o in &mut s.objects {
        match &mut o.shape {
            Shape::Sphere {
                segments: n, rings, ..
            } => {
                (*n, *rings) = (segments, (segments / 2).max(2));
            }
            Shape::Torus {
                segments: n, rings, ..
            } => {
                (*n, *rings) = (segments, (segments / 2).max(3));
            }
            Shape::Cylinder { segments: n, .. } => *n = segments,
            _ => {}
        }
    }
    s
}

/// RMSE over the R, G, B samples of two 8-bit images, from integer sums.
fn rmse(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    let sum: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| u64::from(x.abs_diff(y)).pow(2))
        .sum();
    (sum as f64 / a.as_raw().len() as f64).sqrt()
}

/// The fraction of pixels both frames see a surface at whose lit state
/// (mask ≥ ½) differs.
fn lit_disagreement(a: &scanline::Frame, b: &scanline::Frame) -> f64 {
    let (ma, mb) = (&a.masks[0].mask, &b.masks[0].mask);
    let mut visible = 0;
    let mut differ = 0;
    for i in 0..a.depth.len() {
        if a.depth[i] > 0.0 && b.depth[i] > 0.0 {
            visible += 1;
            differ += usize::from((ma[i] >= 0.5) != (mb[i] >= 0.5));
        }
    }
    differ as f64 / visible as f64
}

#[test]
fn a_study_writes_three_files_whose_numbers_we_can_recompute() {
    let dir = TempDir::new("study", "files");
    let path = scene(&dir);
    let out = run(
        dir.path(),
        &[
            "study",
            path.to_str().unwrap(),
            "--vary",
            "shading=flat,phong",
            "--vary",
            "segments=6,24",
            "--runs",
            "1",
            "--exact-samples",
            "2",
            "--out",
            "res",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    for f in ["study.csv", "study.md", "study.png"] {
        assert!(dir.join("res").join(f).is_file(), "{f}");
    }
    let png = image::open(dir.join("res/study.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1200, 800));
    let rows = read_csv(&dir.join("res/study.csv"));
    // Cross-product order, the first --vary outermost.
    let order: Vec<(String, String)> = rows
        .iter()
        .map(|r| (r["shading"].clone(), r["segments"].clone()))
        .collect();
    let want = [
        ("flat", "6"),
        ("flat", "24"),
        ("phong", "6"),
        ("phong", "24"),
    ];
    assert_eq!(
        order,
        want.map(|(a, b)| (a.to_string(), b.to_string())).to_vec()
    );
    // The exact reference, rendered here (it ignores shading and
    // tessellation, so any variant's scene gives it).
    let reference = scanline::reference::render_exact(&variant(Shading::Flat, 6), 2).unwrap();
    let ref_img = reference.to_rgb8();
    for (r, (shading, segments)) in rows.iter().zip([
        (Shading::Flat, 6),
        (Shading::Flat, 24),
        (Shading::Phong, 6),
        (Shading::Phong, 24),
    ]) {
        let frame = scanline::render(&variant(shading, segments)).unwrap();
        // Decoded from a PNG as a user would read it.
        let png = dir.join("v.png");
        frame.save_png(&png).unwrap();
        let img = image::open(&png).unwrap().to_rgb8();
        assert_eq!(r["rmse"], format!("{:.4}", rmse(&img, &ref_img)), "{r:?}");
        assert_eq!(
            r["lit_differs"],
            format!("{:.6}", lit_disagreement(&frame, &reference)),
            "{r:?}"
        );
        assert_eq!(r["triangles"], frame.stats.triangles.to_string());
        let max = img
            .as_raw()
            .iter()
            .zip(ref_img.as_raw())
            .map(|(&a, &b)| a.abs_diff(b))
            .max()
            .unwrap();
        assert_eq!(r["max_abs"], max.to_string());
    }
    // Finer tessellation, more triangles; Phong with many segments is the
    // closest to the exact surface.
    let tri = |i: usize| rows[i]["triangles"].parse::<u64>().unwrap();
    assert!(tri(1) > tri(0));
    let err = |i: usize| rows[i]["rmse"].parse::<f64>().unwrap();
    assert!(err(3) < err(0), "{rows:?}");
    // The Markdown: the same rows by time, the Pareto front marked.
    let md = std::fs::read_to_string(dir.join("res/study.md")).unwrap();
    let table: Vec<&str> = md.lines().filter(|l| l.starts_with("| ")).collect();
    assert_eq!(table.len(), 1 + rows.len());
    let times: Vec<f64> = table[1..]
        .iter()
        .map(|l| l.split(" | ").nth(2).unwrap().parse().unwrap())
        .collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
    assert!(table[1].ends_with("| ✓ |"), "the fastest is on the front");
}

#[test]
fn the_per_stage_columns_exist() {
    let dir = TempDir::new("study", "stages");
    let path = scene(&dir);
    let out = run(
        dir.path(),
        &[
            "study",
            path.to_str().unwrap(),
            "--vary",
            "shadow_map=16,64",
            "--runs",
            "3",
            "--exact-samples",
            "1",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    // The default folder.
    let rows = read_csv(&dir.join("study/study.csv"));
    assert_eq!(rows.len(), 2);
    // Again: every column but the times is the same bytes.
    let again = run(
        dir.path(),
        &[
            "study",
            path.to_str().unwrap(),
            "--vary",
            "shadow_map=16,64",
            "--runs",
            "1",
            "--exact-samples",
            "1",
            "--out",
            "again",
        ],
    );
    assert_eq!(code(&again), 0, "{}", stderr(&again));
    let untimed = |rows: &[BTreeMap<String, String>]| -> Vec<Vec<(String, String)>> {
        rows.iter()
            .map(|r| {
                r.iter()
                    .filter(|(k, _)| !k.ends_with("_ms"))
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect()
            })
            .collect()
    };
    let second = read_csv(&dir.join("again/study.csv"));
    assert_eq!(untimed(&rows), untimed(&second));
    assert_eq!(untimed(&rows)[0].len(), 9, "{:?}", untimed(&rows));
    for r in &rows {
        for c in [
            "time_ms",
            "prepare_ms",
            "vertex_ms",
            "raster_ms",
            "shadow_ms",
            "transparency_ms",
            "display_ms",
        ] {
            let v: f64 = r[c].parse().unwrap_or_else(|_| panic!("{c}: {:?}", r[c]));
            assert!(v >= 0.0, "{c}");
        }
        // The light casts shadows: its passes take time; no glass.
        assert!(r["shadow_ms"].parse::<f64>().unwrap() > 0.0);
        assert_eq!(r["transparency_ms"], "0.000");
        for c in ["rmse", "mean_abs", "psnr", "over_1_level", "lit_differs"] {
            assert!(r[c].parse::<f64>().is_ok(), "{c}: {:?}", r[c]);
        }
    }
}

#[test]
fn target_error_names_the_fastest_setting_within_it_or_exits_1() {
    let dir = TempDir::new("study", "target");
    let path = scene(&dir);
    let args = |e: &str| -> Vec<String> {
        [
            "study",
            path.to_str().unwrap(),
            "--vary",
            "segments=4,32",
            "--vary",
            "shading=flat,phong",
            "--runs",
            "1",
            "--exact-samples",
            "2",
            "--target-error",
            e,
        ]
        .map(str::to_string)
        .to_vec()
    };
    let run_with = |e: &str| {
        let a = args(e);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        run(dir.path(), &a)
    };
    let out = run_with("1000");
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let rows = read_csv(&dir.join("study/study.csv"));
    // Everything is within 1000 levels: the fastest setting of all.
    let fastest = rows
        .iter()
        .min_by(|a, b| {
            let t = |r: &BTreeMap<String, String>| r["time_ms"].parse::<f64>().unwrap();
            t(a).total_cmp(&t(b))
        })
        .unwrap();
    assert_eq!(
        stdout(&out).trim(),
        format!(
            "segments={} shading={}",
            fastest["segments"], fastest["shading"]
        )
    );
    let best = rows
        .iter()
        .map(|r| r["rmse"].parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(best > 0.0);
    let out = run_with(&format!("{}", best / 2.0));
    assert_eq!(code(&out), 1, "{}", stderr(&out));
    assert!(stdout(&out).is_empty());
    assert!(
        stderr(&out).starts_with("no setting has an RMSE of at most"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = TempDir::new("study", "bad");
    let path = scene(&dir);
    for (vary, want) in [
        ("nosuchkey=1,2", "--vary: \"nosuchkey\" is not a key"),
        ("shading=glossy", "--vary shading=glossy: render.shading:"),
        (
            "segments=2",
            "--vary segments=2: must be an integer in 3..=",
        ),
        ("shadow_map=3", "--vary shadow_map=3: lights[0].shadow_map:"),
    ] {
        let out = run(
            dir.path(),
            &["study", path.to_str().unwrap(), "--vary", vary],
        );
        assert_eq!(code(&out), 2, "{vary}: {}", stderr(&out));
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with(want), "{vary}: {err}");
        assert!(!dir.join("study").exists(), "nothing written for {vary}");
    }
    let out = run(
        dir.path(),
        &[
            "study",
            path.to_str().unwrap(),
            "--vary",
            "pcf=0,1",
            "--runs",
            "0",
        ],
    );
    assert_eq!(code(&out), 2);
    assert!(stderr(&out).starts_with("--runs: must be in 1..="));
}

#[test]
fn a_rasterizer_reference_is_the_named_variant() {
    let dir = TempDir::new("study", "variant");
    let path = scene(&dir);
    let out = run(
        dir.path(),
        &[
            "study",
            path.to_str().unwrap(),
            "--vary",
            "shadow_map=32,512",
            "--reference",
            "shadow_map=512",
            "--runs",
            "1",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let rows = read_csv(&dir.join("study/study.csv"));
    // The reference itself has no error, and the same lit states.
    assert_eq!(rows[1]["rmse"], "0.0000");
    assert_eq!(rows[1]["psnr"], "inf");
    assert_eq!(rows[1]["lit_differs"], "0.000000");
    assert_ne!(rows[0]["rmse"], "0.0000");
}

#[test]
fn compare_measures_cells_against_the_exact_reference() {
    let dir = TempDir::new("study", "compare");
    let path = scene(&dir);
    let out = run(
        dir.path(),
        &[
            "compare",
            path.to_str().unwrap(),
            "--shading",
            "flat,phong",
            "--reference",
            "exact",
            "-o",
            "sheet.png",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains("reference: exact, 8\u{d7}8 samples a pixel (1 distinct)"),
        "{text}"
    );
    // Each cell's RMSE against the 8 × 8 exact reference, computed here.
    let reference = scanline::reference::render_exact(&variant(Shading::Flat, 64), 8)
        .unwrap()
        .to_rgb8();
    for (name, shading) in [("flat", Shading::Flat), ("phong", Shading::Phong)] {
        let mut s = Scene::from_toml_str(SCENE, Path::new("."), None).unwrap();
        s.render.shading = shading;
        let img = scanline::render(&s).unwrap().to_rgb8();
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("shading = {name}")))
            .unwrap_or_else(|| panic!("no row for {name} in {text}"));
        let fields: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(
            fields[4],
            format!("{:.3}", rmse(&img, &reference)),
            "{line}"
        );
    }
}

#[test]
fn render_stats_keep_their_first_line_and_add_the_display_stage() {
    let dir = TempDir::new("study", "stats");
    let path = scene(&dir);
    let out = run(
        dir.path(),
        &["render", path.to_str().unwrap(), "-o", "a.png", "--stats"],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    // `N triangles, F fragments, T threads: prepare … ms, vertex … ms,
    // raster … ms, shadows … ms`, as tools parse it.
    let (counts, times) = lines[0].split_once(": ").unwrap();
    let counts: Vec<&str> = counts.split(", ").collect();
    assert!(counts[0].ends_with(" triangles") && counts[2] == "1 threads");
    let stages: Vec<&str> = times
        .split(", ")
        .map(|t| t.split(' ').next().unwrap())
        .collect();
    assert_eq!(stages, ["prepare", "vertex", "raster", "shadows"]);
    assert!(times.ends_with(" ms"));
    let display = lines
        .iter()
        .find_map(|l| l.strip_prefix("display: "))
        .unwrap_or_else(|| panic!("no display line in {err:?}"));
    let ms: f64 = display.strip_suffix(" ms").unwrap().parse().unwrap();
    assert!(ms >= 0.0);
}
