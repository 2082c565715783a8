//! cargo-fuzz target `scene`: `scene::check` on every input (see
//! `fuzz/checks/scene.rs` for what it checks).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks/common.rs"]
#[allow(dead_code)]
mod common;
#[path = "../checks/scene.rs"]
mod scene;

fuzz_target!(|data: &[u8]| scene::check(data));
