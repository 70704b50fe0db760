//! The fuzz targets' logic, shared by `fuzz/fuzz_targets/*.rs` (through `#[path]`) and by the
//! replay of saved inputs in `tests/fuzz_regressions.rs`: each target is one function from
//! bytes to the public API, which asserts the invariants itself.
#![allow(dead_code, unreachable_pub)]

pub mod check;
pub mod dh;
pub mod input;
pub mod sizes;
pub mod solve;
pub mod urdf;
