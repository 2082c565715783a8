//! scanline in the browser: the WebAssembly bindings of the playground
//! page (`web/site/`, built by `web/build.sh` into `target/web/`).
//!
//! The library is compiled for `wasm32-unknown-unknown` without its `cli`
//! feature and renders on one thread; the page gets the same bytes as the
//! native build (its `?scene=NAME` digest is checked against the golden
//! images by `web/tests/chromium.rs`).
//!
//! Modules: `session` (the state and every operation, plain Rust, tested
//! natively), `options` (the toggles), `pick` (the triangle under a
//! pixel), `explain` (what a click explains), `sha256` (the digest). This
//! file only converts between them and JavaScript: errors become a thrown
//! [`PageError`] with the one-line message and the editor line.
//!
//! What it does not do: touch the DOM, fetch anything, or time anything.

use wasm_bindgen::prelude::*;

pub mod explain;
pub mod options;
pub mod pick;
pub mod session;
pub mod sha256;

use session::{Failure, Session};

std::thread_local! {
    /// The message of the last panic (a bug: the module traps after it).
    static LAST_PANIC: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// An error for the page: the message `FILE:LINE:COLUMN: FIELD: message`
/// and, when it is in the edited scene, its line and column (0: none).
#[wasm_bindgen]
pub struct PageError {
    message: String,
    line: usize,
    column: usize,
}

#[wasm_bindgen]
impl PageError {
    /// The one-line message.
    #[wasm_bindgen(getter)]
    pub fn message(&self) -> String {
        self.message.clone()
    }

    /// The 1-based line in the edited scene; 0 if the error is elsewhere.
    #[wasm_bindgen(getter)]
    pub fn line(&self) -> usize {
        self.line
    }

    /// The 1-based column; 0 if unknown.
    #[wasm_bindgen(getter)]
    pub fn column(&self) -> usize {
        self.column
    }
}

impl From<Failure> for PageError {
    fn from(f: Failure) -> PageError {
        PageError {
            message: f.message,
            line: f.line.unwrap_or(0),
            column: f.column.unwrap_or(0),
        }
    }
}

/// The playground: a [`Session`] for JavaScript.
#[wasm_bindgen]
#[derive(Default)]
pub struct Playground {
    session: Session,
}

#[wasm_bindgen]
impl Playground {
    /// An empty playground.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Playground {
        std::panic::set_hook(Box::new(|info| {
            LAST_PANIC.with(|p| *p.borrow_mut() = info.to_string());
        }));
        Playground::default()
    }

    /// The message of the last panic (empty if none): a trap's cause.
    pub fn last_panic(&self) -> String {
        LAST_PANIC.with(|p| p.borrow().clone())
    }

    /// Adds a virtual file at its repository path
    /// (`examples/models/gem.obj`).
    pub fn add_file(&mut self, path: &str, text: &str) {
        self.session.add_file(path, text.as_bytes());
    }

    /// Sets a toggle: `shading`, `interpolation`, `levels`, `gamma`,
    /// `exposure`, `dither` (`scene` for the scene's value), `overlays`.
    pub fn set_option(&mut self, key: &str, value: &str) -> Result<(), PageError> {
        Ok(self.session.set_option(key, value)?)
    }

    /// Parses scene text `text` as `examples/scenes/NAME.toml` and renders it.
    pub fn render(&mut self, text: &str, name: &str) -> Result<(), PageError> {
        Ok(self.session.render(text, name)?)
    }

    /// The frame's width (0 before a render).
    pub fn width(&self) -> u32 {
        self.session.size().0
    }

    /// The frame's height (0 before a render).
    pub fn height(&self) -> u32 {
        self.session.size().1
    }

    /// The SHA-256 (hex) of the rendered RGBA8 pixels.
    pub fn digest(&self) -> String {
        self.session.digest()
    }

    /// The image shown (overlays drawn when on), RGBA8.
    pub fn shown(&self) -> Result<Vec<u8>, PageError> {
        Ok(self.session.shown()?)
    }

    /// Counters of the last render.
    pub fn stats(&self) -> String {
        self.session.stats()
    }

    /// Explains the fill of the triangle under pixel (x, y); the frame count.
    pub fn explain_triangle(&mut self, x: u32, y: u32) -> Result<usize, PageError> {
        Ok(self.session.explain_triangle(x, y)?)
    }

    /// Explains the shading at pixel (x, y); the frame count.
    pub fn explain_pixel(&mut self, x: u32, y: u32) -> Result<usize, PageError> {
        Ok(self.session.explain_pixel(x, y)?)
    }

    /// Explains the shadow look-up at pixel (x, y); the frame count.
    pub fn explain_shadow(&mut self, x: u32, y: u32) -> Result<usize, PageError> {
        Ok(self.session.explain_shadow(x, y)?)
    }

    /// Explanation frame `k` as RGBA8 (empty if there is none).
    pub fn frame_rgba(&self, k: usize) -> Vec<u8> {
        self.session
            .explain_frame(k)
            .map_or_else(Vec::new, |f| f.image.as_raw().clone())
    }

    /// Explanation frame `k`'s width.
    pub fn frame_width(&self, k: usize) -> u32 {
        self.session.explain_frame(k).map_or(0, |f| f.image.width())
    }

    /// Explanation frame `k`'s height.
    pub fn frame_height(&self, k: usize) -> u32 {
        self.session
            .explain_frame(k)
            .map_or(0, |f| f.image.height())
    }

    /// Explanation frame `k`'s title.
    pub fn frame_title(&self, k: usize) -> String {
        self.session
            .explain_frame(k)
            .map_or_else(String::new, |f| f.title.clone())
    }

    /// Explanation frame `k`'s text lines, joined by newlines.
    pub fn frame_text(&self, k: usize) -> String {
        self.session
            .explain_frame(k)
            .map_or_else(String::new, |f| f.text.join("\n"))
    }

    /// The lookup-table figure of the rendered scene's display,
    /// `width`×`height`, RGBA8.
    pub fn lut_plot(&self, width: u32, height: u32) -> Result<Vec<u8>, PageError> {
        Ok(self.session.lut_plot(width, height)?.2)
    }
}
