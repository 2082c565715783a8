//! The rasterizer: random triangles in clip space, through the renderer's
//! own clipping (`ClipVolume::clip`), divide-and-snap (the renderer's
//! formula) and scanline fill (`fill_polygon`), checked against the
//! invariants:
//!
//! - every span lies inside the image and inside the bounding box of the
//!   clipped, snapped polygon, and every pixel centre it covers lies in
//!   the closed polygon (exact integer edge functions);
//! - the triangle split into a fan around an inner point covers each pixel
//!   at most once (unless a piece turns over in projection, a sliver seen
//!   edge-on: then it is a back face), and, when nothing is clipped and the
//!   inner point snaps strictly inside, exactly the pixels of the whole
//!   triangle.

use scanline::glam::DVec3;
use scanline::internals::{
    fill_polygon, first_row, in_range, signed_area2, snap, ClipVertex, ClipVolume, Point,
    MAX_ATTRS, MAX_POLY,
};

/// The image size and the volume.
struct Setup {
    w: u32,
    h: u32,
    vol: ClipVolume,
}

/// A clip-space polygon clipped, divided and snapped as the renderer
/// does (`Geometry::project`), with whether anything was clipped.
fn project(s: &Setup, tri: [DVec3; 3]) -> (Vec<Point>, bool) {
    let codes = tri.map(|p| s.vol.outcode(p));
    if codes[0] & codes[1] & codes[2] != 0 {
        return (Vec::new(), true);
    }
    let planes = codes[0] | codes[1] | codes[2];
    let v = tri.map(|pos| ClipVertex {
        pos,
        attrs: [0.0; MAX_ATTRS],
    });
    // The renderer draws no triangle with a vertex the clipper does not
    // take (`Renderer::bin_clipped`).
    if !v.iter().all(|c| in_range(c, 0)) {
        return (Vec::new(), true);
    }
    let mut out = [v[0]; MAX_POLY];
    let n = if planes == 0 {
        out[..3].copy_from_slice(&v);
        3
    } else {
        s.vol.clip(&v, planes, 0, &mut out)
    };
    let (hw, hh) = (f64::from(s.w) * 0.5, f64::from(s.h) * 0.5);
    let pts = out[..n]
        .iter()
        .map(|c| {
            let q = 1.0 / c.pos.z;
            Point {
                x: snap((c.pos.x * q + 1.0) * hw),
                y: snap((1.0 - c.pos.y * q) * hh),
            }
        })
        .collect();
    (pts, planes != 0)
}

/// The pixels a polygon covers, each once, checked against its bounds.
fn cover(s: &Setup, pts: &[Point], count: &mut [u8]) {
    if pts.len() < 3 {
        return;
    }
    let (mut x0, mut x1, mut y0, mut y1) = (i32::MAX, i32::MIN, i32::MAX, i32::MIN);
    for p in pts {
        x0 = x0.min(p.x);
        x1 = x1.max(p.x);
        y0 = y0.min(p.y);
        y1 = y1.max(p.y);
    }
    let (w, h) = (s.w as i32, s.h as i32);
    fill_polygon(pts, (0, h), w, |y, a, b| {
        assert!(
            a < b && a >= 0 && b <= w && y >= 0 && y < h,
            "span {y}: {a}..{b}"
        );
        assert!(
            i64::from(y) >= first_row(y0) && i64::from(y) < first_row(y1),
            "row {y} outside"
        );
        assert!(
            i64::from(a) >= first_row(x0) && i64::from(b) <= first_row(x1),
            "cols {a}..{b} outside"
        );
        for x in a..b {
            assert!(
                covers(pts, x, y),
                "centre ({x}, {y}) outside the polygon {pts:?}"
            );
            let c = &mut count[(y * w + x) as usize];
            *c = c.saturating_add(1);
        }
    });
}

