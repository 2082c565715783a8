//! The figure of a display's curves, for teaching: the monitor response,
//! the correction curve and the level staircase of the video lookup table,
//! drawn with the plotting kit (the parent module).
//!
//! ```text
//!  (a) monitor response            (b) video lookup table
//!  I ▲        levels ●  ╱          V ▲   ┌── correction V = M⁻¹(I/a)
//!    │ ····(V_k, I_k)●╱              │ ┌─┘  staircase: I → stored level
//!    │            ╱ ●                │┌┘    ╱ no correction (V = I)
//!    │ ······●╱                      ├┘  ╱
//!    └──────────────▶ V              └──────────────▶ I
//! ```
//!
//! Panel (a) plots the displayed intensity I = a·M(V) against the
//! normalised electron-gun voltage V, with the levels (V_k, I_k) marked and,
//! for up to 16 levels, dotted guides to both axes: the logarithmic spacing
//! of I_k shows on the intensity axis. Panel (b) plots the voltage against
//! the pixel's linear intensity: the correction curve V = M⁻¹(I/a), the
//! staircase the display stage actually applies (the level nearest in
//! intensity, then its stored value, read on the right-hand axis), and the
//! diagonal of no correction. Channels that differ (per-channel I_0, γ or
//! a) are drawn in red, green and blue; a grey display in one set of
//! colours. Markers are drawn for up to 32 levels, labelled I₀, I₁, … for
//! up to 8.
//!
//! What it does not do: write files (the caller saves the image), draw
//! (the kit does), or plot anything but a [`Display`].

use image::RgbImage;

use super::{steps, Aspect, Axes, Axis, Figure, Header, Legend, Line, Marker, Sample, Shape};
use crate::display::{Display, Gamma, Spacing, Transfer};
use crate::error::{Error, Location, Result};

/// The size of the figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FigureOptions {
    /// Width in pixels, [`FigureOptions::MIN_WIDTH`]..=8192. Default 1200.
    pub width: u32,
    /// Height in pixels, [`FigureOptions::MIN_HEIGHT`]..=8192. Default 720.
    pub height: u32,
}

impl FigureOptions {
    /// The smallest width that leaves room for both panels' labels.
    pub const MIN_WIDTH: u32 = 640;
    /// The smallest height.
    pub const MIN_HEIGHT: u32 = 340;
    /// The largest width or height.
    pub const MAX_SIZE: u32 = 8192;
}

impl Default for FigureOptions {
    fn default() -> Self {
        FigureOptions {
            width: 1200,
            height: 720,
        }
    }
}

/// Draws the figure of `display`'s curves and lookup table. Errors (as
/// [`Error::Input`] naming `width` or `height`) for a size outside the
/// limits of [`FigureOptions`].
pub fn lut_figure(display: &Display, options: &FigureOptions) -> Result<RgbImage> {
    let (w, h) = (options.width, options.height);
    for (name, v, min) in [
        ("width", w, FigureOptions::MIN_WIDTH),
        ("height", h, FigureOptions::MIN_HEIGHT),
    ] {
        if !(min..=FigureOptions::MAX_SIZE).contains(&v) {
            return Err(Error::input(
                Location::default().field(name),
                format!(
                    "the figure's {name} must be in {min}..={}, got {v}",
                    FigureOptions::MAX_SIZE
                ),
            ));
        }
    }
    let mut fig = Figure::new(w, h)?;
    let plot = LutPlot::new(display, &fig);
    let header = plot.header();
    let legend = plot.legend();
    let mut panels = plot.panels();
    let lay = fig.layout(&header, &mut panels, &legend, Aspect::Square);
    fig.draw(&lay, &panels, &legend, |f, k| {
        if k == 0 {
            plot.response(f, &panels[0]);
        } else {
            plot.table(f, &panels[1]);
        }
    });
    Ok(fig.into_rgb())
}

