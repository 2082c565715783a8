//! cargo-fuzz target `raster`: `raster::check` on every input (see
//! `fuzz/checks/raster.rs` for what it checks).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks/common.rs"]
#[allow(dead_code)]
mod common;
#[path = "../checks/raster.rs"]
mod raster;

fuzz_target!(|data: &[u8]| raster::check(data));
