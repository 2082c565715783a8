//! Read-only views of what the last frame left in the renderer, for
//! `scanline explain` and tests: the supersampled frame's samples, and the
//! polygons clipping made, as the raster stage filled them.
//!
//! What it does not do: render, or change anything a frame depends on.

use crate::raster::Point;

use super::bin::chunks_of;
use super::fill::{Mode, Which};
use super::{Frame, Renderer};

/// A polygon that clipping made from one triangle, as the raster stage
/// filled it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClippedPolygon {
    /// The object, in scene order.
    pub object: usize,
    /// The triangle, in the order of the object's triangles.
    pub triangle: usize,
    /// Its vertices in order: the snapped screen position and 1/w.
    pub vertices: Vec<(Point, f64)>,
}

impl Renderer {
    /// The sample image (n·W × n·H) of the last frame rendered with
    /// `[render] supersample` n > 1, as it was before the samples were
    /// averaged; `None` at one sample a pixel or before the first frame.
    #[must_use]
    pub fn sample_frame(&self) -> Option<Frame> {
        self.samples.lock().ok().and_then(|g| g.clone())
    }

    /// The polygons that clipping made in the last frame's last camera
    /// pass (every object's, or in a scene with transparency the
    /// transparent objects', which are drawn last), in scene order: only
    /// those the binning kept (not culled, covering a band; objects wholly
    /// outside the view are not binned at all). Coordinates
    /// are on the sample image's grid.
    #[doc(hidden)]
    #[must_use]
    pub fn clipped_polygons(&self) -> Vec<ClippedPolygon> {
        let Ok(scratch) = self.scratch.lock() else {
            return Vec::new();
        };
        let which = if self.transparent {
            Which::Transparent
        } else {
            Which::All
        };
        let mut out = Vec::new();
        for (chunk, bins) in chunks_of(&self.objects, which, Mode::Color)
            .iter()
            .zip(&scratch.raster.bins)
        {
            let o = &self.objects[chunk.object];
            for (poly, tri) in &bins.clipped {
                let Some(triangle) =
                    (chunk.start..chunk.end).find(|&t| o.mesh.triangles[t] == *tri)
                else {
                    continue;
                };
                out.push(ClippedPolygon {
                    object: chunk.object,
                    triangle,
                    vertices: (0..poly.n).map(|k| (poly.pts[k], poly.q[k])).collect(),
                });
            }
        }
        out
    }
}