/// RGB colours of the curves.
mod ink {
    pub const GUIDE: [u8; 3] = [150, 150, 150];
    pub const RESPONSE: [u8; 3] = [31, 78, 156];
    pub const CORRECTION: [u8; 3] = [176, 58, 46];
    pub const STAIRCASE: [u8; 3] = [30, 123, 58];
    pub const IDENTITY: [u8; 3] = [120, 120, 120];
    pub const MARKER: [u8; 3] = [20, 20, 20];
    pub const LEGEND: [u8; 3] = [30, 30, 30];
    pub const CHANNELS: [[u8; 3]; 3] = [[200, 40, 40], [30, 140, 50], [40, 80, 200]];
}

/// One value, or three joined by " / " when the channels differ.
fn per_channel(v: [f64; 3]) -> String {
    use super::number;
    if v[0] == v[1] && v[1] == v[2] {
        number(v[0])
    } else {
        format!(
            "{} / {} / {} (R/G/B)",
            number(v[0]),
            number(v[1]),
            number(v[2])
        )
    }
}

/// Everything the two panels need, computed once.
struct LutPlot<'d> {
    d: &'d Display,
    /// The plain line width and the marker radius of the figure.
    lw: f32,
    marker_size: f32,
    grey: bool,
    count: usize,
    max_code: f64,
}

impl<'d> LutPlot<'d> {
    fn new(d: &'d Display, fig: &Figure) -> Self {
        let st = fig.style();
        LutPlot {
            d,
            lw: st.line_width(),
            marker_size: st.marker_size(),
            grey: d.lut().is_grey(),
            count: d.lut().len(),
            max_code: f64::from(d.lut().max_code()),
        }
    }

    /// The channels to draw and their colours (`None`: the curve's own).
    fn channels(&self) -> Vec<(usize, Option<[u8; 3]>)> {
        if self.grey {
            vec![(0, None)]
        } else {
            (0..3).map(|c| (c, Some(ink::CHANNELS[c]))).collect()
        }
    }

    /// Whether level markers are drawn (up to 32 levels).
    fn markers(&self) -> bool {
        self.count <= 32
    }

    fn line(&self, color: [u8; 3], width: f32, dash: Option<f32>) -> Line {
        Line { color, width, dash }
    }

    fn marker(&self, color: [u8; 3]) -> Marker {
        Marker {
            shape: Shape::Circle,
            color,
            size: self.marker_size,
        }
    }

    /// The intensity the monitor shows for level k's voltage.
    fn shown(&self, c: usize, k: usize) -> f64 {
        let v = self.d.lut().voltages(c)[k];
        self.d.settings().a[c] * self.d.transfer()[c].response(v)
    }

    /// The title and the parameters under it.
    fn header(&self) -> Header {
        let set = self.d.settings();
        let levels = self.d.levels();
        let mut parts = Vec::new();
        match levels[0].spacing() {
            Spacing::Linear => parts.push(format!("{} linear levels I_k = k/n", self.count)),
            Spacing::Logarithmic { .. } => {
                let i0 = [0, 1, 2].map(|c| levels[c].min());
                let r = [0, 1, 2].map(|c| levels[c].ratio().unwrap_or(1.0));
                parts.push(format!(
                    "{} logarithmic levels I_k = r^k\u{b7}I\u{2080}",
                    self.count
                ));
                parts.push(format!("I\u{2080} = {}", per_channel(i0)));
                parts.push(format!("r = {}", per_channel(r)));
            }
        }
        parts.push(match set.gamma {
            Gamma::Power(g) => format!("\u{3b3} = {}", per_channel(g)),
            _ => "sRGB curve".to_owned(),
        });
        parts.push(format!("a = {}", per_channel(set.a)));
        parts.push(format!("{}-bit stored values", set.bit_depth));
        Header {
            title: "The video lookup table: intensity levels and gamma correction".to_owned(),
            parts,
        }
    }

