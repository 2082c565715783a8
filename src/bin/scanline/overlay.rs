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
