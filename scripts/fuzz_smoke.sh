#!/usr/bin/env bash
# Bounded smoke run of the FMI 2.0 and FMI 3.0 C-API fuzz targets (fuzz/README.md), called by `cargo fmu test`:
# each target replays its committed seed corpus (fuzz/corpus/<target>/) and then mutates from it,
# for HOVERLOAD_FUZZ_SMOKE_RUNS executions (default 10000) or 15 s, whichever comes first. Any crash,
# sanitizer report, leak, oracle violation or timeout fails it (the input is in fuzz/artifacts/).
#
# It runs only with HOVERLOAD_FUZZ_SMOKE=1 (.ci/run sets it), and then requires cargo-fuzz: the
# sanitizer build of the targets takes about 2 minutes from scratch (about 20 s of fuzzing
# after that), too slow for every local `cargo fmu test`.
set -euo pipefail
cd "$(dirname "$0")/.."

runs="${HOVERLOAD_FUZZ_SMOKE_RUNS:-10000}"
if [ "${HOVERLOAD_FUZZ_SMOKE:-0}" != 1 ]; then
    echo "fuzz smoke: skipped (set HOVERLOAD_FUZZ_SMOKE=1 to run it, as .ci/run does; fuzz/README.md)"
    exit 0
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "fuzz smoke: cargo-fuzz is not installed: cargo install cargo-fuzz --version 0.13.2 --locked" >&2
    exit 1
fi

# cargo fuzz passes nightly-only flags (-Zsanitizer=address); the toolchain here is stable.
export RUSTC_BOOTSTRAP=1
cd fuzz
start=$(date +%s)
cargo fuzz build >/dev/null 2>fuzz-build.log || { cat fuzz-build.log >&2; exit 1; }
rm -f fuzz-build.log
echo "fuzz smoke: built the targets in $(( $(date +%s) - start )) s"

status=0
for t in fmi2_controller fmi2_plant fmi2_probe fmi3_controller me_plant; do
    work=$(mktemp -d)
    log=$(mktemp)
    t0=$(date +%s)
    # -close_fd_mask=2: the FMU's stderr notes (NULL component, ...) are noise here; libFuzzer's
    # own report still comes through. Reproduce a failure without it (command below).
    if cargo fuzz run "$t" "$work" "corpus/$t" -- -runs="$runs" -max_total_time=15 -timeout=10 \
        -close_fd_mask=2 -print_final_stats=1 >"$log" 2>&1; then
        execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
        cov=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)
        echo "fuzz smoke: $t: $execs executions, $cov, 0 crashes ($(( $(date +%s) - t0 )) s)"
    else
        status=1
        echo "fuzz smoke: $t FAILED; reproduce with:" >&2
        echo "  cd fuzz && RUSTC_BOOTSTRAP=1 cargo fuzz run $t <the artifact below>" >&2
        grep -v '^ \{3,\}' "$log" | tail -40 >&2
    fi
    rm -rf "$work" "$log"
done
exit $status