    /// The two panels' titles and axes.
    fn panels(&self) -> Vec<Axes> {
        let set = self.d.settings();
        let a_max = set.a.iter().fold(1.0f64, |m, &a| m.max(a));
        let (sym_a, sym_b) = match set.gamma {
            Gamma::Srgb => ("sRGB\u{207b}\u{b9}(V)", "sRGB(I/a)"),
            _ => ("V^\u{3b3}", "(I/a)^(1/\u{3b3})"),
        };
        let q = ((self.max_code + 1.0) / 4.0).round();
        let codes = vec![0.0, q, 2.0 * q, 3.0 * q, self.max_code];
        vec![
            Axes::new(
                &format!("(a) Monitor response  I = a\u{b7}{sym_a}"),
                Axis::linear(0.0, 1.0, "electron-gun voltage V (normalised)"),
                Axis::linear(0.0, a_max, "displayed intensity I").nice(),
            ),
            Axes::new(
                &format!("(b) Video lookup table  V = {sym_b}"),
                Axis::linear(0.0, 1.0, "pixel intensity value I (linear)"),
                Axis::linear(0.0, 1.0, "electron-gun voltage V"),
            )
            .with_y2(
                Axis::linear(
                    0.0,
                    self.max_code,
                    &format!("stored value ({}-bit)", set.bit_depth),
                )
                .with_ticks(codes),
            ),
        ]
    }

    /// Panel (a): displayed intensity against voltage.
    fn response(&self, f: &mut Figure, ax: &Axes) {
        let set = self.d.settings();
        let transfer = self.d.transfer();
        let lw = self.lw;
        let lut = self.d.lut();
        if self.grey && self.count <= 16 {
            // Dotted guides from each level to both axes.
            let guide = self.line(ink::GUIDE, lw * 0.5, Some(lw * 1.2));
            for k in 0..self.count {
                let (v, i) = (lut.voltages(0)[k], self.shown(0, k));
                f.line(ax, &[(0.0, i), (v, i), (v, 0.0)], guide);
            }
        }
        for (c, colour) in self.channels() {
            let (t, a) = (transfer[c], set.a[c]);
            let pts: Vec<(f64, f64)> = voltage_samples(t, a)
                .into_iter()
                .map(|v| (v, a * t.response(v)))
                .collect();
            f.line(
                ax,
                &pts,
                self.line(colour.unwrap_or(ink::RESPONSE), lw, None),
            );
        }
        if self.markers() {
            for (c, colour) in self.channels() {
                let pts: Vec<(f64, f64)> = (0..self.count)
                    .map(|k| (lut.voltages(c)[k], self.shown(c, k)))
                    .collect();
                f.markers(ax, &pts, self.marker(colour.unwrap_or(ink::MARKER)));
            }
        }
        if self.grey && self.count <= 8 {
            self.level_labels(f, ax);
        }
    }

    /// The levels' names I₀, I₁, … up and left of their markers (right of
    /// them where there is no room on the left).
    fn level_labels(&self, f: &mut Figure, ax: &Axes) {
        let st = f.style();
        let ch = st.ch();
        let a = ax.area;
        for k in 0..self.count {
            let p = (self.d.lut().voltages(0)[k], self.shown(0, k));
            let Some((px, py)) = ax.point(p) else {
                continue;
            };
            let label = format!("I{}", subscript(k));
            let mut x = px - st.text_width(&label) - ch * 0.4;
            if x < a.x + ch * 0.3 {
                x = px + ch * 0.5;
            }
            let y = (py - ch * 1.2).max(a.y + ch * 0.3);
            f.text(x.floor(), y.floor(), &label, super::ink::TEXT);
        }
    }

