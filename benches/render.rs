//! Frame-time benchmarks: `scanline` against itself and against `euc`.
//!
//! Every benchmark renders one 1920×1080 frame of a UV sphere of radius 1
//! seen from (0, 0, 4.83) looking at the origin (fov_y 45°, near 0.1, far
//! 100), so the sphere fills about half the image height (a disc about
//! 550 px across, ≈ 0.24 Mpx covered). Shading is Gouraud: the classic
//! model (ambient + Lambert + Blinn-Phong specular with the halfway vector
//! of a local viewer) is evaluated at each vertex, clamped to [0, 1] there,
//! and the colour is interpolated. Ambient light 0.1; material k_a 0.2,
//! k_d (0.8, 0.3, 0.2), k_s 0.5, shininess 32. Back faces are culled, depth
//! is tested, the background is black.
//!
//! Meshes: `sphere-1m` is `Shape::Sphere { segments: 1000, rings: 501 }`
//! (2·1000·500 = 1,000,000 triangles, 500,002 vertices); `sphere-10k` is
//! `segments: 100, rings: 51` (10,000 triangles, 5,002 vertices). About
//! half the triangles face the camera; at 1m most of them are smaller than
//! a pixel, so that case stresses per-triangle set-up and vertex work, the
//! 10k case stresses filling larger triangles.
//!
//! Lights: `directional` is one directional light travelling along
//! (−1, −1, −1), intensity 1. `two-point-lights` is two point lights at
//! (3, 3, 3) and (−3, 1, 2), intensity 1, attenuation
//! f(d) = min(1, 1/(1 + 0.05·d + 0.01·d²)).
//!
//! The benchmarks:
//!
//! - `scanline/<mesh>/<lights>`: `Renderer::render` on all cores
//!   (`threads = 0`). The scene is validated, tessellated and prepared once
//!   by `Renderer::new` outside the timed loop; each iteration is a full
//!   frame: vertex stage (transform, per-vertex lighting), allocating and
//!   clearing the colour (`[f32; 3]`) and depth buffers, rasterisation, and
//!   returning the `Frame`.
//! - `scanline/sphere-1m/directional/1-thread`: the same with
//!   `threads = 1`, for a like-for-like comparison with `euc` (single
//!   threaded) and to show the parallel speed-up.
//! - `euc/<mesh>/directional`: the same triangles — `scanline::scene::
//!   tessellate` of the same shape, converted to f32 — drawn by `euc` 0.5.3
//!   on one thread with `rasterizer::Triangles` (back-face culling enabled,
//!   depth strategy `IfLessWrite`) into a `Buffer2d<[f32; 3]>` colour buffer
//!   (the same pixel format as scanline's `Frame::color`) and a
//!   `Buffer2d<f32>` depth buffer, both cleared every iteration. The
//!   camera is the same look-at view and perspective projection (same fov,
//!   aspect, near, far). The vertex shader does the same work per vertex as
//!   scanline's vertex stage: model transform of the position, normal
//!   matrix and normalisation of the normal, view-projection, and the full
//!   lighting model (same formulas, same clamping, specular power by the
//!   same exact repeated squaring), in f32 (scanline shades in f64). The
//!   fragment shader only returns the interpolated colour.
//!
//!   Vertex indexing: euc 0.5.3 has no `IndexedVertices` and no
//!   post-transform vertex cache. Its vertex input is the flattened index
//!   list (`Pipeline::Vertex = u32`, three indices per triangle, the
//!   shader fetching position and normal by index, as in euc's own teapot
//!   example), so positions are not duplicated, but the vertex shader runs
//!   once per triangle *corner*: 3,000,000 invocations for `sphere-1m`
//!   (≈ 6 per unique vertex) where scanline lights each of the 500,002
//!   vertices once. That is how euc 0.5.3 draws indexed meshes; it is part
//!   of what is measured. euc also does no clipping (none is needed here:
//!   the sphere is entirely inside the view volume).
//!
//! - `euc/<mesh>/directional/prepass`: euc written the way a user who
//!   cares about speed writes it: inside the timed frame, a pre-pass
//!   transforms and lights each of the mesh's unique vertices once (the
//!   same vertex shader code), and the pipeline's vertex shader only
//!   fetches clip position and colour by index. Same picture (checked
//!   bit for bit against the per-corner pipeline). The README's ratios
//!   are against this one.
//!
//! Before timing, each `euc` case is rendered once and compared with
//! scanline's frame of the same scene: the covered pixel counts must agree
//! within 1% and the mean colour difference over pixels both cover must be
//! small, so both renderers demonstrably draw the same picture.
//!
//! Sampling: flat sampling mode (every sample runs the same number of
//! iterations — frames take tens to hundreds of milliseconds), 1 s warm-up,
//! 5 s measurement, 20 samples (10 for the slow `euc/sphere-1m`), so a full
//! `cargo bench --bench render` stays within a few minutes on two cores.
//! `cargo bench --bench render -- --test` runs each benchmark once.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, SamplingMode};
use euc::buffer::Buffer2d;
use euc::{rasterizer, Pipeline, Target};
use glam::{DVec3, Mat3, Mat4, Vec3, Vec4};
use scanline::scene::tessellate;
use scanline::{
    Camera, ImageSettings, Interpolation, Light, LightKind, Material, Object, RenderSettings,
    Renderer, Scene, Shading, Shape,
};

