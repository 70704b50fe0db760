//! Mostly-valid URDF text generated from the bytes into the URDF loader.
//! The logic lives in `crates/mikp-core/tests/fuzzing`, shared with the replay of saved inputs
//! in `crates/mikp-core/tests/fuzz_regressions.rs`.
#![no_main]

#[path = "../../crates/mikp-core/tests/fuzzing/mod.rs"]
mod fuzzing;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = fuzzing::urdf::structured(data);
});
