//! `scanline compare`: variants of one scene on one contact sheet.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use scanline::compare::{contact_sheet, variants, Vary};
use scanline::{Error, Location, Renderer};

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// The scene file (TOML). Without it, the built-in default scene.
    scene: Option<PathBuf>,
    /// Output PNG (8-bit RGB).
    #[arg(short, long)]
    output: PathBuf,
    /// Shading methods to compare, such as flat,gouraud,phong (the same as
    /// --vary render.shading=...).
    #[arg(long, value_name = "LIST")]
    shading: Option<String>,
    /// Any scene key and its values: KEY=V1,V2,… with KEY a path of the
    /// scene format (render.shading, lights[0].shadow_map, lights[*].pcf,
    /// materials.NAME.ks) or a bare key of [image], [camera], [render],
    /// [display], [[lights]] (every light) or [overlay] (shadow_map,
    /// fov_y, gamma, …). Twice for a grid.
    #[arg(long, value_name = "KEY=V1,V2,...")]
    vary: Vec<String>,
    /// Leave out the title line (the scene file's name).
    #[arg(long)]
    no_title: bool,
    /// Overlays on every cell, on top of the scene's [overlay].
    #[command(flatten)]
    overlay: crate::overlay::OverlayFlags,
}

/// Runs the command.
pub fn run(args: CompareArgs) -> Result<ExitCode, Error> {
    let mut vary = Vec::new();
    if let Some(list) = &args.shading {
        vary.push(Vary::parse(&format!("shading={list}"), "--shading")?);
    }
    for v in &args.vary {
        vary.push(Vary::parse(v, "--vary")?);
    }
    if vary.is_empty() {
        return Err(Error::input(
            Location::default().field("--vary"),
            "nothing to compare: give --shading LIST or --vary KEY=V1,V2,...",
        ));
    }
    let (text, base, label) = match &args.scene {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
                path: path.clone(),
                source,
            })?;
            let base = path
                .parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
            (text, base, Some(path.clone()))
        }
        None => (
            scanline::scene::DEFAULT_SCENE_TOML.to_string(),
            PathBuf::from("."),
            None,
        ),
    };
    let flag = if args.vary.is_empty() {
        "--shading"
    } else {
        "--vary"
    };
    let rows = variants(&text, &base, label.as_deref(), &vary, flag)?;
    let mut cells = Vec::new();
    for row in rows {
        let mut out = Vec::new();
        for mut v in row {
            args.overlay.apply(&mut v.scene.overlay)?;
            let frame = Renderer::new(&v.scene)?.render();
            let img = if v.scene.overlay.any() {
                scanline::overlay::draw(&v.scene, &frame, &v.scene.overlay)?
            } else {
                frame.to_rgb8()
            };
            out.push((v.label, img));
        }
        cells.push(out);
    }
    let title = (!args.no_title).then(|| {
        label.as_ref().and_then(|p| p.file_name()).map_or_else(
            || "default scene".to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    });
    let sheet = contact_sheet(&cells, title.as_deref())?;
    scanline::save_rgb8_png(&sheet, &args.output)?;
    Ok(ExitCode::SUCCESS)
}
