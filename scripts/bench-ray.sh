#!/usr/bin/env bash
# Benchmark of the sharded evaluation on Ray: the same `ocean-nav eval` with 1 and with 2
# workers on one local Ray with 2 CPUs, started once (python -m ocean_nav.distributed bench:
# the same shards in both runs, the 1-worker run one shard at a time), checks that both wrote
# the same files, and prints both times, their ratio (goal: >= 1.8x on 2 quiet cores for a suite
# of at least a minute), the time outside the tasks, and the CPU time of the tasks, of Ray's own
# processes and of the driver.
#
#   scripts/bench-ray.sh                          # the default: the four artificial suites, 200 trials x 5 methods + T*
#   scripts/bench-ray.sh --repeat 3 --            # the same, each worker count 3 times in turn, the fastest counts
#   scripts/bench-ray.sh --fresh-ray --           # a Ray start in each run, counted in its time
#   scripts/bench-ray.sh --without-ray --         # then the same runs as local processes, Ray shut down: the machine's own ratio
#   scripts/bench-ray.sh --patterns vortex --trials 2 --real none --methods straight   # a quick check
#
# Arguments replace the default `ocean-nav eval` arguments (never --out: the script sets it).
# Needs the release binaries (cargo build --release --all-features, or a cargo test build) and
# Ray in .venv (scripts/setup.sh). Run it on a quiet machine: it uses every core.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
target="${CARGO_TARGET_DIR:-$PWD/target}/release"
export OCEAN_NAV_BIN_DIR="${OCEAN_NAV_BIN_DIR:-$target}"
if [ -z "${OCEAN_NAV_LIB:-}" ]; then
  if [ -f "$target/deps/libocean_nav.so" ]; then export OCEAN_NAV_LIB="$target/deps/libocean_nav.so"; else export OCEAN_NAV_LIB="$target/libocean_nav.so"; fi
fi
export PYTHONPATH="$PWD/bindings/python${PYTHONPATH:+:$PYTHONPATH}"
[ -x "$OCEAN_NAV_BIN_DIR/ocean-nav" ] || { echo "bench-ray: no $OCEAN_NAV_BIN_DIR/ocean-nav; build first (cargo build --release --all-features)" >&2; exit 1; }

# Options before `--` go to the benchmark (--repeat R, --fresh-ray, --without-ray, --shards K, --workers 1,2);
# the rest, or everything without `--`, are the `ocean-nav eval` arguments.
bench=()
if [[ " $* " == *" -- "* ]]; then
  while [ "$1" != "--" ]; do bench+=("$1"); shift; done
  shift
fi
if [ $# -gt 0 ]; then args=("$@"); else args=(--real none --seed 2024 --pictures 0); fi
out="${BENCH_OUT:-out/bench-ray}"
echo "== python -m ocean_nav.distributed bench ${bench[*]:-} --out $out -- ${args[*]}" >&2
exec .venv/bin/python -m ocean_nav.distributed bench ${bench[@]+"${bench[@]}"} --out "$out" -- "${args[@]}"
