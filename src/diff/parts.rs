//! Per-region tolerances: each part of the image judged under its own
//! tolerance.
//!
//! ```text
//! owner per pixel: 0 (the rest) unless inside a part's area; a later part
//!   overrides an earlier one where they overlap; pixels the Ignore leaves
//!   out belong to no part
//! each part that is not ignored: the metrics over its own pixels under its
//!   own tolerance (module `verdict`), FLIP statistics from one map of the
//!   whole image (ignored parts and ignored pixels take A's value in B)
//! passed = the rest and every part pass
//! ```
//!
//! An ignored part (`ignore = true`) takes its pixels out of every count,
//! like [`super::Ignore`], but the diff image does not tint it: its pixels
//! are drawn as the unchanged ones are. What it does not do: read region
//! definitions from files (the caller builds the [`Part`]s).

#[cfg(feature = "overlay")]
use image::RgbImage;

#[cfg(feature = "overlay")]
use super::draw::draw_diff;
use super::{flip, measure, ssim, Comparison, Ignore, Image, Mask, Region, Tolerance};
use crate::error::{Error, Location, Result};

/// `owner` value of a pixel that no tolerance judges.
pub(crate) const SKIP: u16 = u16::MAX;

/// Where a part lies.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Area {
    /// A rectangle (clipped to the image; wholly outside is an error).
    Rect(Region),
    /// The pixels a mask compares (not black, not transparent); the mask
    /// has the images' size.
    Mask(Mask),
}

/// A region of the image with its own tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Its name in messages, e.g. `regions[0] (rect 4,4,8,8)`.
    pub label: String,
    /// Where it is.
    pub area: Area,
    /// The tolerance inside it.
    pub tolerance: Tolerance,
    /// Its pixels are not compared at all (and not painted in the diff
    /// image).
    pub ignore: bool,
}

/// One part compared.
#[derive(Debug, Clone, PartialEq)]
pub struct PartComparison {
    /// The part's label.
    pub label: String,
    /// Pixels of the image that belong to it.
    pub pixels: u64,
    /// The comparison of its pixels; `None` for an ignored part.
    pub comparison: Option<Comparison>,
}

impl PartComparison {
    /// Whether it passed (an ignored part always does).
    #[must_use]
    pub fn passed(&self) -> bool {
        self.comparison.as_ref().is_none_or(|c| c.passed)
    }
}

/// The rest of the image and every part, compared.
#[derive(Debug, Clone, PartialEq)]
pub struct PartsComparison {
    /// The pixels outside every part, under the base tolerance.
    pub rest: Comparison,
    /// Each part, in the order given.
    pub parts: Vec<PartComparison>,
    /// Whether the rest and every part passed.
    pub passed: bool,
}

/// Per pixel, the index of its tolerance in `[base, parts…]`, or [`SKIP`]
/// for pixels the Ignore or an ignored part leaves out; and per pixel
/// whether the Ignore left it out (for the tint).
fn owners(
    width: u32,
    height: u32,
    parts: &[Part],
    ignore: &Ignore,
) -> Result<(Vec<u16>, Option<Vec<bool>>)> {
    if parts.len() >= usize::from(SKIP) {
        return Err(Error::input(
            Location::default().field("regions"),
            format!("at most {} regions, got {}", SKIP - 1, parts.len()),
        ));
    }
    let (w, h) = (width as usize, height as usize);
    let mut owner = vec![0u16; w * h];
    for (k, part) in parts.iter().enumerate() {
        let id = if part.ignore { SKIP } else { k as u16 + 1 };
        let inside = part_pixels(&part.area, &part.label, width, height)?;
        for (o, _) in owner.iter_mut().zip(&inside).filter(|(_, &i)| i) {
            *o = id;
        }
    }
    let considered = ignore.considered(width, height)?;
    if let Some(c) = &considered {
        for (o, _) in owner.iter_mut().zip(c).filter(|(_, &k)| !k) {
            *o = SKIP;
        }
    }
    Ok((owner, considered.map(|c| c.iter().map(|k| !k).collect())))
}

