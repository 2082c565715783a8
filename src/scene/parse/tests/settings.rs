//! `[render]` and `[check]`.

use super::*;

#[test]
fn render_choices() {
    let e = err(&min_plus("[render]\nshading = \"smooth\"\n"));
    assert_eq!(
        e,
        format!("s.toml:{}:11: render.shading: unknown shading \"smooth\" (expected one of: flat, gouraud, phong)", AFTER + 1)
    );
    let e = err(&min_plus("[render]\ninterpolation = \"linear\"\n"));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:17: render.interpolation: unknown interpolation \"linear\" (expected one of: perspective, screen)",
            AFTER + 1
        )
    );
    let s = parse(&min_plus(
        "[render]\nshading = \"flat\"\n[check]\nmax_delta = 0\nfail_over = 7\n",
    ))
    .unwrap();
    assert_eq!(s.render.shading, Shading::Flat);
    assert_eq!(
        s.check,
        CheckSettings {
            max_delta: Some(0),
            fail_over: Some(7),
            ..CheckSettings::default()
        }
    );
}

#[test]
fn check_tolerances() {
    assert_eq!(parse(MIN).unwrap().check, CheckSettings::default());
    let s = parse(&min_plus("[check]\nmax_delta = 65535\n")).unwrap();
    assert_eq!(
        s.check,
        CheckSettings {
            max_delta: Some(65535),
            fail_over: None,
            ..CheckSettings::default()
        }
    );
    assert_eq!(
        err(&min_plus("[check]\nmax_delta = 65536\n")),
        format!(
            "s.toml:{}:13: check.max_delta: must be in 0..=65535, got 65536",
            AFTER + 1
        )
    );
    assert_eq!(
        err(&min_plus("[check]\nmax_delta = 1.5\n")),
        format!(
            "s.toml:{}:13: check.max_delta: expected an integer, found a float",
            AFTER + 1
        )
    );
}
