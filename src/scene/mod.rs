//! The scene: plain data describing what to render.
//!
//! A [`Scene`] is built in code or read from a TOML file with
//! [`Scene::from_file`] / [`Scene::from_toml_str`] (module `parse`). OBJ
//! meshes are loaded when the scene is read (module `obj`), so a `Scene`
//! never refers to a file; primitives stay symbolic until the renderer
//! tessellates them (module `primitives`). All fields are public and
//! documented with their default; [`Scene::validate`] checks a scene made in
//! code against the same rules the file format enforces (module `rules`,
//! where each rule is written once for both).
//!
//! Colours and coefficients are linear RGB triples (`DVec3`), one value per
//! channel. The file may give a colour by its spectrum instead (a
//! wavelength, a line spectrum, a sampled curve); it is converted to
//! linear RGB when the scene is read (module [`spectrum`]).

mod build;
pub(crate) mod display_settings;
mod files;
mod mesh;
#[cfg(feature = "obj")]
mod obj;
pub(crate) mod overlay_settings;
mod parse;
pub mod primitives;
pub(crate) mod rules;
pub mod spectrum;
mod transform;

pub use display_settings::{DisplaySettings, Dither, Exposure, Gamma, BAYER_SIZES, DEFAULT_BAYER};
pub use files::{normalize, Disk, FileSource, MemoryFiles};
pub use mesh::Mesh;
#[cfg(feature = "obj")]
pub use obj::{load_obj, load_obj_from};
pub use overlay_settings::{Edges, HiddenLines, OverlaySettings, OVERLAY_NAMES};
pub use primitives::tessellate;
pub use primitives::PRIMITIVE_KEYS;

#[cfg(feature = "overlay")]
pub(crate) use parse::TABLE_KEYS;

use glam::DVec3;

/// A complete scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Output image size and background.
    pub image: ImageSettings,
    /// The camera.
    pub camera: Camera,
    /// How to render.
    pub render: RenderSettings,
    /// Ambient light intensity I_a per channel. Default 0.
    pub ambient: DVec3,
    /// Light sources, in file order. Default none.
    pub lights: Vec<Light>,
    /// Materials; objects refer to them by index. Default none.
    pub materials: Vec<Material>,
    /// The objects; at least one is required.
    pub objects: Vec<Object>,
    /// `[check]`: this scene's tolerances for `scanline check`. Default:
    /// none (the suite's).
    pub check: CheckSettings,
    /// `[display]`: how the linear image is shown and stored (intensity
    /// levels, gamma, exposure, dithering, bit depth). Default: the plain
    /// byte = round(255·I).
    pub display: DisplaySettings,
    /// `[overlay]`: what `scanline render` draws over the image: wireframe,
    /// normals, light gizmos, axes, bounding boxes, mask tints, depth
    /// (module `overlay`). Default: nothing. Not used by the renderer.
    pub overlay: OverlaySettings,
}

/// `[check]`: per-scene overrides of the tolerance `scanline check`
/// compares the scene's render with its golden image under (see
/// `scanline::golden::scene_tolerance`), and regions with their own
/// tolerances. Not used by the renderer.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CheckSettings {
    /// `max_delta`: a pixel fails when a channel differs by more than this
    /// many levels, 0..=65535. Default `None`: the suite's (0 unless the
    /// command line says otherwise).
    pub max_delta: Option<u16>,
    /// `fail_over`: the check fails when more than this many pixels fail.
    /// Default `None`: the suite's (0 unless the command line says
    /// otherwise), or no limit when this table sets `max_density` or a
    /// FLIP limit.
    pub fail_over: Option<u32>,
    /// `min_cluster`: a failing pixel counts only in an 8-connected cluster
    /// of at least this many failing pixels, ≥ 1. Default none.
    pub min_cluster: Option<u32>,
    /// `max_density`: fail when some `density_window`² window has more
    /// than this percentage (0..=100) of failing pixels. Default none.
    pub max_density: Option<f64>,
    /// `density_window`: that window's side in pixels, ≥ 1. Default 16.
    pub density_window: Option<u32>,
    /// `max_flip_mean`: fail when the mean FLIP error exceeds this (FLIP
    /// units, 0..=1). Default none.
    pub max_flip_mean: Option<f64>,
    /// `max_flip_p95`: fail when the 95th percentile of the FLIP error
    /// exceeds this (FLIP units, 0..=1). Default none.
    pub max_flip_p95: Option<f64>,
    /// `[[check.regions]]`, in file order (a later region wins where they
    /// overlap). Default none.
    pub regions: Vec<CheckRegion>,
}