/// Per pixel, whether it lies in the area.
fn part_pixels(area: &Area, label: &str, width: u32, height: u32) -> Result<Vec<bool>> {
    let (w, h) = (width as usize, height as usize);
    match area {
        Area::Rect(r) => {
            if r.x >= width || r.y >= height {
                return Err(Error::input(
                    Location::default().field("regions"),
                    format!("{label}: rect {r} lies outside the {width}x{height} image"),
                ));
            }
            let mut inside = vec![false; w * h];
            let x1 = r.x.saturating_add(r.width).min(width) as usize;
            let y1 = r.y.saturating_add(r.height).min(height) as usize;
            for y in r.y as usize..y1 {
                inside[y * w + r.x as usize..y * w + x1].fill(true);
            }
            Ok(inside)
        }
        Area::Mask(m) => {
            if m.dimensions() != (width, height) {
                let (mw, mh) = m.dimensions();
                return Err(Error::input(
                    Location::default().field("regions"),
                    format!("{label}: the mask is {mw}x{mh}, the images are {width}x{height}"),
                ));
            }
            Ok((0..h)
                .flat_map(|y| (0..w).map(move |x| (x as u32, y as u32)))
                .map(|(x, y)| m.compares(x, y))
                .collect())
        }
    }
}

/// Compares the rest of the image under `base` and each part under its
/// own tolerance; SSIM too if `with_ssim`.
///
/// Errors: images of different sizes, a tolerance out of range, a part or
/// ignored region outside the image, a mask of another size.
pub fn compare_parts(
    a: &Image,
    b: &Image,
    base: &Tolerance,
    parts: &[Part],
    ignore: &Ignore,
    with_ssim: bool,
) -> Result<PartsComparison> {
    if a.dimensions() != b.dimensions() {
        return Err(super::size_mismatch(a, b));
    }
    base.validate()?;
    for p in parts {
        p.tolerance.validate()?;
    }
    let (owner, _) = owners(a.width(), a.height(), parts, ignore)?;
    let tolerances: Vec<&Tolerance> = std::iter::once(base)
        .chain(parts.iter().map(|p| &p.tolerance))
        .collect();
    let not_skipped: Vec<bool> = owner.iter().map(|&o| o != SKIP).collect();
    // One FLIP map for every part that limits FLIP, at each ppd asked for.
    let mut maps: Vec<(f64, Vec<f64>)> = Vec::new();
    for t in tolerances.iter().filter(|t| t.needs_flip()) {
        if !maps.iter().any(|(ppd, _)| *ppd == t.flip_ppd) {
            maps.push((
                t.flip_ppd,
                flip::flip_map(a, b, t.flip_ppd, Some(&not_skipped)),
            ));
        }
    }
    let judge = |k: usize| -> Comparison {
        let t = tolerances[k];
        let mine: Vec<bool> = owner.iter().map(|&o| usize::from(o) == k).collect();
        let map = t
            .needs_flip()
            .then(|| maps.iter().find(|(ppd, _)| *ppd == t.flip_ppd))
            .flatten()
            .map(|(_, m)| m.as_slice());
        let mut m = measure(a, b, t, Some(&mine), map);
        if with_ssim {
            m.ssim = Some(ssim::mean_ssim(a, b, Some(&mine)));
        }
        Comparison::new(m, *t)
    };
    let rest = judge(0);
    let compared: Vec<PartComparison> = parts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let pixels = part_pixels(&p.area, &p.label, a.width(), a.height())
                .map_or(0, |v| v.iter().filter(|&&i| i).count() as u64);
            PartComparison {
                label: p.label.clone(),
                pixels,
                comparison: (!p.ignore).then(|| judge(k + 1)),
            }
        })
        .collect();
    let passed = rest.passed && compared.iter().all(PartComparison::passed);
    Ok(PartsComparison {
        rest,
        parts: compared,
        passed,
    })
}

