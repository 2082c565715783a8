//! `scanline compare`: variants of one scene on one contact sheet.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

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
    /// fov_y, gamma, …), or of a primitive (segments, rings, tessellation,
    /// max_error, max_normal_error: every sphere, cylinder and torus).
    /// Twice for a grid.
    #[arg(long, value_name = "KEY=V1,V2,...")]
    vary: Vec<String>,
    /// Measure every cell against a reference: `exact` (each cell's exact
    /// reference, scanline::reference, at 8×8 samples a pixel) or a
    /// variant KEY=VALUE (a key as for --vary, one value; twice for two
    /// keys), such as shadow_map=8192 or shading=phong. Each cell's label
    /// gets its RMSE and largest difference in levels, and a table of
    /// render time and error per cell is printed.
    #[arg(long, value_name = "exact|KEY=VALUE")]
    reference: Vec<String>,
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
            let text = scanline::Scene::read_text(path)?;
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
    scanline::check_outputs(&[scanline::Output::file(&args.output, "--output")])?;
    let exact = args.reference.iter().any(|r| r == "exact");
    if exact && args.reference.len() > 1 {
        return Err(Error::input(
            Location::default().field("--reference"),
            "give either exact or KEY=VALUE, not both",
        ));
    }
    let reference = if exact {
        Some(exact_references(&rows, &args.overlay)?)
    } else {
        reference_variant(&args.reference, &text, &base, label.as_deref())?
            .map(|v| -> Result<References, Error> {
                let (img, ms) = render_cell(v.scene, &args.overlay)?;
                Ok(References {
                    label: v.label,
                    which: vec![0; rows.iter().map(Vec::len).sum()],
                    images: vec![img],
                    ms,
                })
            })
            .transpose()?
    };
    let mut cells = Vec::new();
    let mut table = Vec::new();
    let mut k = 0;
    for row in rows {
        let mut out = Vec::new();
        for v in row {
            let (img, ms) = render_cell(v.scene, &args.overlay)?;
            let mut cell_label = v.label;
            if let Some(refs) = &reference {
                let r = &refs.images[refs.which[k]];
                let m = scanline::compare::error_against(r, &img)?;
                table.push((cell_label.clone(), ms, m.clone()));
                cell_label = format!("{cell_label}: {}", scanline::compare::error_label(&m));
            }
            out.push((cell_label, img));
            k += 1;
        }
        cells.push(out);
    }
    if let Some(refs) = &reference {
        print_table(&refs.label, refs.ms, &table);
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

/// Renders one cell (with its overlays): the image and the render time in
/// milliseconds (preparation and frame).
fn render_cell(
    mut scene: scanline::Scene,
    overlay: &crate::overlay::OverlayFlags,
) -> Result<(image::RgbImage, f64), Error> {
    overlay.apply(&mut scene.overlay)?;
    let t = Instant::now();
    let frame = Renderer::new(&scene)?.render();
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let img = if scene.overlay.any() {
        scanline::overlay::draw(&scene, &frame, &scene.overlay)?
    } else {
        frame.to_rgb8()
    };
    Ok((img, ms))
}

/// The references of the cells: their images (with the cells' overlays),
/// which one each cell uses (in reading order), what they are and how long
/// they took.
struct References {
    label: String,
    which: Vec<usize>,
    images: Vec<image::RgbImage>,
    ms: f64,
}

/// `--reference exact`: each cell's exact reference, rendered once for
/// all the cells that differ only in what it ignores (the study's rule,
/// `scanline::study::plan`), at the study's default samples a pixel.
fn exact_references(
    rows: &[Vec<scanline::compare::Variant>],
    overlay: &crate::overlay::OverlayFlags,
) -> Result<References, Error> {
    use scanline::study::{plan, render_reference, Samples};
    let samples = Samples::DEFAULT;
    let scenes: Vec<&scanline::Scene> = rows.iter().flatten().map(|v| &v.scene).collect();
    let (which, keys) = plan(&scenes, samples);
    let t = Instant::now();
    let mut images = Vec::with_capacity(keys.len());
    for (i, key) in keys.iter().enumerate() {
        let first = which.iter().position(|&w| w == i).unwrap_or(0);
        let mut scene = scenes[first].clone();
        overlay.apply(&mut scene.overlay)?;
        let frame = render_reference(key, samples, scene.render.threads)?.frame;
        images.push(if scene.overlay.any() {
            scanline::overlay::draw(&scene, &frame, &scene.overlay)?
        } else {
            frame.to_rgb8()
        });
    }
    Ok(References {
        label: format!("{} ({} distinct)", samples.label(), keys.len()),
        which,
        images,
        ms: t.elapsed().as_secs_f64() * 1e3,
    })
}

/// The `--reference` variant: each spec one key with one value.
fn reference_variant(
    specs: &[String],
    text: &str,
    base: &Path,
    label: Option<&Path>,
) -> Result<Option<scanline::compare::Variant>, Error> {
    if specs.is_empty() {
        return Ok(None);
    }
    let mut keys = Vec::new();
    for spec in specs {
        let v = Vary::parse(spec, "--reference")?;
        if v.values.len() != 1 {
            return Err(Error::input(
                Location::default().field("--reference"),
                format!("{spec}: give one value (KEY=VALUE)"),
            ));
        }
        keys.push(v);
    }
    let rows = variants(text, base, label, &keys, "--reference")?;
    Ok(rows.into_iter().flatten().next())
}

/// Error next to time: one line per cell.
fn print_table(
    reference: &str,
    reference_ms: f64,
    rows: &[(String, f64, scanline::diff::Metrics)],
) {
    let width = rows
        .iter()
        .map(|r| r.0.chars().count())
        .chain([reference.chars().count(), 4])
        .max()
        .unwrap_or(4);
    out!(
        "{:<width$}  {:>9}  {:>7}  {:>5}  {:>9}",
        "cell",
        "ms",
        "RMSE",
        "max",
        "changed"
    );
    for (label, ms, m) in rows {
        let changed = 100.0 * m.changed_pixels as f64 / m.pixels.max(1) as f64;
        out!(
            "{label:<width$}  {ms:>9.1}  {:>7.3}  {:>5}  {changed:>8.2}%",
            m.rmse,
            m.max_channel_delta()
        );
    }
    out!("reference: {reference} ({reference_ms:.1} ms); RMSE and max in 8-bit levels");
}
