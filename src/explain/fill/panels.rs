//! The text panels of the fill's frames: the scene and the triangle, the
//! projection with its clipping and culling, the edge table, one scan
//! line (its active edges, exact crossings, spans, the top-left rule and
//! the depth tests), and the summary.
//!
//! Text only, from the story's numbers: no drawing (module `grid` and
//! `plot`) and no computing of what the fill does (module `story`).

use super::super::draw::{edge_color, fixed, num, Panel, FAIL, PASS, RULE};
use super::super::story::{plane_names, ClipOutcome, Fragment, Story};
use super::grid::{crossing_x, px};
use crate::raster::{first_row, FillPath, Skip, Trace, TraceCrossing, TraceLine};
use crate::scene::{Scene, Shading};

fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::Gouraud => "Gouraud",
        Shading::Phong => "Phong",
    }
}

/// The scene, the object and the triangle's vertices.
pub(super) fn intro_panel(p: &mut Panel, scene: &Scene, s: &Story, name: &str) {
    let o = &scene.objects[s.object];
    p.head("scanline explain: the scanline fill of one polygon");
    p.text(format!(
        "scene {name}: {}x{}, {} shading, {} interpolation",
        scene.image.width,
        scene.image.height,
        shading_name(s.shading),
        if s.perspective {
            "perspective-correct"
        } else {
            "screen-linear"
        }
    ));
    p.text(format!(
        "object {}: {}, material {:?}, {}",
        s.object,
        o.shape.key(),
        scene.materials[o.material].name,
        if o.two_sided {
            "two-sided"
        } else {
            "one-sided"
        }
    ));
    p.text(format!(
        "triangle {}: vertices [{}, {}, {}]",
        s.triangle, s.tri[0], s.tri[1], s.tri[2]
    ));
    for k in 0..3 {
        let w = s.world[k];
        p.dim(format!(
            "  v{k} world ({}, {}, {})",
            num(w.x),
            num(w.y),
            num(w.z)
        ));
    }
}

/// Clip space: each vertex's (x, y, w) and outcode, and what clipping did.
pub(super) fn clip_panel(p: &mut Panel, s: &Story) {
    p.head("clip space: (x, y, w) = P·V·M·p, w the distance");
    for k in 0..3 {
        let cl = s.clip[k];
        let code = s.codes[k];
        let outside = match code {
            0 => "inside".to_string(),
            _ if cl.z < 0.0 => format!(
                "behind the eye (w < 0): outside {}",
                plane_names(code).join(", ")
            ),
            _ => format!("outside {}", plane_names(code).join(", ")),
        };
        p.text(format!(
            "v{k} ({}, {}, {})  {outside}",
            num(cl.x),
            num(cl.y),
            num(cl.z)
        ));
    }
    match &s.clipping {
        ClipOutcome::Inside => p.text("every vertex inside: no clipping"),
        ClipOutcome::Rejected { planes } => {
            let names = plane_names(*planes);
            let more = if names.len() > 1 {
                format!(" (and the {} planes too)", names[1..].join(", "))
            } else {
                String::new()
            };
            p.push(
                format!("all three vertices are outside the {} plane{more}: the triangle is rejected without clipping and never reaches the fill", names[0]),
                FAIL,
            );
        }
        ClipOutcome::Clipped { planes, n } => {
            p.text(format!(
                "clipped in homogeneous space (before the divide) against {}: 3 → {n} vertices{}",
                plane_names(*planes).join(", "),
                if *n < 3 { ", nothing left" } else { "" }
            ));
            p.dim("new vertices (c…) are interpolated from the inside end toward the outside one, so a shared edge clips to the same bits");
        }
    }
}

/// The screen: the snapped vertices, the signed area and the culling
/// decision (for a polygon that reached the screen).
pub(super) fn screen_panel(p: &mut Panel, s: &Story) {
    p.head("screen: x = (x/w + 1)·W/2, y = (1 − y/w)·H/2, snapped");
    for (pt, q, name) in &s.poly {
        p.text(format!("{name} x {}", fixed(pt.x)));
        p.text(format!("   y {}   1/w {}", fixed(pt.y), num(*q)));
    }
    p.head("facing: twice the signed area of the snapped polygon");
    p.text(format!("2A = {} (1/256 px)²", s.area2));
    let verdict = if s.area2 == 0 {
        "zero: no area".to_string()
    } else if s.area2 < 0 {
        "negative: counter-clockwise in world terms, a front face".into()
    } else {
        "positive: a back face".into()
    };
    p.text(verdict);
    if s.mirrored {
        p.dim("the model matrix mirrors, so the winding is reversed");
    }
    match s.culled {
        Some(why) => p.push(format!("→ {why}"), FAIL),
        None if s.back => p.push(
            "→ a back face of a two-sided object: drawn with its normal flipped",
            PASS,
        ),
        None => p.push("→ drawn", PASS),
    }
}

