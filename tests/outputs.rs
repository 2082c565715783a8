//! Outputs never destroy what they replace (`src/output.rs`): for every
//! command that writes, `-o` (or `--out`, `--report`, …) naming a symbolic
//! link writes the link's target and keeps the link; a dangling link
//! creates its target; a FIFO and a device are written in place; a folder
//! is an error (exit 2, one line, nothing written); an existing file keeps
//! its permissions; and a command whose side output cannot be written
//! fails before it writes its main output.
//!
//! Before the fix the atomic write (temporary file + rename) replaced
//! whatever was at the path: the link itself, the FIFO, and as root even
//! `/dev/null`; `--layers FILE` failed only after the PNG was written; and
//! `-o .` said "Device or resource busy".
#![cfg(unix)]

mod common;

use std::os::unix::fs::{symlink, FileTypeExt, PermissionsExt};
use std::path::{Path, PathBuf};

use common::{code, run, stderr, TempDir};

const SCENE: &str = r#"
[image]
width = 24
height = 16
[camera]
eye = [0, 1, 4]
target = [0, 0, 0]
fov_y = 45
[ambient]
intensity = 0.2
[[lights]]
type = "point"
position = [2, 3, 3]
shadows = true
shadow_map = 64
[materials.m]
kd = [0.8, 0.3, 0.2]
[[objects]]
sphere = { radius = 1, segments = 8, rings = 4 }
material = "m"
"#;

/// A folder with `scene.toml`, `a.png` and `b.png` (two renders), and a
/// `suite/` of one scene with its golden in `golden/`.
fn setup(name: &str) -> TempDir {
    let t = TempDir::new("outputs", name);
    std::fs::write(t.join("scene.toml"), SCENE).unwrap();
    let ok = run(t.path(), &["render", "scene.toml", "-o", "a.png"]);
    assert_eq!(code(&ok), 0, "{}", stderr(&ok));
    let ok = run(
        t.path(),
        &[
            "render",
            "scene.toml",
            "--width",
            "24",
            "-o",
            "b.png",
            "--shading",
            "flat",
        ],
    );
    assert_eq!(code(&ok), 0, "{}", stderr(&ok));
    std::fs::create_dir_all(t.join("suite")).unwrap();
    std::fs::write(t.join("suite/one.toml"), SCENE).unwrap();
    std::fs::create_dir_all(t.join("golden")).unwrap();
    std::fs::copy(t.join("a.png"), t.join("golden/one.png")).unwrap();
    t
}

/// Every command that writes one file, with `OUT` where its path goes.
const FILE_COMMANDS: &[&[&str]] = &[
    &["render", "scene.toml", "-o", "OUT"],
    &[
        "compare",
        "scene.toml",
        "--shading",
        "flat,phong",
        "-o",
        "OUT",
    ],
    &[
        "explain",
        "scene.toml",
        "--object",
        "0",
        "--triangle",
        "3",
        "-o",
        "OUT",
    ],
    &["lut", "--levels", "4", "-o", "OUT"],
    &["lut", "--levels", "4", "--format", "table", "-o", "OUT"],
    &["diff", "a.png", "b.png", "--out", "OUT"],
];

fn with_out<'a>(cmd: &[&'a str], out: &'a str) -> Vec<&'a str> {
    cmd.iter()
        .map(|a| if *a == "OUT" { out } else { a })
        .collect()
}

/// Runs a command and checks its exit code (diff exits 1: the images
/// differ).
fn ok(dir: &Path, args: &[&str]) {
    let out = run(dir, args);
    let want = if args[0] == "diff" { 1 } else { 0 };
    assert_eq!(code(&out), want, "{args:?}: {}", stderr(&out));
}

