//! The render plan: every pass and term a scene's render runs, and every
//! one it leaves out, with the reason, as plain data ([`Plan`]).
//!
//! [`Renderer::new`](super::Renderer::new) builds the plan from its own
//! decisions, the same fields the passes branch on (the shadow-casting
//! lights' plans and what they have to cast, the culled objects, the
//! materials' `has_diffuse` / `has_specular`, the lamps' attenuation, the
//! transparent objects, the display's plain fast path, the sample count),
//! so the plan cannot disagree with what runs. `scanline plan` prints it;
//! `render --stats` prints it with what each pass cost.
//!
//! What it does not do: decide anything itself, or time anything (the
//! frame's [`Stats`](super::Stats) hold the costs).

use std::fmt::Write as _;

use crate::display::Display;
use crate::light::unattenuated;
use crate::scene::{Dither, Exposure, Gamma, LightKind, Scene, Shading};
use crate::shadow_map::{receiver_ceiling, LightPlan, RECEIVER_SIZES};

use super::casters::Casting;
use super::Renderer;

/// A pass of the render, or a term of the illumination model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanPass {
    /// The camera's raster stage (binning, scanline fill, depth test,
    /// shading): always runs.
    CameraRaster,
    /// The vertex stage of the objects: one entry for those transformed,
    /// one per object culled before it.
    Vertices,
    /// A light as a whole (listed only when it lights nothing).
    Lighting,
    /// A light's shadow pass: its depth maps (left out, the mask still
    /// looked up and lit, where nothing can cast on what the light lights).
    ShadowPass,
    /// The diffuse term k_d·(N·L).
    Diffuse,
    /// The specular term k_s·(N·H)^s and its halfway vector.
    Specular,
    /// A light's attenuation f(d).
    Attenuation,
    /// Interpolating normals across polygons.
    NormalInterpolation,
    /// The transparency pass: fragment lists, sorting, refraction and
    /// compositing.
    Transparency,
    /// Several samples a pixel and their box filter.
    Supersampling,
    /// The display stage's level mapping (levels, lookup table, dithering)
    /// beyond byte = round(255·I).
    Display,
    /// Overlays drawn over the finished image.
    Overlays,
}

impl PlanPass {
    /// The pass's name, as `scanline plan` prints it and its JSON holds it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            PlanPass::CameraRaster => "camera raster",
            PlanPass::Vertices => "vertices",
            PlanPass::Lighting => "lighting",
            PlanPass::ShadowPass => "shadow pass",
            PlanPass::Diffuse => "diffuse",
            PlanPass::Specular => "specular",
            PlanPass::Attenuation => "attenuation",
            PlanPass::NormalInterpolation => "normal interpolation",
            PlanPass::Transparency => "transparency",
            PlanPass::Supersampling => "supersampling",
            PlanPass::Display => "display",
            PlanPass::Overlays => "overlays",
        }
    }
}

/// One decision of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanEntry {
    /// Which pass or term.
    pub pass: PlanPass,
    /// The light's index in `[[lights]]`, where the entry belongs to one.
    pub light: Option<usize>,
    /// The object's index in `[[objects]]`, where it belongs to one.
    pub object: Option<usize>,
    /// Whether it runs.
    pub runs: bool,
    /// Why, and for a pass that runs what it does (a shadow pass: its
    /// views, their map size and why that size).
    pub reason: String,
}

/// What a render runs and leaves out: one entry per pass or term, in the
/// order of the pipeline.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// The entries.
    pub entries: Vec<PlanEntry>,
}

impl Plan {
    /// The first entry of `pass` for `light` (`None`: not a light's entry).
    #[must_use]
    pub fn find(&self, pass: PlanPass, light: Option<usize>) -> Option<&PlanEntry> {
        self.entries
            .iter()
            .find(|e| e.pass == pass && e.light == light)
    }

    /// Whether `pass` runs for `light` (false when the plan has no such
    /// entry).
    #[must_use]
    pub fn runs(&self, pass: PlanPass, light: Option<usize>) -> bool {
        self.find(pass, light).is_some_and(|e| e.runs)
    }

