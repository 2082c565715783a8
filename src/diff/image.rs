//! The images `diff` compares, and reading them from PNG files.
//!
//! An [`Image`] holds straight-alpha RGBA samples, 8 or 16 bits each. Every
//! image also keeps the 8-bit RGBA samples pixelmatch would see, so the
//! pixelmatch-compatible count works on exactly its input: for a 16-bit
//! image they are derived as pngjs (the PNG reader of pixelmatch's command
//! line) derives them, `floor(v·255/65535 + 0.5)` evaluated in `f64`.
//!
//! PNG decoding follows pngjs too: grey becomes R = G = B, images without
//! alpha get A = max, palettes are expanded (with their tRNS alpha), bit
//! depths below 8 are scaled to 8 bits, and a tRNS colour key of a grey or
//! RGB image makes the matching pixels (0, 0, 0, 0), all four samples zero
//! as pngjs writes them. No gamma or colour management is applied (neither
//! does pngjs). Decoding itself is the `image` crate's (`png`).
//!
//! What it does not do: formats other than PNG, animation (only the first
//! frame of an APNG is read, as pngjs does).

#[cfg(feature = "png")]
use std::io::Cursor;
#[cfg(feature = "png")]
use std::path::Path;

#[cfg(feature = "png")]
use image::{ImageDecoder, RgbImage, RgbaImage};

use crate::error::{Error, Location, Result};
#[cfg(feature = "png")]
use crate::input::MAX_PNG_PIXELS;

/// The PNG file signature.
#[cfg(feature = "png")]
const PNG_SIGNATURE: &[u8; 8] = b"\x89PNG\r\n\x1a\n";

/// The most memory a decoded PNG may take (2 GiB: a 16384×16384 RGBA8 image,
/// the largest scanline renders, fits twice).
#[cfg(feature = "png")]
const MAX_DECODED_BYTES: u64 = 2 << 30;

/// Bits per sample of an image, or of a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BitDepth {
    /// 8 bits per sample, levels 0..=255.
    Eight,
    /// 16 bits per sample, levels 0..=65535.
    Sixteen,
}

impl BitDepth {
    /// The largest sample value: 255 or 65535.
    #[must_use]
    pub const fn max_level(self) -> u16 {
        match self {
            BitDepth::Eight => 255,
            BitDepth::Sixteen => 65535,
        }
    }

    /// 8 or 16.
    #[must_use]
    pub const fn bits(self) -> u32 {
        match self {
            BitDepth::Eight => 8,
            BitDepth::Sixteen => 16,
        }
    }
}

/// An image to compare: straight (not premultiplied) RGBA, row-major from
/// the top left, 8 or 16 bits per sample, at least one pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    width: u32,
    height: u32,
    /// The 8-bit samples (for a 16-bit image: as pngjs scales them).
    rgba8: Vec<[u8; 4]>,
    /// The 16-bit samples of a 16-bit image.
    rgba16: Option<Vec<[u16; 4]>>,
    /// Whether every alpha sample is the maximum.
    opaque: bool,
}

/// pngjs's 16 → 8 bit scaling: `Math.floor(v * 255 / 65535 + 0.5)`.
#[inline]
#[must_use]
pub(crate) fn pngjs_8bit(v: u16) -> u8 {
    // v·255 is exact; the division is rounded as in JavaScript; the result
    // is in [0.5, 255.5), so truncation is the floor and fits a u8.
    (f64::from(v) * 255.0 / 65535.0 + 0.5) as u8
}

impl Image {
    fn check_size(width: u32, height: u32, len: usize, per_pixel: usize) -> Result<usize> {
        let pixels = width as usize * height as usize;
        if pixels == 0 {
            return Err(Error::input(
                Location::default().field("image"),
                format!("an image needs at least one pixel, got {width}x{height}"),
            ));
        }
        if len != pixels * per_pixel {
            return Err(Error::input(
                Location::default().field("image"),
                format!(
                    "{len} samples for a {width}x{height} image (expected {})",
                    pixels * per_pixel
                ),
            ));
        }
        Ok(pixels)
    }

    /// An 8-bit image from RGBA samples (4 per pixel, straight alpha).
    pub fn from_rgba8(width: u32, height: u32, samples: &[u8]) -> Result<Image> {
        Self::check_size(width, height, samples.len(), 4)?;
        let rgba8: Vec<[u8; 4]> = samples
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect();
        Ok(Self::from_pixels8(width, height, rgba8))
    }

