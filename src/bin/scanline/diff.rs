//! `scanline diff A.png B.png`: compare two images, print the metrics,
//! exit 0 within tolerance, 1 different, 2 bad input.
//!
//! A is the expected image (FLIP's reference), B the actual one. Every
//! number printed has its unit: levels (of 255, or 65535 at 16 bits),
//! pixels, percent, dB, or FLIP units in [0, 1].
//!
//! A thin shell over `scanline::diff`: flags become a `Tolerance` and an
//! `Ignore`, the library measures and judges, this prints. The report goes
//! to stdout (with `--json`, one JSON object and nothing else; the failing
//! verdict then also goes to stderr as one line). Errors are one line on
//! stderr (printed by `main`).

use std::path::PathBuf;
use std::process::ExitCode;

use scanline::diff::{
    self, DensityLimit, FailOver, Ignore, Image, Mask, Region, Tolerance, DEFAULT_PPD,
};
use scanline::{Error, Location};

#[derive(clap::Args, Debug)]
pub struct DiffArgs {
    /// The expected image, FLIP's reference (PNG: 8- or 16-bit, grey, RGB or RGBA).
    a: PathBuf,
    /// The actual image, FLIP's test image (PNG), the same size as A.
    b: PathBuf,
    /// pixelmatch's matching threshold, a YIQ colour distance in [0, 1]
    /// (fraction of the largest); smaller is more sensitive.
    #[arg(long, default_value_t = 0.1, value_name = "T")]
    threshold: f64,
    /// Count anti-aliased pixels as different (pixelmatch's includeAA).
    #[arg(long)]
    include_aa: bool,
    /// Fail only when more than PIXELS pixels fail (default 0; no limit when
    /// only --max-density or a FLIP limit is given).
    #[arg(long, value_name = "PIXELS", conflicts_with = "fail_over_percent")]
    fail_over: Option<u64>,
    /// Fail only when more than P percent of the compared pixels fail.
    #[arg(long, value_name = "P")]
    fail_over_percent: Option<f64>,
    /// A pixel also fails when a channel differs by more than LEVELS
    /// (levels of 255, or of 65535 for 16-bit images).
    #[arg(long, value_name = "LEVELS")]
    max_delta: Option<u16>,
    /// A failing pixel counts only in an 8-connected cluster of at least N
    /// failing pixels (N in pixels, ≥ 1): scattered speckle passes.
    #[arg(long, value_name = "N")]
    min_cluster: Option<u32>,
    /// Fail when some WxW window has more than P percent (of its pixels)
    /// failing, whatever the total.
    #[arg(long, value_name = "P")]
    max_density: Option<f64>,
    /// The --max-density window's side in pixels.
    #[arg(long, value_name = "W", requires = "max_density", default_value_t = DensityLimit::DEFAULT_WINDOW)]
    window: u32,
    /// Compute FLIP (LDR): mean, 95th percentile and max, in FLIP units in [0, 1].
    #[arg(long)]
    flip: bool,
    /// FLIP's viewing condition in pixels per degree of visual angle
    /// (default: the reference implementation's, 3840·π/180 ≈ 67.02).
    #[arg(long, value_name = "P")]
    ppd: Option<f64>,
    /// Write the FLIP error map as a PNG (magma colour map; implies --flip).
    #[arg(long, value_name = "PNG")]
    flip_out: Option<PathBuf>,
    /// Fail when the mean FLIP error exceeds X (FLIP units in [0, 1]; implies --flip).
    #[arg(long, value_name = "X")]
    max_flip_mean: Option<f64>,
    /// Fail when the 95th percentile of the FLIP error exceeds X (FLIP units
    /// in [0, 1]; implies --flip).
    #[arg(long, value_name = "X")]
    max_flip_p95: Option<f64>,
    /// Write a diff image: A in faded grey, failing pixels red (pink when a
    /// --min-cluster excuses them), anti-aliasing yellow, ignored pixels
    /// tinted blue.
    #[arg(long, value_name = "PNG")]
    out: Option<PathBuf>,
    /// Make --out a heat map of the per-pixel difference (levels) with a colour bar.
    #[arg(long, requires = "out")]
    heatmap: bool,
    /// Ignore a region, in pixels from the top left (repeatable).
    #[arg(long, value_name = "X,Y,W,H")]
    ignore: Vec<Region>,
    /// Compare only where this PNG is not black (or transparent).
    #[arg(long, value_name = "PNG")]
    mask: Option<PathBuf>,
    /// Print every metric (with a "units" object), the tolerance, the rules
    /// and the verdict as one JSON object.
    #[arg(long)]
    json: bool,
    /// Skip SSIM (the slowest metric but FLIP).
    #[arg(long)]
    no_ssim: bool,
}

