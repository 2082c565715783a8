//! `scanline plan SCENE.toml`: what a render of the scene runs and what it
//! leaves out, and why (the renderer's own plan, `scanline::Plan`), as a
//! table or (`--json`) as JSON. Renders nothing.

use std::path::PathBuf;
use std::process::ExitCode;

use scanline::{Error, PlanPass, Scene, Stats};

#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// The scene file (TOML). Without it, the built-in default scene.
    scene: Option<PathBuf>,
    /// Print JSON: {"passes": [{"pass", "light", "runs", "reason"}, …]}.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: PlanArgs) -> Result<ExitCode, Error> {
    let scene = match &args.scene {
        Some(path) => crate::render::load_scene(path)?,
        None => Scene::default_scene(),
    };
    let plan = scanline::plan(&scene)?;
    let text = if args.json {
        plan.to_json()
    } else {
        plan.to_table()
    };
    out!("{}", text.trim_end_matches('\n'));
    Ok(ExitCode::SUCCESS)
}

/// The plan with what each pass cost, for `render --stats`: one line per
/// entry, `runs` or `skip`, the pass, its milliseconds where it has its
/// own timing, the reason. `display_ms` and `overlay_ms` are the
/// command's own timings of the display stage and the overlays.
pub fn with_costs(
    plan: &scanline::Plan,
    stats: &Stats,
    display_ms: f64,
    overlay_ms: Option<f64>,
) -> String {
    let cost = |e: &scanline::PlanEntry| -> Option<f64> {
        if !e.runs {
            return None;
        }
        match (e.pass, e.light, e.object) {
            (PlanPass::CameraRaster, _, _) => Some(stats.raster_ms),
            (PlanPass::Vertices, _, None) => Some(stats.vertex_ms),
            (PlanPass::ShadowPass, Some(l), _) => stats
                .shadow_light_ms
                .iter()
                .find(|(k, _)| *k == l)
                .map(|(_, ms)| *ms),
            (PlanPass::Transparency, _, _) => Some(stats.transparency_ms),
            (PlanPass::Supersampling, _, _) => Some(stats.supersample_ms),
            (PlanPass::Display, _, _) => Some(display_ms),
            (PlanPass::Overlays, _, _) => overlay_ms,
            _ => None,
        }
    };
    let labels: Vec<String> = plan.entries.iter().map(|e| e.label()).collect();
    let width = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    let mut out = String::from("plan (what ran, what it cost):\n");
    for (e, label) in plan.entries.iter().zip(&labels) {
        let ms = cost(e).map_or_else(String::new, |ms| format!("{ms:.2} ms"));
        let sides = match (e.pass, e.light, e.runs) {
            (PlanPass::ShadowPass, Some(l), true) => stats
                .shadow_map_sides
                .iter()
                .find(|(k, _)| *k == l)
                .map_or_else(String::new, |(_, s)| rendered(s)),
            _ => String::new(),
        };
        out.push_str(&format!(
            "  {}  {label:<width$}  {ms:>10}  {}{sides}\n",
            if e.runs { "runs" } else { "skip" },
            e.reason
        ));
    }
    out
}

/// The maps a light's pass rendered, for `--stats`: `; rendered 1 map of
/// 4472²` or `; rendered 5 maps of 464² to 1928²`.
fn rendered(sides: &[u32]) -> String {
    let (Some(lo), Some(hi)) = (sides.iter().min(), sides.iter().max()) else {
        return "; rendered no map".to_string();
    };
    let n = sides.len();
    let maps = if n == 1 { "map" } else { "maps" };
    if lo == hi {
        format!("; rendered {n} {maps} of {lo}²")
    } else {
        format!("; rendered {n} {maps} of {lo}² to {hi}²")
    }
}
