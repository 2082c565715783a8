//! Contact sheets: variants of a scene at full resolution, side by side,
//! labelled; the command line's `--shading` and `--vary`.

use std::path::Path;
use std::process::Command;

use scanline::compare::{contact_sheet, variants, Vary};
use scanline::golden::{assert_matches, Tolerance};

const SCENE: &str = "examples/scenes/explain-fill.toml";

fn sheet(vary: &[Vary]) -> (image::RgbImage, Vec<Vec<(String, image::RgbImage)>>) {
    let text = std::fs::read_to_string(SCENE).unwrap();
    let rows = variants(
        &text,
        Path::new("examples/scenes"),
        Some(Path::new(SCENE)),
        vary,
        "--vary",
    )
    .unwrap();
    let cells: Vec<Vec<(String, image::RgbImage)>> = rows
        .into_iter()
        .map(|row| {
            row.into_iter()
                .map(|v| (v.label, scanline::render(&v.scene).unwrap().to_rgb8()))
                .collect()
        })
        .collect();
    (
        contact_sheet(&cells, Some("explain-fill.toml")).unwrap(),
        cells,
    )
}

#[test]
fn a_shading_sheet_matches_its_golden_and_holds_every_cell_at_full_size() {
    let (img, cells) = sheet(&[Vary::parse("shading=flat,gouraud,phong", "--shading").unwrap()]);
    assert_matches("tests/golden/compare/shading.png", &img, Tolerance::EXACT);
    assert_eq!(cells.len(), 1);
    let labels: Vec<&str> = cells[0].iter().map(|c| c.0.as_str()).collect();
    assert_eq!(
        labels,
        ["shading = flat", "shading = gouraud", "shading = phong"]
    );
    // Each cell is the plain render, pixel for pixel, somewhere on the sheet
    // (found by its top-left pixel and checked whole).
    for (_, cell) in &cells[0] {
        assert_eq!((cell.width(), cell.height()), (40, 30));
        let found = (0..img.height() - cell.height()).any(|y| {
            (0..img.width() - cell.width()).any(|x| {
                (0..cell.height()).all(|j| {
                    (0..cell.width()).all(|i| img.get_pixel(x + i, y + j) == cell.get_pixel(i, j))
                })
            })
        });
        assert!(found, "a cell is missing from the sheet");
    }
}

#[test]
fn two_keys_make_a_grid() {
    let (img, cells) = sheet(&[
        Vary::parse("fov_y=30,40,50", "--vary").unwrap(),
        Vary::parse("lights[0].intensity=0.5,1", "--vary").unwrap(),
    ]);
    assert_eq!(cells.len(), 2);
    assert!(cells.iter().all(|r| r.len() == 3));
    assert_eq!(cells[1][2].0, "fov_y = 50, lights[0].intensity = 1");
    assert!(img.width() > 3 * 40 && img.height() > 2 * 30);
}

fn scanline(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_scanline"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_command_writes_a_sheet_and_rejects_bad_values() {
    let dir = std::env::temp_dir().join(format!("scanline-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("sheet.png");
    let o = scanline(&[
        "compare",
        SCENE,
        "--shading",
        "flat,phong",
        "--overlay",
        "wireframe",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&out).unwrap();
    assert!(img.width() > 80);
    let o = scanline(&[
        "compare",
        SCENE,
        "--vary",
        "lights[0].shadow_map=3",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    let err = err.trim();
    assert!(
        err.starts_with("--vary lights[0].shadow_map=3: lights[0].shadow_map: must be in 16..="),
        "{err}"
    );
    assert!(err.ends_with(", got 3") && !err.contains('\n'), "{err}");
    let o = scanline(&["compare", SCENE, "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Error next to time: `--reference` measures every cell against one more
/// variant. The cell equal to the reference has no error; the others have
/// what the diff module measures between the two images, which this test
/// computes itself from the two cells' pixels; the sheet holds no times,
/// so two runs give the same pixels.
#[test]
fn a_reference_puts_each_cells_error_beside_its_time() {
    let dir = std::env::temp_dir().join(format!("scanline-compare-ref-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |name: &str| {
        let out = dir.join(name);
        let o = scanline(&[
            "compare",
            "examples/scenes/shading-phong.toml",
            "--shading",
            "flat,phong",
            "--reference",
            "shading=phong",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (
            String::from_utf8_lossy(&o.stdout).into_owned(),
            image::open(&out).unwrap().to_rgb8(),
        )
    };
    let (table, sheet) = run("a.png");
    let row = |name: &str| -> Vec<String> {
        let line = table
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("no row {name:?} in\n{table}"));
        line[name.len()..]
            .split_whitespace()
            .map(str::to_string)
            .collect()
    };
    // ms, RMSE, max, changed
    let phong = row("shading = phong");
    assert_eq!(&phong[1..], ["0.000", "0", "0.00%"], "{table}");
    let flat = row("shading = flat");
    let ms: f64 = flat[0].parse().unwrap();
    assert!(ms > 0.0, "{table}");
    // The error, computed here from the two renders.
    let render = |shading: &str| {
        let mut s = scanline::Scene::from_file("examples/scenes/shading-phong.toml").unwrap();
        s.render.shading = match shading {
            "flat" => scanline::Shading::Flat,
            _ => scanline::Shading::Phong,
        };
        scanline::render(&s).unwrap().to_rgb8()
    };
    let (a, b) = (render("flat"), render("phong"));
    let (mut sq, mut max) = (0.0f64, 0u8);
    for (p, q) in a.as_raw().iter().zip(b.as_raw()) {
        let d = p.abs_diff(*q);
        sq += f64::from(d) * f64::from(d);
        max = max.max(d);
    }
    let rmse = (sq / a.as_raw().len() as f64).sqrt();
    assert_eq!(flat[1], format!("{rmse:.3}"), "{table}");
    assert_eq!(flat[2], max.to_string(), "{table}");
    assert!(max > 0);
    assert!(table.contains("reference: shading = phong"), "{table}");
    // No times on the sheet: a second run gives the same pixels.
    let (_, again) = run("b.png");
    assert!(sheet == again, "the sheet changed between runs");
    // A reference takes one value.
    let o = scanline(&[
        "compare",
        SCENE,
        "--shading",
        "flat",
        "--reference",
        "shading=flat,phong",
        "-o",
        dir.join("c.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("--reference: "), "{err}");
    assert!(!dir.join("c.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
