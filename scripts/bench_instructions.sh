#!/usr/bin/env bash
# Instructions per iteration of each case of benches/summary.rs, counted by valgrind's callgrind
# (noise-free, unlike times on a shared machine): Ir(N2) - Ir(N1) over N2 - N1 iterations, so the
# set-up both runs share cancels. Needs valgrind and the built libraries (cargo fmu build,
# cargo build --release -p probe-fmu). See BENCHMARKS.md.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)" >&2; exit 2; }
cargo bench -q -p hoverload --bench summary --no-run 2>/dev/null
bin=$(cargo bench -p hoverload --bench summary --no-run 2>&1 | sed -n 's/.*Executable .*(\(.*\))/\1/p' | tail -1)
n1=${N1:-2000}
n2=${N2:-12000}
ir() {
  HOVERLOAD_BENCH_ONLY="$1" HOVERLOAD_BENCH_ITERS="$2" \
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" --bench 2>&1 |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
for case in \
  "controller: plain law::sample+advance" \
  "controller: plain Model::do_step" \
  "controller: C ABI set3+doStep+get4" \
  "probe: C ABI set3+doStep+get4" \
  "plant: plain Model::do_step 1 ms" \
  "plant: C ABI set1+doStep(1 ms)+get2" \
  "controller: get+setFMUstate" \
  "plant: get+setFMUstate" \
  "controller: size+serialize+deserialize" \
  "plant: size+serialize+deserialize"; do
  a=$(ir "$case" "$n1")
  b=$(ir "$case" "$n2")
  printf '%-44s %6d instructions/iteration\n' "$case" $(((b - a) / (n2 - n1)))
done
