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
        text.contains("SSIM 1 (luma, 11x11 Gaussian window, sigma 1.5)"),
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
        "FAIL: 1 failing pixel (limit 0): 0 different by pixelmatch at threshold 0.1, 1 over max-delta 0"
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
