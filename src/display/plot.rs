//! The figure of a display's curves, for teaching: the monitor response,
//! the correction curve and the level staircase of the video lookup table,
//! drawn with tiny-skia and the crate's bitmap font.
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
//! colours. Markers are drawn for up to 32 levels.
//!
//! Everything is drawn on an opaque white pixmap, so its premultiplied
//! RGBA equals straight RGB; [`lut_figure`] converts it to an
//! [`RgbImage`] in this one place. With tiny-skia's float functions routed
//! through libm (see Cargo.toml) the figure is the same bits everywhere.
//!
//! What it does not do: write files (the caller saves the image) or plot
//! anything but a [`Display`].

use image::RgbImage;
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, Path, PathBuilder, Pixmap, Rect, Stroke, StrokeDash,
    Transform,
};

use super::levels::Spacing;
use super::{Display, Gamma};
use crate::error::{Error, Location, Result};
use crate::font;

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
    let mut pixmap = Pixmap::new(w, h)
        .ok_or_else(|| Error::Internal(format!("cannot allocate a {w}x{h} pixmap")))?;
    pixmap.fill(Color::WHITE);
    Figure::new(display, w, h).draw(&mut pixmap);
    // Opaque: premultiplied RGBA is straight RGB.
    let rgb = pixmap
        .pixels()
        .iter()
        .flat_map(|p| [p.red(), p.green(), p.blue()])
        .collect();
    RgbImage::from_raw(w, h, rgb).ok_or_else(|| Error::Internal("figure size mismatch".into()))
}

/// RGB colours of the figure.
mod ink {
    pub const TEXT: [u8; 3] = [20, 20, 20];
    pub const AXIS: [u8; 3] = [30, 30, 30];
    pub const FRAME: [u8; 3] = [150, 150, 150];
    pub const GRID: [u8; 3] = [232, 232, 232];
    pub const GUIDE: [u8; 3] = [150, 150, 150];
    pub const RESPONSE: [u8; 3] = [31, 78, 156];
    pub const CORRECTION: [u8; 3] = [176, 58, 46];
    pub const STAIRCASE: [u8; 3] = [30, 123, 58];
    pub const IDENTITY: [u8; 3] = [120, 120, 120];
    pub const MARKER: [u8; 3] = [20, 20, 20];
    pub const CHANNELS: [[u8; 3]; 3] = [[200, 40, 40], [30, 140, 50], [40, 80, 200]];
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    p.anti_alias = true;
    p
}

/// A number with up to 6 significant digits, without trailing zeros.
fn short(x: f64) -> String {
    let rounded: f64 = format!("{x:.5e}").parse().unwrap_or(x);
    format!("{rounded}")
}

/// One value, or three joined by " / " when the channels differ.
fn per_channel(v: [f64; 3]) -> String {
    if v[0] == v[1] && v[1] == v[2] {
        short(v[0])
    } else {
        format!(
            "{} / {} / {} (R/G/B)",
            short(v[0]),
            short(v[1]),
            short(v[2])
        )
    }
}

/// A plot area: pixel rectangle and data ranges.
#[derive(Clone, Copy)]
struct Area {
    x0: f32,
    y0: f32,
    side: f32,
    xmax: f64,
    ymax: f64,
}

impl Area {
    fn px(&self, x: f64) -> f32 {
        self.x0 + (x / self.xmax) as f32 * self.side
    }
    fn py(&self, y: f64) -> f32 {
        self.y0 + self.side - (y / self.ymax) as f32 * self.side
    }
    fn x1(&self) -> f32 {
        self.x0 + self.side
    }
    fn y1(&self) -> f32 {
        self.y0 + self.side
    }
}

/// How a legend entry's sample is drawn.
#[derive(Clone, Copy)]
enum Sample {
    Line([u8; 3]),
    Dashed([u8; 3]),
    Marker([u8; 3]),
}

/// Everything the two panels need, computed once.
struct Figure<'d> {
    d: &'d Display,
    w: f32,
    h: f32,
    /// Text scale: font pixels are s×s.
    s: u32,
    grey: bool,
    count: usize,
    max_code: f64,
}

