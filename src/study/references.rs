//! The exact references of a study, each rendered once: settings that
//! differ only in what the exact reference ignores share one.
//!
//! The reference ([`crate::reference`]) is the limit of the rasterizer's
//! approximations: it ignores the shading method and interpolation, the
//! primitives' tessellation (`segments`, `rings`), the shadow maps
//! (`shadow_map`, `pcf`, `shadow_bias`), an area light's `samples`, the
//! thread count, overlays and `[check]`. It honours everything else:
//! geometry, materials, lights, camera, image size, `medium_ior`, the
//! display stage. Its samples per pixel are the study's choice
//! ([`Samples`]): a fixed n × n for every setting (default), so that what
//! supersampling buys is measured, or each setting's own `supersample`.
//!
//! [`reference_key`] is the scene with every ignored field set to one
//! value; two settings share a reference exactly when their keys are
//! equal (`Scene: PartialEq`, searched in order: no hashing).
//!
//! What it does not do: the rasterizer's renders or the error metrics
//! (the parent module, module `error`).

use crate::display::DisplayImage;
use crate::error::Result;
use crate::reference::{Options, Reference};
use crate::render::Frame;
use crate::scene::{LightKind, RenderSettings, Scene, Shape};

/// How many samples a pixel the exact reference takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Samples {
    /// n × n for every setting, whatever its `supersample` (1..=16).
    Fixed(u32),
    /// Each setting's own `supersample`: the reference then measures every
    /// approximation but the sampling of the pixel's area.
    PerSetting,
}

impl Samples {
    /// The default: 8 × 8 samples a pixel, the area integral to within a
    /// sixty-fourth of an edge's contrast, twice as fine per side as 4 × 4
    /// supersampling.
    pub const DEFAULT: Samples = Samples::Fixed(8);

    /// The reference in words: `exact, 8×8 samples a pixel`.
    #[must_use]
    pub fn label(&self) -> String {
        match self {
            Samples::Fixed(n) => format!("exact, {n}\u{d7}{n} samples a pixel"),
            Samples::PerSetting => "exact, each setting's own samples a pixel".to_string(),
        }
    }
}

/// The scene as the exact reference sees it: every field it ignores set
/// to one value (the defaults), and `render.supersample` to 1 unless the
/// samples are [`Samples::PerSetting`].
#[must_use]
pub fn reference_key(scene: &Scene, samples: Samples) -> Scene {
    let mut s = scene.clone();
    let defaults = RenderSettings::default();
    s.render.shading = defaults.shading;
    s.render.interpolation = defaults.interpolation;
    s.render.threads = defaults.threads;
    if samples != Samples::PerSetting {
        s.render.supersample = 1;
    }
    for o in &mut s.objects {
        match &mut o.shape {
            Shape::Sphere {
                segments, rings, ..
            }
            | Shape::Torus {
                segments, rings, ..
            } => {
                (*segments, *rings) = (64, 32);
            }
            Shape::Cylinder { segments, .. } => *segments = 64,
            _ => {}
        }
    }
    for l in &mut s.lights {
        let enabled = l.shadow.enabled;
        l.shadow = crate::scene::Shadow {
            enabled,
            ..crate::scene::Shadow::default()
        };
        if let LightKind::Area { samples, .. } = &mut l.kind {
            *samples = [1, 1];
        }
    }
    s.overlay = crate::scene::OverlaySettings::default();
    s.check = crate::scene::CheckSettings::default();
    s
}

/// One rendered reference: its frame and its stored image.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The reference's frame (colour, depth, masks from exact shadow rays).
    pub frame: Frame,
    /// The frame through the display stage, as it would be stored.
    pub image: DisplayImage,
}

impl Rendered {
    /// A frame and its stored image.
    #[must_use]
    pub fn new(frame: Frame) -> Rendered {
        let image = frame.to_display_image();
        Rendered { frame, image }
    }
}

/// The distinct references of a list of scenes: which one each scene
/// uses, and the key scenes to render, in order of first use.
#[must_use]
pub fn plan(scenes: &[&Scene], samples: Samples) -> (Vec<usize>, Vec<Scene>) {
    let mut keys: Vec<Scene> = Vec::new();
    let mut which = Vec::with_capacity(scenes.len());
    for s in scenes {
        let key = reference_key(s, samples);
        let i = keys.iter().position(|k| *k == key).unwrap_or_else(|| {
            keys.push(key);
            keys.len() - 1
        });
        which.push(i);
    }
    (which, keys)
}

/// Renders the exact reference of `key` (a [`reference_key`]) on the
/// scene's `threads`: n × n samples a pixel for [`Samples::Fixed`], the
/// key's `supersample` otherwise.
pub fn render_reference(key: &Scene, samples: Samples, threads: usize) -> Result<Rendered> {
    let n = match samples {
        Samples::Fixed(n) => n,
        Samples::PerSetting => key.render.supersample,
    };
    let r = Reference::new(key, Options::DEFAULT.with_supersample(n))?.with_threads(threads);
    Ok(Rendered::new(r.render()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_share_a_reference_unless_it_honours_what_differs() {
        let base = Scene::default_scene();
        let mut flat = base.clone();
        flat.render.shading = crate::Shading::Flat;
        flat.render.supersample = 4;
        for o in &mut flat.objects {
            if let Shape::Sphere {
                segments, rings, ..
            } = &mut o.shape
            {
                (*segments, *rings) = (8, 4);
            }
        }
        let mut wide = base.clone();
        wide.camera.fov_y = 50.0;
        let (which, keys) = plan(&[&base, &flat, &wide, &base], Samples::DEFAULT);
        assert_eq!(which, [0, 0, 1, 0]);
        assert_eq!(keys.len(), 2);
        // Per setting, supersample is part of the key.
        let (which, _) = plan(&[&base, &flat], Samples::PerSetting);
        assert_eq!(which, [0, 1]);
    }

    #[test]
    fn shadow_settings_are_ignored_but_shadows_are_not() {
        let mut s = Scene::default_scene();
        s.lights[0].shadow.enabled = true;
        let mut big = s.clone();
        big.lights[0].shadow.map_size = Some(4096);
        big.lights[0].shadow.pcf = 2;
        big.lights[0].shadow.bias = [2.0, 0.5];
        let off = Scene::default_scene();
        let (which, _) = plan(&[&s, &big, &off], Samples::DEFAULT);
        assert_eq!(which, [0, 0, 1]);
    }
}
