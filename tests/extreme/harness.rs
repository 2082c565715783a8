//! What every catalogue case shares (`tests/extreme.rs`): loading a case,
//! rendering it with every buffer kept, the checks that hold for every
//! case (no NaN or infinity in any linear buffer, the same bits on 1 and 2
//! threads, the time bound), coverage counting for closed meshes, and
//! comparisons with the exact reference.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use scanline::internals::{fill_polygon, signed_area2, ClipVertex, MAX_ATTRS, MAX_POLY};
use scanline::overlay::project::Projector;
use scanline::{Frame, Renderer, Scene};

/// The bound on every catalogue scene's render (the issue's: 30 s here).
pub const TIME_BOUND: Duration = Duration::from_secs(30);

/// `tests/extreme/<name>`.
pub fn path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/extreme")
        .join(name)
}

/// The case's scene file, read.
pub fn scene(name: &str) -> Scene {
    Scene::from_file(path(&format!("{name}.toml"))).unwrap_or_else(|e| panic!("{name}.toml: {e}"))
}

/// Renders with the shading layers and the lights' depth maps kept, and
/// checks what holds for every case: every linear buffer finite, the
/// same colour bits on 1 and 2 threads, within [`TIME_BOUND`]. Returns the
/// two-thread frame.
pub fn render(name: &str, scene: &Scene) -> Frame {
    let mut one = scene.clone();
    one.render.threads = 1;
    let mut two = scene.clone();
    two.render.threads = 2;
    let t = Instant::now();
    let frame = renderer(&two).render();
    let took = t.elapsed();
    eprintln!("{name}: rendered in {:.0} ms", took.as_secs_f64() * 1e3);
    assert!(
        took <= TIME_BOUND,
        "{name}: {took:?} (bound {TIME_BOUND:?})"
    );
    finite_everywhere(name, &frame);
    let single = renderer(&one).render();
    assert!(
        same_bits(&frame, &single),
        "{name}: 1 and 2 threads give different colours"
    );
    frame
}

fn renderer(scene: &Scene) -> Renderer {
    Renderer::new(scene)
        .unwrap_or_else(|e| panic!("{e}"))
        .keep_light_depth(true)
        .with_layers(true)
}

/// [`render`], and the same at 2 × 2 supersampling (finite, same bits on
/// 1 and 2 threads): every case that can be supersampled is.
pub fn render_both(name: &str, scene: &Scene) -> (Frame, Frame) {
    let frame = render(name, scene);
    let mut ss = scene.clone();
    ss.render.supersample = 2;
    let supersampled = render(&format!("{name} (supersample 2)"), &ss);
    (frame, supersampled)
}

/// The colour bits of two frames agree.
pub fn same_bits(a: &Frame, b: &Frame) -> bool {
    let bits = |f: &Frame| -> Vec<u32> { f.color.iter().flatten().map(|v| v.to_bits()).collect() };
    bits(a) == bits(b)
        && a.depth
            .iter()
            .map(|d| d.to_bits())
            .eq(b.depth.iter().map(|d| d.to_bits()))
}

/// No NaN or infinity anywhere in the frame's linear buffers: colour,
/// depth, every mask, tint and kept depth map, every shading layer.
pub fn finite_everywhere(name: &str, f: &Frame) {
    let rgb = |what: &str, v: &[[f32; 3]]| {
        if let Some(i) = v.iter().position(|c| !c.iter().all(|x| x.is_finite())) {
            panic!("{name}: {what}[{i}] = {:?}", v[i]);
        }
    };
    rgb("color", &f.color);
    if let Some(i) = f.depth.iter().position(|d| !d.is_finite() || *d < 0.0) {
        panic!("{name}: depth[{i}] = {}", f.depth[i]);
    }
    for m in &f.masks {
        assert!(
            m.mask
                .iter()
                .all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
            "{name}: light {} mask",
            m.light
        );
        rgb("tint", &m.tint);
        for d in &m.depth_maps {
            assert!(d.q.iter().all(|v| v.is_finite()), "{name}: a depth map");
        }
    }
    if let Some(l) = &f.layers {
        rgb("background layer", &l.background);
        rgb("ambient layer", &l.ambient);
        rgb("normal layer", &l.normal);
        rgb("transparent layer", &l.transparent);
        for k in &l.lights {
            rgb("diffuse layer", &k.diffuse);
            rgb("specular layer", &k.specular);
        }
    }
}

/// The stored 8-bit colour of pixel (x, y).
pub fn rgb8(f: &Frame, x: u32, y: u32) -> [u8; 3] {
    f.to_rgb8().get_pixel(x, y).0
}

/// Every stored pixel's 8-bit colour.
pub fn pixels(f: &Frame) -> Vec<[u8; 3]> {
    f.to_rgb8().pixels().map(|p| p.0).collect()
}

/// byte = round(255·v): the default display's rule, written out.
pub fn byte(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5).floor() as u8
}

/// Coverage counting: per pixel, the number of front-facing minus
/// back-facing triangles of `objects` (indices into the scene) whose fill
/// covers it, through the renderer's own clipping (`ClipVolume::clip`),
/// divide-and-snap (`Projector`, the renderer's arithmetic) and scanline
/// fill (`fill_polygon`). For a closed mesh seen from outside it is 0 at
/// every pixel, from inside −1: a crack, or a pixel filled twice along a
/// shared edge, shows as any other value.
pub fn coverage(scene: &Scene, objects: &[usize]) -> Vec<i32> {
    counts(scene, objects, |front| if front { 1 } else { -1 })
}