impl<'d> Figure<'d> {
    fn new(d: &'d Display, w: u32, h: u32) -> Self {
        let s = (w / 600).min(h / 310).clamp(1, 8);
        Figure {
            d,
            w: w as f32,
            h: h as f32,
            s,
            grey: d.lut().is_grey(),
            count: d.lut().len(),
            max_code: f64::from(d.lut().max_code()),
        }
    }

    /// Character height and width in pixels.
    fn ch(&self) -> f32 {
        (font::CELL_HEIGHT * self.s) as f32
    }
    fn cw(&self) -> f32 {
        (font::CELL_WIDTH * self.s) as f32
    }

    /// The channels to draw and their colours (`None`: the curve's own).
    fn channels(&self) -> Vec<(usize, Option<[u8; 3]>)> {
        if self.grey {
            vec![(0, None)]
        } else {
            (0..3).map(|c| (c, Some(ink::CHANNELS[c]))).collect()
        }
    }

    fn draw(&self, pm: &mut Pixmap) {
        self.draw_titles(pm);
        let ch = self.ch();
        let cw = self.cw();
        let entries = self.legend_entries();
        let rows = self.legend_rows(&entries);
        let legend_h = rows.len() as f32 * ch * 1.5;
        let legend_top = self.h - ch * 0.9 - legend_h;
        let top = ch * (5.4 + 1.2 * self.subtitle_lines().len() as f32);
        let bottom = legend_top - ch * 4.4;
        let half = self.w / 2.0;
        let a_max = self.d.settings().a.iter().fold(1.0f64, |m, &a| m.max(a));
        let step = tick_step(a_max);
        let ymax_a = (a_max / step - 1e-9).ceil() * step;
        // Room for the rotated label and the tick labels left of each
        // plot, and for the stored-value axis right of panel (b).
        let left_a = ch * 2.6 + cw * tick_chars(ymax_a);
        let left_b = ch * 2.6 + cw * tick_chars(1.0);
        let right_a = ch * 1.5;
        let right_b = ch * 2.6 + cw * short(self.max_code).len() as f32;
        let side_a = half - left_a - right_a;
        let side_b = half - left_b - right_b;
        let side = side_a.min(side_b).min(bottom - top).max(10.0).round();
        let area_a = Area {
            x0: (left_a + (side_a - side) / 2.0).round(),
            y0: top.round(),
            side,
            xmax: 1.0,
            ymax: ymax_a,
        };
        let area_b = Area {
            x0: (half + left_b + (side_b - side) / 2.0).round(),
            y0: top.round(),
            side,
            xmax: 1.0,
            ymax: 1.0,
        };
        self.panel_response(pm, area_a);
        self.panel_lut(pm, area_b);
        self.legend(pm, &rows, legend_top);
    }

    fn draw_titles(&self, pm: &mut Pixmap) {
        let s = self.s;
        let ch = self.ch();
        let title = "The video lookup table: intensity levels and gamma correction";
        let big = s + s / 2;
        let ts = if font::text_width(title, big) as f32 <= self.w - 2.0 * ch {
            big
        } else {
            s
        };
        let tw = font::text_width(title, ts) as f32;
        font::draw_text(
            pm,
            ((self.w - tw) / 2.0).round() as i32,
            (ch * 0.8) as i32,
            ts,
            title,
            &paint(ink::TEXT),
        );
        let lines = self.subtitle_lines();
        for (i, line) in lines.iter().enumerate() {
            let mut ss = s;
            while ss > 1 && font::text_width(line, ss) as f32 > self.w - ch {
                ss -= 1;
            }
            let sw = font::text_width(line, ss) as f32;
            font::draw_text(
                pm,
                ((self.w - sw) / 2.0).round() as i32,
                (ch * (2.9 + 1.2 * i as f32)) as i32,
                ss,
                line,
                &paint(ink::TEXT),
            );
        }
    }

    /// The parameters under the title, in one line or, if that does not
    /// fit, two.
    fn subtitle_lines(&self) -> Vec<String> {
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
        // Greedy: as many parts per line as fit.
        let avail = self.w - self.ch();
        let mut lines: Vec<String> = Vec::new();
        for part in parts {
            match lines.last_mut() {
                Some(line)
                    if font::text_width(&format!("{line}, {part}"), self.s) as f32 <= avail =>
                {
                    line.push_str(", ");
                    line.push_str(&part);
                }
                _ => lines.push(part),
            }
        }
        lines
    }

