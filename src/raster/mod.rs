//! Scan conversion: fixed-point snapping and the classic scanline fill.
//!
//! ```text
//!  polygon (snapped, 24.8 fixed point)
//!      │  edge table: non-horizontal edges bucketed by first scan line
//!      ▼
//!  for each scan line j (pixel centres at y = j + ½):
//!      add edges starting at j to the active edge list (AEL),
//!      drop edges ending at j, sort the AEL by crossing,
//!      emit spans [x_left, x_right) between pairs of crossings,
//!      step every active edge's crossing by one scan line (integer DDA)
//! ```
//!
//! Vertices are snapped to a grid of 1/256 pixel ([`SUBPIXEL_BITS`] = 8
//! fractional bits). Edge crossings are exact rationals computed with
//! integers only, so two polygons sharing an edge get the same crossing on
//! every scan line, whichever band of rows starts the walk.
//!
//! Fill rule (top-left, pixel centres): a pixel belongs to a polygon when
//! its centre is inside; a centre exactly on an edge belongs to the polygon
//! only if the edge is a left edge or a top (horizontal, interior below)
//! edge. Scan-line ranges are half open, [first centre ≥ y_top, centre <
//! y_bottom), and spans are [first centre ≥ x_left, centre < x_right), which
//! is exactly that rule: triangles that tile a region cover each pixel
//! once, with no cracks and no double writes.
//!
//! [`trace_polygon`] runs the same fill with an observer attached and
//! records what it did (edge table, active edge list with each exact
//! crossing, spans) for teaching; the renderer's observer does nothing and
//! compiles away (module `trace`).
//!
//! What it does not do: interpolation (module [`interp`]), depth testing
//! or shading (the caller's `emit` does), clipping (module `clip`, done
//! before: every coordinate here is within the guard band).

pub mod interp;
mod trace;

pub use trace::{Exact, FillPath, Skip, Trace, TraceCrossing, TraceEdge, TraceLine};
use trace::{NoTrace, Observer, Tracer};

/// Fractional bits of the subpixel grid.
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in fixed point.
pub const ONE: i64 = 1 << SUBPIXEL_BITS;
const HALF: i64 = ONE / 2;

/// The most vertices of a polygon the fill accepts.
pub const MAX_VERTICES: usize = 16;

/// Snaps a screen coordinate in pixels to the fixed-point grid (round to
/// nearest, ties away from zero). The caller guarantees |v| is within the
/// guard band (2^21 pixels), so the result fits comfortably.
#[inline]
#[must_use]
pub fn snap(v: f64) -> i32 {
    // Round half away from zero without a libm call: |x| < 2^30, so
    // |x| + 0.5 is exact in f64 and truncation is the floor.
    let x = v * ONE as f64;
    if x >= 0.0 {
        (x + 0.5) as i32
    } else {
        -((0.5 - x) as i32)
    }
}

/// A snapped vertex position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Point {
    /// x in 1/256 pixel.
    pub x: i32,
    /// y in 1/256 pixel, downward.
    pub y: i32,
}

/// The index after `i` around a polygon of `n` vertices (no division).
#[inline]
fn next(i: usize, n: usize) -> usize {
    if i + 1 == n {
        0
    } else {
        i + 1
    }
}

/// Twice the signed area of a polygon in fixed-point units (shoelace).
/// Negative for counter-clockwise polygons in y-up terms, that is
/// clockwise on screen as seen with y pointing down... see [`is_front`].
#[inline]
#[must_use]
pub fn signed_area2(pts: &[Point]) -> i128 {
    if pts.len() == 3 {
        // Edge vectors below 2^31, products below 2^62: exact in i64.
        let (a, b, c) = (pts[0], pts[1], pts[2]);
        let (ex, ey) = (
            i64::from(b.x) - i64::from(a.x),
            i64::from(b.y) - i64::from(a.y),
        );
        let (fx, fy) = (
            i64::from(c.x) - i64::from(a.x),
            i64::from(c.y) - i64::from(a.y),
        );
        return i128::from(ex * fy - fx * ey);
    }
    let mut a: i128 = 0;
    for i in 0..pts.len() {
        let p = pts[i];
        let q = pts[next(i, pts.len())];
        a += i128::from(p.x) * i128::from(q.y) - i128::from(q.x) * i128::from(p.y);
    }
    a
}

