//! Error against run time: a scene rendered at every setting of a few
//! varied keys, each timed and measured against a reference, written as a
//! table (CSV, Markdown) and a figure of error against time with the
//! Pareto frontier.
//!
//! ```text
//!  scene file ── settings: the cross product of --vary KEY=V1,V2,…   [settings]
//!                   │  (compare's keys and checks, plus `segments`)
//!                   ▼
//!  references: each distinct exact reference rendered once (the scene
//!     with what the reference ignores normalised), or one rasterizer
//!     variant (--reference KEY=VALUE)                              [references]
//!                   ▼
//!  per setting: Renderer::new + render, `runs` times: the median wall
//!     time (preparation and frame) and the median of each stage's time
//!     (Stats; the display stage timed here); the stored image
//!     (to_display_image) against the reference's                       [error]
//!                   ▼
//!  Study: rows in cross-product order ── study.csv, study.md (by time,
//!     the Pareto-optimal rows marked), study.png (error against time,
//!     log–log, through the plotting kit)                      [table, figure]
//! ```
//!
//! Every column but the times is the same bytes on every run: errors come
//! from integer sums over deterministic images and are printed with a
//! fixed number of decimals. Times vary with the machine and its load.
//!
//! What it does not do: draw overlays (the stored image is measured, as
//! the PNG would hold it), or choose what to vary.

mod error;
mod figure;
mod references;
mod settings;
mod table;

use crate::clock::Instant;
use std::path::Path;

pub use error::{lit_differs, measure, percentile, ErrorMetrics};
pub use figure::{figure, FIGURE_HEIGHT, FIGURE_WIDTH};
pub use references::{plan, reference_key, render_reference, Rendered, Samples};
pub use settings::{settings, variant, Setting, Source, MAX_SEGMENTS, MAX_SETTINGS, SEGMENTS};
pub use table::COLUMNS;

use crate::error::{Error, Location, Result};
use crate::render::{Frame, Renderer};
use crate::scene::Scene;

/// The most timed runs per setting.
pub const MAX_RUNS: usize = 1000;

/// What every setting is measured against.
#[derive(Debug, Clone)]
pub enum Against {
    /// The exact reference ([`crate::reference`]) of each setting, sampled
    /// as [`Samples`] says; settings that differ only in what it ignores
    /// share one.
    Exact(Samples),
    /// One rasterizer render, of this scene (a `--reference KEY=VALUE`
    /// variant), described by `label` (`shadow_map=8192`).
    Variant {
        /// The reference scene.
        scene: Box<Scene>,
        /// What it is, for the table's header.
        label: String,
    },
}

/// How a study runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// Timed runs per setting, 1..=[`MAX_RUNS`]; the median is reported.
    pub runs: usize,
    /// The reference.
    pub against: Against,
}

impl Default for Options {
    /// Five runs, the exact reference at 8 × 8 samples a pixel.
    fn default() -> Self {
        Options {
            runs: 5,
            against: Against::Exact(Samples::DEFAULT),
        }
    }
}

/// The median of each stage's time over the runs, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stages {
    /// Tessellation and preparation (`Renderer::new`).
    pub prepare_ms: f64,
    /// The vertex stage.
    pub vertex_ms: f64,
    /// The raster stage (bins, fill, shading).
    pub raster_ms: f64,
    /// The shadow passes and look-ups.
    pub shadow_ms: f64,
    /// The transparency pass.
    pub transparency_ms: f64,
    /// The display stage (levels, lookup table, dithering), timed around
    /// [`Frame::to_display_image`].
    pub display_ms: f64,
}

/// One measured setting.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The value of each varied key, as given.
    pub values: Vec<String>,
    /// The median wall time of preparation and frame, milliseconds (no
    /// display stage, no PNG, no reference).
    pub time_ms: f64,
    /// The error against the reference.
    pub error: ErrorMetrics,
    /// Triangles submitted (after tessellation).
    pub triangles: u64,
    /// Per-stage medians.
    pub stages: Stages,
}

/// A finished study.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// The varied keys, as given.
    pub keys: Vec<String>,
    /// One row per setting, in cross-product order (first key outermost).
    pub rows: Vec<Row>,
    /// What the rows were measured against, in words.
    pub reference: String,
    /// How many distinct references were rendered.
    pub references: usize,
    /// Timed runs per setting.
    pub runs: usize,
    /// Threads the first setting rendered on.
    pub threads: usize,
}

/// Where a study is: `done` of `total` steps (each reference, then each
/// setting), and what the next step is.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Steps finished.
    pub done: usize,
    /// Steps in all.
    pub total: usize,
    /// The step being started (`reference 1/2`, `shading=flat …`).
    pub what: &'a str,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Renders `scene` `runs` times: the last frame, its stored image, the
