//! `scanline explain`: the classic algorithms step by step, as a GIF or
//! a folder of PNG frames.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use scanline::explain::{
    clip_text, clip_trace, encode_gif, explain_clip, explain_shade, explain_shadows,
    explain_triangle, frame_name, shade_text, shade_trace, write_frames, ShadowProbe,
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
    /// The illumination model at one pixel, term by term, to the stored
    /// value (--pixel).
    Shade,
    /// One triangle through homogeneous clipping, the divide and the snap
    /// (--object, --triangle).
    Clip,
}

/// How the explanation is given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Frames: -o FILE.gif and/or --frames DIR.
    Frames,
    /// The numbers as a plain-text table on stdout (--stage shade, clip).
    Text,
}

#[derive(clap::Args, Debug)]
pub struct ExplainArgs {
    /// The scene file (TOML). Without it, the built-in default scene.
    scene: Option<PathBuf>,
    /// What to explain.
    #[arg(long, value_enum, default_value_t = Stage::Fill)]
    stage: Stage,
    /// The object, 0-based in [[objects]] order (--stage fill, clip).
    #[arg(long)]
    object: Option<usize>,
    /// The triangle, 0-based in the documented order of the object's
    /// triangles after tessellation (scanline::scene::primitives; adaptive
    /// primitives, terrains and polygons: scanline::tessellate) (--stage
    /// fill, clip).
    #[arg(long)]
    triangle: Option<usize>,
    /// The shadow-casting light, 0-based in [[lights]] (--stage shadows;
    /// default the first that casts shadows).
    #[arg(long)]
    light: Option<usize>,
    /// The camera pixel X,Y, 0-based from the top left (--stage shadows:
    /// default one on a shadow's edge; --stage shade: required).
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
    /// `text`: print the numbers to stdout instead (--stage shade, clip).
    #[arg(long, value_enum, default_value_t = Format::Frames)]
    format: Format,
}

fn usage(flag: &str, message: impl Into<String>) -> Error {
    Error::input(Location::default().field(flag), message)
}

/// Runs the command.
pub fn run(args: ExplainArgs) -> Result<ExitCode, Error> {
    let text = args.format == Format::Text;
    if text && !matches!(args.stage, Stage::Shade | Stage::Clip) {
        return Err(usage(
            "--format",
            "--format text is for --stage shade and --stage clip",
        ));
    }
    if !text && args.output.is_none() && args.frames.is_none() {
        return Err(usage(
            "--output",
            "give -o FILE.gif, --frames DIR, or both (or --format text)",
        ));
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
            let (object, triangle) = object_triangle(&args, "fill")?;
            explain_triangle(&scene, object, triangle, &name)?
        }
        Stage::Shadows => {
            let pixel = pixel_arg(args.pixel.as_deref())?;
            explain_shadows(
                &scene,
                &ShadowProbe {
                    light: args.light,
                    pixel,
                },
                &name,
            )?
        }
        Stage::Shade => {
            let pixel = pixel_arg(args.pixel.as_deref())?
                .ok_or_else(|| usage("--pixel", "--stage shade needs --pixel X,Y"))?;
            if text {
                let table = shade_text(&shade_trace(&scene, pixel)?);
                out!("{}", table.trim_end_matches('\n'));
                return Ok(ExitCode::SUCCESS);
            }
            explain_shade(&scene, pixel, &name)?
        }
        Stage::Clip => {
            let (object, triangle) = object_triangle(&args, "clip")?;
            if text {
                let table = clip_text(&clip_trace(&scene, object, triangle)?);
                out!("{}", table.trim_end_matches('\n'));
                return Ok(ExitCode::SUCCESS);
            }
            explain_clip(&scene, object, triangle, &name)?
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

/// `--pixel X,Y`, parsed.
fn pixel_arg(p: Option<&str>) -> Result<Option<(u32, u32)>, Error> {
    let Some(p) = p else {
        return Ok(None);
    };
    let parse = || -> Option<(u32, u32)> {
        let (x, y) = p.split_once(',')?;
        Some((x.trim().parse().ok()?, y.trim().parse().ok()?))
    };
    parse()
        .map(Some)
        .ok_or_else(|| usage("--pixel", format!("expected X,Y, got {p:?}")))
}

/// `--object N --triangle M`, both required by `stage`.
fn object_triangle(args: &ExplainArgs, stage: &str) -> Result<(usize, usize), Error> {
    let need = format!("--stage {stage} needs --object N and --triangle M");
    let object = args.object.ok_or_else(|| usage("--object", need.clone()))?;
    let triangle = args.triangle.ok_or_else(|| usage("--triangle", need))?;
    Ok((object, triangle))
}
