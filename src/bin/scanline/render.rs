//! `scanline render`: scene file (or the default scene) → PNG; with
//! `--out-dir OUT`, every `*.toml` of a folder (not its subfolders) →
//! `OUT/<stem>.png`, in file-name order.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use scanline::{Error, Interpolation, Output, Scene, Shading};

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// The scene file (TOML), or with --out-dir a folder of them. Without
    /// it, the built-in default scene.
    scene: Option<PathBuf>,
    /// Output PNG.
    #[arg(short, long, required_unless_present = "out_dir")]
    output: Option<PathBuf>,
    /// Render every `*.toml` of the folder SCENE (not recursively) to
    /// OUT/<stem>.png, creating OUT if needed.
    #[arg(long, value_name = "OUT", conflicts_with_all = ["output", "masks", "layers"])]
    out_dir: Option<PathBuf>,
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
    /// Override [render] supersample: N × N samples a pixel (1..=16).
    #[arg(long, value_name = "N")]
    supersample: Option<u32>,
    /// Print triangle counts and stage timings to stderr.
    #[arg(long)]
    stats: bool,
    /// Write each shadow-casting light's mask (`light-K.png`, 255 = lit)
    /// and depth maps (`light-K-depth.png`) into this folder, K being the
    /// light's 0-based index in `[[lights]]`.
    #[arg(long, value_name = "DIR")]
    masks: Option<PathBuf>,
    /// The display stage: override the scene's [display].
    #[command(flatten)]
    display: crate::display::DisplayFlags,
    /// Overlays: on top of the scene's [overlay].
    #[command(flatten)]
    overlay: crate::overlay::OverlayFlags,
    /// Write the frame's layers into this folder: color.png, depth.png,
    /// light-K-mask.png (shadow-casting lights), and the shading split:
    /// background.png, ambient.png, light-K-diffuse.png,
    /// light-K-specular.png, transparent.png (the light glass reflects),
    /// normal.png and composite.png (the layers added up by tiny-skia: the
    /// colour, where nothing clips).
    #[arg(long, value_name = "DIR")]
    layers: Option<PathBuf>,
    /// Render the exact reference instead (scanline::reference: an f64 ray
    /// cast of the exact surfaces with exact shadow rays and refraction;
    /// slow). Shading, interpolation and shadow-map settings do not apply.
    #[arg(long, conflicts_with = "layers")]
    exact: bool,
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

impl From<ShadingArg> for Shading {
    fn from(s: ShadingArg) -> Self {
        match s {
            ShadingArg::Flat => Shading::Flat,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
        }
    }
}

impl From<InterpolationArg> for Interpolation {
    fn from(i: InterpolationArg) -> Self {
        match i {
            InterpolationArg::Perspective => Interpolation::Perspective,
            InterpolationArg::Screen => Interpolation::Screen,
        }
    }
}

/// Writes `light-K.png` and `light-K-depth.png` for every mask.
fn write_masks(frame: &scanline::Frame, dir: &std::path::Path) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    for m in &frame.masks {
        let k = m.light;
        let mask = m.mask_image(frame.width, frame.height);
        scanline::save_gray_png(&mask, &dir.join(format!("light-{k}.png")))?;
        if let Some(depth) = m.depth_image() {
            scanline::save_gray_png(&depth, &dir.join(format!("light-{k}-depth.png")))?;
        }
    }
    Ok(())
}

/// Reads a scene file, printing what was repaired on the way (one
/// `warning:` line each on stderr).
pub fn load_scene(path: &std::path::Path) -> Result<Scene, Error> {
    let (scene, warnings) = Scene::from_file_with_warnings(path)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(scene)
}

/// Every output the command will write, checked before rendering: `-o`,
/// and the files of `--masks` and `--layers`.
fn outputs(args: &RenderArgs, scene: &Scene, output: &std::path::Path) -> Vec<Output> {
    let shadowed: Vec<usize> = (0..scene.lights.len())
        .filter(|&k| scene.lights[k].shadow.enabled)
        .collect();
    let flag = if args.out_dir.is_some() {
        "--out-dir"
    } else {
        "--output"
    };
    let mut out = vec![Output::file(output, flag)];
    if let Some(dir) = &args.masks {
        let files = shadowed
            .iter()
            .flat_map(|k| [format!("light-{k}.png"), format!("light-{k}-depth.png")])
            .collect();
        out.push(Output::folder(dir, "--masks", files));
    }
    if let Some(dir) = &args.layers {
        out.push(Output::folder(
            dir,
            "--layers",
            crate::overlay::layer_files(scene.lights.len(), &shadowed),
        ));
    }
    out
}

/// Runs the command.
pub fn run(args: RenderArgs) -> Result<ExitCode, Error> {
    if let Some(out) = &args.out_dir {
        return run_folder(&args, out);
    }
    let scene = match &args.scene {
        Some(path) if path.is_dir() => {
            return Err(Error::input(
                scanline::Location::file(path),
                "is a folder: render its scenes with --out-dir OUT",
            ))
        }
        Some(path) => load_scene(path)?,
        None => Scene::default_scene(),
    };
    let output = args.output.clone().unwrap_or_default();
    render_scene(&args, scene, &output)
}

