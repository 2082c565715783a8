//! The study's figure: RMSE against time, both on log axes, one marker
//! per setting, the Pareto frontier as a staircase, drawn with the
//! plotting kit ([`crate::plot`]).
//!
//! The first varied key's values are told apart by colour, the second's
//! by marker shape; further keys' values label each marker (joined by
//! `/`; right of it, else left, else not at all where labels would
//! overlap), and the points that differ only in the last key are joined by a
//! thin line in their colour, in the order of that key's values, so that
//! a trend along it (more segments, say) reads as a path. A setting with
//! no error (RMSE 0) has no place on a log axis and is left out of the
//! plot (the tables keep it).
//!
//! What it does not do: write the file (the parent module saves it).

use image::RgbImage;

use super::Study;
use crate::error::Result;
use crate::plot::{
    pareto_front, steps, Aspect, Axes, Axis, Figure, Header, Legend, Line, Marker, Rect, Sample,
    Scale, Shape,
};

/// The figure's width in pixels.
pub const FIGURE_WIDTH: u32 = 1200;
/// The figure's height in pixels.
pub const FIGURE_HEIGHT: u32 = 800;

/// Colours of the first key's values, in order (then again).
const COLOURS: [[u8; 3]; 8] = [
    [31, 78, 156],
    [200, 82, 0],
    [30, 123, 58],
    [176, 40, 110],
    [120, 80, 40],
    [0, 140, 150],
    [110, 60, 170],
    [90, 90, 90],
];

/// Shapes of the second key's values, in order (then again).
const SHAPES: [Shape; 5] = [
    Shape::Circle,
    Shape::Square,
    Shape::Triangle,
    Shape::Diamond,
    Shape::Cross,
];

/// The frontier's colour.
const FRONT: [u8; 3] = [20, 20, 20];

/// A value's index among its key's values, in order of first appearance.
fn index_of(values: &mut Vec<String>, v: &str) -> usize {
    values.iter().position(|w| w == v).unwrap_or_else(|| {
        values.push(v.to_string());
        values.len() - 1
    })
}

/// Each row's colour and shape index, and the distinct values of the
/// first two keys.
fn encoding(study: &Study) -> (Vec<(usize, usize)>, [Vec<String>; 2]) {
    let mut distinct: [Vec<String>; 2] = Default::default();
    let codes = study
        .rows
        .iter()
        .map(|r| {
            let c = r
                .values
                .first()
                .map_or(0, |v| index_of(&mut distinct[0], v));
            let s = r.values.get(1).map_or(0, |v| index_of(&mut distinct[1], v));
            (c, s)
        })
        .collect();
    (codes, distinct)
}

fn legend(study: &Study, distinct: &[Vec<String>; 2], size: f32, lw: f32) -> Legend {
    let mut legend = Legend::default();
    for (i, v) in distinct[0].iter().enumerate() {
        let m = Marker {
            shape: Shape::Circle,
            color: COLOURS[i % COLOURS.len()],
            size,
        };
        legend.push(Sample::Marker(m), format!("{} = {v}", study.keys[0]));
    }
    for (i, v) in distinct[1].iter().enumerate() {
        let m = Marker {
            shape: SHAPES[i % SHAPES.len()],
            color: [90, 90, 90],
            size,
        };
        legend.push(Sample::Marker(m), format!("{} = {v}", study.keys[1]));
    }
    let front = Line {
        color: FRONT,
        width: lw,
        dash: Some(lw * 3.0),
    };
    legend.push(Sample::Line(front), "Pareto frontier");
    legend
}

/// The lines joining settings that differ only in the last key (three
/// keys or more): each a list of row indices, in row order.
fn paths(study: &Study) -> Vec<Vec<usize>> {
    if study.keys.len() < 3 {
        return Vec::new();
    }
    let mut groups: Vec<(Vec<String>, Vec<usize>)> = Vec::new();
    for (i, r) in study.rows.iter().enumerate() {
        let head = r.values[..r.values.len() - 1].to_vec();
        match groups.iter_mut().find(|(h, _)| *h == head) {
            Some((_, list)) => list.push(i),
            None => groups.push((head, vec![i])),
        }
    }
    groups.into_iter().map(|(_, list)| list).collect()
}

/// The title and the parameters under it.
fn header(study: &Study, title: &str) -> Header {
    let plural = |n: usize| if n == 1 { "" } else { "s" };
    let mut parts = vec![
        format!("{} settings", study.rows.len()),
        format!(
            "median of {} run{}, {} thread{}",
            study.runs,
            plural(study.runs),
            study.threads,
            plural(study.threads)
        ),
    ];
    if let [_, _, rest @ ..] = study.keys.as_slice() {
        if let Some(last) = rest.last() {
            parts.push(format!("labels: {}", rest.join(" / ")));
            parts.push(format!("thin lines join the {last} values in order"));
        }
    }
    Header {
        title: format!("Error against time: {title}"),
        parts,
    }
}

/// Where each marker's label goes: right of the marker, else left of it,
/// else nowhere, so that no two labels overlap (in row order, so the
/// same labels win on every run) and none leaves the plot area.
fn place_labels<'a>(
    ax: &Axes,
    pts: &[(f64, f64)],
    labels: &'a [String],
    size: f32,
    st: &crate::plot::Style,
) -> Vec<(&'a str, Rect)> {
    let area = ax.area;
    let inside = |r: &Rect| {
        r.x >= area.x && r.right() <= area.right() && r.y >= area.y && r.bottom() <= area.bottom()
    };
    let mut placed: Vec<(&str, Rect)> = Vec::new();
    for (p, label) in pts.iter().zip(labels) {
        let Some((px, py)) = ax.point(*p) else {
            continue;
        };
        let (w, h) = (st.text_width(label), st.ch());
        let y = (py - h * 0.5).round();
        let right = Rect {
            x: (px + size * 1.4).round(),
            y,
            w,
            h,
        };
        let left = Rect {
            x: (px - size * 1.4 - w).round(),
            ..right
        };
        let free = |r: &Rect| inside(r) && !placed.iter().any(|(_, q)| q.overlaps(r));
        if let Some(r) = [right, left].into_iter().find(|r| free(r)) {
            placed.push((label, r));
        }
    }
    placed
}