    /// The plan as JSON: `{"passes": [{"pass": "specular", "light": null,
    /// "runs": false, "reason": "…"}, …]}`, one line per entry. An
    /// object's entry (a culled object) names the object at the start of
    /// its reason (`object 2: …`).
    #[must_use]
    pub fn to_json(&self) -> String {
        let mut out = String::from("{\"passes\": [");
        for (i, e) in self.entries.iter().enumerate() {
            let index = |v: Option<usize>| v.map_or_else(|| "null".to_string(), |k| k.to_string());
            let _ = write!(
                out,
                "{}{{\"pass\": {}, \"light\": {}, \"runs\": {}, \"reason\": {}}}",
                if i == 0 { "\n  " } else { ",\n  " },
                json_string(e.pass.name()),
                index(e.light),
                e.runs,
                json_string(&e.full_reason())
            );
        }
        out.push_str("\n]}\n");
        out
    }

    /// The plan as a table: one line per entry, `runs` or `skip`, the pass
    /// (with its light or object), the reason.
    #[must_use]
    pub fn to_table(&self) -> String {
        let labels: Vec<String> = self.entries.iter().map(PlanEntry::label).collect();
        let width = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
        let mut out = String::new();
        for (e, label) in self.entries.iter().zip(&labels) {
            let _ = writeln!(
                out,
                "{}  {label:<width$}  {}",
                if e.runs { "runs" } else { "skip" },
                e.reason
            );
        }
        out
    }
}

impl PlanEntry {
    /// The reason, led by the object's index where the entry belongs to
    /// one (`object 2: entirely outside …`), as the JSON form holds it.
    #[must_use]
    pub fn full_reason(&self) -> String {
        match self.object {
            Some(o) => format!("object {o}: {}", self.reason),
            None => self.reason.clone(),
        }
    }

    /// The pass's name with its light or object: `shadow pass (light 0)`.
    #[must_use]
    pub fn label(&self) -> String {
        match (self.light, self.object) {
            (Some(l), _) => format!("{} (light {l})", self.pass.name()),
            (None, Some(o)) => format!("{} (object {o})", self.pass.name()),
            (None, None) => self.pass.name().to_string(),
        }
    }
}

/// `s` as a JSON string literal.
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if u32::from(c) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn entry(pass: PlanPass, runs: bool, reason: impl Into<String>) -> PlanEntry {
    PlanEntry {
        pass,
        light: None,
        object: None,
        runs,
        reason: reason.into(),
    }
}

/// The plan of a prepared renderer (`scene` the scene it was prepared from).
pub(super) fn build(scene: &Scene, r: &Renderer) -> Plan {
    let mut entries = vec![camera_raster(scene, r)];
    entries.extend(vertices(r));
    entries.push(normal_interpolation(r));
    entries.extend(terms(scene, r));
    for (i, _) in scene.lights.iter().enumerate() {
        entries.extend(light_entries(scene, r, i));
    }
    entries.push(transparency(scene, r));
    entries.push(supersampling(scene, r));
    entries.push(display(&r.display));
    entries.push(overlays(scene));
    Plan { entries }
}

fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::Gouraud => "Gouraud",
        Shading::Phong => "Phong",
    }
}

fn camera_raster(scene: &Scene, r: &Renderer) -> PlanEntry {
    let triangles: usize = r.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    let interpolation = if r.geo.perspective {
        "perspective-correct"
    } else {
        "screen-space"
    };
    entry(
        PlanPass::CameraRaster,
        true,
        format!(
            "{}×{} pixels, {} objects ({triangles} triangles), {} shading, {interpolation} interpolation, {} threads",
            scene.image.width,
            scene.image.height,
            r.objects.len(),
            shading_name(r.ctx.shading),
            r.threads
        ),
    )
}