fn f64_at(data: &[u8], k: usize) -> f64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&data[k * 8..k * 8 + 8]);
    let v = f64::from_le_bytes(b);
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// One input: checks it (panics on a violated invariant).
pub fn check(data: &[u8]) {
    if data.len() < 4 + 8 * 11 {
        return;
    }
    let (w, h) = (1 + u32::from(data[0] % 48), 1 + u32::from(data[1] % 48));
    let body = &data[4..];
    let near = f64_at(body, 9).abs().clamp(1e-6, 1e6);
    let far = near * (1.0 + f64_at(body, 10).abs().min(1e12));
    let s = Setup {
        w,
        h,
        vol: ClipVolume::new(near, far, w, h),
    };
    let tri = [0, 1, 2].map(|i| {
        DVec3::new(
            f64_at(body, 3 * i),
            f64_at(body, 3 * i + 1),
            f64_at(body, 3 * i + 2),
        )
    });
    let n = (w * h) as usize;
    let mut whole = vec![0u8; n];
    let (pts, clipped) = project(&s, tri);
    cover(&s, &pts, &mut whole);
    // The fan around the centroid (a point of the triangle's plane up to
    // rounding): its pieces share their edges bit for bit.
    let d = (tri[0] + tri[1] + tri[2]) / 3.0;
    let mut fan = vec![0u8; n];
    let mut d_snapped = None;
    let mut pieces = Vec::new();
    for k in 0..3 {
        let piece = [tri[k], tri[(k + 1) % 3], d];
        let (p, _) = project(&s, piece);
        if p.len() == 3 && !clipped {
            d_snapped = Some(p[2]);
        }
        cover(&s, &p, &mut fan);
        pieces.push(p);
    }
    // A piece turned over in projection (the inner point snapped outside
    // a sliver seen edge-on) is a back face: the fan is then no tiling
    // (a mesh culls or depth-tests it), and only the bounds are checked.
    let sign = signed_area2(&pts).signum();
    if pieces
        .iter()
        .any(|p| p.len() >= 3 && signed_area2(p).signum() != sign)
    {
        return;
    }
    if let Some(i) = fan.iter().position(|&c| c > 1) {
        panic!(
            "the fan covers pixel ({}, {}) twice: whole {pts:?}, pieces {pieces:?}, areas {:?}",
            i % w as usize,
            i / w as usize,
            pieces.iter().map(|p| signed_area2(p)).collect::<Vec<_>>()
        );
    }
    assert!(whole.iter().all(|&c| c <= 1));
    if let (false, Some(dp)) = (clipped, d_snapped) {
        if pts.len() == 3 && strictly_inside(&pts, dp) {
            assert!(whole == fan, "the fan does not cover exactly the triangle");
        }
    }
}

/// Whether the centre of pixel (x, y) is inside the polygon or on its
/// boundary: exact integer geometry (coordinates doubled so the centre is
/// integral), a crossing count for the inside (snapping may leave a
/// clipped polygon a hair concave; the fill counts crossings too).
fn covers(pts: &[Point], x: i32, y: i32) -> bool {
    let (cx, cy) = (i128::from(x) * 512 + 256, i128::from(y) * 512 + 256);
    let mut inside = false;
    for k in 0..pts.len() {
        let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
        let (px, py) = (i128::from(p.x) * 2, i128::from(p.y) * 2);
        let (qx, qy) = (i128::from(q.x) * 2, i128::from(q.y) * 2);
        let cross = (qx - px) * (cy - py) - (qy - py) * (cx - px);
        let within = cx >= px.min(qx) && cx <= px.max(qx) && cy >= py.min(qy) && cy <= py.max(qy);
        if cross == 0 && within {
            return true;
        }
        if (py > cy) != (qy > cy) {
            // The edge crosses the centre's row: to its right?
            let right = if qy > py { cross > 0 } else { cross < 0 };
            if right {
                inside = !inside;
            }
        }
    }
    inside
}

/// Whether `p` lies strictly inside the triangle `t` (exact).
fn strictly_inside(t: &[Point], p: Point) -> bool {
    let area = signed_area2(t);
    if area == 0 {
        return false;
    }
    (0..3).all(|k| {
        let e = signed_area2(&[t[k], t[(k + 1) % 3], p]);
        e != 0 && e.signum() == area.signum()
    })
}
