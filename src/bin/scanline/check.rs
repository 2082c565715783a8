//! `scanline check SCENES_DIR --golden GOLDEN_DIR`: render every scene of a
//! folder and compare each with its golden PNG.
//!
//! ```text
//! SCENES_DIR/*.toml (sorted) ─ workers (--jobs, default: cores) take the
//!   next scene: load, render (1 thread each when several run at once; the
//!   pixels are the same for every thread count), compare with
//!   GOLDEN_DIR/<stem>.png under the suite tolerance + the scene's [check]
//!   ─ results printed in file order as soon as every earlier one is in
//!   ─ total line, REPORT_DIR/index.html
//! ```
//!
//! The suite tolerance is exact (`--max-delta 0`, `--fail-over 0`) unless
//! flags say otherwise; a scene's `[check]` keys (`max_delta`, `fail_over`,
//! `min_cluster`, `max_density`, `density_window`, `max_flip_mean`,
//! `max_flip_p95`) override it, and its `[[check.regions]]` override those
//! inside each region (or ignore it). A passing scene whose `[check]` could
//! be tighter gets a hint. `--bless` writes the render of every failing or
//! missing scene as its golden (never a passing one) and says which it
//! rewrote and which it created. Goldens no scene produces (orphans) are
//! listed and fail the check unless `--allow-orphans`; `--prune` removes
//! them. Exit codes: 0 all pass (or were blessed), 1 some scene fails or
//! orphans remain, 2 a scene cannot be read or rendered, or bad
//! flags/folders. The progress bar is drawn only when stdout is a terminal.
//!
//! The comparing and the page are the library's (`scanline::golden`); this
//! file schedules, prints and decides the exit code.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use scanline::diff::{self, FailOver, Ignore, Image, Tolerance};
use scanline::golden::hints::tighter_tolerances;
use scanline::golden::report::{write_report, ReportPage, ReportScene};
use scanline::golden::shard::{junit_xml, Case, Outcome, Shard};
use scanline::golden::{
    compare_parts_with_golden, scene_parts, scene_tolerance, upkeep, GoldenStatus,
};
use scanline::{Error, Location, Scene};

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Folder of scene files; every `*.toml` in it is a scene.
    scenes: PathBuf,
    /// Folder of golden images, one `<scene file stem>.png` per scene.
    #[arg(long, value_name = "DIR")]
    golden: PathBuf,
    /// Folder to write the HTML report (index.html) into.
    #[arg(long, value_name = "DIR", default_value = "report")]
    report: PathBuf,
    /// Write the renders of failing and missing scenes as their goldens
    /// (passing goldens are never rewritten).
    #[arg(long)]
    bless: bool,
    /// Do not fail on golden images that no scene produces (orphans).
    #[arg(long)]
    allow_orphans: bool,
    /// Remove golden images that no scene produces (orphans).
    #[arg(long)]
    prune: bool,
    /// pixelmatch's matching threshold, a YIQ colour distance in [0, 1].
    #[arg(long, default_value_t = 0.1, value_name = "T")]
    threshold: f64,
    /// Count anti-aliased pixels as different.
    #[arg(long)]
    include_aa: bool,
    /// Levels (of 255, or 65535 at 16 bits) a channel may differ by
    /// (default 0; a scene's `[check] max_delta` overrides).
    #[arg(long, value_name = "LEVELS")]
    max_delta: Option<u16>,
    /// Failing pixels allowed per scene (default 0; a scene's
    /// `[check] fail_over` overrides).
    #[arg(long, value_name = "PIXELS", conflicts_with = "fail_over_percent")]
    fail_over: Option<u64>,
    /// Failing pixels allowed per scene, in percent of its pixels.
    #[arg(long, value_name = "P")]
    fail_over_percent: Option<f64>,
    /// Scenes rendered at once (default: the number of cores).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Run only shard K of N (1-based): the scenes whose file stem's
    /// FNV-1a hash is K − 1 mod N. The N shards together run every scene
    /// once; a scene's shard does not change as others are added.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Write JUnit XML here: one <testcase name="STEM"> per scene run, a
    /// <failure> with the metrics where one failed (written whether or not
    /// scenes fail).
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
}

/// What happened to one scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Status {
    Pass,
    Fail,
    /// Blessed: `true` if a golden was there and was rewritten.
    Blessed(bool),
    Error,
}

impl Status {
    fn label(self) -> &'static str {
        match self {
            Status::Pass => "PASS",
            Status::Fail => "FAIL",
            Status::Blessed(_) => "BLESS",
            Status::Error => "ERROR",
        }
    }
}

