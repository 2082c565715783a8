//! Gizmos: normals as arrows, lights, the camera's axes, bounding boxes.
//!
//! Each is geometry in world space projected with the renderer's camera
//! (module `project`) and stroked anti-aliased on the canvas. Normals are
//! drawn only where their base point is visible in the z-buffer; lights,
//! axes and boxes are drawn whole (they are not part of the scene). A
//! directional light's arrows are shortened until they start inside the
//! picture; a light whose position is outside it (or behind the camera)
//! gets its label at the border with an arrow pointing its way.
//!
//! What it does not do: depth-test gizmos, or draw a light's falloff.

use glam::{DMat3, DVec2, DVec3};

use super::canvas::{Canvas, Rgba};
use super::project::Projector;
use super::wire::{split_by_depth, DepthTest};
use super::{light_color, object_color, text_scale, OverlaySettings};
use crate::camera::view_matrix;
use crate::scene::{LightKind, Scene};
use crate::tessellate::object_mesh;

/// Vertex-normal arrows.
pub const VERTEX_NORMAL: Rgba = [60, 220, 255, 230];
/// Face-normal arrows.
pub const FACE_NORMAL: Rgba = [255, 80, 200, 230];

fn pt(s: DVec2) -> (f32, f32) {
    (s.x as f32, s.y as f32)
}

/// The world-space bounding box of every object's vertices (`None` for a
/// scene without vertices).
#[must_use]
pub fn scene_bounds(scene: &Scene) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for (i, o) in scene.objects.iter().enumerate() {
        let m = o.model_matrix();
        for p in &object_mesh(scene, i).positions {
            let w = m.transform_point3(*p);
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    (lo.x <= hi.x).then_some((lo, hi))
}

/// The arrow length normals are drawn with.
#[must_use]
pub fn normal_length(scene: &Scene, settings: &OverlaySettings) -> f64 {
    settings.normal_length.unwrap_or_else(|| {
        scene_bounds(scene).map_or(0.1, |(lo, hi)| ((hi - lo).length() * 0.04).max(1e-6))
    })
}

/// An arrow in world space from `a` to `b`, drawn if its start is seen.
fn world_arrow(
    c: &mut Canvas,
    proj: &Projector,
    test: &DepthTest<'_>,
    a: DVec3,
    b: DVec3,
    color: Rgba,
    width: f32,
) {
    let Some((pa, pb)) = proj.segment(a, b) else {
        return;
    };
    if pa.clip.z <= proj.vol.near * (1.0 + 1e-9) && pb.clip.z > pa.clip.z {
        return; // the base is behind the near plane
    }
    let inside = |s: DVec2| {
        s.x >= 0.0 && s.y >= 0.0 && s.x < f64::from(proj.width) && s.y < f64::from(proj.height)
    };
    if !inside(pa.screen) || !test.visible(pa.screen, pa.q) {
        return;
    }
    c.arrow(
        pt(pa.screen),
        pt(pb.screen),
        color,
        width,
        3.0 + 2.0 * width,
    );
}

/// Vertex and/or face normals of every object.
pub fn draw_normals(
    c: &mut Canvas,
    scene: &Scene,
    proj: &Projector,
    test: &DepthTest<'_>,
    s: &OverlaySettings,
) {
    let len = normal_length(scene, s);
    let width = s.line_width as f32;
    for (i, o) in scene.objects.iter().enumerate() {
        let mesh = object_mesh(scene, i);
        let model = o.model_matrix();
        let nm = DMat3::from_mat4(model).inverse().transpose();
        let mirrored = DMat3::from_mat4(model).determinant() < 0.0;
        if s.normals && mesh.normals.len() == mesh.positions.len() {
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                let Some(n) = (nm * *n).try_normalize() else {
                    continue;
                };
                let p = model.transform_point3(*p);
                world_arrow(c, proj, test, p, p + n * len, VERTEX_NORMAL, width);
            }
        }
        if s.face_normals {
            for t in &mesh.triangles {
                let p = t.map(|i| model.transform_point3(mesh.positions[i as usize]));
                let Some(mut n) = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize() else {
                    continue;
                };
                if mirrored {
                    n = -n;
                }
                let centre = (p[0] + p[1] + p[2]) / 3.0;
                if !o.two_sided && n.dot(scene.camera.eye - centre) <= 0.0 {
                    continue; // a culled back face
                }
                world_arrow(c, proj, test, centre, centre + n * len, FACE_NORMAL, width);
            }
        }
    }
}

