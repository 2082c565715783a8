//! The `scanline` command: a thin shell over the library.
//!
//! Exit codes: 0 success, 1 a check or diff failed, 2 bad input (scene,
//! OBJ, flags, files). Every error is one line on stderr; for scene files
//! it is `FILE:LINE:COLUMN: FIELD: message`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use scanline::{Error, Interpolation, Scene, Shading};

#[derive(Parser, Debug)]
#[command(
    name = "scanline",
    version,
    about = "A deterministic software scanline rasterizer"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene (or the built-in default scene) to a PNG.
    Render(RenderArgs),
}

#[derive(clap::Args, Debug)]
struct RenderArgs {
    /// The scene file (TOML). Without it, the built-in default scene.
    scene: Option<PathBuf>,
    /// Output PNG.
    #[arg(short, long)]
    output: PathBuf,
    /// Override the image width.
    #[arg(long)]
    width: Option<u32>,
    /// Override the image height.
    #[arg(long)]
    height: Option<u32>,
    /// Override the shading method.
    #[arg(long, value_enum)]
    shading: Option<ShadingArg>,
    /// Override the interpolation mode.
    #[arg(long, value_enum)]
    interpolation: Option<InterpolationArg>,
    /// Worker threads (0 = all cores). The output is identical for every value.
    #[arg(long)]
    threads: Option<usize>,
    /// Print triangle counts and stage timings to stderr.
    #[arg(long)]
    stats: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum InterpolationArg {
    Perspective,
    Screen,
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
    let result = match cli.command {
        Command::Render(args) => render(args),
    };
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

fn render(args: RenderArgs) -> Result<ExitCode, Error> {
    let mut scene = match &args.scene {
        Some(path) => Scene::from_file(path)?,
        None => Scene::default_scene(),
    };
    if let Some(w) = args.width {
        scene.image.width = w;
    }
    if let Some(h) = args.height {
        scene.image.height = h;
    }
    if let Some(s) = args.shading {
        scene.render.shading = match s {
            ShadingArg::Flat => Shading::Flat,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
        };
    }
    if let Some(i) = args.interpolation {
        scene.render.interpolation = match i {
            InterpolationArg::Perspective => Interpolation::Perspective,
            InterpolationArg::Screen => Interpolation::Screen,
        };
    }
    if let Some(t) = args.threads {
        scene.render.threads = t;
    }
    let frame = scanline::render(&scene)?;
    frame.save_png(&args.output)?;
    if args.stats {
        let s = &frame.stats;
        eprintln!(
            "{} triangles, {} fragments, {} threads: prepare {:.2} ms, vertex {:.2} ms, raster {:.2} ms",
            s.triangles, s.fragments, s.threads, s.prepare_ms, s.vertex_ms, s.raster_ms
        );
    }
    Ok(ExitCode::SUCCESS)
}