    /// Panel (a): displayed intensity against voltage.
    fn panel_response(&self, pm: &mut Pixmap, area: Area) {
        let set = self.d.settings();
        let sym = gamma_symbol(set.gamma);
        self.panel_title(pm, area, &format!("(a) Monitor response  I = a\u{b7}{sym}"));
        self.grid(pm, area);
        let transfer = self.d.transfer();
        let lw = self.line_width();
        let lut = self.d.lut();
        if self.grey && self.count <= 16 {
            // Dotted guides from each level to both axes.
            for k in 0..self.count {
                let (v, i) = (lut.voltages(0)[k], self.shown(0, k));
                let dots = [(0.0, i), (v, i), (v, 0.0)];
                self.polyline(pm, area, &dots, ink::GUIDE, lw * 0.5, Some(lw * 1.2));
            }
        }
        for (c, colour) in self.channels() {
            let t = transfer[c];
            let a = set.a[c];
            let pts: Vec<(f64, f64)> = voltage_samples(t, a)
                .into_iter()
                .map(|v| (v, a * t.response(v)))
                .collect();
            self.polyline(pm, area, &pts, colour.unwrap_or(ink::RESPONSE), lw, None);
        }
        if self.markers() {
            for (c, colour) in self.channels() {
                for k in 0..self.count {
                    let (v, i) = (lut.voltages(c)[k], self.shown(c, k));
                    self.marker(pm, area, v, i, colour.unwrap_or(ink::MARKER));
                }
            }
        }
        if self.grey && self.count <= 8 {
            // Label the levels I₀, I₁, … up and left of their markers.
            for k in 0..self.count {
                let (v, i) = (lut.voltages(0)[k], self.shown(0, k));
                let label = format!("I{}", subscript(k));
                let tw = font::text_width(&label, self.s) as f32;
                let mut x = area.px(v) - tw - self.ch() * 0.4;
                if x < area.x0 + self.ch() * 0.3 {
                    // No room left of the marker: right of it.
                    x = area.px(v) + self.ch() * 0.5;
                }
                let y = (area.py(i) - self.ch() * 1.2).max(area.y0 + self.ch() * 0.3);
                font::draw_text(pm, x as i32, y as i32, self.s, &label, &paint(ink::TEXT));
            }
        }
        self.axes(pm, area, false);
        self.x_label(pm, area, "electron-gun voltage V (normalised)");
        self.y_label(pm, area, "displayed intensity I", false);
    }

    /// Panel (b): voltage against pixel intensity, with the staircase.
    fn panel_lut(&self, pm: &mut Pixmap, area: Area) {
        let set = self.d.settings();
        let sym = match set.gamma {
            Gamma::Srgb => "sRGB(I/a)",
            _ => "(I/a)^(1/\u{3b3})",
        };
        self.panel_title(pm, area, &format!("(b) Video lookup table  V = {sym}"));
        self.grid(pm, area);
        let lw = self.line_width();
        // No correction: the diagonal.
        self.polyline(
            pm,
            area,
            &[(0.0, 0.0), (1.0, 1.0)],
            ink::IDENTITY,
            lw * 0.6,
            Some(lw * 3.0),
        );
        let transfer = self.d.transfer();
        let lut = self.d.lut();
        let levels = self.d.levels();
        for (c, colour) in self.channels() {
            let t = transfer[c];
            let a = set.a[c];
            // The staircase: the nearest level's stored value, under the
            // curve it follows.
            let values = levels[c].values();
            let codes = lut.codes(c);
            let mut stairs = Vec::with_capacity(2 * values.len());
            let mut x = 0.0;
            for k in 0..values.len() {
                let y = f64::from(codes[k]) / self.max_code;
                let next = if k + 1 < values.len() {
                    0.5 * (values[k] + values[k + 1])
                } else {
                    1.0
                };
                stairs.push((x, y));
                stairs.push((next, y));
                x = next;
            }
            let (stair_colour, stair_w) = match colour {
                Some(c) => (c, lw * 0.45),
                None => (ink::STAIRCASE, lw * 0.8),
            };
            self.polyline(pm, area, &stairs, stair_colour, stair_w, None);
            // (I, V) for I in [0, 1]: sampled by voltage, cut at I = 1,
            // the flat part of a saturated monitor (a < 1) added.
            let mut pts: Vec<(f64, f64)> = voltage_samples(t, a)
                .into_iter()
                .map(|v| (a * t.response(v), v))
                .filter(|&(i, _)| i <= 1.0)
                .collect();
            pts.push((1.0, t.correction(1.0 / a)));
            let width = if self.grey { lw } else { lw * 0.9 };
            self.polyline(
                pm,
                area,
                &pts,
                colour.unwrap_or(ink::CORRECTION),
                width,
                None,
            );
            if self.markers() {
                for k in 0..values.len() {
                    let y = f64::from(codes[k]) / self.max_code;
                    self.marker(pm, area, values[k], y, colour.unwrap_or(ink::MARKER));
                }
            }
        }
        self.axes(pm, area, true);
        self.x_label(pm, area, "pixel intensity value I (linear)");
        self.y_label(pm, area, "electron-gun voltage V", false);
        self.y_label(
            pm,
            area,
            &format!("stored value ({}-bit)", set.bit_depth),
            true,
        );
    }

