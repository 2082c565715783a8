//! Decoding the `[check]` table into [`CheckSettings`].
//!
//! ```toml
//! [check]
//! max_delta = 1            # levels (of 255, or 65535), 0..=65535
//! fail_over = 10           # pixels
//! min_cluster = 3          # pixels, ≥ 1: smaller clusters of failing pixels do not count
//! max_density = 5.0        # percent of a window's pixels, 0..=100
//! density_window = 16      # pixels, ≥ 1 (default 16)
//! max_flip_mean = 0.01     # FLIP units, 0..=1
//! max_flip_p95 = 0.05      # FLIP units, 0..=1
//!
//! [[check.regions]]        # any number, in order; a later one wins where they overlap
//! rect = [8, 8, 32, 16]    # x, y, w, h in pixels (w, h ≥ 1) — or:
//! # mask = "face.png"      # compared where not black/transparent; relative to this file
//! max_delta = 0            # any of the keys above (but regions), overriding the scene's
//! # ignore = true          # not compared at all
//! ```
//!
//! A region's mask PNG is read here (relative to the scene file's folder),
//! as meshes are, so the decoded scene refers to no file. Every bad value is
//! reported at its line and column. What it does not do: check that a
//! region fits the image (the images are compared later) or compare
//! anything.

use super::located::{Field, Table};
use crate::diff::{Area, Mask, Region};
use crate::error::Result;
use crate::scene::{CheckRegion, CheckSettings};

/// The tolerance keys of `[check]` and of each region.
const TOLERANCE_KEYS: &[&str] = &[
    "max_delta",
    "fail_over",
    "min_cluster",
    "max_density",
    "density_window",
    "max_flip_mean",
    "max_flip_p95",
];

/// The keys of `[check]`.
pub(super) const KEYS: &[&str] = &[
    "max_delta",
    "fail_over",
    "min_cluster",
    "max_density",
    "density_window",
    "max_flip_mean",
    "max_flip_p95",
    "regions",
];

/// The keys of a `[[check.regions]]` entry.
const REGION_KEYS: &[&str] = &[
    "rect",
    "mask",
    "ignore",
    "max_delta",
    "fail_over",
    "min_cluster",
    "max_density",
    "density_window",
    "max_flip_mean",
    "max_flip_p95",
];

/// `[check]`.
pub(super) fn decode_check(t: &Table<'_, '_>) -> Result<CheckSettings> {
    t.allow(KEYS)?;
    let mut s = decode_tolerances(t)?;
    if let Some(f) = t.get("regions") {
        for item in f.elements("an array of tables ([[check.regions]])")? {
            s.regions.push(decode_region(&item.table()?)?);
        }
    }
    Ok(s)
}

/// A number in `[lo, hi]`, with the unit in the message.
fn number_in(f: &Field<'_, '_>, lo: f64, hi: f64, unit: &str) -> Result<f64> {
    let v = f.number()?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(f.err(format!("must be in {lo}..={hi} ({unit}), got {v}")))
    }
}

/// The tolerance keys of a table (its `regions` empty).
fn decode_tolerances(t: &Table<'_, '_>) -> Result<CheckSettings> {
    debug_assert!(TOLERANCE_KEYS.iter().all(|k| KEYS.contains(k)));
    let mut s = CheckSettings::default();
    if let Some(f) = t.get("max_delta") {
        s.max_delta = Some(u16::try_from(f.int_in(0, u16::MAX.into())?).unwrap_or(u16::MAX));
    }
    if let Some(f) = t.get("fail_over") {
        s.fail_over = Some(f.count(0)?);
    }
    if let Some(f) = t.get("min_cluster") {
        s.min_cluster = Some(f.count(1)?);
    }
    if let Some(f) = t.get("max_density") {
        s.max_density = Some(number_in(&f, 0.0, 100.0, "percent")?);
    }
    if let Some(f) = t.get("density_window") {
        s.density_window = Some(f.count(1)?);
    }
    if let Some(f) = t.get("max_flip_mean") {
        s.max_flip_mean = Some(number_in(&f, 0.0, 1.0, "FLIP units")?);
    }
    if let Some(f) = t.get("max_flip_p95") {
        s.max_flip_p95 = Some(number_in(&f, 0.0, 1.0, "FLIP units")?);
    }
    Ok(s)
}

/// One `[[check.regions]]` entry.
fn decode_region(t: &Table<'_, '_>) -> Result<CheckRegion> {
    t.allow(REGION_KEYS)?;
    let area = match (t.get("rect"), t.get("mask")) {
        (Some(_), Some(mask)) => return Err(mask.err("a region has either rect or mask, not both")),
        (Some(rect), None) => Area::Rect(decode_rect(&rect)?),
        (None, Some(mask)) => Area::Mask(decode_mask(t, &mask)?),
        (None, None) => {
            return Err(t.missing(
                "rect",
                "a region needs rect = [x, y, w, h] or mask = \"file.png\"",
            ))
        }
    };
    let ignore = match t.get("ignore") {
        Some(f) => f.boolean()?,
        None => false,
    };
    Ok(CheckRegion {
        area,
        ignore,
        tolerances: decode_tolerances(t)?,
    })
}

/// `rect = [x, y, w, h]`: non-negative integers, w and h ≥ 1.
fn decode_rect(f: &Field<'_, '_>) -> Result<Region> {
    let items = f.elements("an array of four integers [x, y, w, h]")?;
    if items.len() != 4 {
        return Err(f.err(format!(
            "expected four integers [x, y, w, h], found {}",
            items.len()
        )));
    }
    Ok(Region {
        x: items[0].count(0)?,
        y: items[1].count(0)?,
        width: items[2].count(1)?,
        height: items[3].count(1)?,
    })
}

