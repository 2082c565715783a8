//! Tracing the scanline fill: what [`super::fill_polygon`] does, recorded.
//!
//! The fill takes an observer; the renderer's is [`NoTrace`], whose empty
//! inlined methods compile away, so the pixel path pays nothing. The
//! [`Tracer`] of [`super::trace_polygon`] mirrors the fill's own edge table
//! and active edge list (it is told every insertion, activation, drop and
//! swap) and copies each scan line's crossings as the fill computed them.
//! There is no second rasterizer here: every number in a [`Trace`] is one
//! the fill itself used.
//!
//! What it does not do: interpolation, depth or shading (the caller's), or
//! any drawing (module `explain`).

use super::{first_row, ActiveEdge, Point, TableEdge};

/// Which of the fill's paths a polygon took.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FillPath {
    /// No pixel centre lies in the polygon's bounding box (clamped to the
    /// rows and columns asked for), or it has fewer than 3 vertices:
    /// nothing is filled.
    Empty,
    /// The division-free small-polygon path: at most 6 centres wide and 4
    /// scan lines tall, so each edge's crossing is found by testing the
    /// box's few columns against the edge function, with no edge table.
    Small,
    /// The general walk: edge table, active edge list, integer DDA.
    Walk,
}

/// Why an edge of the polygon never entered the edge table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Skip {
    /// A horizontal edge: the half-open scan-line ranges of its neighbours
    /// already decide the rows it bounds (a top edge's centres are in, a
    /// bottom edge's out).
    Horizontal,
    /// The edge crosses no pixel centre's scan line within the rows.
    NoScanLine,
}

/// An edge of the polygon as the fill set it up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TraceEdge {
    /// The polygon's edge from vertex `from` to vertex `from + 1` (mod n).
    pub from: usize,
    /// Its upper end (smaller y), snapped.
    pub top: Point,
    /// Its lower end, snapped.
    pub bottom: Point,
    /// First scan line it is active on.
    pub start: i64,
    /// First scan line past it.
    pub end: i64,
}

/// The exact crossing of an edge with a scan line's centre line, as the
/// integer DDA holds it: crossing − ½ = `q + r/d` pixels, 0 ≤ r < d.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exact {
    /// Whole part.
    pub q: i64,
    /// Remainder, in [0, d).
    pub r: i64,
    /// Denominator, 256·dy.
    pub d: i64,
}

impl Exact {
    /// The crossing in pixels (for drawing; the fill never uses floats).
    #[must_use]
    pub fn x(&self) -> f64 {
        self.q as f64 + self.r as f64 / self.d as f64 + 0.5
    }
}

/// One active edge on one scan line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TraceCrossing {
    /// Index into [`Trace::edges`].
    pub edge: usize,
    /// The first pixel whose centre is at or right of the crossing: a span
    /// starts here at a left edge and stops before it at a right edge. On
    /// the small path it is clamped to the bounding box's columns.
    pub x: i64,
    /// The DDA's exact crossing (the walk); `None` on the small path,
    /// which finds `x` by testing columns instead.
    pub exact: Option<Exact>,
}

impl TraceCrossing {
    /// Whether the crossing is exactly on the pixel centre `x` (r = 0): the
    /// top-left rule then gives that centre to the span starting there
    /// (a left edge) and not to the span ending there (a right edge).
    #[must_use]
    pub fn on_centre(&self) -> bool {
        self.exact.is_some_and(|e| e.r == 0)
    }
}

/// One scan line of the fill.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TraceLine {
    /// The scan line (pixel centres at y = row + ½).
    pub row: i64,
    /// The active edges sorted by crossing, as the fill paired them.
    pub active: Vec<TraceCrossing>,
    /// The spans `[x0, x1)` emitted on this line.
    pub spans: Vec<(i32, i32)>,
}

/// What one polygon's fill did (see [`super::trace_polygon`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Trace {
    /// The path taken.
    pub path: FillPath,
    /// Scan lines considered, `[first, end)`: the polygon's rows clamped to
    /// the rows asked for.
    pub rows: (i64, i64),
    /// Columns of pixel centres in the bounding box, clamped to the image.
    pub cols: (i64, i64),
    /// The edge table in its order (sorted by first scan line) for the
    /// walk; the edges met on the small path in polygon order.
    pub edges: Vec<TraceEdge>,
    /// Edges left out, by the index of their first vertex.
    pub skipped: Vec<(usize, Skip)>,
    /// Every scan line that had active edges, top to bottom.
    pub lines: Vec<TraceLine>,
}