fn vertices(r: &Renderer) -> Vec<PlanEntry> {
    let kept: Vec<_> = r.objects.iter().filter(|o| !o.culled).collect();
    let mut out = Vec::new();
    if !kept.is_empty() || r.objects.is_empty() {
        let nv: usize = kept.iter().map(|o| o.mesh.positions.len()).sum();
        out.push(entry(
            PlanPass::Vertices,
            true,
            format!(
                "{} of {} objects in view: {nv} vertices transformed, lit when a covering polygon needs them",
                kept.len(),
                r.objects.len()
            ),
        ));
    }
    let shadows = if r.shadows.is_empty() {
        ""
    } else {
        " (it still casts shadows where a light sees it)"
    };
    for o in r.objects.iter().filter(|o| o.culled) {
        out.push(PlanEntry {
            object: Some(o.id),
            ..entry(
                PlanPass::Vertices,
                false,
                format!(
                    "entirely outside the view frustum: culled before its {} vertices are transformed{shadows}",
                    o.mesh.positions.len()
                ),
            )
        });
    }
    out
}

fn normal_interpolation(r: &Renderer) -> PlanEntry {
    let (runs, reason) = match r.ctx.shading {
        Shading::Flat => (
            false,
            "flat shading, so no normal interpolation (one normal a polygon, lit once)".into(),
        ),
        Shading::Phong => (
            true,
            "Phong shading: position and normal interpolated, the model evaluated per pixel"
                .to_string(),
        ),
        Shading::Gouraud if r.ctx.shadowed > 0 => (
            true,
            "Gouraud shading with shadow-casting lights: the normal is interpolated for the masks' facing test and bias".into(),
        ),
        Shading::Gouraud if r.objects.iter().any(|o| o.normal_at.is_some()) => (
            true,
            "Gouraud shading interpolates colours; transparent objects also interpolate their normal, for refraction".into(),
        ),
        Shading::Gouraud => (
            false,
            "Gouraud shading interpolates colours: normals are used at the vertices only".into(),
        ),
    };
    entry(PlanPass::NormalInterpolation, runs, reason)
}

/// The materials (by name, in scene order, once each) of the objects for
/// which `has` holds.
fn materials_where(
    scene: &Scene,
    r: &Renderer,
    has: impl Fn(&super::prepare::Prepared) -> bool,
) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for o in r.objects.iter().filter(|o| has(o)) {
        let name = &scene.materials[scene.objects[o.id].material].name;
        if !names.contains(name) {
            names.push(name.clone());
        }
    }
    names
}

fn terms(scene: &Scene, r: &Renderer) -> [PlanEntry; 2] {
    let lit = !r.ctx.lights.is_empty();
    let diffuse = materials_where(scene, r, |o| o.coeffs.has_diffuse);
    let specular = materials_where(scene, r, |o| o.coeffs.has_specular);
    let unlit = "no light with any intensity: only the ambient term";
    let d = match (lit, diffuse.is_empty()) {
        (false, _) => entry(PlanPass::Diffuse, false, unlit),
        (true, true) => entry(
            PlanPass::Diffuse,
            false,
            "k_d = 0 on every material, so no diffuse term",
        ),
        (true, false) => entry(
            PlanPass::Diffuse,
            true,
            format!("k_d > 0 on {}", diffuse.join(", ")),
        ),
    };
    let s = match (lit, specular.is_empty()) {
        (false, _) => entry(PlanPass::Specular, false, unlit),
        (true, true) => entry(
            PlanPass::Specular,
            false,
            "k_s = 0 on every material, so no specular term and no halfway vector",
        ),
        (true, false) => entry(
            PlanPass::Specular,
            true,
            format!("k_s > 0 on {}", specular.join(", ")),
        ),
    };
    [d, s]
}

