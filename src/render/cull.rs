//! View-frustum culling of whole objects, before the vertex stage: an
//! object whose bounding box lies wholly outside one plane of the camera's
//! view volume (near, far, or a side of the image widened by two pixels)
//! has none of its vertices transformed and none of its triangles binned
//! by the camera's passes. Its triangles could not have covered a pixel
//! centre (each would be trivially rejected or clipped away, or cover no
//! pixel of the image), so the frame is the same bits.
//!
//! The light passes still draw it: a culled object casts shadows where a
//! light sees it.
//!
//! What it does not do: cull single triangles (the bin pass does), or
//! decide anything about lights.

use glam::{DMat4, DVec3, DVec4};

use super::prepare::Prepared;

/// Pixels the image's sides are widened by for the test.
const MARGIN_PX: f64 = 2.0;

/// The object-space bounding box of an object's vertices, or `None` for an
/// object without vertices.
pub(super) fn object_box(o: &Prepared) -> Option<(DVec3, DVec3)> {
    let first = *o.mesh.positions.first()?;
    Some(
        o.mesh
            .positions
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
    )
}

/// The eight corners of a box.
pub(super) fn corners((lo, hi): (DVec3, DVec3)) -> [DVec3; 8] {
    std::array::from_fn(|i| {
        DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// Whether object `o` lies wholly outside the view volume of `vp` (world
/// to clip: x, y in [−w, w] across the `width`×`height` image, w the
/// distance along the view axis in [near, far]). Conservative: an object
/// with a non-finite corner, or straddling every plane, is kept.
pub(super) fn outside_view(
    o: &Prepared,
    vp: &DMat4,
    (width, height): (u32, u32),
    (near, far): (f64, f64),
) -> bool {
    let Some(bounds) = object_box(o) else {
        // No vertices: nothing to transform either way.
        return false;
    };
    let mvp = *vp * o.model;
    let clip: [DVec4; 8] = corners(bounds).map(|c| mvp * c.extend(1.0));
    if clip.iter().any(|c| !c.is_finite()) {
        return false;
    }
    let gx = 1.0 + 2.0 * MARGIN_PX / f64::from(width.max(1));
    let gy = 1.0 + 2.0 * MARGIN_PX / f64::from(height.max(1));
    // One half-space per plane, "outside" strictly: every corner outside
    // the same plane puts their convex hull, and so every triangle of the
    // object, outside it.
    let planes: [&dyn Fn(&DVec4) -> bool; 6] = [
        &|c| c.w < near,
        &|c| c.w > far,
        &|c| c.x > gx * c.w,
        &|c| c.x < -gx * c.w,
        &|c| c.y > gy * c.w,
        &|c| c.y < -gy * c.w,
    ];
    planes.iter().any(|outside| clip.iter().all(outside))
}

/// Marks every object wholly outside the camera's view ([`outside_view`]).
pub(super) fn mark(objects: &mut [Prepared], vp: &DMat4, size: (u32, u32), depth: (f64, f64)) {
    for o in objects {
        o.culled = outside_view(o, vp, size, depth);
    }
}
