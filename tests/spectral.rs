//! Colours given by wavelength: every colour key takes `{ wavelength }`,
//! `{ lines }` and `{ spectrum }`, they come out with the right hue, a
//! flat spectrum is neutral, and a bad wavelength or spectrum is a
//! located error (FILE:LINE:COLUMN: FIELD: message, exit 2 from the CLI).

use std::path::Path;
use std::process::Command;

use scanline::glam::DVec3;
use scanline::Scene;

/// A scene with `light`, `ambient`, `background` and `diffuse` as the
/// colour values of those keys (TOML source).
fn scene(light: &str, ambient: &str, background: &str, diffuse: &str) -> String {
    format!(
        "[image]
width = 8
height = 6
background = {background}
[camera]
eye = [0, 0, 5]
target = 0
fov_y = 40
[ambient]
intensity = {ambient}
[[lights]]
position = [2, 2, 5]
intensity = {light}
[materials.m]
kd = 1
diffuse_color = {diffuse}
[[objects]]
sphere = {{ radius = 1 }}
material = \"m\"
"
    )
}

fn parse(text: &str) -> scanline::Result<Scene> {
    Scene::from_toml_str(text, Path::new(""), Some(Path::new("s.toml")))
}

fn light_of(value: &str) -> DVec3 {
    parse(&scene(value, "0", "0", "1")).unwrap().lights[0].intensity
}

/// The channel that dominates, 0 red, 1 green, 2 blue, and by how much
/// over the next.
fn dominant(c: DVec3) -> (usize, f64) {
    let a = c.to_array();
    let k = (0..3)
        .max_by(|&i, &j| a[i].partial_cmp(&a[j]).unwrap())
        .unwrap();
    let next = (0..3)
        .filter(|&i| i != k)
        .map(|i| a[i])
        .fold(f64::MIN, f64::max);
    (k, a[k] / next.max(1e-300))
}

#[test]
fn wavelengths_have_their_hue() {
    // Well inside each primary's band (the sRGB primaries' dominant
    // wavelengths are about 611, 549 and 464 nm): the channel clearly
    // dominates, by at least 4× over the next.
    for (nm, channel) in [(700.0, 0), (546.0, 1), (435.0, 2)] {
        let c = light_of(&format!("{{ wavelength = {nm} }}"));
        let (k, ratio) = dominant(c);
        assert_eq!(k, channel, "{nm} nm: {c}");
        assert!(ratio > 4.0, "{nm} nm: {c}");
        assert!(c.min_element() >= 0.0, "{nm} nm: {c}");
    }
    // The sodium D line is orange: red over green over blue.
    let na = light_of("{ wavelength = 589.0 }");
    assert!(na.x > na.y && na.y > na.z, "{na}");
}

#[test]
fn emitters_have_the_luminance_of_their_scale() {
    // Y of linear sRGB (its RGB → XYZ matrix's second row).
    let y = |c: DVec3| 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
    for v in [
        "{ wavelength = 589.0, scale = 2 }",
        "{ lines = [[404.7, 0.4], [435.8, 1.0], [546.1, 0.9], [577.0, 0.2]], scale = 2 }",
        "{ spectrum = [[400, 0.1], [550, 1.0], [700, 0.3]], scale = 2 }",
    ] {
        let c = light_of(v);
        assert!((y(c) - 2.0).abs() < 1e-12, "{v}: {c}");
    }
    // And the ambient light and the background too.
    let s = parse(&scene(
        "1",
        "{ wavelength = 500, scale = 0.5 }",
        "{ wavelength = 450, scale = 0.25 }",
        "1",
    ))
    .unwrap();
    assert!((y(s.ambient) - 0.5).abs() < 1e-12, "{}", s.ambient);
    assert!((y(s.image.background) - 0.25).abs() < 1e-12);
    assert!(s.image.background.z > s.image.background.x);
}

