//! `scanline check`: a folder of scenes against a folder of goldens —
//! summary lines, exit codes, per-scene `[check]` tolerances, `--bless`,
//! and the HTML report (opened in headless Chromium when it is installed).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use scanline::diff::Image;
use scanline::Scene;

mod common;

use common::{code, run, stderr, stdout};

/// A fresh temporary directory with empty `scenes/` and `golden/`.
struct TempDir(common::TempDir);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = common::TempDir::new("check", name);
        std::fs::create_dir_all(dir.join("scenes")).unwrap();
        std::fs::create_dir_all(dir.join("golden")).unwrap();
        TempDir(dir)
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn path(&self) -> &Path {
        self.0.path()
    }
}

/// A small lit sphere; `kd` its diffuse colour, `extra` appended.
fn scene_text(kd: &str, extra: &str) -> String {
    format!(
        "[image]\nwidth = 48\nheight = 32\n\n[camera]\neye = [0, 0, 4]\ntarget = [0, 0, 0]\nfov_y = 40\n\n\
         [ambient]\nintensity = 0.2\n\n[[lights]]\nposition = [2, 3, 4]\n\n[materials.m]\nka = 0.3\nkd = {kd}\nks = 0.4\nshininess = 20\n\n\
         [[objects]]\nsphere = {{ radius = 1, segments = 16, rings = 8 }}\nmaterial = \"m\"\n{extra}"
    )
}

/// Renders scene text as `scanline check` does.
fn render(text: &str) -> Image {
    let scene = Scene::from_toml_str(text, Path::new("."), None).unwrap();
    Image::from(&scanline::render(&scene).unwrap())
}

/// Writes `scenes/<name>.toml` and, if given, `golden/<name>.png`.
fn add_scene(dir: &TempDir, name: &str, text: &str, golden: Option<&Image>) {
    std::fs::write(dir.join(&format!("scenes/{name}.toml")), text).unwrap();
    if let Some(g) = golden {
        g.save_png(dir.join(&format!("golden/{name}.png"))).unwrap();
    }
}

/// A folder with `pass` (golden = its render) and `fail` (golden = the
/// render of another colour).
fn pass_and_fail(name: &str) -> TempDir {
    let dir = TempDir::new(name);
    let pass = scene_text("[0.8, 0.3, 0.2]", "");
    add_scene(&dir, "pass", &pass, Some(&render(&pass)));
    let fail = scene_text("[0.2, 0.3, 0.8]", "");
    add_scene(
        &dir,
        "fail",
        &fail,
        Some(&render(&scene_text("[0.2, 0.8, 0.3]", ""))),
    );
    dir
}

fn check(dir: &TempDir, extra: &[&str]) -> Output {
    let mut args = vec![
        "check", "scenes", "--golden", "golden", "--report", "report",
    ];
    args.extend_from_slice(extra);
    run(dir.path(), &args)
}

/// The line of stdout that starts with `prefix`.
fn line<'a>(text: &'a str, prefix: &str) -> &'a str {
    text.lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starting {prefix:?} in:\n{text}"))
}