/// `--out-dir`: every scene of the folder, in file-name order, each to
/// `OUT/<stem>.png`; stops at the first scene that cannot be read or
/// rendered (exit 2).
fn run_folder(args: &RenderArgs, out: &std::path::Path) -> Result<ExitCode, Error> {
    let Some(dir) = &args.scene else {
        return Err(Error::input(
            scanline::Location::default().field("--out-dir"),
            "needs a folder of scenes: scanline render DIR --out-dir OUT",
        ));
    };
    if !dir.is_dir() {
        return Err(Error::input(
            scanline::Location::file(dir),
            "--out-dir renders a folder of scenes, and this is not a folder",
        ));
    }
    let files = crate::check::scene_files(dir)?;
    let stem = |file: &std::path::Path| {
        file.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let pngs = files.iter().map(|f| format!("{}.png", stem(f))).collect();
    scanline::check_outputs(&[Output::folder(out, "--out-dir", pngs)])?;
    std::fs::create_dir_all(out).map_err(|source| Error::Io {
        path: out.to_path_buf(),
        source,
    })?;
    for file in &files {
        let target = out.join(format!("{}.png", stem(file)));
        let scene = load_scene(file)?;
        if args.stats {
            eprintln!("== {}", file.display());
        }
        render_scene(args, scene, &target)?;
        out!("{}", target.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Renders one scene (the flags applied) to `output`.
fn render_scene(
    args: &RenderArgs,
    mut scene: Scene,
    output: &std::path::Path,
) -> Result<ExitCode, Error> {
    if let Some(w) = args.width {
        scene.image.width = w;
    }
    if let Some(h) = args.height {
        scene.image.height = h;
    }
    if let Some(s) = args.shading {
        scene.render.shading = s.into();
    }
    if let Some(i) = args.interpolation {
        scene.render.interpolation = i.into();
    }
    if let Some(t) = args.threads {
        scene.render.threads = t;
    }
    if let Some(n) = args.supersample {
        scene.render.supersample = n;
    }
    args.display.apply_checked(&mut scene.display)?;
    args.overlay.apply(&mut scene.overlay)?;
    scanline::check_outputs(&outputs(args, &scene, output))?;
    let (frame, plan) = if args.exact {
        let frame = scanline::reference::render_exact(&scene, scene.render.supersample)?;
        (frame, None)
    } else {
        let renderer = scanline::Renderer::new(&scene)?
            .keep_light_depth(args.masks.is_some())
            .with_layers(args.layers.is_some());
        (renderer.render(), Some(renderer.plan().clone()))
    };
    // The display stage, timed for --stats (with overlays the image is
    // drawn from the frame again, so it is only timed then).
    let t = std::time::Instant::now();
    let stored = (args.stats || !scene.overlay.any()).then(|| frame.to_display_image());
    let display_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = std::time::Instant::now();
    let overlay_ms = match stored {
        Some(img) if !scene.overlay.any() => {
            img.save_png(output)?;
            None
        }
        _ => {
            crate::overlay::save(&scene, &frame, output)?;
            Some(t.elapsed().as_secs_f64() * 1e3)
        }
    };
    if let Some(dir) = &args.layers {
        crate::overlay::write_layers(&frame, dir)?;
    }
    if let Some(dir) = &args.masks {
        write_masks(&frame, dir)?;
    }
    if args.stats {
        print_stats(&frame.stats, plan.as_ref(), display_ms, overlay_ms);
    }
    Ok(ExitCode::SUCCESS)
}

/// `--stats` on stderr: the first line as it always was (tools parse it),
/// then the plan with what each pass cost, the transparency pass (when it
/// ran) and the display stage. `plan` is `None` for the exact reference.
fn print_stats(
    s: &scanline::Stats,
    plan: Option<&scanline::Plan>,
    display_ms: f64,
    overlay_ms: Option<f64>,
) {
    match plan {
        None => eprintln!(
            "exact reference, {} threads: prepare {:.2} ms, trace {:.2} ms",
            s.threads, s.prepare_ms, s.raster_ms
        ),
        Some(plan) => {
            eprintln!(
                "{} triangles, {} fragments, {} threads: prepare {:.2} ms, vertex {:.2} ms, raster {:.2} ms, shadows {:.2} ms",
                s.triangles, s.fragments, s.threads, s.prepare_ms, s.vertex_ms, s.raster_ms, s.shadow_ms
            );
            eprint!(
                "{}",
                crate::plan::with_costs(plan, s, display_ms, overlay_ms)
            );
            if s.transparent_fragments > 0 || s.transparency_ms > 0.0 {
                eprintln!(
                    "transparency: {} fragments kept, {:.2} ms",
                    s.transparent_fragments, s.transparency_ms
                );
            }
        }
    }
    eprintln!("display: {display_ms:.2} ms");
}