/// One `[[check.regions]]` entry: an area of the image with its own
/// tolerance keys (those of `[check]` but `regions`), each overriding the
/// scene's inside it, or ignored.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckRegion {
    /// `rect = [x, y, w, h]` (pixels from the top left) or
    /// `mask = "file.png"` (relative to the scene file; read with the
    /// scene, like meshes, so the scene refers to no file).
    pub area: crate::diff::Area,
    /// `ignore = true`: its pixels are not compared (and not painted over
    /// in the report). Default false.
    pub ignore: bool,
    /// The tolerance keys it sets (its `regions` is empty).
    pub tolerances: CheckSettings,
}

/// `[image]`: the output image.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageSettings {
    /// Width in pixels, 1..=16384. Required.
    pub width: u32,
    /// Height in pixels, 1..=16384. Required.
    pub height: u32,
    /// Background colour (linear RGB). Default 0 (black).
    pub background: DVec3,
}

/// `[camera]`: a perspective camera looking from `eye` to `target`.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// Eye position (world space). Required.
    pub eye: DVec3,
    /// The point looked at. Required; must differ from `eye`.
    pub target: DVec3,
    /// The up direction. Default +Y; not zero nor parallel to the view.
    pub up: DVec3,
    /// Vertical field of view in degrees, in (0, 180). Required.
    pub fov_y: f64,
    /// Near clipping distance, > 0. Default 0.1.
    pub near: f64,
    /// Far clipping distance, > near. Default 100.
    pub far: f64,
}

/// Where the illumination model is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shading {
    /// Once per polygon, with its geometric normal, at its centroid.
    Flat,
    /// At each vertex, intensities interpolated across the polygon. Default.
    #[default]
    Gouraud,
    /// Normals interpolated, the model evaluated at every pixel.
    Phong,
}

/// How attributes are interpolated across a polygon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Perspective-correct (attribute/w interpolated, divided by 1/w). Default.
    #[default]
    Perspective,
    /// The classic screen-linear incremental interpolation, for teaching.
    Screen,
}

/// `[render]`: how to render.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    /// Shading method. Default Gouraud.
    pub shading: Shading,
    /// Attribute interpolation. Default perspective-correct.
    pub interpolation: Interpolation,
    /// Worker threads, 0 = all cores. Default 0. The output is identical
    /// for every value.
    pub threads: usize,
    /// Index of refraction η of the medium surrounding every object
    /// (`medium_ior`), > 0. Default 1 (vacuum, and near enough air). A
    /// transparent material with `ior` equal to it does not refract.
    pub medium_ior: f64,
    /// Anti-aliasing by supersampling (`supersample`): n × n samples a
    /// pixel on an ordered grid, at ((i + ½)/n, (j + ½)/n) of the pixel, in
    /// 1..=16, and at most [`MAX_SAMPLES`] samples a frame for n > 1.
    /// Default 1: one sample at the pixel centre.
    pub supersample: u32,
}

/// The most samples a supersampled frame may have (n² · width · height for
/// n > 1): 2²⁶, e.g. 4 × 4 samples of a 1920 × 1080 image (33 million) but
/// not of a 3840 × 2160 one.
pub const MAX_SAMPLES: u64 = 1 << 26;

/// The largest supersampling factor n (n × n samples a pixel).
pub const MAX_SUPERSAMPLE: u32 = 16;

impl Default for RenderSettings {
    /// Gouraud, perspective-correct, all cores, `medium_ior` 1, one sample a
    /// pixel.
    fn default() -> Self {
        RenderSettings {
            shading: Shading::default(),
            interpolation: Interpolation::default(),
            threads: 0,
            medium_ior: 1.0,
            supersample: 1,
        }
    }
}

/// A light source.
#[derive(Debug, Clone, PartialEq)]
pub struct Light {
    /// What kind of light and where.
    pub kind: LightKind,
    /// Intensity I_L per channel. Default 1. An area light's emitters each
    /// get I_L / (nx·ny).
    pub intensity: DVec3,
    /// Attenuation coefficients a0, a1, a2 of
    /// f(d) = min(1, 1/(a0 + a1·d + a2·d²)). Default [1, 0, 0]. All ≥ 0,
    /// not all 0. Ignored by directional lights (f = 1).
    pub attenuation: [f64; 3],
    /// Shadow casting. Default: none.
    pub shadow: Shadow,
}