/// One scene's result: its line and its part of the report.
struct SceneResult {
    status: Status,
    message: String,
    report: ReportScene,
    /// The golden file (for the bless summary).
    golden: PathBuf,
    /// Seconds it took (load, render, compare).
    seconds: f64,
}

/// Runs the command.
pub fn run(args: CheckArgs) -> Result<ExitCode, Error> {
    let fail_over = match (args.fail_over, args.fail_over_percent) {
        (_, Some(p)) => FailOver::Percent(p),
        (Some(n), None) => FailOver::Pixels(n),
        (None, None) => FailOver::Pixels(0),
    };
    let base = Tolerance::EXACT
        .with_threshold(args.threshold)
        .with_include_aa(args.include_aa)
        .with_max_delta(Some(args.max_delta.unwrap_or(0)))
        .with_fail_over(fail_over);
    base.validate().map_err(crate::diff::flag_error)?;
    let scenes = scene_files(&args.scenes)?;
    if !args.golden.is_dir() && !args.bless {
        return Err(Error::input(
            Location::file(&args.golden),
            "the golden folder does not exist (create it, or run with --bless)",
        ));
    }
    let all_names: Vec<String> = scenes.iter().map(|p| stem(p)).collect();
    let shard = match &args.shard {
        Some(text) => Shard::parse(text)?,
        None => Shard::ALL,
    };
    let scenes: Vec<PathBuf> = scenes
        .into_iter()
        .filter(|p| shard.takes(&stem(p)))
        .collect();
    check_outputs(&args, &scenes)?;
    if shard != Shard::ALL {
        out!(
            "shard {}/{}: {} of {} scenes",
            shard.index,
            shard.count,
            scenes.len(),
            all_names.len()
        );
    }
    let start = Instant::now();
    let results = run_scenes(&scenes, &args, &base);
    if let Some(path) = &args.junit {
        write_junit(path, &args, shard, &results)?;
    }
    let orphans = upkeep::orphans(&args.golden, &all_names)?;
    for o in &orphans {
        if args.prune {
            out!("PRUNE {}  removed (no scene produces it)", o.display());
        } else {
            out!(
                "ORPHAN {}  no scene produces it (remove it with --prune{})",
                o.display(),
                if args.allow_orphans {
                    "; allowed by --allow-orphans"
                } else {
                    ", or pass --allow-orphans"
                }
            );
        }
    }
    if args.prune {
        upkeep::prune(&orphans)?;
    }
    if args.bless {
        out!("{}", bless_summary(&results));
    }

    let count = |f: &dyn Fn(Status) -> bool| results.iter().filter(|r| f(r.status)).count();
    let (passed, failed, blessed, errors) = (
        count(&|s| s == Status::Pass),
        count(&|s| s == Status::Fail),
        count(&|s| matches!(s, Status::Blessed(_))),
        count(&|s| s == Status::Error),
    );
    let mut total = format!("{} scenes: {passed} passed, {failed} failed", results.len());
    if blessed > 0 {
        total.push_str(&format!(", {blessed} blessed"));
    }
    if errors > 0 {
        total.push_str(&format!(", {errors} could not be rendered"));
    }
    if !orphans.is_empty() {
        let what = if args.prune { "pruned" } else { "orphaned" };
        total.push_str(&format!(
            ", {} {what} golden{}",
            orphans.len(),
            if orphans.len() == 1 { "" } else { "s" }
        ));
    }
    total.push_str(&format!(" in {:.2} s", start.elapsed().as_secs_f64()));
    let report: Vec<ReportScene> = results.into_iter().map(|r| r.report).collect();
    let title = format!("scanline check: {}", args.scenes.display());
    let orphan_names: Vec<String> = orphans.iter().map(|o| o.display().to_string()).collect();
    let page = write_report(
        &args.report,
        &ReportPage {
            title: &title,
            summary: &total,
            scenes: &report,
            orphans: &orphan_names,
            orphans_removed: args.prune,
        },
    )?;
    out!("check: {total}; report: {}", page.display());
    let orphans_fail = !orphans.is_empty() && !args.prune && !args.allow_orphans;
    Ok(if errors > 0 {
        ExitCode::from(2)
    } else if failed > 0 || orphans_fail {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// Checks `scenes` on `--jobs` workers, printing each line in file order
/// as soon as every earlier one is in; the results in file order.
fn run_scenes(scenes: &[PathBuf], args: &CheckArgs, base: &Tolerance) -> Vec<SceneResult> {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let jobs = args.jobs.unwrap_or(cores).clamp(1, scenes.len().max(1));
    let names: Vec<String> = scenes.iter().map(|p| stem(p)).collect();
    let width = names.iter().map(|n| n.chars().count()).max().unwrap_or(0);

    let progress = Progress::new(scenes.len() as u64);
    let mut results: Vec<Option<SceneResult>> = (0..scenes.len()).map(|_| None).collect();
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, SceneResult)>();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (next, scenes, names, args, base) = (&next, &scenes, &names, &args, &base);
            s.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= scenes.len() {
                    break;
                }
                let r = check_scene(&scenes[i], &names[i], args, base, jobs > 1);
                if tx.send((i, r)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        let mut printed = 0;
        for (i, r) in rx {
            results[i] = Some(r);
            progress.tick(&names[i]);
            while let Some(Some(r)) = results.get(printed) {
                progress.line(&format!(
                    "{:<5} {:<width$}  {}",
                    r.status.label(),
                    names[printed],
                    r.message
                ));
                printed += 1;
            }
        }
    });
    progress.finish();
    results.into_iter().flatten().collect()
}

/// Every output the command will write, checked before rendering: the
/// report, the goldens `--bless` may write (the shard's scenes') and the
/// JUnit file.
fn check_outputs(args: &CheckArgs, scenes: &[PathBuf]) -> Result<(), Error> {
    let mut outputs = vec![scanline::Output::folder(
        &args.report,
        "--report",
        vec!["index.html".into()],
    )];
    if args.bless {
        let goldens = scenes.iter().map(|p| format!("{}.png", stem(p))).collect();
        outputs.push(scanline::Output::folder(&args.golden, "--golden", goldens));
    }
    if let Some(junit) = &args.junit {
        // Its folder is created if needed (CI writes junit/shard-K.xml).
        let name = junit.file_name().map(|n| n.to_string_lossy().into_owned());
        let dir = junit.parent().filter(|d| !d.as_os_str().is_empty());
        match (dir, name) {
            (Some(dir), Some(name)) => {
                outputs.push(scanline::Output::folder(dir, "--junit", vec![name]));
            }
            _ => outputs.push(scanline::Output::file(junit, "--junit")),
        }
    }
    scanline::check_outputs(&outputs)
}

/// The shard's results as JUnit XML at `path` (module
/// `scanline::golden::shard`).
fn write_junit(
    path: &Path,
    args: &CheckArgs,
    shard: Shard,
    results: &[SceneResult],
) -> Result<(), Error> {
    let cases: Vec<Case> = results
        .iter()
        .map(|r| Case {
            name: r.report.name.clone(),
            seconds: r.seconds,
            outcome: match r.status {
                Status::Pass | Status::Blessed(_) => Outcome::Passed,
                Status::Fail => Outcome::Failed(r.message.clone()),
                Status::Error => Outcome::Error(r.message.clone()),
            },
            output: r.message.clone(),
        })
        .collect();
    let suite = format!(
        "scanline check {} (shard {}/{})",
        args.scenes.display(),
        shard.index,
        shard.count
    );
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    scanline::write_atomic(path, junit_xml(&suite, &cases).as_bytes())
}

/// `bless: rewrote a.png, b.png; created c.png; 3 passing goldens left as
/// they were`.
fn bless_summary(results: &[SceneResult]) -> String {
    let files = |f: &dyn Fn(Status) -> bool| -> Vec<String> {
        results
            .iter()
            .filter(|r| f(r.status))
            .map(|r| r.golden.display().to_string())
            .collect()
    };
    let rewrote = files(&|s| s == Status::Blessed(true));
    let created = files(&|s| s == Status::Blessed(false));
    let kept = results.iter().filter(|r| r.status == Status::Pass).count();
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    format!(
        "bless: rewrote {}; created {}; {kept} passing golden{} left as {}",
        list(&rewrote),
        list(&created),
        if kept == 1 { "" } else { "s" },
        if kept == 1 { "it was" } else { "they were" }
    )
}

/// Every `*.toml` in the folder, sorted by file name.
pub fn scene_files(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let entries = std::fs::read_dir(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Error::input(
            Location::file(dir),
            "no scene files (*.toml) in this folder",
        ));
    }
    Ok(files)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Loads, renders and compares one scene (and blesses it if asked).
fn check_scene(
    path: &Path,
    name: &str,
    args: &CheckArgs,
    base: &Tolerance,
    single_thread: bool,
) -> SceneResult {
    let t0 = Instant::now();
    let golden_path = args.golden.join(format!("{name}.png"));
    let result = |status: Status, message: String, report: ReportScene| SceneResult {
        seconds: t0.elapsed().as_secs_f64(),
        status,
        report: ReportScene {
            name: name.to_string(),
            passed: matches!(status, Status::Pass | Status::Blessed(_)),
            message: message.clone(),
            ..report
        },
        message,
        golden: golden_path.clone(),
    };
    let error = |message: String| result(Status::Error, message, ReportScene::default());
    let mut scene = match Scene::from_file(path) {
        Ok(s) => s,
        Err(e) => return error(e.to_string()),
    };
    if single_thread {
        scene.render.threads = 1;
    }
    let frame = match scanline::render(&scene) {
        Ok(f) => f,
        Err(e) => return error(format!("{}: {e}", path.display())),
    };
    let actual = Image::from(&frame);
    let tolerance = scene_tolerance(*base, &scene.check);
    let parts = scene_parts(&tolerance, &scene.check);
    let checked = match compare_parts_with_golden(&golden_path, &actual, &tolerance, &parts) {
        Ok(c) => c,
        // A bad input of the scene's own (a region's mask) is an error; a
        // golden that cannot be read (corrupt, or declaring a size beyond
        // the bound) fails that scene, and the suite goes on.
        Err(e) if golden_path.exists() && is_scene_input(&e, &golden_path) => {
            return error(format!("{}: {e}", path.display()))
        }
        Err(e) => {
            return bless_or_fail(
                args,
                &golden_path,
                &actual,
                None,
                format!("cannot read the golden: {e}"),
                result,
            )
        }
    };
    if checked.passed() {
        let hints = tighter_tolerances(&checked, &scene.check);
        let mut message = checked.describe();
        if !hints.is_empty() {
            message.push_str(&format!(
                " — hint: would still pass with {}",
                hints.join(", ")
            ));
        }
        let report = ReportScene {
            hints,
            ..ReportScene::default()
        };
        return result(Status::Pass, message, report);
    }
    let mut message = checked.describe();
    let failures = checked.failures();
    if !failures.is_empty() {
        message.push_str(&format!(" — {}", failures.join("; ")));
    }
    if matches!(checked.status, GoldenStatus::Missing) && !args.bless {
        message.push_str(" (run with --bless to create it)");
    }
    let diff_png = match (&checked.golden, &checked.status) {
        (Some(g), GoldenStatus::Compared(_)) => {
            diff::parts_diff_image(g, &actual, &tolerance, &parts, &Ignore::NONE)
                .ok()
                .and_then(|d| Image::from(&d).encode_png().ok())
        }
        _ => None,
    };
    let golden = checked.golden.clone();
    bless_or_fail(
        args,
        &golden_path,
        &actual,
        Some((golden, diff_png)),
        message,
        result,
    )
}

/// Whether `e` is a bad input of the scene (not of its golden image).
fn is_scene_input(e: &Error, golden: &Path) -> bool {
    match e {
        Error::Input { location, .. } => location.path.as_deref() != Some(golden),
        _ => false,
    }
}

/// A scene that did not pass: blessed (its golden written) with
/// `--bless`, else failed with its images for the report.
fn bless_or_fail(
    args: &CheckArgs,
    golden_path: &Path,
    actual: &Image,
    images: Option<(Option<Image>, Option<Vec<u8>>)>,
    message: String,
    result: impl Fn(Status, String, ReportScene) -> SceneResult,
) -> SceneResult {
    if args.bless {
        let existed = golden_path.exists();
        let written = std::fs::create_dir_all(&args.golden)
            .map_err(|source| Error::Io {
                path: args.golden.clone(),
                source,
            })
            .and_then(|()| actual.save_png(golden_path));
        return match written {
            Ok(()) => {
                let verb = if existed { "rewrote" } else { "created" };
                let message = format!("{verb} {} (was: {message})", golden_path.display());
                result(Status::Blessed(existed), message, ReportScene::default())
            }
            Err(e) => result(
                Status::Error,
                format!("cannot bless: {e}"),
                ReportScene::default(),
            ),
        };
    }
    let (golden, diff) = images.unwrap_or((None, None));
    let png = |img: &Image| img.encode_png().ok();
    let report = ReportScene {
        expected: golden.as_ref().and_then(png),
        actual: png(actual),
        diff,
        ..ReportScene::default()
    };
    result(Status::Fail, message, report)
}

/// The progress bar on a terminal; plain lines otherwise.
struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    fn new(len: u64) -> Self {
        if !std::io::stdout().is_terminal() {
            return Progress { bar: None };
        }
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stdout());
        if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len} scenes  {msg}") {
            bar.set_style(style);
        }
        Progress { bar: Some(bar) }
    }

    /// One more scene done.
    fn tick(&self, name: &str) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
            bar.set_message(name.to_string());
        }
    }

    /// A line above the bar (or just a line).
    fn line(&self, text: &str) {
        match &self.bar {
            Some(bar) => bar.println(text),
            None => out!("{text}"),
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
