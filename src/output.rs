//! From a rendered [`Frame`] to bytes and files.
//!
//! A frame is stored through its display stage (module `display`:
//! intensity levels, gamma, dithering, 8 or 16 bits); the default display
//! stores linear intensities in [0, 1] as byte = round(255·I), which
//! [`to_byte`] also computes. Files are written
//! atomically: encoded to a temporary file beside the target, then renamed
//! over it, so a failure never leaves a half-written PNG.
//!
//! What it does not do: the display mapping itself (module `display`).

use std::io::Write;
use std::path::{Path, PathBuf};

use image::{ImageEncoder, RgbImage};

use crate::display::DisplayImage;
use crate::error::{Error, Result};
use crate::render::Frame;

/// byte = round(255·clamp(I, 0, 1)).
#[inline]
#[must_use]
pub fn to_byte(v: f32) -> u8 {
    // v·255 is exact in f64 and so is + 0.5; truncation is the floor, so
    // this is round-half-up without a libm call. NaN becomes 0.
    (f64::from(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
}

impl Frame {
    /// The image as stored: the colour through the frame's display stage
    /// (levels, lookup table, dithering), 8 or 16 bits per channel.
    #[must_use]
    pub fn to_display_image(&self) -> DisplayImage {
        self.display.apply(self.width, self.height, &self.color)
    }

    /// The colour through the display stage as 8-bit RGB (a 16-bit display
    /// reduced to 8 bits, see [`DisplayImage::to_rgb8`]). With the default
    /// display this is byte = round(255·I) per channel.
    #[must_use]
    pub fn to_rgb8(&self) -> RgbImage {
        self.to_display_image().to_rgb8()
    }

    /// Writes the image as a PNG of the display's bit depth (8- or 16-bit
    /// RGB), atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        self.to_display_image().save_png(path)
    }
}

/// Raw samples (row-major, `color`'s layout, 16-bit samples in native byte
/// order) encoded as PNG: the one place the crate calls the encoder.
pub(crate) fn png_bytes(
    raw: &[u8],
    width: u32,
    height: u32,
    color: image::ExtendedColorType,
) -> image::ImageResult<Vec<u8>> {
    let mut data = Vec::new();
    image::codecs::png::PngEncoder::new(&mut data).write_image(raw, width, height, color)?;
    Ok(data)
}

/// [`png_bytes`] written to `path` atomically; an encoding error names
/// the file.
pub(crate) fn save_png(
    raw: &[u8],
    width: u32,
    height: u32,
    color: image::ExtendedColorType,
    path: &Path,
) -> Result<()> {
    let data = png_bytes(raw, width, height, color).map_err(|e| Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, &data)
}

/// Writes an RGB image as PNG atomically (temporary file, then rename).
pub fn save_rgb8_png(img: &RgbImage, path: &Path) -> Result<()> {
    save_png(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgb8,
        path,
    )
}

/// Writes `data` to `path` through a temporary file in the same folder.
pub fn write_atomic(path: &Path, data: &[u8]) -> Result<()> {
    let io = |e: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let tmp = temp_path(path);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(data)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(e));
    }
    Ok(())
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

impl crate::render::LightMask {
    /// The mask as 8-bit grey at the image size: 255 fully lit, 0
    /// shadowed (or facing away from the light).
    #[must_use]
    pub fn mask_image(&self, width: u32, height: u32) -> image::GrayImage {
        let data = self.mask.iter().map(|m| to_byte(*m)).collect();
        image::GrayImage::from_raw(width, height, data)
            .unwrap_or_else(|| image::GrayImage::new(width, height))
    }

    /// The light's depth maps as one 8-bit grey image (views side by side,
    /// at most six to a row): black near the light, white far or empty.
    /// `None` when the maps were not kept.
    #[must_use]
    pub fn depth_image(&self) -> Option<image::GrayImage> {
        let size = self.depth_maps.first()?.size;
        let n = self.depth_maps.len() as u32;
        let cols = n.min(6);
        let rows = n.div_ceil(cols);
        let mut img = image::GrayImage::new(size * cols, size * rows);
        for (k, map) in self.depth_maps.iter().enumerate() {
            let (ox, oy) = ((k as u32 % cols) * size, (k as u32 / cols) * size);
            for (i, d) in map.depth.iter().enumerate() {
                let (x, y) = (i as u32 % map.size, i as u32 / map.size);
                img.put_pixel(ox + x, oy + y, image::Luma([to_byte(*d)]));
            }
        }
        Some(img)
    }
}

/// Writes a grey image as PNG atomically.
pub fn save_gray_png(img: &image::GrayImage, path: &Path) -> Result<()> {
    save_png(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::L8,
        path,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_round_to_nearest() {
        assert_eq!(to_byte(0.0), 0);
        assert_eq!(to_byte(1.0), 255);
        assert_eq!(to_byte(0.5), 128);
        assert_eq!(to_byte(2.0), 255);
        assert_eq!(to_byte(-1.0), 0);
        assert_eq!(to_byte(f32::NAN), 0);
        assert_eq!(to_byte(0.8), 204);
    }
}