/// Strokes a world-space polyline (near-clipped, not depth-tested).
fn world_polyline(
    c: &mut Canvas,
    proj: &Projector,
    pts: &[DVec3],
    color: Rgba,
    width: f32,
    dash: Option<f32>,
) {
    let mut segs = Vec::new();
    for w in pts.windows(2) {
        if let Some((a, b)) = proj.segment(w[0], w[1]) {
            split_by_depth(
                proj,
                None,
                (a.screen, a.q),
                (b.screen, b.q),
                &mut |s0, s1, _| {
                    segs.push((pt(s0), pt(s1)));
                },
            );
        }
    }
    c.segments(&segs, color, width, dash);
}

/// Light gizmos with their labels.
pub fn draw_lights(c: &mut Canvas, scene: &Scene, proj: &Projector, s: &OverlaySettings) {
    let scale = text_scale(proj.width);
    let size = scene_bounds(scene).map_or(1.0, |(lo, hi)| (hi - lo).length().max(1e-6));
    let centre = scene_bounds(scene).map_or(scene.camera.target, |(lo, hi)| (lo + hi) * 0.5);
    let width = s.line_width as f32;
    for (k, light) in scene.lights.iter().enumerate() {
        let col = light_color(k);
        let (kind, anchor) = match &light.kind {
            LightKind::Point { position } => {
                sun(c, proj, *position, col, width);
                ("point", Some(*position))
            }
            LightKind::Spot {
                position,
                direction,
                cone,
                ..
            } => {
                sun(c, proj, *position, col, width);
                if let Some(axis) = direction.try_normalize() {
                    let reach = size * 0.25;
                    let tip = *position + axis * reach;
                    if let (Some(a), Some(b)) = (proj.world(*position), proj.world(tip)) {
                        c.arrow(pt(a.screen), pt(b.screen), col, width, 4.0 + 2.0 * width);
                    }
                    // The cone's rim at the arrow's tip, and four of its lines.
                    let t = libm::tan(cone.to_radians().min(89.0f64.to_radians()));
                    let u = axis.any_orthonormal_vector();
                    let v = axis.cross(u);
                    let rim: Vec<DVec3> = (0..=32)
                        .map(|i| {
                            let a = f64::from(i) * std::f64::consts::TAU / 32.0;
                            tip + (u * libm::cos(a) + v * libm::sin(a)) * (reach * t)
                        })
                        .collect();
                    world_polyline(c, proj, &rim, col, width, Some(3.0));
                    for i in [0, 8, 16, 24] {
                        world_polyline(c, proj, &[*position, rim[i]], col, width, Some(3.0));
                    }
                }
                ("spot", Some(*position))
            }
            LightKind::Directional { direction } => {
                let Some(d) = direction.try_normalize() else {
                    continue;
                };
                // Three parallel arrows travelling toward the scene's
                // centre (the camera's target when that is out of view),
                // shortened (by 0.7 at a time) until the first one starts
                // inside the image: a large floor must not push them out.
                let centre = if on_image(proj, centre) {
                    centre
                } else {
                    scene.camera.target
                };
                let mut reach = size;
                for _ in 0..16 {
                    if on_image(proj, centre - d * (reach * 0.7)) {
                        break;
                    }
                    reach *= 0.7;
                }
                let side = d.any_orthonormal_vector() * (reach * 0.12);
                let up = d.cross(side);
                let mut anchor = None;
                for off in [DVec3::ZERO, side, up] {
                    let a = centre - d * (reach * 0.7) + off;
                    let b = centre - d * (reach * 0.35) + off;
                    if let Some((pa, pb)) = proj.segment(a, b) {
                        c.arrow(
                            pt(pa.screen),
                            pt(pb.screen),
                            col,
                            width * 1.5,
                            6.0 + 2.0 * width,
                        );
                    }
                    anchor.get_or_insert(a);
                }
                ("directional", anchor)
            }
            LightKind::Area {
                position,
                u,
                v,
                samples,
            } => {
                let (hu, hv) = (*u * 0.5, v.unwrap_or(DVec3::ZERO) * 0.5);
                let outline = if v.is_some() {
                    vec![
                        *position - hu - hv,
                        *position + hu - hv,
                        *position + hu + hv,
                        *position - hu + hv,
                        *position - hu - hv,
                    ]
                } else {
                    vec![*position - hu, *position + hu]
                };
                world_polyline(c, proj, &outline, col, width * 1.5, None);
                for e in LightKind::area_emitters(*position, *u, *v, *samples) {
                    if let Some(p) = proj.world(e) {
                        c.circle(
                            p.screen.x as f32,
                            p.screen.y as f32,
                            1.5 + width,
                            Some(col),
                            None,
                        );
                    }
                }
                if let Some(n) = v.and_then(|v| u.cross(v).try_normalize()) {
                    if let (Some(a), Some(b)) = (
                        proj.world(*position),
                        proj.world(*position + n * size * 0.1),
                    ) {
                        c.arrow(pt(a.screen), pt(b.screen), col, width, 4.0 + 2.0 * width);
                    }
                }
                ("area", Some(*position))
            }
        };
        if s.labels {
            if let Some(a) = anchor {
                let shadow = if light.shadow.enabled {
                    ", shadows"
                } else {
                    ""
                };
                let text = format!("L{k} {kind}{shadow}");
                match proj.world(a).filter(|_| on_image(proj, a)) {
                    Some(p) => {
                        let (x, y) = (
                            p.screen.x as i32 + 8,
                            p.screen.y as i32 - 4 - 10 * scale as i32,
                        );
                        c.label(x, y, scale, &text, [col[0], col[1], col[2]]);
                    }
                    None => off_image_label(c, proj, a, &text, col, width, scale),
                }
            }
        }
    }
}