#[test]
fn one_passing_one_failing_then_bless() {
    let dir = pass_and_fail("bless");
    let out = check(&dir, &[]);
    assert_eq!(code(&out), 1, "{}{}", stdout(&out), stderr(&out));
    let text = stdout(&out);
    // File order, one line per scene, then the total.
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(lines[0].starts_with("FAIL  fail  "), "{text}");
    assert!(
        lines[1].starts_with("PASS  pass  0 failing (limit 0)"),
        "{text}"
    );
    assert!(
        lines[2].starts_with("check: 2 scenes: 1 passed, 1 failed in "),
        "{text}"
    );
    assert!(lines[2].ends_with("; report: report/index.html"), "{text}");
    assert!(line(&text, "FAIL  fail").contains("PSNR"), "{text}");
    let html = std::fs::read_to_string(dir.join("report/index.html")).unwrap();
    assert_eq!(html.matches("<figure class=\"failure\"").count(), 1);
    assert!(html.contains("data-scene=\"fail\""));
    assert!(!html.contains("data-scene=\"pass\""));
    assert_eq!(
        html.matches("data:image/png;base64,").count(),
        6,
        "3 side by side, 3 stacked"
    );
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "self-contained"
    );

    let before = std::fs::read(dir.join("golden/fail.png")).unwrap();
    let out = check(&dir, &["--bless"]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    let text = stdout(&out);
    assert!(
        line(&text, "BLESS fail").contains("wrote golden/fail.png"),
        "{text}"
    );
    assert!(line(&text, "PASS  pass").contains("0 failing"), "{text}");
    assert!(
        text.contains("check: 2 scenes: 1 passed, 0 failed, 1 blessed in "),
        "{text}"
    );
    assert_ne!(std::fs::read(dir.join("golden/fail.png")).unwrap(), before);

    // Now both pass, also rendered one scene at a time (deterministic).
    for jobs in ["1", "2"] {
        let out = check(&dir, &["--jobs", jobs]);
        assert_eq!(code(&out), 0, "{}", stdout(&out));
        assert!(stdout(&out).contains("check: 2 scenes: 2 passed, 0 failed in "));
        let html = std::fs::read_to_string(dir.join("report/index.html")).unwrap();
        assert_eq!(html.matches("<figure class=\"failure\"").count(), 0);
    }
}

#[test]
fn per_scene_tolerances_missing_goldens_and_errors() {
    let dir = TempDir::new("tolerances");
    // The golden is the render with one channel of a few pixels one level
    // off: exact fails, `[check] max_delta = 1` passes.
    let off_by_one = |text: &str| {
        let img = render(text);
        let mut px: Vec<u8> = img
            .rgba8()
            .iter()
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        for i in [100, 200, 1000, 1500] {
            px[i] = if px[i] == 255 { 254 } else { px[i] + 1 };
        }
        Image::from_rgb8(img.width(), img.height(), &px).unwrap()
    };
    let strict = scene_text("[0.5, 0.5, 0.5]", "");
    add_scene(&dir, "strict", &strict, Some(&off_by_one(&strict)));
    let tolerant = scene_text("[0.5, 0.5, 0.5]", "\n[check]\nmax_delta = 1\n");
    add_scene(&dir, "tolerant", &tolerant, Some(&off_by_one(&tolerant)));
    let counted = scene_text("[0.5, 0.5, 0.5]", "\n[check]\nfail_over = 4\n");
    add_scene(&dir, "counted", &counted, Some(&off_by_one(&counted)));
    add_scene(&dir, "new", &scene_text("0.5", ""), None);

    let out = check(&dir, &[]);
    assert_eq!(code(&out), 1, "{}", stdout(&out));
    let text = stdout(&out);
    assert!(
        line(&text, "PASS  tolerant").contains("max Δ 1 (limit 1)"),
        "{text}"
    );
    assert!(
        line(&text, "PASS  counted").contains("4 failing (limit 4)"),
        "{text}"
    );
    assert!(
        line(&text, "FAIL  strict").contains("4 failing (limit 0)"),
        "{text}"
    );
    assert!(
        line(&text, "FAIL  new")
            .contains("no golden image golden/new.png (run with --bless to create it)"),
        "{text}"
    );
    let html = std::fs::read_to_string(dir.join("report/index.html")).unwrap();
    assert_eq!(html.matches("<figure class=\"failure\"").count(), 2);
    assert!(
        html.contains("no expected image"),
        "the new scene has no golden"
    );

    // The command line loosens the suite: strict passes with --max-delta 1.
    std::fs::remove_file(dir.join("scenes/new.toml")).unwrap();
    let out = check(&dir, &["--max-delta", "1"]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));

    // A broken scene: an ERROR line with its location, exit 2.
    std::fs::write(dir.join("scenes/broken.toml"), "[image]\nwidth = -1\n").unwrap();
    let out = check(&dir, &["--max-delta", "1"]);
    assert_eq!(code(&out), 2, "{}", stdout(&out));
    let text = stdout(&out);
    assert!(
        line(&text, "ERROR broken").contains("scenes/broken.toml:2:9: image.width"),
        "{text}"
    );
    assert!(text.contains(", 1 could not be rendered in "), "{text}");

    // No scenes, no golden folder: exit 2 with one line.
    let empty = TempDir::new("empty");
    std::fs::remove_dir_all(empty.join("golden")).unwrap();
    let out = check(&empty, &[]);
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("scenes: no scene files (*.toml) in this folder"),
        "{}",
        stderr(&out)
    );
    std::fs::write(empty.join("scenes/a.toml"), scene_text("0.5", "")).unwrap();
    let out = check(&empty, &[]);
    assert_eq!(code(&out), 2);
    assert_eq!(
        stderr(&out).trim(),
        "golden: the golden folder does not exist (create it, or run with --bless)"
    );
}