/// `mask = "file.png"`, read relative to the scene file's folder.
fn decode_mask(t: &Table<'_, '_>, f: &Field<'_, '_>) -> Result<Mask> {
    let relative = f.string()?;
    if relative.is_empty() {
        return Err(f.err("must not be empty"));
    }
    let path = t.ctx.base_dir.join(relative);
    load_mask(&path).map_err(|e| f.err(format!("cannot read the mask: {e}")))
}

#[cfg(feature = "png")]
fn load_mask(path: &std::path::Path) -> Result<Mask> {
    Mask::load(path)
}

/// Without the `png` feature no PNG is read: the region is an error.
#[cfg(not(feature = "png"))]
fn load_mask(path: &std::path::Path) -> Result<Mask> {
    Err(crate::error::Error::input(
        crate::error::Location::file(path),
        "PNG files need the `png` feature, which this build leaves out",
    ))
}

#[cfg(test)]
mod tests {
    use crate::diff::{Area, Region};
    use crate::scene::{CheckSettings, Scene};
    use std::path::Path;

    const MIN: &str = "[image]\nwidth = 4\nheight = 4\n[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y = 40\n\
                       [materials.m]\nkd = 1\n[[objects]]\nsphere = { radius = 1 }\nmaterial = \"m\"\n";

    fn parse(extra: &str) -> crate::error::Result<Scene> {
        Scene::from_toml_str(
            &format!("{MIN}{extra}"),
            Path::new("."),
            Some(Path::new("s.toml")),
        )
    }

    fn err(extra: &str) -> String {
        parse(extra).unwrap_err().to_string()
    }

    #[test]
    fn every_key() {
        let s = parse(
            "[check]\nmax_delta = 2\nfail_over = 3\nmin_cluster = 4\nmax_density = 5\ndensity_window = 6\n\
             max_flip_mean = 0.01\nmax_flip_p95 = 0.5\n\
             [[check.regions]]\nrect = [1, 2, 3, 4]\nmax_delta = 0\n\
             [[check.regions]]\nrect = [0, 0, 1, 1]\nignore = true\n",
        )
        .unwrap();
        let c = &s.check;
        assert_eq!(
            (c.max_delta, c.fail_over, c.min_cluster, c.density_window),
            (Some(2), Some(3), Some(4), Some(6))
        );
        assert_eq!(
            (c.max_density, c.max_flip_mean, c.max_flip_p95),
            (Some(5.0), Some(0.01), Some(0.5))
        );
        assert_eq!(c.regions.len(), 2);
        assert_eq!(
            c.regions[0].area,
            Area::Rect(Region {
                x: 1,
                y: 2,
                width: 3,
                height: 4
            })
        );
        assert_eq!(
            c.regions[0].tolerances,
            CheckSettings {
                max_delta: Some(0),
                ..CheckSettings::default()
            }
        );
        assert!(!c.regions[0].ignore && c.regions[1].ignore);
    }

    #[cfg(feature = "png")]
    #[test]
    fn masks_are_read_relative_to_the_scene() {
        let dir = std::env::temp_dir().join(format!("scanline-check-mask-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mask = crate::diff::Image::from_rgb8(2, 1, &[255, 255, 255, 0, 0, 0]).unwrap();
        mask.save_png(dir.join("m.png")).unwrap();
        let text = format!("{MIN}[[check.regions]]\nmask = \"m.png\"\nignore = true\n");
        let s = Scene::from_toml_str(&text, &dir, None).unwrap();
        match &s.check.regions[0].area {
            Area::Mask(m) => {
                assert_eq!(m.dimensions(), (2, 1));
                assert!(m.compares(0, 0) && !m.compares(1, 0));
            }
            other => panic!("{other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_values_are_located() {
        let l = MIN.lines().count();
        for (extra, message) in [
            ("[check]\nmin_cluster = 0\n", format!("s.toml:{}:15: check.min_cluster: must be >= 1, got 0", l + 2)),
            ("[check]\nmax_density = 101\n", format!("s.toml:{}:15: check.max_density: must be in 0..=100 (percent), got 101", l + 2)),
            ("[check]\nmax_flip_mean = 2.0\n", format!("s.toml:{}:17: check.max_flip_mean: must be in 0..=1 (FLIP units), got 2", l + 2)),
            ("[[check.regions]]\nmax_delta = 1\n", format!("s.toml:{}:1: check.regions[0].rect: a region needs rect", l + 1)),
            ("[[check.regions]]\nrect = [1, 2, 3]\n", format!("s.toml:{}:8: check.regions[0].rect: expected four integers [x, y, w, h], found 3", l + 2)),
            ("[[check.regions]]\nrect = [1, 2, 0, 3]\n", format!("s.toml:{}:15: check.regions[0].rect[2]: must be", l + 2)),
            ("[[check.regions]]\nrect = [0, 0, 1, 1]\nmask = \"m.png\"\n", format!("s.toml:{}:8: check.regions[0].mask: a region has either rect or mask, not both", l + 3)),
            ("[[check.regions]]\nmask = \"no-such-mask.png\"\n", format!("s.toml:{}:8: check.regions[0].mask: cannot read the mask: ./no-such-mask.png", l + 2)),
            ("[[check.regions]]\nrect = [0, 0, 1, 1]\nregions = 1\n", format!("s.toml:{}:1: check.regions[0].regions: unknown key", l + 3)),
            ("[check]\nregions = 3\n", format!("s.toml:{}:11: check.regions: expected an array of tables", l + 2)),
        ] {
            let e = err(extra);
            assert!(e.starts_with(&message), "{extra:?}: {e}\n  expected {message}");
        }
    }
}