fn path_text(trace: &Trace) -> String {
    let (cw, rh) = (trace.cols.1 - trace.cols.0, trace.rows.1 - trace.rows.0);
    match trace.path {
        FillPath::Empty => "no pixel centre in the bounding box: nothing to fill".into(),
        FillPath::Small => format!("the small path: the box holds {cw}×{rh} centres (at most 6×4), so no edge table is built; each edge's crossing is found by testing the box's columns, E(x) = (256x + 128 − x0)·dy − (yc − y0)·dx ≥ 0, without a division"),
        FillPath::Walk => format!("the walk: {cw}×{rh} centres in the box; edge table, active edge list and an exact integer DDA"),
    }
}

/// The edges (by first scan line), the edges left out and why, and how
/// the polygon is filled.
pub(super) fn edge_table_panel(p: &mut Panel, s: &Story, trace: &Trace, cropped: bool) {
    p.head(match trace.path {
        FillPath::Walk => "edge table: non-horizontal edges by first scan line",
        _ => "the polygon's edges",
    });
    let name = |k: usize| s.poly.get(k).map_or("?".to_string(), |v| v.2.clone());
    let n = s.poly.len();
    for (k, e) in trace.edges.iter().enumerate() {
        let (t, b) = (px(e.top), px(e.bottom));
        let dxdy = (b.x - t.x) / (b.y - t.y);
        p.push(
            format!(
                "e{k} {}→{}  rows {}..{}  dx/dy {}",
                name(e.from),
                name((e.from + 1) % n),
                e.start,
                e.end,
                num(dxdy)
            ),
            {
                let c = edge_color(k);
                [c[0], c[1], c[2]]
            },
        );
        p.dim(format!(
            "   top ({}, {})  bottom ({}, {})",
            num(t.x),
            num(t.y),
            num(b.x),
            num(b.y)
        ));
    }
    skipped_edges(p, s, trace);
    p.head("how it is filled");
    p.text(path_text(trace));
    p.text(format!(
        "scan lines {}..{} (centres at y = row + 0.5), columns {}..{}",
        trace.rows.0, trace.rows.1, trace.cols.0, trace.cols.1
    ));
    p.dim("fill rule: a pixel is in when its centre is; a centre exactly on an edge is in only for a left edge or a top edge (the top-left rule), so polygons sharing an edge cover each pixel once");
    if cropped {
        p.dim("(the polygon is large: the grid shows a crop of it)");
    }
}

/// The edges the fill leaves out: horizontal ones (with the top-left
/// rule where they run through centres) and those crossing no centre.
fn skipped_edges(p: &mut Panel, s: &Story, trace: &Trace) {
    let name = |k: usize| s.poly.get(k).map_or("?".to_string(), |v| v.2.clone());
    let n = s.poly.len();
    for (from, why) in &trace.skipped {
        let edge = format!("{}→{}", name(*from), name((from + 1) % n));
        match why {
            Skip::Horizontal => {
                let y = s.poly[*from].0.y;
                p.text(format!(
                    "{edge}: horizontal at y = {}, left out",
                    num(f64::from(y) / 256.0)
                ));
                if (i64::from(y) - 128) % 256 == 0 {
                    let row = first_row(y);
                    let top = s.poly.iter().all(|v| v.0.y >= y);
                    p.push(
                        if top {
                            format!("   it runs through the centres of row {row}: a top edge, so they are in (rows start at the first centre ≥ y_top)")
                        } else {
                            format!("   it runs through the centres of row {row}: a bottom edge, so they are out (rows stop before y_bottom)")
                        },
                        [RULE[0], RULE[1], RULE[2]],
                    );
                } else {
                    p.dim(
                        "   the half-open row ranges of its neighbours decide the rows it bounds",
                    );
                }
            }
            Skip::NoScanLine => p.text(format!("{edge}: crosses no scan line's centre, left out")),
        }
    }
}

