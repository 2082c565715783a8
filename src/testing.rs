//! Test helpers shared by the unit tests of several modules: fixed-seed
//! pseudo-random numbers, so a test's inputs are the same on every run
//! and platform.
//!
//! What it does not do: anything outside `cfg(test)`.

/// xorshift (13, 7, 17): the next number in [0, 1) from `state`.
pub(crate) fn xorshift(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// xorshift64*: the next number in [0, 1) from `state`.
pub(crate) fn xorshift_star(state: &mut u64) -> f64 {
    *state ^= *state >> 12;
    *state ^= *state << 25;
    *state ^= *state >> 27;
    (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
}
