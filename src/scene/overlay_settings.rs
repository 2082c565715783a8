//! The overlay settings: the scene's `[overlay]` table and the `--overlay`
//! list of the command line, as plain data.

use crate::error::{Error, Location, Result};

/// What the wireframe does with lines the z-buffer hides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HiddenLines {
    /// Leave them out (hidden-line removal by the z-buffer). Default.
    #[default]
    Remove,
    /// Draw them dashed and fainter.
    Dashed,
    /// Draw every line alike (no depth test).
    Show,
}

/// Which triangle edges the wireframe draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Edges {
    /// Every edge of every triangle after tessellation. Default.
    #[default]
    All,
    /// Only creases and boundaries: edges whose two triangles are not
    /// coplanar (their face normals differ by more than 0.5°), or that
    /// bound one triangle. A cube shows its 12 edges, not its diagonals.
    Creases,
}

/// `[overlay]`: what is drawn over the rendered image (module `overlay`).
/// Everything is off by default; nothing is computed for what is off.
#[derive(Debug, Clone, PartialEq)]
pub struct OverlaySettings {
    /// `wireframe`: triangle edges as anti-aliased lines. Default false.
    pub wireframe: bool,
    /// `hidden_lines = "remove" | "dashed" | "show"`. Default remove.
    pub hidden_lines: HiddenLines,
    /// `edges = "all" | "creases"`. Default all.
    pub edges: Edges,
    /// `normals`: vertex normals as arrows at the visible vertices.
    /// Default false.
    pub normals: bool,
    /// `face_normals`: geometric normals as arrows at the centroids of the
    /// visible front faces. Default false.
    pub face_normals: bool,
    /// `normal_length`: arrow length in world units, > 0. Default `None`:
    /// 4% of the diagonal of the scene's bounding box.
    pub normal_length: Option<f64>,
    /// `lights`: light gizmos (position, direction, spot cone, area
    /// outline and emitters), labelled `L0`, `L1`, …. Default false.
    pub lights: bool,
    /// `axes`: the camera's orientation: a triad in the bottom-left corner
    /// showing the world axes X, Y, Z as this camera sees them, and the
    /// eye position and field of view. Default false.
    pub axes: bool,
    /// `bounds`: each object's bounding box (its object-space box under the
    /// model matrix), labelled with the object's index. Default false.
    pub bounds: bool,
    /// `masks`: each shadow-casting light's mask as a tint of its own
    /// colour where the light does not reach. Default false.
    pub masks: bool,
    /// `depth`: the image replaced by its depth buffer, near bright and
    /// far dark through a colour ramp, with a legend of distances.
    /// Default false.
    pub depth: bool,
    /// `labels`: text labels on gizmos, boxes and legends. Default true.
    pub labels: bool,
    /// `line_width`: stroke width in pixels, in (0, 16]. Default 1.
    pub line_width: f64,
}

impl Default for OverlaySettings {
    fn default() -> Self {
        OverlaySettings {
            wireframe: false,
            hidden_lines: HiddenLines::Remove,
            edges: Edges::All,
            normals: false,
            face_normals: false,
            normal_length: None,
            lights: false,
            axes: false,
            bounds: false,
            masks: false,
            depth: false,
            labels: true,
            line_width: 1.0,
        }
    }
}

/// The names `--overlay` accepts, with what each turns on.
pub const OVERLAY_NAMES: &[(&str, &str)] = &[
    ("wireframe", "triangle edges, hidden lines removed"),
    ("hidden", "triangle edges, hidden lines dashed"),
    (
        "creases",
        "only crease and boundary edges (turns on wireframe)",
    ),
    ("normals", "vertex normals"),
    ("face-normals", "face normals"),
    ("lights", "light gizmos"),
    ("axes", "the camera's axes"),
    ("bounds", "bounding boxes"),
    ("masks", "shadow-mask tint per light"),
    ("depth", "depth visualisation"),
    ("no-labels", "no text labels"),
    (
        "none",
        "turn off everything the scene's [overlay] turned on",
    ),
];

impl OverlaySettings {
    /// Whether anything is drawn at all.
    #[must_use]
    pub fn any(&self) -> bool {
        self.wireframe
            || self.normals
            || self.face_normals
            || self.lights
            || self.axes
            || self.bounds
            || self.masks
            || self.depth
    }

    /// Turns on one overlay by its `--overlay` name (see [`OVERLAY_NAMES`]).
    pub fn enable(&mut self, name: &str) -> Result<()> {
        match name.trim() {
            "wireframe" => self.wireframe = true,
            "hidden" => {
                self.wireframe = true;
                self.hidden_lines = HiddenLines::Dashed;
            }
            "creases" => {
                self.wireframe = true;
                self.edges = Edges::Creases;
            }
            "normals" => self.normals = true,
            "face-normals" | "face_normals" => self.face_normals = true,
            "lights" => self.lights = true,
            "axes" => self.axes = true,
            "bounds" => self.bounds = true,
            "masks" => self.masks = true,
            "depth" => self.depth = true,
            "no-labels" => self.labels = false,
            "none" => *self = OverlaySettings::default(),
            other => {
                let names: Vec<&str> = OVERLAY_NAMES.iter().map(|(n, _)| *n).collect();
                return Err(Error::input(
                    Location::default().field("--overlay"),
                    format!(
                        "unknown overlay {other:?} (expected one of {})",
                        names.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Turns on every overlay of a comma-separated list, in order.
    pub fn enable_list(&mut self, list: &str) -> Result<()> {
        list.split(',')
            .filter(|s| !s.trim().is_empty())
            .try_for_each(|name| self.enable(name))
    }

    /// Checks the numbers (`normal_length`, `line_width`) by the rules the
    /// scene parser applies at their lines.
    pub fn validate(&self) -> Result<()> {
        let fail = |field: &str, message: String| {
            Err(Error::input(
                Location::default().field(format!("overlay.{field}")),
                message,
            ))
        };
        if let Some(message) = self.normal_length.and_then(normal_length_rule) {
            return fail("normal_length", message);
        }
        if let Some(message) = line_width_rule(self.line_width) {
            return fail("line_width", message);
        }
        Ok(())
    }
}

/// `normal_length`: finite and > 0.
pub(crate) fn normal_length_rule(len: f64) -> Option<String> {
    super::display_settings::check_positive(len)
}

/// `line_width`: in (0, 16] pixels.
pub(crate) fn line_width_rule(v: f64) -> Option<String> {
    (!(v > 0.0 && v <= 16.0)).then(|| format!("must be in (0, 16], got {v}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_turn_things_on() {
        let mut s = OverlaySettings::default();
        assert!(!s.any());
        s.enable_list("wireframe, normals,lights").unwrap();
        assert!(s.wireframe && s.normals && s.lights && !s.masks);
        s.enable("none").unwrap();
        assert!(!s.any());
        s.enable("creases").unwrap();
        assert!(s.wireframe && s.edges == Edges::Creases);
        let e = s.enable("wirefram").unwrap_err().to_string();
        assert!(
            e.starts_with("--overlay: unknown overlay \"wirefram\""),
            "{e}"
        );
    }

    #[test]
    fn numbers_are_checked() {
        let s = OverlaySettings {
            line_width: 0.0,
            ..OverlaySettings::default()
        };
        assert!(s.validate().is_err());
        let s = OverlaySettings {
            normal_length: Some(-1.0),
            ..OverlaySettings::default()
        };
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("overlay.normal_length"));
    }
}
