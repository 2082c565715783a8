//! The render plan (`scanline::plan`, `scanline plan`): one test per reason
//! a pass or term is left out, each against a scene built to have (and a
//! twin built not to have) that reason, and every example scene's plan
//! against what its TOML says, derived here from the parsed scene, not
//! from the renderer.

use std::path::{Path, PathBuf};
use std::process::Command;

use scanline::{Plan, PlanPass, Scene};

/// A small scene: a 4×4 floor seen from above and in front, `lights`
/// (TOML `[[lights]]` tables), `extra` (materials and objects, TOML) and
/// `[render] shading = shading`. Material `floor` is k_s = 0.
fn scene(shading: &str, lights: &str, extra: &str) -> Scene {
    let text = format!(
        r#"
[image]
width = 64
height = 48

[camera]
eye = [0.0, 3.0, 6.0]
target = [0.0, 0.0, 0.0]
fov_y = 45.0

[render]
shading = "{shading}"

[ambient]
intensity = 0.2

{lights}

[materials.floor]
ka = 0.3
kd = 0.7

[[objects]]
plane = {{ size = [4.0, 4.0] }}
material = "floor"

{extra}
"#
    );
    Scene::from_toml_str(&text, Path::new("."), None).expect("test scene parses")
}

const SUN: &str = r#"
[[lights]]
type = "directional"
direction = [-0.3, -1.0, -0.2]
intensity = 1.0
"#;

/// A spot light straight down from (0, 4, 0), cone 30°, with `shadows`.
fn spot(shadows: &str) -> String {
    format!(
        r#"
[[lights]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.0]
cone = 30.0
intensity = 1.0
{shadows}
"#
    )
}

/// A sphere of material `ball` (k_s = `ks`) at `at`.
fn ball(at: [f64; 3], ks: f64) -> String {
    format!(
        r#"
[materials.ball]
ka = 0.3
kd = 0.6
ks = {ks}
shininess = 20.0

[[objects]]
sphere = {{ radius = 0.5, segments = 16, rings = 8 }}
material = "ball"
translate = [{}, {}, {}]
"#,
        at[0], at[1], at[2]
    )
}

fn plan(scene: &Scene) -> Plan {
    scanline::plan(scene).expect("plan")
}

/// The reason of `pass` (for `light`), asserting it exists.
fn reason(plan: &Plan, pass: PlanPass, light: Option<usize>) -> String {
    plan.find(pass, light)
        .unwrap_or_else(|| {
            panic!(
                "no {pass:?} entry for light {light:?} in\n{}",
                plan.to_table()
            )
        })
        .reason
        .clone()
}

/// Asserts that `pass` (for `light`) is left out with a reason starting
/// `why`.
fn assert_skipped(plan: &Plan, pass: PlanPass, light: Option<usize>, why: &str) {
    let r = reason(plan, pass, light);
    assert!(
        !plan.runs(pass, light),
        "{pass:?} should be left out:\n{}",
        plan.to_table()
    );
    assert!(
        r.starts_with(why),
        "{pass:?}: reason {r:?}, expected {why:?}"
    );
}

#[test]
fn shadows_false_leaves_the_shadow_pass_out() {
    for key in ["shadows = false", ""] {
        let s = scene("phong", &spot(key), &ball([0.0, 1.0, 0.0], 0.0));
        assert_skipped(&plan(&s), PlanPass::ShadowPass, Some(0), "shadows = false");
    }
    // `shadows = false` and the key absent are the same scene once read,
    // so the same plan and the same work (what the leave-out benchmark's
    // default/shadows-false and default/shadows-key-absent compare).
    let off = scene("phong", &spot("shadows = false"), "");
    let absent = scene("phong", &spot(""), "");
    assert_eq!(off, absent);
    assert_eq!(plan(&off), plan(&absent));
    // The twin: the same scene with shadows on runs it (the ball is
    // between the spot and the floor).
    let s = scene(
        "phong",
        &spot("shadows = true"),
        &ball([0.0, 1.0, 0.0], 0.0),
    );
    assert!(plan(&s).runs(PlanPass::ShadowPass, Some(0)));
}