    /// An 8-bit opaque image from RGB samples (3 per pixel).
    pub fn from_rgb8(width: u32, height: u32, samples: &[u8]) -> Result<Image> {
        Self::check_size(width, height, samples.len(), 3)?;
        let rgba8 = samples
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2], 255])
            .collect();
        Ok(Image {
            width,
            height,
            rgba8,
            rgba16: None,
            opaque: true,
        })
    }

    /// A 16-bit image from RGBA samples (4 per pixel, straight alpha).
    pub fn from_rgba16(width: u32, height: u32, samples: &[u16]) -> Result<Image> {
        Self::check_size(width, height, samples.len(), 4)?;
        let rgba16: Vec<[u16; 4]> = samples
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect();
        Ok(Self::from_pixels16(width, height, rgba16))
    }

    /// From 8-bit pixels whose count is already checked.
    pub(crate) fn from_pixels8(width: u32, height: u32, rgba8: Vec<[u8; 4]>) -> Image {
        let opaque = rgba8.iter().all(|p| p[3] == 255);
        Image {
            width,
            height,
            rgba8,
            rgba16: None,
            opaque,
        }
    }

    /// From 16-bit pixels whose count is already checked.
    pub(crate) fn from_pixels16(width: u32, height: u32, rgba16: Vec<[u16; 4]>) -> Image {
        let opaque = rgba16.iter().all(|p| p[3] == u16::MAX);
        let rgba8 = rgba16
            .iter()
            .map(|p| {
                [
                    pngjs_8bit(p[0]),
                    pngjs_8bit(p[1]),
                    pngjs_8bit(p[2]),
                    pngjs_8bit(p[3]),
                ]
            })
            .collect();
        Image {
            width,
            height,
            rgba8,
            rgba16: Some(rgba16),
            opaque,
        }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// `(width, height)`.
    #[must_use]
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Bits per sample of the source.
    #[must_use]
    pub fn bit_depth(&self) -> BitDepth {
        if self.rgba16.is_some() {
            BitDepth::Sixteen
        } else {
            BitDepth::Eight
        }
    }

    /// Whether every pixel's alpha is the maximum.
    #[must_use]
    pub fn is_opaque(&self) -> bool {
        self.opaque
    }

    /// The 8-bit RGBA pixels (of a 16-bit image: scaled as pngjs scales).
    #[must_use]
    pub fn rgba8(&self) -> &[[u8; 4]] {
        &self.rgba8
    }

    /// The 16-bit RGBA pixels of a 16-bit image.
    #[must_use]
    pub fn rgba16(&self) -> Option<&[[u16; 4]]> {
        self.rgba16.as_deref()
    }

    /// The pixels at 16 bits: the 16-bit samples, or the 8-bit ones
    /// scaled exactly (·257).
    #[must_use]
    pub fn to_rgba16(&self) -> Vec<[u16; 4]> {
        match &self.rgba16 {
            Some(p) => p.clone(),
            None => self
                .rgba8
                .iter()
                .map(|p| p.map(|v| u16::from(v) * 257))
                .collect(),
        }
    }
}

/// Conversion to and from `image` buffers and PNG (feature `png`).
#[cfg(feature = "png")]
impl Image {
    /// The 8-bit pixels as an `image` RGBA buffer.
    #[must_use]
    pub fn to_rgba8_image(&self) -> RgbaImage {
        let raw: Vec<u8> = self.rgba8.iter().flatten().copied().collect();
        RgbaImage::from_raw(self.width, self.height, raw)
            .unwrap_or_else(|| RgbaImage::new(self.width, self.height))
    }

    /// Encodes as PNG: 8-bit RGB if opaque, else RGBA; 16-bit likewise.
    /// Decoding the result gives back exactly this image.
    pub fn encode_png(&self) -> Result<Vec<u8>> {
        use image::ExtendedColorType as E;
        let (data, color): (Vec<u8>, E) = match (&self.rgba16, self.opaque) {
            (None, true) => (
                self.rgba8.iter().flat_map(|p| [p[0], p[1], p[2]]).collect(),
                E::Rgb8,
            ),
            (None, false) => (self.rgba8.iter().flatten().copied().collect(), E::Rgba8),
            // The encoder takes 16-bit samples in native byte order.
            (Some(px), true) => (
                px.iter()
                    .flat_map(|p| [p[0], p[1], p[2]])
                    .flat_map(u16::to_ne_bytes)
                    .collect(),
                E::Rgb16,
            ),
            (Some(px), false) => (
                px.iter().flatten().flat_map(|v| v.to_ne_bytes()).collect(),
                E::Rgba16,
            ),
        };
        crate::output::png_bytes(&data, self.width, self.height, color)
            .map_err(|e| Error::Internal(format!("PNG encoding failed: {e}")))
    }

