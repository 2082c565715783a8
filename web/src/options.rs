//! The page's toggles: overrides of a scene's shading, interpolation,
//! `[display]` and `[overlay]`, applied to the parsed scene before it is
//! rendered, the way `scanline render`'s flags are.
//!
//! Every override is optional (`None`: the scene's own value), so a page
//! with every toggle on "scene" renders exactly the scene file, the bytes
//! of its golden. Errors name the toggle, as the CLI's flags do
//! (`gamma: must be > 0, got 0`).
//!
//! What it does not do: parse the scene, render, or draw the overlays.

use scanline::display::{DisplaySettings, Dither, Exposure, Gamma, DEFAULT_BAYER};
use scanline::{Error, Interpolation, Location, Scene, Shading};

/// The overrides, each `None` for the scene's own value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Options {
    /// Shading method.
    pub shading: Option<Shading>,
    /// Interpolation mode.
    pub interpolation: Option<Interpolation>,
    /// Intensity levels: `Some(None)` linear (one per stored value),
    /// `Some(Some(n))` n levels.
    pub levels: Option<Option<u32>>,
    /// The monitor response corrected for.
    pub gamma: Option<Gamma>,
    /// Clip or scale.
    pub exposure: Option<Exposure>,
    /// Dithering between levels.
    pub dither: Option<Dither>,
    /// Overlays by their `--overlay` names, comma-separated, turned on over
    /// the scene's `[overlay]` (`none` first turns the scene's off).
    pub overlays: String,
}

/// An error naming the toggle `field`.
fn bad(field: &str, message: impl Into<String>) -> Error {
    Error::input(Location::default().field(field), message)
}

/// `"scene"` (or empty) is no override.
fn is_scene(v: &str) -> bool {
    v.is_empty() || v == "scene"
}

impl Options {
    /// Sets one toggle from its text: `shading` (`flat`, `gouraud`,
    /// `phong`), `interpolation` (`perspective`, `screen`), `levels`
    /// (`linear` or a count), `gamma` (`srgb` or a number), `exposure`
    /// (`clip` or a factor), `dither` (`none`, `ordered`,
    /// `floyd-steinberg`), `overlays` (a list). `scene` or an empty value
    /// clears an override.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), Error> {
        let v = value.trim();
        let number = |field: &str| -> Result<f64, Error> {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(field, format!("{v:?} is not a number")))
        };
        match key {
            "shading" => {
                self.shading = match v {
                    _ if is_scene(v) => None,
                    "flat" => Some(Shading::Flat),
                    "gouraud" => Some(Shading::Gouraud),
                    "phong" => Some(Shading::Phong),
                    _ => return Err(bad(key, format!("unknown shading {v:?}"))),
                }
            }
            "interpolation" => {
                self.interpolation = match v {
                    _ if is_scene(v) => None,
                    "perspective" => Some(Interpolation::Perspective),
                    "screen" => Some(Interpolation::Screen),
                    _ => return Err(bad(key, format!("unknown interpolation {v:?}"))),
                }
            }
            "levels" => {
                self.levels = match v {
                    _ if is_scene(v) => None,
                    "linear" => Some(None),
                    _ => Some(Some(v.parse::<u32>().map_err(|_| {
                        bad(key, format!("expected \"linear\" or a count, got {v:?}"))
                    })?)),
                }
            }
            "gamma" => {
                self.gamma = match v {
                    _ if is_scene(v) => None,
                    "srgb" => Some(Gamma::Srgb),
                    _ => Some(Gamma::Power([number(key)?; 3])),
                }
            }
            "exposure" => {
                self.exposure = match v {
                    _ if is_scene(v) => None,
                    "clip" => Some(Exposure::Clip),
                    _ => Some(Exposure::Scale(number(key)?)),
                }
            }
            "dither" => {
                self.dither = match v {
                    _ if is_scene(v) => None,
                    "none" => Some(Dither::None),
                    "ordered" => Some(Dither::Ordered {
                        size: DEFAULT_BAYER,
                    }),
                    "floyd-steinberg" => Some(Dither::FloydSteinberg),
                    _ => return Err(bad(key, format!("unknown dither {v:?}"))),
                }
            }
            "overlays" => self.overlays = v.to_string(),
            _ => return Err(bad(key, "unknown toggle")),
        }
        Ok(())
    }

    /// The scene with the overrides applied and one render thread, checked
    /// (an error names the toggle that made the settings invalid).
    pub fn apply(&self, scene: &Scene) -> Result<Scene, Error> {
        let mut s = scene.clone();
        // One thread: wasm32-unknown-unknown has none to spare, and the
        // thread count never changes the bytes.
        s.render.threads = 1;
        if let Some(v) = self.shading {
            s.render.shading = v;
        }
        if let Some(v) = self.interpolation {
            s.render.interpolation = v;
        }
        self.apply_display(&mut s.display)?;
        let mut overlay = s.overlay.clone();
        overlay
            .enable_list(&self.overlays)
            .map_err(|e| relabel(e, "overlays"))?;
        s.overlay = overlay;
        Ok(s)
    }

    /// The display overrides, each checked by the display's own rules.
    fn apply_display(&self, d: &mut DisplaySettings) -> Result<(), Error> {
        let checked =
            |d: &DisplaySettings, field: &str| d.validate().map_err(|e| relabel(e, field));
        checked(d, "display")?;
        if let Some(levels) = self.levels {
            d.levels = levels;
            if levels.is_none() {
                d.min_intensity = None;
            }
            checked(d, "levels")?;
        }
        if let Some(g) = self.gamma {
            d.gamma = g;
            checked(d, "gamma")?;
        }
        if let Some(x) = self.exposure {
            d.exposure = x;
            checked(d, "exposure")?;
        }
        if let Some(x) = self.dither {
            d.dither = x;
            checked(d, "dither")?;
        }
        Ok(())
    }
}

