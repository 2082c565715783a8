//! `scanline explain`: the classic algorithms step by step, as a GIF or
//! a folder of PNG frames.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use scanline::explain::{
    encode_gif, explain_shadows, explain_triangle, frame_name, write_frames, ShadowProbe,
};
use scanline::{Error, Location, Output, Scene};

use crate::render::{InterpolationArg, ShadingArg};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Stage {
    /// The scanline fill of one polygon (--object, --triangle).
    Fill,
    /// A light's depth pass and how one camera pixel looks it up
    /// (--light, --pixel).
    Shadows,
}

#[derive(clap::Args, Debug)]
pub struct ExplainArgs {
    /// The scene file (TOML). Without it, the built-in default scene.
    scene: Option<PathBuf>,
    /// What to explain.
    #[arg(long, value_enum, default_value_t = Stage::Fill)]
    stage: Stage,
    /// The object, 0-based in [[objects]] order (--stage fill).
    #[arg(long)]
    object: Option<usize>,
    /// The triangle, 0-based in the documented order of the object's
    /// triangles after tessellation (scanline::scene::primitives; adaptive
    /// primitives, terrains and polygons: scanline::tessellate) (--stage
    /// fill).
    #[arg(long)]
    triangle: Option<usize>,
    /// The shadow-casting light, 0-based in [[lights]] (--stage shadows;
    /// default the first that casts shadows).
    #[arg(long)]
    light: Option<usize>,
    /// The camera pixel X,Y to look up (--stage shadows; default one on a
    /// shadow's edge).
    #[arg(long, value_name = "X,Y")]
    pixel: Option<String>,
    /// Override the shading method.
    #[arg(long, value_enum)]
    shading: Option<ShadingArg>,
    /// Override the interpolation mode.
    #[arg(long, value_enum)]
    interpolation: Option<InterpolationArg>,
    /// Write the animation as a GIF.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Write the frames as frame-000.png, frame-001.png, … into this folder.
    #[arg(long, value_name = "DIR")]
    frames: Option<PathBuf>,
}

fn usage(flag: &str, message: impl Into<String>) -> Error {
    Error::input(Location::default().field(flag), message)
}

/// Runs the command.
pub fn run(args: ExplainArgs) -> Result<ExitCode, Error> {
    if args.output.is_none() && args.frames.is_none() {
        return Err(usage("--output", "give -o FILE.gif, --frames DIR, or both"));
    }
    let (mut scene, name) = match &args.scene {
        Some(path) => (
            crate::render::load_scene(path)?,
            path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            ),
        ),
        None => (Scene::default_scene(), "default scene".to_string()),
    };
    let mut outputs = Vec::new();
    if let Some(path) = &args.output {
        outputs.push(Output::file(path, "--output"));
    }
    if let Some(dir) = &args.frames {
        outputs.push(Output::folder(dir, "--frames", Vec::new()));
    }
    scanline::check_outputs(&outputs)?;
    if let Some(s) = args.shading {
        scene.render.shading = s.into();
    }
    if let Some(i) = args.interpolation {
        scene.render.interpolation = i.into();
    }
    let ex = match args.stage {
        Stage::Fill => {
            let object = args.object.ok_or_else(|| {
                usage("--object", "--stage fill needs --object N and --triangle M")
            })?;
            let triangle = args.triangle.ok_or_else(|| {
                usage(
                    "--triangle",
                    "--stage fill needs --object N and --triangle M",
                )
            })?;
            explain_triangle(&scene, object, triangle, &name)?
        }
        Stage::Shadows => {
            let pixel = match &args.pixel {
                None => None,
                Some(p) => {
                    let parse = || -> Option<(u32, u32)> {
                        let (x, y) = p.split_once(',')?;
                        Some((x.trim().parse().ok()?, y.trim().parse().ok()?))
                    };
                    Some(
                        parse()
                            .ok_or_else(|| usage("--pixel", format!("expected X,Y, got {p:?}")))?,
                    )
                }
            };
            explain_shadows(
                &scene,
                &ShadowProbe {
                    light: args.light,
                    pixel,
                },
                &name,
            )?
        }
    };
    if let Some(dir) = &args.frames {
        // The frames' own names, now that their number is known.
        let files = (0..ex.frames.len()).map(frame_name).collect();
        scanline::check_outputs(&[Output::folder(dir, "--frames", files)])?;
    }
    let gif = match &args.output {
        Some(_) => Some(encode_gif(&ex.frames)?),
        None => None,
    };
    if let Some(dir) = &args.frames {
        write_frames(&ex, dir)?;
    }
    if let (Some(path), Some(data)) = (&args.output, gif) {
        scanline::write_atomic(path, &data)?;
    }
    Ok(ExitCode::SUCCESS)
}