/// median wall time of preparation and frame, and the stages' medians.
fn timed(scene: &Scene, runs: usize) -> Result<(Rendered, f64, Stages)> {
    let mut last = None;
    let mut times = Vec::with_capacity(runs);
    let mut stages: [Vec<f64>; 6] = Default::default();
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let frame = Renderer::new(scene)?.render();
        times.push(ms(t));
        let t = Instant::now();
        let image = frame.to_display_image();
        let display_ms = ms(t);
        let s = &frame.stats;
        let values = [
            s.prepare_ms,
            s.vertex_ms,
            s.raster_ms,
            s.shadow_ms,
            s.transparency_ms,
            display_ms,
        ];
        for (list, v) in stages.iter_mut().zip(values) {
            list.push(v);
        }
        last = Some(Rendered { frame, image });
    }
    let rendered = last.ok_or_else(|| Error::Internal("no run".into()))?;
    let [p, v, r, s, t, d] = stages.map(median);
    let stages = Stages {
        prepare_ms: p,
        vertex_ms: v,
        raster_ms: r,
        shadow_ms: s,
        transparency_ms: t,
        display_ms: d,
    };
    Ok((rendered, median(times), stages))
}

/// The error of a render against a reference: the stored images'
/// metrics ([`measure`]) and the lit-state disagreement of the frames'
/// masks ([`lit_differs`]).
pub fn error_of(render: &Rendered, reference: &Rendered) -> Result<ErrorMetrics> {
    let mut e = measure(&render.image, &reference.image)?;
    e.lit_differs = lit_differs(&render.frame, &reference.frame);
    Ok(e)
}

fn check_options(options: &Options) -> Result<()> {
    if !(1..=MAX_RUNS).contains(&options.runs) {
        return Err(Error::input(
            Location::default().field("--runs"),
            format!("must be in 1..={MAX_RUNS}, got {}", options.runs),
        ));
    }
    if let Against::Exact(Samples::Fixed(n)) = options.against {
        if !(1..=crate::reference::MAX_SUPERSAMPLE).contains(&n) {
            return Err(Error::input(
                Location::default().field("--exact-samples"),
                format!(
                    "must be in 1..={}, got {n}",
                    crate::reference::MAX_SUPERSAMPLE
                ),
            ));
        }
    }
    Ok(())
}

/// The references of a study and which one each setting uses.
fn references(
    settings: &[Setting],
    against: &Against,
    progress: &mut dyn FnMut(Progress<'_>),
    total: &dyn Fn(usize) -> usize,
) -> Result<(Vec<usize>, Vec<Rendered>, String)> {
    match against {
        Against::Exact(samples) => {
            let scenes: Vec<&Scene> = settings.iter().map(|s| &s.scene).collect();
            let (which, keys) = plan(&scenes, *samples);
            let mut out = Vec::with_capacity(keys.len());
            for (k, key) in keys.iter().enumerate() {
                let what = format!("exact reference {}/{}", k + 1, keys.len());
                progress(Progress {
                    done: k,
                    total: total(keys.len()),
                    what: &what,
                });
                let first = which.iter().position(|&w| w == k).unwrap_or(0);
                let threads = settings.get(first).map_or(0, |s| s.scene.render.threads);
                out.push(render_reference(key, *samples, threads)?);
            }
            Ok((which, out, samples.label()))
        }
        Against::Variant { scene, label } => {
            progress(Progress {
                done: 0,
                total: total(1),
                what: "reference",
            });
            let frame: Frame = Renderer::new(scene)?.render();
            let which = vec![0; settings.len()];
            Ok((
                which,
                vec![Rendered::new(frame)],
                format!("{label} (rasterizer)"),
            ))
        }
    }
}

/// Runs a study: renders the references, then every setting `runs`
/// times, measuring each against its reference. `keys` are the varied
/// keys as given (one per value of a [`Setting`]); `progress` is told of
/// every step before it starts.
pub fn run(
    settings: &[Setting],
    keys: &[String],
    options: &Options,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<Study> {
    check_options(options)?;
    if settings.iter().any(|s| s.values.len() != keys.len()) {
        return Err(Error::Internal(
            "a setting's values do not match the keys".into(),
        ));
    }
    let n = settings.len();
    let total = |refs: usize| refs + n;
    let (which, refs, reference) = references(settings, &options.against, progress, &total)?;
    let mut rows = Vec::with_capacity(n);
    let mut threads = 0;
    for (i, s) in settings.iter().enumerate() {
        let what = keys
            .iter()
            .zip(&s.values)
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ");
        progress(Progress {
            done: refs.len() + i,
            total: total(refs.len()),
            what: &what,
        });
        let (rendered, time_ms, stages) = timed(&s.scene, options.runs)?;
        let error = error_of(&rendered, &refs[which[i]])?;
        if i == 0 {
            threads = rendered.frame.stats.threads;
        }
        rows.push(Row {
            values: s.values.clone(),
            time_ms,
            error,
            triangles: rendered.frame.stats.triangles,
            stages,
        });
    }
    progress(Progress {
        done: total(refs.len()),
        total: total(refs.len()),
        what: "done",
    });
    Ok(Study {
        keys: keys.to_vec(),
        rows,
        reference,
        references: refs.len(),
        runs: options.runs,
        threads,
    })
}

impl Study {
    /// Writes `study.csv`, `study.md` and `study.png` into `dir` (made if
    /// missing), each atomically; `title` names the scene in the figure
    /// and the Markdown.
    pub fn save(&self, dir: &Path, title: &str) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        crate::output::write_atomic(&dir.join("study.csv"), self.csv().as_bytes())?;
        crate::output::write_atomic(&dir.join("study.md"), self.markdown(title).as_bytes())?;
        crate::output::save_rgb8_png(&figure(self, title)?, &dir.join("study.png"))
    }
}
