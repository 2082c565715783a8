//! `scanline explain --stage clip`: one triangle through homogeneous
//! clipping, plane by plane, then the divide by w and the snap.
//!
//! ```text
//!  1 homogeneous          the vertices' clip coordinates (x, y, w), their
//!                         signed distances to the six planes, the outcodes
//!  2 … one per plane      Sutherland–Hodgman against each plane a vertex is
//!                         outside of (near, far, the guard band): the
//!                         polygon before and after, each new vertex with its
//!                         edge and intersection parameter t
//!  n divide and snap      x/w, y/w to pixels, snapped to 1/256 pixel: the
//!                         polygon the scanline fill receives
//! ```
//!
//! A triangle inside every plane needs no clipping, and says so in one
//! frame (then the divide and snap); one wholly outside a plane is
//! rejected without clipping.
//!
//! The numbers are the renderer's: the vertices are projected with
//! [`crate::overlay::Projector`] (the vertex stage's arithmetic), clipped by
//! [`crate::clip::ClipVolume::clip_observed`], the very clip the renderer
//! runs, with an observer that records each plane, and divided and snapped
//! as the vertex stage does. With `[render] supersample` n the renderer
//! rasterizes on the n·W × n·H sample grid, and so does this (the frames
//! say so). This file computes the [`ClipTrace`] and its text; module
//! `steps` draws the frames.

mod steps;

use glam::{DVec2, DVec3};

use super::frames::Frames;
use super::story::{self, plane_names, ClipOutcome};
use super::Explanation;
use crate::clip::{ClipObserver, ClipVertex, ClipVolume, Crossing, MAX_ATTRS, MAX_POLY};
use crate::error::Result;
use crate::overlay::Projector;
use crate::raster::{is_front, signed_area2, Point};
use crate::scene::Scene;

/// The planes' names, in outcode bit order.
pub const PLANE_NAMES: [&str; 6] = [
    "near",
    "far",
    "left guard band",
    "right guard band",
    "bottom guard band",
    "top guard band",
];

/// The inside condition of each plane, in outcode bit order.
pub const PLANE_RULES: [&str; 6] = [
    "w ≥ near",
    "w ≤ far",
    "x ≥ −g_x·w",
    "x ≤ g_x·w",
    "y ≥ −g_y·w",
    "y ≤ g_y·w",
];

/// A vertex made by clipping, in [`PlaneStep::crossings`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneCrossing {
    /// Its name (`c3`, `c4`, …, numbered after v0, v1, v2 in the order
    /// made).
    pub name: String,
    /// Its index in the step's output.
    pub at: usize,
    /// The edge's inside and outside ends, by name.
    pub inside: String,
    /// See `inside`.
    pub outside: String,
    /// Their signed distances to the plane (≥ 0 inside).
    pub d_in: f64,
    /// See `d_in`.
    pub d_out: f64,
    /// t = d_in / (d_in − d_out), in [0, 1].
    pub t: f64,
    /// The new vertex: inside + t·(outside − inside), clip (x, y, w).
    pub pos: DVec3,
}

/// Sutherland–Hodgman against one plane.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneStep {
    /// The plane, by outcode bit index.
    pub plane: usize,
    /// The polygon before: names and clip (x, y, w).
    pub input: Vec<(String, DVec3)>,
    /// Each input vertex's signed distance to the plane.
    pub distances: Vec<f64>,
    /// The polygon after (fewer than 3 vertices: nothing is left).
    pub output: Vec<(String, DVec3)>,
    /// The vertices this plane made.
    pub crossings: Vec<PlaneCrossing>,
}

/// A vertex of the polygon the fill receives.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenVertex {
    /// Its name.
    pub name: String,
    /// Clip (x, y, w).
    pub clip: DVec3,
    /// x/w and y/w (normalised device coordinates).
    pub ndc: DVec2,
    /// The screen position in pixels of the grid, before snapping.
    pub screen: DVec2,
    /// 1/w.
    pub q: f64,
    /// Snapped, in 1/256 pixel.
    pub snapped: Point,
}

