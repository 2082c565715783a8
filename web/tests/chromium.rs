//! The built site (`web/build.sh` -> `target/web/`) in headless Chromium:
//! `index.html?scene=NAME` writes the SHA-256 of its pixels into
//! `<output id="digest">`, equal for every example scene to the digest of
//! the golden image's decoded RGBA8 pixels computed natively; an invalid
//! scene shows its located one-line error with the line marked; and a
//! screenshot of the page shows the default scene's golden pixels in the
//! canvas region.
//!
//! Needs the site and Debian's `chromium` (or `$SCANLINE_CHROMIUM`): when
//! either is missing the tests say so and pass, unless
//! `SCANLINE_WEB_REQUIRED=1` (set by web/test.sh after it built the site),
//! when they fail.
//!
//! What it does not do: build the site, or test Firefox.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use scanline::diff::Image;
use scanline_web::session::Session;

/// The site's index.html and the browser, or `None` (skip) with a reason.
fn setup(test: &str) -> Option<(PathBuf, PathBuf)> {
    let index = common::root().join("target/web/index.html");
    let browser = std::env::var_os("SCANLINE_CHROMIUM")
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .or_else(|| {
            std::env::split_paths(&std::env::var_os("PATH")?)
                .map(|d| d.join("chromium"))
                .find(|p| p.is_file())
        });
    let missing = match (&browser, index.is_file()) {
        (None, _) => "no `chromium` on the PATH",
        (_, false) => "no target/web/index.html (run web/build.sh)",
        _ => return Some((index, browser.unwrap())),
    };
    assert!(
        std::env::var("SCANLINE_WEB_REQUIRED").as_deref() != Ok("1"),
        "{test}: {missing}"
    );
    eprintln!("skipping {test}: {missing}");
    None
}

/// Runs headless Chromium on `url` with `extra` arguments; its stdout.
fn chromium(browser: &Path, url: &str, profile: &str, extra: &[&str]) -> String {
    let dir = common::root().join("target/web-test").join(profile);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--window-size=1400,1000",
        ])
        .arg(format!("--user-data-dir={}", dir.join("profile").display()))
        .args(extra)
        .arg(url)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", browser.display()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "chromium failed on {url}: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The DOM after the page's first render.
/// (`profile` names the browser profile: one per concurrent browser.)
fn dom(browser: &Path, index: &Path, query: &str, profile: &str) -> String {
    let url = format!("file://{}?{query}", index.display());
    chromium(browser, &url, profile, &["--dump-dom"])
}

/// The text between `start` and the next `end` in `dom`.
fn between<'a>(dom: &'a str, start: &str, end: &str) -> Option<&'a str> {
    let at = dom.find(start)? + start.len();
    Some(&dom[at..at + dom[at..].find(end)?])
}

/// `s` as a URL query value.
fn percent_encode(s: &str) -> String {
    s.bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' => (b as char).to_string(),
            _ => format!("%{b:02X}"),
        })
        .collect()
}

#[test]
fn every_example_scene_has_its_golden_digest_in_chromium() {
    let Some((index, browser)) = setup("every_example_scene_has_its_golden_digest_in_chromium")
    else {
        return;
    };
    let names = common::example_scenes();
    assert!(names.len() >= 20, "example scenes: {names:?}");
    // Three browsers at a time (each is mostly start-up and waiting), each
    // with its own profile.
    let (index, browser) = (&index, &browser);
    let wrong: Vec<String> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..3)
            .map(|w| {
                let mine: Vec<&String> = names.iter().skip(w).step_by(3).collect();
                s.spawn(move || {
                    let mut wrong = Vec::new();
                    for name in mine {
                        let url = format!("file://{}?scene={name}", index.display());
                        let dom = chromium(browser, &url, &format!("dom-{w}"), &["--dump-dom"]);
                        let got =
                            between(&dom, "<output id=\"digest\">", "</output>").unwrap_or("");
                        let want = common::golden_digest(name);
                        eprintln!("{name}: page {got}, golden {want}");
                        if got != want {
                            let error = between(&dom, "<p id=\"error\" role=\"alert\">", "</p>");
                            wrong.push(format!(
                                "{name}: page {got:?} (error {error:?}), golden {want}"
                            ));
                        }
                    }
                    wrong
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap())
            .collect()
    });
    assert!(wrong.is_empty(), "digests differ:\n{}", wrong.join("\n"));
}

