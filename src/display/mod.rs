//! The display stage: from the renderer's linear intensities to the values
//! stored in the image file.
//!
//! ```text
//!  linear RGB (f32, per pixel)        Frame::color
//!     │  (exposure × x: applied by the renderer to the lights, [`expose`])
//!     │  clip each channel to [0, 1]
//!     ▼
//!  level k per channel                levels: linear I_k = k/n, or
//!     │  nearest in intensity,        logarithmic I_k = r^k·I_0
//!     │  or dithered (Bayer, Floyd–Steinberg)
//!     ▼
//!  video lookup table                 lut: V_k = M⁻¹(I_k / a),
//!     │  built once per image         stored = round(V_k·(2^bits − 1))
//!     ▼
//!  stored value (u8, or u16 for 16-bit PNG)
//! ```
//!
//! Settings are plain data ([`DisplaySettings`], the scene's `[display]`
//! table); [`Display::new`] checks them once and builds the per-channel
//! levels and the one [`VideoLut`]. After that the per-pixel work is a level
//! look-up (a multiply, or a table indexed by the value's bits) and a table
//! read: no `pow` per pixel. The defaults — linear levels, one per byte,
//! γ = 1, clipping, no dithering — give exactly byte = round(255·I), the
//! conversion scanline used before this stage existed.
//!
//! Decisions where the reference is silent, each explained where it is
//! made:
//! - levels are chosen in linear light (nearest in intensity; dithering
//!   mixes the two neighbouring levels so that the mean intensity is kept),
//!   module `levels`;
//! - with logarithmic levels black is shown as I_0, the display's darkest
//!   level; voltages beyond full scale (a < 1) clamp to 1, module `gamma`;
//! - a clipped channel clips on its own (hue shifts, see [`Exposure`]);
//! - ordered dithering uses one Bayer matrix for all channels, anchored at
//!   the top-left pixel; error diffusion is serpentine, per channel, with
//!   the error clamped to the displayable range, module `dither`;
//! - 16-bit output reduced to 8 bits ([`DisplayImage::to_rgb8`]) rounds
//!   v·255/65535 to nearest;
//! - the exposure multiplies the lights, the ambient light and the
//!   background ([`expose`]), so that it comes before the renderer's own
//!   clamps (at the vertices for Gouraud shading); its frames stay in
//!   [0, 1].
//!
//! For teaching, [`lut_table`] / [`lut_csv`] print the table (module
//! `table`); the figure of the curves is `crate::plot::lut_figure`, drawn
//! above this stage. `scanline lut` is their command line.
//!
//! What it does not do: render, draw (module `plot`, which may use the
//! overlay canvas this stage sits below), tone-map beyond a linear
//! exposure, or manage colour spaces other than the monitor's own
//! primaries.

mod dither;
mod gamma;
mod levels;
mod lut;
mod table;

#[cfg(feature = "png")]
use std::path::Path;
use std::sync::Arc;

#[cfg(feature = "png")]
use image::{ImageBuffer, Rgb, RgbImage};

#[cfg(feature = "png")]
use crate::error::Error;
use crate::error::Result;

pub use crate::scene::{DisplaySettings, Dither, Exposure, Gamma, DEFAULT_BAYER};
pub use dither::{bayer_matrix, Bayer, BAYER_SIZES};
pub use gamma::{srgb_decode, srgb_encode, Transfer, SRGB_BREAK_ENCODED, SRGB_BREAK_LINEAR};
pub use levels::{Levels, Spacing};
pub use lut::{LutRow, VideoLut};
pub use table::{decimal, lut_csv, lut_table};

/// A checked display stage, ready to map images: its settings, per-channel
/// levels and video lookup table. Cheap to clone (shared).
#[derive(Clone)]
pub struct Display {
    inner: Arc<Inner>,
}

