//! The HTML report of a golden suite (`scanline check`'s `report/index.html`).
//!
//! One self-contained page: no external file, font, style sheet or script;
//! the images are PNG data URIs. A table lists every scene with its
//! verdict; each failing scene gets a `<figure class="failure">` with the
//! expected, actual and diff images side by side and a "flip" view whose
//! range slider (`input.flip`) shows one of them at a time, stacked at the
//! same place, so a change is seen by moving the slider. Images are shown
//! at their pixel size with `image-rendering: pixelated`.
//!
//! [`write_report`] also writes each failing scene's images as PNG files
//! under `files/` beside the page (`<scene>-expected.png`,
//! `<scene>-actual.png` — the received render — and `<scene>-diff.png`),
//! linked from its figure for download, so a CI artifact holds the
//! received image ready to become the golden. Passing scenes show their
//! tolerance hints; goldens no scene produces (orphans) are listed.
//!
//! It does not compare anything: it lays out what it is given.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// One scene of the report.
#[derive(Debug, Clone, Default)]
pub struct ReportScene {
    /// The scene's name (its file stem).
    pub name: String,
    /// Whether it passed.
    pub passed: bool,
    /// One line: the verdict and metrics.
    pub message: String,
    /// The golden image as PNG bytes, if there is one.
    pub expected: Option<Vec<u8>>,
    /// The render as PNG bytes, if there is one.
    pub actual: Option<Vec<u8>>,
    /// The diff image as PNG bytes, if the sizes matched.
    pub diff: Option<Vec<u8>>,
    /// Tighter tolerances that would still pass (module `hints`).
    pub hints: Vec<String>,
}

/// A whole report page.
#[derive(Debug, Clone, Copy)]
pub struct ReportPage<'a> {
    /// The page title.
    pub title: &'a str,
    /// The summary line.
    pub summary: &'a str,
    /// Every scene, in order.
    pub scenes: &'a [ReportScene],
    /// Golden files no scene produces.
    pub orphans: &'a [String],
    /// Whether those were removed (`--prune`).
    pub orphans_removed: bool,
}

/// The folder below the page the failing scenes' PNG files go to.
pub const FILES_DIR: &str = "files";

/// The labels of a failing scene's images, in order.
const LAYERS: [&str; 3] = ["expected", "actual", "diff"];

/// `files/<scene>-<label>.png`, relative to the page.
fn file_name(scene: &str, label: &str) -> String {
    format!("{FILES_DIR}/{}-{label}.png", anchor(scene))
}

/// Standard base64 with padding (RFC 4648).
#[must_use]
pub fn base64(data: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Text escaped for HTML content and attribute values.
#[must_use]
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            // The double quote, written so that no tool takes it for a string.
            '\u{22}' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const STYLE: &str =
    "body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;background:#fafafa;color:#222}\
h1{font-size:1.4em}table{border-collapse:collapse;margin:1em 0}\
td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left;vertical-align:top}\
tr.pass td.verdict{color:#176f2c;font-weight:600}tr.fail td.verdict{color:#b00020;font-weight:600}\
figure.failure{border:1px solid #ccc;background:#fff;margin:1.5em 0;padding:1em}\
figcaption{margin-bottom:.75em}.side{display:flex;gap:1em;flex-wrap:wrap;align-items:flex-start}\
.side div{display:flex;flex-direction:column;gap:.25em}\
img{image-rendering:pixelated;border:1px solid #999;max-width:100%}\
.flipview{margin-top:1em}.stack{display:grid;margin-top:.5em}\
.stack img{grid-area:1/1;visibility:hidden}.stack img.shown{visibility:visible}\
.missing{color:#777;font-style:italic}.hint{color:#555}a.download{font-size:.9em}\
ul.orphans{color:#b00020}";

/// The script that makes every flip slider show its selected layer.
const SCRIPT: &str = "for(const fig of document.querySelectorAll('figure.failure')){\
const slider=fig.querySelector('input.flip');const label=fig.querySelector('output.layer');\
const layers=[...fig.querySelectorAll('.stack img')];\
const show=()=>{for(const img of layers){img.classList.toggle('shown',img.dataset.layer===slider.value);}\
const cur=layers[Number(slider.value)];label.textContent=cur?cur.alt:'';};\
slider.addEventListener('input',show);show();}";

/// The page for a suite: its title, a summary line, the orphans, the table
/// (with each passing scene's hints) and one figure per failing scene.
#[must_use]
pub fn html_report(page: &ReportPage<'_>) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width\">\
         <title>{}</title><style>{STYLE}</style></head><body>\n<h1>{}</h1>\n<p class=\"total\">{}</p>\n",
        escape_html(page.title),
        escape_html(page.title),
        escape_html(page.summary)
    );
    if !page.orphans.is_empty() {
        let _ = write!(
            h,
            "<p>Golden images no scene produces ({}):</p><ul class=\"orphans\">",
            if page.orphans_removed {
                "removed"
            } else {
                "remove them with --prune"
            }
        );
        for o in page.orphans {
            let _ = write!(h, "<li class=\"orphan\">{}</li>", escape_html(o));
        }
        h.push_str("</ul>\n");
    }
    h.push_str("<table class=\"summary\"><thead><tr><th>scene</th><th>verdict</th><th>details</th></tr></thead><tbody>\n");
    for s in page.scenes {
        let (class, verdict) = if s.passed {
            ("pass", "PASS")
        } else {
            ("fail", "FAIL")
        };
        let name = escape_html(&s.name);
        let name_cell = if s.passed {
            name
        } else {
            format!("<a href=\"#scene-{}\">{name}</a>", anchor(&s.name))
        };
        let mut details = escape_html(&s.message);
        for hint in &s.hints {
            let _ = write!(
                details,
                "<div class=\"hint\">hint: {} would still pass</div>",
                escape_html(hint)
            );
        }
        let _ = writeln!(
            h,
            "<tr class=\"{class}\"><td>{name_cell}</td><td class=\"verdict\">{verdict}</td><td>{details}</td></tr>"
        );
    }
    h.push_str("</tbody></table>\n");
    for s in page.scenes.iter().filter(|s| !s.passed) {
        figure(&mut h, s);
    }
    let _ = write!(h, "<script>{SCRIPT}</script>\n</body></html>\n");
    h
}