const WIDTH: u32 = 1920;
const HEIGHT: u32 = 1080;

/// A sphere mesh size: name and tessellation.
#[derive(Clone, Copy)]
struct Mesh {
    name: &'static str,
    segments: u32,
    rings: u32,
}

const SPHERE_1M: Mesh = Mesh {
    name: "sphere-1m",
    segments: 1000,
    rings: 501,
};
const SPHERE_10K: Mesh = Mesh {
    name: "sphere-10k",
    segments: 100,
    rings: 51,
};

/// The light set-ups.
#[derive(Clone, Copy)]
enum Lighting {
    Directional,
    TwoPointLights,
    /// The directional light casting shadows: one fitted orthographic pass.
    ShadowedDirectional,
    /// One point light at (3, 3, 3) casting shadows: six cube-face passes.
    ShadowedPoint,
}

impl Lighting {
    fn name(self) -> &'static str {
        match self {
            Lighting::Directional => "directional",
            Lighting::TwoPointLights => "two-point-lights",
            Lighting::ShadowedDirectional => "directional-shadows",
            Lighting::ShadowedPoint => "point-shadows",
        }
    }

    fn lights(self) -> Vec<Light> {
        match self {
            Lighting::Directional => vec![Light {
                kind: LightKind::Directional {
                    direction: DVec3::new(-1.0, -1.0, -1.0),
                },
                intensity: DVec3::ONE,
                attenuation: [1.0, 0.0, 0.0],
                shadow: Default::default(),
            }],
            Lighting::TwoPointLights => [DVec3::new(3.0, 3.0, 3.0), DVec3::new(-3.0, 1.0, 2.0)]
                .into_iter()
                .map(|position| Light {
                    kind: LightKind::Point { position },
                    intensity: DVec3::ONE,
                    attenuation: [1.0, 0.05, 0.01],
                    shadow: Default::default(),
                })
                .collect(),
            Lighting::ShadowedDirectional => {
                let mut l = Lighting::Directional.lights();
                l[0].shadow.enabled = true;
                l
            }
            Lighting::ShadowedPoint => {
                let mut l = Light::point(DVec3::new(3.0, 3.0, 3.0));
                l.shadow.enabled = true;
                vec![l]
            }
        }
    }
}

fn shape(mesh: Mesh) -> Shape {
    Shape::Sphere {
        radius: 1.0,
        segments: mesh.segments,
        rings: mesh.rings,
    }
}

/// The benchmark scene, built in code.
fn scene(mesh: Mesh, lighting: Lighting, threads: usize) -> Scene {
    let mut material = Material::new("bench");
    material.ka = DVec3::splat(0.2);
    material.kd = DVec3::new(0.8, 0.3, 0.2);
    material.ks = DVec3::splat(0.5);
    material.shininess = 32.0;
    Scene {
        image: ImageSettings {
            width: WIDTH,
            height: HEIGHT,
            background: DVec3::ZERO,
        },
        camera: Camera {
            eye: DVec3::new(0.0, 0.0, 4.83),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 45.0,
            near: 0.1,
            far: 100.0,
        },
        render: RenderSettings {
            shading: Shading::Gouraud,
            interpolation: Interpolation::Perspective,
            threads,
            medium_ior: 1.0,
            supersample: 1,
        },
        ambient: DVec3::splat(0.1),
        lights: lighting.lights(),
        materials: vec![material],
        objects: vec![Object::new(shape(mesh), 0)],
        check: Default::default(),
        display: Default::default(),
        overlay: Default::default(),
    }
}

