//! Compositing the renderer's shading layers with tiny-skia.
//!
//! [`ShadingLayers`] hold the illumination model's terms per pixel in
//! linear f32 (the background, ambient, each light's diffuse and
//! specular, the transparent surfaces' own light). Each layer is
//! stored as 8-bit RGBA (byte = round(255·I), alpha 255: opaque, so its
//! premultiplied and straight forms are the same bytes and the buffer
//! becomes the pixmap without another copy) and added with tiny-skia's
//! `Plus` blend mode, which saturates at 255 like the renderer's clamp.
//! Where nothing clips, the result is the frame's 8-bit colour to within
//! half a level per layer plus the colour's own rounding.
//!
//! What it does not do: apply the display stage's levels or gamma (sums
//! of gamma-encoded values mean nothing): the composite is linear.

use image::RgbImage;
use tiny_skia::{BlendMode, IntSize, Pixmap};

use super::Canvas;
use crate::error::{Error, Result};
use crate::output::to_byte;
use crate::render::ShadingLayers;

/// One linear layer as an opaque pixmap (8-bit, alpha 255).
pub fn layer_pixmap(layer: &[[f32; 3]], width: u32, height: u32) -> Result<Pixmap> {
    let size =
        IntSize::from_wh(width, height).ok_or_else(|| Error::Internal("empty layer".into()))?;
    let mut data = Vec::with_capacity(layer.len() * 4);
    for c in layer {
        data.extend_from_slice(&[to_byte(c[0]), to_byte(c[1]), to_byte(c[2]), 255]);
    }
    Pixmap::from_vec(data, size).ok_or_else(|| Error::Internal("layer size mismatch".into()))
}

/// The layers added up by tiny-skia (`BlendMode::Plus`) over black, in
/// 8 bits: the background, ambient, each light's diffuse and specular,
/// then the transparent surfaces' own light.
pub fn composite_layers(layers: &ShadingLayers, width: u32, height: u32) -> Result<RgbImage> {
    let mut c = Canvas::new(width, height, [0, 0, 0])?;
    let all = [&layers.background, &layers.ambient]
        .into_iter()
        .chain(layers.lights.iter().flat_map(|l| [&l.diffuse, &l.specular]))
        .chain(std::iter::once(&layers.transparent));
    for layer in all {
        if layer.len() != width as usize * height as usize {
            return Err(Error::Internal("a layer of the wrong size".into()));
        }
        c.draw_layer(
            &layer_pixmap(layer, width, height)?,
            0,
            0,
            BlendMode::Plus,
            1.0,
        );
    }
    Ok(c.into_rgb())
}

/// A normals layer as a picture: each unit normal n as the colour
/// (n + 1)/2, the background black.
#[must_use]
pub fn normal_image(normal: &[[f32; 3]], width: u32, height: u32) -> RgbImage {
    let mut img = RgbImage::new(width, height);
    for (p, n) in img.pixels_mut().zip(normal) {
        if *n != [0.0; 3] {
            p.0 = n.map(|v| to_byte((v + 1.0) * 0.5));
        }
    }
    img
}