fn crossing_text(s: &Story, trace: &Trace, c: &TraceCrossing, row: i64) -> String {
    let n = s.poly.len();
    let e = trace.edges[c.edge];
    let name = |k: usize| s.poly.get(k).map_or("?".to_string(), |v| v.2.clone());
    let edge = format!("e{} {}→{}", c.edge, name(e.from), name((e.from + 1) % n));
    match c.exact {
        Some(x) => format!(
            "{edge}: x = {} + {}/{} + 0.5 = {} → first centre {}{}",
            x.q,
            x.r,
            x.d,
            num(x.x()),
            c.x,
            if x.r == 0 { " (on it)" } else { "" }
        ),
        None => format!(
            "{edge}: x ≈ {} → first centre {} (by testing columns)",
            num(crossing_x(trace, c, row)),
            c.x
        ),
    }
}

/// The scan lines of a group (the last one in full, the others one line
/// each) and the fragments `now` they produced.
pub(super) fn line_panel(
    p: &mut Panel,
    s: &Story,
    trace: &Trace,
    group: &[TraceLine],
    now: &[Fragment],
) {
    let line = &group[group.len() - 1];
    if group.len() > 1 {
        earlier_lines(p, trace, group);
    }
    active_edges(p, s, trace, line);
    spans_and_rule(p, s, trace, line);
    let on_line: Vec<&Fragment> = now
        .iter()
        .filter(|f| i64::from(f.row) == line.row)
        .collect();
    if !on_line.is_empty() {
        depth_tests(p, s, &on_line);
    }
    match s.shading {
        Shading::Gouraud => p.dim(format!(
            "Gouraud: colours lit at the vertices, interpolated {}",
            if s.perspective {
                "perspective-correct (I/w stepped, divided by 1/w)"
            } else {
                "linearly in screen space"
            }
        )),
        Shading::Phong => {
            p.dim("Phong: position and normal interpolated, the model evaluated per pixel")
        }
        Shading::Flat => p.dim("flat: the polygon's one colour (face normal, centroid)"),
    }
}

/// One line for each scan line of the group but the last: its crossings
/// and spans.
fn earlier_lines(p: &mut Panel, trace: &Trace, group: &[TraceLine]) {
    let line = &group[group.len() - 1];
    p.head(format!("scan lines {}..={}", group[0].row, line.row));
    for l in &group[..group.len() - 1] {
        let act: Vec<String> = l
            .active
            .iter()
            .map(|c| format!("e{} {}", c.edge, num(crossing_x(trace, c, l.row))))
            .collect();
        let spans: Vec<String> = l.spans.iter().map(|(a, b)| format!("[{a}, {b})")).collect();
        p.dim(format!(
            "row {}: {} → span {}",
            l.row,
            act.join(" | "),
            if spans.is_empty() {
                "none".into()
            } else {
                spans.join(" ")
            }
        ));
    }
}

/// The scan line's edges: those entering and leaving the active edge
/// list, and each active edge's exact crossing.
fn active_edges(p: &mut Panel, s: &Story, trace: &Trace, line: &TraceLine) {
    p.head(format!(
        "scan line {}: centres at y = {}.5",
        line.row, line.row
    ));
    let entering: Vec<String> = trace
        .edges
        .iter()
        .enumerate()
        .filter(|(_, e)| e.start == line.row)
        .map(|(k, _)| format!("e{k}"))
        .collect();
    let leaving: Vec<String> = trace
        .edges
        .iter()
        .enumerate()
        .filter(|(_, e)| e.end == line.row)
        .map(|(k, _)| format!("e{k}"))
        .collect();
    if trace.path == FillPath::Walk {
        if !entering.is_empty() {
            p.dim(format!(
                "added from the edge table: {}",
                entering.join(", ")
            ));
        }
        if !leaving.is_empty() {
            p.dim(format!("dropped (ended): {}", leaving.join(", ")));
        }
    }
    p.text(if trace.path == FillPath::Walk {
        "active edge list, sorted by crossing:"
    } else {
        "crossings (small path):"
    });
    for c in &line.active {
        let col = edge_color(c.edge);
        p.push(
            format!("  {}", crossing_text(s, trace, c, line.row)),
            [col[0], col[1], col[2]],
        );
    }
}