fn v3(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// The right-handed look-at view matrix of the camera.
fn look_at(camera: &Camera) -> Mat4 {
    let (eye, target, up) = (v3(camera.eye), v3(camera.target), v3(camera.up));
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// The OpenGL-style perspective projection (clip z in [−w, w], w = −z_view)
/// with the camera's vertical fov, near and far planes.
fn perspective_gl(camera: &Camera, aspect: f32) -> Mat4 {
    let t = (camera.fov_y as f32).to_radians() * 0.5;
    let f = 1.0 / t.tan();
    let (n, fa) = (camera.near as f32, camera.far as f32);
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, (fa + n) / (n - fa), -1.0),
        Vec4::new(0.0, 0.0, 2.0 * fa * n / (n - fa), 0.0),
    )
}

/// A light as euc's vertex shader sees it.
#[derive(Clone, Copy)]
enum EucLight {
    Directional {
        to_light: Vec3,
        intensity: Vec3,
    },
    Point {
        position: Vec3,
        attenuation: [f32; 3],
        intensity: Vec3,
    },
}

/// The euc pipeline: per-vertex lighting in the vertex shader, the
/// interpolated colour out of the fragment shader.
struct EucGouraud {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    model: Mat4,
    normal_matrix: Mat3,
    view_proj: Mat4,
    eye: Vec3,
    lights: Vec<EucLight>,
    /// k_a·S_d·I_a.
    ambient: Vec3,
    /// k_d·S_d.
    diffuse: Vec3,
    /// k_s·S_s.
    specular: Vec3,
    shininess: f32,
}

/// x^s for x in [0, 1]: exact repeated squaring for integer s ≤ 64, as
/// scanline does.
#[inline(always)]
fn spec_pow(x: f32, s: f32) -> f32 {
    if s == 0.0 {
        return 1.0;
    }
    if x <= 0.0 {
        return 0.0;
    }
    if s <= 64.0 && s == s.trunc() {
        let mut n = s as u32;
        let mut base = x;
        let mut acc = 1.0;
        while n > 0 {
            if n & 1 == 1 {
                acc *= base;
            }
            base *= base;
            n >>= 1;
        }
        acc
    } else {
        x.powf(s)
    }
}

impl EucGouraud {
    fn new(scene: &Scene) -> Self {
        let object = &scene.objects[0];
        let material = &scene.materials[object.material];
        let mesh = tessellate(&object.shape);
        let model = object.model_matrix();
        let camera = &scene.camera;
        let aspect = scene.image.width as f32 / scene.image.height as f32;
        let view_proj = perspective_gl(camera, aspect) * look_at(camera);
        let lights = scene
            .lights
            .iter()
            .map(|l| match l.kind {
                LightKind::Directional { direction } => EucLight::Directional {
                    to_light: v3(-direction).normalize(),
                    intensity: v3(l.intensity),
                },
                LightKind::Point { position } => EucLight::Point {
                    position: v3(position),
                    attenuation: l.attenuation.map(|a| a as f32),
                    intensity: v3(l.intensity),
                },
                _ => unreachable!("the benchmark uses directional and point lights only"),
            })
            .collect();
        EucGouraud {
            positions: mesh.positions.iter().map(|&p| v3(p)).collect(),
            normals: mesh.normals.iter().map(|&n| v3(n)).collect(),
            model: model.as_mat4(),
            normal_matrix: glam::DMat3::from_mat4(model.inverse().transpose()).as_mat3(),
            view_proj,
            eye: v3(camera.eye),
            lights,
            ambient: v3(material.ambient() * scene.ambient),
            diffuse: v3(material.diffuse()),
            specular: v3(material.specular()),
            shininess: material.shininess as f32,
        }
    }

    /// The flattened index list: three vertex indices per triangle.
    fn indices(scene: &Scene) -> Vec<u32> {
        tessellate(&scene.objects[0].shape)
            .triangles
            .iter()
            .flatten()
            .copied()
            .collect()
    }

