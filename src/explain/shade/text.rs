//! The shade trace as a plain-text table (`--format text`): the same
//! lines the frames show, one term a line, ending with `stored: R G B`.
//!
//! What it does not do: compute anything (module `shade` does).

use glam::DVec3;

use super::{Glass, LightTerm, ShadeTrace, Surface};
use crate::display::{Dither, Exposure};
use crate::scene::Shading;

/// A number: 6 decimals, no `-0`.
pub(super) fn n6(v: f64) -> String {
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

/// A vector or colour as `(x, y, z)`.
pub(super) fn v3(v: DVec3) -> String {
    format!("({}, {}, {})", n6(v.x), n6(v.y), n6(v.z))
}

/// An f32 colour as `(r, g, b)`.
pub(super) fn c3(c: [f32; 3]) -> String {
    v3(DVec3::from(c.map(f64::from)))
}

/// The shading method's name.
pub(super) fn method(m: Shading) -> &'static str {
    match m {
        Shading::Flat => "flat",
        Shading::Gouraud => "gouraud",
        Shading::Phong => "phong",
    }
}

/// The surface lines: object, point, method and what it interpolates.
pub(super) fn surface_lines(s: &Surface) -> Vec<String> {
    let mut out = vec![
        format!(
            "visible: object {} triangle {} (material {})",
            s.object, s.triangle, s.material
        ),
        format!(
            "point P {} at depth w = {} (1/w = {})",
            v3(s.point),
            n6(s.w),
            n6(f64::from(s.q))
        ),
        format!(
            "weights ({}) {} {} {}",
            if s.screen_linear {
                "screen-linear"
            } else {
                "perspective-correct: P's barycentric coordinates"
            },
            n6(s.weights[0]),
            n6(s.weights[1]),
            n6(s.weights[2])
        ),
    ];
    out.push(format!("shading: {}", method(s.method)));
    match s.method {
        Shading::Flat => out.push(format!(
            "    once per polygon at the centroid {} with the face normal",
            v3(s.at)
        )),
        Shading::Gouraud => {
            out.push("    the model at the vertices, intensities interpolated".into());
            if let Some(vc) = &s.vertex_colors {
                let how = if s.split {
                    "base + Σ mask·term, clamped after"
                } else {
                    "clamped at the vertex"
                };
                for (k, (c, w)) in vc.iter().zip(s.weights).enumerate() {
                    out.push(format!("    I_v{k} = {} ({how}), weight {}", v3(*c), n6(w)));
                }
                out.push(format!("    Σ weight·I_v = {}", v3(s.interpolated_color)));
            }
        }
        Shading::Phong => {
            out.push("    position and normal interpolated, the model per pixel".into());
            out.push(format!(
                "    interpolated normal {} (length {})",
                v3(s.raw_normal),
                n6(s.raw_normal.length())
            ));
        }
    }
    out.push(format!(
        "N {} (unit, facing the viewer)  V {}",
        v3(s.n),
        v3(s.v)
    ));
    out.push(format!(
        "material: k_a {} k_d {} S_d {} k_s {} S_s {} s {}",
        v3(s.ka),
        v3(s.kd),
        v3(s.sd),
        v3(s.ks),
        v3(s.ss),
        n6(s.coeffs.shininess)
    ));
    out
}

/// One light's lines.
pub(super) fn light_lines(t: &LightTerm) -> Vec<String> {
    let mut out = vec![format!(
        "light {} ({}): I_L {}",
        t.light,
        t.kind,
        v3(t.intensity)
    )];
    if t.emitters > 0 {
        out.push(format!(
            "    an area light: {} point emitters of I_L/{} each, summed",
            t.emitters, t.emitters
        ));
    }
    if let Some(l) = t.l {
        out.push(format!("    L {l}", l = v3(l)));
    }
    if let Some(d) = t.d {
        out.push(format!(
            "    d {} f(d) = min(1, 1/(a0 + a1·d + a2·d²)) with a0 {} a1 {} a2 {} = {}",
            n6(d),
            n6(t.a[0]),
            n6(t.a[1]),
            n6(t.a[2]),
            n6(t.fd)
        ));
    } else if t.emitters == 0 {
        out.push("    directional: no distance, f(d) = 1".into());
    }
    if let Some(s) = t.spot {
        out.push(format!("    spot cone factor {}", n6(s)));
    }
    if t.emitters == 0 {
        out.push(format!("    N·L {}", n6(t.ndotl)));
        if let Some(h) = t.h {
            out.push(format!(
                "    H {} N·H {} (N·H)^s {}",
                v3(h),
                n6(t.ndoth),
                n6(t.powed)
            ));
        }
    }
    match t.mask {
        Some(m) => out.push(format!(
            "    shadow mask {} tint {}",
            n6(f64::from(m)),
            c3(t.tint)
        )),
        None => out.push("    casts no shadows: mask 1".into()),
    }
    out.push(format!(
        "    diffuse f(d)·I_L·k_d·S_d·(N·L) {}",
        v3(t.diffuse)
    ));
    out.push(format!(
        "    specular f(d)·I_L·k_s·S_s·(N·H)^s {}",
        v3(t.specular)
    ));
    out.push(format!("    term (diffuse + specular)·mask {}", v3(t.term)));
    if let Some((d, s)) = t.layer {
        out.push(format!(
            "    renderer's layers: diffuse {} specular {}",
            v3(d),
            v3(s)
        ));
    }
    out
}

