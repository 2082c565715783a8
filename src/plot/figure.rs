//! A figure being drawn: an [`overlay::Canvas`] and the [`Style`] of its
//! size, with the calls a plot is made of — header, grid, lines, markers,
//! text, axes (frame, ticks, tick labels, axis titles) and legend.
//!
//! Data go through an [`Axes`]' mapping to pixels; lines are clipped to
//! the plot area in pixels (Liang–Barsky per segment; a point with no
//! place on the axis, such as 0 on a log axis, breaks the line), markers
//! outside the area are left out. Strokes have flat ends so that dashes
//! are exactly as long as asked; text is the bitmap font on whole pixels.
//! The canvas starts opaque white and stays opaque, so
//! [`Figure::into_rgb`] (through [`Canvas::into_rgb`]: no conversion
//! here) is exact.
//!
//! What it does not do: decide where things go (module `layout`), choose
//! ticks (module `axis`) or know what is plotted (the figures, such as
//! module `lut`).
//!
//! [`overlay::Canvas`]: crate::overlay::Canvas

use image::RgbImage;

use super::layout::{
    self, Aspect, Axes, Header, Layout, Legend, Line, Marker, Rect, Sample, Shape, Style,
};
use crate::error::Result;
use crate::overlay::Canvas;

/// Colours of the kit's own parts.
pub mod ink {
    /// Text.
    pub const TEXT: [u8; 3] = [20, 20, 20];
    /// Axis lines and ticks.
    pub const AXIS: [u8; 3] = [30, 30, 30];
    /// The frame's top and right sides.
    pub const FRAME: [u8; 3] = [150, 150, 150];
    /// Grid lines.
    pub const GRID: [u8; 3] = [232, 232, 232];
    /// The background.
    pub const PAPER: [u8; 3] = [255, 255, 255];
}

/// A pixel point.
type Pt = (f32, f32);

/// A figure: its canvas and sizes.
pub struct Figure {
    canvas: Canvas,
    style: Style,
}

fn rgba(c: [u8; 3]) -> [u8; 4] {
    [c[0], c[1], c[2], 255]
}

impl Figure {
    /// A white figure of `width`×`height` with the text scale of its size
    /// ([`Style::for_size`]).
    pub fn new(width: u32, height: u32) -> Result<Figure> {
        Ok(Figure {
            canvas: Canvas::new(width, height, ink::PAPER)?,
            style: Style::for_size(width, height),
        })
    }

    /// The figure's sizes.
    #[must_use]
    pub fn style(&self) -> Style {
        self.style
    }

    /// Width and height in pixels.
    #[must_use]
    pub fn size(&self) -> (f32, f32) {
        (self.canvas.width() as f32, self.canvas.height() as f32)
    }

    /// Places the header, the panels (their `area` is set) and the legend
    /// ([`layout::layout`]).
    #[must_use]
    pub fn layout(
        &self,
        header: &Header,
        panels: &mut [Axes],
        legend: &Legend,
        aspect: Aspect,
    ) -> Layout {
        layout::layout(&self.style, self.size(), header, panels, legend, aspect)
    }

    /// The finished image (the canvas is opaque: its RGB is exact).
    #[must_use]
    pub fn into_rgb(self) -> RgbImage {
        self.canvas.into_rgb()
    }

    /// Text at the figure's scale with its top-left corner at (x, y),
    /// rounded to whole pixels.
    pub fn text(&mut self, x: f32, y: f32, text: &str, color: [u8; 3]) {
        let s = self.style.scale;
        self.canvas
            .text(x.round() as i32, y.round() as i32, s, text, color);
    }

    /// The title and subtitle lines.
    pub fn header(&mut self, lay: &Layout) {
        for l in &lay.header {
            self.canvas
                .text(l.x as i32, l.y as i32, l.scale, &l.text, ink::TEXT);
        }
    }