#[test]
fn a_light_nothing_can_cast_from_has_no_shadow_pass() {
    let why = "no object can cast a shadow on what this light lights";
    // The floor alone: a plane does not shadow itself (default bias [1, 1]).
    let alone = scene("phong", &spot("shadows = true"), "");
    assert_skipped(&plan(&alone), PlanPass::ShadowPass, Some(0), why);
    // A ball beside the floor and outside the 30° cone: 45° off the axis
    // from the light (3.5 across, 3.5 down), 5.8° of angular radius; the
    // region between the light and the floor ends at x ≤ 2.
    let beside = scene(
        "phong",
        &spot("shadows = true"),
        &ball([3.5, 0.5, 0.0], 0.0),
    );
    assert_skipped(&plan(&beside), PlanPass::ShadowPass, Some(0), why);
    // The spot pointing up: it reaches nothing in view.
    let up = spot("shadows = true").replace("[0.0, -1.0, 0.0]", "[0.0, 1.0, 0.0]");
    assert_skipped(
        &plan(&scene("phong", &up, "")),
        PlanPass::ShadowPass,
        Some(0),
        why,
    );
    // A tile lying on the floor, in the floor's plane: the two are one
    // planar surface, which does not shadow itself either.
    let tile = "[[objects]]\nplane = { size = [1.0, 1.5] }\nmaterial = \"floor\"\ntranslate = [0.5, 0.0, -0.5]\n";
    let tiled = scene("phong", &spot("shadows = true"), tile);
    assert_skipped(&plan(&tiled), PlanPass::ShadowPass, Some(0), why);
    // Its twin a little above the floor does shadow it.
    let raised = tile.replace("[0.5, 0.0, -0.5]", "[0.5, 0.01, -0.5]");
    let above = scene("phong", &spot("shadows = true"), &raised);
    assert!(plan(&above).runs(PlanPass::ShadowPass, Some(0)));
    // The twin: the ball under the light casts on the floor.
    let under = scene(
        "phong",
        &spot("shadows = true"),
        &ball([0.0, 1.0, 0.0], 0.0),
    );
    assert!(plan(&under).runs(PlanPass::ShadowPass, Some(0)));
    let off = scene("phong", &spot(""), &ball([0.0, 1.0, 0.0], 0.0));
    let a = scanline::render(&under).expect("render");
    let b = scanline::render(&off).expect("render");
    assert_ne!(
        a.rgb8_bytes(),
        b.rgb8_bytes(),
        "the ball's shadow is missing"
    );
}

#[test]
fn leaving_a_casterless_shadow_pass_out_draws_the_lit_picture() {
    // Nothing casts: with shadows on, every mask value is 1 where the
    // light reaches, so the picture is the one with shadows off.
    let on = scene(
        "phong",
        &spot("shadows = true"),
        &ball([3.5, 0.5, 0.0], 0.3),
    );
    let off = scene(
        "phong",
        &spot("shadows = false"),
        &ball([3.5, 0.5, 0.0], 0.3),
    );
    assert!(!plan(&on).runs(PlanPass::ShadowPass, Some(0)));
    let a = scanline::render(&on).expect("render");
    let b = scanline::render(&off).expect("render");
    assert_eq!(a.rgb8_bytes(), b.rgb8_bytes());
}

#[test]
fn k_s_zero_everywhere_leaves_the_specular_term_out() {
    let flat_only = scene("phong", SUN, &ball([0.0, 0.5, 0.0], 0.0));
    assert_skipped(
        &plan(&flat_only),
        PlanPass::Specular,
        None,
        "k_s = 0 on every material, so no specular term and no halfway vector",
    );
    let shiny = scene("phong", SUN, &ball([0.0, 0.5, 0.0], 0.4));
    let p = plan(&shiny);
    assert!(p.runs(PlanPass::Specular, None));
    assert_eq!(reason(&p, PlanPass::Specular, None), "k_s > 0 on ball");
}

#[test]
fn a0_one_a1_a2_zero_leaves_attenuation_out() {
    let light = |a: &str| {
        format!(
            "[[lights]]\ntype = \"point\"\nposition = [1.0, 3.0, 1.0]\nintensity = 1.0\nattenuation = {a}\n"
        )
    };
    let none = scene("gouraud", &light("[1.0, 0.0, 0.0]"), "");
    assert_skipped(
        &plan(&none),
        PlanPass::Attenuation,
        Some(0),
        "a0 = 1, a1 = a2 = 0, so no attenuation",
    );
    let some = scene("gouraud", &light("[1.0, 0.0, 0.1]"), "");
    assert!(plan(&some).runs(PlanPass::Attenuation, Some(0)));
    // A directional light is never attenuated.
    assert_skipped(
        &plan(&scene("gouraud", SUN, "")),
        PlanPass::Attenuation,
        Some(0),
        "a directional light is not attenuated",
    );
}

