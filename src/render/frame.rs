//! The renderer's output types: [`Frame`] (linear colour, 1/w depth, the
//! shadow masks, statistics) and what it carries, with the methods that
//! turn them into images (through the frame's display stage) and files.
//!
//! What it does not do: render (the rest of `render`), map intensities to
//! stored values (module `display`), or encode (module `output`).

#[cfg(feature = "png")]
use std::path::Path;

#[cfg(feature = "png")]
use image::RgbImage;

#[cfg(feature = "png")]
use crate::diff::Image;
#[cfg(feature = "png")]
use crate::display::DisplayImage;
#[cfg(feature = "png")]
use crate::error::Result;
#[cfg(feature = "png")]
use crate::output::to_byte;
use crate::shadow_map::LightView;

/// A rendered image: linear colour and depth, row-major from the top left.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB per pixel, each channel in [0, 1] (after the display's
    /// exposure, which the renderer applies to the lights).
    pub color: Vec<[f32; 3]>,
    /// 1/w per pixel (larger is nearer) of the nearest opaque surface (the
    /// z-buffer; transparent surfaces do not write it); 0 where no opaque
    /// surface was drawn.
    pub depth: Vec<f32>,
    /// The shadow mask of every light that casts shadows, in scene order.
    pub masks: Vec<LightMask>,
    /// What the render did and how long it took.
    pub stats: Stats,
    /// How the colour is shown and stored: the scene's `[display]`,
    /// checked, with its video lookup table (see [`Frame::to_rgb8`]).
    pub display: crate::display::Display,
    /// The shading split into its terms, when asked for
    /// ([`Renderer::with_layers`](super::Renderer::with_layers)); `None` otherwise.
    pub layers: Option<ShadingLayers>,
}

/// The illumination model's terms per pixel, each a layer over the image:
/// what the renderer adds up into [`Frame::color`]. Where nothing clips
/// (no channel of the sum, nor of a Gouraud vertex colour, beyond 1),
/// `background + ambient + Σ (diffuse + specular) + transparent` is the
/// colour, to f32 rounding. The background, ambient and light layers are
/// of the opaque surfaces the z-buffer keeps, as seen through whatever
/// transparent surface is in front (each passed through the same
/// composite as the colour, with the glass's own reflected light left
/// out); `transparent` is that light alone.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShadingLayers {
    /// The background colour where no opaque surface is, else 0.
    pub background: Vec<[f32; 3]>,
    /// k_a·I_a per pixel; 0 on the background.
    pub ambient: Vec<[f32; 3]>,
    /// Every light that lights anything, in scene order.
    pub lights: Vec<LightLayer>,
    /// The visible surface's unit normal, facing the viewer, as the
    /// shading used it; 0 on the background.
    pub normal: Vec<[f32; 3]>,
    /// The light transparent surfaces reflect, (1 − k_t)·I_reflect of each
    /// weighted by what is in front of it; 0 where there is no
    /// transparent surface (everywhere in a scene without one).
    pub transparent: Vec<[f32; 3]>,
}

/// One light's terms per pixel, its shadow mask (and tint) applied.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LightLayer {
    /// The light's index in the scene's `[[lights]]`.
    pub light: usize,
    /// f(d)·I_L·k_d·(N·L).
    pub diffuse: Vec<[f32; 3]>,
    /// f(d)·I_L·k_s·(N·H)^s.
    pub specular: Vec<[f32; 3]>,
}

/// One light's shadow mask (a pattern array over the image) and, when
/// asked for ([`Renderer::keep_light_depth`](super::Renderer::keep_light_depth)), the depth maps of its passes.
#[derive(Debug, Clone, PartialEq)]
pub struct LightMask {
    /// The light's index in the scene's `[[lights]]`.
    pub light: usize,
    /// Per pixel, how much of the light reaches the visible opaque point: 0
    /// fully shadowed (or facing away, N·L ≤ 0), 1 lit; behind transparent
    /// occluders the product of their k_t. 0 on the background.
    pub mask: Vec<f32>,
    /// Per pixel, the colour transparent occluders filter the light with
    /// (the product of their tints, see `transparency::tint`), multiplied
    /// into the light's term with the mask; 1 where no tinted surface is
    /// in the way. Empty (meaning 1 everywhere) unless the scene has a
    /// transparent material with a coloured diffuse term.
    pub tint: Vec<[f32; 3]>,
    /// Each view's depth map, `size`² values: distance along the view in
    /// [0, 1] of its depth range (0 near, 1 far or empty).
    pub depth_maps: Vec<DepthMap>,
}

/// A light view's depth map, normalised for display, and as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMap {
    /// The view it was rendered from.
    pub view: LightView,
    /// The map as the pass stored it: 1/w (perspective) or 2 − d/far
    /// (orthographic), larger nearer, 0 where nothing was drawn; what
    /// [`LightView::visibility`] reads.
    pub q: Vec<f32>,
    /// Texels per side.
    pub size: u32,
    /// Row-major, top row first: 0 at the near plane, 1 at the far plane or
    /// where nothing was drawn.
    pub depth: Vec<f32>,
}

