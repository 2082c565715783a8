//! The settings a study measures: the cross product of the varied keys'
//! values, each a scene read back by the scene parser.
//!
//! ```text
//!  scene file ─► TOML document ─► per setting: segments (every primitive),
//!                                 then the other keys (compare's machinery:
//!                                 the same key paths, the same checks)
//!                                   ─► Scene::from_toml_str ─► Setting
//! ```
//!
//! The keys are those `compare --vary` takes ([`Vary`]: a dotted path or a
//! bare key of `[image]`, `[camera]`, `[render]`, `[display]`,
//! `[[lights]]` or `[overlay]`, such as `shading`, `supersample`,
//! `shadow_map`, `pcf`), plus [`SEGMENTS`]: the tessellation of every
//! primitive at once (sphere and torus `segments = n`, `rings = n / 2`, at
//! least 2 for a sphere and 3 for a torus; cylinder `segments = n`). The
//! first key varies slowest: settings are in cross-product order with the
//! first `--vary` outermost.
//!
//! What it does not do: render or measure (the parent module).

use std::path::Path;

use crate::compare::{document, flag_error, scene_with, Vary};
use crate::error::Result;
use crate::scene::Scene;

/// The key that sets every primitive's tessellation.
pub const SEGMENTS: &str = "segments";

/// The largest `segments` a study takes.
pub const MAX_SEGMENTS: u32 = 4096;

/// The most settings one study may have.
pub const MAX_SETTINGS: usize = 10_000;

/// One setting of a study: a value per varied key and the scene with them.
#[derive(Debug, Clone)]
pub struct Setting {
    /// The value of each varied key, as given.
    pub values: Vec<String>,
    /// The scene with those values set.
    pub scene: Scene,
}

/// Where the scene comes from: its TOML text, the directory its relative
/// paths are resolved against, and the file it was read from (for
/// errors; `None` for the built-in default scene).
#[derive(Debug, Clone, Copy)]
pub struct Source<'a> {
    /// The scene file's text.
    pub text: &'a str,
    /// The directory of relative mesh paths.
    pub base_dir: &'a Path,
    /// The file, for error locations.
    pub label: Option<&'a Path>,
}

/// Sets every sphere's, torus's and cylinder's tessellation in the scene
/// document to `n`; errors if the scene has none.
fn set_segments(doc: &mut toml::Table, n: u32, flag: &str) -> Result<()> {
    let mut found = false;
    if let Some(toml::Value::Array(objects)) = doc.get_mut("objects") {
        for o in objects {
            let toml::Value::Table(t) = o else { continue };
            for (name, min_rings) in [("sphere", Some(2)), ("torus", Some(3)), ("cylinder", None)] {
                if let Some(toml::Value::Table(p)) = t.get_mut(name) {
                    p.insert("segments".into(), toml::Value::Integer(n.into()));
                    if let Some(min) = min_rings {
                        let rings = (n / 2).max(min);
                        p.insert("rings".into(), toml::Value::Integer(rings.into()));
                    }
                    found = true;
                }
            }
        }
    }
    if found {
        Ok(())
    } else {
        Err(flag_error(
            &format!("{flag} {SEGMENTS}={n}"),
            "the scene has no sphere, torus or cylinder to tessellate",
        ))
    }
}

/// A `segments` value: an integer in 3..=[`MAX_SEGMENTS`].
fn segments_value(value: &str, flag: &str) -> Result<u32> {
    value
        .trim()
        .parse::<u32>()
        .ok()
        .filter(|n| (3..=MAX_SEGMENTS).contains(n))
        .ok_or_else(|| {
            flag_error(
                &format!("{flag} {SEGMENTS}={value}"),
                format!("must be an integer in 3..={MAX_SEGMENTS}"),
            )
        })
}

/// The scene of `doc` with each `(key, value)` set: `segments` on the
/// document, every other key through compare's machinery.
pub(crate) fn scene_for(
    doc: &toml::Table,
    picks: &[(&Vary, &String)],
    source: &Source<'_>,
    flag: &str,
) -> Result<Scene> {
    let mut doc = doc.clone();
    let mut rest = Vec::new();
    let mut shown = flag.to_string();
    for &(v, value) in picks {
        if v.key == SEGMENTS {
            set_segments(&mut doc, segments_value(value, flag)?, flag)?;
            shown = format!("{flag} {SEGMENTS}={value}");
        } else {
            rest.push((v, value));
        }
    }
    scene_with(&doc, &rest, source.base_dir, source.label, &shown)
}

/// Checks the varied keys: at least one, none twice, each with a value,
/// at most [`MAX_SETTINGS`] settings in all.
fn check_keys(vary: &[Vary], flag: &str) -> Result<usize> {
    if vary.is_empty() {
        return Err(flag_error(flag, "nothing to vary: give KEY=V1,V2,..."));
    }
    for (i, v) in vary.iter().enumerate() {
        if vary[..i].iter().any(|w| w.key == v.key) {
            return Err(flag_error(flag, format!("{:?} is varied twice", v.key)));
        }
    }
    let mut total = 1usize;
    for v in vary {
        total = total.saturating_mul(v.values.len());
    }
    if total > MAX_SETTINGS {
        return Err(flag_error(
            flag,
            format!("{total} settings; at most {MAX_SETTINGS} can be studied at once"),
        ));
    }
    Ok(total)
}