    /// Light grid lines at the major ticks of both axes, on whole pixels.
    pub fn grid(&mut self, ax: &Axes) {
        let a = ax.area;
        let mut lines = Vec::new();
        for t in ax.x.major_ticks() {
            if let Some(x) = ax.px(t) {
                let x = x.round() + 0.5;
                lines.push(vec![(x, a.y), (x, a.bottom())]);
            }
        }
        for t in ax.y.major_ticks() {
            if let Some(y) = ax.py(t) {
                let y = y.round() + 0.5;
                lines.push(vec![(a.x, y), (a.right(), y)]);
            }
        }
        self.canvas
            .flat_polylines(&lines, rgba(ink::GRID), 1.0, None);
    }

    /// A line through data points (left axis), clipped to the area.
    pub fn line(&mut self, ax: &Axes, pts: &[(f64, f64)], line: Line) {
        let mut pieces = Vec::new();
        let mut run: Vec<Pt> = Vec::new();
        for &p in pts {
            match ax.point(p) {
                Some(q) => run.push(q),
                None => pieces.extend(clip_polyline(&std::mem::take(&mut run), ax.area)),
            }
        }
        pieces.extend(clip_polyline(&run, ax.area));
        self.canvas
            .flat_polylines(&pieces, rgba(line.color), line.width, line.dash);
    }

    /// A line in pixels, not clipped.
    pub fn line_px(&mut self, pts: &[Pt], line: Line) {
        self.canvas
            .flat_polylines(&[pts.to_vec()], rgba(line.color), line.width, line.dash);
    }

    /// A marker at every data point inside the area (left axis).
    pub fn markers(&mut self, ax: &Axes, pts: &[(f64, f64)], marker: Marker) {
        let a = ax.area;
        for &p in pts {
            let Some((x, y)) = ax.point(p) else { continue };
            let inside = (a.x - 0.5..=a.right() + 0.5).contains(&x)
                && (a.y - 0.5..=a.bottom() + 0.5).contains(&y);
            if inside {
                self.marker_px(x, y, marker);
            }
        }
    }

    /// One marker centred on a pixel point.
    pub fn marker_px(&mut self, x: f32, y: f32, m: Marker) {
        let r = m.size;
        let rim = Some((rgba(ink::PAPER), (0.5 * self.style.scale as f32).max(1.0)));
        let fill = Some(rgba(m.color));
        match m.shape {
            Shape::Circle => self.canvas.circle(x, y, r, fill, rim),
            Shape::Cross => {
                let w = (0.6 * self.style.scale as f32).max(1.0);
                let d = r * 0.85;
                let c = rgba(m.color);
                self.canvas
                    .segments(&[((x - d, y - d), (x + d, y + d))], c, w, None);
                self.canvas
                    .segments(&[((x - d, y + d), (x + d, y - d))], c, w, None);
            }
            shape => {
                let pts = polygon(shape, x, y, r);
                self.canvas.fill_polygon(&pts, rgba(m.color));
                let mut ring = pts.clone();
                ring.push(pts[0]);
                self.canvas.polyline(
                    &ring,
                    rgba(ink::PAPER),
                    (0.5 * self.style.scale as f32).max(1.0),
                    None,
                );
            }
        }
    }

    /// The panel title, the frame, both axes with their ticks, tick labels
    /// and titles (and the right-hand axis if there is one).
    pub fn axes(&mut self, ax: &Axes) {
        let st = self.style;
        let (a, ch) = (ax.area, st.ch());
        let aw = st.axis_width();
        if !ax.title.is_empty() {
            self.text(a.x, (a.y - ch * 1.8).floor(), &ax.title, ink::TEXT);
        }
        // Frame: top and (unless it is an axis) right in grey.
        let mut frame = vec![(a.x, a.y), (a.right(), a.y)];
        if ax.y2.is_none() {
            frame.push((a.right(), a.bottom()));
        }
        self.canvas
            .flat_polylines(&[frame], rgba(ink::FRAME), aw * 0.8, None);
        let mut lines = vec![vec![(a.x, a.y), (a.x, a.bottom()), (a.right(), a.bottom())]];
        if ax.y2.is_some() {
            lines.push(vec![(a.right(), a.bottom()), (a.right(), a.y)]);
        }
        self.x_ticks(ax, &mut lines);
        self.y_ticks(ax, &mut lines);
        self.canvas
            .flat_polylines(&lines, rgba(ink::AXIS), aw, None);
        self.axis_titles(ax);
    }

