//! Golden images: comparing renders with reference PNGs in tests and CI.
//!
//! [`assert_matches`] is for `cargo test`s:
//!
//! ```no_run
//! use scanline::golden::{assert_matches, Tolerance};
//! let frame = scanline::render(&scanline::Scene::default_scene()).unwrap();
//! assert_matches("tests/golden/default.png", &frame, Tolerance::EXACT);
//! ```
//!
//! The protocol:
//!
//! - pixels are compared after decoding, never the PNG bytes, under a
//!   [`Tolerance`] (see [`crate::diff`]); a missing golden fails;
//! - on a mismatch the test panics with the metrics and writes
//!   `<stem>-actual.png` and `<stem>-diff.png` under
//!   `target/scanline-golden/` (the directory of the golden's relative path
//!   mirrored below it; `CARGO_TARGET_DIR` is honoured), and prints that
//!   folder; the diff is the golden in faded grey with failing pixels red
//!   and anti-aliasing yellow;
//! - with `SCANLINE_BLESS=1` in the environment the golden is written
//!   instead (only if it differs at all, so blessing twice changes no
//!   file) and the test passes.
//!
//! `scanline check` uses [`compare_parts_with_golden`], [`scene_tolerance`]
//! and [`scene_parts`] (a scene's `[check]` keys and `[[check.regions]]`)
//! for whole folders of scenes, module `hints` for the tolerances that
//! could be tighter, module `upkeep` for goldens no scene produces, and
//! module `report` for its HTML page. This module does not render: it
//! compares images it is given.

pub mod hints;
pub mod report;
pub mod shard;
pub mod upkeep;

use std::fmt;
use std::path::{Component, Path, PathBuf};

use crate::diff::{self, Area, Comparison, DensityLimit, Ignore, Image, Part, PartComparison};
pub use crate::diff::{FailOver, Tolerance};
use crate::error::{Error, Result};
use crate::scene::CheckSettings;

/// The environment variable that turns checking into blessing.
pub const BLESS_VAR: &str = "SCANLINE_BLESS";

/// Whether `SCANLINE_BLESS` is set to something other than `""` or `"0"`.
#[must_use]
pub fn blessing() -> bool {
    std::env::var_os(BLESS_VAR).is_some_and(|v| !v.is_empty() && v != "0")
}

/// A suite's tolerance with a scene's `[check]` overrides applied (or a
/// scene's tolerance with a region's).
///
/// A table that sets `max_density` or a FLIP limit but not `fail_over`
/// lifts the count limit: those rules decide, not the number of failing
/// pixels. `density_window` without any `max_density` (here or in `base`)
/// has no effect.
#[must_use]
pub fn scene_tolerance(base: Tolerance, check: &CheckSettings) -> Tolerance {
    let mut t = base;
    if let Some(d) = check.max_delta {
        t = t.with_max_delta(Some(d));
    }
    if let Some(n) = check.fail_over {
        t = t.with_fail_over(FailOver::Pixels(u64::from(n)));
    } else if check.max_density.is_some()
        || check.max_flip_mean.is_some()
        || check.max_flip_p95.is_some()
    {
        t = t.with_fail_over(FailOver::UNLIMITED);
    }
    if let Some(n) = check.min_cluster {
        t = t.with_min_cluster(Some(n));
    }
    let window = check
        .density_window
        .or(t.max_density.map(|d| d.window))
        .unwrap_or(DensityLimit::DEFAULT_WINDOW);
    let percent = check.max_density.or(t.max_density.map(|d| d.percent));
    t = t.with_max_density(percent.map(|percent| DensityLimit { percent, window }));
    if let Some(v) = check.max_flip_mean {
        t = t.with_max_flip_mean(Some(v));
    }
    if let Some(v) = check.max_flip_p95 {
        t = t.with_max_flip_p95(Some(v));
    }
    t
}

/// The `[[check.regions]]` of a scene as [`Part`]s: each region's keys over
/// the scene's tolerance `scene` (itself [`scene_tolerance`] of the suite's),
/// labelled `regions[i] (rect x,y,w,h)` or `regions[i] (mask)`.
#[must_use]
pub fn scene_parts(scene: &Tolerance, check: &CheckSettings) -> Vec<Part> {
    check
        .regions
        .iter()
        .enumerate()
        .map(|(i, r)| Part {
            label: match &r.area {
                Area::Rect(rect) => format!("regions[{i}] (rect {rect})"),
                Area::Mask(_) => format!("regions[{i}] (mask)"),
            },
            area: r.area.clone(),
            tolerance: scene_tolerance(*scene, &r.tolerances),
            ignore: r.ignore,
        })
        .collect()
}