/// The Chromium binary: `$SCANLINE_CHROMIUM`, else `chromium` (Debian's
/// package) on the PATH.
fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SCANLINE_CHROMIUM").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("chromium"))
        .find(|p| p.is_file())
}

/// A page that loads the report in an iframe, counts its figures, checks
/// that every image decoded, moves each flip slider to its last position
/// and writes what it saw into `<pre id="result">`.
const HARNESS: &str = r#"<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="report" src="report/index.html" style="width:1200px;height:900px"></iframe>
<script>
const frame = document.getElementById('report');
frame.addEventListener('load', () => {
  const out = document.getElementById('result');
  try {
    const d = frame.contentDocument;
    const figs = [...d.querySelectorAll('figure.failure')];
    const res = {figures: figs.length, scenes: figs.map(f => f.dataset.scene), images: 0, broken: 0, moves: []};
    for (const img of d.querySelectorAll('img')) {
      res.images++;
      if (!(img.complete && img.naturalWidth > 0)) res.broken++;
    }
    for (const f of figs) {
      const slider = f.querySelector('input.flip');
      const shown = () => {
        const v = [...f.querySelectorAll('.stack img')].filter(i => getComputedStyle(i).visibility === 'visible');
        return v.map(i => i.alt).join('+');
      };
      const before = shown();
      slider.value = slider.max;
      slider.dispatchEvent(new Event('input', {bubbles: true}));
      res.moves.push({before, after: shown(), value: slider.value, label: f.querySelector('output.layer').textContent});
    }
    out.textContent = 'RESULT ' + JSON.stringify(res);
  } catch (e) {
    out.textContent = 'ERROR ' + e;
  }
});
</script></body></html>
"#;

#[test]
fn report_opens_in_headless_chromium() {
    let Some(browser) = chromium() else {
        eprintln!(
            "skipping report_opens_in_headless_chromium: no `chromium` on the PATH \
             (Debian's chromium package; .ci/run installs it when it can)"
        );
        return;
    };
    let dir = pass_and_fail("chromium");
    assert_eq!(code(&check(&dir, &[])), 1);
    std::fs::write(dir.join("harness.html"), HARNESS).unwrap();
    let url = format!("file://{}", dir.join("harness.html").display());
    let profile = dir.join("chromium-profile");
    let out = Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--allow-file-access-from-files",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", browser.display()));
    let dom = stdout(&out);
    assert!(
        out.status.success(),
        "chromium failed: {}\n{dom}",
        stderr(&out)
    );
    let start = dom
        .find("<pre id=\"result\">")
        .unwrap_or_else(|| panic!("no result in the DOM:\n{dom}\n{}", stderr(&out)))
        + "<pre id=\"result\">".len();
    let result = &dom[start..start + dom[start..].find("</pre>").unwrap()];
    assert!(
        result.starts_with("RESULT "),
        "the harness reported: {result}"
    );
    let expected = r#"RESULT {"figures":1,"scenes":["fail"],"images":6,"broken":0,"moves":[{"before":"expected","after":"diff","value":"2","label":"diff"}]}"#;
    assert_eq!(result, expected);
}

/// The render with the pixels in `at` changed by `delta` levels (each
/// channel, clamped).
fn changed(img: &Image, at: &[(u32, u32)], delta: i32) -> Image {
    let w = img.width();
    let mut px: Vec<u8> = img
        .rgba8()
        .iter()
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    for &(x, y) in at {
        for c in 0..3 {
            let i = ((y * w + x) * 3 + c) as usize;
            px[i] = (i32::from(px[i]) + delta).clamp(0, 255) as u8;
        }
    }
    Image::from_rgb8(w, img.height(), &px).unwrap()
}

