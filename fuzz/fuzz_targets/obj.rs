//! cargo-fuzz target `obj`: `obj::check` on every input (see
//! `fuzz/checks/obj.rs` for what it checks).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks/common.rs"]
#[allow(dead_code)]
mod common;
#[path = "../checks/obj.rs"]
mod obj;

fuzz_target!(|data: &[u8]| obj::check(data));