/// What comparing an image with its golden file found.
#[derive(Debug, Clone, PartialEq)]
pub enum GoldenStatus {
    /// There is no golden file.
    Missing,
    /// The golden has another size.
    SizeMismatch {
        /// The golden's width and height.
        golden: (u32, u32),
        /// The image's width and height.
        actual: (u32, u32),
    },
    /// Same size: the comparison, passed or not.
    Compared(Box<Comparison>),
}

/// An image compared with its golden file.
#[derive(Debug, Clone)]
pub struct GoldenCheck {
    /// The golden file.
    pub path: PathBuf,
    /// The decoded golden, if it exists.
    pub golden: Option<Image>,
    /// What was found; when compared, the comparison of the pixels outside
    /// every region.
    pub status: GoldenStatus,
    /// Each region with its own tolerance, compared (empty without regions
    /// or when the images were not compared).
    pub parts: Vec<PartComparison>,
}

impl GoldenCheck {
    /// Whether the image matches its golden within the tolerance, in every
    /// region.
    #[must_use]
    pub fn passed(&self) -> bool {
        matches!(&self.status, GoldenStatus::Compared(c) if c.passed)
            && self.parts.iter().all(PartComparison::passed)
    }

    /// One line: the verdict and the metrics, or what is missing; with
    /// regions, each region's after the rest's.
    #[must_use]
    pub fn describe(&self) -> String {
        let mut s = match &self.status {
            GoldenStatus::Missing => format!("no golden image {}", self.path.display()),
            GoldenStatus::SizeMismatch { golden, actual } => format!(
                "size {}x{}, golden {} is {}x{}",
                actual.0,
                actual.1,
                self.path.display(),
                golden.0,
                golden.1
            ),
            GoldenStatus::Compared(c) => c.summary(),
        };
        for p in &self.parts {
            match &p.comparison {
                Some(c) => {
                    let verdict = if c.passed { "pass" } else { "FAIL" };
                    s.push_str(&format!("; {} {verdict}: {}", p.label, c.summary()));
                }
                None => s.push_str(&format!("; {} ignored ({} pixels)", p.label, p.pixels)),
            }
        }
        s
    }

    /// The verdicts of what failed: the rest's, then each failing region's
    /// as `label: FAIL: …`.
    #[must_use]
    pub fn failures(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let GoldenStatus::Compared(c) = &self.status {
            if !c.passed {
                out.push(c.verdict());
            }
        }
        for p in &self.parts {
            if let Some(c) = p.comparison.as_ref().filter(|c| !c.passed) {
                out.push(format!("{}: {}", p.label, c.verdict()));
            }
        }
        out
    }
}

/// Compares `actual` with the golden PNG at `path`. A missing golden is
/// [`GoldenStatus::Missing`], not an error; an unreadable or corrupt one
/// is an error.
pub fn compare_with_golden(
    path: &Path,
    actual: &Image,
    tolerance: &Tolerance,
) -> Result<GoldenCheck> {
    compare_parts_with_golden(path, actual, tolerance, &[])
}

/// [`compare_with_golden`] with regions under their own tolerances
/// ([`scene_parts`]); the status is the comparison of the pixels outside
/// every region.
pub fn compare_parts_with_golden(
    path: &Path,
    actual: &Image,
    tolerance: &Tolerance,
    parts: &[Part],
) -> Result<GoldenCheck> {
    if !path.exists() {
        return Ok(GoldenCheck {
            path: path.to_path_buf(),
            golden: None,
            status: GoldenStatus::Missing,
            parts: Vec::new(),
        });
    }
    let golden = Image::load_png(path)?;
    let (status, parts) = if golden.dimensions() == actual.dimensions() {
        let c = diff::compare_parts(&golden, actual, tolerance, parts, &Ignore::NONE, true)?;
        (GoldenStatus::Compared(Box::new(c.rest)), c.parts)
    } else {
        (
            GoldenStatus::SizeMismatch {
                golden: golden.dimensions(),
                actual: actual.dimensions(),
            },
            Vec::new(),
        )
    };
    Ok(GoldenCheck {
        path: path.to_path_buf(),
        golden: Some(golden),
        status,
        parts,
    })
}

/// The result of [`check`].
#[derive(Debug, Clone)]
pub enum Outcome {
    /// The image matches its golden.
    Passed(GoldenCheck),
    /// Blessing: the golden was written (or already had exactly these
    /// pixels).
    Blessed(PathBuf),
    /// The image does not match (or the golden is missing).
    Failed(Failure),
}