/// The tolerance the flags describe.
fn tolerance(args: &DiffArgs) -> Tolerance {
    let judged_otherwise =
        args.max_density.is_some() || args.max_flip_mean.is_some() || args.max_flip_p95.is_some();
    let fail_over = match (args.fail_over, args.fail_over_percent) {
        (_, Some(p)) => FailOver::Percent(p),
        (Some(n), None) => FailOver::Pixels(n),
        (None, None) if judged_otherwise => FailOver::UNLIMITED,
        (None, None) => FailOver::Pixels(0),
    };
    Tolerance::DEFAULT
        .with_threshold(args.threshold)
        .with_include_aa(args.include_aa)
        .with_max_delta(args.max_delta)
        .with_fail_over(fail_over)
        .with_min_cluster(args.min_cluster)
        .with_max_density(args.max_density.map(|percent| DensityLimit {
            percent,
            window: args.window,
        }))
        .with_max_flip_mean(args.max_flip_mean)
        .with_max_flip_p95(args.max_flip_p95)
        .with_flip_ppd(args.ppd.unwrap_or(DEFAULT_PPD))
}

/// Runs the command.
pub fn run(args: DiffArgs) -> Result<ExitCode, Error> {
    let tolerance = tolerance(&args);
    tolerance.validate().map_err(flag_error)?;
    if let Some(out) = &args.out {
        scanline::check_outputs(&[scanline::Output::file(out, "--out")])?;
    }
    let a = Image::load_png(&args.a)?;
    let b = Image::load_png(&args.b)?;
    if a.dimensions() != b.dimensions() {
        return Err(Error::input(
            Location::file(&args.b),
            format!(
                "the images differ in size: {} is {}x{}, {} is {}x{}",
                args.a.display(),
                a.width(),
                a.height(),
                args.b.display(),
                b.width(),
                b.height()
            ),
        ));
    }
    let mask = match &args.mask {
        Some(path) => {
            let m = Mask::load(path)?;
            if m.dimensions() != a.dimensions() {
                let (w, h) = m.dimensions();
                return Err(Error::input(
                    Location::file(path),
                    format!(
                        "the mask is {w}x{h}, the images are {}x{}",
                        a.width(),
                        a.height()
                    ),
                ));
            }
            Some(m)
        }
        None => None,
    };
    let ignore = Ignore {
        regions: args.ignore.clone(),
        mask,
    };
    let mut metrics = diff::metrics(&a, &b, &tolerance, &ignore).map_err(flag_error)?;
    if !args.no_ssim {
        metrics.ssim = Some(diff::ssim(&a, &b, &ignore)?);
    }
    if args.flip || args.flip_out.is_some() || tolerance.needs_flip() {
        let map = diff::flip(&a, &b, tolerance.flip_ppd, &ignore).map_err(flag_error)?;
        if let Some(out) = &args.flip_out {
            scanline::save_rgb8_png(&diff::magma_image(map.width, map.height, &map.values), out)?;
        }
        metrics.flip = Some(map.stats);
    }
    let comparison = diff::Comparison::new(metrics, tolerance);
    if let Some(out) = &args.out {
        let image = if args.heatmap {
            diff::heatmap_image(&a, &b, &ignore)?
        } else {
            diff::diff_image(&a, &b, &tolerance, &ignore)?
        };
        scanline::save_rgb8_png(&image, out)?;
    }
    let (pa, pb) = (args.a.display().to_string(), args.b.display().to_string());
    if args.json {
        out!("{}", comparison.to_json(Some([&pa, &pb])));
        if !comparison.passed {
            eprintln!("{}", comparison.verdict());
        }
    } else {
        out!("{pa} vs {pb}");
        out!("{}", comparison.report());
    }
    Ok(if comparison.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// A library error about a value that came from a flag, named as the flag.
pub fn flag_error(e: Error) -> Error {
    match e {
        Error::Input { location, message } => {
            let flag = match location.field.as_deref() {
                Some("threshold") => "--threshold".to_string(),
                Some("fail_over_percent") => "--fail-over-percent".to_string(),
                Some("ignore") => "--ignore".to_string(),
                Some("min_cluster") => "--min-cluster".to_string(),
                Some("max_density") => "--max-density".to_string(),
                Some("density_window") => "--window".to_string(),
                Some("max_flip_mean") => "--max-flip-mean".to_string(),
                Some("max_flip_p95") => "--max-flip-p95".to_string(),
                Some("ppd") => "--ppd".to_string(),
                Some(other) => other.to_string(),
                None => return Error::Input { location, message },
            };
            Error::input(Location::default().field(flag), message)
        }
        other => other,
    }
}
