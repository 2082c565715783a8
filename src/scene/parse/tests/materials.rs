//! `[materials]`: names, order, ranges and the transparency keys.

use super::*;

#[test]
fn transparency_keys() {
    let s = parse(MIN).unwrap();
    assert_eq!(
        (
            s.materials[0].kt,
            s.materials[0].ior,
            s.materials[0].thickness
        ),
        (0.0, 1.0, None)
    );
    assert_eq!(s.render.medium_ior, 1.0);
    let s = parse(&min_with(
        "kd = 1",
        "kd = 1\nkt = 0.75\nior = 1.5\nthickness = 0.02",
    ))
    .unwrap();
    let m = &s.materials[0];
    assert_eq!((m.kt, m.ior, m.thickness), (0.75, 1.5, Some(0.02)));
    assert!(m.is_transparent());
    let s = parse(&min_plus("[render]\nmedium_ior = 1.33\n")).unwrap();
    assert_eq!(s.render.medium_ior, 1.33);
    for (from, to, at, msg) in [
        (
            "kd = 1",
            "kd = 1\nkt = 1.5",
            "12:6: materials.m.kt",
            "must be in [0, 1], got 1.5",
        ),
        (
            "kd = 1",
            "kd = 1\nkt = -0.1",
            "12:6: materials.m.kt",
            "must be in [0, 1], got -0.1",
        ),
        (
            "kd = 1",
            "kd = 1\nior = 0",
            "12:7: materials.m.ior",
            "must be > 0, got 0",
        ),
        (
            "kd = 1",
            "kd = 1\nthickness = -1",
            "12:13: materials.m.thickness",
            "must be >= 0, got -1",
        ),
        (
            "kd = 1",
            "kd = 1\nkt = \"glass\"",
            "12:6: materials.m.kt",
            "expected a number, found a string",
        ),
    ] {
        assert_eq!(err(&min_with(from, to)), format!("s.toml:{at}: {msg}"));
    }
    assert_eq!(
        err(&min_plus("[render]\nmedium_ior = -1\n")),
        format!(
            "s.toml:{}:14: render.medium_ior: must be > 0, got -1",
            AFTER + 1
        )
    );
    // A scene built in code is held to the same rules.
    let mut s = parse(MIN).unwrap();
    s.materials[0].kt = f64::NAN;
    assert!(s
        .validate()
        .unwrap_err()
        .to_string()
        .contains("materials.m.kt"));
    s.materials[0].kt = 0.5;
    s.materials[0].ior = f64::INFINITY;
    assert!(s
        .validate()
        .unwrap_err()
        .to_string()
        .contains("materials.m.ior"));
    s.materials[0].ior = 1.5;
    s.materials[0].thickness = Some(-0.5);
    assert!(s
        .validate()
        .unwrap_err()
        .to_string()
        .contains("materials.m.thickness"));
    s.materials[0].thickness = None;
    s.render.medium_ior = 0.0;
    assert!(s
        .validate()
        .unwrap_err()
        .to_string()
        .contains("render.medium_ior"));
}

#[test]
fn materials() {
    let e = err(&min_with("kd = 1", "kd = 1\nshininess = -1"));
    assert_eq!(
        e,
        "s.toml:12:13: materials.m.shininess: must be >= 0, got -1"
    );
    let e = err(&min_with("material = \"m\"", "material = \"blu\""));
    assert_eq!(
        e,
        "s.toml:14:12: objects[0].material: unknown material \"blu\" (defined: m)"
    );
    let e = err(&min_with("[materials.m]\nkd = 1\n", "").replace("\"m\"", "\"x\""));
    assert_eq!(
        e,
        "s.toml:12:12: objects[0].material: unknown material \"x\" (no [materials] are defined)"
    );
    let e = err(&min_with("[materials.m]\nkd = 1", "[materials]\nm = 1"));
    assert_eq!(
        e,
        "s.toml:11:5: materials.m: expected a table, found an integer"
    );
    // Order of appearance, not key order; objects refer by index.
    let text = min_with(
        "[materials.m]\nkd = 1",
        "[materials.zeta]\nkd = 1\n[materials.alpha]\nkd = 0.5",
    )
    .replace("\"m\"", "\"alpha\"");
    let s = parse(&text).unwrap();
    let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["zeta", "alpha"]);
    assert_eq!(s.objects[0].material, 1);
}