/// One triangle through clipping, the divide and the snap.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipTrace {
    /// Object index.
    pub object: usize,
    /// Triangle index within the object.
    pub triangle: usize,
    /// Its vertex indices.
    pub tri: [u32; 3],
    /// World positions.
    pub world: [DVec3; 3],
    /// Clip (x, y, w) of v0, v1, v2.
    pub clip: [DVec3; 3],
    /// Each vertex's signed distances to the six planes (≥ 0 inside).
    pub distances: [[f64; 6]; 3],
    /// Outcodes.
    pub codes: [u8; 3],
    /// The near and far distances.
    pub near: f64,
    /// See `near`.
    pub far: f64,
    /// The guard band: |x| ≤ g_x·w, |y| ≤ g_y·w.
    pub guard: (f64, f64),
    /// What clipping did.
    pub outcome: ClipOutcome,
    /// One step per plane clipped against, in order.
    pub steps: Vec<PlaneStep>,
    /// The polygon the fill receives (empty if nothing is left).
    pub polygon: Vec<ScreenVertex>,
    /// Twice its snapped signed area.
    pub area2: i128,
    /// Why the fill does not draw it, if it does not.
    pub dropped: Option<&'static str>,
    /// The grid it is snapped on: the image, or the sample image.
    pub grid: (u32, u32),
    /// Samples per pixel side.
    pub supersample: u32,
}

/// Records the clip's steps, naming vertices as they are made.
struct Recorder {
    vol: ClipVolume,
    names: Vec<String>,
    made: usize,
    crossings: Vec<Crossing>,
    steps: Vec<PlaneStep>,
}

impl ClipObserver for Recorder {
    fn crossing(&mut self, c: Crossing) {
        self.crossings.push(c);
    }

    fn plane(&mut self, plane: usize, input: &[ClipVertex], output: &[ClipVertex]) {
        let distances: Vec<f64> = input
            .iter()
            .map(|v| self.vol.distances(v.pos)[plane])
            .collect();
        // The inside vertices are kept in order; the made ones get the
        // next names.
        let mut kept = (0..input.len()).filter(|&i| distances[i] >= 0.0);
        let mut out_names: Vec<String> = Vec::with_capacity(output.len());
        let mut crossings = Vec::new();
        for (k, v) in output.iter().enumerate() {
            if let Some(c) = self.crossings.iter().find(|c| c.at == k) {
                let name = format!("c{}", 3 + self.made);
                self.made += 1;
                crossings.push(PlaneCrossing {
                    name: name.clone(),
                    at: k,
                    inside: self.names[c.inside].clone(),
                    outside: self.names[c.outside].clone(),
                    d_in: c.d_in,
                    d_out: c.d_out,
                    t: c.t,
                    pos: v.pos,
                });
                out_names.push(name);
            } else {
                let i = kept.next().unwrap_or(0);
                out_names.push(self.names.get(i).cloned().unwrap_or_default());
            }
        }
        self.steps.push(PlaneStep {
            plane,
            input: self
                .names
                .iter()
                .cloned()
                .zip(input.iter().map(|v| v.pos))
                .collect(),
            distances,
            output: out_names
                .iter()
                .cloned()
                .zip(output.iter().map(|v| v.pos))
                .collect(),
            crossings,
        });
        self.names = out_names;
        self.crossings.clear();
    }
}

/// The scene on the grid the renderer rasterizes on (its sample image).
fn on_grid(scene: &Scene) -> Scene {
    let n = scene.render.supersample.max(1);
    let mut s = scene.clone();
    s.image.width *= n;
    s.image.height *= n;
    s.render.supersample = 1;
    s
}