/// Counters and timings of one render. Timings are wall-clock and never
/// reach a pixel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Triangles submitted (after tessellation).
    pub triangles: u64,
    /// Fragments that passed the depth test.
    pub fragments: u64,
    /// Threads used.
    pub threads: usize,
    /// Milliseconds spent tessellating and preparing.
    pub prepare_ms: f64,
    /// Milliseconds in the vertex stage.
    pub vertex_ms: f64,
    /// Milliseconds in the raster stage.
    pub raster_ms: f64,
    /// Milliseconds making shadow masks (light passes and look-ups).
    pub shadow_ms: f64,
    /// Per shadow-casting light, in scene order: its index in `[[lights]]`
    /// and the milliseconds of its depth passes and look-ups (part of
    /// `shadow_ms`).
    pub shadow_light_ms: Vec<(usize, f64)>,
    /// Per shadow-casting light, in scene order: its index and the side
    /// in texels of each depth map its pass rendered (a light without
    /// `shadow_map` sizes them to its receivers; views no receiver uses
    /// are not rendered and not listed).
    pub shadow_map_sides: Vec<(usize, Vec<u32>)>,
    /// Milliseconds box-filtering the samples of a supersampled render
    /// (0 without supersampling).
    pub supersample_ms: f64,
    /// Transparent fragments kept in the per-pixel lists (in front of the
    /// opaque depth, at most `transparency::MAX_LAYERS` per pixel).
    pub transparent_fragments: u64,
    /// Milliseconds in the transparency pass (fragment lists, sorting,
    /// refraction and blending; the fragments' shadow look-ups are in
    /// `shadow_ms`).
    pub transparency_ms: f64,
}

impl Frame {
    /// An empty frame (no pixels) whose buffers a render will size.
    #[must_use]
    pub(crate) fn empty(display: crate::display::Display) -> Frame {
        Frame {
            width: 0,
            height: 0,
            color: Vec::new(),
            depth: Vec::new(),
            masks: Vec::new(),
            stats: Stats::default(),
            display,
            layers: None,
        }
    }

    /// The stored values of the image, three per pixel (R, G, B), row-major
    /// from the top left: the colour through the frame's display stage
    /// (levels, lookup table, dithering), each in 0..=255 or, for a 16-bit
    /// display, 0..=65535. What a PNG of the frame holds; needs no feature.
    #[must_use]
    pub fn stored_values(&self) -> Vec<u16> {
        self.display
            .stored_values(self.width, self.height, &self.color)
    }

    /// The stored image at 8 bits per channel as R, G, B bytes, row-major
    /// (a 16-bit display's values v reduced to round(v·255/65535), as
    /// [`Frame::to_rgb8`] does); needs no feature.
    #[must_use]
    pub fn rgb8_bytes(&self) -> Vec<u8> {
        let sixteen = self.display.bit_depth() == 16;
        self.stored_values()
            .into_iter()
            .map(|v| {
                if sixteen {
                    ((u32::from(v) * 255 + 32767) / 65535) as u8
                } else {
                    v as u8
                }
            })
            .collect()
    }

    /// The image as stored: the colour through the frame's display stage
    /// (levels, lookup table, dithering), 8 or 16 bits per channel.
    #[cfg(feature = "png")]
    #[must_use]
    pub fn to_display_image(&self) -> DisplayImage {
        self.display
            .apply_threads(self.width, self.height, &self.color, self.stats.threads)
    }

    /// The colour through the display stage as 8-bit RGB (a 16-bit display
    /// reduced to 8 bits, see [`DisplayImage::to_rgb8`]). With the default
    /// display this is byte = round(255·I) per channel.
    #[cfg(feature = "png")]
    #[must_use]
    pub fn to_rgb8(&self) -> RgbImage {
        self.to_display_image().to_rgb8()
    }

    /// Writes the image as a PNG of the display's bit depth (8- or 16-bit
    /// RGB), atomically.
    #[cfg(feature = "png")]
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        self.to_display_image().save_png(path)
    }
}

impl LightMask {
    /// The mask as 8-bit grey at the image size: 255 fully lit, 0
    /// shadowed (or facing away from the light).
    #[cfg(feature = "png")]
    #[must_use]
    pub fn mask_image(&self, width: u32, height: u32) -> image::GrayImage {
        let data = self.mask.iter().map(|m| to_byte(*m)).collect();
        image::GrayImage::from_raw(width, height, data)
            .unwrap_or_else(|| image::GrayImage::new(width, height))
    }

    /// The light's depth maps as one 8-bit grey image (views side by side,
    /// at most six to a row): black near the light, white far or empty.
    /// Maps sized to their receivers differ in size: each is put at the
    /// top left of a cell the largest map's size, the rest of the cell
    /// white. `None` when the maps were not kept.
    #[cfg(feature = "png")]
    #[must_use]
    pub fn depth_image(&self) -> Option<image::GrayImage> {
        let size = self.depth_maps.iter().map(|m| m.size).max()?;
        let n = self.depth_maps.len() as u32;
        let cols = n.min(6);
        let rows = n.div_ceil(cols);
        let mut img =
            image::GrayImage::from_pixel(size * cols, size * rows, image::Luma([u8::MAX]));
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

#[cfg(feature = "png")]
impl From<&Frame> for Image {
    /// The frame as it is saved: through its display stage, at the
    /// display's bit depth (8 or 16 bits).
    fn from(frame: &Frame) -> Image {
        Image::from(&frame.to_display_image())
    }
}