struct Inner {
    settings: DisplaySettings,
    levels: [Levels; 3],
    transfer: [Transfer; 3],
    lut: VideoLut,
    bayer: Option<Bayer>,
    /// Whether the whole stage is byte = round(255·clamp(I, 0, 1)): 8 bits,
    /// no dithering, linear levels whose stored value is the level itself
    /// (γ = 1, a = 1, 256 levels). Decided once from the built table, so
    /// the fast path gives exactly the stage's own bytes.
    plain: bool,
}

impl std::fmt::Debug for Display {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Display")
            .field("settings", &self.inner.settings)
            .finish_non_exhaustive()
    }
}

/// Two displays are equal when their settings are: everything else is
/// derived from them.
impl PartialEq for Display {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.inner, &other.inner) || self.inner.settings == other.inner.settings
    }
}

/// The plain display: byte = round(255·clamp(I, 0, 1)).
impl Default for Display {
    fn default() -> Self {
        Display::build(DisplaySettings::default())
    }
}

impl Display {
    /// Checks `settings` ([`DisplaySettings::validate`]) and builds the
    /// levels and the video lookup table.
    pub fn new(settings: &DisplaySettings) -> Result<Display> {
        settings.validate()?;
        Ok(Display::build(settings.clone()))
    }

    /// Builds from settings that passed validation.
    fn build(settings: DisplaySettings) -> Display {
        let count = settings.level_count();
        let levels = [0, 1, 2].map(|c| match settings.min_intensity {
            Some(i0) => Levels::logarithmic(count, i0[c]),
            None => Levels::linear(count),
        });
        let transfer = match settings.gamma {
            Gamma::Power(g) => g.map(Transfer::Power),
            Gamma::Srgb => [Transfer::Srgb; 3],
        };
        let lut = VideoLut::new(&levels, transfer, settings.a, settings.bit_depth);
        let bayer = match settings.dither {
            Dither::Ordered { size } => Bayer::new(size),
            _ => None,
        };
        let plain = settings.bit_depth == 8
            && matches!(settings.dither, Dither::None)
            && levels
                .iter()
                .all(|l| l.spacing() == Spacing::Linear && l.count() == 256)
            && (0..3).all(|c| (0..256).all(|k| lut.code(c, k) == k as u16));
        Display {
            inner: Arc::new(Inner {
                settings,
                levels,
                transfer,
                lut,
                bayer,
                plain,
            }),
        }
    }

    /// The settings this display was built from.
    #[must_use]
    pub fn settings(&self) -> &DisplaySettings {
        &self.inner.settings
    }

    /// The levels of the red, green and blue channels.
    #[must_use]
    pub fn levels(&self) -> &[Levels; 3] {
        &self.inner.levels
    }

    /// The response curves of the red, green and blue channels.
    #[must_use]
    pub fn transfer(&self) -> [Transfer; 3] {
        self.inner.transfer
    }

    /// The video lookup table.
    #[must_use]
    pub fn lut(&self) -> &VideoLut {
        &self.inner.lut
    }

    /// Whether this is the plain display, byte = round(255·clamp(I, 0, 1))
    /// with no level search, table or dithering (the default display's
    /// fast path, decided once from the built table).
    #[must_use]
    pub fn is_plain(&self) -> bool {
        self.inner.plain
    }

    /// Bits per stored channel value, 8 or 16.
    #[must_use]
    pub fn bit_depth(&self) -> u32 {
        self.inner.settings.bit_depth
    }

    /// The stored values of an image, three per pixel, row-major.
    /// `color` holds `width`×`height` linear pixels; pixels it lacks are
    /// stored as 0.
    #[must_use]
    pub fn stored_values(&self, width: u32, height: u32, color: &[[f32; 3]]) -> Vec<u16> {
        let npix = width as usize * height as usize;
        let color = &color[..npix.min(color.len())];
        let mut out = vec![0u16; npix * 3];
        let i = &*self.inner;
        let w = width as usize;
        // Whole rows only for the 2-D walks; a ragged tail cannot occur
        // for a well-formed frame.
        match (i.settings.dither, &i.bayer) {
            _ if i.plain => {
                for (o, &v) in out.iter_mut().zip(color.as_flattened()) {
                    *o = u16::from(crate::output::to_byte(v));
                }
            }
            (Dither::Ordered { .. }, Some(bayer)) => {
                dither::ordered(w, color, &i.levels, &i.lut, bayer, &mut out);
            }
            (Dither::FloydSteinberg, _) => {
                dither::floyd_steinberg(w, color, &i.levels, &i.lut, &mut out);
            }
            _ => dither::quantize(color, &i.levels, &i.lut, &mut out),
        }
        out
    }