/// Traces triangle `triangle` (0-based, in the documented order of the
/// object's triangles after tessellation) of object `object` through
/// clipping, the divide and the snap.
pub fn clip_trace(scene: &Scene, object: usize, triangle: usize) -> Result<ClipTrace> {
    scene.validate()?;
    let (obj, mesh, tri) = story::find(scene, object, triangle)?;
    let grid_scene = on_grid(scene);
    let proj = Projector::new(&grid_scene);
    let model = obj.model_matrix();
    let mvp = proj.mvp(obj);
    let idx = tri.map(|i| i as usize);
    let world = idx.map(|i| model.transform_point3(mesh.positions[i]));
    let clip = idx.map(|i| Projector::clip_of(&mvp, mesh.positions[i]));
    let vol = proj.vol;
    let codes = clip.map(|c| vol.outcode(c));
    let mut t = ClipTrace {
        object,
        triangle,
        tri,
        world,
        clip,
        distances: clip.map(|c| vol.distances(c)),
        codes,
        near: vol.near,
        far: vol.far,
        guard: (vol.gx, vol.gy),
        outcome: ClipOutcome::Inside,
        steps: Vec::new(),
        polygon: Vec::new(),
        area2: 0,
        dropped: None,
        grid: (proj.width, proj.height),
        supersample: scene.render.supersample.max(1),
    };
    let (and, or) = (
        codes[0] & codes[1] & codes[2],
        codes[0] | codes[1] | codes[2],
    );
    let vertices: Vec<(String, DVec3)> = if and != 0 {
        t.outcome = ClipOutcome::Rejected { planes: and };
        t.dropped = Some("every vertex is outside one plane: rejected without clipping");
        Vec::new()
    } else if or == 0 {
        (0..3).map(|k| (format!("v{k}"), clip[k])).collect()
    } else {
        let (n, steps, names, out) = run_clip(&vol, clip, or);
        t.outcome = ClipOutcome::Clipped { planes: or, n };
        t.steps = steps;
        if n < 3 {
            t.dropped = Some("nothing is left inside the clip volume");
        }
        names.into_iter().zip(out).collect()
    };
    t.polygon = vertices
        .into_iter()
        .map(|(name, c)| {
            let p = proj.to_screen(c);
            ScreenVertex {
                name,
                clip: c,
                ndc: DVec2::new(c.x * p.q, c.y * p.q),
                screen: p.screen,
                q: p.q,
                snapped: proj.snapped(c),
            }
        })
        .collect();
    if !t.polygon.is_empty() {
        let pts: Vec<Point> = t.polygon.iter().map(|v| v.snapped).collect();
        t.area2 = signed_area2(&pts);
        let mirrored = glam::DMat3::from_mat4(model).determinant() < 0.0;
        let back = is_front(t.area2) == mirrored;
        if t.area2 == 0 {
            t.dropped = Some("its snapped area is zero: a degenerate polygon is dropped");
        } else if back && !obj.two_sided {
            t.dropped = Some("a back face of a one-sided object: culled before scan conversion");
        }
    }
    Ok(t)
}

/// The renderer's clip of the triangle `clip` against the planes `or`,
/// observed: the vertex count, the steps, and the polygon left with its
/// vertices' names.
fn run_clip(
    vol: &ClipVolume,
    clip: [DVec3; 3],
    or: u8,
) -> (usize, Vec<PlaneStep>, Vec<String>, Vec<DVec3>) {
    let input: [ClipVertex; 3] = std::array::from_fn(|k| ClipVertex {
        pos: clip[k],
        attrs: [0.0; MAX_ATTRS],
    });
    let mut out = [input[0]; MAX_POLY];
    let mut rec = Recorder {
        vol: *vol,
        names: (0..3).map(|k| format!("v{k}")).collect(),
        made: 0,
        crossings: Vec::new(),
        steps: Vec::new(),
    };
    if input.iter().any(|c| !c.pos.is_finite()) {
        return (0, Vec::new(), Vec::new(), Vec::new());
    }
    let n = vol.clip_observed(&input, or, 0, &mut out, &mut rec);
    let names = if n >= 3 {
        rec.names.clone()
    } else {
        Vec::new()
    };
    (
        n,
        rec.steps,
        names,
        out[..n].iter().map(|v| v.pos).collect(),
    )
}

/// Explains triangle `triangle` of object `object` through clipping, the
/// divide and the snap. `name` labels the scene.
pub fn explain_clip(
    scene: &Scene,
    object: usize,
    triangle: usize,
    name: &str,
) -> Result<Explanation> {
    let t = clip_trace(scene, object, triangle)?;
    let image = crate::render::Renderer::new(scene)?.render().to_rgb8();
    let mut out = Frames::new();
    let x = steps::Shown {
        t: &t,
        name,
        image: &image,
    };
    x.homogeneous_frame(&mut out)?;
    for k in 0..t.steps.len() {
        x.plane_frame(&mut out, k)?;
    }
    x.divide_frame(&mut out)?;
    Ok(out.finish())
}

