//! The shadow pass's footprints (module `render::footprint`) leave out
//! the look-ups and the parts of the light passes no shadow can come from;
//! they must leave every mask as the full pass makes it. The full pass is
//! what a renderer keeping its light depth maps runs (the footprints are
//! off then, the maps being read whole), so each scene is rendered both
//! ways and compared bit for bit: the masks and the colours.
//!
//! The scenes are drawn from a fixed-seed generator: a floor (a plane
//! normal to an axis, which the footprints cut receivers by), boxes,
//! spheres and a tilted panel resting on it, floating or sunk into it,
//! under directional, point, spot and area lights (some below the
//! floor, which then shadows what stands on it), with PCF radii 0 to 2
//! and maps both sized to the receivers and given. A second set of
//! scenes adds glass (clear and tinted, whose light lists the footprints
//! limit too) and floors made of coplanar tiles, side by side and
//! overlapping (which module `casters` lets not shadow each other).

use std::path::Path;

mod common;

use common::Rng;
use scanline::{Renderer, Scene};

fn light(rng: &mut Rng) -> String {
    let pcf = rng.next() % 3;
    let map = if rng.next() % 2 == 0 {
        String::new()
    } else {
        format!(
            "shadow_map = {}\n",
            [256, 512, 300][(rng.next() % 3) as usize]
        )
    };
    let (x, y, z) = (
        rng.range(-2.0, 2.0),
        // Mostly above the floor, sometimes below it (the floor then
        // shadows what stands on it).
        if rng.next() % 4 == 0 {
            rng.range(-2.0, -0.3)
        } else {
            rng.range(0.6, 4.0)
        },
        rng.range(-2.0, 2.0),
    );
    let down = if y < 0.0 { 1.0 } else { -1.0 };
    let kind = match rng.pick(&["directional", "point", "spot", "area", "segment"]) {
        "directional" => format!(
            "type = \"directional\"\ndirection = [{:.3}, {down}, {:.3}]\n",
            rng.range(-1.5, 1.5),
            rng.range(-1.5, 1.5)
        ),
        "point" => format!("type = \"point\"\nposition = [{x:.3}, {y:.3}, {z:.3}]\n"),
        "spot" => format!(
            "type = \"spot\"\nposition = [{x:.3}, {y:.3}, {z:.3}]\ndirection = [{:.3}, {down}, {:.3}]\ncone = {:.1}\n",
            -x * 0.3,
            -z * 0.3,
            rng.range(20.0, 85.0)
        ),
        "area" => format!(
            "type = \"area\"\nposition = [{x:.3}, {y:.3}, {z:.3}]\nu = [0.6, 0.0, 0.0]\nv = [0.0, 0.0, 0.5]\nsamples = [2, 2]\n"
        ),
        _ => format!(
            "type = \"area\"\nposition = [{x:.3}, {y:.3}, {z:.3}]\nu = [0.0, 0.0, 0.8]\nsamples = [3, 1]\n"
        ),
    };
    format!("[[lights]]\n{kind}intensity = 0.8\nshadows = true\npcf = {pcf}\n{map}\n")
}

fn object(rng: &mut Rng, glass: bool) -> String {
    let (x, z) = (rng.range(-1.8, 1.8), rng.range(-1.8, 1.8));
    // Resting on the floor, floating above it or sunk into it.
    let lift = rng.pick(&["rest", "float", "sink"]);
    let shape = rng.pick(&["cube", "sphere", "panel"]);
    let size = rng.range(0.2, 0.9);
    let y = match lift {
        "rest" => size * 0.5,
        "float" => size * 0.5 + rng.range(0.05, 1.0),
        _ => size * 0.5 - rng.range(0.05, size * 0.4),
    };
    let (body, rotate) = match shape {
        "cube" => (
            format!("cube = {{ size = {size:.3} }}"),
            format!("[0.0, {:.1}, 0.0]", rng.range(0.0, 90.0)),
        ),
        "sphere" => (
            format!(
                "sphere = {{ radius = {:.3}, segments = 16, rings = 8 }}",
                size * 0.5
            ),
            "[0.0, 0.0, 0.0]".to_string(),
        ),
        _ => (
            format!("plane = {{ size = [{size:.3}, {size:.3}] }}"),
            format!(
                "[{:.1}, 0.0, {:.1}]",
                rng.range(-80.0, 80.0),
                rng.range(-80.0, 80.0)
            ),
        ),
    };
    // Now and then glass, clear or tinted, one- or two-sided.
    let (material, sides) = if glass && rng.next() % 2 == 0 {
        (
            rng.pick(&["clear", "tinted"]),
            if rng.next() % 2 == 0 {
                "two_sided = true\n"
            } else {
                ""
            },
        )
    } else {
        ("m", "")
    };
    format!(
        "[[objects]]\n{body}\nmaterial = \"{material}\"\n{sides}translate = [{x:.3}, {y:.3}, {z:.3}]\nrotate = {rotate}\n\n"
    )
}

