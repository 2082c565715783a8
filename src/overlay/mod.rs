//! Overlays: pictures drawn over a rendered frame with tiny-skia, for
//! teaching and debugging.
//!
//! ```text
//!  Frame ── display stage ─────────────► pixmap RGBA8, alpha 255
//!    │   (levels, LUT, dither: written   │  (premultiplied = straight; the
//!    │    into the pixmap's own buffer)  │   buffer is moved in, see `canvas`)
//!    │                                   │  depth:  replaced by a colour ramp of 1/q
//!    │                                   │  masks:  tint layer per light, source-over
//!    ├── depth buffer ─────────────────► │  wireframe: edges split by the z-buffer
//!    ├── masks ────────────────────────► │  normals, lights, axes, bounds: strokes
//!    └── scene (geometry, camera) ─────► │  labels: the bitmap font (module `font`)
//!                                        ▼
//!                                  RGB8 image (8-bit, opaque)
//! ```
//!
//! Each overlay is an option of [`OverlaySettings`] (the scene's
//! `[overlay]` table, `--overlay` on the command line), all off by
//! default. The renderer never calls this module: a frame is rendered as
//! usual and overlays are drawn on a copy of its stored image afterwards,
//! so tiny-skia stays out of the pixel path and overlays cost nothing when
//! not asked for. Geometry is projected with the renderer's arithmetic
//! (module [`project`]); the wireframe and normals are depth-tested
//! against the frame's own z-buffer (module [`wire`]).
//!
//! Everything is deterministic: tiny-skia's float functions go through
//! libm, edges and arrows come in scene order, text is a bitmap font.
//!
//! What it does not do: change the frame, or draw into the renderer's
//! linear buffers (the output is the display's 8-bit image).

pub mod canvas;
mod composite;
mod gizmo;
pub mod project;
pub mod wire;

use image::RgbImage;
use tiny_skia::{BlendMode, IntSize, Pixmap};

pub use crate::scene::{Edges, HiddenLines, OverlaySettings, OVERLAY_NAMES};
pub use canvas::{Canvas, Rgba};
pub use composite::{composite_layers, layer_pixmap, normal_image};
pub use gizmo::{normal_length, scene_bounds, short, FACE_NORMAL, VERTEX_NORMAL};
pub use project::{Projected, Projector};
pub use wire::{wire_segments, DepthTest, Segment};

use crate::error::{Error, Result};
use crate::render::Frame;
use crate::scene::Scene;

/// Wireframe strokes.
pub const WIRE: Rgba = [255, 200, 50, 235];
/// Wireframe strokes over the depth visualisation.
pub const WIRE_ON_DEPTH: Rgba = [60, 230, 255, 235];
/// Hidden wireframe strokes (`hidden_lines = "dashed"`).
pub const WIRE_HIDDEN: Rgba = [255, 200, 50, 120];

/// Each light's colour in gizmos and mask tints, by its index.
#[must_use]
pub fn light_color(k: usize) -> Rgba {
    const C: [[u8; 3]; 8] = [
        [255, 92, 60],
        [70, 160, 255],
        [90, 220, 110],
        [255, 190, 40],
        [200, 110, 255],
        [40, 220, 220],
        [255, 110, 190],
        [200, 200, 200],
    ];
    let c = C[k % C.len()];
    [c[0], c[1], c[2], 255]
}

/// Each object's colour in bounding boxes, by its index.
#[must_use]
pub fn object_color(k: usize) -> Rgba {
    light_color(k + 3)
}

/// The label scale for an image `width` pixels wide: 2 from 640 on.
#[must_use]
pub fn text_scale(width: u32) -> u32 {
    if width >= 640 {
        2
    } else {
        1
    }
}

/// Draws the overlays `settings` asks for over `frame`, a render of
/// `scene` (the same scene: its camera and geometry place the overlays).
/// Returns the frame's stored image, as 8-bit RGB, with the overlays.
///
/// ```
/// use scanline::overlay::{draw, OverlaySettings};
/// let scene = scanline::Scene::default_scene();
/// let frame = scanline::render(&scene).unwrap();
/// let mut s = OverlaySettings::default();
/// s.enable_list("wireframe,lights").unwrap();
/// let img = draw(&scene, &frame, &s).unwrap();
/// assert_eq!((img.width(), img.height()), (frame.width, frame.height));
/// ```
pub fn draw(scene: &Scene, frame: &Frame, settings: &OverlaySettings) -> Result<RgbImage> {
    settings.validate()?;
    if (frame.width, frame.height) != (scene.image.width, scene.image.height) {
        return Err(Error::Internal(format!(
            "overlay: the frame is {}x{} but the scene {}x{}",
            frame.width, frame.height, scene.image.width, scene.image.height
        )));
    }
    let mut c = if settings.depth {
        Canvas::from_rgb(&depth_image(frame))?
    } else {
        Canvas::from_frame(frame)?
    };
    draw_on(&mut c, scene, frame, settings)?;
    Ok(c.into_rgb())
}