/// A number for the table: 6 significant decimals, no `-0`.
fn n6(v: f64) -> String {
    let s = format!("{v:.6}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0.000000".into()
    } else {
        s
    }
}

/// A clip-space point as `(x, y, w)`.
fn xyw(p: DVec3) -> String {
    format!("({}, {}, {})", n6(p.x), n6(p.y), n6(p.z))
}

/// The trace as a plain-text table (`--format text`).
#[must_use]
pub fn clip_text(t: &ClipTrace) -> String {
    let mut s = String::new();
    let mut line = |l: String| {
        s.push_str(&l);
        s.push('\n');
    };
    line(format!(
        "object {} triangle {}: vertices {} {} {}",
        t.object, t.triangle, t.tri[0], t.tri[1], t.tri[2]
    ));
    line(format!(
        "grid: {}x{}{}",
        t.grid.0,
        t.grid.1,
        if t.supersample > 1 {
            format!(
                " (the sample image, {0}x{0} samples a pixel)",
                t.supersample
            )
        } else {
            String::new()
        }
    ));
    line(format!(
        "clip volume: near {}, far {}, guard band g_x {}, g_y {}",
        n6(t.near),
        n6(t.far),
        n6(t.guard.0),
        n6(t.guard.1)
    ));
    for k in 0..3 {
        line(format!(
            "v{k}: world ({}, {}, {}) clip (x, y, w) {} outcode {:06b} {}",
            n6(t.world[k].x),
            n6(t.world[k].y),
            n6(t.world[k].z),
            xyw(t.clip[k]),
            t.codes[k],
            plane_names(t.codes[k]).join(", ")
        ));
        let d: Vec<String> = (0..6)
            .map(|p| format!("{} {}", PLANE_NAMES[p], n6(t.distances[k][p])))
            .collect();
        line(format!("    distances: {}", d.join(", ")));
    }
    match &t.outcome {
        ClipOutcome::Inside => line("clipping: inside every plane, no clipping needed".into()),
        ClipOutcome::Rejected { planes } => line(format!(
            "clipping: rejected, every vertex outside: {}",
            plane_names(*planes).join(", ")
        )),
        ClipOutcome::Clipped { planes, n } => line(format!(
            "clipping: against {} ({} vertices left)",
            plane_names(*planes).join(", "),
            n
        )),
    }
    for st in &t.steps {
        line(format!(
            "plane {} ({}), Sutherland–Hodgman:",
            PLANE_NAMES[st.plane], PLANE_RULES[st.plane]
        ));
        for ((name, p), d) in st.input.iter().zip(&st.distances) {
            line(format!(
                "    in  {name} {} d {} {}",
                xyw(*p),
                n6(*d),
                if *d >= 0.0 { "inside" } else { "outside" }
            ));
        }
        for c in &st.crossings {
            line(format!(
                "    new {} on {}→{}: t = d_in/(d_in − d_out) = {}/({} − ({})) = {} → {}",
                c.name,
                c.inside,
                c.outside,
                n6(c.d_in),
                n6(c.d_in),
                n6(c.d_out),
                n6(c.t),
                xyw(c.pos)
            ));
        }
        let names: Vec<&str> = st.output.iter().map(|(n, _)| n.as_str()).collect();
        line(format!("    out {}", names.join(" ")));
    }
    if !t.polygon.is_empty() {
        line("divide by w and snap to 1/256 pixel:".into());
    }
    for v in &t.polygon {
        line(format!(
            "    {}: x/w {} y/w {} 1/w {} → pixels ({}, {}) → snapped ({}/256, {}/256)",
            v.name,
            n6(v.ndc.x),
            n6(v.ndc.y),
            n6(v.q),
            n6(v.screen.x),
            n6(v.screen.y),
            v.snapped.x,
            v.snapped.y
        ));
    }
    if !t.polygon.is_empty() {
        line(format!("twice the snapped signed area: {}", t.area2));
    }
    match t.dropped {
        Some(why) => line(format!("not filled: {why}")),
        None => line(format!(
            "filled: a polygon of {} vertices goes to the scanline fill",
            t.polygon.len()
        )),
    }
    s
}
