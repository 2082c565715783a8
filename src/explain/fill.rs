//! The frames of `scanline explain --object N --triangle M`: a zoomed
//! pixel grid showing the scanline fill of one polygon step by step.
//!
//! ```text
//!  1 the scene          the triangle outlined in the finished image
//!  2 projection         snapped vertices, outcodes, clipping, the area
//!                       sign and the culling decision
//!  3 edge table         the edges, their scan-line ranges, the path the
//!                       fill takes (walk or division-free small path)
//!  4 … scan lines       per scan line: the active edge list with each
//!                       exact crossing q + r/d, the span, the pixel
//!                       centres tested, the top-left rule where a centre
//!                       lies on an edge, depth tests, interpolated values
//!  n summary            every fragment, passed or failed
//! ```
//!
//! A culled, degenerate, rejected or empty polygon gets frames saying why
//! (and, for a culled one, what the fill would have covered). Long fills
//! show several scan lines per frame, so an explanation has at most
//! [`MAX_LINE_FRAMES`] scan-line frames; every scan line is still listed.
//!
//! This file makes the frames, one function each, in order; the grid is
//! drawn by module `grid`, the plots under it by `plot`, the text panels
//! by `panels`. Nothing here computes what the fill does: that is the
//! story's (module `story`).

mod grid;
mod panels;
mod plot;

use glam::DVec2;

use self::grid::{px, Grid, State};
use self::panels::{
    clip_panel, edge_table_panel, intro_panel, line_panel, screen_panel, summary_panel,
};
use super::draw::{self, Panel, AREA, FAIL, SCAN, STRIP};
use super::frames::Frames;
use super::story::Story;
use super::Explanation;
use crate::error::Result;
use crate::overlay::Canvas;
use crate::raster::{Trace, TraceLine};
use crate::scene::Scene;

/// The most frames of scan lines; longer fills group lines.
pub const MAX_LINE_FRAMES: usize = 32;

/// What every frame of one explanation draws from.
struct Ctx<'a> {
    scene: &'a Scene,
    s: &'a Story,
    grid: Grid,
    before: image::RgbImage,
    after: image::RgbImage,
    /// Fragment colours through the display stage.
    frag_rgb: Vec<[u8; 3]>,
    /// The scene's label.
    name: &'a str,
}

/// Makes the frames.
pub fn frames(scene: &Scene, s: &Story, name: &str) -> Result<Explanation> {
    let ctx = Ctx::new(scene, s, name);
    let mut out = Frames::new();
    ctx.scene_frame(&mut out)?;
    ctx.projection_frame(&mut out)?;
    let Some(trace) = &s.trace else {
        // Rejected (or nothing left after clipping): three more frames.
        ctx.rejected_frames(&mut out)?;
        return Ok(out.finish());
    };
    ctx.edge_table_frame(&mut out, trace)?;
    if let Some(why) = s.culled {
        ctx.culled_frames(&mut out, trace, why)?;
        return Ok(out.finish());
    }
    if trace.lines.is_empty() {
        ctx.no_line_frame(&mut out, trace)?;
    } else {
        ctx.line_frames(&mut out, trace)?;
    }
    ctx.summary_frame(&mut out, trace)?;
    Ok(out.finish())
}