    /// Ticks and labels under the area.
    fn x_ticks(&mut self, ax: &Axes, lines: &mut Vec<Vec<Pt>>) {
        let st = self.style;
        let (a, ch) = (ax.area, st.ch());
        for (t, label) in ax.x.tick_labels() {
            let Some(x) = ax.px(t) else { continue };
            lines.push(vec![(x, a.bottom()), (x, a.bottom() + st.tick())]);
            let tw = st.text_width(&label);
            self.text(
                x - tw / 2.0,
                (a.bottom() + st.tick() + ch * 0.3).floor(),
                &label,
                ink::TEXT,
            );
        }
        for t in ax.x.minor_ticks() {
            let Some(x) = ax.px(t) else { continue };
            lines.push(vec![(x, a.bottom()), (x, a.bottom() + st.minor_tick())]);
        }
    }

    /// Ticks and labels left of the area, and right of it for `y2`.
    fn y_ticks(&mut self, ax: &Axes, lines: &mut Vec<Vec<Pt>>) {
        let st = self.style;
        let (a, ch) = (ax.area, st.ch());
        let (tick, minor) = (st.tick(), st.minor_tick());
        for (t, label) in ax.y.tick_labels() {
            let Some(y) = ax.py(t) else { continue };
            lines.push(vec![(a.x, y), (a.x - tick, y)]);
            let tw = st.text_width(&label);
            self.text(a.x - tick - ch * 0.3 - tw, y - ch * 0.4, &label, ink::TEXT);
        }
        for t in ax.y.minor_ticks() {
            let Some(y) = ax.py(t) else { continue };
            lines.push(vec![(a.x, y), (a.x - minor, y)]);
        }
        let Some(y2) = &ax.y2 else { return };
        for (t, label) in y2.tick_labels() {
            let Some(y) = ax.py2(t) else { continue };
            lines.push(vec![(a.right(), y), (a.right() + tick, y)]);
            self.text(a.right() + tick + ch * 0.3, y - ch * 0.4, &label, ink::TEXT);
        }
        for t in y2.minor_ticks() {
            let Some(y) = ax.py2(t) else { continue };
            lines.push(vec![(a.right(), y), (a.right() + minor, y)]);
        }
    }

    /// The x title centred under the tick labels; the y titles reading
    /// upward, centred, outside the tick labels.
    fn axis_titles(&mut self, ax: &Axes) {
        let st = self.style;
        let (a, ch, s) = (ax.area, st.ch(), st.scale);
        let x_title = ax.x.title();
        let tw = st.text_width(&x_title);
        self.text(
            a.x + (a.w - tw) / 2.0,
            (a.bottom() + ch * 2.1).floor(),
            &x_title,
            ink::TEXT,
        );
        let gap = st.tick() + ch * 0.3;
        let up = |title: &str| (a.y + (a.h - st.text_width(title)) / 2.0).round() as i32;
        let y_title = ax.y.title();
        let x = a.x - gap - layout::label_width(&ax.y, &st) - ch * 0.8 - ch;
        self.canvas
            .text_up(x.round() as i32, up(&y_title), s, &y_title, ink::TEXT);
        if let Some(y2) = &ax.y2 {
            let title = y2.title();
            let x = a.right() + gap + layout::label_width(y2, &st) + ch * 0.8;
            self.canvas
                .text_up(x.round() as i32, up(&title), s, &title, ink::TEXT);
        }
    }