#[test]
fn no_transparent_material_leaves_the_transparency_pass_out() {
    assert_skipped(
        &plan(&scene("phong", SUN, &ball([0.0, 0.5, 0.0], 0.2))),
        PlanPass::Transparency,
        None,
        "no transparent material",
    );
    let glass = ball([0.0, 0.5, 0.0], 0.2)
        .replace("shininess = 20.0", "shininess = 20.0\nkt = 0.6\nior = 1.5");
    let p = plan(&scene("phong", SUN, &glass));
    assert!(p.runs(PlanPass::Transparency, None));
    assert!(reason(&p, PlanPass::Transparency, None).starts_with("k_t > 0 on ball"));
}

#[test]
fn flat_shading_leaves_normal_interpolation_out() {
    assert_skipped(
        &plan(&scene("flat", SUN, "")),
        PlanPass::NormalInterpolation,
        None,
        "flat shading, so no normal interpolation",
    );
    assert!(plan(&scene("phong", SUN, "")).runs(PlanPass::NormalInterpolation, None));
}

#[test]
fn an_object_outside_the_frustum_is_culled_and_still_casts_its_shadow() {
    // The camera looks 26.6° down at the origin with a 22.5° half field:
    // a cube at (0, 5, 0) is 45° above the view axis, out of view, and
    // between the point light at (0, 8, 0) and the floor.
    let light = "[[lights]]\ntype = \"point\"\nposition = [0.0, 8.0, 0.0]\nintensity = 1.0\nshadows = true\n";
    let cube =
        "[[objects]]\ncube = { size = 1.5 }\nmaterial = \"floor\"\ntranslate = [0.0, 5.0, 0.0]\n";
    let with = scene("phong", light, cube);
    let p = plan(&with);
    let culled: Vec<_> = p
        .entries
        .iter()
        .filter(|e| e.pass == PlanPass::Vertices && !e.runs)
        .collect();
    assert_eq!(culled.len(), 1, "{}", p.to_table());
    assert_eq!(culled[0].object, Some(1));
    assert!(culled[0]
        .reason
        .starts_with("entirely outside the view frustum"));
    assert!(culled[0].reason.contains("it still casts shadows"));
    assert!(p.to_table().contains("vertices (object 1)"));
    assert!(p
        .to_json()
        .contains("\"reason\": \"object 1: entirely outside the view frustum"));
    assert!(p.runs(PlanPass::ShadowPass, Some(0)));
    // Its shadow is on the floor: darker than the frame without the cube.
    let without = scene("phong", light, "");
    assert!(plan(&without).runs(PlanPass::Vertices, None));
    let a = scanline::render(&with).expect("render");
    let b = scanline::render(&without).expect("render");
    let sum = |f: &scanline::Frame| f.rgb8_bytes().iter().map(|v| u64::from(*v)).sum::<u64>();
    assert!(sum(&a) < sum(&b), "the culled cube casts no shadow");
}

#[test]
fn the_default_display_leaves_level_mapping_out() {
    assert_skipped(
        &plan(&scene("phong", SUN, "")),
        PlanPass::Display,
        None,
        "the default display, so no level mapping",
    );
    let mapped = format!("{SUN}\n[display]\nlevels = 8\n");
    assert!(plan(&scene("phong", &mapped, "")).runs(PlanPass::Display, None));
}

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/scenes")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "{} example scenes", files.len());
    files
}

