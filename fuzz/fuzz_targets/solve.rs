//! A random problem on the NAO or a small tree, solved; a claimed success is checked by
//! fresh forward kinematics.
//! The logic lives in `crates/mikp-core/tests/fuzzing`, shared with the replay of saved inputs
//! in `crates/mikp-core/tests/fuzz_regressions.rs`.
#![no_main]

#[path = "../../crates/mikp-core/tests/fuzzing/mod.rs"]
mod fuzzing;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = fuzzing::solve::run(data);
});