/// Light `i`'s entries: lighting nothing, or its attenuation and shadow
/// pass.
fn light_entries(scene: &Scene, r: &Renderer, i: usize) -> Vec<PlanEntry> {
    let light = &scene.lights[i];
    let for_light = |e: PlanEntry| PlanEntry {
        light: Some(i),
        ..e
    };
    if !r.light_index.contains(&i) {
        return vec![for_light(entry(
            PlanPass::Lighting,
            false,
            "intensity 0 (or no direction): the light lights nothing",
        ))];
    }
    let a = light.attenuation;
    let attenuation = match light.kind {
        LightKind::Directional { .. } => entry(
            PlanPass::Attenuation,
            false,
            "a directional light is not attenuated (f = 1)",
        ),
        _ if unattenuated(a) && a[0] == 1.0 => entry(
            PlanPass::Attenuation,
            false,
            "a0 = 1, a1 = a2 = 0, so no attenuation",
        ),
        _ if unattenuated(a) => entry(
            PlanPass::Attenuation,
            false,
            format!(
                "a0 = {} ≤ 1, a1 = a2 = 0: f(d) = 1, so no attenuation",
                a[0]
            ),
        ),
        _ => entry(
            PlanPass::Attenuation,
            true,
            format!(
                "f(d) = min(1, 1/(a0 + a1·d + a2·d²)) with a = [{}, {}, {}]",
                a[0], a[1], a[2]
            ),
        ),
    };
    vec![for_light(attenuation), for_light(shadow_pass(scene, r, i))]
}

fn shadow_pass(scene: &Scene, r: &Renderer, i: usize) -> PlanEntry {
    let light = &scene.lights[i];
    if !light.shadow.enabled {
        return entry(PlanPass::ShadowPass, false, "shadows = false");
    }
    let Some(k) = r.shadows.iter().position(|p| p.light == i) else {
        return entry(PlanPass::ShadowPass, false, "the light lights nothing");
    };
    let plan = &r.shadows[k];
    if plan.emitters.is_empty() {
        return entry(
            PlanPass::ShadowPass,
            false,
            "the camera sees none of the scene: nothing to shadow",
        );
    }
    match r.casting.get(k).copied().unwrap_or(Casting::Casters) {
        Casting::NothingLit => entry(
            PlanPass::ShadowPass,
            false,
            "no object can cast a shadow on what this light lights: it reaches no object in view (no depth maps; the mask's look-ups read lit)",
        ),
        Casting::NoCasters => entry(
            PlanPass::ShadowPass,
            false,
            "no object can cast a shadow on what this light lights (no depth maps; the mask's look-ups read lit)",
        ),
        Casting::Casters => entry(
            PlanPass::ShadowPass,
            true,
            format!(
                "shadows = true: {}, pcf {}, bias [{}, {}]",
                views(light, plan, receiver_ceiling(r.width, r.height)),
                plan.pcf,
                plan.bias[0],
                plan.bias[1]
            ),
        ),
    }
}

