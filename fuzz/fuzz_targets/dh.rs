//! A D-H robot built from the bytes into the D-H loader.
//! The logic lives in `crates/mikp-core/tests/fuzzing`, shared with the replay of saved inputs
//! in `crates/mikp-core/tests/fuzz_regressions.rs`.
#![no_main]

#[path = "../../crates/mikp-core/tests/fuzzing/mod.rs"]
mod fuzzing;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = fuzzing::dh::load(data);
});