    /// Whether level markers are drawn (up to 32 levels).
    fn markers(&self) -> bool {
        self.count <= 32
    }

    /// The legend under the panels.
    fn legend_entries(&self) -> Vec<(Sample, String)> {
        let set = self.d.settings();
        let mut entries = Vec::new();
        let grey = self.grey;
        let own = |c: [u8; 3]| if grey { c } else { ink::AXIS };
        entries.push((
            Sample::Line(own(ink::RESPONSE)),
            match set.gamma {
                Gamma::Srgb => "(a) monitor response, sRGB".to_owned(),
                Gamma::Power(g) => format!("(a) monitor response, \u{3b3} = {}", per_channel(g)),
            },
        ));
        entries.push((
            Sample::Line(own(ink::CORRECTION)),
            if grey {
                "(b) correction curve".to_owned()
            } else {
                "(b) correction curve (thick)".to_owned()
            },
        ));
        entries.push((
            Sample::Line(own(ink::STAIRCASE)),
            if grey {
                "(b) lookup table: nearest level, stored value".to_owned()
            } else {
                "(b) lookup table (thin)".to_owned()
            },
        ));
        entries.push((
            Sample::Dashed(ink::IDENTITY),
            "(b) no correction, V = I".to_owned(),
        ));
        if self.markers() {
            entries.push((
                Sample::Marker(own(ink::MARKER)),
                format!("the {} levels k = 0..{}", self.count, self.count - 1),
            ));
        }
        if !grey {
            for (c, name) in ["red", "green", "blue"].iter().enumerate() {
                entries.push((Sample::Line(ink::CHANNELS[c]), format!("{name} channel")));
            }
        }
        entries
    }

    /// Width of one legend entry: sample, gap, label, gap to the next.
    fn entry_width(&self, label: &str) -> f32 {
        let ch = self.ch();
        ch * 2.6 + ch * 0.6 + font::text_width(label, self.s) as f32 + ch * 2.0
    }