    /// Maps an image of `width`×`height` linear pixels to its stored image
    /// (8 or 16 bits per channel).
    #[cfg(feature = "png")]
    #[must_use]
    pub fn apply(&self, width: u32, height: u32, color: &[[f32; 3]]) -> DisplayImage {
        self.apply_threads(width, height, color, 1)
    }

    /// [`Display::apply`] on `threads` threads where the stage is the
    /// default one (byte = round(255·I)); the same bytes for any number.
    #[cfg(feature = "png")]
    #[must_use]
    pub fn apply_threads(
        &self,
        width: u32,
        height: u32,
        color: &[[f32; 3]],
        threads: usize,
    ) -> DisplayImage {
        if self.inner.plain {
            return DisplayImage::Rgb8(plain_rgb8(width, height, color, threads));
        }
        let values = self.stored_values(width, height, color);
        if self.bit_depth() == 16 {
            DisplayImage::Rgb16(
                ImageBuffer::from_raw(width, height, values)
                    .unwrap_or_else(|| ImageBuffer::new(width, height)),
            )
        } else {
            let bytes = values.into_iter().map(|v| v as u8).collect();
            DisplayImage::Rgb8(
                RgbImage::from_raw(width, height, bytes)
                    .unwrap_or_else(|| RgbImage::new(width, height)),
            )
        }
    }
}

/// The plain display stage, byte = round(255·clamp(I, 0, 1)) per channel
/// ([`to_byte`](crate::to_byte)), straight into the image's buffer: no level
/// search, no table, no intermediate values.
#[cfg(feature = "png")]
fn plain_rgb8(width: u32, height: u32, color: &[[f32; 3]], threads: usize) -> RgbImage {
    let npix = width as usize * height as usize;
    let mut bytes = vec![0u8; npix * 3];
    // One flat run of channels: the loop vectorises. Rows split over the
    // threads (each byte depends on its own channel only).
    let flat = color.as_flattened();
    let row = width as usize * 3;
    crate::parallel::rows(&mut bytes, row, threads, |y0, out| {
        for (o, v) in out.iter_mut().zip(&flat[(y0 * row).min(flat.len())..]) {
            *o = crate::output::to_byte(*v);
        }
    });
    RgbImage::from_raw(width, height, bytes).unwrap_or_else(|| RgbImage::new(width, height))
}

/// The scene as its display's exposure makes it: for
/// [`Exposure::Scale`] x, every light's intensity, the ambient light and
/// the background multiplied by x; otherwise the scene itself.
///
/// Every intensity the illumination model produces is linear in the light
/// intensities and the ambient light (I = k_a·I_a + Σ f(d)·I_L·[…]), so
/// this multiplies every rendered intensity by x before the renderer
/// clamps it to [0, 1]: the exposure comes before the clip, as it must,
/// also where Gouraud shading clamps at the vertices. The renderer calls
/// it; the frame it returns is then only clipped and quantised.
#[must_use]
pub fn expose(scene: &crate::Scene) -> std::borrow::Cow<'_, crate::Scene> {
    match scene.display.exposure {
        Exposure::Scale(x) if x != 1.0 => {
            let mut s = scene.clone();
            s.ambient *= x;
            s.image.background *= x;
            for l in &mut s.lights {
                l.intensity *= x;
            }
            std::borrow::Cow::Owned(s)
        }
        _ => std::borrow::Cow::Borrowed(scene),
    }
}