    /// Writes the image as PNG ([`Image::encode_png`]), atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let data = self.encode_png().map_err(|e| Error::Image {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        crate::output::write_atomic(path, &data)
    }

    /// Reads a PNG file. A missing or unreadable file is [`Error::Io`]; a
    /// file that is not a PNG, or a truncated or corrupt one, is
    /// [`Error::Image`] naming the file.
    pub fn load_png(path: impl AsRef<Path>) -> Result<Image> {
        let path = path.as_ref();
        let bytes = crate::input::read_bounded(
            path,
            crate::input::MAX_PNG_BYTES,
            "a PNG file",
            crate::input::Content::Signed(PNG_SIGNATURE, "not a PNG file (no PNG signature)"),
        )?;
        Image::decode_png(&bytes, path)
    }

    /// Decodes PNG bytes; `path` names the source in errors.
    pub fn decode_png(bytes: &[u8], path: &Path) -> Result<Image> {
        let fail = |message: String| Error::Image {
            path: path.to_path_buf(),
            message,
        };
        if !bytes.starts_with(PNG_SIGNATURE) {
            return Err(fail(if bytes.is_empty() {
                "not a PNG file (the file is empty)".into()
            } else {
                "not a PNG file (no PNG signature)".into()
            }));
        }
        // IHDR is the first chunk: width and height are bytes 16..24, the
        // colour type byte 25. The size is bounded before the decoder
        // allocates anything.
        if let (Some(b"IHDR"), Some(w), Some(h)) = (
            bytes.get(12..16),
            bytes.get(16..20).and_then(|b| <[u8; 4]>::try_from(b).ok()),
            bytes.get(20..24).and_then(|b| <[u8; 4]>::try_from(b).ok()),
        ) {
            let (w, h) = (u32::from_be_bytes(w), u32::from_be_bytes(h));
            if u64::from(w) * u64::from(h) > MAX_PNG_PIXELS {
                return Err(too_many_pixels(path, w, h));
            }
        }
        let source_color_type = bytes.get(25).copied();
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(MAX_DECODED_BYTES);
        let decoder = image::codecs::png::PngDecoder::with_limits(Cursor::new(bytes), limits)
            .map_err(|e| fail(format!("truncated or corrupt PNG: {}", one_line(&e))))?;
        let (width, height) = decoder.dimensions();
        let pixels = u64::from(width) * u64::from(height);
        if pixels > MAX_PNG_PIXELS {
            return Err(too_many_pixels(path, width, height));
        }
        let color = decoder.color_type();
        let total = usize::try_from(decoder.total_bytes())
            .map_err(|_| fail("the image is too large".into()))?;
        let mut buf = Vec::new();
        crate::input::try_reserve(&mut buf, total, path, "the decoded PNG")?;
        buf.resize(total, 0);
        // The RGBA pixels made from it.
        let mut px8: Vec<[u8; 4]> = Vec::new();
        crate::input::try_reserve(&mut px8, pixels as usize, path, "the decoded PNG")?;
        decoder
            .read_image(&mut buf)
            .map_err(|e| fail(format!("truncated or corrupt PNG: {}", one_line(&e))))?;
        if width == 0 || height == 0 {
            return Err(fail(format!("the image has no pixels ({width}x{height})")));
        }
        // A grey or RGB source whose output has alpha: a tRNS colour key.
        let colour_key = matches!(source_color_type, Some(0 | 2)) && color.has_alpha();
        use image::ColorType as C;
        let mut image = match color {
            C::L8 | C::La8 | C::Rgb8 | C::Rgba8 => {
                let n = usize::from(color.channel_count());
                px8.extend(buf.chunks_exact(n).map(|p| expand8(p, n)));
                Image::from_pixels8(width, height, px8)
            }
            C::L16 | C::La16 | C::Rgb16 | C::Rgba16 => {
                let n = usize::from(color.channel_count());
                drop(px8);
                let mut px16: Vec<[u16; 4]> = Vec::new();
                crate::input::try_reserve(&mut px16, pixels as usize, path, "the decoded PNG")?;
                px16.extend(buf.chunks_exact(2 * n).map(|p| {
                    let mut s = [0u16; 4];
                    for (k, v) in s.iter_mut().take(n).enumerate() {
                        *v = u16::from_ne_bytes([p[2 * k], p[2 * k + 1]]);
                    }
                    expand16(&s[..n], n)
                }));
                drop(buf);
                Image::from_pixels16(width, height, px16)
            }
            other => {
                return Err(fail(format!("unsupported PNG colour type {other:?}")));
            }
        };
        if colour_key {
            image.zero_transparent();
        }
        Ok(image)
    }

    /// Sets every sample of fully transparent pixels to 0 (pngjs's handling
    /// of a tRNS colour key).
    fn zero_transparent(&mut self) {
        for p in &mut self.rgba8 {
            if p[3] == 0 {
                *p = [0; 4];
            }
        }
        if let Some(px) = &mut self.rgba16 {
            for p in px.iter_mut() {
                if p[3] == 0 {
                    *p = [0; 4];
                }
            }
        }
    }
}