/// An input error's message under the toggle's name (the scene's settings
/// name their own keys; a toggle's error names the toggle).
fn relabel(e: Error, field: &str) -> Error {
    match e {
        Error::Input { message, .. } => bad(field, message),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_values_are_no_override() {
        let mut o = Options::default();
        for key in [
            "shading",
            "interpolation",
            "levels",
            "gamma",
            "exposure",
            "dither",
        ] {
            o.set(key, "scene").unwrap();
        }
        assert_eq!(o, Options::default());
        let scene = Scene::default_scene();
        let applied = o.apply(&scene).unwrap();
        let mut want = scene.clone();
        want.render.threads = 1;
        assert_eq!(applied, want);
    }

    #[test]
    fn overrides_reach_the_scene() {
        let mut o = Options::default();
        o.set("shading", "flat").unwrap();
        o.set("interpolation", "screen").unwrap();
        o.set("levels", "8").unwrap();
        o.set("gamma", "srgb").unwrap();
        o.set("dither", "ordered").unwrap();
        o.set("exposure", "0.5").unwrap();
        o.set("overlays", "wireframe,axes").unwrap();
        let s = o.apply(&Scene::default_scene()).unwrap();
        assert_eq!(s.render.shading, Shading::Flat);
        assert_eq!(s.render.interpolation, Interpolation::Screen);
        assert_eq!(s.display.levels, Some(8));
        assert_eq!(s.display.gamma, Gamma::Srgb);
        assert_eq!(
            s.display.dither,
            Dither::Ordered {
                size: DEFAULT_BAYER
            }
        );
        assert_eq!(s.display.exposure, Exposure::Scale(0.5));
        assert!(s.overlay.wireframe && s.overlay.axes && !s.overlay.bounds);
    }

    #[test]
    fn bad_values_name_the_toggle() {
        let mut o = Options::default();
        let e = o.set("shading", "toon").unwrap_err().to_string();
        assert_eq!(e, "shading: unknown shading \"toon\"");
        let e = o.set("gamma", "x").unwrap_err().to_string();
        assert_eq!(e, "gamma: \"x\" is not a number");
        o.set("gamma", "0").unwrap();
        let e = o.apply(&Scene::default_scene()).unwrap_err().to_string();
        assert!(e.starts_with("gamma: "), "{e}");
        let mut o = Options::default();
        o.set("levels", "1").unwrap();
        let e = o.apply(&Scene::default_scene()).unwrap_err().to_string();
        assert!(e.starts_with("levels: "), "{e}");
        let mut o = Options::default();
        o.set("overlays", "sparkles").unwrap();
        let e = o.apply(&Scene::default_scene()).unwrap_err().to_string();
        assert!(
            e.starts_with("overlays: unknown overlay \"sparkles\""),
            "{e}"
        );
    }
}