/// Whether a polygon whose world-space winding is counter-clockwise (front)
/// appears so on screen: with y pointing down, a front face has negative
/// shoelace area.
#[inline]
#[must_use]
pub fn is_front(area2: i128) -> bool {
    area2 < 0
}

/// The first scan line whose pixel centre is at or below fixed-point `y`.
/// A polygon spanning `ymin..ymax` covers scan lines
/// `first_row(ymin)..first_row(ymax)`.
#[inline]
#[must_use]
pub fn first_row(y: i32) -> i64 {
    // ceil((y − ½)/1) in pixels = −floor((½ − y)/256); an arithmetic shift
    // is the floor division by 256 for negative numbers too.
    -((HALF - i64::from(y)) >> SUBPIXEL_BITS)
}

/// Exact floor division n = q·d + r, 0 ≤ r < d, for d > 0: a quotient
/// estimated in f64 (cheaper than a 64-bit integer division, within a few
/// units of the truth since |n| < 2^63) and corrected with exact integer
/// arithmetic, so the result is the same bits as `div_euclid`.
#[inline]
fn floor_div(n: i64, d: i64) -> (i64, i64) {
    // Truncation instead of floor (no libm call); the loops fix it up.
    let mut q = (n as f64 / d as f64) as i64;
    // |q·d − n| is at most a few d, far from overflow: |n| < 2^63 − 2^61.
    let mut r = n - q * d;
    while r < 0 {
        q -= 1;
        r += d;
    }
    while r >= d {
        q += 1;
        r -= d;
    }
    (q, r)
}

/// One edge being walked down the scan lines: the first pixel whose centre
/// is at or right of the edge's crossing is `q + (r > 0)`.
#[derive(Debug, Clone, Copy)]
struct ActiveEdge {
    /// floor(N / d) where N/d is the crossing minus ½ pixel, in pixels.
    q: i64,
    /// N mod d, in [0, d).
    r: i64,
    /// Per-scan-line step of q.
    qs: i64,
    /// Per-scan-line step of r.
    rs: i64,
    /// Denominator 256·dy.
    d: i64,
    /// First scan line past the edge.
    end: i64,
}

impl ActiveEdge {
    /// The edge from `top` to `bottom` (top.y < bottom.y) positioned at
    /// scan line `row`; `steps` says whether it will be stepped at all.
    #[inline]
    fn new(top: Point, bottom: Point, row: i64, end: i64) -> Self {
        let dy = i64::from(bottom.y) - i64::from(top.y);
        let dx = i64::from(bottom.x) - i64::from(top.x);
        let d = ONE * dy;
        let yc = row * ONE + HALF;
        // N = (x0 − ½)·dy + (yc − y0)·dx; crossing − ½ = N / (256·dy) pixels.
        // The guard band keeps |x|, |y| < 2^30 (fixed point) and the row
        // within the image, so |x0 − ½|·dy < 2^61 and |yc − y0|·|dx| < 2^62:
        // the sum fits in i64.
        let n = (i64::from(top.x) - HALF) * dy + (yc - i64::from(top.y)) * dx;
        let (q, r) = floor_div(n, d);
        let (qs, rs) = if end - row > 1 {
            floor_div(ONE * dx, d)
        } else {
            (0, 0)
        };
        ActiveEdge {
            q,
            r,
            qs,
            rs,
            d,
            end,
        }
    }

    #[inline]
    fn crossing(&self) -> i64 {
        self.q + i64::from(self.r > 0)
    }

    #[inline]
    fn step(&mut self) {
        // Branch-free: the carry follows the slope's fraction, which no
        // predictor can guess.
        self.q += self.qs;
        self.r += self.rs;
        let carry = i64::from(self.r >= self.d);
        self.r -= carry * self.d;
        self.q += carry;
    }
}