    /// The legend as laid out: each entry's sample and label.
    pub fn legend(&mut self, legend: &Legend, lay: &Layout) {
        for p in &lay.legend {
            let e = &legend.entries[p.entry];
            let r = p.sample;
            let mid = r.y + r.h / 2.0;
            let stretch = [(r.x, mid), (r.right(), mid)];
            match e.sample {
                Sample::Line(l) => self.line_px(&stretch, l),
                Sample::Marker(m) => self.marker_px(r.x + r.w / 2.0, mid, m),
                Sample::LineMarker(l, m) => {
                    self.line_px(&stretch, l);
                    self.marker_px(r.x + r.w / 2.0, mid, m);
                }
            }
            self.text(p.text.0, p.text.1, &e.label, ink::TEXT);
        }
    }

    /// Draws a whole figure's frame: the header, then `panels` (grid,
    /// `plot(figure, panel index)`, axes on top) and the legend.
    pub fn draw(
        &mut self,
        lay: &Layout,
        panels: &[Axes],
        legend: &Legend,
        mut plot: impl FnMut(&mut Figure, usize),
    ) {
        self.header(lay);
        for (k, ax) in panels.iter().enumerate() {
            self.grid(ax);
            plot(self, k);
            self.axes(ax);
        }
        self.legend(legend, lay);
    }
}

/// The corners of a filled marker shape in the circle of radius r.
fn polygon(shape: Shape, x: f32, y: f32, r: f32) -> Vec<Pt> {
    match shape {
        Shape::Square => {
            let d = r * 0.85;
            vec![
                (x - d, y - d),
                (x + d, y - d),
                (x + d, y + d),
                (x - d, y + d),
            ]
        }
        Shape::Diamond => vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)],
        // An equilateral triangle in a circle 1.2 times larger (a
        // triangle fills less of its circle than the other shapes): half
        // side R·√3/2, foot R/2 below the centre.
        _ => {
            let r = r * 1.2;
            let h = r * 0.866_025_4;
            vec![(x, y - r), (x + h, y + r * 0.5), (x - h, y + r * 0.5)]
        }
    }
}

/// The parts of a pixel polyline inside `r` (edges included), each a
/// polyline of its own: a segment leaving and re-entering starts a new
/// part.
#[must_use]
pub fn clip_polyline(pts: &[Pt], r: Rect) -> Vec<Vec<Pt>> {
    let mut out: Vec<Vec<Pt>> = Vec::new();
    if pts.len() == 1 {
        let (x, y) = pts[0];
        if x >= r.x && x <= r.right() && y >= r.y && y <= r.bottom() {
            out.push(vec![pts[0]]);
        }
        return out;
    }
    let mut open = false;
    for w in pts.windows(2) {
        match clip_segment(w[0], w[1], r) {
            Some((a, b)) => {
                match out.last_mut() {
                    Some(last) if open && last.last() == Some(&a) => last.push(b),
                    _ => out.push(vec![a, b]),
                }
                // The segment continues into the next only if it was not
                // cut at its end.
                open = b == w[1];
            }
            None => open = false,
        }
    }
    out
}