/// Per pixel, the sum of `weight(front)` over the fills of `objects`'
/// triangles that cover it.
fn counts(scene: &Scene, objects: &[usize], weight: fn(bool) -> i32) -> Vec<i32> {
    let proj = Projector::new(scene);
    let (w, h) = (scene.image.width as i32, scene.image.height as i32);
    let mut count = vec![0i32; (w * h) as usize];
    for &oi in objects {
        let o = &scene.objects[oi];
        // The mesh the renderer draws (an adaptive primitive refined for
        // this camera).
        let mesh = scanline::tessellate::object_mesh(scene, oi);
        let mvp = proj.mvp(o);
        let mirrored = o.model_matrix().determinant() < 0.0;
        for t in &mesh.triangles {
            let c = t.map(|i| Projector::clip_of(&mvp, mesh.positions[i as usize]));
            let codes = c.map(|p| proj.vol.outcode(p));
            if codes[0] & codes[1] & codes[2] != 0 {
                continue;
            }
            let v = c.map(|pos| ClipVertex {
                pos,
                attrs: [0.0; MAX_ATTRS],
            });
            let mut out = [v[0]; MAX_POLY];
            let planes = codes[0] | codes[1] | codes[2];
            let n = if planes == 0 {
                out[..3].copy_from_slice(&v);
                3
            } else {
                proj.vol.clip(&v, planes, 0, &mut out)
            };
            if n < 3 {
                continue;
            }
            let pts: Vec<_> = out[..n].iter().map(|c| proj.snapped(c.pos)).collect();
            let area = signed_area2(&pts);
            if area == 0 {
                continue;
            }
            // Front on screen: negative shoelace area (y down), flipped by
            // a mirroring transform.
            let d = weight((area < 0) != mirrored);
            fill_polygon(&pts, (0, h), w, |y, a, b| {
                for x in a..b {
                    count[(y * w + x) as usize] += d;
                }
            });
        }
    }
    count
}

/// Asserts `coverage(scene, objects)` is `expected` at every pixel.
pub fn no_cracks(name: &str, scene: &Scene, objects: &[usize], expected: i32) {
    let c = coverage(scene, objects);
    let w = scene.image.width as usize;
    let bad: Vec<(usize, usize, i32)> = c
        .iter()
        .enumerate()
        .filter(|(_, &v)| v != expected)
        .map(|(i, &v)| (i % w, i / w, v))
        .take(8)
        .collect();
    assert!(
        bad.is_empty(),
        "{name}: front − back coverage is not {expected} at (x, y, count) {bad:?}"
    );
}

/// Pixels where `a` and `b` differ by more than `levels` in a channel.
pub fn differing(a: &Frame, b: &Frame, levels: u8) -> usize {
    pixels(a)
        .iter()
        .zip(pixels(b))
        .filter(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > levels))
        .count()
}

/// Shadow acne against exact shadow rays: pixels light `k`'s mask shadows
/// (< ½) where the reference's exact shadow rays reach the light (≥ ½)
/// and no pixel within 2 (Chebyshev) is shadowed in the reference: not a
/// shadow's edge off by a texel but a dark pixel on a lit surface (acne,
/// or a dot of a dotted line along the terminator). Returns them.
pub fn acne(frame: &Frame, exact: &Frame, k: usize) -> Vec<(usize, usize)> {
    let (w, h) = (frame.width as usize, frame.height as usize);
    let m = &frame.masks[k].mask;
    let e = &exact.masks[k].mask;
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if frame.depth[i] <= 0.0 || !(m[i] < 0.5 && e[i] >= 0.5) {
                continue;
            }
            let near_true_shadow = (y.saturating_sub(2)..(y + 3).min(h)).any(|yy| {
                (x.saturating_sub(2)..(x + 3).min(w)).any(|xx| {
                    let j = yy * w + xx;
                    exact.depth[j] > 0.0 && e[j] < 0.5
                })
            });
            if !near_true_shadow {
                out.push((x, y));
            }
        }
    }
    out
}

/// Pixels away from every silhouette: the pixel and its 8 neighbours all
/// covered, or all uncovered, in the single-sample frame `f`. A
/// supersampled frame mixes colours only at the others.
pub fn interior(f: &Frame) -> Vec<bool> {
    let (w, h) = (f.width as usize, f.height as usize);
    let hit = |x: usize, y: usize| f.depth[y * w + x] > 0.0;
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            (y.saturating_sub(1)..(y + 2).min(h))
                .all(|yy| (x.saturating_sub(1)..(x + 2).min(w)).all(|xx| hit(xx, yy) == hit(x, y)))
        })
        .collect()
}

/// Per pixel, whether any fill of `objects`' triangles (front or back)
/// covers it, by the renderer's clip, snap and fill as [`coverage`].
pub fn covered(scene: &Scene, objects: &[usize]) -> Vec<bool> {
    counts(scene, objects, |_| 1)
        .iter()
        .map(|&c| c > 0)
        .collect()
}