    /// ambient + Σ f(d)·I_L·[k_d·max(0, N·L) + k_s·max(0, N·H)^s], no
    /// specular where N·L ≤ 0; not clamped.
    #[inline(always)]
    fn illuminate(&self, p: Vec3, n: Vec3, v: Vec3) -> Vec3 {
        let mut i = self.ambient;
        for light in &self.lights {
            let (l, il) = match *light {
                EucLight::Directional {
                    to_light,
                    intensity,
                } => (to_light, intensity),
                EucLight::Point {
                    position,
                    attenuation: [a0, a1, a2],
                    intensity,
                } => {
                    let to = position - p;
                    let d = to.length();
                    if d == 0.0 || !d.is_finite() {
                        continue;
                    }
                    let denom = a0 + d * (a1 + d * a2);
                    let f = if denom <= 1.0 { 1.0 } else { 1.0 / denom };
                    (to / d, intensity * f)
                }
            };
            let ndotl = n.dot(l);
            if ndotl <= 0.0 {
                continue;
            }
            let mut term = self.diffuse * ndotl.min(1.0);
            if let Some(h) = (l + v).try_normalize() {
                term += self.specular * spec_pow(n.dot(h).clamp(0.0, 1.0), self.shininess);
            }
            i += il * term;
        }
        i
    }
}

impl Pipeline for EucGouraud {
    type Vertex = u32;
    type VsOut = (f32, f32, f32);
    type Pixel = [f32; 3];

    #[inline(always)]
    fn vert(&self, &index: &u32) -> ([f32; 4], Self::VsOut) {
        let i = index as usize;
        let p = self.model.transform_point3(self.positions[i]);
        let n = (self.normal_matrix * self.normals[i]).normalize_or_zero();
        let clip = self.view_proj * Vec4::from((p, 1.0));
        let v = (self.eye - p).try_normalize().unwrap_or(n);
        let c = self.illuminate(p, n, v).clamp(Vec3::ZERO, Vec3::ONE);
        (clip.to_array(), (c.x, c.y, c.z))
    }

    #[inline(always)]
    fn frag(&self, &(r, g, b): &Self::VsOut) -> [f32; 3] {
        [r, g, b]
    }
}

/// The tuned way to draw an indexed mesh with euc 0.5.3: a pre-pass inside
/// the timed frame transforms and lights each unique vertex once (as
/// scanline's vertex stage does), and the pipeline's vertex shader only
/// fetches the result by index.
struct EucPrepass {
    clip: Vec<[f32; 4]>,
    color: Vec<(f32, f32, f32)>,
}

impl EucPrepass {
    fn new() -> Self {
        EucPrepass {
            clip: Vec::new(),
            color: Vec::new(),
        }
    }

    /// Transforms and lights every vertex of `p` once.
    fn update(&mut self, p: &EucGouraud) {
        let n = p.positions.len();
        self.clip.resize(n, [0.0; 4]);
        self.color.resize(n, (0.0, 0.0, 0.0));
        for i in 0..n {
            let (clip, c) = p.vert(&(i as u32));
            self.clip[i] = clip;
            self.color[i] = c;
        }
    }
}

impl Pipeline for EucPrepass {
    type Vertex = u32;
    type VsOut = (f32, f32, f32);
    type Pixel = [f32; 3];

    #[inline(always)]
    fn vert(&self, &index: &u32) -> ([f32; 4], Self::VsOut) {
        let i = index as usize;
        (self.clip[i], self.color[i])
    }

    #[inline(always)]
    fn frag(&self, &(r, g, b): &Self::VsOut) -> [f32; 3] {
        [r, g, b]
    }
}

/// euc's frame: colour and depth buffers reused (cleared) every frame.
struct EucFrame {
    color: Buffer2d<[f32; 3]>,
    depth: Buffer2d<f32>,
}

impl EucFrame {
    fn new() -> Self {
        let size = [WIDTH as usize, HEIGHT as usize];
        EucFrame {
            color: Buffer2d::new(size, [0.0; 3]),
            depth: Buffer2d::new(size, 1.0),
        }
    }

    fn draw<P>(&mut self, pipeline: &P, indices: &[u32])
    where
        P: Pipeline<Vertex = u32, VsOut = (f32, f32, f32), Pixel = [f32; 3]>,
    {
        self.color.clear([0.0; 3]);
        self.depth.clear(1.0);
        pipeline.draw::<rasterizer::Triangles<_, rasterizer::BackfaceCullingEnabled>, _>(
            indices,
            &mut self.color,
            Some(&mut self.depth),
        );
    }
}

