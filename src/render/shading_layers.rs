//! The shading layers (`Renderer::with_layers`): the raster stage once more
//! per term (ambient with the normals, then each light's diffuse and
//! specular), masked as the frame's own resolve masks them.
//!
//! What it does not do: compositing (module `overlay::layers`).

use glam::DVec3;

use crate::light::ShadingLight;
use crate::shade::ShadeContext;
use crate::transparency::{Composite, Fragment, Source, Walk};

use super::fill::{raster_stage, Mode, Pass, RasterBuffers, Sinks, Targets, Which};
use super::prepare::Prepared;
use super::vertex::{vertex_stage, Verts};
use super::{Frame, LightLayer, Renderer, ShadingLayers};

/// A layer pass's base colour, normals and term.
pub(super) type PassOut = (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<[f32; 3]>);

/// Which of a material's terms a layer pass keeps.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Part {
    Ambient,
    Diffuse,
    Specular,
}

impl Renderer {
    /// The shading split into layers: the raster stage once more in the
    /// shadow mode's split form (a base and one deferred term) per layer,
    /// with the materials cut down to that term: the ambient base and the
    /// normals first, then each light's diffuse and specular. The same
    /// triangles in the same order win the same depth tests, so every
    /// layer is of the surface the frame shows; the masks (and tints) are
    /// applied as the frame's own resolve applies them.
    pub(super) fn layer_pass(
        &self,
        frame: &Frame,
        glass: Option<(&Composite<'_>, &[Source])>,
    ) -> ShadingLayers {
        let (w, h) = (self.width, self.height);
        let npix = w as usize * h as usize;
        let which = if self.transparent {
            Which::Opaque
        } else {
            Which::All
        };
        let mut bins = RasterBuffers::default();
        let mut pass = |part: Part, light: Option<&ShadingLight>| -> PassOut {
            let objects: Vec<Prepared> = self
                .objects
                .iter()
                .map(|o| {
                    let mut o = o.clone();
                    o.normal_at = None;
                    let c = &mut o.coeffs;
                    if part != Part::Ambient {
                        c.ambient = DVec3::ZERO;
                    }
                    if part != Part::Diffuse {
                        c.diffuse = DVec3::ZERO;
                        c.has_diffuse = false;
                    }
                    if part != Part::Specular {
                        c.specular = DVec3::ZERO;
                        c.has_specular = false;
                    }
                    o
                })
                .collect();
            let ctx = ShadeContext::new(
                light.into_iter().cloned().collect(),
                self.ctx.eye,
                self.ctx.shading,
                light.map_or_else(Vec::new, |_| vec![Some(0)]),
                1,
            );
            let mut verts: Vec<Verts> = objects.iter().map(|_| Verts::default()).collect();
            for (o, v) in objects.iter().zip(verts.iter_mut()) {
                vertex_stage(
                    o,
                    ctx.vertex_attr_count(o.two_sided),
                    &self.vp,
                    &self.geo,
                    self.threads,
                    v,
                );
            }
            let mut base = vec![[0.0f32; 3]; npix];
            let mut depth = vec![0.0f32; npix];
            let mut normal = vec![[0.0f32; 3]; npix];
            let mut term = vec![[0.0f32; 3]; npix];
            raster_stage(
                &Pass {
                    objects: &objects,
                    verts: &verts,
                    ctx: &ctx,
                    geo: &self.geo,
                    threads: self.threads,
                    size: (w, h),
                    mode: Mode::Split,
                    which,
                    background: [0.0; 3],
                    tile_depth: false,
                    limits: None,
                },
                Targets {
                    color: &mut base,
                    depth: &mut depth,
                    normal: &mut normal,
                    terms: vec![&mut term],
                },
                Sinks::None,
                &mut bins,
            );
            (base, normal, term)
        };
        let (ambient, normal, _) = pass(Part::Ambient, None);
        let mut lights = Vec::new();
        for (k, light) in self.ctx.lights.iter().enumerate() {
            let mask = self.ctx.shadow_slot[k].and_then(|slot| frame.masks.get(slot));
            let shadowed = |mut t: Vec<[f32; 3]>| {
                if let Some(m) = mask {
                    for (i, v) in t.iter_mut().enumerate() {
                        let f = f64::from(m.mask[i]);
                        let tint = m.tint.get(i).copied().unwrap_or([1.0; 3]);
                        for (c, t) in v.iter_mut().zip(tint) {
                            *c = (f64::from(*c) * f * f64::from(t)) as f32;
                        }
                    }
                }
                t
            };
            let (_, _, diffuse) = pass(Part::Diffuse, Some(light));
            let (_, _, specular) = pass(Part::Specular, Some(light));
            lights.push(LightLayer {
                light: self.light_index[k],
                diffuse: shadowed(diffuse),
                specular: shadowed(specular),
            });
        }
        let background = frame
            .depth
            .iter()
            .map(|&d| if d > 0.0 { [0.0; 3] } else { self.background })
            .collect();
        let mut layers = ShadingLayers {
            background,
            ambient,
            lights,
            normal,
            transparent: vec![[0.0; 3]; npix],
        };
        if let Some((composite, sources)) = glass {
            see_through_glass(&mut layers, composite, sources);
        }
        layers
    }
}

/// The layers as seen through the transparent surfaces: each opaque layer
/// through the frame's own composite with the glass's reflected light
/// left out, and that light alone as the `transparent` layer. The
/// composite is linear, so they still add up to the colour.
fn see_through_glass(layers: &mut ShadingLayers, composite: &Composite<'_>, sources: &[Source]) {
    let nothing = |_: &Fragment| [0.0f32; 3];
    let walk = &mut Walk::default();
    composite.apply(sources, &mut layers.background, nothing, walk);
    composite.apply(sources, &mut layers.ambient, nothing, walk);
    for l in &mut layers.lights {
        composite.apply(sources, &mut l.diffuse, nothing, walk);
        composite.apply(sources, &mut l.specular, nothing, walk);
    }
    composite.apply(sources, &mut layers.transparent, |f| f.color, walk);
}