#[test]
fn a_flat_spectrum_is_neutral_grey() {
    // Flat over the whole range: R = G = B, as an emitter (at luminance
    // `scale`, whatever the curve's level) and as a reflectance (its
    // level kept: 0.5).
    let flat = "{ spectrum = [[360, 0.5], [830, 0.5]], scale = 3 }";
    let c = light_of(flat);
    assert!((c - DVec3::splat(3.0)).abs().max_element() < 1e-12, "{c}");
    let m = parse(&scene(
        "1",
        "0",
        "0",
        "{ spectrum = [[360, 0.5], [830, 0.5]] }",
    ))
    .unwrap();
    let d = m.materials[0].diffuse_color;
    assert!((d - DVec3::splat(0.5)).abs().max_element() < 1e-12, "{d}");
    // A reflectance of 1 everywhere is (1, 1, 1) exactly.
    let one = parse(&scene("1", "0", "0", "{ spectrum = [[360, 1], [830, 1]] }")).unwrap();
    assert_eq!(one.materials[0].diffuse_color, DVec3::ONE);
    // A line as a reflectance: its largest channel is the scale.
    let red = parse(&scene("1", "0", "0", "{ wavelength = 650, scale = 0.8 }")).unwrap();
    let r = red.materials[0].diffuse_color;
    assert!((r.x - 0.8).abs() < 1e-15 && r.y < 0.3 && r.z < 0.1, "{r}");
}

#[test]
fn specular_colours_take_spectra_too() {
    let text = scene("1", "0", "0", "1")
        .replace("diffuse_color = 1", "specular_color = { wavelength = 470 }");
    let s = parse(&text).unwrap();
    let c = s.materials[0].specular_color;
    assert_eq!(dominant(c).0, 2, "{c}");
}

/// The error message of `value` as the light's intensity (line 13).
fn error_of(value: &str) -> String {
    parse(&scene(value, "0", "0", "1")).unwrap_err().to_string()
}

#[test]
fn bad_wavelengths_and_spectra_are_located() {
    // Column of the value on line 13 (`intensity = {…`): 13 is the brace.
    let cases = [
        (
            "{ wavelength = 900 }",
            "s.toml:13:28: lights[0].intensity.wavelength: must be in 360..=830 nm (the CIE 1931 observer's range), got 900",
        ),
        (
            "{ wavelength = 589, colour = 1 }",
            "s.toml:13:33: lights[0].intensity.colour: unknown key \"colour\" (expected one of: wavelength, lines, spectrum, scale)",
        ),
        (
            "{ scale = 2 }",
            "s.toml:13:13: lights[0].intensity.wavelength: a colour table needs one of wavelength, lines or spectrum",
        ),
        (
            "{ wavelength = 589, lines = [[589, 1]] }",
            "s.toml:13:41: lights[0].intensity.lines: give one of wavelength, lines or spectrum, not wavelength and lines",
        ),
        (
            "{ lines = [[589, 1], [1000, 1]] }",
            "s.toml:13:35: lights[0].intensity.lines[1][0]: must be in 360..=830 nm (the CIE 1931 observer's range), got 1000",
        ),
        (
            "{ lines = [[589, -1]] }",
            "s.toml:13:30: lights[0].intensity.lines[0][1]: must be >= 0, got -1",
        ),
        (
            "{ lines = [] }",
            "s.toml:13:23: lights[0].intensity.lines: needs at least 1 [nm, power] pair, found 0",
        ),
        (
            "{ lines = [[589]] }",
            "s.toml:13:24: lights[0].intensity.lines[0]: expected a pair [nm, power], found 1 numbers",
        ),
        (
            "{ spectrum = [[400, 1]] }",
            "s.toml:13:26: lights[0].intensity.spectrum: needs at least 2 [nm, value] pairs, found 1",
        ),
        (
            "{ spectrum = [[500, 1], [450, 1]] }",
            "s.toml:13:37: lights[0].intensity.spectrum[1]: wavelengths must increase: 450 nm follows 500 nm",
        ),
        (
            "{ spectrum = [[400, 0], [700, 0]] }",
            "s.toml:13:13: lights[0].intensity: gives no visible light (luminance 0 after conversion to RGB)",
        ),
        (
            "{ wavelength = 589, scale = -1 }",
            "s.toml:13:41: lights[0].intensity.scale: must be >= 0, got -1",
        ),
        (
            "{ wavelength = \"yellow\" }",
            "s.toml:13:28: lights[0].intensity.wavelength: expected a number, found a string",
        ),
    ];
    for (value, want) in cases {
        assert_eq!(error_of(value), want, "{value}");
    }
}

#[test]
fn the_cli_exits_2_with_one_line() {
    let dir = std::env::temp_dir().join(format!("scanline-spectral-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, scene("{ wavelength = 200 }", "0", "0", "1")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_scanline"))
        .args(["render"])
        .arg(&path)
        .arg("-o")
        .arg(dir.join("out.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(":13:28: lights[0].intensity.wavelength: must be in 360..=830 nm"),
        "{err}"
    );
    assert!(!dir.join("out.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}
