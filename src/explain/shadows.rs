//! Explaining shadows (in progress).
use super::Explanation;
use crate::error::{Error, Location, Result};
use crate::scene::Scene;

/// What to look up.
#[derive(Debug, Clone, Copy, Default)]
pub struct ShadowProbe {
    /// The light.
    pub light: Option<usize>,
    /// The pixel.
    pub pixel: Option<(u32, u32)>,
}

/// Explains shadows.
pub fn explain_shadows(_scene: &Scene, _probe: &ShadowProbe, _name: &str) -> Result<Explanation> {
    Err(Error::input(
        Location::default().field("--stage"),
        "not yet",
    ))
}