impl<'a> Ctx<'a> {
    fn new(scene: &'a Scene, s: &'a Story, name: &'a str) -> Ctx<'a> {
        let (w, h) = (scene.image.width, scene.image.height);
        let grid = Grid::new(s, w, h);
        let colors: Vec<[f32; 3]> = s.fragments.iter().map(|f| f.color).collect();
        let frag_rgb = if colors.is_empty() {
            Vec::new()
        } else {
            s.after
                .display
                .apply(colors.len() as u32, 1, &colors)
                .to_rgb8()
                .pixels()
                .map(|p| p.0)
                .collect()
        };
        Ctx {
            scene,
            s,
            grid,
            before: s.before.to_rgb8(),
            after: s.after.to_rgb8(),
            frag_rgb,
            name,
        }
    }

    /// A frame showing the finished image (no grid) in the picture area.
    fn image_frame(&self, title: &str) -> Result<Canvas> {
        let mut c = draw::frame(title)?;
        draw::draw_image(&mut c, &self.after, AREA)?;
        Ok(c)
    }

    /// Frame 1, the scene: the polygon and the zoomed region outlined in
    /// the finished image.
    fn scene_frame(&self, out: &mut Frames) -> Result<()> {
        let s = self.s;
        let title = format!("the scene: object {}, triangle {}", s.object, s.triangle);
        let mut c = draw::frame(&title)?;
        let area = (
            AREA.0,
            AREA.1,
            AREA.2,
            AREA.3 + STRIP.3 + (STRIP.1 - AREA.1 - AREA.3),
        );
        let (ix, iy, k) = draw::draw_image(&mut c, &self.after, area)?;
        let to = |v: DVec2| (ix + v.x as f32 * k, iy + v.y as f32 * k);
        if !s.poly.is_empty() {
            let mut pts: Vec<(f32, f32)> = s.poly.iter().map(|p| to(px(p.0))).collect();
            pts.push(pts[0]);
            c.polyline(&pts, [255, 60, 200, 255], 2.0, None);
            let g = &self.grid;
            let (a, b) = (
                to(DVec2::new(g.x0 as f64, g.y0 as f64)),
                to(DVec2::new((g.x0 + g.cols) as f64, (g.y0 + g.rows) as f64)),
            );
            c.stroke_rect(
                a.0 - 2.0,
                a.1 - 2.0,
                b.0 - a.0 + 4.0,
                b.1 - a.1 + 4.0,
                SCAN,
                1.0,
            );
        }
        let mut p = Panel::default();
        intro_panel(&mut p, self.scene, s, self.name);
        p.head("what follows");
        p.text("projection and snapping to the 1/256-pixel grid; clipping and back-face culling; the edge table; then the fill, scan line by scan line: the active edge list, the span, the pixel centres, the top-left rule, the depth test and the interpolated values; last, every pixel the polygon produced.");
        if !s.poly.is_empty() {
            p.dim("magenta: the polygon; cyan: the zoomed region");
        }
        out.push(c, p, 2500, &title);
        Ok(())
    }

    /// Frame 2: projection, clipping and culling.
    fn projection_frame(&self, out: &mut Frames) -> Result<()> {
        let s = self.s;
        let title = "projection, clipping and culling".to_string();
        let mut c = if s.poly.is_empty() {
            self.image_frame(&title)?
        } else {
            self.grid_frame(&title, &State::plain(false))?
        };
        let mut p = Panel::default();
        clip_panel(&mut p, s);
        if !s.poly.is_empty() {
            screen_panel(&mut p, s);
        }
        if s.poly.is_empty() {
            c.label(
                AREA.0 as i32 + 8,
                AREA.1 as i32 + 8,
                1,
                "nothing of the triangle reaches the screen",
                [255, 120, 110],
            );
        }
        out.push(c, p, 3000, &title);
        Ok(())
    }

    /// A rejected triangle (or nothing left after clipping): the clip
    /// volume, the fill with nothing to do, and the summary.
    fn rejected_frames(&self, out: &mut Frames) -> Result<()> {
        let mut p = Panel::default();
        p.head("the clip volume");
        p.text("near: w ≥ near, far: w ≤ far (w the distance along the view axis)");
        p.text("guard band: |x| ≤ g·w and |y| ≤ g·w keep every snapped coordinate within ±2^21 pixels, so no vertex with w ≤ 0 is divided and nothing overflows");
        p.text("geometry inside the guard band but off screen is not clipped: the fill discards it per scan line and span");
        let c = self.image_frame("the clip volume")?;
        out.push(c, p, 3000, "the clip volume");
        let mut p = Panel::default();
        p.head("the fill");
        p.text("no polygon: no edge table, no scan line, no pixel");
        let c = self.image_frame("the fill: nothing to do")?;
        out.push(c, p, 2000, "the fill: nothing to do");
        let mut p = Panel::default();
        intro_panel(&mut p, self.scene, self.s, self.name);
        p.head("summary");
        p.push("rejected by clipping: 0 pixels", FAIL);
        let c = self.image_frame("summary")?;
        out.push(c, p, 4000, "summary");
        Ok(())
    }

    /// Frame 3: the edge table.
    fn edge_table_frame(&self, out: &mut Frames, trace: &Trace) -> Result<()> {
        let title = "the edge table".to_string();
        let c = self.grid_frame(&title, &State::plain(true))?;
        let mut p = Panel::default();
        edge_table_panel(&mut p, self.s, trace, self.grid.cropped);
        out.push(c, p, 3500, &title);
        Ok(())
    }

    /// A culled polygon: what the fill would have covered (hatched), and
    /// the summary.
    fn culled_frames(&self, out: &mut Frames, trace: &Trace, why: &str) -> Result<()> {
        let s = self.s;
        let title = "what the fill would have covered".to_string();
        let c = self.grid_frame(
            &title,
            &State {
                ghost: true,
                ..State::plain(true)
            },
        )?;
        let mut p = Panel::default();
        p.head("not filled");
        p.push(format!("the polygon is {why}"), FAIL);
        p.text(format!(
            "had it been drawn, the fill would have covered {} pixels (hatched) on {} scan lines",
            trace
                .spans()
                .iter()
                .map(|(_, a, b)| (b - a) as usize)
                .sum::<usize>(),
            trace.lines.len()
        ));
        if s.area2 > 0 {
            p.dim("a one-sided object's back faces cannot be seen from outside a closed surface: culling them halves the work");
        }
        out.push(c, p, 3500, &title);
        let mut p = Panel::default();
        intro_panel(&mut p, self.scene, s, self.name);
        p.head("summary");
        p.push("culled: 0 pixels written", FAIL);
        let c = self.grid_frame("summary", &State::plain(false))?;
        out.push(c, p, 4000, "summary");
        Ok(())
    }

    /// Frame 4 when the bounding box holds no pixel centre: no scan line.
    fn no_line_frame(&self, out: &mut Frames, trace: &Trace) -> Result<()> {
        let title = "the fill: no scan line".to_string();
        let c = self.grid_frame(&title, &State::plain(true))?;
        let mut p = Panel::default();
        p.head("no pixel centre inside");
        p.text(format!(
            "scan lines {}..{}, columns {}..{}: the bounding box holds no pixel centre, so the fill returns at once (most triangles of a finely tessellated mesh end here)",
            trace.rows.0, trace.rows.1, trace.cols.0, trace.cols.1
        ));
        out.push(c, p, 3000, &title);
        Ok(())
    }

    /// Frames 4 …: the scan lines, one frame per line, or per group of
    /// lines when there are more than [`MAX_LINE_FRAMES`].
    fn line_frames(&self, out: &mut Frames, trace: &Trace) -> Result<()> {
        let s = self.s;
        // Only the scan lines the zoomed grid shows (all of them unless the
        // polygon is cropped): a line's text is about cells one can see.
        let g = &self.grid;
        let lo = trace.lines.partition_point(|l| l.row < g.y0);
        let hi = trace.lines.partition_point(|l| l.row < g.y0 + g.rows);
        let lines = &trace.lines[lo..hi.max(lo)];
        if lines.is_empty() {
            return self.no_line_frame(out, trace);
        }
        let per = lines.len().div_ceil(MAX_LINE_FRAMES);
        let groups: Vec<&[TraceLine]> = lines.chunks(per).collect();
        let mut shown = s
            .fragments
            .iter()
            .take_while(|f| i64::from(f.row) < lines[0].row)
            .count();
        for (gi, group) in groups.iter().enumerate() {
            let last = group[group.len() - 1].row;
            let done = s
                .fragments
                .iter()
                .take_while(|f| i64::from(f.row) <= last)
                .count();
            let now = &s.fragments[shown..done];
            let title = if group.len() == 1 {
                format!("scan line {} ({}/{})", group[0].row, gi + 1, groups.len())
            } else {
                format!(
                    "scan lines {}..={} ({}/{})",
                    group[0].row,
                    last,
                    gi + 1,
                    groups.len()
                )
            };
            let mut c = self.grid_frame(
                &title,
                &State {
                    filled: done,
                    lines: group,
                    ghost: false,
                    edges: false,
                },
            )?;
            self.strip(&mut c, shown..done);
            let mut p = Panel::default();
            line_panel(&mut p, s, trace, group, now);
            if lines.len() < trace.lines.len() {
                p.dim(format!(
                    "(the grid shows scan lines {}..={} of {}..={}; the others are filled the same way)",
                    lines[0].row,
                    lines[lines.len() - 1].row,
                    trace.lines[0].row,
                    trace.lines[trace.lines.len() - 1].row
                ));
            }
            out.push(c, p, if group.len() == 1 { 900 } else { 1100 }, &title);
            shown = done;
        }
        Ok(())
    }

    /// The last frame, the summary: every fragment on the grid and in the
    /// plots.
    fn summary_frame(&self, out: &mut Frames, trace: &Trace) -> Result<()> {
        let s = self.s;
        let title = "summary".to_string();
        let mut c = self.grid_frame(
            &title,
            &State {
                filled: s.fragments.len(),
                ..State::plain(false)
            },
        )?;
        self.strip(&mut c, 0..s.fragments.len());
        let mut p = Panel::default();
        intro_panel(&mut p, self.scene, s, self.name);
        summary_panel(&mut p, s, trace);
        out.push(c, p, 4000, &title);
        Ok(())
    }
}