/// A PNG larger than [`MAX_PNG_PIXELS`].
#[cfg(feature = "png")]
fn too_many_pixels(path: &Path, w: u32, h: u32) -> Error {
    Error::input(
        Location::file(path),
        format!(
            "the PNG declares {w}x{h} pixels, more than the {MAX_PNG_PIXELS} an image may have"
        ),
    )
}

/// One decoded pixel of `n` samples (grey, grey+alpha, RGB, RGBA) as RGBA.
#[cfg(feature = "png")]
fn expand8(p: &[u8], n: usize) -> [u8; 4] {
    match n {
        1 => [p[0], p[0], p[0], 255],
        2 => [p[0], p[0], p[0], p[1]],
        3 => [p[0], p[1], p[2], 255],
        _ => [p[0], p[1], p[2], p[3]],
    }
}

/// [`expand8`] at 16 bits.
#[cfg(feature = "png")]
fn expand16(p: &[u16], n: usize) -> [u16; 4] {
    match n {
        1 => [p[0], p[0], p[0], u16::MAX],
        2 => [p[0], p[0], p[0], p[1]],
        3 => [p[0], p[1], p[2], u16::MAX],
        _ => [p[0], p[1], p[2], p[3]],
    }
}

/// An error's text on one line.
#[cfg(feature = "png")]
fn one_line(e: &dyn std::fmt::Display) -> String {
    e.to_string()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(feature = "png")]
impl From<&RgbImage> for Image {
    fn from(img: &RgbImage) -> Image {
        let rgba8: Vec<[u8; 4]> = img
            .as_raw()
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2], 255])
            .collect();
        Image {
            width: img.width(),
            height: img.height(),
            rgba8,
            rgba16: None,
            opaque: true,
        }
    }
}

#[cfg(feature = "png")]
impl From<&RgbaImage> for Image {
    fn from(img: &RgbaImage) -> Image {
        let rgba8 = img
            .as_raw()
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect();
        Image::from_pixels8(img.width(), img.height(), rgba8)
    }
}

impl From<&Image> for Image {
    fn from(img: &Image) -> Image {
        img.clone()
    }
}

/// A grey test image whose value at (x, y) is `f(x, y)` (opaque); for the
/// diff modules' unit tests.
#[cfg(test)]
pub(crate) fn grey(w: u32, h: u32, f: impl Fn(u32, u32) -> u8) -> Image {
    let px = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let v = f(x, y);
            [v, v, v, 255]
        })
        .collect();
    Image::from_pixels8(w, h, px)
}

#[cfg(all(test, feature = "png"))]
mod tests {
    use super::*;
    use image::ImageEncoder;

    fn encode(w: u32, h: u32, data: &[u8], color: image::ExtendedColorType) -> Vec<u8> {
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(data, w, h, color)
            .unwrap();
        out
    }

    #[test]
    fn pngjs_scaling() {
        assert_eq!(pngjs_8bit(0), 0);
        assert_eq!(pngjs_8bit(65535), 255);
        assert_eq!(pngjs_8bit(128), 0);
        assert_eq!(pngjs_8bit(129), 1);
        assert_eq!(pngjs_8bit(257 * 100), 100);
        // Exactly on the half: 128.5·257/255… is not a sample; check every
        // value against the exact rational rounding (ties do not occur).
        for v in 0..=u16::MAX {
            let exact = (u32::from(v) * 255 * 2 + 65535) / (65535 * 2);
            assert_eq!(u32::from(pngjs_8bit(v)), exact, "{v}");
        }
    }

