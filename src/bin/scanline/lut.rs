//! `scanline lut`: the video lookup table of a display, as a figure (PNG)
//! or as a table (text or CSV).
//!
//! The display comes from a scene's `[display]` (if a scene is given) with
//! the flags on top, or from the flags alone. The figure needs `-o`; the
//! table and the CSV go to `-o` if given, else to standard output.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use scanline::display::{lut_csv, lut_table, Display, DisplaySettings};
use scanline::plot::{lut_figure, FigureOptions};
use scanline::{Error, Location, Scene};

use crate::display::CurveFlags;

#[derive(clap::Args, Debug)]
pub struct LutArgs {
    /// A scene file whose [display] to start from; the flags override it.
    scene: Option<PathBuf>,
    #[command(flatten)]
    curve: CurveFlags,
    /// What to write: the figure of the curves, the table, or CSV.
    #[arg(long, value_enum, default_value_t = LutFormat::Png)]
    format: LutFormat,
    /// Output file. Required for --format png; the table and CSV go to
    /// standard output without it.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Figure width in pixels (--format png).
    #[arg(long)]
    width: Option<u32>,
    /// Figure height in pixels (--format png).
    #[arg(long)]
    height: Option<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LutFormat {
    /// A figure: monitor response, correction curve, level staircase.
    Png,
    /// An aligned text table: level, intensity, voltage, stored value.
    Table,
    /// The same as CSV.
    Csv,
}

fn usage(flag: &str, message: &str) -> Error {
    Error::input(Location::default().field(flag), message)
}

/// Runs the command.
pub fn run(args: LutArgs) -> Result<ExitCode, Error> {
    let mut settings = match &args.scene {
        Some(path) => Scene::from_file(path)?.display,
        None => DisplaySettings::default(),
    };
    args.curve.apply_checked(&mut settings)?;
    let display = Display::new(&settings)?;
    if let Some(out) = &args.output {
        scanline::check_outputs(&[scanline::Output::file(out, "--output")])?;
    }
    match args.format {
        LutFormat::Png => {
            let Some(out) = &args.output else {
                return Err(usage(
                    "--output",
                    "the figure needs an output file (-o FILE.png), or use --format table",
                ));
            };
            let mut options = FigureOptions::default();
            if let Some(w) = args.width {
                options.width = w;
            }
            if let Some(h) = args.height {
                options.height = h;
            }
            let figure = lut_figure(&display, &options).map_err(|e| match e {
                Error::Input { location, message } => {
                    let flag = location.field.map(|f| format!("--{f}"));
                    Error::input(
                        Location {
                            field: flag,
                            ..Location::default()
                        },
                        message,
                    )
                }
                other => other,
            })?;
            scanline::save_rgb8_png(&figure, out)?;
        }
        LutFormat::Table | LutFormat::Csv => {
            if args.width.is_some() || args.height.is_some() {
                let flag = if args.width.is_some() {
                    "--width"
                } else {
                    "--height"
                };
                return Err(usage(flag, "only used with --format png"));
            }
            let text = if args.format == LutFormat::Table {
                lut_table(&display)
            } else {
                lut_csv(&display)
            };
            match &args.output {
                Some(out) => scanline::write_atomic(out, text.as_bytes())?,
                None => out!("{}", text.strip_suffix('\n').unwrap_or(&text)),
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