impl Light {
    /// A white point light at `position`, unattenuated, casting no shadow.
    #[must_use]
    pub fn point(position: DVec3) -> Self {
        Light {
            kind: LightKind::Point { position },
            intensity: DVec3::ONE,
            attenuation: [1.0, 0.0, 0.0],
            shadow: Shadow::default(),
        }
    }

    /// A white directional light travelling along `direction`.
    #[must_use]
    pub fn directional(direction: DVec3) -> Self {
        Light {
            kind: LightKind::Directional { direction },
            ..Light::point(DVec3::ZERO)
        }
    }
}

/// How a light casts shadows (module `shadow_map`).
#[derive(Debug, Clone, PartialEq)]
pub struct Shadow {
    /// Whether the light casts shadows (`shadows`). Default false: no
    /// light pass and no mask memory.
    pub enabled: bool,
    /// Shadow-map resolution per view (`shadow_map`), texels per side,
    /// 16..=8192 (a view is held in memory at 4 bytes a texel).
    /// Default `None`: 2·max(width, height) clamped to 1024..=8192.
    pub map_size: Option<u32>,
    /// Percentage-closer filtering kernel radius (`pcf`): (2r+1)² depth
    /// comparisons per look-up. Default 0 (one comparison).
    pub pcf: u32,
    /// Depth bias (`shadow_bias = [constant, slope]`) in shadow-map texels:
    /// constant + slope·(pcf + 1)·tan θ, θ the angle between the normal and
    /// the light. Default [1, 1].
    pub bias: [f64; 2],
}

impl Default for Shadow {
    fn default() -> Self {
        Shadow {
            enabled: false,
            map_size: None,
            pcf: 0,
            bias: [1.0, 1.0],
        }
    }
}

/// The kinds of light source.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum LightKind {
    /// A point source at a position.
    Point {
        /// World-space position.
        position: DVec3,
    },
    /// A source at infinity; `direction` is the way the light travels.
    Directional {
        /// Direction of travel (need not be unit; not zero).
        direction: DVec3,
    },
    /// A spot light (Warn's model): a point source aimed along `direction`,
    /// intensity scaled by max(0, −L·D)^falloff inside the cone
    /// (−L·D ≥ cos cone), 0 outside.
    Spot {
        /// World-space position.
        position: DVec3,
        /// The axis the light points along (not zero).
        direction: DVec3,
        /// The cone's half-angle θ_c in degrees, in (0, 90].
        cone: f64,
        /// The exponent p, ≥ 0. Default 1.
        falloff: f64,
    },
    /// A distributed source: an nx × ny grid of point emitters at the cell
    /// centres of a rectangle (edges `u`, `v`, emitting only to the side
    /// u × v faces) or of a segment (`u` only, ny = 1).
    Area {
        /// Centre of the rectangle or segment.
        position: DVec3,
        /// First edge (full length), not zero.
        u: DVec3,
        /// Second edge (full length) for a rectangle; `None` for a segment.
        v: Option<DVec3>,
        /// Emitters along `u` and along `v`, each ≥ 1.
        samples: [u32; 2],
    },
}

impl LightKind {
    /// The point emitters of an area light, or the light itself: position
    /// and (for a rectangle) the unit normal of the side it emits to.
    /// Fixed, deterministic pattern: cell centres.
    #[must_use]
    pub fn area_emitters(
        position: DVec3,
        u: DVec3,
        v: Option<DVec3>,
        samples: [u32; 2],
    ) -> Vec<DVec3> {
        let (nx, ny) = (
            samples[0].max(1),
            if v.is_some() { samples[1].max(1) } else { 1 },
        );
        let v = v.unwrap_or(DVec3::ZERO);
        let mut out = Vec::with_capacity((nx * ny) as usize);
        for j in 0..ny {
            for i in 0..nx {
                let a = (f64::from(i) + 0.5) / f64::from(nx) - 0.5;
                let b = (f64::from(j) + 0.5) / f64::from(ny) - 0.5;
                out.push(position + u * a + v * b);
            }
        }
        out
    }
}