/// Every setting of the cross product of `vary`'s values, the first key
/// outermost. `flag` names the option in errors (`--vary`).
pub fn settings(source: &Source<'_>, vary: &[Vary], flag: &str) -> Result<Vec<Setting>> {
    let total = check_keys(vary, flag)?;
    let doc = document(source.text, source.label)?;
    let mut out = Vec::with_capacity(total);
    for index in 0..total {
        // Mixed radix, the last key fastest.
        let mut picks = Vec::with_capacity(vary.len());
        let mut r = index;
        for v in vary.iter().rev() {
            picks.push((v, &v.values[r % v.values.len()]));
            r /= v.values.len();
        }
        picks.reverse();
        let scene = scene_for(&doc, &picks, source, flag)?;
        out.push(Setting {
            values: picks.iter().map(|(_, value)| (*value).clone()).collect(),
            scene,
        });
    }
    Ok(out)
}

/// The scene of a `--reference KEY=VALUE …` variant: each spec one key
/// with one value (`segments` too). `flag` names the option in errors.
pub fn variant(source: &Source<'_>, keys: &[Vary], flag: &str) -> Result<Scene> {
    for k in keys {
        if k.values.len() != 1 {
            return Err(flag_error(
                flag,
                format!("{}: give one value (KEY=VALUE)", k.key),
            ));
        }
    }
    check_keys(keys, flag)?;
    let doc = document(source.text, source.label)?;
    let picks: Vec<(&Vary, &String)> = keys.iter().map(|k| (k, &k.values[0])).collect();
    scene_for(&doc, &picks, source, flag)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Shape;

    fn source() -> Source<'static> {
        Source {
            text: crate::scene::DEFAULT_SCENE_TOML,
            base_dir: Path::new("examples/scenes"),
            label: None,
        }
    }

    fn vary(spec: &str) -> Vary {
        Vary::parse(spec, "--vary").unwrap()
    }

    #[test]
    fn cross_product_order_is_first_key_outermost() {
        let s = settings(
            &source(),
            &[vary("shading=flat,phong"), vary("fov_y=30,40,50")],
            "--vary",
        )
        .unwrap();
        let values: Vec<String> = s.iter().map(|s| s.values.join(" ")).collect();
        assert_eq!(
            values,
            ["flat 30", "flat 40", "flat 50", "phong 30", "phong 40", "phong 50"]
        );
        assert_eq!(s[4].scene.render.shading, crate::Shading::Phong);
        assert_eq!(s[4].scene.camera.fov_y, 40.0);
    }

    #[test]
    fn segments_sets_every_primitive() {
        let s = settings(&source(), &[vary("segments=8,5")], "--vary").unwrap();
        let mut seen = 0;
        for o in &s[0].scene.objects {
            match o.shape {
                Shape::Sphere {
                    segments, rings, ..
                } => {
                    assert_eq!((segments, rings), (8, 4));
                    seen += 1;
                }
                Shape::Torus {
                    segments, rings, ..
                } => {
                    assert_eq!((segments, rings), (8, 4));
                    seen += 1;
                }
                _ => {}
            }
        }
        assert_eq!(seen, 2);
        // At least three rings around a torus's tube.
        assert!(s[1].scene.objects.iter().any(|o| matches!(
            o.shape,
            Shape::Torus {
                segments: 5,
                rings: 3,
                ..
            }
        )));
        let e = settings(&source(), &[vary("segments=2")], "--vary").unwrap_err();
        assert_eq!(
            e.to_string(),
            "--vary segments=2: must be an integer in 3..=4096"
        );
    }

    #[test]
    fn keys_are_checked_like_compare_does() {
        let e = settings(&source(), &[vary("shininess=1,2")], "--vary").unwrap_err();
        assert!(e.is_input());
        assert!(e.to_string().contains("materials.NAME.shininess"), "{e}");
        let e = settings(&source(), &[vary("shading=glossy")], "--vary").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("--vary shading=glossy: render.shading: unknown shading"),
            "{e}"
        );
        let e = settings(
            &source(),
            &[vary("segments=8"), vary("shading=glossy")],
            "--vary",
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("--vary segments=8 shading=glossy: render.shading:"),
            "{e}"
        );
        let e = settings(&source(), &[vary("pcf=1"), vary("pcf=2")], "--vary").unwrap_err();
        assert_eq!(e.to_string(), "--vary: \"pcf\" is varied twice");
        assert!(settings(&source(), &[], "--vary").is_err());
    }

    #[test]
    fn reference_variants_take_one_value() {
        let keys = [Vary::parse("segments=256", "--reference").unwrap()];
        let s = variant(&source(), &keys, "--reference").unwrap();
        assert!(s.objects.iter().any(|o| matches!(
            o.shape,
            Shape::Sphere {
                segments: 256,
                rings: 128,
                ..
            }
        )));
        let keys = [Vary::parse("pcf=1,2", "--reference").unwrap()];
        assert!(variant(&source(), &keys, "--reference").is_err());
    }
}
