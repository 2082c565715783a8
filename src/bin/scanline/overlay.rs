//! `--overlay`: the command-line form of the scene's `[overlay]` table,
//! shared by `scanline render` and `scanline compare`.

use std::path::Path;

use scanline::overlay::{self, OverlaySettings};
use scanline::{Error, Frame, Scene};

/// The `--overlay` flag.
#[derive(clap::Args, Debug, Default, Clone)]
pub struct OverlayFlags {
    /// Draw overlays over the image, on top of the scene's [overlay]: a
    /// comma-separated list of wireframe, hidden (wireframe with hidden
    /// lines dashed), creases (crease edges only), normals, face-normals,
    /// lights, axes, bounds, masks (shadow-mask tint per light), depth,
    /// no-labels, or none (drop the scene's). May be repeated.
    #[arg(long, value_name = "LIST")]
    overlay: Vec<String>,
}

impl OverlayFlags {
    /// Applies the flags to the scene's settings and checks them.
    pub fn apply(&self, settings: &mut OverlaySettings) -> Result<(), Error> {
        for list in &self.overlay {
            settings.enable_list(list)?;
        }
        settings.validate()
    }
}

/// Writes the frame to `path`: with the scene's overlays drawn over it
/// (8-bit RGB) when it has any, else as the display stores it.
pub fn save(scene: &Scene, frame: &Frame, path: &Path) -> Result<(), Error> {
    if scene.overlay.any() {
        let img = overlay::draw(scene, frame, &scene.overlay)?;
        scanline::save_rgb8_png(&img, path)
    } else {
        frame.save_png(path)
    }
}

/// The names of the files [`write_layers`] writes for a scene with
/// `lights` lights, of which `shadowed` cast shadows.
pub fn layer_files(lights: usize, shadowed: &[usize]) -> Vec<String> {
    let mut files: Vec<String> = [
        "color.png",
        "depth.png",
        "background.png",
        "ambient.png",
        "normal.png",
        "transparent.png",
    ]
    .map(String::from)
    .to_vec();
    files.extend(shadowed.iter().map(|k| format!("light-{k}-mask.png")));
    for k in 0..lights {
        files.push(format!("light-{k}-diffuse.png"));
        files.push(format!("light-{k}-specular.png"));
    }
    files.push("composite.png".into());
    files
}

/// Writes the frame's layers into `dir`: `color.png` (the stored image,
/// through the display stage), `depth.png` (the depth buffer as the
/// overlay's colour ramp), `light-K-mask.png` for each shadow-casting
/// light (255 = lit), and the shading split as 8-bit linear PNGs:
/// `background.png`, `ambient.png`, `light-K-diffuse.png` and
/// `light-K-specular.png` (K the light's index in `[[lights]]`),
/// `transparent.png` (the light glass reflects), `normal.png` (each normal
/// n as (n + 1)/2) and `composite.png` (the layers added by tiny-skia:
/// the colour).
pub fn write_layers(frame: &Frame, dir: &Path) -> Result<(), Error> {
    let Some(layers) = &frame.layers else {
        return Ok(());
    };
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let (w, h) = (frame.width, frame.height);
    let linear = |layer: &[[f32; 3]]| {
        image::RgbImage::from_fn(w, h, |x, y| {
            image::Rgb(layer[(y * w + x) as usize].map(scanline::to_byte))
        })
    };
    frame.save_png(dir.join("color.png"))?;
    scanline::save_rgb8_png(&overlay::depth_image(frame), &dir.join("depth.png"))?;
    for m in &frame.masks {
        scanline::save_gray_png(
            &m.mask_image(w, h),
            &dir.join(format!("light-{}-mask.png", m.light)),
        )?;
    }
    scanline::save_rgb8_png(&linear(&layers.background), &dir.join("background.png"))?;
    scanline::save_rgb8_png(&linear(&layers.ambient), &dir.join("ambient.png"))?;
    for l in &layers.lights {
        let k = l.light;
        scanline::save_rgb8_png(
            &linear(&l.diffuse),
            &dir.join(format!("light-{k}-diffuse.png")),
        )?;
        scanline::save_rgb8_png(
            &linear(&l.specular),
            &dir.join(format!("light-{k}-specular.png")),
        )?;
    }
    scanline::save_rgb8_png(
        &overlay::normal_image(&layers.normal, w, h),
        &dir.join("normal.png"),
    )?;
    scanline::save_rgb8_png(&linear(&layers.transparent), &dir.join("transparent.png"))?;
    let composite = overlay::composite_layers(layers, w, h)?;
    scanline::save_rgb8_png(&composite, &dir.join("composite.png"))
}