/// A light plan's views, their size and why that size.
fn views(light: &crate::scene::Light, plan: &LightPlan, ceiling: u32) -> String {
    let size = plan
        .emitters
        .iter()
        .flat_map(|e| &e.views)
        .map(|v| v.size)
        .next()
        .unwrap_or(0);
    let total: usize = plan.emitters.iter().map(|e| e.views.len()).sum();
    let what = match &light.kind {
        LightKind::Directional { .. } => match plan.emitters.first().and_then(|e| e.cascades.as_ref()) {
            Some(c) if !c.splits.is_empty() => format!(
                "{} orthographic cascades fitted to the receivers in view, split at camera depths {}",
                c.splits.len() + 1,
                c.splits
                    .iter()
                    .map(|d| format!("{d:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            _ => "one orthographic view fitted to the receivers in view".to_string(),
        },
        LightKind::Spot { cone, .. } if *cone <= 80.0 => {
            format!("one perspective view along the axis (cone {cone}° ≤ 80°)")
        }
        LightKind::Spot { cone, .. } => format!("six cube faces (cone {cone}° > 80°)"),
        LightKind::Point { .. } => "six cube faces".to_string(),
        LightKind::Area { .. } => format!(
            "{} emitters, {total} cube faces in all (faces behind a rectangle left out)",
            plan.emitters.len()
        ),
    };
    match light.shadow.map_size {
        Some(s) => format!("{what} of {size}² texels (shadow_map = {s})"),
        None => {
            let lo = RECEIVER_SIZES.0;
            let hi = ceiling;
            format!(
                "{what}, sized to the receivers after the camera pass: each view's texel at most half the camera pixel's footprint at any receiver it shadows, {lo}..={hi} texels a side (the most being max(2048, 2·max(width, height)))"
            )
        }
    }
}

fn transparency(scene: &Scene, r: &Renderer) -> PlanEntry {
    if !r.transparent {
        return entry(
            PlanPass::Transparency,
            false,
            "no transparent material (k_t = 0 everywhere): no fragment lists, no fragment pass",
        );
    }
    let names = materials_where(scene, r, |o| o.transparent);
    let n = r.objects.iter().filter(|o| o.transparent).count();
    entry(
        PlanPass::Transparency,
        true,
        format!(
            "k_t > 0 on {}: {n} objects into per-pixel fragment lists, sorted, refracted and composited (medium η = {})",
            names.join(", "),
            r.medium_ior
        ),
    )
}

fn supersampling(scene: &Scene, r: &Renderer) -> PlanEntry {
    let n = r.supersample;
    if n <= 1 {
        return entry(
            PlanPass::Supersampling,
            false,
            "supersample = 1: one sample a pixel",
        );
    }
    entry(
        PlanPass::Supersampling,
        true,
        format!(
            "supersample = {n}: {n}×{n} samples a pixel, every pass at {}×{}, box-filtered to {}×{}",
            r.width, r.height, scene.image.width, scene.image.height
        ),
    )
}

fn display(d: &Display) -> PlanEntry {
    let s = d.settings();
    let exposure = match s.exposure {
        Exposure::Scale(x) if x != 1.0 => format!("; exposure ×{x} applied to the lights"),
        _ => String::new(),
    };
    if d.is_plain() {
        return entry(
            PlanPass::Display,
            false,
            format!("the default display, so no level mapping: byte = round(255·I){exposure}"),
        );
    }
    let levels = match (s.min_intensity, s.levels) {
        (Some(i0), _) => format!(
            "{} logarithmic levels from I0 = [{}, {}, {}]",
            s.level_count(),
            i0[0],
            i0[1],
            i0[2]
        ),
        (None, _) => format!("{} linear levels", s.level_count()),
    };
    let gamma = match s.gamma {
        Gamma::Srgb => "sRGB".to_string(),
        Gamma::Power(g) if g[0] == g[1] && g[1] == g[2] => format!("gamma {}", g[0]),
        Gamma::Power(g) => format!("gamma [{}, {}, {}]", g[0], g[1], g[2]),
    };
    let dither = match s.dither {
        Dither::None => "nearest level".to_string(),
        Dither::Ordered { size } => format!("ordered dithering ({size}×{size} Bayer)"),
        Dither::FloydSteinberg => "Floyd–Steinberg dithering".to_string(),
    };
    entry(
        PlanPass::Display,
        true,
        format!(
            "{levels}, {gamma}, {dither}, {}-bit output through the video lookup table{exposure}",
            s.bit_depth
        ),
    )
}

fn overlays(scene: &Scene) -> PlanEntry {
    let o = &scene.overlay;
    if !o.any() {
        return entry(PlanPass::Overlays, false, "no [overlay]");
    }
    let names: Vec<&str> = [
        (o.wireframe, "wireframe"),
        (o.normals, "normals"),
        (o.face_normals, "face normals"),
        (o.lights, "lights"),
        (o.axes, "axes"),
        (o.bounds, "bounds"),
        (o.masks, "masks"),
        (o.depth, "depth"),
    ]
    .iter()
    .filter(|(on, _)| *on)
    .map(|(_, n)| *n)
    .collect();
    entry(
        PlanPass::Overlays,
        true,
        format!("drawn over the finished image: {}", names.join(", ")),
    )
}