    #[test]
    fn decodes_every_colour_type() {
        use image::ExtendedColorType as E;
        let p = Path::new("x.png");
        let grey = Image::decode_png(&encode(2, 1, &[10, 200], E::L8), p).unwrap();
        assert_eq!(grey.rgba8(), &[[10, 10, 10, 255], [200, 200, 200, 255]]);
        assert!(grey.is_opaque());
        let ga = Image::decode_png(&encode(1, 1, &[10, 7], E::La8), p).unwrap();
        assert_eq!(ga.rgba8(), &[[10, 10, 10, 7]]);
        assert!(!ga.is_opaque());
        let rgb = Image::decode_png(&encode(1, 1, &[1, 2, 3], E::Rgb8), p).unwrap();
        assert_eq!(rgb.rgba8(), &[[1, 2, 3, 255]]);
        assert_eq!(rgb.bit_depth(), BitDepth::Eight);
        let rgba = Image::decode_png(&encode(1, 1, &[1, 2, 3, 4], E::Rgba8), p).unwrap();
        assert_eq!(rgba.rgba8(), &[[1, 2, 3, 4]]);
        // 16-bit samples are big-endian in the PNG: encode gives native.
        let s16: Vec<u8> = [1000u16, 65535, 129, 30000]
            .iter()
            .flat_map(|v| v.to_ne_bytes())
            .collect();
        let rgba16 = Image::decode_png(&encode(1, 1, &s16, E::Rgba16), p).unwrap();
        assert_eq!(rgba16.bit_depth(), BitDepth::Sixteen);
        assert_eq!(rgba16.rgba16().unwrap(), &[[1000, 65535, 129, 30000]]);
        assert_eq!(rgba16.rgba8(), &[[4, 255, 1, 117]]);
        let l16 = Image::decode_png(&encode(1, 1, &s16[..2], E::L16), p).unwrap();
        assert_eq!(l16.rgba16().unwrap(), &[[1000, 1000, 1000, 65535]]);
        assert!(l16.is_opaque());
    }

    #[test]
    fn bad_files() {
        let p = Path::new("bad.png");
        let e = Image::decode_png(b"GIF89a", p).unwrap_err().to_string();
        assert_eq!(e, "bad.png: not a PNG file (no PNG signature)");
        let e = Image::decode_png(b"", p).unwrap_err().to_string();
        assert_eq!(e, "bad.png: not a PNG file (the file is empty)");
        let good = encode(4, 4, &[7; 48], image::ExtendedColorType::Rgb8);
        let e = Image::decode_png(&good[..good.len() - 20], p)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("bad.png: truncated or corrupt PNG: "), "{e}");
        assert!(!e.contains('\n'));
        let e = Image::decode_png(&good[..30], p).unwrap_err().to_string();
        assert!(e.starts_with("bad.png: truncated or corrupt PNG: "), "{e}");
        assert!(Image::decode_png(&good, p).is_ok());
        let e = Image::load_png("/nonexistent/x.png").unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
    }

    #[test]
    fn encode_round_trips() {
        let p = Path::new("x.png");
        let rgb = Image::from_rgb8(2, 1, &[1, 2, 3, 4, 5, 6]).unwrap();
        let rgba = Image::from_rgba8(1, 1, &[1, 2, 3, 4]).unwrap();
        let s16 = Image::from_rgba16(1, 1, &[1, 2, 3, 65535]).unwrap();
        let s16a = Image::from_rgba16(1, 1, &[1, 2, 3, 4]).unwrap();
        for img in [rgb, rgba, s16, s16a] {
            assert_eq!(
                Image::decode_png(&img.encode_png().unwrap(), p).unwrap(),
                img
            );
        }
    }

    #[test]
    fn constructors_check_sizes() {
        assert!(Image::from_rgba8(2, 1, &[0; 8]).is_ok());
        let e = Image::from_rgba8(2, 1, &[0; 7]).unwrap_err().to_string();
        assert_eq!(e, "image: 7 samples for a 2x1 image (expected 8)");
        let e = Image::from_rgb8(0, 3, &[]).unwrap_err().to_string();
        assert_eq!(e, "image: an image needs at least one pixel, got 0x3");
        let img = Image::from_rgba16(1, 1, &[257, 514, 0, 65535]).unwrap();
        assert_eq!(img.rgba8(), &[[1, 2, 0, 255]]);
        let rgb = Image::from_rgb8(1, 1, &[1, 2, 3]).unwrap();
        assert_eq!(rgb.to_rgba16(), vec![[257, 514, 771, 65535]]);
        let from_buffer = Image::from(&RgbImage::from_raw(1, 1, vec![1, 2, 3]).unwrap());
        assert_eq!(from_buffer, rgb);
    }
}
