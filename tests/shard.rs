//! `scanline check --shard K/N --junit FILE`: every shard of the examples
//! suite run through the binary with the `scanline check` line of each CI
//! example (examples/ci/: the GitHub Actions matrix, the GitLab
//! `parallel:` job), the union of their JUnit files the whole suite with
//! each scene once; an empty shard exits 0 with an empty
//! suite; a failing scene's `<testcase>` carries a `<failure>` with its
//! metrics, and the file is written although the check fails.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh folder under target/ for this test.
fn scratch(name: &str) -> PathBuf {
    let dir = root().join("target/test-shard").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn check(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_scanline"))
        .arg("check")
        .args(args)
        .output()
        .expect("run scanline check")
}

/// The `name` attributes of the `<testcase>` elements of a JUnit file.
fn testcases(xml: &str) -> Vec<String> {
    xml.split("<testcase name=\"")
        .skip(1)
        .map(|rest| rest.split('"').next().unwrap_or_default().to_string())
        .collect()
}

fn example_stems() -> Vec<String> {
    let mut stems: Vec<String> = std::fs::read_dir(root().join("examples/scenes"))
        .expect("examples/scenes")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().expect("stem").to_string_lossy().into_owned())
        .collect();
    stems.sort();
    stems
}

/// The arguments of the `scanline check …` line of a CI file (after
/// `check`), as text.
fn check_line(ci_file: &str) -> String {
    let text = std::fs::read_to_string(root().join(ci_file)).expect("CI file");
    let line = text
        .lines()
        .find(|l| l.contains("target/release/scanline check "))
        .unwrap_or_else(|| panic!("{ci_file}: no scanline check line"));
    let args = line
        .split("target/release/scanline check ")
        .nth(1)
        .unwrap_or_default();
    args.to_string()
}

/// Runs `line` (a CI file's check arguments, with `vars` substituted) for each
/// shard 1..=n in a folder where `examples` and `tests` are the
/// repository's; asserts that every shard passes and writes its report and
/// JUnit file, and that together their JUnit files hold every example
/// scene once.
fn run_every_shard(name: &str, line: &str, n: u64, vars: impl Fn(u64, &str) -> String) {
    let dir = scratch(name);
    for linked in ["examples", "tests"] {
        std::os::unix::fs::symlink(root().join(linked), dir.join(linked)).expect("symlink");
    }
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for k in 1..=n {
        let line = vars(k, line);
        let args: Vec<String> = line.split_whitespace().map(str::to_string).collect();
        let value = |f: &str| {
            let i = args
                .iter()
                .position(|a| a == f)
                .unwrap_or_else(|| panic!("{name}: no {f}"));
            args.get(i + 1).cloned().unwrap_or_default()
        };
        let flag = |f: &str| dir.join(value(f));
        // The file's shard count is the matrix's (or parallel:'s) size.
        assert_eq!(value("--shard"), format!("{k}/{n}"), "{name}: {args:?}");
        let out = Command::new(env!("CARGO_BIN_EXE_scanline"))
            .arg("check")
            .args(&args)
            .current_dir(&dir)
            .output()
            .expect("run scanline check");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{name} shard {k}/{n}:\n{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            flag("--report").join("index.html").is_file(),
            "{name}: no report"
        );
        let xml = std::fs::read_to_string(flag("--junit")).expect("JUnit written");
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites "));
        assert!(!xml.contains("<failure"), "{xml}");
        let cases = testcases(&xml);
        assert!(
            stdout.contains(&format!("shard {k}/{n}: {} of ", cases.len())),
            "{stdout}"
        );
        for c in cases {
            *seen.entry(c).or_default() += 1;
        }
    }
    assert_eq!(
        seen.keys().cloned().collect::<Vec<_>>(),
        example_stems(),
        "{name}"
    );
    assert!(seen.values().all(|c| *c == 1), "{name}: {seen:?}");
}

#[cfg(unix)]
#[test]
fn every_shard_of_the_github_actions_matrix_together_runs_each_scene_once() {
    let file = "examples/ci/github-actions.yml";
    let text = std::fs::read_to_string(root().join(file)).expect("workflow");
    let matrix = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("shard: ["))
        .and_then(|l| l.strip_suffix(']'))
        .expect("a shard matrix");
    let shards: Vec<u64> = matrix
        .split(',')
        .map(|s| s.trim().parse().expect("a number"))
        .collect();
    let n = shards.len() as u64;
    assert_eq!(shards, (1..=n).collect::<Vec<_>>(), "the matrix is 1..=N");
    let args = check_line(file);
    run_every_shard("github", &args, n, |k, a| {
        a.replace("${{ matrix.shard }}", &k.to_string())
    });
}