/// An id-safe form of a name.
fn anchor(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn figure(h: &mut String, s: &ReportScene) {
    let layers: Vec<(&str, &Vec<u8>)> = [
        ("expected", &s.expected),
        ("actual", &s.actual),
        ("diff", &s.diff),
    ]
    .into_iter()
    .filter_map(|(label, png)| png.as_ref().map(|p| (label, p)))
    .collect();
    let _ = write!(
        h,
        "<figure class=\"failure\" id=\"scene-{}\" data-scene=\"{}\">\n<figcaption><strong>{}</strong>: {}</figcaption>\n<div class=\"side\">",
        anchor(&s.name),
        escape_html(&s.name),
        escape_html(&s.name),
        escape_html(&s.message)
    );
    for (label, png) in [
        ("expected", &s.expected),
        ("actual", &s.actual),
        ("diff", &s.diff),
    ] {
        match png {
            Some(p) => {
                let _ = write!(
                    h,
                    "<div><img class=\"{label}\" alt=\"{label}\" src=\"data:image/png;base64,{}\"><span>{label} \
                     <a class=\"download\" href=\"{}\" download>PNG</a></span></div>",
                    base64(p),
                    escape_html(&file_name(&s.name, label))
                );
            }
            None => {
                let _ = write!(h, "<div><span class=\"missing\">no {label} image</span><span>{label}</span></div>");
            }
        }
    }
    h.push_str("</div>\n");
    // The flip view: the same data URIs again, stacked (a data URI cannot
    // be referenced twice, and the page must work without a network).
    let _ = write!(
        h,
        "<div class=\"flipview\"><label>flip: <input class=\"flip\" type=\"range\" min=\"0\" max=\"{}\" step=\"1\" value=\"0\"> <output class=\"layer\">{}</output></label><div class=\"stack\">",
        layers.len().saturating_sub(1),
        layers.first().map_or("", |l| l.0)
    );
    for (k, (label, png)) in layers.iter().enumerate() {
        let _ = write!(
            h,
            "<img data-layer=\"{k}\" alt=\"{label}\"{} src=\"data:image/png;base64,{}\">",
            if k == 0 { " class=\"shown\"" } else { "" },
            base64(png)
        );
    }
    h.push_str("</div></div>\n</figure>\n");
}

/// Writes `index.html` into `dir` (created if needed), atomically, and the
/// failing scenes' PNG files into `dir/files/` (removing the ones an
/// earlier report left there); returns the page's path.
pub fn write_report(dir: &Path, page: &ReportPage<'_>) -> Result<PathBuf> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    let files = dir.join(FILES_DIR);
    std::fs::create_dir_all(&files).map_err(io(&files))?;
    if let Ok(entries) = std::fs::read_dir(&files) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if LAYERS.iter().any(|l| name.ends_with(&format!("-{l}.png"))) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    for s in page.scenes.iter().filter(|s| !s.passed) {
        for (label, png) in LAYERS.iter().zip([&s.expected, &s.actual, &s.diff]) {
            if let Some(p) = png {
                crate::output::write_atomic(&dir.join(file_name(&s.name, label)), p)?;
            }
        }
    }
    let path = dir.join("index.html");
    crate::output::write_atomic(&path, html_report(page).as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_vectors() {
        // RFC 4648 §10.
        for (plain, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), encoded);
        }
        assert_eq!(base64(&[255, 254, 253]), "//79");
    }

    #[test]
    fn page_structure() {
        let scenes = [
            ReportScene {
                name: "ok".into(),
                passed: true,
                message: "0 failing".into(),
                hints: vec!["max_delta = 1 (now 3)".into()],
                ..ReportScene::default()
            },
            ReportScene {
                name: "bad <one>".into(),
                passed: false,
                message: "12 failing & more".into(),
                expected: Some(vec![1, 2, 3]),
                actual: Some(vec![4, 5, 6]),
                diff: None,
                hints: Vec::new(),
            },
        ];
        let page = ReportPage {
            title: "check",
            summary: "2 scenes",
            scenes: &scenes,
            orphans: &["golden/old.png".to_string()],
            orphans_removed: false,
        };
        let h = html_report(&page);
        assert!(h.contains("<li class=\"orphan\">golden/old.png</li>") && h.contains("--prune"));
        assert!(h.contains("href=\"files/bad__one_-actual.png\" download"));
        assert!(h.starts_with("<!DOCTYPE html>"));
        assert_eq!(h.matches("<figure class=\"failure\"").count(), 1);
        assert!(h.contains("bad &lt;one&gt;") && h.contains("12 failing &amp; more"));
        assert!(h.contains("id=\"scene-bad__one_\""));
        assert!(h.contains("max=\"1\""), "two layers: expected and actual");
        assert!(h.contains("no diff image"));
        assert!(
            h.contains("<div class=\"hint\">hint: max_delta = 1 (now 3) would still pass</div>")
        );
        assert!(h.contains("data:image/png;base64,AQID"));
        assert!(
            !h.contains("http://") && !h.contains("https://"),
            "self-contained"
        );
    }
}
