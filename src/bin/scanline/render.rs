//! `scanline render`: scene file (or the default scene) → PNG.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use scanline::{Error, Interpolation, Scene, Shading};

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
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
pub enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum InterpolationArg {
    Perspective,
    Screen,
}

/// Runs the command.
pub fn run(args: RenderArgs) -> Result<ExitCode, Error> {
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