#[cfg(unix)]
#[test]
fn every_node_of_the_gitlab_parallel_job_together_runs_each_scene_once() {
    let file = "examples/ci/gitlab-ci.yml";
    let text = std::fs::read_to_string(root().join(file)).expect("GitLab CI file");
    let n: u64 = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("parallel:"))
        .and_then(|v| v.trim().parse().ok())
        .expect("parallel: N");
    let args = check_line(file);
    run_every_shard("gitlab", &args, n, |k, a| {
        a.replace("${CI_NODE_INDEX}", &k.to_string())
            .replace("${CI_NODE_TOTAL}", &n.to_string())
    });
}

/// A folder of two tiny scenes, `a` and `b`, with goldens blessed for them.
fn tiny_suite(dir: &Path) -> (PathBuf, PathBuf) {
    let scenes = dir.join("scenes");
    let golden = dir.join("golden");
    std::fs::create_dir_all(&scenes).expect("scenes folder");
    for (name, colour) in [("a", "0.2, 0.4, 0.6"), ("b", "0.5, 0.5, 0.5")] {
        let text = format!(
            "[image]\nwidth = 8\nheight = 6\nbackground = [{colour}]\n\n[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n\n[materials.m]\nkd = 0.5\n\n# Behind the eye: every pixel is background.\n[[objects]]\ncube = {{ size = 1.0 }}\nmaterial = \"m\"\ntranslate = [0.0, 0.0, 10.0]\n"
        );
        std::fs::write(scenes.join(format!("{name}.toml")), text).expect("scene");
    }
    let out = check(&[
        scenes.as_os_str(),
        "--golden".as_ref(),
        golden.as_os_str(),
        "--bless".as_ref(),
        "--report".as_ref(),
        dir.join("bless-report").as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (scenes, golden)
}

#[test]
fn an_empty_shard_exits_zero_with_an_empty_junit_suite() {
    let dir = scratch("empty");
    let (scenes, golden) = tiny_suite(&dir);
    // Two scenes over 8 shards: at least six shards are empty. Which, by
    // the library's own assignment.
    let n = 8;
    let taken = ["a", "b"].map(|s| scanline::golden::shard::shard_of(s, n));
    let k = (1..=n)
        .find(|k| !taken.contains(k))
        .expect("an empty shard");
    let junit = dir.join("nested/junit.xml");
    let out = check(&[
        scenes.as_os_str(),
        "--golden".as_ref(),
        golden.as_os_str(),
        "--shard".as_ref(),
        format!("{k}/{n}").as_ref(),
        "--junit".as_ref(),
        junit.as_os_str(),
        "--report".as_ref(),
        dir.join("report").as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let xml = std::fs::read_to_string(&junit).expect("JUnit written");
    assert!(testcases(&xml).is_empty(), "{xml}");
    assert!(xml.contains("tests=\"0\""));
    assert!(String::from_utf8_lossy(&out.stdout).contains(&format!("shard {k}/{n}: 0 of 2 scenes")));
}

#[test]
fn a_failing_scene_gets_a_failure_with_its_metrics_and_the_file_is_still_written() {
    let dir = scratch("fail");
    let (scenes, golden) = tiny_suite(&dir);
    // Change b's background after blessing: every pixel differs.
    let b = scenes.join("b.toml");
    let text = std::fs::read_to_string(&b).expect("b");
    std::fs::write(&b, text.replace("0.5, 0.5, 0.5", "0.9, 0.1, 0.1")).expect("b");
    let junit = dir.join("junit.xml");
    let out = check(&[
        scenes.as_os_str(),
        "--golden".as_ref(),
        golden.as_os_str(),
        "--junit".as_ref(),
        junit.as_os_str(),
        "--report".as_ref(),
        dir.join("report").as_os_str(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let xml = std::fs::read_to_string(&junit).expect("JUnit written");
    assert_eq!(testcases(&xml), ["a", "b"]);
    assert!(xml.contains("failures=\"1\""), "{xml}");
    let b_case = xml
        .split("<testcase name=\"b\"")
        .nth(1)
        .expect("b's testcase");
    let failure = b_case.split("</testcase>").next().unwrap_or_default();
    // 8×6 pixels all changed: the metrics name 48 failing pixels.
    assert!(
        failure.contains("<failure message=\"48 failing"),
        "{failure}"
    );
    let a_case = xml
        .split("<testcase name=\"a\"")
        .nth(1)
        .expect("a's testcase");
    assert!(!a_case
        .split("</testcase>")
        .next()
        .unwrap_or_default()
        .contains("<failure"));
}

#[test]
fn bad_shard_flags_exit_two() {
    let dir = scratch("bad");
    for bad in ["0/2", "3/2", "x"] {
        let out = check(&[
            root().join("examples/scenes").as_os_str(),
            "--golden".as_ref(),
            root().join("tests/golden").as_os_str(),
            "--shard".as_ref(),
            bad.as_ref(),
            "--report".as_ref(),
            dir.join("report").as_os_str(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains("--shard"), "{stderr}");
    }
}

#[test]
fn render_out_dir_renders_each_scene_of_the_folder_not_recursively() {
    let dir = scratch("out-dir");
    let (scenes, golden) = tiny_suite(&dir);
    // Not scenes of the folder: a sub-folder's scene and a non-TOML file.
    std::fs::create_dir_all(scenes.join("sub")).expect("sub-folder");
    std::fs::copy(scenes.join("a.toml"), scenes.join("sub/c.toml")).expect("copy");
    std::fs::write(scenes.join("notes.txt"), "not a scene").expect("notes");
    let out = dir.join("out/nested");
    let run = Command::new(env!("CARGO_BIN_EXE_scanline"))
        .arg("render")
        .arg(&scenes)
        .arg("--out-dir")
        .arg(&out)
        .output()
        .expect("run scanline render");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut written: Vec<String> = std::fs::read_dir(&out)
        .expect("OUT created")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    assert_eq!(written, ["a.png", "b.png"]);
    // The same pixels as `check --bless` wrote for each scene.
    for stem in ["a", "b"] {
        let got = scanline::diff::Image::load_png(out.join(format!("{stem}.png"))).expect("PNG");
        let want =
            scanline::diff::Image::load_png(golden.join(format!("{stem}.png"))).expect("PNG");
        assert_eq!(got.dimensions(), (8, 6));
        assert_eq!(got.rgba8(), want.rgba8(), "{stem}");
    }
}

/// The new outputs follow `src/output.rs`'s rules: `--junit` through a
/// link writes the link's target and keeps the link, into a FIFO it is
/// written in place, naming a folder it fails (exit 2, one line) before
/// anything is rendered or written; `--out-dir` through a link to a folder
/// writes into that folder, and a folder where one of its PNGs goes fails
/// before any PNG is written.
#[cfg(unix)]
#[test]
fn junit_and_out_dir_follow_the_output_rules() {
    use std::os::unix::fs::{symlink, FileTypeExt};
    let dir = scratch("rules");
    let (scenes, golden) = tiny_suite(&dir);
    let check_to = |junit: &Path, report: &str| {
        check(&[
            scenes.as_os_str(),
            "--golden".as_ref(),
            golden.as_os_str(),
            "--junit".as_ref(),
            junit.as_os_str(),
            "--report".as_ref(),
            dir.join(report).as_os_str(),
        ])
    };
    // A link to a file.
    std::fs::write(dir.join("target.xml"), b"old").expect("target");
    symlink(dir.join("target.xml"), dir.join("link.xml")).expect("link");
    let out = check_to(&dir.join("link.xml"), "report-link");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta = std::fs::symlink_metadata(dir.join("link.xml")).expect("link");
    assert!(meta.file_type().is_symlink(), "the link was replaced");
    let xml = std::fs::read_to_string(dir.join("target.xml")).expect("target");
    assert_eq!(testcases(&xml), ["a", "b"]);
    // A FIFO.
    let fifo = dir.join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    let path = fifo.clone();
    let reader = std::thread::spawn(move || std::fs::read(path).expect("read the FIFO"));
    let out = check_to(&fifo, "report-fifo");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got = String::from_utf8(reader.join().expect("reader")).expect("UTF-8");
    assert_eq!(testcases(&got), ["a", "b"]);
    assert!(std::fs::symlink_metadata(&fifo)
        .expect("fifo")
        .file_type()
        .is_fifo());
    // A folder: exit 2, one line, before the report is written.
    std::fs::create_dir_all(dir.join("a-folder")).expect("folder");
    let out = check_to(&dir.join("a-folder"), "report-folder");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("is a folder") && err.contains("--junit"),
        "{err}"
    );
    assert!(
        !dir.join("report-folder").exists(),
        "the report was written"
    );
    // --out-dir through a link to a folder.
    std::fs::create_dir_all(dir.join("real-out")).expect("folder");
    symlink(dir.join("real-out"), dir.join("out-link")).expect("link");
    let render = |out: &Path| {
        Command::new(env!("CARGO_BIN_EXE_scanline"))
            .arg("render")
            .arg(&scenes)
            .arg("--out-dir")
            .arg(out)
            .output()
            .expect("run scanline render")
    };
    let out = render(&dir.join("out-link"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("real-out/a.png").is_file() && dir.join("real-out/b.png").is_file());
    // A folder where b.png goes: nothing written, not even a.png.
    std::fs::create_dir_all(dir.join("blocked/b.png")).expect("folder");
    let out = render(&dir.join("blocked"));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("is a folder, not a file"), "{err}");
    assert!(!dir.join("blocked/a.png").exists(), "a.png was written");
}