    /// The entries flowed into rows that fit the figure's width.
    fn legend_rows<'e>(&self, entries: &'e [(Sample, String)]) -> Vec<Vec<&'e (Sample, String)>> {
        let avail = self.w - 2.0 * self.ch();
        let mut rows: Vec<Vec<&(Sample, String)>> = Vec::new();
        let mut used = f32::INFINITY;
        for e in entries {
            let w = self.entry_width(&e.1);
            if used + w > avail {
                rows.push(Vec::new());
                used = 0.0;
            }
            if let Some(row) = rows.last_mut() {
                row.push(e);
            }
            used += w;
        }
        rows
    }

    /// Draws the legend rows, each centred, from `top` down.
    fn legend(&self, pm: &mut Pixmap, rows: &[Vec<&(Sample, String)>], top: f32) {
        let s = self.s;
        let ch = self.ch();
        let lw = self.line_width();
        let sample_w = ch * 2.6;
        for (r, row) in rows.iter().enumerate() {
            let total: f32 = row.iter().map(|e| self.entry_width(&e.1)).sum::<f32>() - ch * 2.0;
            let mut x = ((self.w - total) / 2.0).round();
            let ty = (top + r as f32 * ch * 1.5).round();
            let mid = ty + (font::CAP_HEIGHT * s) as f32 / 2.0 + s as f32;
            for (sample, label) in row.iter().map(|e| (&e.0, &e.1)) {
                let (x0, x1) = (x, x + sample_w);
                let line = |pm: &mut Pixmap, rgb, dash| {
                    let mut pb = PathBuilder::new();
                    pb.move_to(x0, mid);
                    pb.line_to(x1, mid);
                    stroke(pm, pb.finish(), rgb, lw, dash);
                };
                match *sample {
                    Sample::Line(rgb) => line(pm, rgb, None),
                    Sample::Dashed(rgb) => line(pm, rgb, Some(lw * 3.0)),
                    Sample::Marker(rgb) => self.dot(pm, (x0 + x1) / 2.0, mid, rgb),
                }
                font::draw_text(
                    pm,
                    (x1 + ch * 0.6) as i32,
                    ty as i32,
                    s,
                    label,
                    &paint(ink::TEXT),
                );
                x += self.entry_width(label);
            }
        }
    }

    /// The intensity the monitor shows for level k's voltage.
    fn shown(&self, c: usize, k: usize) -> f64 {
        let v = self.d.lut().voltages(c)[k];
        self.d.settings().a[c] * self.d.transfer()[c].response(v)
    }

    fn line_width(&self) -> f32 {
        1.25 * self.s as f32
    }

    fn panel_title(&self, pm: &mut Pixmap, area: Area, text: &str) {
        let y = area.y0 - self.ch() * 1.8;
        font::draw_text(
            pm,
            area.x0 as i32,
            y as i32,
            self.s,
            text,
            &paint(ink::TEXT),
        );
    }

    /// Light grid lines at the major ticks.
    fn grid(&self, pm: &mut Pixmap, area: Area) {
        let mut pb = PathBuilder::new();
        for t in ticks(area.xmax) {
            let x = area.px(t).round() + 0.5;
            pb.move_to(x, area.y0);
            pb.line_to(x, area.y1());
        }
        for t in ticks(area.ymax) {
            let y = area.py(t).round() + 0.5;
            pb.move_to(area.x0, y);
            pb.line_to(area.x1(), y);
        }
        stroke(pm, pb.finish(), ink::GRID, 1.0, None);
    }

    /// The frame, axes, ticks and tick labels; `right_codes` adds the
    /// stored-value axis on the right.
    fn axes(&self, pm: &mut Pixmap, area: Area, right_codes: bool) {
        let s = self.s;
        let ch = self.ch();
        let tick = ch * 0.5;
        let minor = ch * 0.28;
        let aw = (0.75 * s as f32).max(1.0);
        // Frame: top and (unless it is an axis) right in grey.
        let mut frame = PathBuilder::new();
        frame.move_to(area.x0, area.y0);
        frame.line_to(area.x1(), area.y0);
        if !right_codes {
            frame.line_to(area.x1(), area.y1());
        }
        stroke(pm, frame.finish(), ink::FRAME, aw * 0.8, None);
        let mut pb = PathBuilder::new();
        pb.move_to(area.x0, area.y0);
        pb.line_to(area.x0, area.y1());
        pb.line_to(area.x1(), area.y1());
        if right_codes {
            pb.move_to(area.x1(), area.y1());
            pb.line_to(area.x1(), area.y0);
        }
        let text = paint(ink::TEXT);
        for t in ticks(area.xmax) {
            let x = area.px(t);
            pb.move_to(x, area.y1());
            pb.line_to(x, area.y1() + tick);
            let label = short(t);
            let tw = font::text_width(&label, s) as f32;
            font::draw_text(
                pm,
                (x - tw / 2.0).round() as i32,
                (area.y1() + tick + ch * 0.3) as i32,
                s,
                &label,
                &text,
            );
        }
        for t in minor_ticks(area.xmax) {
            let x = area.px(t);
            pb.move_to(x, area.y1());
            pb.line_to(x, area.y1() + minor);
        }
        for t in ticks(area.ymax) {
            let y = area.py(t);
            pb.move_to(area.x0, y);
            pb.line_to(area.x0 - tick, y);
            let label = short(t);
            let tw = font::text_width(&label, s) as f32;
            font::draw_text(
                pm,
                (area.x0 - tick - ch * 0.3 - tw).round() as i32,
                (y - ch * 0.4).round() as i32,
                s,
                &label,
                &text,
            );
        }
        for t in minor_ticks(area.ymax) {
            let y = area.py(t);
            pb.move_to(area.x0, y);
            pb.line_to(area.x0 - minor, y);
        }
        if right_codes {
            for code in code_ticks(self.max_code) {
                let y = area.py(code / self.max_code);
                pb.move_to(area.x1(), y);
                pb.line_to(area.x1() + tick, y);
                font::draw_text(
                    pm,
                    (area.x1() + tick + ch * 0.3).round() as i32,
                    (y - ch * 0.4).round() as i32,
                    s,
                    &short(code),
                    &text,
                );
            }
        }
        stroke(pm, pb.finish(), ink::AXIS, aw, None);
    }

    fn x_label(&self, pm: &mut Pixmap, area: Area, text: &str) {
        let tw = font::text_width(text, self.s) as f32;
        let x = area.x0 + (area.side - tw) / 2.0;
        let y = area.y1() + self.ch() * 2.1;
        font::draw_text(
            pm,
            x.round() as i32,
            y as i32,
            self.s,
            text,
            &paint(ink::TEXT),
        );
    }

    /// A vertical axis label, left of the tick labels (or right of the
    /// stored-value axis).
    fn y_label(&self, pm: &mut Pixmap, area: Area, text: &str, right: bool) {
        let tw = font::text_width(text, self.s) as f32;
        let th = font::text_height(text, self.s) as f32;
        let y = area.y0 + (area.side - tw) / 2.0;
        let x = if right {
            let digits = short(self.max_code).len() as f32;
            area.x1() + self.ch() * 1.0 + self.cw() * digits + self.ch() * 0.4
        } else {
            let digits = ticks(area.ymax)
                .iter()
                .map(|&t| short(t).len())
                .max()
                .unwrap_or(1) as f32;
            area.x0 - self.ch() * 1.6 - self.cw() * digits - th
        };
        font::draw_text_up(
            pm,
            x.round() as i32,
            y.round() as i32,
            self.s,
            text,
            &paint(ink::TEXT),
        );
    }

    /// A polyline in data coordinates, clipped to the area; dashed with
    /// dash length `dash` if given.
    fn polyline(
        &self,
        pm: &mut Pixmap,
        area: Area,
        pts: &[(f64, f64)],
        rgb: [u8; 3],
        width: f32,
        dash: Option<f32>,
    ) {
        let mut pb = PathBuilder::new();
        for (i, &(x, y)) in pts.iter().enumerate() {
            let (px, py) = (area.px(x), area.py(y.min(area.ymax)));
            if i == 0 {
                pb.move_to(px, py);
            } else {
                pb.line_to(px, py);
            }
        }
        let clip = Rect::from_ltrb(
            area.x0 - width,
            area.y0 - width,
            area.x1() + width,
            area.y1() + width,
        );
        let mask = clip.and_then(|r| {
            let mut m = tiny_skia::Mask::new(pm.width(), pm.height())?;
            m.fill_path(
                &PathBuilder::from_rect(r),
                FillRule::Winding,
                false,
                Transform::identity(),
            );
            Some(m)
        });
        let path = pb.finish();
        if let Some(path) = path {
            let mut st = Stroke {
                width,
                line_cap: LineCap::Butt,
                line_join: LineJoin::Round,
                ..Stroke::default()
            };
            if let Some(d) = dash {
                st.dash = StrokeDash::new(vec![d, d], 0.0);
                st.line_cap = LineCap::Butt;
            }
            pm.stroke_path(
                &path,
                &paint(rgb),
                &st,
                Transform::identity(),
                mask.as_ref(),
            );
        }
    }

    fn marker(&self, pm: &mut Pixmap, area: Area, x: f64, y: f64, rgb: [u8; 3]) {
        self.dot(pm, area.px(x), area.py(y), rgb);
    }

    /// A level marker: a filled dot with a white rim.
    fn dot(&self, pm: &mut Pixmap, x: f32, y: f32, rgb: [u8; 3]) {
        let r = self.ch() * 0.3;
        if let Some(circle) = PathBuilder::from_circle(x, y, r) {
            pm.fill_path(
                &circle,
                &paint(rgb),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
            let st = Stroke {
                width: (0.5 * self.s as f32).max(1.0),
                ..Stroke::default()
            };
            pm.stroke_path(
                &circle,
                &paint([255, 255, 255]),
                &st,
                Transform::identity(),
                None,
            );
        }
    }
}

