//! Encoding and files: PNG bytes from raw samples, and atomic writes.
//!
//! The leaf of the crate: it knows pixels only as raw samples (and
//! [`to_byte`], byte = round(255·I), the default display's conversion), and
//! files as paths. Files are written atomically: encoded to a temporary file
//! beside the target, then renamed over it, so a failure never leaves a
//! half-written PNG.
//!
//! What it does not do: know frames, display stages or scenes (those call
//! in here: `render::Frame`, `display::DisplayImage`).

use std::io::Write;
use std::path::{Path, PathBuf};

#[cfg(feature = "png")]
use image::{ImageEncoder, RgbImage};

use crate::error::{Error, Result};

/// byte = round(255·clamp(I, 0, 1)).
#[inline]
#[must_use]
pub fn to_byte(v: f32) -> u8 {
    // v·255 is exact in f64 and so is + 0.5; truncation is the floor, so
    // this is round-half-up without a libm call. NaN becomes 0.
    (f64::from(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
}

/// Raw samples (row-major, `color`'s layout, 16-bit samples in native byte
/// order) encoded as PNG: the one place the crate calls the encoder.
#[cfg(feature = "png")]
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
#[cfg(feature = "png")]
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
#[cfg(feature = "png")]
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

/// Writes a grey image as PNG atomically.
#[cfg(feature = "png")]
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