/// An edge of the edge table, before it becomes active.
#[derive(Debug, Clone, Copy)]
struct TableEdge {
    top: Point,
    bottom: Point,
    start: i64,
    end: i64,
}

/// Scan-converts a polygon (any winding, even-odd rule; convex polygons
/// are the usual input) within scan lines `rows.0..rows.1` and columns
/// `0..width`, calling `emit(row, x0, x1)` for every non-empty span of
/// pixels `x0..x1` in top-to-bottom, left-to-right order.
///
/// ```
/// use scanline::internals::{fill_polygon, Point};
/// // A 4×2 pixel rectangle from (1, 1) to (5, 3) in pixels.
/// let p = |x: i32, y: i32| Point { x: x * 256, y: y * 256 };
/// let mut spans = vec![];
/// fill_polygon(&[p(1, 1), p(5, 1), p(5, 3), p(1, 3)], (0, 10), 10, |y, a, b| spans.push((y, a, b)));
/// assert_eq!(spans, vec![(1, 1, 5), (2, 1, 5)]);
/// ```
// `#[inline]`: each caller's module gets its own copy, so the renderer's
// fill inlines it whichever codegen unit the raster module lands in.
#[inline]
pub fn fill_polygon(pts: &[Point], rows: (i32, i32), width: i32, emit: impl FnMut(i32, i32, i32)) {
    if pts.len() <= 3 {
        fill::<3, _>(pts, rows, width, emit, &mut NoTrace);
    } else {
        fill::<MAX_VERTICES, _>(pts, rows, width, emit, &mut NoTrace);
    }
}

/// Scan-converts a polygon exactly as [`fill_polygon`] does (the same
/// code, with an observer attached) and records what the fill did: the
/// path it took, the edge table, the active edge list of every scan line
/// with each edge's exact crossing, and the spans. For teaching
/// (`scanline explain`) and tests; the renderer never traces.
///
/// ```
/// use scanline::internals::{trace_polygon, FillPath, Point};
/// let p = |x: i32, y: i32| Point { x: x * 256, y: y * 256 };
/// let t = trace_polygon(&[p(1, 1), p(25, 1), p(1, 9)], (0, 16), 32);
/// assert_eq!(t.path, FillPath::Walk);
/// assert_eq!(t.edges.len(), 2); // the top edge is horizontal
/// assert_eq!(t.lines[0].row, 1);
/// assert_eq!(t.lines[0].spans, vec![(1, 23)]);
/// ```
#[must_use]
pub fn trace_polygon(pts: &[Point], rows: (i32, i32), width: i32) -> Trace {
    let mut tracer = Tracer {
        trace: Trace {
            path: FillPath::Empty,
            rows: (0, 0),
            cols: (0, 0),
            edges: Vec::new(),
            skipped: Vec::new(),
            lines: Vec::new(),
        },
        table: Vec::new(),
        ael: Vec::new(),
        pts: pts.to_vec(),
    };
    let mut spans = Vec::new();
    let emit = |row: i32, x0: i32, x1: i32| spans.push((row, x0, x1));
    if pts.len() <= 3 {
        fill::<3, _>(pts, rows, width, emit, &mut tracer);
    } else {
        fill::<MAX_VERTICES, _>(pts, rows, width, emit, &mut tracer);
    }
    tracer.finish(&spans)
}