/// Characters of the longest tick label of [0, max].
fn tick_chars(max: f64) -> f32 {
    ticks(max)
        .iter()
        .map(|&t| short(t).len())
        .max()
        .unwrap_or(1) as f32
}

/// Strokes a path, if any.
fn stroke(pm: &mut Pixmap, path: Option<Path>, rgb: [u8; 3], width: f32, dash: Option<f32>) {
    let Some(path) = path else { return };
    let mut st = Stroke {
        width,
        line_cap: LineCap::Butt,
        ..Stroke::default()
    };
    if let Some(d) = dash {
        st.dash = StrokeDash::new(vec![d, d], 0.0);
    }
    pm.stroke_path(&path, &paint(rgb), &st, Transform::identity(), None);
}

/// "V^γ", or "sRGB⁻¹(V)".
fn gamma_symbol(g: Gamma) -> &'static str {
    match g {
        Gamma::Srgb => "sRGB\u{207b}\u{b9}(V)",
        _ => "V^\u{3b3}",
    }
}

/// k as subscript digits.
fn subscript(k: usize) -> String {
    k.to_string()
        .chars()
        .map(|d| char::from_u32(0x2080 + d.to_digit(10).unwrap_or(0)).unwrap_or(d))
        .collect()
}

/// The major tick step for a range [0, max].
fn tick_step(max: f64) -> f64 {
    let raw = max / 5.0;
    let mut p = 1.0;
    while raw < p && p > 1e-12 {
        p /= 10.0;
    }
    while raw >= 10.0 * p {
        p *= 10.0;
    }
    for m in [1.0, 2.0, 2.5, 5.0] {
        if m * p >= raw - 1e-12 {
            return m * p;
        }
    }
    10.0 * p
}