    /// Panel (b): voltage against pixel intensity, with the staircase.
    fn table(&self, f: &mut Figure, ax: &Axes) {
        let set = self.d.settings();
        let lw = self.lw;
        // No correction: the diagonal.
        let identity = self.line(ink::IDENTITY, lw * 0.6, Some(lw * 3.0));
        f.line(ax, &[(0.0, 0.0), (1.0, 1.0)], identity);
        let transfer = self.d.transfer();
        let lut = self.d.lut();
        let levels = self.d.levels();
        for (c, colour) in self.channels() {
            let (t, a) = (transfer[c], set.a[c]);
            // The staircase: the nearest level's stored value, under the
            // curve it follows; a level holds from the midpoint below it
            // to the one above.
            let values = levels[c].values();
            let codes: Vec<f64> = lut
                .codes(c)
                .iter()
                .map(|&v| f64::from(v) / self.max_code)
                .collect();
            let mut starts: Vec<(f64, f64)> = (0..values.len())
                .map(|k| {
                    let x = if k == 0 {
                        0.0
                    } else {
                        0.5 * (values[k - 1] + values[k])
                    };
                    (x, codes[k])
                })
                .collect();
            if let Some(&(_, last)) = starts.last() {
                starts.push((1.0, last));
            }
            let (stair_colour, stair_w) = match colour {
                Some(c) => (c, lw * 0.45),
                None => (ink::STAIRCASE, lw * 0.8),
            };
            f.line(ax, &steps(&starts), self.line(stair_colour, stair_w, None));
            // (I, V) for I in [0, 1]: sampled by voltage, cut at I = 1,
            // the flat part of a saturated monitor (a < 1) added.
            let mut pts: Vec<(f64, f64)> = voltage_samples(t, a)
                .into_iter()
                .map(|v| (a * t.response(v), v))
                .filter(|&(i, _)| i <= 1.0)
                .collect();
            pts.push((1.0, t.correction(1.0 / a)));
            let width = if self.grey { lw } else { lw * 0.9 };
            f.line(
                ax,
                &pts,
                self.line(colour.unwrap_or(ink::CORRECTION), width, None),
            );
            if self.markers() {
                let pts: Vec<(f64, f64)> = values.iter().copied().zip(codes).collect();
                f.markers(ax, &pts, self.marker(colour.unwrap_or(ink::MARKER)));
            }
        }
    }

    /// The legend under the panels.
    fn legend(&self) -> Legend {
        let set = self.d.settings();
        let grey = self.grey;
        let own = |c: [u8; 3]| if grey { c } else { ink::LEGEND };
        let solid = |c: [u8; 3]| Sample::Line(self.line(own(c), self.lw, None));
        let mut legend = Legend::default();
        legend.push(
            solid(ink::RESPONSE),
            match set.gamma {
                Gamma::Srgb => "(a) monitor response, sRGB".to_owned(),
                Gamma::Power(g) => format!("(a) monitor response, \u{3b3} = {}", per_channel(g)),
            },
        );
        legend.push(
            solid(ink::CORRECTION),
            if grey {
                "(b) correction curve"
            } else {
                "(b) correction curve (thick)"
            },
        );
        legend.push(
            solid(ink::STAIRCASE),
            if grey {
                "(b) lookup table: nearest level, stored value"
            } else {
                "(b) lookup table (thin)"
            },
        );
        legend.push(
            Sample::Line(self.line(ink::IDENTITY, self.lw, Some(self.lw * 3.0))),
            "(b) no correction, V = I",
        );
        if self.markers() {
            legend.push(
                Sample::Marker(self.marker(own(ink::MARKER))),
                format!("the {} levels k = 0..{}", self.count, self.count - 1),
            );
        }
        if !grey {
            for (c, name) in ["red", "green", "blue"].iter().enumerate() {
                let line = self.line(ink::CHANNELS[c], self.lw, None);
                legend.push(Sample::Line(line), format!("{name} channel"));
            }
        }
        legend
    }
}

/// k as subscript digits.
fn subscript(k: usize) -> String {
    k.to_string()
        .chars()
        .map(|d| char::from_u32(0x2080 + d.to_digit(10).unwrap_or(0)).unwrap_or(d))
        .collect()
}