/// A 16-bit RGB image.
#[cfg(feature = "png")]
pub type Rgb16Image = ImageBuffer<Rgb<u16>, Vec<u16>>;

/// An image as stored: 8 or 16 bits per channel.
#[cfg(feature = "png")]
#[derive(Debug, Clone, PartialEq)]
pub enum DisplayImage {
    /// 8 bits per channel.
    Rgb8(RgbImage),
    /// 16 bits per channel.
    Rgb16(Rgb16Image),
}

#[cfg(feature = "png")]
impl DisplayImage {
    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        match self {
            DisplayImage::Rgb8(i) => i.width(),
            DisplayImage::Rgb16(i) => i.width(),
        }
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        match self {
            DisplayImage::Rgb8(i) => i.height(),
            DisplayImage::Rgb16(i) => i.height(),
        }
    }

    /// The image at 8 bits per channel: itself, or 16-bit values v reduced
    /// to round(v·255/65535).
    #[must_use]
    pub fn to_rgb8(&self) -> RgbImage {
        match self {
            DisplayImage::Rgb8(i) => i.clone(),
            DisplayImage::Rgb16(i) => {
                let bytes = i
                    .as_raw()
                    .iter()
                    .map(|&v| ((u32::from(v) * 255 + 32767) / 65535) as u8)
                    .collect();
                RgbImage::from_raw(i.width(), i.height(), bytes)
                    .unwrap_or_else(|| RgbImage::new(i.width(), i.height()))
            }
        }
    }

    /// The image encoded as PNG (8- or 16-bit RGB).
    pub fn encode_png(&self, path: &Path) -> Result<Vec<u8>> {
        let result = match self {
            DisplayImage::Rgb8(i) => crate::output::png_bytes(
                i.as_raw(),
                i.width(),
                i.height(),
                image::ExtendedColorType::Rgb8,
            ),
            DisplayImage::Rgb16(i) => {
                let bytes: Vec<u8> = i.as_raw().iter().flat_map(|v| v.to_ne_bytes()).collect();
                crate::output::png_bytes(
                    &bytes,
                    i.width(),
                    i.height(),
                    image::ExtendedColorType::Rgb16,
                )
            }
        };
        result.map_err(|e| Error::Image {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }

    /// Writes the image as PNG, atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let data = self.encode_png(path)?;
        crate::output::write_atomic(path, &data)
    }
}