/// Whether world point `p` is in front of the near plane and projects
/// inside the image.
fn on_image(proj: &Projector, p: DVec3) -> bool {
    proj.world(p).is_some_and(|p| {
        p.screen.x >= 0.0
            && p.screen.y >= 0.0
            && p.screen.x < f64::from(proj.width)
            && p.screen.y < f64::from(proj.height)
    })
}

/// A light outside the picture (or behind the camera): its label at the
/// image's border, with an arrow pointing the way it lies. The way is
/// (x, −y) of its clip coordinates from the image centre, which is the
/// direction of its projection for w > 0 and still the side it lies on
/// for w ≤ 0 (where the divide would flip it).
fn off_image_label(
    c: &mut Canvas,
    proj: &Projector,
    p: DVec3,
    text: &str,
    col: Rgba,
    width: f32,
    scale: u32,
) {
    let clip = Projector::clip_of(&proj.vp, p);
    // In pixels: x scaled by W/2, y by H/2 (the viewport), y down.
    let (hw, hh) = (f64::from(proj.width) * 0.5, f64::from(proj.height) * 0.5);
    let Some(dir) = DVec2::new(clip.x * hw, -clip.y * hh).try_normalize() else {
        return;
    };
    let text = format!("{text} (off image)");
    let (tw, th) = (
        f64::from(crate::font::text_width(&text, scale)),
        f64::from(crate::font::text_height(&text, scale)),
    );
    // The arrow's tip on the border (inset 3 px), its tail 14 px inside.
    let inset = DVec2::new(hw - 3.0, hh - 3.0);
    let t = [inset.x / dir.x.abs(), inset.y / dir.y.abs()]
        .into_iter()
        .filter(|t| t.is_finite())
        .fold(f64::INFINITY, f64::min);
    if !t.is_finite() {
        return;
    }
    let centre = DVec2::new(hw, hh);
    let tip = centre + dir * t;
    let tail = tip - dir * (14.0 + 4.0 * f64::from(scale));
    c.arrow(pt(tail), pt(tip), col, width * 1.5, 5.0 + 2.0 * width);
    // The label beside the tail, pulled inside the image.
    let pad = 4.0 * f64::from(scale);
    let lx =
        (tail.x - tw * 0.5 - dir.x * (tw * 0.5 + pad)).clamp(pad, (2.0 * hw - tw - pad).max(pad));
    let ly =
        (tail.y - th * 0.5 - dir.y * (th * 0.5 + pad)).clamp(pad, (2.0 * hh - th - pad).max(pad));
    c.label(lx as i32, ly as i32, scale, &text, [col[0], col[1], col[2]]);
}

