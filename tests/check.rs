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