/// What each example's plan must say, from its TOML: the shading, the
/// materials' k_s and k_t, each light's kind, attenuation and `shadows`,
/// `[display]`, `supersample`, `[overlay]`. Every example scene shows all
/// its objects (none culled) and every shadow-casting light in them has
/// an object over a receiver (its shadow pass runs), by construction of
/// the examples (their golden images show the shadows).
fn check_example(path: &Path, s: &Scene, p: &Plan) {
    let name = path.display();
    let used: Vec<&scanline::Material> =
        s.objects.iter().map(|o| &s.materials[o.material]).collect();
    let lit = s.lights.iter().any(|l| l.intensity != glam::DVec3::ZERO);
    assert!(p.runs(PlanPass::CameraRaster, None), "{name}");
    assert!(
        p.entries
            .iter()
            .all(|e| e.pass != PlanPass::Vertices || e.runs),
        "{name}: an example object culled\n{}",
        p.to_table()
    );
    let specular = lit && used.iter().any(|m| m.ks != glam::DVec3::ZERO);
    assert_eq!(
        p.runs(PlanPass::Specular, None),
        specular,
        "{name}: specular"
    );
    let transparent = used.iter().any(|m| m.kt > 0.0);
    assert_eq!(
        p.runs(PlanPass::Transparency, None),
        transparent,
        "{name}: transparency"
    );
    let shadows = s.lights.iter().any(|l| l.shadow.enabled);
    let normals = match s.render.shading {
        scanline::Shading::Flat => false,
        scanline::Shading::Phong => true,
        scanline::Shading::Gouraud => shadows || transparent,
    };
    assert_eq!(
        p.runs(PlanPass::NormalInterpolation, None),
        normals,
        "{name}: normals"
    );
    for (i, l) in s.lights.iter().enumerate() {
        let l_name = format!("{name}: light {i}");
        assert_eq!(
            p.runs(PlanPass::ShadowPass, Some(i)),
            l.shadow.enabled,
            "{l_name}"
        );
        if !l.shadow.enabled {
            assert_eq!(
                reason(p, PlanPass::ShadowPass, Some(i)),
                "shadows = false",
                "{l_name}"
            );
        }
        let directional = matches!(l.kind, scanline::LightKind::Directional { .. });
        let unattenuated = l.attenuation == [1.0, 0.0, 0.0];
        assert_eq!(
            p.runs(PlanPass::Attenuation, Some(i)),
            !directional && !unattenuated,
            "{l_name}: attenuation"
        );
    }
    let default_display = s.display == scanline::DisplaySettings::default();
    assert_eq!(
        p.runs(PlanPass::Display, None),
        !default_display,
        "{name}: display"
    );
    if default_display {
        assert!(reason(p, PlanPass::Display, None)
            .starts_with("the default display, so no level mapping"));
    }
    assert_eq!(
        p.runs(PlanPass::Supersampling, None),
        s.render.supersample > 1,
        "{name}"
    );
    assert_eq!(
        p.runs(PlanPass::Overlays, None),
        s.overlay.any(),
        "{name}: overlays"
    );
}

#[test]
fn every_example_scene_is_planned_as_its_toml_says() {
    for path in examples() {
        let s = Scene::from_file(&path).expect("example parses");
        check_example(&path, &s, &plan(&s));
    }
}

/// One line of `--json`: `{"pass": "…", "light": null|N, "runs": B,
/// "reason": "…"}` → (pass, light, runs), or `None` when the line has any
/// other form.
fn parse_json_line(line: &str) -> Option<(String, Option<usize>, bool)> {
    let line = line.trim().trim_end_matches(',');
    let rest = line.strip_prefix("{\"pass\": \"")?;
    let (pass, rest) = rest.split_once("\", \"light\": ")?;
    let (light, rest) = rest.split_once(", \"runs\": ")?;
    let (runs, rest) = rest.split_once(", \"reason\": \"")?;
    let reason = rest.strip_suffix("\"}")?;
    // The reason is a JSON string without unescaped quotes.
    let mut escaped = false;
    for c in reason.chars() {
        if c == '"' && !escaped {
            return None;
        }
        escaped = c == '\\' && !escaped;
    }
    let light = match light {
        "null" => None,
        n => Some(n.parse().ok()?),
    };
    let runs = match runs {
        "true" => true,
        "false" => false,
        _ => return None,
    };
    Some((pass.to_string(), light, runs))
}

#[test]
fn scanline_plan_prints_every_example_as_table_and_json() {
    let bin = env!("CARGO_BIN_EXE_scanline");
    for path in examples() {
        let s = Scene::from_file(&path).expect("example parses");
        let expected = plan(&s);
        let json = Command::new(bin)
            .arg("plan")
            .arg(&path)
            .arg("--json")
            .output()
            .expect("run");
        assert!(
            json.status.success(),
            "{}",
            String::from_utf8_lossy(&json.stderr)
        );
        let text = String::from_utf8(json.stdout).expect("UTF-8");
        let body = text
            .strip_prefix("{\"passes\": [\n")
            .and_then(|t| t.strip_suffix("\n]}\n"))
            .unwrap_or_else(|| panic!("{}: not the JSON form:\n{text}", path.display()));
        let got: Vec<_> = body
            .lines()
            .map(|l| parse_json_line(l).unwrap_or_else(|| panic!("bad line {l:?}")))
            .collect();
        let want: Vec<_> = expected
            .entries
            .iter()
            .map(|e| (e.pass.name().to_string(), e.light, e.runs))
            .collect();
        assert_eq!(got, want, "{}", path.display());
        let table = Command::new(bin)
            .arg("plan")
            .arg(&path)
            .output()
            .expect("run");
        assert!(table.status.success());
        let table = String::from_utf8(table.stdout).expect("UTF-8");
        assert_eq!(table.lines().count(), expected.entries.len());
        for (line, e) in table.lines().zip(&expected.entries) {
            assert!(
                line.starts_with(if e.runs { "runs  " } else { "skip  " }),
                "{line}"
            );
            assert!(
                line.contains(&e.label()) && line.ends_with(&e.reason),
                "{line}"
            );
        }
    }
}
