//! The `scanline` command line: exit codes, one-line errors, no partial
//! output files, identical pixels for every thread count.
//!
//! Exit codes (see `src/bin/scanline/main.rs`): 0 success, 1 a check or an
//! environment failure, 2 bad input (scene, OBJ, flags, files).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

const BIN: &str = env!("CARGO_BIN_EXE_scanline");

/// A fresh, empty directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("scanline-cli-{}-{n}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn path(&self) -> &Path {
        &self.0
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// Writes a file into the directory and returns its path.
    fn write(&self, name: &str, contents: &str) -> PathBuf {
        let path = self.join(name);
        std::fs::write(&path, contents).unwrap();
        path
    }

    /// The names of the directory's entries, sorted.
    fn entries(&self) -> Vec<String> {
        entries(&self.0)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Runs `scanline` with `args` in `cwd`.
fn run(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .output()
        .expect("running the scanline binary")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A minimal valid scene; `fov_y` is on line 9, its value at column 9.
const MIN: &str = "[image]
width = 8
height = 6
[camera]
eye = [0, 0, 5]
target = 0
up = [0, 1, 0]
near = 0.1
fov_y = 45
[materials.m]
kd = 1
[[objects]]
sphere = { radius = 1 }
material = \"m\"
";

/// `MIN` with `from` (which must occur) replaced by `to`.
fn min_with(from: &str, to: &str) -> String {
    assert!(MIN.contains(from), "{from:?} not in MIN");
    MIN.replacen(from, to, 1)
}

/// Asserts a bad-input failure: exit code 2, exactly one non-empty line on
/// stderr with no panic or backtrace text, nothing on stdout, and the
/// directory holding the output left as it was (`before`). Returns the
/// line.
fn assert_bad_input(out: &Output, dir: &TempDir, before: &[String], output: &Path) -> String {
    let err = stderr(out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "expected exit code 2, got {:?}; stderr: {err:?}",
        out.status
    );
    let line = one_line(&err);
    for bad in ["panicked", "RUST_BACKTRACE", "backtrace", "internal error"] {
        assert!(!err.contains(bad), "stderr mentions {bad:?}: {err:?}");
    }
    assert!(
        out.stdout.is_empty(),
        "stdout: {:?}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(!output.exists(), "{} was written", output.display());
    assert_eq!(
        dir.entries(),
        before,
        "files left behind in {}",
        dir.path().display()
    );
    line
}

/// The one line of `text`, which must end with a newline and hold no other.
fn one_line(text: &str) -> String {
    let line = text
        .strip_suffix('\n')
        .unwrap_or_else(|| panic!("stderr does not end with a newline: {text:?}"));
    assert!(
        !line.contains('\n'),
        "more than one line on stderr: {text:?}"
    );
    assert!(!line.trim().is_empty(), "empty message on stderr: {text:?}");
    line.to_owned()
}

/// Writes `scene` as `scene.toml` into a fresh directory, renders it to
/// `out.png` and asserts a bad-input failure. Returns the error line and
/// the scene's path.
fn bad_scene(name: &str, scene: &str) -> (String, PathBuf) {
    let dir = TempDir::new(name);
    let path = dir.write("scene.toml", scene);
    let out_png = dir.join("out.png");
    let before = dir.entries();
    let out = run(
        dir.path(),
        &[
            "render",
            path.to_str().unwrap(),
            "-o",
            out_png.to_str().unwrap(),
        ],
    );
    (assert_bad_input(&out, &dir, &before, &out_png), path)
}

fn decode(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

#[test]
fn renders_the_default_scene_without_a_scene_file() {
    let dir = TempDir::new("default");
    let out = run(dir.path(), &["render", "-o", "out.png"]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    assert!(out.stderr.is_empty(), "stderr: {}", stderr(&out));
    let img = decode(&dir.join("out.png"));
    let scene = scanline::Scene::default_scene();
    assert_eq!(img.dimensions(), (scene.image.width, scene.image.height));
    // Something was drawn: not every pixel is the background.
    let first = *img.get_pixel(0, 0);
    assert!(img.pixels().any(|p| *p != first));
    // No temporary file is left beside the output.
    assert_eq!(dir.entries(), ["out.png"]);
}

#[test]
fn png_compression_changes_the_file_never_a_pixel() {
    let dir = TempDir::new("png-compression");
    let mut sizes = Vec::new();
    for level in ["fast", "default", "best"] {
        let name = format!("{level}.png");
        // The flag is global: before or after the subcommand.
        let out = run(
            dir.path(),
            &["render", "--png-compression", level, "-o", &name],
        );
        assert_eq!(out.status.code(), Some(0), "{level}: {}", stderr(&out));
        sizes.push(std::fs::metadata(dir.join(&name)).unwrap().len());
    }
    let fast = decode(&dir.join("fast.png"));
    for level in ["default", "best"] {
        assert!(
            decode(&dir.join(&format!("{level}.png"))) == fast,
            "{level}"
        );
    }
    // The default is fast: the same file as --png-compression fast.
    let out = run(dir.path(), &["render", "-o", "plain.png"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(
        std::fs::read(dir.join("plain.png")).unwrap(),
        std::fs::read(dir.join("fast.png")).unwrap()
    );
    assert!(
        sizes[2] < sizes[0],
        "best {} vs fast {}",
        sizes[2],
        sizes[0]
    );
    let out = run(
        dir.path(),
        &["--png-compression", "tiny", "render", "-o", "x.png"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out).lines().count(), 1, "{}", stderr(&out));
    assert!(!dir.join("x.png").exists());
}

#[test]
fn size_overrides_and_stats() {
    let dir = TempDir::new("overrides");
    let out = run(
        dir.path(),
        &[
            "render",
            "-o",
            "small.png",
            "--width",
            "64",
            "--height",
            "40",
            "--stats",
            "--shading",
            "flat",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    assert_eq!(decode(&dir.join("small.png")).dimensions(), (64, 40));
    let err = stderr(&out);
    assert!(err.contains("triangles"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // The default scene has no glass: no transparency line (the plan
    // lists the pass as left out).
    assert!(
        !err.lines().any(|l| l.starts_with("transparency: ")),
        "{err}"
    );
    assert!(
        err.lines()
            .any(|l| l.trim_start().starts_with("skip  transparency")),
        "{err}"
    );
}

#[test]
fn stats_report_the_transparency_pass_when_it_runs() {
    let dir = TempDir::new("glass-stats");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/glass-panes.toml");
    let out = run(
        dir.path(),
        &[
            "render",
            scene.to_str().unwrap(),
            "-o",
            "g.png",
            "--width",
            "120",
            "--height",
            "80",
            "--stats",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let err = stderr(&out);
    let line = err
        .lines()
        .find(|l| l.starts_with("transparency: "))
        .unwrap_or_else(|| panic!("no transparency line in {err:?}"));
    let kept: u64 = line["transparency: ".len()..]
        .split(' ')
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no fragment count in {line:?}"));
    assert!(kept > 0, "{line}");
}

#[test]
fn unknown_key() {
    let (line, path) = bad_scene(
        "unknown-key",
        &min_with("height = 6", "height = 6\nwdth = 3"),
    );
    let prefix = format!("{}:4:1: image.wdth: ", path.display());
    assert!(
        line.starts_with(&prefix),
        "{line:?} does not start with {prefix:?}"
    );
    assert!(line.contains("unknown key \"wdth\""), "{line}");
    assert!(
        line.contains("width, height"),
        "should list the allowed keys: {line}"
    );
}

#[test]
fn fov_y_out_of_range_is_located() {
    let (line, path) = bad_scene("fov", &min_with("fov_y = 45", "fov_y = 180"));
    let prefix = format!("{}:9:9: camera.fov_y: ", path.display());
    assert!(
        line.starts_with(&prefix),
        "{line:?} does not start with {prefix:?}"
    );
    assert_eq!(
        &line[prefix.len()..],
        "must be in (0, 180) degrees, got 180"
    );
}

#[test]
fn missing_scene_file() {
    let dir = TempDir::new("missing");
    let before = dir.entries();
    let out_png = dir.join("out.png");
    let scene = dir.join("no-such-scene.toml");
    let out = run(
        dir.path(),
        &[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out_png.to_str().unwrap(),
        ],
    );
    let line = assert_bad_input(&out, &dir, &before, &out_png);
    assert!(
        line.starts_with(&format!("{}: ", scene.display())),
        "{line}"
    );
}

#[test]
fn missing_obj_file() {
    let dir = TempDir::new("missing-obj");
    let scene = dir.write(
        "scene.toml",
        &format!("{MIN}[[objects]]\nmesh = \"models/gone.obj\"\n"),
    );
    let out_png = dir.join("out.png");
    let before = dir.entries();
    let out = run(
        dir.path(),
        &[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out_png.to_str().unwrap(),
        ],
    );
    let line = assert_bad_input(&out, &dir, &before, &out_png);
    assert!(line.contains("gone.obj"), "{line}");
}

#[test]
fn empty_scene_file() {
    let (line, path) = bad_scene("empty", "");
    assert_eq!(line, format!("{}: the scene file is empty", path.display()));
}

#[test]
fn unparsable_toml() {
    let (line, path) = bad_scene("syntax", "[image\nwidth = 3\n");
    let prefix = format!("{}:1:7: invalid TOML: ", path.display());
    assert!(
        line.starts_with(&prefix),
        "{line:?} does not start with {prefix:?}"
    );
}

#[test]
fn obj_with_nan_coordinate_names_the_obj_file_and_line() {
    let dir = TempDir::new("obj-nan");
    let obj = dir.write("bad.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
    let scene = dir.write(
        "scene.toml",
        &format!("{MIN}[[objects]]\nmesh = \"bad.obj\"\n"),
    );
    let out_png = dir.join("out.png");
    let before = dir.entries();
    let out = run(
        dir.path(),
        &[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out_png.to_str().unwrap(),
        ],
    );
    let line = assert_bad_input(&out, &dir, &before, &out_png);
    assert!(
        line.contains(&format!("{}:2", obj.display())),
        "{line:?} does not name {}:2",
        obj.display()
    );
    assert!(line.contains("nan"), "{line}");
}

#[test]
fn unknown_material() {
    let (line, path) = bad_scene(
        "material",
        &min_with("material = \"m\"", "material = \"marble\""),
    );
    let prefix = format!("{}:14:12: objects[0].material: ", path.display());
    assert!(
        line.starts_with(&prefix),
        "{line:?} does not start with {prefix:?}"
    );
    assert!(line.contains("unknown material \"marble\""), "{line}");
}

#[test]
fn width_zero() {
    let dir = TempDir::new("width0");
    let before = dir.entries();
    let out = run(dir.path(), &["render", "-o", "out.png", "--width", "0"]);
    let line = assert_bad_input(&out, &dir, &before, &dir.join("out.png"));
    assert!(line.contains("width"), "{line}");
}

#[test]
fn unknown_flag() {
    let dir = TempDir::new("flag");
    let before = dir.entries();
    let out = run(dir.path(), &["render", "-o", "out.png", "--bogus"]);
    let line = assert_bad_input(&out, &dir, &before, &dir.join("out.png"));
    assert!(line.contains("--bogus"), "{line}");
}

#[test]
fn output_into_a_missing_directory_fails_cleanly() {
    let dir = TempDir::new("no-dir");
    let before = dir.entries();
    let out_png = dir.join("does/not/exist/out.png");
    let out = run(
        dir.path(),
        &[
            "render",
            "-o",
            out_png.to_str().unwrap(),
            "--width",
            "32",
            "--height",
            "24",
        ],
    );
    assert!(!out.status.success(), "exit status {:?}", out.status);
    assert_ne!(out.status.code(), None, "killed by a signal");
    let line = one_line(&stderr(&out));
    assert!(!line.contains("panicked"), "{line}");
    assert!(line.contains("out.png"), "{line}");
    assert!(!out_png.exists());
    assert_eq!(dir.entries(), before, "files left behind");
}

#[test]
fn output_onto_a_directory_leaves_no_temporary_file() {
    let dir = TempDir::new("onto-dir");
    std::fs::create_dir(dir.join("taken.png")).unwrap();
    let before = dir.entries();
    let out = run(
        dir.path(),
        &[
            "render",
            "-o",
            "taken.png",
            "--width",
            "32",
            "--height",
            "24",
        ],
    );
    assert!(!out.status.success(), "exit status {:?}", out.status);
    let line = one_line(&stderr(&out));
    assert!(line.contains("taken.png"), "{line}");
    assert!(dir.join("taken.png").is_dir());
    assert!(entries(&dir.join("taken.png")).is_empty());
    assert_eq!(dir.entries(), before, "files left behind");
}

#[test]
fn thread_counts_give_identical_pixels() {
    let dir = TempDir::new("threads");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/obj-lights.toml");
    let mut images = Vec::new();
    for t in ["1", "2"] {
        let name = format!("t{t}.png");
        let out = run(
            dir.path(),
            &[
                "render",
                scene.to_str().unwrap(),
                "-o",
                &name,
                "--threads",
                t,
            ],
        );
        assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
        images.push(decode(&dir.join(&name)));
    }
    assert_eq!(images[0].dimensions(), images[1].dimensions());
    assert!(
        images[0].as_raw() == images[1].as_raw(),
        "--threads 1 and --threads 2 differ"
    );
    let mut default = Vec::new();
    for t in ["1", "2"] {
        let name = format!("d{t}.png");
        let out = run(dir.path(), &["render", "-o", &name, "--threads", t]);
        assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
        default.push(decode(&dir.join(&name)));
    }
    assert!(
        default[0].as_raw() == default[1].as_raw(),
        "default scene: --threads 1 and 2 differ"
    );
}

#[test]
fn missing_output_flag_names_it() {
    let dir = TempDir::new("no-output");
    let before = dir.entries();
    let out = run(dir.path(), &["render"]);
    let line = assert_bad_input(&out, &dir, &before, &dir.join("out.png"));
    assert!(
        line.contains("--output"),
        "the one line should say which argument is missing: {line:?}"
    );
}
