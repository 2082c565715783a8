//! The playground's state and every operation the page asks for, in plain
//! Rust (the `wasm_bindgen` wrapper in `lib.rs` only converts types), so
//! that the native tests run exactly what the browser runs.
//!
//! A [`Session`] holds the virtual files (the example scenes and models,
//! inlined into the page: a page has no filesystem), the toggles
//! (module `options`), and the last rendered scene and frame. The scene's
//! text is parsed with `Scene::from_toml_str_with` against the virtual
//! files, labelled `examples/scenes/NAME.toml` so that errors read exactly
//! as the native command's (`examples/scenes/NAME.toml:LINE:COLUMN: FIELD:
//! message`) and `../models/x.obj` resolves as on disk.
//!
//! What it does not do: time anything (the page measures with
//! `performance.now()`), touch the DOM, or keep more than one frame.

use std::path::{Path, PathBuf};

use scanline::diff::Image;
use scanline::explain::{ExplainFrame, Explanation};
use scanline::plot::{lut_figure, FigureOptions};
use scanline::scene::MemoryFiles;
use scanline::{Display, Error, Frame, Scene};

use crate::options::Options;
use crate::sha256::sha256_hex;

/// The folder the example scenes are under (as in the repository).
pub const SCENES_DIR: &str = "examples/scenes";

/// An error as the page shows it: the one-line message and, when it is in
/// the scene text being edited, its line and column there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    /// `FILE:LINE:COLUMN: FIELD: message`, as `scanline::Error` displays.
    pub message: String,
    /// The 1-based line in the edited scene text, if the error is there.
    pub line: Option<usize>,
    /// The 1-based column on that line, if known.
    pub column: Option<usize>,
}

impl Failure {
    /// `e` located in the scene labelled `label` (other files' lines, such
    /// as an OBJ's, are not lines of the editor).
    fn of(e: &Error, label: &Path) -> Failure {
        let (line, column) = match e {
            Error::Input { location, .. } if location.path.as_deref() == Some(label) => {
                (location.line, location.column)
            }
            _ => (None, None),
        };
        Failure {
            message: e.to_string(),
            line,
            column,
        }
    }
}

/// A rendered scene.
struct Rendered {
    /// The scene as rendered (toggles applied).
    scene: Scene,
    /// Its frame.
    frame: Frame,
    /// Its file name, for explanations' titles.
    name: String,
}

/// The playground's state.
#[derive(Default)]
pub struct Session {
    files: MemoryFiles,
    options: Options,
    rendered: Option<Rendered>,
    explanation: Option<Explanation>,
}

/// RGB8 samples as RGBA8 (opaque).
fn rgba_of_rgb(rgb: &[u8]) -> Vec<u8> {
    rgb.chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect()
}

impl Session {
    /// An empty session: no files, no toggles, nothing rendered.
    #[must_use]
    pub fn new() -> Session {
        Session::default()
    }

    /// Adds a virtual file (a model, a material library, a CSV) at its
    /// repository path, such as `examples/models/gem.obj`.
    pub fn add_file(&mut self, path: &str, bytes: &[u8]) {
        self.files.insert(path, bytes);
    }

    /// Sets a toggle (see `Options::set`). The next render uses it.
    pub fn set_option(&mut self, key: &str, value: &str) -> Result<(), Failure> {
        self.options
            .set(key, value)
            .map_err(|e| Failure::of(&e, Path::new("")))
    }

    /// The label of scene `name`: `examples/scenes/NAME.toml`.
    #[must_use]
    pub fn label(name: &str) -> PathBuf {
        Path::new(SCENES_DIR).join(format!("{name}.toml"))
    }

    /// Parses `text` as scene `name`, applies the toggles and renders it.
    /// On success the frame replaces the previous one; on failure the
    /// previous frame stays.
    pub fn render(&mut self, text: &str, name: &str) -> Result<(), Failure> {
        let label = Session::label(name);
        let fail = |e: Error| Failure::of(&e, &label);
        let parsed =
            Scene::from_toml_str_with(text, Path::new(SCENES_DIR), Some(&label), &self.files)
                .map_err(fail)?;
        let scene = self.options.apply(&parsed).map_err(fail)?;
        let frame = scanline::render(&scene).map_err(fail)?;
        self.explanation = None;
        self.rendered = Some(Rendered {
            scene,
            frame,
            name: format!("{name}.toml"),
        });
        Ok(())
    }