/// Voltages to sample a curve at: uniform in V and uniform in the
/// intensity (through the correction), merged, so that both the response
/// and the correction curve are smooth where they are steep.
fn voltage_samples(t: Transfer, a: f64) -> Vec<f64> {
    const N: usize = 400;
    let mut v: Vec<f64> = (0..=N).map(|k| k as f64 / N as f64).collect();
    v.extend((0..=N).map(|k| t.correction(k as f64 / N as f64 / a)));
    // A few points very near 0, where 1/γ curves are steepest.
    v.extend((1..=8).map(|k| t.correction(libm::pow(10.0, -f64::from(k)) / a)));
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::display::DisplaySettings;

    #[test]
    fn names_and_values() {
        assert_eq!(per_channel([1.0; 3]), "1");
        assert_eq!(
            per_channel([0.01, 0.012, 0.02]),
            "0.01 / 0.012 / 0.02 (R/G/B)"
        );
        assert_eq!(subscript(12), "\u{2081}\u{2082}");
    }

    #[test]
    fn stored_value_ticks_are_quarters_ending_at_the_maximum() {
        for (bits, want) in [
            (8, vec![0.0, 64.0, 128.0, 192.0, 255.0]),
            (16, vec![0.0, 16384.0, 32768.0, 49152.0, 65535.0]),
        ] {
            let d = Display::new(&DisplaySettings {
                bit_depth: bits,
                ..DisplaySettings::default()
            })
            .unwrap();
            let fig = Figure::new(1200, 720).unwrap();
            let panels = LutPlot::new(&d, &fig).panels();
            assert_eq!(panels[1].y2.as_ref().unwrap().major_ticks(), want);
            assert!(panels[0].y2.is_none());
        }
    }

    #[test]
    fn the_intensity_axis_reaches_the_largest_a() {
        let d = Display::new(&DisplaySettings {
            a: [1.3, 1.0, 0.9],
            ..DisplaySettings::default()
        })
        .unwrap();
        let fig = Figure::new(1200, 720).unwrap();
        let panels = LutPlot::new(&d, &fig).panels();
        assert_eq!(panels[0].y.max, 1.5);
        assert_eq!(panels[1].y.max, 1.0);
    }

    #[test]
    fn figure_sizes() {
        let d = Display::default();
        let img = lut_figure(&d, &FigureOptions::default()).unwrap();
        assert_eq!(img.dimensions(), (1200, 720));
        // Not blank: text, axes and curves are drawn.
        let dark = img
            .pixels()
            .filter(|p| p.0.iter().all(|&c| c < 100))
            .count();
        assert!(dark > 2000, "{dark}");
        for (w, h) in [(640, 340), (8192, 340), (640, 4000)] {
            let opts = FigureOptions {
                width: w,
                height: h,
            };
            assert_eq!(lut_figure(&d, &opts).unwrap().dimensions(), (w, h));
        }
        for (w, h, field) in [
            (100, 620, "width"),
            (640, 339, "height"),
            (8193, 720, "width"),
        ] {
            let e = lut_figure(
                &d,
                &FigureOptions {
                    width: w,
                    height: h,
                },
            )
            .unwrap_err();
            assert!(
                e.to_string()
                    .starts_with(&format!("{field}: the figure's {field} must be in")),
                "{e}"
            );
        }
        let e = lut_figure(
            &d,
            &FigureOptions {
                width: 100,
                height: 620,
            },
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "width: the figure's width must be in 640..=8192, got 100"
        );
    }

    #[test]
    fn figures_are_deterministic() {
        let s = DisplaySettings {
            levels: Some(4),
            min_intensity: Some([0.125; 3]),
            gamma: Gamma::Power([2.2; 3]),
            ..DisplaySettings::default()
        };
        let d = Display::new(&s).unwrap();
        let a = lut_figure(&d, &FigureOptions::default()).unwrap();
        let b = lut_figure(&d, &FigureOptions::default()).unwrap();
        assert_eq!(a, b);
    }
}