#[test]
fn an_invalid_scene_shows_its_located_error_in_chromium() {
    let Some((index, browser)) = setup("an_invalid_scene_shows_its_located_error_in_chromium")
    else {
        return;
    };
    let text = "[image]\nwidth = 64\nheight = -3\n";
    // The message the native code gives for the same text and name.
    let want = Session::new().render(text, "broken").unwrap_err();
    assert!(want
        .message
        .starts_with("examples/scenes/broken.toml:3:10: image.height: "));
    let query = format!("scene=broken&source={}", percent_encode(text));
    let dom = dom(&browser, &index, &query, "error");
    let shown = between(
        &dom,
        "<p id=\"error\" role=\"alert\" data-line=\"3\">",
        "</p>",
    )
    .unwrap_or_else(|| panic!("no error marked at line 3 in the page:\n{dom}"));
    let escaped = want
        .message
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    assert_eq!(shown, escaped);
    // The editor's line 3 is marked: the gutter's arrow and the highlight.
    assert!(dom.contains("▶3\n"), "gutter marks line 3");
    assert!(
        dom.contains("<div id=\"highlight\" aria-hidden=\"true\" style=\"top: 42px;\">"),
        "highlight bar at line 3 (6 + 2 × 18 px): {dom}"
    );
    assert!(between(&dom, "<output id=\"digest\">", "</output>") == Some(""));
}

/// The screenshot of the page with the default scene: the canvas region
/// (its place read from the DOM) equals the golden default.png within 2
/// levels per channel (the page draws the pixels unscaled with
/// `putImageData`; headless Chromium has no colour management, so they are
/// expected exact, and 2 levels allow a compositor's rounding).
#[test]
fn the_page_shows_the_default_scene_in_chromium() {
    let Some((index, browser)) = setup("the_page_shows_the_default_scene_in_chromium") else {
        return;
    };
    let dom = dom(&browser, &index, "scene=default", "shot");
    let rect =
        between(&dom, "data-canvas-rect=\"", "\"").expect("the page says where the canvas is");
    let r: Vec<u32> = rect.split(',').map(|v| v.parse().unwrap()).collect();
    let golden = Image::load_png(common::root().join("tests/golden/default.png")).unwrap();
    assert_eq!((r[2], r[3]), golden.dimensions(), "canvas at 1× zoom");
    let shot = common::root().join("target/web-test/screenshot.png");
    let url = format!("file://{}?scene=default", index.display());
    chromium(
        &browser,
        &url,
        "shot",
        &[&format!("--screenshot={}", shot.display())],
    );
    let page = Image::load_png(&shot).unwrap();
    let (pw, ph) = page.dimensions();
    assert!(
        r[0] + r[2] <= pw && r[1] + r[3] <= ph,
        "canvas {rect} inside {pw}×{ph}"
    );
    let (mut worst, mut off) = (0u8, 0usize);
    for y in 0..r[3] {
        for x in 0..r[2] {
            let p = page.rgba8()[((r[1] + y) * pw + r[0] + x) as usize];
            let g = golden.rgba8()[(y * r[2] + x) as usize];
            let d = (0..3).map(|c| p[c].abs_diff(g[c])).max().unwrap();
            worst = worst.max(d);
            off += usize::from(d > 0);
        }
    }
    eprintln!("screenshot: canvas at {rect}, {off} pixels differ, worst {worst} levels");
    assert!(
        worst <= 2,
        "canvas region differs by up to {worst} levels ({off} pixels)"
    );
}