/// The sum, the clamp and transparency.
pub(super) fn sum_lines(t: &ShadeTrace) -> Vec<String> {
    let mut out = Vec::new();
    let Some(s) = &t.surface else {
        out.push(format!("background {}", c3(t.background)));
        out.extend(t.glass.iter().flat_map(glass_lines));
        out.extend(composite_line(t));
        return out;
    };
    out.push(format!("ambient k_a·S_d·I_a {}", v3(s.coeffs.ambient)));
    if let Some(a) = s.ambient_layer {
        out.push(format!("    renderer's ambient layer {}", v3(a)));
    }
    if s.method == Shading::Gouraud && s.vertex_colors.is_some() {
        out.push(format!("sum (gouraud: Σ weight·I_v) {}", v3(s.sum)));
    } else {
        out.push(format!("sum ambient + Σ terms {}", v3(s.sum)));
    }
    out.push(format!("clamp to [0, 1] {}", c3(s.clamped)));
    out.extend(t.glass.iter().flat_map(glass_lines));
    out.extend(composite_line(t));
    out
}

/// What the refracted look-up behind the nearest transparent layer
/// brought back, read off the renderer's composite.
fn composite_line(t: &ShadeTrace) -> Option<String> {
    let g = t.glass.first()?;
    let i = DVec3::from(t.samples[t.detail].linear.map(f64::from));
    let r = DVec3::from(g.reflect.map(f64::from));
    Some(format!(
        "the renderer's composite I {}: so I_trans = (I − (1 − k_t)·I_reflect)/k_t = {}",
        v3(i),
        v3((i - r * (1.0 - g.kt)) / g.kt)
    ))
}

fn glass_lines(g: &Glass) -> Vec<String> {
    vec![
        format!(
            "in front: transparent object {} k_t {} η {} at {}",
            g.object,
            n6(g.kt),
            n6(g.ior),
            v3(g.point)
        ),
        format!("    its N {} I_reflect {}", v3(g.normal), c3(g.reflect)),
        match g.refracted {
            Some(d) => format!("    refracted direction T {}", v3(d)),
            None => "    total internal reflection".into(),
        },
        "    I = (1 − k_t)·I_reflect + k_t·I_trans (the composite, back to front)".into(),
    ]
}

/// The display stage.
pub(super) fn display_lines(t: &ShadeTrace) -> Vec<String> {
    let mut out = vec![format!("pixel linear (the renderer's) {}", c3(t.linear))];
    out.push(match t.exposure {
        Exposure::Clip => "exposure: clip at 1 (no scale)".into(),
        Exposure::Scale(x) => format!(
            "exposure: ×{} (applied to the lights, the ambient and the background before every clamp)",
            n6(x)
        ),
    });
    out.push(match t.ratio {
        Some(r) => format!(
            "levels: {} logarithmic, I_k = r^k·I_0 with r {} I_0 {}",
            t.levels,
            n6(r),
            n6(t.min_intensity[0])
        ),
        None => format!("levels: {} linear, I_k = k/{}", t.levels, t.levels - 1),
    });
    out.push(format!(
        "gamma: {} / {} / {}, {} bits",
        t.transfer[0], t.transfer[1], t.transfer[2], t.bit_depth
    ));
    out.push(match t.dither {
        Dither::None => "dithering: none (threshold 0.5, the nearest level)".into(),
        Dither::Ordered { size } => format!("dithering: ordered, {size}×{size} Bayer matrix"),
        Dither::FloydSteinberg => {
            "dithering: Floyd–Steinberg (the error of earlier pixels is added first)".into()
        }
    });
    for (c, ch) in ["R", "G", "B"].iter().zip(&t.channels) {
        let th = ch.threshold.map_or_else(|| "diffused".into(), n6);
        out.push(format!(
            "    {c}: wanted {} threshold {} → level k {} (I_k {}) → LUT V_k {} → code {}",
            n6(ch.wanted),
            th,
            ch.level,
            n6(ch.intensity),
            n6(ch.voltage),
            ch.code
        ));
    }
    out.push(format!(
        "stored: {} {} {}",
        t.stored[0], t.stored[1], t.stored[2]
    ));
    out
}

/// The trace as a plain-text table.
#[must_use]
pub fn shade_text(t: &ShadeTrace) -> String {
    let mut lines = vec![format!(
        "pixel ({}, {}) of {}x{}",
        t.pixel.0, t.pixel.1, t.size.0, t.size.1
    )];
    if t.supersample > 1 {
        let at = t.samples[t.detail].at;
        lines.push(format!(
            "supersampling {0}x{0}: sample ({1}, {2}) of the sample image explained",
            t.supersample, at.0, at.1
        ));
    }
    match &t.surface {
        Some(s) => {
            lines.extend(surface_lines(s));
            for l in &s.lights {
                lines.extend(light_lines(l));
            }
        }
        None => lines.push("visible: nothing (the background)".into()),
    }
    lines.extend(sum_lines(t));
    if t.supersample > 1 {
        lines.push(format!("samples ({} of them):", t.samples.len()));
        for s in &t.samples {
            lines.push(format!("    ({}, {}) {}", s.at.0, s.at.1, c3(s.linear)));
        }
        lines.push(format!("average (the renderer's) {}", c3(t.linear)));
    }
    lines.extend(display_lines(t));
    let mut s = lines.join("\n");
    s.push('\n');
    s
}
