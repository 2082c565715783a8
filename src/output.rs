//! From a rendered [`Frame`] to bytes and files.
//!
//! Linear intensities in [0, 1] are stored as byte = round(255·I) (a later
//! display stage adds intensity levels and gamma). Files are written
//! atomically: encoded to a temporary file beside the target, then renamed
//! over it, so a failure never leaves a half-written PNG.
//!
//! What it does not do: tone mapping, gamma, dithering.

use std::io::Write;
use std::path::{Path, PathBuf};

use image::{ImageEncoder, RgbImage};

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
    /// The colour as 8-bit RGB.
    #[must_use]
    pub fn to_rgb8(&self) -> RgbImage {
        let mut buf = vec![0u8; self.color.len() * 3];
        for (out, c) in buf.chunks_exact_mut(3).zip(&self.color) {
            out[0] = to_byte(c[0]);
            out[1] = to_byte(c[1]);
            out[2] = to_byte(c[2]);
        }
        RgbImage::from_raw(self.width, self.height, buf)
            .unwrap_or_else(|| RgbImage::new(self.width, self.height))
    }

    /// Writes the colour as an 8-bit RGB PNG, atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        save_rgb8_png(&self.to_rgb8(), path.as_ref())
    }
}

/// Writes an RGB image as PNG atomically (temporary file, then rename).
pub fn save_rgb8_png(img: &RgbImage, path: &Path) -> Result<()> {
    let mut data = Vec::new();
    image::codecs::png::PngEncoder::new(&mut data)
        .write_image(
            img.as_raw(),
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| Error::Image {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    write_atomic(path, &data)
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