/// Liang–Barsky: the part of segment a→b inside `r`, if any.
fn clip_segment(a: Pt, b: Pt, r: Rect) -> Option<(Pt, Pt)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [
        (-dx, a.0 - r.x),
        (dx, r.right() - a.0),
        (-dy, a.1 - r.y),
        (dy, r.bottom() - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    // An end cut on an edge is clamped onto it (t·d rounds).
    let at = |t: f32| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (
                (a.0 + t * dx).clamp(r.x, r.right()),
                (a.1 + t * dy).clamp(r.y, r.bottom()),
            )
        }
    };
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::axis::Axis;

    const R: Rect = Rect {
        x: 10.0,
        y: 10.0,
        w: 100.0,
        h: 50.0,
    };

    #[test]
    fn lines_are_clipped_to_the_area() {
        // Inside: unchanged, one part.
        let inside = [(20.0, 20.0), (50.0, 40.0), (80.0, 30.0)];
        assert_eq!(clip_polyline(&inside, R), vec![inside.to_vec()]);
        // Leaving through the right edge and coming back: two parts,
        // cut exactly on the edge.
        let out_and_back = [(60.0, 20.0), (160.0, 20.0), (160.0, 40.0), (60.0, 40.0)];
        assert_eq!(
            clip_polyline(&out_and_back, R),
            vec![
                vec![(60.0, 20.0), (110.0, 20.0)],
                vec![(110.0, 40.0), (60.0, 40.0)]
            ]
        );
        // On the edge counts as inside; wholly outside is nothing.
        assert_eq!(
            clip_polyline(&[(10.0, 0.0), (10.0, 100.0)], R),
            vec![vec![(10.0, 10.0), (10.0, 60.0)]]
        );
        assert!(clip_polyline(&[(0.0, 0.0), (5.0, 100.0)], R).is_empty());
        assert!(clip_polyline(&[(0.0, 0.0)], R).is_empty());
    }

    #[test]
    fn drawing_stays_in_the_area_and_is_deterministic() {
        let draw = || {
            let mut fig = Figure::new(600, 400).unwrap();
            let mut panels = [Axes::new(
                "errors",
                Axis::log(1e-3, 10.0, "time").with_unit("s"),
                Axis::log(1e-5, 1.0, "error"),
            )];
            let mut legend = Legend::default();
            let shapes = [
                Shape::Circle,
                Shape::Square,
                Shape::Diamond,
                Shape::Triangle,
                Shape::Cross,
            ];
            for (i, &shape) in shapes.iter().enumerate() {
                let m = Marker {
                    shape,
                    color: [200, 40, 40],
                    size: 4.0,
                };
                legend.push(Sample::Marker(m), format!("method {i}"));
            }
            let line = Line {
                color: [40, 80, 200],
                width: 1.5,
                dash: Some(4.0),
            };
            legend.push(Sample::Line(line), "frontier");
            let header = Header {
                title: "Error against time".into(),
                parts: vec![],
            };
            let lay = fig.layout(&header, &mut panels, &legend, Aspect::Fill);
            fig.draw(&lay, &panels, &legend, |f, k| {
                let ax = &panels[k];
                for (i, e) in legend.entries.iter().enumerate() {
                    if let Sample::Marker(m) = e.sample {
                        let t = 1e-2 * pow(3.0, i);
                        // The last point is outside the range: left out.
                        f.markers(ax, &[(t, 1e-3 / t), (t, 0.5), (1e3, 1e-2)], m);
                    }
                }
                // Through a value the log axis cannot place, and beyond it.
                f.line(
                    ax,
                    &[
                        (1e-4, 1.0),
                        (0.01, 0.1),
                        (1.0, 0.0),
                        (1.0, 1e-3),
                        (100.0, 1e-4),
                    ],
                    line,
                );
            });
            (fig.into_rgb(), panels[0].area)
        };
        let (img, area) = draw();
        assert_eq!(img, draw().0);
        // Red marker pixels only inside the area (markers near its edge
        // may overhang by their radius).
        let red = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0 == [200, 40, 40]);
        let mut n = 0;
        for (x, y, _) in red {
            let (x, y) = (x as f32, y as f32);
            let in_area = x >= area.x - 5.0
                && x <= area.right() + 5.0
                && y >= area.y - 5.0
                && y <= area.bottom() + 5.0;
            let in_legend = y > area.bottom() + 30.0;
            assert!(in_area || in_legend, "({x}, {y})");
            n += 1;
        }
        assert!(n > 50, "{n}");
    }

    fn pow(b: f64, i: usize) -> f64 {
        (0..i).fold(1.0, |p, _| p * b)
    }
}