/// [`draw`] onto a canvas already holding the frame's image.
pub fn draw_on(c: &mut Canvas, scene: &Scene, frame: &Frame, s: &OverlaySettings) -> Result<()> {
    let proj = Projector::new(scene);
    let test = DepthTest {
        depth: &frame.depth,
        width: frame.width,
        height: frame.height,
    };
    if s.depth && s.labels {
        depth_legend(c, frame);
    }
    if s.masks {
        tint_masks(c, frame, s)?;
    }
    if s.bounds {
        gizmo::draw_bounds(c, scene, &proj, s);
    }
    if s.wireframe {
        let tested = (s.hidden_lines != HiddenLines::Show).then_some(&test);
        let segs = wire_segments(scene, &proj, tested, s.edges);
        let pt = |v: glam::DVec2| (v.x as f32, v.y as f32);
        let (vis, hid): (Vec<&Segment>, Vec<&Segment>) = segs.iter().partition(|g| g.visible);
        let w = s.line_width as f32;
        if s.hidden_lines == HiddenLines::Dashed {
            let hidden: Vec<_> = hid.iter().map(|g| (pt(g.a), pt(g.b))).collect();
            c.segments(&hidden, WIRE_HIDDEN, w, Some(3.0));
        }
        let visible: Vec<_> = vis.iter().map(|g| (pt(g.a), pt(g.b))).collect();
        // Amber over the shaded image, cyan over the depth ramp's warm hues.
        let colour = if s.depth { WIRE_ON_DEPTH } else { WIRE };
        c.segments(&visible, colour, w, None);
    }
    if s.normals || s.face_normals {
        gizmo::draw_normals(c, scene, &proj, &test, s);
    }
    if s.lights {
        gizmo::draw_lights(c, scene, &proj, s);
    }
    if s.axes {
        gizmo::draw_axes(c, scene, s);
    }
    Ok(())
}

/// The distance range (nearest, farthest) over the covered pixels.
#[must_use]
pub fn depth_range(frame: &Frame) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for &q in &frame.depth {
        if q > 0.0 {
            let d = 1.0 / f64::from(q);
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// The colour ramp of the depth visualisation at t in [0, 1] (0 near).
#[must_use]
pub fn ramp(t: f64) -> [u8; 3] {
    // Near: pale yellow, through orange and magenta, to deep blue far.
    const STOPS: [[f64; 3]; 5] = [
        [252.0, 246.0, 176.0],
        [250.0, 160.0, 60.0],
        [220.0, 60.0, 110.0],
        [110.0, 30.0, 140.0],
        [20.0, 16.0, 60.0],
    ];
    crate::ramp::between_stops(&STOPS, t)
}

/// The depth buffer as an image: distance mapped through [`ramp`] from
/// the nearest to the farthest covered pixel; the background black.
#[must_use]
pub fn depth_image(frame: &Frame) -> RgbImage {
    let mut img = RgbImage::new(frame.width, frame.height);
    let Some((lo, hi)) = depth_range(frame) else {
        return img;
    };
    let span = (hi - lo).max(1e-12);
    for (p, &q) in img.pixels_mut().zip(&frame.depth) {
        if q > 0.0 {
            p.0 = ramp((1.0 / f64::from(q) - lo) / span);
        }
    }
    img
}

fn depth_legend(c: &mut Canvas, frame: &Frame) {
    let Some((lo, hi)) = depth_range(frame) else {
        return;
    };
    let scale = text_scale(c.width());
    let (bw, bh) = (8 * scale, (c.height() / 3).max(20));
    let (x, y) = (
        c.width().saturating_sub(bw + 6 + 70 * scale) as i32,
        8 * scale as i32,
    );
    for k in 0..bh {
        let col = ramp(f64::from(k) / f64::from(bh.max(2) - 1));
        c.fill_rect(
            x as f32,
            (y + k as i32) as f32,
            bw as f32,
            1.0,
            [col[0], col[1], col[2], 255],
        );
    }
    c.stroke_rect(
        x as f32 - 0.5,
        y as f32 - 0.5,
        bw as f32 + 1.0,
        bh as f32 + 1.0,
        [230, 230, 230, 255],
        1.0,
    );
    let tx = x + bw as i32 + 4;
    c.label(
        tx,
        y,
        scale,
        &format!("near {}", short(lo)),
        [240, 240, 240],
    );
    c.label(
        tx,
        y + bh as i32 - 10 * scale as i32,
        scale,
        &format!("far {}", short(hi)),
        [240, 240, 240],
    );
}

/// Tints each shadow-casting light's unlit pixels with its colour: a
/// layer per light whose alpha is 0.5·(1 − mask) on covered pixels,
/// composited source-over by tiny-skia.
fn tint_masks(c: &mut Canvas, frame: &Frame, s: &OverlaySettings) -> Result<()> {
    let (w, h) = (frame.width, frame.height);
    let size = IntSize::from_wh(w, h).ok_or_else(|| Error::Internal("empty frame".into()))?;
    let scale = text_scale(w);
    for (row, m) in frame.masks.iter().enumerate() {
        let col = light_color(m.light);
        let mut data = vec![0u8; w as usize * h as usize * 4];
        for (i, (px, &v)) in data.chunks_exact_mut(4).zip(&m.mask).enumerate() {
            if frame.depth[i] <= 0.0 {
                continue;
            }
            let a = (0.5 * (1.0 - v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u32;
            // Premultiplied: every channel scaled by alpha, rounded.
            for k in 0..3 {
                px[k] = ((u32::from(col[k]) * a + 127) / 255) as u8;
            }
            px[3] = a as u8;
        }
        let layer = Pixmap::from_vec(data, size)
            .ok_or_else(|| Error::Internal("mask layer size".into()))?;
        c.draw_layer(&layer, 0, 0, BlendMode::SourceOver, 1.0);
        if s.labels {
            let y = 4 + row as i32 * 12 * scale as i32;
            c.fill_rect(4.0, y as f32, 8.0 * scale as f32, 8.0 * scale as f32, col);
            c.label(
                8 + 8 * scale as i32,
                y,
                scale,
                &format!("L{} shadow", m.light),
                [240, 240, 240],
            );
        }
    }
    Ok(())
}
