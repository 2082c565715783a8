//! Plots: a small plotting kit on the overlay canvas, and the figures
//! built with it (the video lookup table of `scanline lut`, module `lut`).
//!
//! ```text
//!  data (f64)  ── Axis: Scale::{Linear, Log}, range, ticks ──► fraction 0..1
//!     │                                  (module axis)
//!     ▼
//!  Axes: title, x, y, optional right-hand y2, plot area ──► pixels
//!     │  Figure::layout places header, panels, legend (module layout)
//!     ▼
//!  Figure: header, grid, line (clipped), markers (●■◆▲×), text,
//!     │    axes (frame, ticks, labels), legend (module figure)
//!     ▼
//!  overlay::Canvas (tiny-skia) ──► RgbImage (Canvas::into_rgb)
//! ```
//!
//! A figure is made in three steps: describe it (a [`Header`], panels as
//! [`Axes`] with their [`Axis`]es, a [`Legend`] of [`Sample`]s), let
//! [`Figure::layout`] find room for everything (each panel's margins come
//! from its tick labels and titles, so nothing overlaps), then draw:
//! [`Figure::draw`] runs grid, the caller's data and the axes per panel,
//! with the header and legend around them. An error-against-time scatter
//! plot, for example, is `Axes::new(title, Axis::fit(Scale::Log, &times,
//! "time").with_unit("ms"), Axis::fit(Scale::Log, &errors, "RMSE"))`,
//! [`Figure::markers`] in a few [`Shape`]s, and the frontier from
//! [`pareto_front`] drawn as [`steps`] with [`Figure::line`].
//!
//! Everything is deterministic: tick values are exact decimals, logarithms
//! go through libm, tiny-skia's float functions too (Cargo feature
//! `no-std-float`, no SIMD), and text is the crate's bitmap font on whole
//! pixels. The canvas is the overlay's ([`crate::overlay::Canvas`]); images
//! leave it through [`crate::overlay::Canvas::into_rgb`], nowhere else.
//!
//! What it does not do: write files (the caller saves the image),
//! antialiased or proportional text, or interactive plots.

mod axis;
mod figure;
mod layout;
mod lut;
mod series;

pub use axis::{number, pow10, superscript, Axis, Scale, Ticks};
pub use figure::{clip_polyline, ink, Figure};
pub use layout::{
    layout, Aspect, Axes, Entry, Header, Layout, Legend, Line, Margins, Marker, Placed, Rect,
    Sample, Shape, Style, TextLine,
};
pub use lut::{lut_figure, FigureOptions};
pub use series::{pareto_front, steps};