fn fails_with_one_line(dir: &Path, args: &[&str], needle: &str) -> String {
    let out = run(dir, args);
    let err = stderr(&out);
    assert_eq!(code(&out), 2, "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    err
}

#[test]
fn a_link_to_a_file_writes_the_file_and_keeps_the_link() {
    let t = setup("link");
    for cmd in FILE_COMMANDS {
        std::fs::write(t.join("target.bin"), b"old").unwrap();
        std::fs::set_permissions(t.join("target.bin"), PermissionsExt::from_mode(0o640)).unwrap();
        let _ = std::fs::remove_file(t.join("link.bin"));
        symlink("target.bin", t.join("link.bin")).unwrap();
        ok(t.path(), &with_out(cmd, "link.bin"));
        let meta = std::fs::symlink_metadata(t.join("link.bin")).unwrap();
        assert!(meta.file_type().is_symlink(), "{cmd:?} replaced the link");
        let written = std::fs::read(t.join("target.bin")).unwrap();
        assert!(
            written.len() > 3 && written != b"old",
            "{cmd:?} did not write the target"
        );
        let mode = std::fs::metadata(t.join("target.bin"))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(mode & 0o777, 0o640, "{cmd:?} changed the permissions");
        // No temporary file is left beside either.
        let left: Vec<_> = std::fs::read_dir(t.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(left.is_empty(), "{cmd:?} left {left:?}");
    }
}

#[test]
fn a_dangling_link_creates_its_target_in_the_targets_folder() {
    let t = setup("dangling");
    std::fs::create_dir_all(t.join("elsewhere")).unwrap();
    for cmd in FILE_COMMANDS {
        let _ = std::fs::remove_file(t.join("elsewhere/new.bin"));
        let _ = std::fs::remove_file(t.join("link.bin"));
        symlink("elsewhere/new.bin", t.join("link.bin")).unwrap();
        ok(t.path(), &with_out(cmd, "link.bin"));
        assert!(std::fs::symlink_metadata(t.join("link.bin"))
            .unwrap()
            .file_type()
            .is_symlink());
        assert!(
            std::fs::metadata(t.join("elsewhere/new.bin"))
                .unwrap()
                .len()
                > 3,
            "{cmd:?}"
        );
    }
    // A chain of links is followed to its end.
    std::fs::write(t.join("end.bin"), b"old").unwrap();
    symlink("end.bin", t.join("mid.bin")).unwrap();
    symlink("mid.bin", t.join("first.bin")).unwrap();
    ok(t.path(), &["render", "scene.toml", "-o", "first.bin"]);
    assert!(std::fs::read(t.join("end.bin"))
        .unwrap()
        .starts_with(b"\x89PNG"));
    assert!(std::fs::symlink_metadata(t.join("mid.bin"))
        .unwrap()
        .file_type()
        .is_symlink());
}

/// Reads a FIFO on a thread while `args` write to it.
fn through_fifo(dir: &Path, args: &[&str], fifo: &Path) -> Vec<u8> {
    let path = fifo.to_path_buf();
    let reader = std::thread::spawn(move || std::fs::read(path).unwrap());
    ok(dir, args);
    reader.join().unwrap()
}

fn mkfifo(p: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(p)
        .status()
        .unwrap();
    assert!(status.success());
}

#[test]
fn a_fifo_is_written_in_place_and_stays_a_fifo() {
    let t = setup("fifo");
    let fifo = t.join("pipe");
    mkfifo(&fifo);
    for cmd in FILE_COMMANDS {
        let got = through_fifo(t.path(), &with_out(cmd, "pipe"), &fifo);
        assert!(got.len() > 3, "{cmd:?} sent nothing");
        let is_table = cmd.contains(&"table");
        assert_eq!(
            got.starts_with(b"\x89PNG") || got.starts_with(b"GIF"),
            !is_table,
            "{cmd:?}"
        );
        let ft = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(ft.is_fifo(), "{cmd:?} replaced the FIFO");
    }
    // The same PNG as a regular file gets.
    let got = through_fifo(t.path(), &["render", "scene.toml", "-o", "pipe"], &fifo);
    assert_eq!(got, std::fs::read(t.join("a.png")).unwrap());
}

#[test]
fn dev_null_stays_a_device() {
    // As root, the rename replaced /dev/null with a regular file; as any
    // user it must be written, not replaced (its folder is not writable).
    let t = setup("null");
    for cmd in FILE_COMMANDS {
        ok(t.path(), &with_out(cmd, "/dev/null"));
        let ft = std::fs::symlink_metadata("/dev/null").unwrap().file_type();
        assert!(ft.is_char_device(), "{cmd:?} replaced /dev/null");
    }
    // A link to the device too.
    symlink("/dev/null", t.join("null-link")).unwrap();
    ok(t.path(), &["render", "scene.toml", "-o", "null-link"]);
    assert!(std::fs::symlink_metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
}

#[test]
fn a_folder_is_an_error_and_nothing_is_written() {
    let t = setup("folder");
    std::fs::create_dir_all(t.join("dir")).unwrap();
    for cmd in FILE_COMMANDS {
        for out in ["dir", ".", "dir/"] {
            let m = fails_with_one_line(t.path(), &with_out(cmd, out), "is a folder, not a file");
            assert!(!m.contains("busy"), "{m}");
        }
        // A link to a folder is the folder.
        let _ = std::fs::remove_file(t.join("dirlink"));
        symlink("dir", t.join("dirlink")).unwrap();
        fails_with_one_line(t.path(), &with_out(cmd, "dirlink"), "is a folder");
        assert!(
            std::fs::read_dir(t.join("dir")).unwrap().next().is_none(),
            "{cmd:?} wrote into dir"
        );
    }
    // A missing folder is named.
    fails_with_one_line(
        t.path(),
        &["render", "scene.toml", "-o", "no/such/x.png"],
        "does not exist",
    );
}

/// Renders with a side output that cannot be written: exit 2 before the
/// main PNG exists.
#[test]
fn a_side_output_that_cannot_be_written_fails_before_anything_is_written() {
    let t = setup("side");
    std::fs::write(t.join("afile"), b"x").unwrap();
    for flag in ["--layers", "--masks"] {
        fails_with_one_line(
            t.path(),
            &["render", "scene.toml", "-o", "main.png", flag, "afile"],
            "is not a folder",
        );
        assert!(!t.join("main.png").exists(), "{flag}: main.png written");
        // A folder below a file cannot be created either.
        fails_with_one_line(
            t.path(),
            &["render", "scene.toml", "-o", "main.png", flag, "afile/sub"],
            "afile is not a folder",
        );
        assert!(!t.join("main.png").exists());
        // A folder where one of its files goes.
        std::fs::create_dir_all(t.join(&format!("out{flag}/light-0.png"))).unwrap();
        std::fs::create_dir_all(t.join(&format!("out{flag}/color.png"))).unwrap();
        let dir = format!("out{flag}");
        fails_with_one_line(
            t.path(),
            &["render", "scene.toml", "-o", "main.png", flag, &dir],
            "is a folder, not a file",
        );
        assert!(!t.join("main.png").exists());
    }
    // explain --frames, check --report and --golden (blessing).
    fails_with_one_line(
        t.path(),
        &[
            "explain",
            "scene.toml",
            "--object",
            "0",
            "--triangle",
            "3",
            "-o",
            "x.gif",
            "--frames",
            "afile",
        ],
        "is not a folder",
    );
    assert!(!t.join("x.gif").exists());
    fails_with_one_line(
        t.path(),
        &["check", "suite", "--golden", "golden", "--report", "afile"],
        "is not a folder",
    );
    fails_with_one_line(
        t.path(),
        &["check", "suite", "--golden", "afile", "--bless"],
        "is not a folder",
    );
    // Both good: everything is written.
    ok(
        t.path(),
        &[
            "render",
            "scene.toml",
            "-o",
            "main.png",
            "--layers",
            "layers",
            "--masks",
            "masks",
        ],
    );
    assert!(t.join("main.png").exists() && t.join("layers/composite.png").exists());
    assert!(t.join("masks/light-0.png").exists());
}

#[test]
fn check_reports_through_links_and_blesses_into_a_linked_folder() {
    let t = setup("check");
    std::fs::create_dir_all(t.join("real-report")).unwrap();
    symlink("real-report", t.join("report")).unwrap();
    std::fs::create_dir_all(t.join("real-golden")).unwrap();
    symlink("real-golden", t.join("golden-link")).unwrap();
    ok(
        t.path(),
        &[
            "check",
            "suite",
            "--golden",
            "golden-link",
            "--bless",
            "--report",
            "report",
        ],
    );
    assert!(std::fs::symlink_metadata(t.join("report"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(t.join("real-report/index.html").exists());
    assert!(t.join("real-golden/one.png").exists());
}

#[test]
fn explain_frames_removes_only_its_own_older_frames() {
    let t = setup("frames");
    let dir: PathBuf = t.join("frames");
    std::fs::create_dir_all(&dir).unwrap();
    // An earlier, longer run's frames, and files that are not frames.
    for name in [
        "frame-900.png",
        "frame-050.png",
        "frame-1234.png",
        "frame-07.png",
        "notes.txt",
        "frame-000.txt",
    ] {
        std::fs::write(dir.join(name), b"old").unwrap();
    }
    std::fs::create_dir_all(dir.join("frame-999.png")).unwrap();
    ok(
        t.path(),
        &[
            "explain",
            "scene.toml",
            "--object",
            "0",
            "--triangle",
            "3",
            "--frames",
            "frames",
        ],
    );
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let frames: Vec<&String> = names
        .iter()
        .filter(|n| n.starts_with("frame-") && n.ends_with(".png"))
        .collect();
    let n = frames
        .iter()
        .filter(|f| std::fs::read(dir.join(f.as_str())).is_ok_and(|b| b.starts_with(b"\x89PNG")))
        .count();
    assert!(n >= 5, "{names:?}");
    for k in 0..n {
        assert!(names.contains(&format!("frame-{k:03}.png")), "{names:?}");
    }
    // Gone: the stale frames numbered past this run. Kept: everything else
    // (a folder, other names, a frame number spelled differently).
    assert!(!names.contains(&"frame-900.png".to_string()), "{names:?}");
    assert!(
        !names.contains(&"frame-050.png".to_string()) || n > 50,
        "{names:?}"
    );
    assert!(!names.contains(&"frame-1234.png".to_string()), "{names:?}");
    for kept in [
        "frame-07.png",
        "notes.txt",
        "frame-000.txt",
        "frame-999.png",
    ] {
        assert!(
            names.contains(&kept.to_string()),
            "{kept} removed: {names:?}"
        );
    }
}
