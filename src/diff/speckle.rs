//! Where the failing pixels are: 8-connected clusters and the densest
//! window, for verdicts that tolerate scattered noise.
//!
//! ```text
//! failing pixels (ascending indices y·w + x)
//!   clusters: union–find over each pixel's already-seen 8-neighbours
//!             (left, and the three above) → sizes
//!   counted  = pixels in clusters of ≥ min_cluster pixels
//!   density: W×W window (clipped to the image on a smaller axis) slid over
//!            every position where it fits: column counts of the last W
//!            rows, then a running sum along the row → the largest count,
//!            first in row-major order of the window's top left
//! ```
//!
//! Both work on the list of failing pixels, not on a full-image label map,
//! so they cost memory in proportion to the failing pixels (plus one row of
//! column counts). Integer arithmetic throughout. What it does not do:
//! decide anything (module `verdict`).

/// The 8-connected clusters of the failing pixels.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub(crate) struct Clusters {
    /// Cluster sizes in pixels, largest first.
    pub sizes: Vec<u64>,
    /// Per failing pixel (in the order given), its cluster's size.
    pub size_of: Vec<u64>,
}

impl Clusters {
    /// Pixels in clusters of at least `min` pixels.
    #[cfg(test)]
    pub fn counted(&self, min: u64) -> u64 {
        self.sizes.iter().filter(|&&s| s >= min).sum()
    }

    /// The smallest `min` (≥ 1) with at most `allowed` counted pixels.
    pub fn tightest_min(&self, allowed: f64) -> u64 {
        // Counted(min) shrinks as min grows; sizes are sorted descending.
        let mut counted: u64 = self.sizes.iter().sum();
        let mut min = 1;
        let mut k = self.sizes.len();
        // Raising min past the smallest remaining size drops those clusters.
        while counted as f64 > allowed && k > 0 {
            let smallest = self.sizes[k - 1];
            while k > 0 && self.sizes[k - 1] == smallest {
                counted -= smallest;
                k -= 1;
            }
            min = smallest + 1;
        }
        min
    }
}

/// Finds the root of `i`, halving the path on the way.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// The clusters of the failing pixels `at` (ascending indices) of an image
/// `width` pixels wide.
pub(crate) fn clusters(at: &[usize], width: usize) -> Clusters {
    let n = at.len();
    let mut parent: Vec<usize> = (0..n).collect();
    let find = |idx: usize| at.binary_search(&idx).ok();
    for (k, &i) in at.iter().enumerate() {
        let (x, y) = (i % width, i / width);
        let mut neighbours = [None; 4];
        if x > 0 {
            neighbours[0] = find(i - 1);
        }
        if y > 0 {
            let up = i - width;
            neighbours[1] = find(up);
            if x > 0 {
                neighbours[2] = find(up - 1);
            }
            if x + 1 < width {
                neighbours[3] = find(up + 1);
            }
        }
        for j in neighbours.into_iter().flatten() {
            let (rk, rj) = (root(&mut parent, k), root(&mut parent, j));
            if rk != rj {
                // The earlier pixel's root stays the root: deterministic.
                let (lo, hi) = (rk.min(rj), rk.max(rj));
                parent[hi] = lo;
            }
        }
    }
    let mut count = vec![0u64; n];
    let roots: Vec<usize> = (0..n).map(|k| root(&mut parent, k)).collect();
    for &r in &roots {
        count[r] += 1;
    }
    let size_of = roots.iter().map(|&r| count[r]).collect();
    let mut sizes: Vec<u64> = count.into_iter().filter(|&c| c > 0).collect();
    sizes.sort_unstable_by(|a, b| b.cmp(a));
    Clusters { sizes, size_of }
}

/// The densest window of failing pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Density {
    /// The window's width in pixels (W, or the image width if smaller).
    pub width: u32,
    /// The window's height in pixels.
    pub height: u32,
    /// Its top left column.
    pub x: u32,
    /// Its top left row.
    pub y: u32,
    /// Failing pixels in it.
    pub failing: u64,
    /// `100 · failing / (width · height)`.
    pub percent: f64,
}

