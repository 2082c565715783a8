//! `scanline::golden::assert_matches` as a user's test would call it: a
//! missing golden fails (the actual image is written under
//! `target/scanline-golden/`), `SCANLINE_BLESS=1` writes the golden, a
//! mismatch fails with the metrics and a diff image, and a tolerance can
//! allow it.
//!
//! One test function, steps in order: `SCANLINE_BLESS` is process-wide
//! state, and this binary has no other test to race with.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use image::RgbImage;
use scanline::golden::{assert_matches, failures_dir, Tolerance, BLESS_VAR};

/// The panic message of `f`, or `None` if it did not panic.
fn panic_message(f: impl FnOnce()) -> Option<String> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = catch_unwind(AssertUnwindSafe(f));
    std::panic::set_hook(hook);
    result.err().map(|e| {
        e.downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_string()))
            .unwrap_or_default()
    })
}

#[test]
fn missing_bless_match_mismatch() {
    std::env::remove_var(BLESS_VAR);
    let dir = std::env::temp_dir().join(format!("scanline-golden-helper-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let name = format!("helper-{}", std::process::id());
    let golden: PathBuf = dir.join(format!("{name}.png"));
    let actual_file = failures_dir().join(format!("{name}-actual.png"));
    let diff_file = failures_dir().join(format!("{name}-diff.png"));
    let image = RgbImage::from_fn(12, 8, |x, y| {
        image::Rgb([(x * 20) as u8, (y * 30) as u8, 77])
    });

    // 1. No golden: fails, and the actual image is written.
    let message = panic_message(|| assert_matches(&golden, &image, Tolerance::EXACT))
        .expect("a missing golden fails");
    assert!(message.contains("no golden image"), "{message}");
    assert!(
        message.contains(&failures_dir().display().to_string()),
        "{message}"
    );
    assert!(message.contains("SCANLINE_BLESS=1"), "{message}");
    assert!(actual_file.is_file(), "{}", actual_file.display());

    // 2. Blessing writes the golden and passes; the stale actual goes.
    std::env::set_var(BLESS_VAR, "1");
    assert_matches(&golden, &image, Tolerance::EXACT);
    std::env::remove_var(BLESS_VAR);
    assert_eq!(image::open(&golden).unwrap().to_rgb8(), image);
    assert!(!actual_file.exists());

    // 3. The same image matches.
    assert_matches(&golden, &image, Tolerance::EXACT);

    // 4. One level off: fails exactly, with the metrics and both images.
    let mut changed = image.clone();
    changed.get_pixel_mut(3, 4).0[1] += 1;
    let message = panic_message(|| assert_matches(&golden, &changed, Tolerance::EXACT))
        .expect("a changed pixel fails under EXACT");
    assert!(
        message.contains("does not match: FAIL: 1 failing pixel (limit 0)"),
        "{message}"
    );
    assert!(message.contains("max Δ 1 (limit 0)"), "{message}");
    assert!(
        message.contains(&format!("{name}-actual.png, {name}-diff.png")),
        "{message}"
    );
    assert_eq!(image::open(&actual_file).unwrap().to_rgb8(), changed);
    let diff = image::open(&diff_file).unwrap().to_rgb8();
    assert_eq!(
        diff.get_pixel(3, 4).0,
        [255, 0, 0],
        "the failing pixel is red"
    );

    // 5. A tolerance allows it (and the failure images are removed).
    assert_matches(&golden, &changed, Tolerance::EXACT.with_max_delta(Some(1)));
    assert!(!actual_file.exists() && !diff_file.exists());

    // 6. A golden of another size fails with both sizes.
    let small = RgbImage::new(4, 4);
    let message = panic_message(|| assert_matches(&golden, &small, Tolerance::DEFAULT))
        .expect("another size fails");
    assert!(message.contains("size 4x4, golden"), "{message}");
    assert!(message.contains("is 12x8"), "{message}");

    let _ = std::fs::remove_file(&actual_file);
    std::fs::remove_dir_all(&dir).unwrap();
}
