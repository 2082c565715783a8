//! `[[lights]]`: light types, their keys and ranges.

use super::*;

#[test]
fn lights() {
    let e = err(&min_plus(
        "[[lights]]\nposition = 1\n[[lights]]\nposition = 1\nattenuation = [0, 0, 0]\n",
    ));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:15: lights[1].attenuation: must not be all 0",
            AFTER + 4
        )
    );
    let e = err(&min_plus(
        "[[lights]]\nposition = 1\nattenuation = [1, -0.5, 0]\n",
    ));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:19: lights[0].attenuation[1]: must be >= 0, got -0.5",
            AFTER + 2
        )
    );
    let e = err(&min_plus("[[lights]]\ntype = \"laser\"\n"));
    assert_eq!(
        e,
        format!("s.toml:{}:8: lights[0].type: unknown light type \"laser\" (expected one of: point, directional, spot, area)", AFTER + 1)
    );
    let e = err(&min_plus(
        "[[lights]]\ntype = \"spot\"\nposition = 1\ndirection = [0, -1, 0]\ncone = 95\n",
    ));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:8: lights[0].cone: must be in (0, 90] degrees (the cone's half-angle), got 95",
            AFTER + 4
        )
    );
    let e = err(&min_plus(
        "[[lights]]\ntype = \"area\"\nposition = 1\nu = [1, 0, 0]\nsamples = [4, 2]\n",
    ));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:11: lights[0].samples: a segment light (no `v`) has one row: samples = [n, 1]",
            AFTER + 4
        )
    );
    let e = err(&min_plus("[[lights]]\nposition = 1\ncone = 30\n"));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:1: lights[0].cone: \"cone\" is not used by point lights",
            AFTER + 2
        )
    );
    let e = err(&min_plus(
        "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n",
    ));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:13: lights[0].direction: must be non-zero",
            AFTER + 2
        )
    );
    let e = err(&min_plus("[[lights]]\nposition = 1\ndirection = 1\n"));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:1: lights[0].direction: \"direction\" is not used by point lights",
            AFTER + 2
        )
    );
    let e = err(&format!("lights = 3\n{MIN}"));
    assert_eq!(
        e,
        "s.toml:1:10: lights: expected an array of tables ([[lights]]), found an integer"
    );
}
