//! Caller sizes and magnitudes (counts zero, tiny or near 2^64; values huge, tiny, subnormal,
//! zero) through the batch, solve, plan, dense-sampling, path-metric and stability entry points.
//! The logic lives in `crates/mikp-core/tests/fuzzing`, shared with the replay of saved inputs
//! in `crates/mikp-core/tests/fuzz_regressions.rs`.
#![no_main]

#[path = "../../crates/mikp-core/tests/fuzzing/mod.rs"]
mod fuzzing;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = fuzzing::sizes::run(data);
});