/// The diff image with each pixel judged under its part's tolerance;
/// ignored parts are drawn as unchanged pixels are (not tinted), pixels
/// the Ignore leaves out are tinted as [`super::diff_image`] tints them.
#[cfg(feature = "overlay")]
pub fn parts_diff_image(
    a: &Image,
    b: &Image,
    base: &Tolerance,
    parts: &[Part],
    ignore: &Ignore,
) -> Result<RgbImage> {
    if a.dimensions() != b.dimensions() {
        return Err(super::size_mismatch(a, b));
    }
    base.validate()?;
    for p in parts {
        p.tolerance.validate()?;
    }
    let (owner, tint) = owners(a.width(), a.height(), parts, ignore)?;
    let tolerances: Vec<Tolerance> = std::iter::once(*base)
        .chain(parts.iter().map(|p| p.tolerance))
        .collect();
    Ok(draw_diff(a, b, &tolerances, &owner, tint.as_deref()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diff::image::grey;

    fn rect(x: u32, y: u32, width: u32, height: u32) -> Area {
        Area::Rect(Region {
            x,
            y,
            width,
            height,
        })
    }

    #[test]
    fn a_strict_region_in_a_lax_image() {
        let a = grey(16, 16, |_, _| 100);
        let lax = Tolerance::DEFAULT
            .with_max_delta(Some(10))
            .with_threshold(1.0);
        let strict = Part {
            label: "strict".into(),
            area: rect(4, 4, 4, 4),
            tolerance: Tolerance::EXACT,
            ignore: false,
        };
        // Five levels outside the region: the lax rest passes.
        let outside = grey(16, 16, |x, y| if (x, y) == (12, 12) { 105 } else { 100 });
        let c = compare_parts(
            &a,
            &outside,
            &lax,
            std::slice::from_ref(&strict),
            &Ignore::NONE,
            false,
        )
        .unwrap();
        assert!(c.passed, "{:?}", c.rest.verdict());
        assert_eq!(c.parts[0].pixels, 16);
        assert_eq!(c.rest.metrics.compared_pixels, 256 - 16);
        // The same change inside it fails, and only the part does.
        let inside = grey(16, 16, |x, y| if (x, y) == (5, 5) { 105 } else { 100 });
        let c = compare_parts(
            &a,
            &inside,
            &lax,
            std::slice::from_ref(&strict),
            &Ignore::NONE,
            true,
        )
        .unwrap();
        assert!(!c.passed && c.rest.passed);
        let part = c.parts[0].comparison.as_ref().unwrap();
        assert_eq!(part.metrics.failing_pixels, 1);
        assert_eq!(part.metrics.compared_pixels, 16);
        assert!(part.metrics.ssim.is_some());
        // Ignored instead: passes, and the diff image leaves it untinted
        // and unmarked (the faded grey of A).
        let ignored = Part {
            ignore: true,
            ..strict
        };
        let parts = [ignored];
        let c =
            compare_parts(&a, &inside, &Tolerance::EXACT, &parts, &Ignore::NONE, false).unwrap();
        assert!(c.passed && c.parts[0].comparison.is_none());
        assert_eq!(c.rest.metrics.compared_pixels, 240);
        #[cfg(feature = "overlay")]
        {
            let d =
                parts_diff_image(&a, &inside, &Tolerance::EXACT, &parts, &Ignore::NONE).unwrap();
            assert_eq!(d.get_pixel(5, 5), d.get_pixel(0, 0));
            assert_eq!(d.get_pixel(5, 5), d.get_pixel(6, 6));
            let marked =
                parts_diff_image(&a, &inside, &Tolerance::EXACT, &[], &Ignore::NONE).unwrap();
            assert_eq!(marked.get_pixel(5, 5).0, [255, 0, 0]);
        }
    }

    #[test]
    fn later_parts_override_and_masks_work() {
        let a = grey(8, 8, |_, _| 0);
        let b = grey(8, 8, |x, _| if x == 1 { 9 } else { 0 });
        let mask = Mask::from_image(&grey(8, 8, |x, _| if x < 4 { 255 } else { 0 }));
        let parts = [
            Part {
                label: "left".into(),
                area: Area::Mask(mask),
                tolerance: Tolerance::EXACT.with_max_delta(Some(9)),
                ignore: false,
            },
            Part {
                label: "column".into(),
                area: rect(1, 0, 1, 100),
                tolerance: Tolerance::EXACT,
                ignore: false,
            },
        ];
        let c = compare_parts(&a, &b, &Tolerance::EXACT, &parts, &Ignore::NONE, false).unwrap();
        assert_eq!(
            c.parts[0]
                .comparison
                .as_ref()
                .unwrap()
                .metrics
                .compared_pixels,
            24
        );
        assert_eq!(
            c.parts[1]
                .comparison
                .as_ref()
                .unwrap()
                .metrics
                .failing_pixels,
            8
        );
        assert!(!c.passed);
        let bad = Part {
            label: "regions[2]".into(),
            area: rect(8, 0, 1, 1),
            tolerance: Tolerance::EXACT,
            ignore: false,
        };
        let e = compare_parts(&a, &b, &Tolerance::EXACT, &[bad], &Ignore::NONE, false).unwrap_err();
        assert_eq!(
            e.to_string(),
            "regions: regions[2]: rect 8,0,1,1 lies outside the 8x8 image"
        );
    }
}
