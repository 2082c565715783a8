//! `scanline diff`: metrics, tolerances, exit codes (0 within tolerance,
//! 1 different, 2 bad input), diff images and JSON, through the binary.

use std::path::Path;

use image::{ImageEncoder, RgbImage};

mod common;

use common::{code, run, stderr, stdout, TempDir};

/// Writes a PNG of any colour type.
fn write_png(path: &Path, w: u32, h: u32, data: &[u8], color: image::ExtendedColorType) {
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(data, w, h, color)
        .unwrap();
    std::fs::write(path, out).unwrap();
}

/// A 16×12 RGB test pattern.
fn pattern() -> RgbImage {
    RgbImage::from_fn(16, 12, |x, y| {
        image::Rgb([(x * 15) as u8, (y * 20) as u8, ((x + y) * 7) as u8])
    })
}

fn save(img: &RgbImage, path: &Path) {
    scanline::save_rgb8_png(img, path).unwrap();
}

/// The value of `"key":` in a flat JSON object (up to the next , or }).
fn json_value<'a>(json: &'a str, key: &str) -> &'a str {
    let pat = format!("\"{key}\":");
    let start = json
        .find(&pat)
        .unwrap_or_else(|| panic!("no {key} in {json}"))
        + pat.len();
    let rest = &json[start..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    &rest[..end]
}