/// The fill with edge table and active edge list of capacity `N`.
#[inline]
fn fill<const N: usize, O: Observer>(
    pts: &[Point],
    rows: (i32, i32),
    width: i32,
    mut emit: impl FnMut(i32, i32, i32),
    obs: &mut O,
) {
    let n = pts.len().min(N);
    if n < 3 {
        return;
    }
    let (mut ymin, mut ymax) = (pts[0].y, pts[0].y);
    let (mut xmin, mut xmax) = (pts[0].x, pts[0].x);
    for p in &pts[1..n] {
        ymin = ymin.min(p.y);
        ymax = ymax.max(p.y);
        xmin = xmin.min(p.x);
        xmax = xmax.max(p.x);
    }
    let row_lo = first_row(ymin).max(i64::from(rows.0));
    let row_hi = first_row(ymax).min(i64::from(rows.1));
    // No pixel centre inside the bounding box: nothing to fill (most
    // triangles of a finely tessellated mesh end here).
    let (col_lo, col_hi) = (
        first_row(xmin).max(0),
        first_row(xmax).min(i64::from(width)),
    );
    if row_lo >= row_hi || col_lo >= col_hi {
        obs.bounds(FillPath::Empty, (row_lo, row_hi), (col_lo, col_hi));
        return;
    }
    if row_hi - row_lo <= SMALL_ROWS && col_hi - col_lo <= SMALL_SPAN {
        obs.bounds(FillPath::Small, (row_lo, row_hi), (col_lo, col_hi));
        if let [a, b, c] = pts[..n] {
            let (rows, cols) = ((row_lo, row_hi), (col_lo, col_hi));
            // Most triangles of a fine mesh span one or two pixel centres
            // across; testing only those columns halves the work.
            if col_hi - col_lo == 1 {
                small_triangle::<1>([a, b, c], rows, cols, &mut emit, obs);
            } else if col_hi - col_lo == 2 {
                small_triangle::<2>([a, b, c], rows, cols, &mut emit, obs);
            } else {
                small_triangle::<{ SMALL_SPAN as usize }>([a, b, c], rows, cols, &mut emit, obs);
            }
        } else {
            for row in row_lo..row_hi {
                single_row(&pts[..n], row, (col_lo, col_hi), &mut emit, obs);
            }
        }
        return;
    }
    obs.bounds(FillPath::Walk, (row_lo, row_hi), (col_lo, col_hi));
    walk::<N, O>(&pts[..n], (row_lo, row_hi), width, emit, obs);
}

/// Bounding boxes at most this many pixel centres wide and this many scan
/// lines tall take the division-free path.
const SMALL_SPAN: i64 = 6;
const SMALL_ROWS: i64 = 4;

/// The crossings of one scan line found without division: for an edge
/// with dy > 0, pixel `px` is at or right of the crossing exactly when
/// E(px) = (256·px + 128 − x0)·dy − (yc − y0)·dx ≥ 0 (the crossing's
/// defining inequality multiplied out), so the crossing clamped to the
/// bounding box's columns is found by testing those few columns. Pixels
/// outside the box are never inside, so clamping changes no span: this
/// emits exactly what [`walk`] emits.
fn single_row(
    pts: &[Point],
    row: i64,
    cols: (i64, i64),
    emit: &mut impl FnMut(i32, i32, i32),
    obs: &mut impl Observer,
) {
    let yc = row * ONE + HALF;
    let mut xs = [0i64; MAX_VERTICES];
    let mut nx = 0;
    for i in 0..pts.len() {
        let (a, b) = (pts[i], pts[next(i, pts.len())]);
        if a.y == b.y {
            continue;
        }
        let (top, bottom) = if a.y < b.y { (a, b) } else { (b, a) };
        if !(first_row(top.y) <= row && row < first_row(bottom.y)) {
            obs.small_crossing(row, i, false, 0);
            continue;
        }
        let dy = i64::from(bottom.y) - i64::from(top.y);
        let dx = i64::from(bottom.x) - i64::from(top.x);
        let rhs = (yc - i64::from(top.y)) * dx;
        let mut px = cols.0;
        while px < cols.1 && (px * ONE + HALF - i64::from(top.x)) * dy < rhs {
            px += 1;
        }
        obs.small_crossing(row, i, true, px);
        let mut k = nx;
        while k > 0 && xs[k - 1] > px {
            xs[k] = xs[k - 1];
            k -= 1;
        }
        xs[k] = px;
        nx += 1;
    }
    let mut i = 0;
    while i + 1 < nx {
        if xs[i] < xs[i + 1] {
            emit(row as i32, xs[i] as i32, xs[i + 1] as i32);
        }
        i += 2;
    }
}