#[test]
fn regions_override_the_scene_tolerance_and_ignored_ones_are_not_painted() {
    let dir = TempDir::new("regions");
    // A lax scene (max_delta 10) with a strict region (exact) at 8,8,8,8.
    let lax = scene_text(
        "[0.5, 0.5, 0.5]",
        "\n[check]\nmax_delta = 10\n\n[[check.regions]]\nrect = [8, 8, 8, 8]\nmax_delta = 0\n",
    );
    let img = render(&lax);
    add_scene(
        &dir,
        "outside",
        &lax,
        Some(&changed(&img, &[(30, 20), (31, 20)], 5)),
    );
    add_scene(&dir, "inside", &lax, Some(&changed(&img, &[(10, 10)], 5)));
    // An exact scene that ignores a region holding a large change, and
    // fails elsewhere (so its figure is in the report).
    let ignoring = scene_text(
        "[0.5, 0.5, 0.5]",
        "\n[check]\nmax_delta = 0\n\n[[check.regions]]\nrect = [20, 10, 8, 8]\nignore = true\n",
    );
    let spots: Vec<(u32, u32)> = (20..28)
        .flat_map(|x| (10..18).map(move |y| (x, y)))
        .collect();
    let mut golden = changed(&render(&ignoring), &spots, 80);
    golden = changed(&golden, &[(2, 2)], 80);
    add_scene(&dir, "ignoring", &ignoring, Some(&golden));

    let out = check(&dir, &[]);
    assert_eq!(code(&out), 1, "{}", stdout(&out));
    let text = stdout(&out);
    assert!(
        line(&text, "PASS  outside").contains("; regions[0] (rect 8,8,8,8) pass: 0 failing"),
        "{text}"
    );
    let inside = line(&text, "FAIL  inside");
    assert!(
        inside.contains("regions[0] (rect 8,8,8,8) FAIL: 1 failing (limit 0)"),
        "{text}"
    );
    assert!(
        inside.contains("regions[0] (rect 8,8,8,8): FAIL: 1 failing pixel (limit 0)")
            && inside.contains("(decided by fail_over)"),
        "{text}"
    );
    let ignoring_line = line(&text, "FAIL  ignoring");
    assert!(
        ignoring_line.contains("1 failing (limit 0)")
            && ignoring_line.contains("regions[0] (rect 20,10,8,8) ignored (64 pixels)"),
        "{text}"
    );
    // The report: the received and expected images as they are (not
    // painted over), and in the diff image the ignored region is neither
    // marked nor tinted, only the faded grey every unchanged pixel has.
    let files = dir.join("report/files");
    let actual = Image::load_png(files.join("ignoring-actual.png")).unwrap();
    assert_eq!(
        actual,
        render(&ignoring),
        "the received image, downloadable"
    );
    assert_eq!(
        Image::load_png(files.join("ignoring-expected.png")).unwrap(),
        golden
    );
    let diff = Image::load_png(files.join("ignoring-diff.png")).unwrap();
    let px = |x: u32, y: u32| diff.rgba8()[(y * diff.width() + x) as usize];
    assert_eq!(px(2, 2), [255, 0, 0, 255], "the failing pixel is red");
    for &(x, y) in &spots {
        let p = px(x, y);
        assert!(
            p[0] == p[1] && p[1] == p[2],
            "ignored {x},{y} painted: {p:?}"
        );
    }
    let html = std::fs::read_to_string(dir.join("report/index.html")).unwrap();
    assert!(html.contains("href=\"files/ignoring-actual.png\" download"));
    assert!(html.contains("href=\"files/inside-diff.png\" download"));
}