    fn rendered(&self) -> Result<&Rendered, Failure> {
        self.rendered.as_ref().ok_or_else(|| Failure {
            message: "nothing rendered yet".into(),
            line: None,
            column: None,
        })
    }

    /// The frame's size, (0, 0) before the first render.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        self.rendered
            .as_ref()
            .map_or((0, 0), |r| (r.frame.width, r.frame.height))
    }

    /// The rendered pixels as stored (the display stage applied, a 16-bit
    /// display reduced to 8 bits as the golden comparison does), RGBA8,
    /// row-major: the bytes whose digest is [`Session::digest`].
    #[must_use]
    pub fn pixels(&self) -> Vec<u8> {
        self.rendered.as_ref().map_or_else(Vec::new, |r| {
            Image::from(&r.frame)
                .rgba8()
                .iter()
                .flatten()
                .copied()
                .collect()
        })
    }

    /// The SHA-256 (hex) of [`Session::pixels`]; empty before a render.
    #[must_use]
    pub fn digest(&self) -> String {
        if self.rendered.is_none() {
            return String::new();
        }
        sha256_hex(&self.pixels())
    }

    /// What the page shows: the pixels, with the scene's `[overlay]` and
    /// the overlay toggles drawn over them when any is on (RGBA8).
    pub fn shown(&self) -> Result<Vec<u8>, Failure> {
        let r = self.rendered()?;
        if !r.scene.overlay.any() {
            return Ok(self.pixels());
        }
        let img = scanline::overlay::draw(&r.scene, &r.frame, &r.scene.overlay)
            .map_err(|e| Failure::of(&e, Path::new("")))?;
        Ok(rgba_of_rgb(img.as_raw()))
    }

    /// A line of counters about the last render.
    #[must_use]
    pub fn stats(&self) -> String {
        self.rendered.as_ref().map_or_else(String::new, |r| {
            let s = &r.frame.stats;
            format!(
                "{}×{}, {} triangles, {} fragments, {} thread",
                r.frame.width, r.frame.height, s.triangles, s.fragments, s.threads
            )
        })
    }

    /// Explains the fill of the triangle under pixel (`x`, `y`); returns
    /// the number of frames.
    pub fn explain_triangle(&mut self, x: u32, y: u32) -> Result<usize, Failure> {
        let r = self.rendered()?;
        let ex = crate::explain::triangle(&r.scene, x, y, &r.name)
            .map_err(|e| Failure::of(&e, Path::new("")))?;
        Ok(self.keep(ex))
    }

    /// Explains the shading at pixel (`x`, `y`) (see `explain::pixel`);
    /// returns the number of frames.
    pub fn explain_pixel(&mut self, x: u32, y: u32) -> Result<usize, Failure> {
        let r = self.rendered()?;
        let ex = crate::explain::pixel(&r.scene, x, y, &r.name)
            .map_err(|e| Failure::of(&e, Path::new("")))?;
        Ok(self.keep(ex))
    }

    /// Explains the shadow look-up at pixel (`x`, `y`) (see
    /// `explain::shadow`); returns the number of frames.
    pub fn explain_shadow(&mut self, x: u32, y: u32) -> Result<usize, Failure> {
        let r = self.rendered()?;
        let ex = crate::explain::shadow(&r.scene, x, y, &r.name)
            .map_err(|e| Failure::of(&e, Path::new("")))?;
        Ok(self.keep(ex))
    }

    fn keep(&mut self, ex: Explanation) -> usize {
        let n = ex.frames.len();
        self.explanation = Some(ex);
        n
    }

    /// Frame `k` of the last explanation.
    #[must_use]
    pub fn explain_frame(&self, k: usize) -> Option<&ExplainFrame> {
        self.explanation.as_ref()?.frames.get(k)
    }

    /// The figure of the rendered scene's display curves and lookup table
    /// (`scanline lut`), `width`×`height`, as (width, height, RGBA8).
    pub fn lut_plot(&self, width: u32, height: u32) -> Result<(u32, u32, Vec<u8>), Failure> {
        let r = self.rendered()?;
        let none = Path::new("");
        let display = Display::new(&r.scene.display).map_err(|e| Failure::of(&e, none))?;
        let img = lut_figure(&display, &FigureOptions { width, height })
            .map_err(|e| Failure::of(&e, none))?;
        Ok((img.width(), img.height(), rgba_of_rgb(img.as_raw())))
    }
}