/// `&explain=X,Y&frame=K` explains the triangle under a pixel of the
/// default scene in the page: the frame count and frame K's title are the
/// native session's for the same click; `&click=pixel` explains the
/// pixel's shading with the native frame count.
#[test]
fn a_clicked_triangle_is_explained_in_chromium() {
    let Some((index, browser)) = setup("a_clicked_triangle_is_explained_in_chromium") else {
        return;
    };
    let text =
        std::fs::read_to_string(common::root().join("examples/scenes/default.toml")).unwrap();
    let mut s = Session::new();
    s.render(&text, "default").unwrap();
    let n = s.explain_triangle(180, 230).unwrap();
    assert!(n > 6, "{n} frames");
    let title = s.explain_frame(6).unwrap().title.clone();
    let fill = dom(
        &browser,
        &index,
        "scene=default&explain=180,230&frame=6",
        "explain",
    );
    assert_eq!(
        between(&fill, "<output id=\"frame-no\">", "</output>"),
        Some(format!("frame 7 of {n}").as_str())
    );
    let shown = between(&fill, "<h2 id=\"explain-title\">", "</h2>").unwrap_or("");
    assert_eq!(
        shown,
        title
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    );
    // The pixel's shading (explain --stage shade), its last frame.
    let n = s.explain_pixel(180, 230).unwrap();
    assert!(n > 1, "{n} frames");
    let query = format!("scene=default&explain=180,230&click=pixel&frame={}", n - 1);
    let page = dom(&browser, &index, &query, "explain");
    assert_eq!(
        between(&page, "<output id=\"frame-no\">", "</output>"),
        Some(format!("frame {n} of {n}").as_str())
    );
}

/// A page that loads the playground in a frame, sets the shading toggle
/// to flat, then edits the scene's width and waits for the render after
/// the edit pause, and writes what it saw into `<pre id="result">`.
const HARNESS: &str = r#"<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="pg" src="index.html?scene=default" style="width:1400px;height:1000px"></iframe>
<script>
const frame = document.getElementById('pg');
frame.addEventListener('load', () => {
  const d = frame.contentDocument, out = document.getElementById('result');
  const res = {};
  const shading = d.querySelector('select[data-option=shading]');
  shading.value = 'flat';
  shading.dispatchEvent(new Event('change'));
  res.flat = d.getElementById('digest').textContent;
  const ed = d.getElementById('editor');
  ed.value = ed.value.replace('width = 640', 'width = 320').replace('height = 480', 'height = 240');
  ed.dispatchEvent(new Event('input'));
  res.before = d.getElementById('stats').textContent;
  setTimeout(() => {
    res.after = d.getElementById('stats').textContent;
    out.textContent = 'RESULT ' + JSON.stringify(res);
  }, 2000);
});
</script></body></html>"#;

/// The shading toggle re-renders with its override (the native session's
/// digest for the same override), and an edit renders after the pause.
#[test]
fn toggles_and_edits_render_in_chromium() {
    let Some((index, browser)) = setup("toggles_and_edits_render_in_chromium") else {
        return;
    };
    let text =
        std::fs::read_to_string(common::root().join("examples/scenes/default.toml")).unwrap();
    let mut s = Session::new();
    s.set_option("shading", "flat").unwrap();
    s.render(&text, "default").unwrap();
    let flat = s.digest();
    assert_ne!(flat, common::golden_digest("default"));
    let harness = index.with_file_name("test-harness.html");
    std::fs::write(&harness, HARNESS).unwrap();
    let url = format!("file://{}", harness.display());
    let args = [
        "--allow-file-access-from-files",
        "--virtual-time-budget=20000",
        "--dump-dom",
    ];
    let dom = chromium(&browser, &url, "harness", &args);
    std::fs::remove_file(&harness).unwrap();
    let result = between(&dom, "<pre id=\"result\">", "</pre>").unwrap_or("");
    let want = format!(
        r#"RESULT {{"flat":"{flat}","before":"640×480, 7054 triangles, 232567 fragments, 1 thread","after":"320×240, "#
    );
    assert!(result.starts_with(&want), "the harness saw: {result}");
}
