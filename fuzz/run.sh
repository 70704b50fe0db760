#!/usr/bin/env bash
# Runs every mikp-core fuzz target (or those named) for a bounded time each. Not run in CI.
#
#   fuzz/run.sh                      # each target for 60 s
#   FUZZ_SECONDS=600 fuzz/run.sh solve dh
#
# Needs cargo-fuzz (`cargo install cargo-fuzz`); the stable toolchain does the nightly-only
# sanitizer build with RUSTC_BOOTSTRAP=1. Corpora grow in fuzz/corpus/<target>, seeded from the
# saved inputs in crates/mikp-core/tests/data/fuzz/<target>.
#
# A crash (panic, failed invariant, timeout of FUZZ_TIMEOUT s on one input, or running out of
# memory) stops the target and leaves the input in fuzz/artifacts/<target>/. To reproduce it:
#
#   RUSTC_BOOTSTRAP=1 cargo fuzz run <target> fuzz/artifacts/<target>/crash-...   # from fuzz/
#
# or, without the fuzzing build, copy the file into crates/mikp-core/tests/data/fuzz/<target>/
# and run `cargo test -p mikp-core --test fuzz_regressions`, which replays every saved input
# through the same code (crates/mikp-core/tests/fuzzing) and is where a fixed crash stays as a
# regression test.
set -euo pipefail

cd "$(dirname "$0")"
seconds=${FUZZ_SECONDS:-60}
timeout=${FUZZ_TIMEOUT:-10}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(urdf urdf_structured dh solve sizes)
fi
export RUSTC_BOOTSTRAP=1
# One build for all targets; optimised with debug assertions (cargo-fuzz's default).
cargo fuzz build
status=0
for target in "${targets[@]}"; do
    corpus=corpus/$target
    mkdir -p "$corpus"
    seeds=../crates/mikp-core/tests/data/fuzz/$target
    dirs=("$corpus")
    [ -d "$seeds" ] && dirs+=("$seeds")
    # The raw URDF target also starts from the real files the tests load.
    if [ "$target" = urdf ]; then
        cp ../crates/mikp-core/tests/data/*.urdf "$corpus"/
    fi
    echo "== $target: ${seconds}s"
    # Seed directories after the first are read, never written.
    if ! cargo fuzz run "$target" "${dirs[@]}" -- \
        -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb=2048 -print_final_stats=1; then
        echo "== $target: crashed, see fuzz/artifacts/$target/"
        status=1
    fi
done
exit $status
