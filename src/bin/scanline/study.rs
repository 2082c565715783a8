//! `scanline study`: error against run time over the cross product of a
//! few varied keys (the library's `scanline::study`); writes study.csv,
//! study.md and study.png, and with `--target-error` names the fastest
//! setting within that error.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use scanline::compare::Vary;
use scanline::study::{self, Against, Options, Samples, Source};
use scanline::{Error, Location};

#[derive(clap::Args, Debug)]
pub struct StudyArgs {
    /// The scene file (TOML). Without it, the built-in default scene.
    scene: Option<PathBuf>,
    /// A key and its values: KEY=V1,V2,… with KEY as for `compare --vary`
    /// (shading, supersample, shadow_map, pcf, lights[0].shadow_bias, …)
    /// or `segments` (every sphere, torus and cylinder: segments = N,
    /// rings = N/2). Repeat for more keys; every combination is rendered,
    /// the first --vary outermost.
    #[arg(long, value_name = "KEY=V1,V2,...", required = true)]
    vary: Vec<String>,
    /// The folder for study.csv, study.md and study.png.
    #[arg(long, value_name = "DIR", default_value = "study")]
    out: PathBuf,
    /// Timed runs per setting; the median is reported.
    #[arg(long, value_name = "N", default_value_t = 5)]
    runs: usize,
    /// What to measure against: `exact` (the exact reference, default) or
    /// a rasterizer variant KEY=VALUE (repeat for more keys), such as
    /// shadow_map=8192.
    #[arg(long, value_name = "exact|KEY=VALUE")]
    reference: Vec<String>,
    /// Samples per pixel side of the exact reference, 1..=16 (default 8),
    /// or `same`: each setting's own supersample.
    #[arg(long, value_name = "N|same")]
    exact_samples: Option<String>,
    /// Print the fastest setting whose RMSE is at most E levels as
    /// `KEY=V …` on stdout; exit 1 if none is.
    #[arg(long, value_name = "E")]
    target_error: Option<f64>,
}

fn bad(field: &str, message: impl Into<String>) -> Error {
    Error::input(Location::default().field(field), message)
}

/// `--exact-samples`.
fn samples(arg: Option<&str>) -> Result<Samples, Error> {
    match arg {
        None => Ok(Samples::DEFAULT),
        Some("same") => Ok(Samples::PerSetting),
        Some(n) => n
            .parse()
            .map(Samples::Fixed)
            .map_err(|_| bad("--exact-samples", format!("expected N or same, got {n:?}"))),
    }
}

/// `--reference`: exact, or a variant of the scene.
fn against(args: &StudyArgs, source: &Source<'_>) -> Result<Against, Error> {
    let exact = args.reference.iter().any(|r| r == "exact");
    if args.reference.is_empty() || exact && args.reference.len() == 1 {
        return Ok(Against::Exact(samples(args.exact_samples.as_deref())?));
    }
    if exact {
        return Err(bad(
            "--reference",
            "give either exact or KEY=VALUE, not both",
        ));
    }
    if args.exact_samples.is_some() {
        return Err(bad(
            "--exact-samples",
            "only for the exact reference, not with --reference KEY=VALUE",
        ));
    }
    let keys = args
        .reference
        .iter()
        .map(|r| Vary::parse(r, "--reference"))
        .collect::<Result<Vec<_>, _>>()?;
    let scene = study::variant(source, &keys, "--reference")?;
    Ok(Against::Variant {
        scene: Box::new(scene),
        label: args.reference.join(" "),
    })
}

/// The progress bar, on a terminal's stderr.
fn progress_bar() -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len}  {elapsed}  {msg}") {
        bar.set_style(style);
    }
    Some(bar)
}

/// Runs the command.
pub fn run(args: StudyArgs) -> Result<ExitCode, Error> {
    let vary = args
        .vary
        .iter()
        .map(|v| Vary::parse(v, "--vary"))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(e) = args.target_error {
        if !(e.is_finite() && e >= 0.0) {
            return Err(bad(
                "--target-error",
                format!("must be a number ≥ 0, got {e}"),
            ));
        }
    }
    scanline::check_outputs(&[scanline::Output::folder(
        &args.out,
        "--out",
        ["study.csv", "study.md", "study.png"]
            .map(String::from)
            .to_vec(),
    )])?;
    let (text, base) = match &args.scene {
        Some(path) => {
            let text = scanline::Scene::read_text(path)?;
            let base = path
                .parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
            (text, base)
        }
        None => (
            scanline::scene::DEFAULT_SCENE_TOML.to_string(),
            PathBuf::from("."),
        ),
    };
    let source = Source {
        text: &text,
        base_dir: &base,
        label: args.scene.as_deref(),
    };
    let settings = study::settings(&source, &vary, "--vary")?;
    let options = Options {
        runs: args.runs,
        against: against(&args, &source)?,
    };
    let keys: Vec<String> = vary.iter().map(|v| v.key.clone()).collect();
    let bar = progress_bar();
    let result = study::run(&settings, &keys, &options, &mut |p| {
        if let Some(bar) = &bar {
            bar.set_length(p.total as u64);
            bar.set_position(p.done as u64);
            bar.set_message(p.what.to_string());
        }
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let result = result?;
    let title = args.scene.as_ref().and_then(|p| p.file_name()).map_or_else(
        || "default scene".to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    result.save(&args.out, &title)?;
    match args.target_error {
        Some(e) => Ok(match result.fastest_within(e) {
            Some(i) => {
                out!("{}", result.setting(i));
                ExitCode::SUCCESS
            }
            None => {
                let best = result
                    .rows
                    .iter()
                    .map(|r| r.error.rmse)
                    .fold(f64::INFINITY, f64::min);
                eprintln!(
                    "no setting has an RMSE of at most {e} levels (the smallest is {best:.4})"
                );
                ExitCode::from(1)
            }
        }),
        None => {
            summary(&result, &args.out);
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The Pareto-optimal settings, fastest first, and where the files are.
fn summary(s: &scanline::study::Study, out: &Path) {
    let pareto = s.pareto();
    out!(
        "{} settings against the reference: {}; the Pareto front (time ms, RMSE in levels):",
        s.rows.len(),
        s.reference
    );
    for i in s.by_time().into_iter().filter(|&i| pareto[i]) {
        let r = &s.rows[i];
        out!(
            "  {:>10.2}  {:>8.4}  {}",
            r.time_ms,
            r.error.rmse,
            s.setting(i)
        );
    }
    for f in ["study.csv", "study.md", "study.png"] {
        out!("wrote {}", out.join(f).display());
    }
}