#[test]
fn identical_images_have_exact_metrics() {
    let dir = TempDir::new("diff", "identical");
    save(&pattern(), &dir.join("a.png"));
    save(&pattern(), &dir.join("b.png"));
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let json = stdout(&out);
    assert_eq!(json.lines().count(), 1, "one JSON object: {json}");
    let json = json.trim();
    assert!(json.starts_with('{') && json.ends_with('}'));
    for (key, value) in [
        ("diff_pixels", "0"),
        ("changed_pixels", "0"),
        ("failing_pixels", "0"),
        ("aa_pixels", "0"),
        ("mae", "0"),
        ("rmse", "0"),
        ("psnr_db", "null"),
        ("psnr_infinite", "true"),
        ("ssim", "1"),
        ("passed", "true"),
        ("verdict", "\"pass\""),
        ("width", "16"),
        ("height", "12"),
        ("pixels", "192"),
    ] {
        assert_eq!(json_value(json, key), value, "{key} in {json}");
    }
    assert!(json.contains(r#""max_delta":{"r":0,"g":0,"b":0,"a":0,"max":0}"#));
    assert!(json.contains(r#""a":"a.png","b":"b.png""#));
    assert!(stderr(&out).is_empty());
    // The text report says ∞.
    let out = run(&dir.0, &["diff", "a.png", "b.png"]);
    assert_eq!(code(&out), 0);
    let text = stdout(&out);
    assert!(text.contains("PSNR ∞ (identical)"), "{text}");
    assert!(
        text.contains("SSIM 1 (luma, 11x11 Gaussian window, sigma 1.5; unitless, 1 = identical)"),
        "{text}"
    );
    assert!(
        text.lines()
            .last()
            .unwrap()
            .starts_with("PASS: 0 failing pixels"),
        "{text}"
    );
}

#[test]
fn one_pixel_changed_by_one_level() {
    let dir = TempDir::new("diff", "one-level");
    let a = pattern();
    let mut b = a.clone();
    b.get_pixel_mut(5, 7).0[2] += 1;
    save(&a, &dir.join("a.png"));
    save(&b, &dir.join("b.png"));
    // pixelmatch does not count it: exit 0 by default.
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let json = stdout(&out);
    assert_eq!(json_value(&json, "diff_pixels"), "0");
    assert_eq!(json_value(&json, "changed_pixels"), "1");
    assert!(
        json.contains(r#""max_delta":{"r":0,"g":0,"b":1,"a":0,"max":1}"#),
        "{json}"
    );
    // MAE = 1 / (192 pixels · 3 channels); RMSE = √(1/576).
    assert_eq!(
        json_value(&json, "mae").parse::<f64>().unwrap(),
        1.0 / 576.0
    );
    assert_eq!(
        json_value(&json, "rmse").parse::<f64>().unwrap(),
        (1.0f64 / 576.0).sqrt()
    );
    let psnr: f64 = json_value(&json, "psnr_db").parse().unwrap();
    assert!((psnr - 10.0 * (255.0f64 * 255.0 * 576.0).log10()).abs() < 1e-9);
    // Any changed level fails with --max-delta 0: exit 1, the verdict on
    // stderr in one line.
    let out = run(
        &dir.0,
        &["diff", "a.png", "b.png", "--json", "--max-delta", "0"],
    );
    assert_eq!(code(&out), 1);
    assert_eq!(json_value(&stdout(&out), "failing_pixels"), "1");
    assert_eq!(
        stderr(&out).trim(),
        "FAIL: 1 failing pixel (limit 0): 0 different by pixelmatch at threshold 0.1, 1 over max-delta 0 (decided by fail_over)"
    );
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--max-delta", "1"]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    // Threshold 0: pixelmatch counts it.
    let out = run(
        &dir.0,
        &["diff", "a.png", "b.png", "--json", "--threshold", "0"],
    );
    assert_eq!(code(&out), 1);
    assert_eq!(json_value(&stdout(&out), "diff_pixels"), "1");
}

#[test]
fn fail_over_limits() {
    let dir = TempDir::new("diff", "fail-over");
    let a = pattern();
    let mut b = a.clone();
    for x in 0..5 {
        *b.get_pixel_mut(x + 3, 4) = image::Rgb([255, 255, 255]);
    }
    save(&a, &dir.join("a.png"));
    save(&b, &dir.join("b.png"));
    let diff = |extra: &[&str]| {
        let mut args = vec!["diff", "a.png", "b.png", "--json"];
        args.extend_from_slice(extra);
        run(&dir.0, &args)
    };
    let out = diff(&[]);
    assert_eq!(code(&out), 1);
    assert_eq!(json_value(&stdout(&out), "diff_pixels"), "5");
    assert_eq!(code(&diff(&["--fail-over", "5"])), 0);
    assert_eq!(code(&diff(&["--fail-over", "4"])), 1);
    // 5 of 192 pixels is 2.6%.
    assert_eq!(code(&diff(&["--fail-over-percent", "2.7"])), 0);
    let out = diff(&["--fail-over-percent", "2.5"]);
    assert_eq!(code(&out), 1);
    assert!(stdout(&out).contains(r#""fail_over_percent":2.5"#));
    assert_eq!(
        code(&diff(&["--fail-over", "5", "--fail-over-percent", "1"])),
        2
    );
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = TempDir::new("diff", "bad");
    save(&pattern(), &dir.join("a.png"));
    save(
        &RgbImage::from_pixel(17, 12, image::Rgb([0, 0, 0])),
        &dir.join("wide.png"),
    );
    let good = std::fs::read(dir.join("a.png")).unwrap();
    std::fs::write(dir.join("truncated.png"), &good[..good.len() / 2]).unwrap();
    std::fs::write(dir.join("text.png"), "this is not an image\n").unwrap();
    let cases: [(&[&str], &str); 7] = [
        (
            &["diff", "a.png", "wide.png"],
            "wide.png: the images differ in size: a.png is 16x12, wide.png is 17x12",
        ),
        (
            &["diff", "a.png", "truncated.png"],
            "truncated.png: truncated or corrupt PNG: ",
        ),
        (
            &["diff", "text.png", "a.png"],
            "text.png: not a PNG file (no PNG signature)",
        ),
        (&["diff", "a.png", "missing.png"], "missing.png: "),
        (
            &["diff", "a.png", "a.png", "--threshold", "2"],
            "--threshold: must be in [0, 1], got 2",
        ),
        (
            &["diff", "a.png", "a.png", "--ignore", "1,2"],
            "region: expected x,y,w,h",
        ),
        (
            &["diff", "a.png", "a.png", "--mask", "wide.png"],
            "wide.png: the mask is 17x12, the images are 16x12",
        ),
    ];
    for (args, message) in cases {
        let out = run(&dir.0, args);
        assert_eq!(code(&out), 2, "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{args:?}: one line: {err}");
        assert!(
            err.contains(message),
            "{args:?}: {err:?} does not contain {message:?}"
        );
        assert!(stdout(&out).is_empty(), "{args:?}");
    }
    // --heatmap needs --out.
    let out = run(&dir.0, &["diff", "a.png", "a.png", "--heatmap"]);
    assert_eq!(code(&out), 2);
    assert_eq!(stderr(&out).lines().count(), 1, "{}", stderr(&out));
}

#[test]
fn diff_and_heatmap_images() {
    let dir = TempDir::new("diff", "images");
    let a = pattern();
    let mut b = a.clone();
    *b.get_pixel_mut(2, 3) = image::Rgb([255, 0, 255]);
    b.get_pixel_mut(9, 9).0[0] += 1;
    save(&a, &dir.join("a.png"));
    save(&b, &dir.join("b.png"));
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--out", "d.png"]);
    assert_eq!(code(&out), 1);
    let d = image::open(dir.join("d.png")).unwrap().to_rgb8();
    assert_eq!(d.dimensions(), (16, 12));
    assert_eq!(d.get_pixel(2, 3).0, [255, 0, 0], "different: red");
    let grey = d.get_pixel(9, 9).0;
    assert!(
        grey[0] == grey[1] && grey[1] == grey[2] && grey[0] > 200,
        "similar: faded grey {grey:?}"
    );
    // With --max-delta 0 the one-level pixel fails too, and is red.
    let out = run(
        &dir.0,
        &[
            "diff",
            "a.png",
            "b.png",
            "--out",
            "d0.png",
            "--max-delta",
            "0",
        ],
    );
    assert_eq!(code(&out), 1);
    let d0 = image::open(dir.join("d0.png")).unwrap().to_rgb8();
    assert_eq!(d0.get_pixel(9, 9).0, [255, 0, 0]);
    // The heat map is wider (colour bar) and taller (room for it).
    let out = run(
        &dir.0,
        &["diff", "a.png", "b.png", "--out", "h.png", "--heatmap"],
    );
    assert_eq!(code(&out), 1);
    let h = image::open(dir.join("h.png")).unwrap().to_rgb8();
    assert!(
        h.width() > 16 + 40 && h.height() >= 64,
        "{:?}",
        h.dimensions()
    );
    assert_ne!(h.get_pixel(2, 3), h.get_pixel(0, 0));
    // No temporary files are left behind.
    let names: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn ignore_regions_and_masks() {
    let dir = TempDir::new("diff", "ignore");
    let a = pattern();
    let mut b = a.clone();
    *b.get_pixel_mut(10, 2) = image::Rgb([255, 255, 255]);
    *b.get_pixel_mut(11, 3) = image::Rgb([0, 0, 0]);
    save(&a, &dir.join("a.png"));
    save(&b, &dir.join("b.png"));
    let out = run(
        &dir.0,
        &["diff", "a.png", "b.png", "--json", "--ignore", "10,2,1,1"],
    );
    assert_eq!(code(&out), 1);
    assert_eq!(json_value(&stdout(&out), "diff_pixels"), "1");
    assert_eq!(json_value(&stdout(&out), "compared_pixels"), "191");
    let out = run(
        &dir.0,
        &[
            "diff", "a.png", "b.png", "--json", "--ignore", "10,2,1,1", "--ignore", "11,3,5,5",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    // A mask: black where ignored.
    let mask = RgbImage::from_fn(16, 12, |x, _| {
        if x >= 8 {
            image::Rgb([0, 0, 0])
        } else {
            image::Rgb([255, 255, 255])
        }
    });
    save(&mask, &dir.join("mask.png"));
    let out = run(
        &dir.0,
        &["diff", "a.png", "b.png", "--json", "--mask", "mask.png"],
    );
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    assert_eq!(json_value(&stdout(&out), "compared_pixels"), "96");
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--ignore", "16,0,1,1"]);
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("--ignore: region 16,0,1,1 lies outside the 16x12 image"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn grey_and_sixteen_bit_inputs() {
    use image::ExtendedColorType as E;
    let dir = TempDir::new("diff", "formats");
    // Grey 8-bit against the same values as RGB: identical.
    let grey: Vec<u8> = (0..48u32).map(|i| (i * 5) as u8).collect();
    let rgb: Vec<u8> = grey.iter().flat_map(|&v| [v, v, v]).collect();
    write_png(&dir.join("g.png"), 8, 6, &grey, E::L8);
    write_png(&dir.join("rgb.png"), 8, 6, &rgb, E::Rgb8);
    let out = run(
        &dir.0,
        &["diff", "g.png", "rgb.png", "--json", "--max-delta", "0"],
    );
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    assert_eq!(json_value(&stdout(&out), "bit_depth"), "8");
    // 16-bit RGBA: levels are 16-bit.
    let s16 = |bump: u16| -> Vec<u8> {
        (0..48u16)
            .flat_map(|i| {
                let v = i * 1000 + if i == 7 { bump } else { 0 };
                [v, 60000 - v, 1234, 65535]
            })
            .flat_map(u16::to_ne_bytes)
            .collect()
    };
    write_png(&dir.join("a16.png"), 8, 6, &s16(0), E::Rgba16);
    write_png(&dir.join("b16.png"), 8, 6, &s16(300), E::Rgba16);
    let out = run(&dir.0, &["diff", "a16.png", "b16.png", "--json"]);
    assert_eq!(
        code(&out),
        0,
        "300/65535 is about one 8-bit level: {}",
        stdout(&out)
    );
    let json = stdout(&out);
    assert_eq!(json_value(&json, "bit_depth"), "16");
    assert!(
        json.contains(r#""max_delta":{"r":300,"g":300,"b":0,"a":0,"max":300}"#),
        "{json}"
    );
    assert_eq!(
        code(&run(
            &dir.0,
            &["diff", "a16.png", "b16.png", "--max-delta", "299"]
        )),
        1
    );
    // 8-bit against 16-bit: compared at 16 bits, 8-bit samples ·257.
    let g16: Vec<u8> = grey
        .iter()
        .flat_map(|&v| (u16::from(v) * 257).to_ne_bytes())
        .collect();
    write_png(&dir.join("g16.png"), 8, 6, &g16, E::L16);
    let out = run(
        &dir.0,
        &["diff", "g.png", "g16.png", "--json", "--max-delta", "0"],
    );
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    assert_eq!(json_value(&stdout(&out), "bit_depth"), "16");
}

/// A 32×32 grey image with the pixels `at` white in a second copy.
fn spots(dir: &TempDir, name: &str, at: &[(u32, u32)]) {
    let a = RgbImage::from_pixel(32, 32, image::Rgb([100, 100, 100]));
    let mut b = a.clone();
    for &(x, y) in at {
        *b.get_pixel_mut(x, y) = image::Rgb([255, 255, 255]);
    }
    save(&a, &dir.join("grey.png"));
    save(&b, &dir.join(name));
}

/// 16 single pixels 8 apart, and a 4×4 block: the same total.
fn scattered_and_block(dir: &TempDir) {
    let scattered: Vec<(u32, u32)> = (0..16)
        .map(|k| (2 + 8 * (k % 4), 2 + 8 * (k / 4)))
        .collect();
    let block: Vec<(u32, u32)> = (0..16).map(|k| (10 + k % 4, 12 + k / 4)).collect();
    spots(dir, "scattered.png", &scattered);
    spots(dir, "block.png", &block);
}

#[test]
fn min_cluster_passes_speckle_and_fails_a_block() {
    let dir = TempDir::new("diff", "min-cluster");
    scattered_and_block(&dir);
    let run_on = |b: &str, extra: &[&str]| {
        let mut args = vec!["diff", "grey.png", b, "--json", "--no-ssim"];
        args.extend_from_slice(extra);
        run(&dir.0, &args)
    };
    // Without --min-cluster both fail: 16 failing pixels each.
    for b in ["scattered.png", "block.png"] {
        let out = run_on(b, &[]);
        assert_eq!(code(&out), 1, "{b}");
        assert_eq!(json_value(&stdout(&out), "failing_pixels"), "16");
    }
    let out = run_on("scattered.png", &["--min-cluster", "3"]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    let json = stdout(&out);
    assert_eq!(json_value(&json, "counted_pixels"), "0");
    assert_eq!(json_value(&json, "decided_by"), "\"min_cluster\"");
    assert!(
        json.contains(r#""clusters":{"count":16,"largest":1,"#),
        "{json}"
    );
    let out = run_on("block.png", &["--min-cluster", "3"]);
    assert_eq!(code(&out), 1);
    let json = stdout(&out);
    assert_eq!(json_value(&json, "counted_pixels"), "16");
    assert_eq!(json_value(&json, "decided_by"), "\"min_cluster\"");
    assert!(
        stderr(&out).starts_with("FAIL: 16 failing pixels in clusters of at least 3 (limit 0): 16 failing in 1 cluster, the largest 16"),
        "{}",
        stderr(&out)
    );
    // The text says which rule decided; the diff image shows excused pixels pink.
    let out = run(
        &dir.0,
        &[
            "diff",
            "grey.png",
            "scattered.png",
            "--min-cluster",
            "3",
            "--out",
            "d.png",
        ],
    );
    assert_eq!(code(&out), 0);
    let text = stdout(&out);
    assert!(
        text.contains("rule min_cluster: pass, 0 failing pixels in clusters of at least 3"),
        "{text}"
    );
    assert!(
        text.trim_end().ends_with("(decided by min_cluster)"),
        "{text}"
    );
    let d = image::open(dir.join("d.png")).unwrap().to_rgb8();
    assert_eq!(d.get_pixel(2, 2).0, [255, 170, 200], "excused: pink");
    assert_eq!(
        code(&run(
            &dir.0,
            &["diff", "grey.png", "block.png", "--min-cluster", "0"]
        )),
        2
    );
}

#[test]
fn max_density_fails_a_patch_not_the_same_count_spread_out() {
    let dir = TempDir::new("diff", "density");
    scattered_and_block(&dir);
    let args = |b: &'static str| {
        [
            "diff",
            "grey.png",
            b,
            "--json",
            "--no-ssim",
            "--max-density",
            "10",
            "--window",
            "8",
        ]
    };
    let out = run(&dir.0, &args("block.png"));
    assert_eq!(code(&out), 1, "{}", stdout(&out));
    let json = stdout(&out);
    assert_eq!(json_value(&json, "decided_by"), "\"max_density\"");
    assert!(
        json.contains(r#""density":{"window_width":8,"window_height":8,"x":6,"y":8,"failing_pixels":16,"percent":25}"#),
        "{json}"
    );
    assert_eq!(
        stderr(&out).trim(),
        "FAIL: 25% failing in the densest 8x8 window, at 6,8 (16 pixels; limit 10%) (decided by max_density)"
    );
    // The same 16 pixels spread out: 1 in any 8×8 window (1.5625%); the
    // count is not limited when only --max-density is given.
    let out = run(&dir.0, &args("scattered.png"));
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    let json = stdout(&out);
    assert_eq!(json_value(&json, "failing_pixels"), "16");
    assert_eq!(json_value(&json, "fail_over_percent"), "100");
    assert_eq!(json_value(&json, "decided_by"), "\"max_density\"");
    // With a count limit too, the count fails it.
    let mut both = args("scattered.png").to_vec();
    both.extend(["--fail-over", "3"]);
    let out = run(&dir.0, &both);
    assert_eq!(code(&out), 1);
    assert_eq!(json_value(&stdout(&out), "decided_by"), "\"fail_over\"");
    // --window needs --max-density; bad percentages are bad input.
    assert_eq!(
        code(&run(
            &dir.0,
            &["diff", "grey.png", "block.png", "--window", "8"]
        )),
        2
    );
    let out = run(
        &dir.0,
        &["diff", "grey.png", "block.png", "--max-density", "101"],
    );
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("--max-density: must be in [0, 100] percent, got 101"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn flip_metrics_map_and_limits() {
    let dir = TempDir::new("diff", "flip");
    let a = pattern();
    let mut b = a.clone();
    for y in 2..6 {
        for x in 3..9 {
            *b.get_pixel_mut(x, y) = image::Rgb([30, 200, 60]);
        }
    }
    save(&a, &dir.join("a.png"));
    save(&b, &dir.join("b.png"));
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--json", "--flip"]);
    assert_eq!(code(&out), 1);
    let json = stdout(&out);
    let num = |k: &str| json_value(&json, k).parse::<f64>().unwrap();
    let (mean, p95, max) = (num("flip_mean"), num("flip_p95"), num("flip_max"));
    assert!(
        0.0 < mean && mean < p95 && p95 < max && max <= 1.0,
        "{json}"
    );
    assert!((num("flip_ppd") - 67.0206).abs() < 1e-3);
    // The library computes the same numbers.
    let (ia, ib) = (
        scanline::diff::Image::load_png(dir.join("a.png")).unwrap(),
        scanline::diff::Image::load_png(dir.join("b.png")).unwrap(),
    );
    let lib = scanline::diff::flip(
        &ia,
        &ib,
        scanline::diff::DEFAULT_PPD,
        &scanline::diff::Ignore::NONE,
    )
    .unwrap();
    assert_eq!(
        (lib.stats.mean, lib.stats.p95, lib.stats.max),
        (mean, p95, max)
    );
    // Without --flip: null.
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--json"]);
    assert_eq!(json_value(&stdout(&out), "flip_mean"), "null");
    // Text output, with its unit and which image is the reference.
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--flip", "--ppd", "30"]);
    let text = stdout(&out);
    assert!(
        text.contains("FLIP (LDR, 30 pixels per degree, A is the reference): mean ")
            && text.contains("(FLIP units in [0, 1])"),
        "{text}"
    );
    // The map, drawn with magma: dark where nothing changed, bright where
    // the colour did.
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--flip-out", "map.png"]);
    assert_eq!(code(&out), 1);
    let map = image::open(dir.join("map.png")).unwrap().to_rgb8();
    assert_eq!(map.dimensions(), (16, 12));
    let far = map.get_pixel(15, 11).0;
    assert!(far[0] < 60, "far from the change: dark {far:?}");
    let bright = map.get_pixel(5, 3).0;
    assert!(bright[0] > 200, "{bright:?}");
    let unchanged = run(
        &dir.0,
        &["diff", "a.png", "a.png", "--flip-out", "zero.png"],
    );
    assert_eq!(code(&unchanged), 0);
    let zero = image::open(dir.join("zero.png")).unwrap().to_rgb8();
    assert!(zero.pixels().all(|p| p.0 == [0, 0, 4]));
    // FLIP limits decide on their own (no count limit unless given).
    let limit = |flag: &str, v: f64| {
        let s = v.to_string();
        code(&run(
            &dir.0,
            &["diff", "a.png", "b.png", "--no-ssim", flag, &s],
        ))
    };
    assert_eq!(limit("--max-flip-mean", mean), 0);
    assert_eq!(limit("--max-flip-mean", mean * 0.99), 1);
    assert_eq!(limit("--max-flip-p95", p95), 0);
    assert_eq!(limit("--max-flip-p95", p95 * 0.99), 1);
    let out = run(
        &dir.0,
        &[
            "diff",
            "a.png",
            "b.png",
            "--json",
            "--max-flip-p95",
            "0.001",
        ],
    );
    assert_eq!(json_value(&stdout(&out), "decided_by"), "\"max_flip_p95\"");
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--flip", "--ppd", "0"]);
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("--ppd: must be a positive number of pixels per degree"),
        "{}",
        stderr(&out)
    );
    let out = run(&dir.0, &["diff", "a.png", "b.png", "--max-flip-mean", "2"]);
    assert_eq!(code(&out), 2);
    assert!(stderr(&out).contains("--max-flip-mean: must be in [0, 1] (FLIP units), got 2"));
}

#[test]
fn every_number_has_its_unit() {
    let dir = TempDir::new("diff", "units");
    save(&pattern(), &dir.join("a.png"));
    let out = run(&dir.0, &["diff", "--help"]);
    let help = stdout(&out);
    for unit in [
        "levels of 255, or of 65535",
        "in [0, 1]",
        "PIXELS",
        "percent",
        "pixels per degree",
        "FLIP units in [0, 1]",
        "FLIP's reference",
    ] {
        assert!(help.contains(unit), "{unit:?} not in the help:\n{help}");
    }
    let out = run(&dir.0, &["diff", "a.png", "a.png", "--json", "--flip"]);
    let json = stdout(&out);
    let units = &json[json.find(r#""units":{"#).expect("a units object")..];
    for (key, unit) in [
        ("mae", "levels of 255"),
        ("rmse", "levels of 255"),
        ("psnr_db", "dB"),
        ("ssim", "unitless, 1 = identical"),
        ("failing_pixels", "pixels"),
        ("flip_mean", "FLIP units in [0, 1]"),
        ("flip_p95", "FLIP units in [0, 1]"),
        ("tolerance.threshold", "pixelmatch YIQ threshold in [0, 1]"),
        ("tolerance.fail_over_percent", "percent of compared pixels"),
        ("density.percent", "percent of the window's pixels"),
    ] {
        assert!(
            units.contains(&format!("\"{key}\":\"{unit}\"")),
            "{key}: {units}"
        );
    }
    let text = stdout(&run(&dir.0, &["diff", "a.png", "a.png", "--flip"]));
    for phrase in [
        "pixels compared",
        "levels of 255",
        "PSNR ∞",
        "unitless",
        "FLIP units in [0, 1]",
    ] {
        assert!(text.contains(phrase), "{phrase:?} not in:\n{text}");
    }
}