/// [`single_row`] for a triangle over all the rows of its small bounding
/// box, without data-dependent branches (tiny triangles make those
/// unpredictable): each edge is set up once, then on every scan line its
/// crossing is counted over a fixed `C ≥ ncols` columns with the ones past
/// the box masked off. Exactly two edges are active on a scan line
/// through a triangle (a horizontal edge's row range is empty), so the
/// span runs from the smaller crossing to the larger.
#[inline]
fn small_triangle<const C: usize>(
    pts: [Point; 3],
    rows: (i64, i64),
    cols: (i64, i64),
    emit: &mut impl FnMut(i32, i32, i32),
    obs: &mut impl Observer,
) {
    struct Edge {
        lo: i64,
        hi: i64,
        top_y: i64,
        dx: i64,
        dy: i64,
        /// E at the first column: 256·col + 128 − top.x.
        e0: i64,
    }
    let ncols = cols.1 - cols.0;
    #[inline(always)]
    fn edge(a: Point, b: Point, col0: i64) -> Edge {
        let (top, bottom) = if a.y < b.y { (a, b) } else { (b, a) };
        Edge {
            lo: first_row(top.y),
            hi: first_row(bottom.y),
            top_y: i64::from(top.y),
            dx: i64::from(bottom.x) - i64::from(top.x),
            dy: i64::from(bottom.y) - i64::from(top.y),
            e0: col0 * ONE + HALF - i64::from(top.x),
        }
    }
    let [a, b, c] = pts;
    let edges = [edge(a, b, cols.0), edge(b, c, cols.0), edge(c, a, cols.0)];
    for row in rows.0..rows.1 {
        let yc = row * ONE + HALF;
        let (mut lo, mut hi, mut active) = (i64::MAX, i64::MIN, 0);
        for (i, e) in edges.iter().enumerate() {
            let on = (e.lo <= row) & (row < e.hi);
            let rhs = (yc - e.top_y) * e.dx;
            let mut px = cols.0;
            let mut ex = e.e0;
            for k in 0..C as i64 {
                px += i64::from((ex * e.dy < rhs) & (k < ncols));
                ex += ONE;
            }
            lo = if on { lo.min(px) } else { lo };
            hi = if on { hi.max(px) } else { hi };
            active += i32::from(on);
            obs.small_crossing(row, i, on, px);
        }
        if active == 2 && lo < hi {
            emit(row as i32, lo as i32, hi as i32);
        }
    }
}