impl Trace {
    /// Every span as `(row, x0, x1)`, in the order the fill emitted them.
    #[must_use]
    pub fn spans(&self) -> Vec<(i32, i32, i32)> {
        self.lines
            .iter()
            .flat_map(|l| l.spans.iter().map(move |&(a, b)| (l.row as i32, a, b)))
            .collect()
    }
}

/// What the fill tells its observer. Every method defaults to nothing.
pub(super) trait Observer {
    #[inline(always)]
    fn bounds(&mut self, _path: FillPath, _rows: (i64, i64), _cols: (i64, i64)) {}
    #[inline(always)]
    fn table_insert(&mut self, _at: usize, _from: usize, _e: &TableEdge) {}
    #[inline(always)]
    fn skipped(&mut self, _from: usize, _why: Skip) {}
    #[inline(always)]
    fn activated(&mut self, _slot: usize, _table_index: usize) {}
    #[inline(always)]
    fn dropped(&mut self, _slot: usize, _last: usize) {}
    #[inline(always)]
    fn swapped(&mut self, _a: usize, _b: usize) {}
    #[inline(always)]
    fn scan_line(&mut self, _row: i64, _ael: &[ActiveEdge]) {}
    #[inline(always)]
    fn small_crossing(&mut self, _row: i64, _from: usize, _on: bool, _x: i64) {}
}

/// The renderer's observer: sees nothing, costs nothing.
pub(super) struct NoTrace;

impl Observer for NoTrace {}

/// Records a [`Trace`], mirroring the fill's tables.
pub(super) struct Tracer {
    pub(super) trace: Trace,
    /// The edge table as (first vertex, edge), in table order.
    pub(super) table: Vec<(usize, TableEdge)>,
    /// The active edge list as indices into `table`.
    pub(super) ael: Vec<usize>,
    pub(super) pts: Vec<Point>,
}

impl Tracer {
    /// The trace, with the emitted spans `(row, x0, x1)` filed by line.
    pub(super) fn finish(mut self, spans: &[(i32, i32, i32)]) -> Trace {
        if self.trace.path == FillPath::Walk {
            self.trace.edges = self
                .table
                .iter()
                .map(|(from, e)| TraceEdge {
                    from: *from,
                    top: e.top,
                    bottom: e.bottom,
                    start: e.start,
                    end: e.end,
                })
                .collect();
        }
        for line in &mut self.trace.lines {
            line.active.sort_by_key(|c| (c.x, c.edge));
        }
        for &(row, x0, x1) in spans {
            if let Some(l) = self
                .trace
                .lines
                .iter_mut()
                .find(|l| l.row == i64::from(row))
            {
                l.spans.push((x0, x1));
            }
        }
        self.trace
    }

    fn line(&mut self, row: i64) -> &mut TraceLine {
        if self.trace.lines.last().is_none_or(|l| l.row != row) {
            self.trace.lines.push(TraceLine {
                row,
                active: Vec::new(),
                spans: Vec::new(),
            });
        }
        let last = self.trace.lines.len() - 1;
        &mut self.trace.lines[last]
    }
}

impl Observer for Tracer {
    fn bounds(&mut self, path: FillPath, rows: (i64, i64), cols: (i64, i64)) {
        self.trace.path = path;
        self.trace.rows = rows;
        self.trace.cols = cols;
    }

    fn table_insert(&mut self, at: usize, from: usize, e: &TableEdge) {
        self.table.insert(at, (from, *e));
    }

    fn skipped(&mut self, from: usize, why: Skip) {
        if !self.trace.skipped.iter().any(|(f, _)| *f == from) {
            self.trace.skipped.push((from, why));
        }
    }

    fn activated(&mut self, slot: usize, table_index: usize) {
        self.ael.truncate(slot);
        self.ael.push(table_index);
    }

    fn dropped(&mut self, slot: usize, last: usize) {
        self.ael[slot] = self.ael[last];
        self.ael.truncate(last);
    }

