//! PNG input to `diff`: any bytes decoded as a PNG. Decoding never panics
//! or aborts (the header's size is bounded before anything is
//! allocated); a decoded image compared with itself has every metric at
//! zero, and against a changed copy the metrics are symmetric.

use std::path::Path;

use scanline::diff::{self, Ignore, Image, Tolerance};

/// One input: checks it (panics on a violated invariant).
pub fn check(data: &[u8]) {
    let Ok(a) = Image::decode_png(data, Path::new("fuzz.png")) else {
        return;
    };
    let (w, h) = a.dimensions();
    if u64::from(w) * u64::from(h) > 1 << 16 {
        return;
    }
    let t = Tolerance::DEFAULT;
    let same = diff::metrics(&a, &a, &t, &Ignore::NONE).expect("metrics of an image with itself");
    assert_eq!(same.diff_pixels, 0);
    assert_eq!(same.changed_pixels, 0);
    assert_eq!(same.rmse, 0.0);
    // A copy with its first pixel changed: the metrics either way agree.
    let mut px = a.rgba8().to_vec();
    px[0] = px[0].map(|v| v ^ 0x80);
    let b = Image::from_rgba8(w, h, px.as_flattened()).expect("same size");
    let ab = diff::metrics(&a, &b, &t, &Ignore::NONE).expect("metrics");
    let ba = diff::metrics(&b, &a, &t, &Ignore::NONE).expect("metrics");
    assert_eq!(ab.changed_pixels, ba.changed_pixels);
    assert_eq!(ab.rmse.to_bits(), ba.rmse.to_bits());
    assert_eq!(ab.max_delta, ba.max_delta);
}
