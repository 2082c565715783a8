//! cargo-fuzz target `png`: `png::check` on every input (see
//! `fuzz/checks/png.rs` for what it checks).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks/common.rs"]
#[allow(dead_code)]
mod common;
#[path = "../checks/png.rs"]
mod png;

fuzz_target!(|data: &[u8]| png::check(data));