/// The floor: one plane, or (`tiles`) sometimes coplanar tiles side by
/// side, or a tile lying on it.
fn floor(rng: &mut Rng, tiles: bool) -> String {
    let plane = |size: [f64; 2], at: [f64; 2], m: &str| {
        format!(
            "[[objects]]\nplane = {{ size = [{:.3}, {:.3}] }}\nmaterial = \"{m}\"\ntranslate = [{:.3}, 0.0, {:.3}]\n\n",
            size[0], size[1], at[0], at[1]
        )
    };
    match if tiles { rng.next() % 3 } else { 0 } {
        0 => plane([8.0, 8.0], [0.0, 0.0], "m"),
        1 => {
            let cut = rng.range(-2.0, 2.0);
            plane([cut + 4.0, 8.0], [(cut - 4.0) * 0.5, 0.0], "m")
                + &plane([4.0 - cut, 8.0], [(cut + 4.0) * 0.5, 0.0], "n")
        }
        _ => {
            plane([8.0, 8.0], [0.0, 0.0], "m")
                + &plane(
                    [rng.range(0.5, 3.0), rng.range(0.5, 3.0)],
                    [rng.range(-1.5, 1.5), rng.range(-1.5, 1.5)],
                    "n",
                )
        }
    }
}

fn random_scene(rng: &mut Rng, more: bool) -> String {
    let shading = rng.pick(&["flat", "gouraud", "phong"]);
    // Now and then a telephoto lens from far away: the visible points,
    // rebuilt from f32 depths, then stray furthest from their surfaces.
    let (far, fov) = if rng.next() % 5 == 0 {
        (400.0, 0.8)
    } else {
        (1.0, 50.0)
    };
    let mut s = format!(
        "[image]\nwidth = 96\nheight = 64\n\n[camera]\neye = [{:.3}, {:.3}, {:.3}]\ntarget = [0.0, 0.3, 0.0]\nfov_y = {fov}\nfar = 5000.0\n\n[render]\nshading = \"{shading}\"\n\n[ambient]\nintensity = 0.2\n\n[materials.m]\nka = 0.3\nkd = [0.7, 0.6, 0.5]\nks = 0.3\nshininess = 20.0\n\n[materials.n]\nka = 0.3\nkd = [0.3, 0.6, 0.7]\nks = 0.3\nshininess = 20.0\n\n[materials.clear]\nka = 0.05\nkd = 0.05\nks = 0.8\nshininess = 80.0\nkt = 0.7\nior = 1.5\n\n[materials.tinted]\nka = 0.1\nkd = [0.2, 0.7, 0.3]\nks = 0.5\nshininess = 40.0\nkt = 0.5\nior = 1.3\n\n",
        rng.range(-2.0, 2.0) * far,
        rng.range(0.5, 4.0) * far,
        5.0 * far
    );
    for _ in 0..1 + rng.next() % 2 {
        s += &light(rng);
    }
    s += &floor(rng, more);
    for _ in 0..1 + rng.next() % 4 {
        s += &object(rng, more);
    }
    s
}

/// Renders `cases` scenes from `seed` lean and with the full pass and
/// compares their masks and colours; returns how many mask values are
/// shadowed (below 1).
fn compare_generated(seed: u64, cases: usize, more: bool) -> usize {
    let mut rng = Rng(seed);
    let mut shadowed = 0;
    for case in 0..cases {
        let text = random_scene(&mut rng, more);
        let scene = Scene::from_toml_str(&text, Path::new("."), None)
            .unwrap_or_else(|e| panic!("case {case}: {e}\n{text}"));
        let lean = Renderer::new(&scene).expect("renderer").render();
        let full = Renderer::new(&scene)
            .expect("renderer")
            .keep_light_depth(true)
            .render();
        assert_eq!(lean.masks.len(), full.masks.len(), "case {case}");
        for (a, b) in lean.masks.iter().zip(&full.masks) {
            let differ = a
                .mask
                .iter()
                .zip(&b.mask)
                .filter(|(x, y)| x.to_bits() != y.to_bits())
                .count();
            assert_eq!(
                differ, 0,
                "case {case}: {differ} mask pixels differ\n{text}"
            );
            assert!(a.tint == b.tint, "case {case}: tints differ\n{text}");
            shadowed += a.mask.iter().filter(|&&m| m < 1.0).count();
        }
        assert!(
            lean.color == full.color,
            "case {case}: colours differ\n{text}"
        );
    }
    shadowed
}

#[test]
fn footprints_leave_every_mask_as_the_full_pass_makes_it() {
    let shadowed = compare_generated(0x9E37_79B9_7F4A_7C15, 64, false);
    // The scenes do have shadows to get wrong.
    assert!(shadowed > 10_000, "{shadowed} shadowed or unlit pixels");
}

#[test]
fn footprints_leave_glass_and_tiled_floors_as_the_full_pass_makes_them() {
    let shadowed = compare_generated(0xD1B5_4A32_D192_ED03, 48, true);
    assert!(shadowed > 10_000, "{shadowed} shadowed or unlit pixels");
}

#[test]
fn footprints_leave_the_example_scenes_masks_as_they_were() {
    for name in [
        "shadows-directional",
        "shadows-point",
        "shadows-spot",
        "shadows-area",
        "glass-sphere",
        "glass-panes",
    ] {
        let path = format!("{}/examples/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let scene = Scene::from_file(&path).expect("scene");
        let lean = Renderer::new(&scene).expect("renderer").render();
        let full = Renderer::new(&scene)
            .expect("renderer")
            .keep_light_depth(true)
            .render();
        for (a, b) in lean.masks.iter().zip(&full.masks) {
            assert!(a.mask == b.mask, "{name}: masks differ");
        }
        assert!(lean.color == full.color, "{name}: colours differ");
    }
}