/// A golden mismatch, with the files written to look at.
#[derive(Debug, Clone)]
pub struct Failure {
    /// What was compared.
    pub check: GoldenCheck,
    /// The actual image, written under the failures folder.
    pub actual: Option<PathBuf>,
    /// The diff image, when the sizes match.
    pub diff: Option<PathBuf>,
    /// Problems writing those files, if any.
    pub notes: Vec<String>,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.check;
        match &c.status {
            GoldenStatus::Compared(cmp) => {
                write!(
                    f,
                    "golden {} does not match: {}",
                    c.path.display(),
                    cmp.verdict()
                )?;
                write!(f, "; {}", cmp.summary())?;
            }
            _ => write!(f, "golden check failed: {}", c.describe())?,
        }
        if let Some(a) = &self.actual {
            let dir = a.parent().unwrap_or(Path::new("."));
            write!(f, "; files in {}: {}", dir.display(), file_name(a))?;
            if let Some(d) = &self.diff {
                write!(f, ", {}", file_name(d))?;
            }
        }
        for n in &self.notes {
            write!(f, "; {n}")?;
        }
        write!(
            f,
            "; if the new image is right, rerun with {BLESS_VAR}=1 to write the golden"
        )
    }
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Compares `image` with the golden at `path` (or blesses it), writing the
/// actual and diff images on a mismatch. Errors are an unreadable golden
/// or a failure to write the golden when blessing.
pub fn check(path: impl AsRef<Path>, image: &Image, tolerance: Tolerance) -> Result<Outcome> {
    let path = path.as_ref();
    let (actual_out, diff_out) = failure_paths(path);
    if blessing() {
        // Decoded pixels (and depth) equal: nothing to write.
        let same = path.exists() && Image::load_png(path).is_ok_and(|g| g == *image);
        if !same {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|source| Error::Io {
                    path: dir.to_path_buf(),
                    source,
                })?;
            }
            image.save_png(path)?;
            eprintln!("blessed {}", path.display());
        }
        remove_files(&[&actual_out, &diff_out]);
        return Ok(Outcome::Blessed(path.to_path_buf()));
    }
    let checked = compare_with_golden(path, image, &tolerance)?;
    if checked.passed() {
        remove_files(&[&actual_out, &diff_out]);
        return Ok(Outcome::Passed(checked));
    }
    let mut notes = Vec::new();
    let mut written = |what: &str, p: &Path, img: Result<Image>| -> Option<PathBuf> {
        let result = img.and_then(|img| {
            if let Some(dir) = p.parent() {
                std::fs::create_dir_all(dir).map_err(|source| Error::Io {
                    path: dir.to_path_buf(),
                    source,
                })?;
            }
            img.save_png(p)
        });
        match result {
            Ok(()) => Some(p.to_path_buf()),
            Err(e) => {
                notes.push(format!("could not write the {what} image: {e}"));
                None
            }
        }
    };
    let actual = written("actual", &actual_out, Ok(image.clone()));
    let diff = match (&checked.golden, &checked.status) {
        (Some(golden), GoldenStatus::Compared(_)) => {
            written("diff", &diff_out, diff_image(golden, image, &tolerance))
        }
        _ => {
            remove_files(&[&diff_out]);
            None
        }
    };
    Ok(Outcome::Failed(Failure {
        check: checked,
        actual,
        diff,
        notes,
    }))
}

/// The diff image of a failed check (drawn with tiny-skia: feature
/// `overlay`).
#[cfg(feature = "overlay")]
fn diff_image(golden: &Image, image: &Image, tolerance: &Tolerance) -> Result<Image> {
    diff::diff_image(golden, image, tolerance, &Ignore::NONE).map(|d| Image::from(&d))
}

/// Without the `overlay` feature there is no diff image: the failure says so.
#[cfg(not(feature = "overlay"))]
fn diff_image(_: &Image, _: &Image, _: &Tolerance) -> Result<Image> {
    Err(Error::Internal(
        "diff images are drawn by the `overlay` feature, which is off".into(),
    ))
}

/// Asserts that `image` matches the golden PNG at `path` (relative paths
/// are relative to the working directory, which `cargo test` sets to the
/// package root) within `tolerance`.
///
/// # Panics
///
/// On a mismatch or a missing golden, with the metrics and the paths of
/// the actual and diff images written under `target/scanline-golden/`; on
/// an unreadable golden. With `SCANLINE_BLESS=1` it writes the golden and
/// does not panic (unless the golden cannot be written).
pub fn assert_matches(path: impl AsRef<Path>, image: impl Into<Image>, tolerance: Tolerance) {
    let path = path.as_ref();
    let image = image.into();
    match check(path, &image, tolerance) {
        Ok(Outcome::Passed(_) | Outcome::Blessed(_)) => {}
        Ok(Outcome::Failed(f)) => panic!("{f}"),
        Err(e) => panic!("golden {}: {e}", path.display()),
    }
}