/// A material of the classic model, in RGB-coefficient form.
///
/// The colour-vector form of the reference (diffuse colour S_d, specular
/// colour S_s) is kept as two colours that multiply the coefficients:
/// the effective ambient and diffuse coefficients are `ka·diffuse_color` and
/// `kd·diffuse_color`, the specular one `ks·specular_color`. Both colours
/// default to white, which is the plain RGB-coefficient form.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// The material's name (its key under `[materials]`).
    pub name: String,
    /// Ambient reflection coefficient k_a. Default 0.
    pub ka: DVec3,
    /// Diffuse reflection coefficient k_d. Default 0.
    pub kd: DVec3,
    /// Specular reflection coefficient k_s. Default 0.
    pub ks: DVec3,
    /// Specular exponent s, ≥ 0. Default 1.
    pub shininess: f64,
    /// Diffuse colour S_d. Default white.
    pub diffuse_color: DVec3,
    /// Specular colour S_s. Default white.
    pub specular_color: DVec3,
    /// Transparency coefficient k_t (`kt`), in [0, 1]: 0 opaque, near 1
    /// highly transparent. A surface shows
    /// I = (1 − k_t)·I_reflect + k_t·I_trans, I_trans being what lies
    /// behind it (module `transparency`). Default 0. MTL: `d` (dissolve,
    /// k_t = 1 − d) or `Tr` (k_t = Tr).
    pub kt: f64,
    /// Index of refraction η of the material (`ior`), > 0: the refracting
    /// side of Snell's law against `[render] medium_ior`. Used only where
    /// k_t > 0. Default 1. MTL: `Ni`.
    pub ior: f64,
    /// Thin-shell thickness (`thickness`), ≥ 0 world units: the surface
    /// stands for a parallel-sided shell this thick, so a ray through it is
    /// shifted sideways and leaves in its original direction. Default
    /// `None`: the refracted ray runs on to the surface behind. Used only
    /// where k_t > 0.
    pub thickness: Option<f64>,
}

impl Material {
    /// A material with every coefficient 0 and shininess 1.
    #[must_use]
    pub fn new(name: impl Into<String>) -> Self {
        Material {
            name: name.into(),
            ka: DVec3::ZERO,
            kd: DVec3::ZERO,
            ks: DVec3::ZERO,
            shininess: 1.0,
            diffuse_color: DVec3::ONE,
            specular_color: DVec3::ONE,
            kt: 0.0,
            ior: 1.0,
            thickness: None,
        }
    }

    /// Whether the material lets light through (k_t > 0): its surfaces are
    /// blended over what lies behind them instead of hiding it.
    #[must_use]
    pub fn is_transparent(&self) -> bool {
        self.kt > 0.0
    }

    /// Effective ambient coefficient `ka · S_d`.
    #[must_use]
    pub fn ambient(&self) -> DVec3 {
        self.ka * self.diffuse_color
    }

    /// Effective diffuse coefficient `kd · S_d`.
    #[must_use]
    pub fn diffuse(&self) -> DVec3 {
        self.kd * self.diffuse_color
    }

    /// Effective specular coefficient `ks · S_s`.
    #[must_use]
    pub fn specular(&self) -> DVec3 {
        self.ks * self.specular_color
    }
}

/// The geometry of an object, in object space.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Shape {
    /// A triangle mesh (from an OBJ file, or built in code).
    Mesh(std::sync::Arc<Mesh>),
    /// A UV sphere centred at the origin.
    Sphere {
        /// Radius, > 0.
        radius: f64,
        /// Segments around the Y axis, ≥ 3. Default 64.
        segments: u32,
        /// Rings from pole to pole, ≥ 2. Default 32.
        rings: u32,
    },
    /// A one-sided square patch in the XZ plane, normal +Y, centred at the
    /// origin.
    Plane {
        /// Full X and Z extent, each > 0.
        size: [f64; 2],
    },
    /// An axis-aligned box centred at the origin with flat faces.
    Cube {
        /// Full X, Y and Z extent, each > 0.
        size: DVec3,
    },
    /// A cylinder along Y centred at the origin, with flat caps.
    Cylinder {
        /// Radius, > 0.
        radius: f64,
        /// Full height, > 0.
        height: f64,
        /// Segments around the axis, ≥ 3. Default 64.
        segments: u32,
    },
    /// A torus around the Y axis, centred at the origin.
    Torus {
        /// Distance from the centre to the tube's centre, > 0.
        major_radius: f64,
        /// Radius of the tube, > 0.
        minor_radius: f64,
        /// Segments around the Y axis, ≥ 3. Default 64.
        segments: u32,
        /// Segments around the tube, ≥ 3. Default 32.
        rings: u32,
    },
    /// A sphere, cylinder or torus tessellated adaptively for the scene's
    /// camera (module `tessellate`, feature `triangulate`): its
    /// `segments`/`rings` are the starting grid, refined where the flat
    /// triangles are farther than `max_error` pixels from the true surface
    /// or their interpolated normals turn more than `max_normal_error`
    /// degrees from the true ones. The file format's
    /// `tessellation = "adaptive"`.
    Adaptive(Adaptive),
    /// A height field through scattered samples: the Delaunay triangulation
    /// of the points in the X–Z plane, each vertex at its sample, with
    /// angle-weighted normals (feature `triangulate`). Front face +Y.
    Terrain {
        /// The samples, at least 3, finite, no two with the same (x, z),
        /// not all on one line in X–Z.
        points: Vec<DVec3>,
    },
    /// A planar polygon with holes, triangulated by constrained Delaunay
    /// triangulation (feature `triangulate`); its front is the side from
    /// which `outer` runs counter-clockwise.
    Polygon {
        /// The outer boundary, at least 3 points, planar within 10⁻⁶ of
        /// the polygon's size, not self-intersecting.
        outer: Vec<DVec3>,
        /// Holes, each at least 3 points in the plane of `outer`, strictly
        /// inside it, not touching each other (either orientation).
        holes: Vec<Vec<DVec3>>,
        /// `extrude`: a prism this tall (> 0) along the front normal, with
        /// side walls. Default `None`: the flat polygon, one-sided.
        extrude: Option<f64>,
    },
}