/// A point light's symbol: a disc with eight rays.
fn sun(c: &mut Canvas, proj: &Projector, p: DVec3, col: Rgba, width: f32) {
    let Some(s) = proj.world(p) else { return };
    let (x, y) = pt(s.screen);
    let r = 4.0 + width;
    c.circle(x, y, r, Some(col), Some(([20, 20, 20, 255], 1.0)));
    let d = std::f32::consts::FRAC_1_SQRT_2;
    let rays: Vec<_> = [
        (1.0, 0.0),
        (d, d),
        (0.0, 1.0),
        (-d, d),
        (-1.0, 0.0),
        (-d, -d),
        (0.0, -1.0),
        (d, -d),
    ]
    .iter()
    .map(|(ux, uy)| {
        (
            (x + ux * (r + 2.0), y + uy * (r + 2.0)),
            (x + ux * (r + 6.0), y + uy * (r + 6.0)),
        )
    })
    .collect();
    c.segments(&rays, col, width, None);
}

/// The camera's axes: world X, Y, Z as this camera sees them, in the
/// bottom-left corner, with the eye position and field of view.
pub fn draw_axes(c: &mut Canvas, scene: &Scene, s: &OverlaySettings) {
    let scale = text_scale(c.width());
    let view = DMat3::from_mat4(view_matrix(&scene.camera));
    let len = 18.0 * scale as f64 + 8.0;
    let margin = 14.0 * scale as f64;
    let origin = DVec2::new(
        margin + len,
        f64::from(c.height()) - margin - len - 10.0 * scale as f64,
    );
    let axes = [
        (DVec3::X, "X", [230u8, 60, 50]),
        (DVec3::Y, "Y", [60, 200, 70]),
        (DVec3::Z, "Z", [70, 120, 255]),
    ];
    // Farthest first, so the axis toward the viewer is on top.
    let mut order: Vec<(f64, DVec2, &str, [u8; 3])> = axes
        .iter()
        .map(|(a, name, col)| {
            let v = view * *a;
            (v.z, DVec2::new(v.x, -v.y), *name, *col)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    c.circle(
        origin.x as f32,
        origin.y as f32,
        (len + 6.0) as f32,
        Some([0, 0, 0, 110]),
        None,
    );
    for (z, dir, name, col) in order {
        let alpha = if z < 0.0 { 150 } else { 255 };
        let tip = origin + dir * len;
        c.arrow(
            pt(origin),
            pt(tip),
            [col[0], col[1], col[2], alpha],
            1.0 + s.line_width as f32,
            5.0 + 1.5 * scale as f32,
        );
        if s.labels {
            let lp = origin + dir * (len + 7.0);
            c.text(
                lp.x as i32 - 3 * scale as i32,
                lp.y as i32 - 5 * scale as i32,
                scale,
                name,
                col,
            );
        }
    }
    if s.labels {
        let e = scene.camera.eye;
        let text = format!(
            "eye ({}, {}, {})  fov {}°",
            short(e.x),
            short(e.y),
            short(e.z),
            short(scene.camera.fov_y)
        );
        c.label(
            (margin * 0.5) as i32,
            (f64::from(c.height()) - margin * 0.5) as i32 - 10 * scale as i32,
            scale,
            &text,
            [235, 235, 235],
        );
    }
}

/// A number in at most 3 decimals, without trailing zeros.
#[must_use]
pub fn short(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// Each object's bounding box, labelled `#index`.
pub fn draw_bounds(c: &mut Canvas, scene: &Scene, proj: &Projector, s: &OverlaySettings) {
    let scale = text_scale(proj.width);
    for (i, o) in scene.objects.iter().enumerate() {
        let mesh = object_mesh(scene, i);
        if mesh.positions.is_empty() {
            continue;
        }
        let (lo, hi) = mesh.bounds();
        let m = o.model_matrix();
        let corner = |k: usize| {
            m.transform_point3(DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            ))
        };
        let col = object_color(i);
        for (a, b) in [
            (0, 1),
            (2, 3),
            (4, 5),
            (6, 7),
            (0, 2),
            (1, 3),
            (4, 6),
            (5, 7),
            (0, 4),
            (1, 5),
            (2, 6),
            (3, 7),
        ] {
            world_polyline(
                c,
                proj,
                &[corner(a), corner(b)],
                col,
                s.line_width as f32,
                None,
            );
        }
        if s.labels {
            let top = (0..8).filter_map(|k| proj.world(corner(k))).min_by(|a, b| {
                a.screen
                    .y
                    .total_cmp(&b.screen.y)
                    .then(a.screen.x.total_cmp(&b.screen.x))
            });
            if let Some(p) = top {
                let y = (p.screen.y as i32 - 12 * scale as i32).max(2);
                c.label(
                    p.screen.x as i32 + 3,
                    y,
                    scale,
                    &format!("#{i}"),
                    [col[0], col[1], col[2]],
                );
            }
        }
    }
}