/// The folder failure images go to: `<target>/scanline-golden`, where
/// `<target>` is `CARGO_TARGET_DIR`, else the cargo target directory the
/// running executable lives in (found by its `CACHEDIR.TAG`), else
/// `./target`.
#[must_use]
pub fn failures_dir() -> PathBuf {
    target_dir().join("scanline-golden")
}

fn target_dir() -> PathBuf {
    let cwd = std::env::current_dir().unwrap_or_default();
    if let Some(t) = std::env::var_os("CARGO_TARGET_DIR").filter(|t| !t.is_empty()) {
        return cwd.join(t);
    }
    if let Ok(exe) = std::env::current_exe() {
        if let Some(dir) = exe
            .ancestors()
            .skip(1)
            .find(|d| d.join("CACHEDIR.TAG").is_file())
        {
            return dir.to_path_buf();
        }
    }
    cwd.join("target")
}

/// Where the actual and diff images of a golden go: its path below the
/// failures folder (relative to the working directory when it can be),
/// `.png` replaced by `-actual.png` and `-diff.png`.
fn failure_paths(golden: &Path) -> (PathBuf, PathBuf) {
    let cwd = std::env::current_dir().unwrap_or_default();
    let rel = if golden.is_absolute() {
        golden
            .strip_prefix(&cwd)
            .map(Path::to_path_buf)
            .unwrap_or_else(|_| PathBuf::from(golden.file_name().unwrap_or_default()))
    } else {
        golden.to_path_buf()
    };
    let mut safe = PathBuf::new();
    for c in rel.components() {
        match c {
            Component::Normal(p) => safe.push(p),
            Component::ParentDir => safe.push("up"),
            _ => {}
        }
    }
    let stem = safe
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "image".into());
    let dir = failures_dir().join(safe.parent().unwrap_or(Path::new("")));
    (
        dir.join(format!("{stem}-actual.png")),
        dir.join(format!("{stem}-diff.png")),
    )
}

fn remove_files(paths: &[&Path]) {
    for p in paths {
        let _ = std::fs::remove_file(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_overrides() {
        let base = Tolerance::EXACT;
        assert_eq!(scene_tolerance(base, &CheckSettings::default()), base);
        let t = scene_tolerance(
            base,
            &CheckSettings {
                max_delta: Some(1),
                fail_over: Some(5),
                ..CheckSettings::default()
            },
        );
        assert_eq!(t.max_delta, Some(1));
        assert_eq!(t.fail_over, FailOver::Pixels(5));
        assert_eq!(t.threshold, base.threshold);
    }

    #[test]
    fn failure_paths_mirror_the_golden() {
        let (a, d) = failure_paths(Path::new("tests/golden/x.png"));
        assert!(
            a.ends_with("scanline-golden/tests/golden/x-actual.png"),
            "{}",
            a.display()
        );
        assert!(d.ends_with("scanline-golden/tests/golden/x-diff.png"));
        let (a, _) = failure_paths(Path::new("../g/y.png"));
        assert!(
            a.ends_with("scanline-golden/up/g/y-actual.png"),
            "{}",
            a.display()
        );
        let (a, _) = failure_paths(Path::new("/elsewhere/z.png"));
        assert!(
            a.ends_with("scanline-golden/z-actual.png"),
            "{}",
            a.display()
        );
    }

    #[test]
    fn compare_with_missing_and_mismatched_goldens() {
        let dir = std::env::temp_dir().join(format!("scanline-golden-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let img = Image::from_rgb8(2, 2, &[9; 12]).unwrap();
        let missing = dir.join("none.png");
        let c = compare_with_golden(&missing, &img, &Tolerance::EXACT).unwrap();
        assert_eq!(c.status, GoldenStatus::Missing);
        assert!(!c.passed());
        let g = dir.join("g.png");
        Image::from_rgb8(3, 2, &[9; 18])
            .unwrap()
            .save_png(&g)
            .unwrap();
        let c = compare_with_golden(&g, &img, &Tolerance::EXACT).unwrap();
        assert_eq!(
            c.status,
            GoldenStatus::SizeMismatch {
                golden: (3, 2),
                actual: (2, 2)
            }
        );
        assert!(
            c.describe().starts_with("size 2x2, golden "),
            "{}",
            c.describe()
        );
        img.save_png(&g).unwrap();
        assert!(compare_with_golden(&g, &img, &Tolerance::EXACT)
            .unwrap()
            .passed());
        std::fs::write(&g, b"not a png").unwrap();
        assert!(compare_with_golden(&g, &img, &Tolerance::EXACT).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