#[cfg(feature = "png")]
impl From<&DisplayImage> for crate::diff::Image {
    /// An opaque 8- or 16-bit RGB image.
    fn from(img: &DisplayImage) -> crate::diff::Image {
        match img {
            DisplayImage::Rgb8(i) => crate::diff::Image::from(i),
            DisplayImage::Rgb16(i) => {
                let px = i
                    .as_raw()
                    .chunks_exact(3)
                    .map(|p| [p[0], p[1], p[2], u16::MAX])
                    .collect();
                crate::diff::Image::from_pixels16(i.width(), i.height(), px)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plain_fast_path_is_the_stage_itself() {
        // Every boundary of byte rounding, a step either side, and the
        // values outside [0, 1]: the plain path's bytes equal the general
        // quantiser's through the same levels and table.
        let d = Display::default();
        assert!(d.inner.plain);
        let mut values = vec![f32::NAN, -1.0, -0.0, 0.0, 1.0, 1.5, f32::INFINITY, 1e-30];
        for k in 0..=510u32 {
            let v = k as f32 / 510.0;
            values.extend([
                v,
                f32::from_bits(v.to_bits() + 1),
                f32::from_bits(v.to_bits().max(1) - 1),
            ]);
        }
        let color: Vec<[f32; 3]> = values
            .chunks(3)
            .filter(|c| c.len() == 3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let i = &*d.inner;
        let mut general = vec![0u16; color.len() * 3];
        dither::quantize(&color, &i.levels, &i.lut, &mut general);
        assert_eq!(d.stored_values(color.len() as u32, 1, &color), general);
        #[cfg(feature = "png")]
        {
            let img = d.apply(color.len() as u32, 1, &color).to_rgb8();
            let bytes: Vec<u16> = img.as_raw().iter().map(|&b| u16::from(b)).collect();
            assert_eq!(bytes, general);
        }
        // Not plain: any level, gamma, bit depth or dither setting.
        for s in [
            DisplaySettings {
                levels: Some(64),
                ..DisplaySettings::default()
            },
            DisplaySettings {
                gamma: Gamma::Srgb,
                ..DisplaySettings::default()
            },
            DisplaySettings {
                bit_depth: 16,
                ..DisplaySettings::default()
            },
            DisplaySettings {
                dither: Dither::FloydSteinberg,
                ..DisplaySettings::default()
            },
        ] {
            assert!(!Display::new(&s).unwrap().inner.plain, "{s:?}");
        }
    }

    #[cfg(feature = "png")]
    fn display(f: impl FnOnce(&mut DisplaySettings)) -> Display {
        let mut s = DisplaySettings::default();
        f(&mut s);
        Display::new(&s).unwrap()
    }

    #[cfg(feature = "png")]
    #[test]
    fn default_display_is_the_plain_byte_conversion() {
        let d = Display::default();
        let color: Vec<[f32; 3]> = (0..=4096)
            .map(|k| {
                let x = k as f32 / 4096.0;
                [x, 1.0 - x, x * x]
            })
            .chain([[2.0, -1.0, f32::NAN], [f32::INFINITY, 0.5, 1e-9]])
            .collect();
        let img = d.apply(color.len() as u32, 1, &color).to_rgb8();
        for (p, c) in img.pixels().zip(&color) {
            assert_eq!(p.0, c.map(crate::output::to_byte), "{c:?}");
        }
    }

    #[cfg(feature = "png")]
    #[test]
    fn intensities_above_one_clip_per_channel() {
        let color = [[0.5f32, 2.0, 4.0], [1.6, 0.8, 0.2]];
        let img = Display::default().apply(2, 1, &color).to_rgb8();
        assert_eq!(img.get_pixel(0, 0).0, [128, 255, 255]);
        // The orange of the Exposure docs turns yellower.
        assert_eq!(img.get_pixel(1, 0).0, [255, 204, 51]);
    }

    #[test]
    fn exposure_scales_the_lights() {
        let mut scene = crate::Scene::default_scene();
        assert!(matches!(expose(&scene), std::borrow::Cow::Borrowed(_)));
        scene.display.exposure = Exposure::Scale(0.5);
        let exposed = expose(&scene);
        assert_eq!(exposed.ambient, scene.ambient * 0.5);
        assert_eq!(exposed.image.background, scene.image.background * 0.5);
        for (a, b) in exposed.lights.iter().zip(&scene.lights) {
            assert_eq!(a.intensity, b.intensity * 0.5);
        }
        assert_eq!(exposed.objects, scene.objects);
    }

    #[cfg(feature = "png")]
    #[test]
    fn sixteen_bits() {
        let d = display(|s| s.bit_depth = 16);
        let img = d.apply(3, 1, &[[0.0, 0.5, 1.0], [0.25, 1e-5, 0.75], [1.0; 3]]);
        let DisplayImage::Rgb16(i) = &img else {
            panic!("not 16-bit")
        };
        assert_eq!(i.get_pixel(0, 0).0, [0, 32768, 65535]);
        assert_eq!(i.get_pixel(1, 0).0, [16384, 1, 49151]);
        let eight = img.to_rgb8();
        assert_eq!(eight.get_pixel(0, 0).0, [0, 128, 255]);
        assert_eq!(eight.get_pixel(1, 0).0, [64, 0, 191]);
    }

    #[cfg(feature = "png")]
    #[test]
    fn short_color_is_black() {
        let img = Display::default().apply(2, 2, &[[1.0; 3]]).to_rgb8();
        assert_eq!(img.get_pixel(0, 0).0, [255; 3]);
        assert_eq!(img.get_pixel(1, 1).0, [0; 3]);
    }
}