    fn swapped(&mut self, a: usize, b: usize) {
        self.ael.swap(a, b);
    }

    fn scan_line(&mut self, row: i64, ael: &[ActiveEdge]) {
        let active = ael
            .iter()
            .zip(&self.ael)
            .map(|(e, &edge)| TraceCrossing {
                edge,
                x: e.crossing(),
                exact: Some(Exact {
                    q: e.q,
                    r: e.r,
                    d: e.d,
                }),
            })
            .collect();
        self.line(row).active = active;
    }

    fn small_crossing(&mut self, row: i64, from: usize, on: bool, x: i64) {
        let n = self.pts.len();
        let (a, b) = (
            self.pts[from],
            self.pts[if from + 1 == n { 0 } else { from + 1 }],
        );
        self.line(row);
        if !on {
            if a.y == b.y {
                self.skipped(from, Skip::Horizontal);
            }
            return;
        }
        let (top, bottom) = if a.y < b.y { (a, b) } else { (b, a) };
        let edge = match self.trace.edges.iter().position(|e| e.from == from) {
            Some(k) => k,
            None => {
                self.trace.edges.push(TraceEdge {
                    from,
                    top,
                    bottom,
                    start: first_row(top.y),
                    end: first_row(bottom.y),
                });
                self.trace.edges.len() - 1
            }
        };
        self.line(row).active.push(TraceCrossing {
            edge,
            x,
            exact: None,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::{fill_polygon, snap, trace_polygon, Point};
    use super::*;

    fn px(x: f64, y: f64) -> Point {
        Point {
            x: snap(x),
            y: snap(y),
        }
    }

    #[test]
    fn trace_spans_are_the_fill_spans() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut paths = [0usize; 3];
        for k in 0..3000 {
            let scale = [3.0, 9.0, 40.0][k % 3];
            let n = 3 + k % 4;
            let pts: Vec<Point> = (0..n).map(|_| px(rnd() * scale, rnd() * scale)).collect();
            let mut want = vec![];
            fill_polygon(&pts, (0, 48), 48, |y, a, b| want.push((y, a, b)));
            let t = trace_polygon(&pts, (0, 48), 48);
            assert_eq!(t.spans(), want, "{pts:?}");
            paths[t.path as usize] += 1;
            // Every line's spans pair up its sorted crossings.
            for line in &t.lines {
                for c in &line.active {
                    let e = t.edges[c.edge];
                    assert!(e.start <= line.row && line.row < e.end);
                    if let Some(x) = c.exact {
                        assert!(x.r >= 0 && x.r < x.d);
                        assert_eq!(c.x, x.q + i64::from(x.r > 0));
                    }
                }
            }
        }
        assert!(paths.iter().all(|&p| p > 50), "{paths:?}");
    }

    #[test]
    fn horizontal_edges_are_skipped_and_named() {
        let pts = [px(1.0, 1.0), px(20.0, 1.0), px(1.0, 12.0)];
        let t = trace_polygon(&pts, (0, 16), 32);
        assert_eq!(t.path, FillPath::Walk);
        assert_eq!(t.skipped, vec![(0, Skip::Horizontal)]);
        assert_eq!(
            t.edges.iter().map(|e| e.from).collect::<Vec<_>>(),
            vec![1, 2]
        );
        let small = trace_polygon(&[px(1.0, 1.0), px(4.0, 1.0), px(1.0, 3.0)], (0, 16), 32);
        assert_eq!(small.path, FillPath::Small);
        assert_eq!(small.skipped, vec![(0, Skip::Horizontal)]);
        assert!(small.lines.iter().all(|l| l.active.len() == 2));
    }

    #[test]
    fn a_centre_on_an_edge_is_exact() {
        // The left edge x = 2.5 passes through the centres of column 2.
        let pts = [px(2.5, 0.0), px(12.5, 0.0), px(12.5, 9.0), px(2.5, 9.0)];
        let t = trace_polygon(&pts, (0, 16), 32);
        let line = &t.lines[0];
        assert!(line.active[0].on_centre() && line.active[1].on_centre());
        assert_eq!(line.spans, vec![(2, 12)]);
    }
}
