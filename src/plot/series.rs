//! Shapes of data series a plot draws as lines: a staircase through
//! points, and the Pareto frontier of points to minimise in both
//! coordinates (the best error for the time spent).
//!
//! What it does not do: map to pixels or draw (module `figure`).

/// The staircase through `pts`: each point's y held until the next
/// point's x, then a vertical step to its y.
#[must_use]
pub fn steps(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * pts.len());
    for (i, &p) in pts.iter().enumerate() {
        if i > 0 {
            out.push((p.0, pts[i - 1].1));
        }
        out.push(p);
    }
    out
}

/// The indices of the points no other point beats in both coordinates
/// (smaller or equal x and y, one strictly smaller), by increasing x:
/// along the result y falls. Points with a NaN coordinate are left out;
/// of equal points the first is kept.
#[must_use]
pub fn pareto_front(pts: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..pts.len())
        .filter(|&i| !pts[i].0.is_nan() && !pts[i].1.is_nan())
        .collect();
    // By x, then y, then index: a deterministic order for ties.
    order.sort_by(|&a, &b| {
        pts[a]
            .0
            .total_cmp(&pts[b].0)
            .then(pts[a].1.total_cmp(&pts[b].1))
            .then(a.cmp(&b))
    });
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in order {
        if pts[i].1 < best {
            best = pts[i].1;
            front.push(i);
        }
    }
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staircase() {
        assert_eq!(
            steps(&[(0.0, 1.0), (2.0, 3.0), (5.0, 0.5)]),
            [(0.0, 1.0), (2.0, 1.0), (2.0, 3.0), (5.0, 3.0), (5.0, 0.5)]
        );
        assert!(steps(&[]).is_empty());
    }

    #[test]
    fn frontier() {
        // (time, error): 1 beats 3 (faster and better), 4 equals 0 in
        // time but is worse, 5 is a duplicate of 2.
        let pts = [
            (1.0, 0.5),
            (0.5, 0.9),
            (3.0, 0.1),
            (2.0, 0.6),
            (1.0, 0.7),
            (3.0, 0.1),
            (f64::NAN, 0.0),
        ];
        assert_eq!(pareto_front(&pts), [1, 0, 2]);
        assert!(pareto_front(&[]).is_empty());
    }
}