/// Major ticks 0, step, …, max.
fn ticks(max: f64) -> Vec<f64> {
    let step = tick_step(max);
    let n = (max / step + 1e-9).floor() as usize;
    (0..=n).map(|k| k as f64 * step).collect()
}

/// Minor ticks halfway between the major ones.
fn minor_ticks(max: f64) -> Vec<f64> {
    let step = tick_step(max);
    ticks(max)
        .into_iter()
        .map(|t| t + step / 2.0)
        .filter(|&t| t < max)
        .collect()
}

/// Stored-value ticks: quarters of the range, the last at the maximum.
fn code_ticks(max: f64) -> Vec<f64> {
    let q = ((max + 1.0) / 4.0).round();
    vec![0.0, q, 2.0 * q, 3.0 * q, max]
}

/// Voltages to sample a curve at: uniform in V and uniform in the
/// intensity (through the correction), merged, so that both the response
/// and the correction curve are smooth where they are steep.
fn voltage_samples(t: super::Transfer, a: f64) -> Vec<f64> {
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
    fn ticks_are_round_numbers() {
        assert_eq!(ticks(1.0), [0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]);
        assert_eq!(short(0.6000000000000001), "0.6");
        assert_eq!(ticks(2.0).len(), 5);
        assert_eq!(code_ticks(255.0), [0.0, 64.0, 128.0, 192.0, 255.0]);
        assert_eq!(code_ticks(65535.0)[2], 32768.0);
        assert_eq!(minor_ticks(1.0).len(), 5);
    }

    #[test]
    fn numbers() {
        assert_eq!(short(2.0000000000000004), "2");
        assert_eq!(short(1.018_225_2), "1.01823");
        assert_eq!(short(0.125), "0.125");
        assert_eq!(per_channel([1.0; 3]), "1");
        assert_eq!(
            per_channel([0.01, 0.012, 0.02]),
            "0.01 / 0.012 / 0.02 (R/G/B)"
        );
        assert_eq!(subscript(12), "\u{2081}\u{2082}");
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