/// An adaptively tessellated primitive ([`Shape::Adaptive`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Adaptive {
    /// The primitive: a [`Shape::Sphere`], [`Shape::Cylinder`] or
    /// [`Shape::Torus`], its counts the starting grid (the file format's
    /// default for adaptive is 8 segments × 4 rings).
    pub surface: Box<Shape>,
    /// `max_error`, > 0: the largest error of a triangle, in pixels of the
    /// rendered image. Default 0.5.
    pub max_error: f64,
    /// `max_normal_error`, in (0, 90) degrees: the normal angle that
    /// counts as `max_error`. Default 2.
    pub max_normal_error: f64,
}

/// How a primitive is cut into triangles (the file format's
/// `tessellation` key), as [`Shape::tessellation`] reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tessellation {
    /// The regular grid of `segments` × `rings` (the default).
    Uniform,
    /// Refined for the scene's camera ([`Shape::Adaptive`]).
    Adaptive {
        /// Largest error in pixels.
        max_error: f64,
        /// The normal angle, in degrees, that counts as `max_error`.
        max_normal_error: f64,
    },
}

/// Default `max_error` of an adaptive tessellation, in pixels.
pub const DEFAULT_MAX_ERROR: f64 = 0.5;
/// Default `max_normal_error` of an adaptive tessellation, in degrees.
pub const DEFAULT_MAX_NORMAL_ERROR: f64 = 2.0;

/// An object: a shape, a material and a placement.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// The geometry.
    pub shape: Shape,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// Translation. Default 0.
    pub translate: DVec3,
    /// Rotation in degrees about X, then Y, then Z. Default 0.
    pub rotate: DVec3,
    /// Scale per axis (non-zero). Default 1.
    pub scale: DVec3,
    /// Draw back faces too (their normals flipped). Default false.
    pub two_sided: bool,
}

impl Object {
    /// An object at the origin, unrotated, unscaled, one-sided.
    #[must_use]
    pub fn new(shape: Shape, material: usize) -> Self {
        Object {
            shape,
            material,
            translate: DVec3::ZERO,
            rotate: DVec3::ZERO,
            scale: DVec3::ONE,
            two_sided: false,
        }
    }

    /// The object-to-world matrix: scale, then rotate about X, Y, Z, then
    /// translate.
    #[must_use]
    pub fn model_matrix(&self) -> glam::DMat4 {
        transform::model_matrix(self.translate, self.rotate, self.scale)
    }
}

/// The largest accepted image width or height.
pub const MAX_IMAGE_SIZE: u32 = 16384;

/// The text of the built-in default scene (`examples/scenes/default.toml`).
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../examples/scenes/default.toml");

impl Scene {
    /// The built-in default scene: a few lit primitives on a plane.
    #[must_use]
    pub fn default_scene() -> Scene {
        match Scene::from_toml_str(
            DEFAULT_SCENE_TOML,
            std::path::Path::new("."),
            Some(std::path::Path::new("<default scene>")),
        ) {
            Ok(s) => s,
            // Covered by a unit test: the built-in scene always parses.
            Err(e) => panic!("the built-in default scene is invalid: {e}"),
        }
    }
}
