//! Colour ramps: a scalar in [0, 1] shown as a colour, by linear
//! interpolation between evenly spaced stops. Shared by the depth overlay
//! and the diff heat map.
//!
//! What it does not do: choose the stops (each user has its own) or touch
//! images.

/// The colour at t in [0, 1] of a ramp linear between evenly spaced
/// `stops` (at least two), rounded to bytes. Shared by the depth ramp and
/// the diff heat map.
#[must_use]
pub(crate) fn between_stops(stops: &[[f64; 3]], t: f64) -> [u8; 3] {
    let n = stops.len() - 1;
    let t = t.clamp(0.0, 1.0) * n as f64;
    let i = (t as usize).min(n - 1);
    let f = t - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    [0, 1, 2].map(|k| (a[k] + (b[k] - a[k]) * f + 0.5) as u8)
}