/// The general walk: edge table, active edge list, integer DDA.
#[inline]
fn walk<const N: usize, O: Observer>(
    pts: &[Point],
    rows: (i64, i64),
    width: i32,
    mut emit: impl FnMut(i32, i32, i32),
    obs: &mut O,
) {
    let n = pts.len();
    let (row_lo, row_hi) = rows;
    // Edge table, bucketed (sorted) by first scan line.
    let mut table = [TableEdge {
        top: pts[0],
        bottom: pts[0],
        start: 0,
        end: 0,
    }; N];
    let mut nt = 0;
    for i in 0..n {
        let (a, b) = (pts[i], pts[next(i, n)]);
        if a.y == b.y {
            obs.skipped(i, Skip::Horizontal);
            continue; // horizontal: covered by the half-open row ranges
        }
        let (top, bottom) = if a.y < b.y { (a, b) } else { (b, a) };
        let start = first_row(top.y).max(row_lo);
        let end = first_row(bottom.y).min(row_hi);
        if start >= end {
            obs.skipped(i, Skip::NoScanLine);
            continue;
        }
        let e = TableEdge {
            top,
            bottom,
            start,
            end,
        };
        let mut k = nt;
        while k > 0 && table[k - 1].start > start {
            table[k] = table[k - 1];
            k -= 1;
        }
        table[k] = e;
        obs.table_insert(k, i, &e);
        nt += 1;
    }
    let mut ael = [ActiveEdge {
        q: 0,
        r: 0,
        qs: 0,
        rs: 0,
        d: 1,
        end: 0,
    }; N];
    let mut na = 0;
    let mut next = 0;
    let w = i64::from(width);
    let mut row = row_lo;
    while row < row_hi {
        // Drop finished edges.
        let mut k = 0;
        while k < na {
            if ael[k].end <= row {
                na -= 1;
                ael[k] = ael[na];
                obs.dropped(k, na);
            } else {
                k += 1;
            }
        }
        // Add edges starting here.
        while next < nt && table[next].start == row {
            let e = table[next];
            ael[na] = ActiveEdge::new(e.top, e.bottom, row, e.end);
            obs.activated(na, next);
            na += 1;
            next += 1;
        }
        if na == 0 {
            if next >= nt {
                break;
            }
            row = table[next].start;
            continue;
        }
        // Sort the active edges by crossing (insertion sort: tiny list).
        for i in 1..na {
            let mut k = i;
            while k > 0 && ael[k - 1].crossing() > ael[k].crossing() {
                ael.swap(k - 1, k);
                obs.swapped(k - 1, k);
                k -= 1;
            }
        }
        obs.scan_line(row, &ael[..na]);
        let mut i = 0;
        while i + 1 < na {
            let x0 = ael[i].crossing().max(0);
            let x1 = ael[i + 1].crossing().min(w);
            if x0 < x1 {
                emit(row as i32, x0 as i32, x1 as i32);
            }
            i += 2;
        }
        for e in &mut ael[..na] {
            e.step();
        }
        row += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn px(x: f64, y: f64) -> Point {
        Point {
            x: snap(x),
            y: snap(y),
        }
    }

    fn coverage(pts: &[Point], w: i32, h: i32, buf: &mut [u32]) {
        fill_polygon(pts, (0, h), w, |y, a, b| {
            for x in a..b {
                buf[(y * w + x) as usize] += 1;
            }
        });
    }

    // A deterministic xorshift for jitter.
    use crate::testing::xorshift as rng;

    #[test]
    fn tiled_screen_is_covered_exactly_once() {
        let (w, h) = (97, 61);
        let (nx, ny) = (23, 17);
        let mut s = 0x9e3779b97f4a7c15u64;
        // Grid of jittered vertices, the border on the image edge (and
        // some exactly on pixel centres and edges).
        let mut grid = vec![vec![Point::default(); nx + 1]; ny + 1];
        for (j, row) in grid.iter_mut().enumerate() {
            for (i, g) in row.iter_mut().enumerate() {
                let mut x = i as f64 * w as f64 / nx as f64;
                let mut y = j as f64 * h as f64 / ny as f64;
                if i > 0 && i < nx {
                    x += (rng(&mut s) - 0.5) * 1.8;
                }
                if j > 0 && j < ny {
                    y += (rng(&mut s) - 0.5) * 1.8;
                }
                if (i + j) % 5 == 0 && i > 0 && j > 0 && i < nx && j < ny {
                    x = x.floor() + 0.5;
                    y = y.floor() + 0.5;
                }
                *g = px(x, y);
            }
        }
        let mut buf = vec![0u32; (w * h) as usize];
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = (
                    grid[j][i],
                    grid[j][i + 1],
                    grid[j + 1][i + 1],
                    grid[j + 1][i],
                );
                // Alternate diagonals; both windings.
                if (i + j) % 2 == 0 {
                    coverage(&[a, b, c], w, h, &mut buf);
                    coverage(&[a, c, d], w, h, &mut buf);
                } else {
                    coverage(&[a, d, b], w, h, &mut buf);
                    coverage(&[b, d, c], w, h, &mut buf);
                }
            }
        }
        for (k, c) in buf.iter().enumerate() {
            assert_eq!(
                *c,
                1,
                "pixel ({}, {}) written {} times",
                k as i32 % w,
                k as i32 / w,
                c
            );
        }
    }

    #[test]
    fn fan_around_a_pixel_centre_covers_it_once() {
        // Many triangles meeting exactly at a pixel centre.
        let c = px(5.5, 5.5);
        let ring: Vec<Point> = (0..12)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 12.0;
                px(5.5 + 4.0 * libm::cos(a), 5.5 + 4.0 * libm::sin(a))
            })
            .collect();
        let mut buf = vec![0u32; 121];
        for k in 0..12 {
            coverage(&[c, ring[k], ring[(k + 1) % 12]], 11, 11, &mut buf);
        }
        assert_eq!(buf[5 * 11 + 5], 1);
        assert!(buf.iter().all(|v| *v <= 1));
    }

    #[test]
    fn top_left_rule_on_axis_aligned_square() {
        // Square with edges exactly through pixel centres: x from 1.5 to
        // 3.5, y from 1.5 to 3.5. Left and top edges are in, right and
        // bottom out: pixels x = 1, 2 and y = 1, 2.
        let pts = [px(1.5, 1.5), px(3.5, 1.5), px(3.5, 3.5), px(1.5, 3.5)];
        let mut spans = vec![];
        fill_polygon(&pts, (0, 8), 8, |y, a, b| spans.push((y, a, b)));
        assert_eq!(spans, vec![(1, 1, 3), (2, 1, 3)]);
    }

    #[test]
    fn bands_give_the_same_spans_as_one_pass() {
        let pts = [px(0.3, 0.7), px(57.9, 13.1), px(21.2, 49.6)];
        let mut whole = vec![];
        fill_polygon(&pts, (0, 64), 64, |y, a, b| whole.push((y, a, b)));
        let mut banded = vec![];
        for b in 0..8 {
            fill_polygon(&pts, (b * 8, b * 8 + 8), 64, |y, a, c| {
                banded.push((y, a, c))
            });
        }
        assert_eq!(whole, banded);
    }

    #[test]
    fn sliver_and_degenerate() {
        let mut n = 0;
        fill_polygon(
            &[px(0.0, 0.0), px(10.0, 10.0), px(20.0, 20.0)],
            (0, 32),
            32,
            |_, _, _| n += 1,
        );
        assert_eq!(n, 0);
        let mut m = 0;
        fill_polygon(
            &[px(0.0, 0.0), px(30.0, 30.0), px(30.0, 30.01)],
            (0, 32),
            32,
            |_, a, b| m += b - a,
        );
        assert!(m <= 1);
    }

    #[test]
    fn small_path_matches_the_walk() {
        let mut s = 0xfeed_beef_1234_5678u64;
        let mut checked = 0;
        for k in 0..300_000 {
            let (sx, sy) = [(6.0, 2.0), (3.0, 5.0), (8.0, 8.0)][k % 3];
            let mut pt = || {
                let x = rng(&mut s) * sx + 1.0;
                let y = rng(&mut s) * sy + 1.0;
                px(x, y)
            };
            let tri = [pt(), pt(), pt()];
            let mut a = vec![];
            let mut b = vec![];
            fill_polygon(&tri, (0, 16), 16, |y, x0, x1| a.push((y, x0, x1)));
            walk::<3, _>(
                &tri,
                (0, 16),
                16,
                |y, x0, x1| b.push((y, x0, x1)),
                &mut NoTrace,
            );
            assert_eq!(a, b, "{tri:?}");
            checked += usize::from(!a.is_empty());
        }
        assert!(checked > 10_000);
    }

    #[test]
    fn first_row_is_the_ceiling() {
        for y in -2000..2000 {
            let exact = (f64::from(y - 128) / 256.0).ceil() as i64;
            assert_eq!(first_row(y), exact, "y = {y}");
        }
    }

    #[test]
    fn floor_div_is_exact() {
        let mut s = 0x1234_5678_9abc_def1u64;
        for _ in 0..100_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let n = (s as i64) >> (s % 4);
            let d = ((s >> 20) as i64 & ((1 << 39) - 1)).max(1) >> (s % 30);
            let d = d.max(1);
            assert_eq!(
                floor_div(n, d),
                (n.div_euclid(d), n.rem_euclid(d)),
                "{n} / {d}"
            );
        }
        assert_eq!(floor_div(-1, 256), (-1, 255));
        assert_eq!(floor_div(i64::MAX / 2, 1), (i64::MAX / 2, 0));
    }

    #[test]
    fn huge_coordinates_do_not_overflow() {
        let g = 2_097_152.0;
        let pts = [px(-g, -g), px(g, -g), px(0.0, g)];
        let mut total = 0i64;
        fill_polygon(&pts, (0, 16), 16, |_, a, b| total += i64::from(b - a));
        assert_eq!(total, 256);
    }
}
