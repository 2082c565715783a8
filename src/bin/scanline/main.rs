//! The `scanline` command: a thin shell over the library.
//!
//! Exit codes: 0 success, 1 a check or diff failed, 2 bad input (scene,
//! OBJ, flags, files). Every error is one line on stderr; for scene files
//! it is `FILE:LINE:COLUMN: FIELD: message`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod huge_pages;

/// Large buffers on huge pages (module `huge_pages`).
#[global_allocator]
static ALLOCATOR: huge_pages::HugePages = huge_pages::HugePages;

/// `println!` for the commands' standard output, without its panic: a
/// closed pipe (`| head`) ends the output quietly, any other write error
/// (a full disk) is reported once, in one line, with exit 2.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::stdout_line(format_args!($($arg)*))
    };
}

mod check;
mod compare;
mod diff;
mod display;
mod explain;
mod lut;
mod overlay;
mod plan;
mod render;
mod study;

#[derive(Parser, Debug)]
#[command(
    name = "scanline",
    version,
    about = "A deterministic software scanline rasterizer"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// PNG compression of every PNG the command writes: fast (the
    /// default), default or best. Only the files' size and the time to
    /// write them change, never a pixel.
    #[arg(long, global = true, value_enum, default_value_t = PngLevel::Fast)]
    png_compression: PngLevel,
}

/// `--png-compression`.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum PngLevel {
    Fast,
    Default,
    Best,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene (or the built-in default scene) to a PNG, or every
    /// scene of a folder (--out-dir).
    Render(render::RenderArgs),
    /// Show what a render of the scene runs and leaves out, and why: each
    /// pass and term (camera raster, shadow passes, specular, attenuation,
    /// transparency, supersampling, display, overlays…); --json for JSON.
    Plan(plan::PlanArgs),
    /// Compare two PNG images: pixelmatch-compatible count, max delta,
    /// MAE, RMSE, PSNR, SSIM, FLIP; exit 0 within tolerance, 1 different.
    Diff(diff::DiffArgs),
    /// Render every scene of a folder and compare each with its golden
    /// PNG; writes an HTML report; exit 1 if any fails.
    Check(check::CheckArgs),
    /// Show a display's video lookup table: a figure of the monitor
    /// response, correction curve and level staircase (PNG), or the table.
    Lut(lut::LutArgs),
    /// Render variants of one scene side by side on a contact sheet:
    /// --shading flat,gouraud,phong or --vary KEY=V1,V2,... (any scene key).
    Compare(compare::CompareArgs),
    /// Illustrate an algorithm step by step as a GIF or PNG frames: the
    /// scanline fill of one polygon, or a light's shadow pass.
    Explain(explain::ExplainArgs),
    /// Error against run time: render every combination of --vary
    /// KEY=V1,V2,... (plus segments), time each and measure it against the
    /// exact reference; writes study.csv, study.md and study.png.
    Study(study::StudyArgs),
}

/// The first error writing standard output other than a closed pipe.
static STDOUT_ERROR: std::sync::OnceLock<String> = std::sync::OnceLock::new();

/// Writes one line to standard output (see `out!`).
fn stdout_line(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let written = stdout
        .write_fmt(args)
        .and_then(|()| stdout.write_all(b"\n"))
        .and_then(|()| stdout.flush());
    if let Err(e) = written {
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            let _ = STDOUT_ERROR.set(e.to_string());
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            eprintln!("{}", one_line(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    scanline::set_png_compression(match cli.png_compression {
        PngLevel::Fast => scanline::PngCompression::Fast,
        PngLevel::Default => scanline::PngCompression::Default,
        PngLevel::Best => scanline::PngCompression::Best,
    });
    let result = match cli.command {
        Command::Render(args) => render::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Diff(args) => diff::run(args),
        Command::Check(args) => check::run(args),
        Command::Lut(args) => lut::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Explain(args) => explain::run(args),
        Command::Study(args) => study::run(args),
    };
    if let (Ok(_), Some(e)) = (&result, STDOUT_ERROR.get()) {
        eprintln!("standard output: {e}");
        return ExitCode::from(2);
    }
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{e}");
            // 2 for bad input; an internal error is a bug, not a failed check,
            // but it is not a success either: 70 (EX_SOFTWARE).
            ExitCode::from(if e.is_input() { 2 } else { 70 })
        }
    }
}

/// clap's message in one line: the error line and the indented lines that
/// complete it (such as the names of missing arguments), without the usage.
fn one_line(text: &str) -> String {
    let mut lines = text.lines().skip_while(|l| l.trim().is_empty());
    let mut out = lines
        .next()
        .unwrap_or("invalid arguments")
        .trim()
        .to_string();
    for l in lines {
        if l.trim().is_empty() || !l.starts_with(' ') {
            break;
        }
        out.push(' ');
        out.push_str(l.trim());
    }
    out
}
