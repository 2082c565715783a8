//! `[display]`: every key decoded and every bad value located.

use std::path::Path;

use crate::scene::display_settings::{DisplaySettings, Dither, Exposure, Gamma};
use crate::scene::Scene;

/// A minimal valid scene; `[display]` follows on line 15.
const MIN: &str = "[image]
width = 4
height = 3
[camera]
eye = [0, 0, 5]
target = 0
up = [0, 1, 0]
near = 0.1
fov_y = 45
[materials.m]
kd = 1
[[objects]]
sphere = { radius = 1 }
material = \"m\"
[display]
";

fn parse(display: &str) -> crate::Result<DisplaySettings> {
    let text = format!("{MIN}{display}");
    Scene::from_toml_str(&text, Path::new(""), Some(Path::new("s.toml"))).map(|s| s.display)
}

fn err(display: &str) -> String {
    match parse(display) {
        Ok(s) => panic!("expected an error for {display:?}, got {s:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn no_display_table_is_the_default() {
    let text = MIN.replace("[display]\n", "");
    let s = Scene::from_toml_str(&text, Path::new(""), None).unwrap();
    assert_eq!(s.display, DisplaySettings::default());
    assert_eq!(parse("").unwrap(), DisplaySettings::default());
}

#[test]
fn full_table() {
    let s = parse(
        "levels = 8\nmin_intensity = [0.01, 0.012, 0.02]\ngamma = [2.2, 2.3, 2.1]\n\
         a = 0.9\nexposure = 0.5\ndither = \"ordered\"\nbayer = 8\nbit_depth = 16\n",
    )
    .unwrap();
    assert_eq!(s.levels, Some(8));
    assert_eq!(s.min_intensity, Some([0.01, 0.012, 0.02]));
    assert_eq!(s.gamma, Gamma::Power([2.2, 2.3, 2.1]));
    assert_eq!(s.a, [0.9; 3]);
    assert_eq!(s.exposure, Exposure::Scale(0.5));
    assert_eq!(s.dither, Dither::Ordered { size: 8 });
    assert_eq!(s.bit_depth, 16);
    let s = parse("gamma = \"srgb\"\nexposure = 2\ndither = \"floyd-steinberg\"\n").unwrap();
    assert_eq!(
        (s.gamma, s.exposure, s.dither),
        (Gamma::Srgb, Exposure::Scale(2.0), Dither::FloydSteinberg)
    );
    let s = parse("levels = \"linear\"\nexposure = \"clip\"\ndither = \"ordered\"\n").unwrap();
    assert_eq!(s.levels, None);
    assert_eq!(s.exposure, Exposure::Clip);
    assert_eq!(s.dither, Dither::Ordered { size: 4 });
    // min_intensity alone: one logarithmic level per stored value.
    let s = parse("min_intensity = 0.01\n").unwrap();
    assert_eq!((s.levels, s.level_count()), (None, 256));
    assert_eq!(
        parse("levels = 4\ngamma = 1").unwrap().gamma,
        Gamma::Power([1.0; 3])
    );
}

#[test]
fn bad_values_are_located() {
    assert_eq!(
        err("levels = 1\n"),
        "s.toml:16:10: display.levels: must be at least 2, got 1"
    );
    assert_eq!(
        err("levels = 300\n"),
        "s.toml:16:10: display.levels: must be at most 256 (the number of 8-bit values), got 300"
    );
    assert!(parse("levels = 300\nbit_depth = 16\n").is_ok());
    assert_eq!(
        err("levels = 2.5\n"),
        "s.toml:16:10: display.levels: expected an integer (the number of levels) or \"linear\", found a float"
    );
    assert_eq!(
        err("levels = \"log\"\n"),
        "s.toml:16:10: display.levels: unknown levels \"log\" (expected a number of levels, or \"linear\")"
    );
    assert_eq!(
        err("min_intensity = 0\n"),
        "s.toml:16:17: display.min_intensity: must be in (0, 1) (exclusive), got 0"
    );
    assert_eq!(
        err("levels = 8\nmin_intensity = [0.1, 1, 0.1]\n"),
        "s.toml:17:23: display.min_intensity[1]: must be in (0, 1) (exclusive), got 1"
    );
    assert_eq!(
        err("levels = \"linear\"\nmin_intensity = 0.1\n"),
        "s.toml:17:17: display.min_intensity: gives logarithmic levels, but levels = \"linear\"; set levels to their number (such as 256)"
    );
    assert_eq!(
        err("gamma = 0\n"),
        "s.toml:16:9: display.gamma: must be > 0, got 0"
    );
    assert_eq!(
        err("gamma = -2.2\n"),
        "s.toml:16:9: display.gamma: must be > 0, got -2.2"
    );
    assert_eq!(
        err("gamma = \"ntsc\"\n"),
        "s.toml:16:9: display.gamma: unknown gamma \"ntsc\" (expected a number > 0, three of them, or \"srgb\")"
    );
    assert_eq!(
        err("gamma = true\n"),
        "s.toml:16:9: display.gamma: expected a number or an array of 3 numbers, found a boolean"
    );
    assert_eq!(err("a = 0\n"), "s.toml:16:5: display.a: must be > 0, got 0");
    assert_eq!(
        err("a = [1, 1, -1]\n"),
        "s.toml:16:12: display.a[2]: must be > 0, got -1"
    );
    assert_eq!(
        err("exposure = 0\n"),
        "s.toml:16:12: display.exposure: must be > 0, got 0"
    );
    assert_eq!(
        err("exposure = \"bright\"\n"),
        "s.toml:16:12: display.exposure: unknown exposure \"bright\" (expected a factor > 0 or \"clip\")"
    );
    assert_eq!(
        err("dither = \"random\"\n"),
        "s.toml:16:10: display.dither: unknown dither \"random\" (expected one of: none, ordered, floyd-steinberg)"
    );
    assert_eq!(
        err("bayer = 4\n"),
        "s.toml:16:9: display.bayer: only used with dither = \"ordered\""
    );
    assert_eq!(
        err("dither = \"ordered\"\nbayer = 3\n"),
        "s.toml:17:9: display.bayer: must be 2, 4 or 8 (an N×N Bayer matrix), got 3"
    );
    assert_eq!(
        err("bit_depth = 12\n"),
        "s.toml:16:13: display.bit_depth: must be 8 or 16, got 12"
    );
    assert_eq!(
        err("bit_depth = 8.0\n"),
        "s.toml:16:13: display.bit_depth: expected an integer, found a float"
    );
    assert_eq!(
        err("levls = 8\n"),
        "s.toml:16:1: display.levls: unknown key \"levls\" (expected one of: levels, min_intensity, gamma, a, exposure, dither, bayer, bit_depth)"
    );
}