/// Renders the scene once with each renderer and checks that they draw the
/// same picture: coverage within 1%, mean colour difference small.
fn check_same_picture(name: &str, scene: &Scene, pipeline: &EucGouraud, indices: &[u32]) {
    let frame = Renderer::new(scene).expect("valid scene").render();
    let mut euc = EucFrame::new();
    euc.draw(pipeline, indices);
    let (mut ours, mut theirs, mut both, mut diff) = (0usize, 0usize, 0usize, 0.0f64);
    for ((c, &d), (ec, &ed)) in frame
        .color
        .iter()
        .zip(&frame.depth)
        .zip(euc.color.as_ref().iter().zip(euc.depth.as_ref()))
    {
        let (a, b) = (d > 0.0, ed < 1.0);
        ours += usize::from(a);
        theirs += usize::from(b);
        if a && b {
            both += 1;
            diff += c
                .iter()
                .zip(ec)
                .map(|(x, y)| f64::from((x - y).abs()))
                .sum::<f64>()
                / 3.0;
        }
    }
    let mean = diff / both.max(1) as f64;
    eprintln!("{name}: picture check: scanline covers {ours} px, euc {theirs} px; mean |colour difference| {mean:.2e}");
    assert!(
        ours > 0 && ours.abs_diff(theirs) * 100 <= ours,
        "coverage differs: scanline {ours} px, euc {theirs} px"
    );
    assert!(mean < 0.01, "mean colour difference {mean} too large");
}

fn configure(group: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
}

fn bench_scanline(c: &mut Criterion) {
    let mut group = c.benchmark_group("scanline");
    configure(&mut group);
    let cases = [
        (SPHERE_1M, Lighting::Directional, 0, ""),
        (SPHERE_1M, Lighting::TwoPointLights, 0, ""),
        (SPHERE_1M, Lighting::Directional, 1, "/1-thread"),
        (SPHERE_1M, Lighting::ShadowedDirectional, 0, ""),
        (SPHERE_1M, Lighting::ShadowedPoint, 0, ""),
        (SPHERE_10K, Lighting::Directional, 0, ""),
        (SPHERE_10K, Lighting::TwoPointLights, 0, ""),
    ];
    for (mesh, lighting, threads, suffix) in cases {
        let renderer = Renderer::new(&scene(mesh, lighting, threads)).expect("valid scene");
        // Frames reuse their buffers, as euc's do below.
        let mut frame = renderer.render();
        if matches!(
            lighting,
            Lighting::ShadowedDirectional | Lighting::ShadowedPoint
        ) {
            let s = &frame.stats;
            eprintln!(
                "{}/{}: vertex {:.1} ms, raster {:.1} ms, shadow passes and look-ups {:.1} ms",
                mesh.name,
                lighting.name(),
                s.vertex_ms,
                s.raster_ms,
                s.shadow_ms
            );
        }
        group.bench_function(format!("{}/{}{suffix}", mesh.name, lighting.name()), |b| {
            b.iter(|| {
                renderer.render_into(&mut frame);
                black_box(&frame.color);
            });
        });
    }
    group.finish();
}

fn bench_euc(c: &mut Criterion) {
    let mut group = c.benchmark_group("euc");
    configure(&mut group);
    for mesh in [SPHERE_1M, SPHERE_10K] {
        let scene = scene(mesh, Lighting::Directional, 1);
        let pipeline = EucGouraud::new(&scene);
        let indices = EucGouraud::indices(&scene);
        check_same_picture(mesh.name, &scene, &pipeline, &indices);
        let mut frame = EucFrame::new();
        group.sample_size(if mesh.segments >= 1000 { 10 } else { 20 });
        group.bench_function(
            format!("{}/{}", mesh.name, Lighting::Directional.name()),
            |b| {
                b.iter(|| {
                    frame.draw(&pipeline, black_box(&indices));
                    black_box(&frame.color);
                });
            },
        );
        // Tuned: each unique vertex transformed and lit once per frame.
        let mut lit = EucPrepass::new();
        lit.update(&pipeline);
        let mut check = EucFrame::new();
        check.draw(&lit, &indices);
        frame.draw(&pipeline, &indices);
        assert!(
            check.color.as_ref() == frame.color.as_ref(),
            "the pre-pass pipeline draws the per-corner pipeline's picture"
        );
        group.bench_function(
            format!("{}/{}/prepass", mesh.name, Lighting::Directional.name()),
            |b| {
                b.iter(|| {
                    lit.update(black_box(&pipeline));
                    frame.draw(&lit, black_box(&indices));
                    black_box(&frame.color);
                });
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench_scanline, bench_euc);
criterion_main!(benches);