#[test]
fn orphans_fail_unless_allowed_and_prune_removes_them() {
    let dir = pass_and_fail("orphans");
    std::fs::remove_file(dir.join("scenes/fail.toml")).unwrap();
    std::fs::write(dir.join("golden/notes.txt"), "not a golden").unwrap();
    // fail.png is now produced by no scene, nor is old.png.
    let old = render(&scene_text("0.3", ""));
    old.save_png(dir.join("golden/old.png")).unwrap();
    let out = check(&dir, &[]);
    assert_eq!(code(&out), 1, "{}", stdout(&out));
    let text = stdout(&out);
    assert!(line(&text, "PASS  pass").contains("0 failing"), "{text}");
    assert!(
        line(&text, "ORPHAN golden/fail.png")
            .contains("no scene produces it (remove it with --prune, or pass --allow-orphans)"),
        "{text}"
    );
    assert!(text.contains("ORPHAN golden/old.png"), "{text}");
    assert!(!text.contains("notes.txt"), "only PNGs are goldens: {text}");
    assert!(
        text.contains("check: 1 scenes: 1 passed, 0 failed, 2 orphaned goldens in "),
        "{text}"
    );
    let html = std::fs::read_to_string(dir.join("report/index.html")).unwrap();
    assert!(
        html.contains("<li class=\"orphan\">golden/old.png</li>"),
        "{html}"
    );

    let out = check(&dir, &["--allow-orphans"]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    assert!(stdout(&out).contains("allowed by --allow-orphans"));
    assert!(dir.join("golden/old.png").exists());

    let out = check(&dir, &["--prune"]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    let text = stdout(&out);
    assert!(
        text.contains("PRUNE golden/fail.png  removed (no scene produces it)"),
        "{text}"
    );
    assert!(text.contains("PRUNE golden/old.png  removed"), "{text}");
    assert!(text.contains(", 2 pruned goldens in "), "{text}");
    assert!(!dir.join("golden/old.png").exists() && !dir.join("golden/fail.png").exists());
    assert!(dir.join("golden/pass.png").exists() && dir.join("golden/notes.txt").exists());
    let out = check(&dir, &[]);
    assert_eq!(code(&out), 0);
    assert!(!stdout(&out).contains("ORPHAN"));
}

#[test]
fn bless_says_what_it_rewrote_and_never_rewrites_a_passing_golden() {
    let dir = pass_and_fail("bless-messages");
    add_scene(&dir, "new", &scene_text("0.5", ""), None);
    // Passing with a tolerance: the golden differs by one level.
    let tolerant = scene_text("[0.4, 0.5, 0.6]", "\n[check]\nmax_delta = 1\n");
    add_scene(
        &dir,
        "tolerant",
        &tolerant,
        Some(&changed(&render(&tolerant), &[(5, 5)], 1)),
    );
    let before: Vec<Vec<u8>> = ["pass", "tolerant"]
        .iter()
        .map(|n| std::fs::read(dir.join(&format!("golden/{n}.png"))).unwrap())
        .collect();
    let out = check(&dir, &["--bless"]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    let text = stdout(&out);
    assert!(
        line(&text, "BLESS fail").contains("rewrote golden/fail.png (was: "),
        "{text}"
    );
    assert!(
        line(&text, "BLESS new")
            .contains("created golden/new.png (was: no golden image golden/new.png)"),
        "{text}"
    );
    assert!(
        line(&text, "PASS  tolerant").contains("max Δ 1 (limit 1)"),
        "{text}"
    );
    assert_eq!(
        line(&text, "bless: "),
        "bless: rewrote golden/fail.png; created golden/new.png; 2 passing goldens left as they were"
    );
    for (n, bytes) in ["pass", "tolerant"].iter().zip(&before) {
        assert_eq!(
            &std::fs::read(dir.join(&format!("golden/{n}.png"))).unwrap(),
            bytes,
            "{n} passed: its golden is not rewritten"
        );
    }
    // Blessing again rewrites nothing.
    let out = check(&dir, &["--bless"]);
    assert_eq!(
        line(&stdout(&out), "bless: "),
        "bless: rewrote none; created none; 4 passing goldens left as they were"
    );
}

#[test]
fn passing_scenes_get_hints_for_tighter_tolerances() {
    let dir = TempDir::new("hints");
    let loose = scene_text(
        "[0.5, 0.5, 0.5]",
        "\n[check]\nmax_delta = 3\nfail_over = 10\nmax_flip_mean = 0.5\n",
    );
    let img = render(&loose);
    add_scene(
        &dir,
        "loose",
        &loose,
        Some(&changed(&img, &[(3, 3), (40, 30)], 1)),
    );
    let tight = scene_text("[0.5, 0.5, 0.5]", "\n[check]\nmax_delta = 1\n");
    add_scene(
        &dir,
        "tight",
        &tight,
        Some(&changed(&render(&tight), &[(3, 3)], 1)),
    );
    // A region's own key gets its own hint.
    let region = scene_text(
        "[0.5, 0.5, 0.5]",
        "\n[[check.regions]]\nrect = [0, 0, 8, 8]\nmax_delta = 9\n",
    );
    add_scene(
        &dir,
        "region",
        &region,
        Some(&changed(&render(&region), &[(3, 3)], 2)),
    );
    let out = check(&dir, &[]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    let text = stdout(&out);
    let loose_line = line(&text, "PASS  loose");
    assert!(
        loose_line.contains(
            "— hint: would still pass with max_delta = 1 (now 3; the largest difference is 1 of 255 levels), fail_over = 0 (now 10; 0 failing pixels count), max_flip_mean = 0.000"
        ),
        "{text}"
    );
    assert!(!line(&text, "PASS  tight").contains("hint"), "{text}");
    assert!(
        line(&text, "PASS  region")
            .contains("hint: would still pass with regions[0].max_delta = 2 (now 9"),
        "{text}"
    );
    let html = std::fs::read_to_string(dir.join("report/index.html")).unwrap();
    assert!(
        html.contains("<div class=\"hint\">hint: max_delta = 1 (now 3; the largest difference is 1 of 255 levels) would still pass</div>"),
        "{html}"
    );
}

#[test]
fn check_keys_for_speckle_density_and_flip() {
    let dir = TempDir::new("keys");
    let base = |extra: &str| scene_text("[0.5, 0.5, 0.5]", extra);
    let speckle: Vec<(u32, u32)> = vec![(3, 3), (20, 5), (40, 28)];
    let patch: Vec<(u32, u32)> = (10..14)
        .flat_map(|x| (10..14).map(move |y| (x, y)))
        .collect();
    let cases = [
        (
            "cluster-speckle",
            "\n[check]\nmin_cluster = 2\n",
            &speckle,
            0,
        ),
        ("cluster-patch", "\n[check]\nmin_cluster = 2\n", &patch, 1),
        (
            "density-speckle",
            "\n[check]\nmax_density = 5\ndensity_window = 8\n",
            &speckle,
            0,
        ),
        (
            "density-patch",
            "\n[check]\nmax_density = 5\ndensity_window = 8\n",
            &patch,
            1,
        ),
        (
            "flip-speckle",
            "\n[check]\nmax_flip_p95 = 0.05\n",
            &speckle,
            0,
        ),
        (
            "flip-patch",
            "\n[check]\nmax_flip_mean = 0.001\n",
            &patch,
            1,
        ),
    ];
    for (name, extra, at, _) in &cases {
        let text = base(extra);
        add_scene(&dir, name, &text, Some(&changed(&render(&text), at, 120)));
    }
    let out = check(&dir, &[]);
    assert_eq!(code(&out), 1, "{}", stdout(&out));
    let text = stdout(&out);
    for (name, _, _, fails) in &cases {
        let prefix = if *fails == 1 { "FAIL  " } else { "PASS  " };
        line(&text, &format!("{prefix}{name}"));
    }
    assert!(
        line(&text, "FAIL  cluster-patch").contains("(decided by min_cluster)"),
        "{text}"
    );
    assert!(
        line(&text, "FAIL  density-patch").contains("(decided by max_density)"),
        "{text}"
    );
    assert!(
        line(&text, "FAIL  flip-patch").contains("(decided by max_flip_mean)"),
        "{text}"
    );
    assert!(
        line(&text, "PASS  flip-speckle").contains("FLIP mean "),
        "{text}"
    );
}
