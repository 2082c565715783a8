//! Peak heap of a render against the README's formula (section "Memory"),
//! measured by a counting global allocator: a 1M-triangle sphere at
//! 1080p, with and without a shadow-casting light, and supersampled; and
//! that a renderer's later frames reuse the first one's buffers.

use std::sync::Mutex;

use peak_alloc::PeakAlloc;

/// Counts every allocation of this test binary (current and peak bytes).
#[global_allocator]
static HEAP: PeakAlloc = PeakAlloc;

/// One measurement at a time (the counters are global).
static SERIAL: Mutex<()> = Mutex::new(());

/// Peak heap above what was live before, over `f`.
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = HEAP.current_usage();
    HEAP.reset_peak_usage();
    let out = f();
    (out, HEAP.peak_usage() - base)
}

fn sphere_scene(
    width: u32,
    height: u32,
    segments: u32,
    rings: u32,
    shadows: bool,
    ss: u32,
) -> scanline::Scene {
    let text = format!(
        r#"
[image]
width = {width}
height = {height}
[camera]
eye = [0, 0, 4]
target = [0, 0, 0]
fov_y = 45
[render]
shading = "gouraud"
supersample = {ss}
[ambient]
intensity = 0.1
[[lights]]
type = "directional"
direction = [-1, -1, -1]
shadows = {shadows}
[materials.m]
kd = 0.7
ks = 0.3
shininess = 20
[[objects]]
sphere = {{ radius = 1.0, segments = {segments}, rings = {rings} }}
material = "m"
"#
    );
    scanline::Scene::from_toml_str(&text, std::path::Path::new("."), None).unwrap()
}

/// The README's formula, in bytes: 16 per sample (colour and depth), 16
/// more per pixel when supersampled (the resolved frame), 59 per triangle
/// of a closed mesh (its vertices, about half as many, included), and with
/// shadow-casting lights 64 per sample for the receivers (visible point,
/// N·L, normal, and the per-view lists of them: at most one u32 each), 16 per sample and light (mask and shading term), 40 per
/// triangle (the light view's vertex stage, reused view after view) and 4
/// per texel of the largest light view (one map, reused too).
fn formula(pixels: f64, samples: f64, triangles: f64, shadow_lights: f64, map: f64) -> f64 {
    let frame = 16.0 * pixels * samples + if samples > 1.0 { 16.0 * pixels } else { 0.0 };
    let shadows = if shadow_lights > 0.0 {
        (57.0 + 16.0 * shadow_lights) * pixels * samples + 40.0 * triangles + 4.0 * map * map
    } else {
        0.0
    };
    frame + 59.0 * triangles + shadows
}

#[test]
fn peak_heap_follows_the_formula() {
    let _g = SERIAL.lock().unwrap();
    let px = 1920.0 * 1080.0;
    // (segments, rings, shadows, supersample): 1000 × 501 is 1,000,000
    // triangles; the light view is sized to its receivers.
    for (seg, rings, shadows, ss) in [
        (1000, 501, false, 1),
        (1000, 501, true, 1),
        (8, 5, false, 2),
        (8, 5, true, 2),
    ] {
        let scene = sphere_scene(1920, 1080, seg, rings, shadows, ss);
        let triangles = f64::from(2 * seg * (rings - 1));
        let (frame, peak) = peak_of(|| scanline::Renderer::new(&scene).unwrap().render());
        assert_eq!(frame.color.len(), 1920 * 1080);
        // The largest light view the pass rendered (sized to the
        // receivers: no `shadow_map` is given).
        let map = frame
            .stats
            .shadow_map_sides
            .iter()
            .flat_map(|(_, s)| s.iter().copied())
            .max()
            .map_or(0.0, f64::from);
        assert_eq!(map > 0.0, shadows);
        let lights = if shadows { 1.0 } else { 0.0 };
        let expected = formula(px, f64::from(ss * ss), triangles, lights, map);
        let off = (peak as f64 - expected).abs();
        assert!(
            off <= 16.0 * 1024.0 * 1024.0,
            "{seg} x {rings}, shadows {shadows}, supersample {ss}: peak {peak} B, formula {expected:.0} B (map {map}²)"
        );
    }
}

/// Every bit a frame carries: colour, depth and each light's mask and
/// tint.
fn frame_bits(f: &scanline::Frame) -> Vec<u32> {
    let mut bits: Vec<u32> = f.color.iter().flatten().map(|v| v.to_bits()).collect();
    bits.extend(f.depth.iter().map(|v| v.to_bits()));
    for m in &f.masks {
        bits.extend(m.mask.iter().map(|v| v.to_bits()));
        bits.extend(m.tint.iter().flatten().map(|v| v.to_bits()));
    }
    bits
}

/// The README's "buffers sized once": once a renderer has made a frame,
/// the next `render_into` of that frame allocates no buffer of its own
/// (every pass, the shadow passes, the glass's fragment lists and its
/// composite reuse the first frame's), so it faults in no fresh pages;
/// and it gives the same bits. On every example scene. The heap may rise
/// by a few small vectors (each pass's lists of bands and work): at most
/// 32 KiB above what was live (18 KiB at most measured; before the
/// buffers were kept, the glass scenes allocated 228 and 350 MiB a frame
/// at 1080p).
#[test]
fn later_frames_reuse_the_first_frames_buffers() {
    let _g = SERIAL.lock().unwrap();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 20, "the example scenes are found");
    let mut glass = 0;
    for path in &paths {
        let scene = scanline::Scene::from_file(path).unwrap();
        let r = scanline::Renderer::new(&scene).unwrap();
        let mut frame = r.render();
        let first = frame_bits(&frame);
        glass += usize::from(frame.stats.transparent_fragments > 0);
        let ((), rise) = peak_of(|| r.render_into(&mut frame));
        let name = path.file_name().unwrap().to_string_lossy();
        assert!(
            rise <= 32 * 1024,
            "{name}: the second frame raised the heap by {rise} B"
        );
        assert!(
            frame_bits(&frame) == first,
            "{name}: the second frame changed a bit"
        );
    }
    assert!(glass >= 2, "scenes with glass are among them");
}