/// Draws the figure of a study; `title` names the scene.
pub fn figure(study: &Study, title: &str) -> Result<RgbImage> {
    let mut fig = Figure::new(FIGURE_WIDTH, FIGURE_HEIGHT)?;
    let st = fig.style();
    let pts: Vec<(f64, f64)> = study
        .rows
        .iter()
        .map(|r| (r.time_ms, r.error.rmse))
        .collect();
    let times: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let errors: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let bits = study.rows.first().map_or(8, |r| r.error.bit_depth);
    let x = Axis::fit(Scale::Log, &times, "time (preparation and frame)").with_unit("ms");
    let y = Axis::fit(Scale::Log, &errors, "RMSE").with_unit(&format!("{bits}-bit levels"));
    let mut panels = vec![Axes::new(
        &format!("RMSE against the reference: {}", study.reference),
        x,
        y,
    )];
    let header = header(study, title);
    let (codes, distinct) = encoding(study);
    let size = st.marker_size() * 1.3;
    let legend = legend(study, &distinct, size, st.line_width());
    let lay = fig.layout(&header, &mut panels, &legend, Aspect::Fill);
    let ax = panels[0].clone();
    fig.draw(&lay, &panels, &legend, |f, _| {
        for path in paths(study) {
            let line = Line {
                color: COLOURS[codes[path[0]].0 % COLOURS.len()],
                width: st.line_width() * 0.4,
                dash: None,
            };
            let along: Vec<(f64, f64)> = path.iter().map(|&i| pts[i]).collect();
            f.line(&ax, &along, line);
        }
        let front: Vec<(f64, f64)> = pareto_front(&pts)
            .into_iter()
            .map(|i| pts[i])
            .filter(|p| p.1 > 0.0)
            .collect();
        let lw = st.line_width();
        let dash = Some(lw * 3.0);
        f.line(
            &ax,
            &steps(&front),
            Line {
                color: FRONT,
                width: lw,
                dash,
            },
        );
        for (i, &p) in pts.iter().enumerate() {
            let (c, s) = codes[i];
            let m = Marker {
                shape: SHAPES[s % SHAPES.len()],
                color: COLOURS[c % COLOURS.len()],
                size,
            };
            f.markers(&ax, &[p], m);
        }
        if study.keys.len() > 2 {
            let labels: Vec<String> = study.rows.iter().map(|r| r.values[2..].join("/")).collect();
            for (label, r) in place_labels(&ax, &pts, &labels, size, &st) {
                f.text(r.x, r.y, label, crate::plot::ink::TEXT);
            }
        }
    });
    Ok(fig.into_rgb())
}

#[cfg(test)]
mod tests {
    use super::super::{ErrorMetrics, Row, Stages};
    use super::*;

    fn study(keys: &[&str], rows: &[(&[&str], f64, f64)]) -> Study {
        Study {
            keys: keys.iter().map(|k| (*k).to_string()).collect(),
            rows: rows
                .iter()
                .map(|(v, t, e)| Row {
                    values: v.iter().map(|s| (*s).to_string()).collect(),
                    time_ms: *t,
                    error: ErrorMetrics {
                        bit_depth: 8,
                        rmse: *e,
                        mean_abs: *e,
                        max_abs: 1,
                        p99: 1,
                        psnr: 40.0,
                        over_1_level: 0.0,
                        lit_differs: None,
                    },
                    triangles: 1,
                    stages: Stages::default(),
                })
                .collect(),
            reference: "exact".into(),
            references: 1,
            runs: 1,
            threads: 1,
        }
    }

    #[test]
    fn paths_join_the_last_key() {
        let s = study(
            &["a", "b", "c"],
            &[
                (&["x", "1", "8"], 1.0, 3.0),
                (&["x", "1", "16"], 2.0, 2.0),
                (&["x", "2", "8"], 3.0, 1.0),
                (&["x", "2", "16"], 4.0, 0.5),
            ],
        );
        assert_eq!(paths(&s), [vec![0, 1], vec![2, 3]]);
        assert!(paths(&study(&["a"], &[(&["x"], 1.0, 1.0)])).is_empty());
        let (codes, distinct) = encoding(&s);
        assert_eq!(codes, [(0, 0), (0, 0), (0, 1), (0, 1)]);
        assert_eq!(distinct[1], ["1", "2"]);
    }

    #[test]
    fn the_figure_is_drawn_and_deterministic() {
        let s = study(
            &["shading", "segments"],
            &[
                (&["flat", "8"], 1.0, 9.0),
                (&["flat", "64"], 4.0, 3.0),
                (&["phong", "8"], 2.0, 0.0),
                (&["phong", "64"], 8.0, 0.4),
            ],
        );
        let a = figure(&s, "scene").unwrap();
        assert_eq!(a.dimensions(), (FIGURE_WIDTH, FIGURE_HEIGHT));
        assert_eq!(a, figure(&s, "scene").unwrap());
        // Both colours of the first key are drawn.
        for c in &COLOURS[..2] {
            assert!(a.pixels().any(|p| p.0 == *c), "{c:?}");
        }
        assert!(!a.pixels().any(|p| p.0 == COLOURS[2]));
    }
}