/// The scan line's spans, and the top-left rule where a centre lies
/// exactly on an edge.
fn spans_and_rule(p: &mut Panel, s: &Story, trace: &Trace, line: &TraceLine) {
    if line.spans.is_empty() {
        p.text("no span: the crossings enclose no centre");
    }
    for &(a, b) in &line.spans {
        p.text(format!(
            "span [{a}, {b}): {} pixel{}, centres x + 0.5 in [{a}.5, {b})",
            b - a,
            if b - a == 1 { "" } else { "s" }
        ));
    }
    if line
        .active
        .iter()
        .any(|c| c.x < 0 || c.x > i64::from(s.after.width))
    {
        p.dim(format!(
            "(crossings beyond the image are clamped to its columns 0..{})",
            s.after.width
        ));
    }
    // The top-left rule where a centre is exactly on an edge.
    for (k, c) in line.active.iter().enumerate() {
        if c.on_centre() {
            let left = k % 2 == 0;
            p.push(
                format!(
                    "top-left rule: centre ({}, {}) lies on e{}: a {} edge, so it is {}",
                    c.x,
                    line.row,
                    c.edge,
                    if left { "left" } else { "right" },
                    if left { "in" } else { "out" }
                ),
                [RULE[0], RULE[1], RULE[2]],
            );
        }
    }
    if line.row == trace.rows.0
        && trace.skipped.iter().any(|(f, w)| {
            *w == Skip::Horizontal
                && (i64::from(s.poly[*f].0.y) - 128) % 256 == 0
                && first_row(s.poly[*f].0.y) == line.row
        })
    {
        p.push(
            "top-left rule: this row's centres lie on the horizontal top edge: in",
            [RULE[0], RULE[1], RULE[2]],
        );
    }
}

/// One depth test's line: 1/w against the stored depth, the verdict and
/// the interpolated value.
fn depth_test_text(s: &Story, f: &Fragment) -> (String, [u8; 3]) {
    let stored = if f.stored > 0.0 {
        num(f64::from(f.stored))
    } else {
        "0 (empty)".into()
    };
    let (op, verdict) = if f.pass {
        (">", "pass")
    } else {
        ("≤", "fail")
    };
    let value = match s.shading {
        Shading::Gouraud => format!(
            "  I ({}, {}, {})",
            num(f.value.x),
            num(f.value.y),
            num(f.value.z)
        ),
        Shading::Phong => {
            let n = f.value.try_normalize().unwrap_or_default();
            format!("  N ({}, {}, {})", num(n.x), num(n.y), num(n.z))
        }
        Shading::Flat => String::new(),
    };
    (
        format!("  x {}: {} {op} {stored} {verdict}{value}", f.x, num(f.q),),
        if f.pass { PASS } else { FAIL },
    )
}

/// The depth tests of the scan line's fragments (the middle of a long
/// line left out), and how many passed.
fn depth_tests(p: &mut Panel, s: &Story, on_line: &[&Fragment]) {
    p.text("depth test (1/w as f32 > stored; larger is nearer):");
    let n = on_line.len();
    for (i, f) in on_line.iter().enumerate() {
        if n > 12 && i == 5 {
            p.dim(format!("  … {} more …", n - 10));
        }
        if n > 12 && (5..n - 5).contains(&i) {
            continue;
        }
        let (t, col) = depth_test_text(s, f);
        p.push(t, col);
    }
    let pass = on_line.iter().filter(|f| f.pass).count();
    p.dim(format!("{pass} passed, {} failed", n - pass));
}

/// Every fragment the polygon produced: covered, passed, failed, still
/// visible.
pub(super) fn summary_panel(p: &mut Panel, s: &Story, trace: &Trace) {
    p.head("summary");
    let n = s.fragments.len();
    let pass = s.fragments.iter().filter(|f| f.pass).count();
    p.text(format!(
        "{} scan lines, {} spans, {n} pixels covered",
        trace.lines.len(),
        trace.spans().len()
    ));
    p.push(
        format!("{pass} passed the depth test and were written"),
        PASS,
    );
    if n > pass {
        p.push(
            format!("{} failed: something nearer was already there", n - pass),
            FAIL,
        );
    }
    let w = s.after.width as usize;
    let visible = s
        .fragments
        .iter()
        .filter(|f| f.pass && s.after.depth[f.row as usize * w + f.x as usize] == f.q as f32)
        .count();
    p.text(format!(
        "{visible} of them are still visible in the finished image"
    ));
    if visible < pass {
        p.dim("(later polygons nearer to the eye covered the rest)");
    }
    if s.shading != Shading::Flat {
        p.dim("the plots: the interpolated values and the depth along every span");
    }
    p.dim("shadow masks, if any, are applied after the fill: see --stage shadows");
}