/// The densest `window × window` window (clipped to the image) of the
/// failing pixels `at` (ascending indices) in a `width × height` image.
pub(crate) fn densest(at: &[usize], width: usize, height: usize, window: usize) -> Density {
    let (ww, wh) = (window.clamp(1, width), window.clamp(1, height));
    let mut best = (0u64, 0usize, 0usize);
    let mut columns = vec![0u64; width];
    let mut in_window = 0u64;
    // Row starts of the failing list: rows[y]..rows[y + 1].
    let row_start = |y: usize| at.partition_point(|&i| i < y * width);
    for y in 0..height {
        for &i in &at[row_start(y)..row_start(y + 1)] {
            columns[i % width] += 1;
            in_window += 1;
        }
        if y >= wh {
            let old = y - wh;
            for &i in &at[row_start(old)..row_start(old + 1)] {
                columns[i % width] -= 1;
                in_window -= 1;
            }
        }
        if y + 1 < wh || in_window <= best.0 {
            continue;
        }
        let top = y + 1 - wh;
        let mut sum: u64 = columns[..ww].iter().sum();
        for x in 0..=width - ww {
            if x > 0 {
                sum = sum + columns[x + ww - 1] - columns[x - 1];
            }
            if sum > best.0 {
                best = (sum, x, top);
            }
        }
    }
    let area = (ww * wh) as u64;
    Density {
        width: ww as u32,
        height: wh as u32,
        x: best.1 as u32,
        y: best.2 as u32,
        failing: best.0,
        percent: 100.0 * best.0 as f64 / area as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Indices of the pixels marked `#` in rows of text.
    fn marked(rows: &[&str]) -> (Vec<usize>, usize, usize) {
        let w = rows[0].len();
        let at = rows
            .iter()
            .enumerate()
            .flat_map(|(y, r)| {
                r.bytes()
                    .enumerate()
                    .filter(|(_, c)| *c == b'#')
                    .map(move |(x, _)| y * w + x)
            })
            .collect();
        (at, w, rows.len())
    }

    #[test]
    fn eight_connected_clusters() {
        let (at, w, _) = marked(&[
            "#.#....#", //
            ".#.....#", //
            "#.#....#", //
            "........", //
            "...##...", //
            "..#..#.#", //
        ]);
        let c = clusters(&at, w);
        // The X in the corner (5 pixels, joined diagonally), the column of
        // 3 on the right, the U of 4 below, and the single pixel.
        assert_eq!(c.sizes, vec![5, 4, 3, 1]);
        assert_eq!(c.counted(3), 12);
        assert_eq!(c.counted(5), 5);
        assert_eq!(c.counted(6), 0);
        assert_eq!(c.size_of[0], 5);
        assert_eq!(c.tightest_min(0.0), 6);
        assert_eq!(c.tightest_min(5.0), 5);
        assert_eq!(c.tightest_min(13.0), 1);
        assert_eq!(c.tightest_min(12.0), 2);
        assert_eq!(clusters(&[], 4).sizes, Vec::<u64>::new());
        assert_eq!(Clusters::default().tightest_min(0.0), 1);
    }

    #[test]
    fn clusters_do_not_wrap_around_rows() {
        // The last pixel of row 0 and the first of row 1 are not neighbours.
        let c = clusters(&[3, 4], 4);
        assert_eq!(c.sizes, vec![1, 1]);
    }

    #[test]
    fn densest_window() {
        let (at, w, h) = marked(&[
            "#.......", //
            "....##..", //
            "....##..", //
            "........", //
        ]);
        let d = densest(&at, w, h, 2);
        assert_eq!((d.x, d.y, d.failing, d.percent), (4, 1, 4, 100.0));
        let d = densest(&at, w, h, 3);
        assert_eq!((d.x, d.y, d.failing), (3, 0, 4));
        // A window larger than the image is clipped to it.
        let d = densest(&at, w, h, 100);
        assert_eq!((d.width, d.height, d.failing), (8, 4, 5));
        assert_eq!(d.percent, 100.0 * 5.0 / 32.0);
        let d = densest(&[], w, h, 2);
        assert_eq!((d.failing, d.percent, d.x, d.y), (0, 0.0, 0, 0));
    }
}
