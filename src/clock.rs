//! Wall-clock instants for the renderer's timings ([`crate::Stats`]),
//! which never reach a pixel.
//!
//! On every platform with a clock this is `std::time::Instant`. On
//! `wasm32-unknown-unknown` std has none (`Instant::now` panics there), so
//! every instant is the same and every duration zero: the timings read 0
//! and the browser page measures the render itself.
//!
//! What it does not do: time anything, or give any other clock.

#[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
pub(crate) use std::time::Instant;

/// An instant of no clock: all are equal.
#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Instant;

#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
impl Instant {
    /// The one instant.
    pub(crate) fn now() -> Instant {
        Instant
    }

    /// Always zero.
    pub(crate) fn elapsed(&self) -> std::time::Duration {
        std::time::Duration::ZERO
    }
}

#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
impl std::ops::Sub for Instant {
    type Output = std::time::Duration;

    /// Always zero.
    fn sub(self, _: Instant) -> std::time::Duration {
        std::time::Duration::ZERO
    }
}
