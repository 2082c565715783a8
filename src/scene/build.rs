//! Building scenes in code: defaults for the tables a scene file requires,
//! and short constructors and `with_*` setters for the common cases, so that
//! a scene is a few lines (see the crate's front page and
//! `examples/custom_scene.rs`).
//!
//! The defaults here are for code only: a scene *file* still has to give
//! `[image]` width and height and the camera's `eye`, `target` and `fov_y`
//! (module `parse`). What it does not do: check anything ([`Scene::validate`]
//! does, and `render` runs it).

use glam::DVec3;

use super::{
    Adaptive, Camera, ImageSettings, Light, Material, Object, Scene, Shape, Tessellation,
    DEFAULT_MAX_NORMAL_ERROR,
};

impl Default for ImageSettings {
    /// 640 × 480 on a black background.
    fn default() -> Self {
        ImageSettings {
            width: 640,
            height: 480,
            background: DVec3::ZERO,
        }
    }
}

impl Default for Camera {
    /// From (0, 0, 5) looking at the origin, +Y up, a 45° vertical field
    /// of view, near 0.1 and far 100 (the file format's defaults for those).
    fn default() -> Self {
        Camera::looking_at(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, 45.0)
    }
}

impl Camera {
    /// A camera at `eye` looking at `target` with a vertical field of view
    /// of `fov_y` degrees; +Y up, near 0.1, far 100.
    #[must_use]
    pub fn looking_at(eye: DVec3, target: DVec3, fov_y: f64) -> Self {
        Camera {
            eye,
            target,
            up: DVec3::Y,
            fov_y,
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Default for Scene {
    /// An empty scene: the default image and camera, no ambient light, no
    /// lights, materials or objects (it needs at least one object to
    /// render).
    fn default() -> Self {
        Scene {
            image: ImageSettings::default(),
            camera: Camera::default(),
            render: Default::default(),
            ambient: DVec3::ZERO,
            lights: Vec::new(),
            materials: Vec::new(),
            objects: Vec::new(),
            check: Default::default(),
            display: Default::default(),
            overlay: Default::default(),
        }
    }
}

impl Default for Material {
    /// [`Material::new`] named `"default"`: every coefficient 0.
    fn default() -> Self {
        Material::new("default")
    }
}

impl Material {
    /// With ambient coefficient k_a.
    #[must_use]
    pub fn with_ambient(mut self, ka: DVec3) -> Self {
        self.ka = ka;
        self
    }

    /// With diffuse coefficient k_d.
    #[must_use]
    pub fn with_diffuse(mut self, kd: DVec3) -> Self {
        self.kd = kd;
        self
    }

    /// With specular coefficient k_s and exponent s.
    #[must_use]
    pub fn with_specular(mut self, ks: DVec3, shininess: f64) -> Self {
        self.ks = ks;
        self.shininess = shininess;
        self
    }

    /// Transparent: transparency coefficient k_t and index of refraction η.
    #[must_use]
    pub fn with_transparency(mut self, kt: f64, ior: f64) -> Self {
        self.kt = kt;
        self.ior = ior;
        self
    }
}

impl Light {
    /// With intensity I_L per channel.
    #[must_use]
    pub fn with_intensity(mut self, intensity: DVec3) -> Self {
        self.intensity = intensity;
        self
    }

    /// With attenuation coefficients a0, a1, a2.
    #[must_use]
    pub fn with_attenuation(mut self, attenuation: [f64; 3]) -> Self {
        self.attenuation = attenuation;
        self
    }

    /// Casting shadows (with the default map size, filter and bias).
    #[must_use]
    pub fn with_shadows(mut self) -> Self {
        self.shadow.enabled = true;
        self
    }
}

impl Shape {
    /// The file format's key of the shape (`"sphere"`, `"mesh"`, …); an
    /// adaptive primitive is its surface's.
    #[must_use]
    pub fn key(&self) -> &'static str {
        match self {
            Shape::Mesh(_) => "mesh",
            Shape::Sphere { .. } => "sphere",
            Shape::Plane { .. } => "plane",
            Shape::Cube { .. } => "cube",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Torus { .. } => "torus",
            Shape::Adaptive(a) => a.surface.key(),
            Shape::Terrain { .. } => "terrain",
            Shape::Polygon { .. } => "polygon",
        }
    }

    /// A UV sphere of `radius` with the file format's default tessellation
    /// (64 segments, 32 rings).
    #[must_use]
    pub fn sphere(radius: f64) -> Self {
        Shape::Sphere {
            radius,
            segments: 64,
            rings: 32,
        }
    }

    /// A `width` × `depth` one-sided patch in the XZ plane, normal +Y.
    #[must_use]
    pub fn plane(width: f64, depth: f64) -> Self {
        Shape::Plane {
            size: [width, depth],
        }
    }

    /// A cube with edges of length `size`.
    #[must_use]
    pub fn cube(size: f64) -> Self {
        Shape::Cube {
            size: DVec3::splat(size),
        }
    }

    /// This primitive (a sphere, cylinder or torus: its counts are the
    /// starting grid) tessellated adaptively to at most `max_error` pixels,
    /// with the default `max_normal_error` (2°).
    #[must_use]
    pub fn adaptive(self, max_error: f64) -> Self {
        Shape::Adaptive(Adaptive {
            surface: Box::new(self),
            max_error,
            max_normal_error: DEFAULT_MAX_NORMAL_ERROR,
        })
    }

    /// How the shape is tessellated: [`Tessellation::Adaptive`] for
    /// [`Shape::Adaptive`], else [`Tessellation::Uniform`].
    #[must_use]
    pub fn tessellation(&self) -> Tessellation {
        match self {
            Shape::Adaptive(a) => Tessellation::Adaptive {
                max_error: a.max_error,
                max_normal_error: a.max_normal_error,
            },
            _ => Tessellation::Uniform,
        }
    }

    /// Whether the shape needs the `triangulate` feature (spade): an
    /// adaptive primitive, a terrain or a polygon.
    #[must_use]
    pub fn needs_triangulate(&self) -> bool {
        matches!(
            self,
            Shape::Adaptive(_) | Shape::Terrain { .. } | Shape::Polygon { .. }
        )
    }
}

impl Object {
    /// Moved by `translate`.
    #[must_use]
    pub fn at(mut self, translate: DVec3) -> Self {
        self.translate = translate;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_built_from_defaults_validates_once_it_has_an_object() {
        let mut s = Scene::default();
        assert!(s.validate().is_err(), "no object");
        s.materials
            .push(Material::default().with_diffuse(DVec3::ONE));
        s.objects
            .push(Object::new(Shape::sphere(1.0), 0).at(DVec3::X));
        s.lights.push(Light::point(DVec3::ONE).with_shadows());
        assert!(s.validate().is_ok(), "{:?}", s.validate());
        assert_eq!(s.objects[0].translate, DVec3::X);
        assert!(s.lights[0].shadow.enabled);
    }
}
