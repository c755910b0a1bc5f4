#!/usr/bin/env bash
# Benchmark of the sharded evaluation on Ray: the same `ocean-nav eval` with 1 and with 2 local
# Ray workers (python -m ocean_nav.distributed eval --workers N), checks that both wrote the
# same files, and prints both times and their ratio (goal: >= 1.8x on 2 quiet cores for a suite
# of at least a minute).
#
#   scripts/bench-ray.sh                          # the default: the four artificial suites, 200 trials x 5 methods + T*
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

if [ $# -gt 0 ]; then args=("$@"); else args=(--real none --seed 2024 --pictures 0); fi
out="${BENCH_OUT:-out/bench-ray}"
rm -rf "$out"
mkdir -p "$out"
for workers in 1 2; do
  echo "== $workers worker(s): python -m ocean_nav.distributed eval --workers $workers -- ${args[*]}" >&2
  .venv/bin/python -m ocean_nav.distributed eval --workers "$workers" --timings "$out/timings-$workers.json" \
    -- "${args[@]}" --out "$out/eval-$workers" > "$out/stdout-$workers.txt"
done
if diff -r -q "$out/eval-1" "$out/eval-2" > /dev/null; then same="identical"; else same="DIFFERENT"; fi
.venv/bin/python - "$out" "$same" "${args[*]}" <<'EOF'
import json, sys
out, same, args = sys.argv[1], sys.argv[2], sys.argv[3]
t1, t2 = (json.load(open(f"{out}/timings-{w}.json")) for w in (1, 2))
print(f"sharded ocean-nav eval {args}: {t1['units']} trial units in {t1['shards']} / {t2['shards']} shards; outputs of the two runs {same}")
print("| workers | total s | Ray start s | shards s | merge s | sum of task times s |")
print("|---|---|---|---|---|---|")
for w, t in ((1, t1), (2, t2)):
    print(f"| {w} | {t['total_s']:.1f} | {t['ray_start_s']:.1f} | {t['shards_s']:.1f} | {t['merge_s']:.1f} | {sum(t['shard_task_s']):.1f} |")
print(f"ratio 1 worker / 2 workers: total {t1['total_s'] / t2['total_s']:.2f}x, "
      f"without the Ray start {(t1['total_s'] - t1['ray_start_s']) / (t2['total_s'] - t2['ray_start_s']):.2f}x, "
      f"shards phase {t1['shards_s'] / t2['shards_s']:.2f}x")
if same != "identical":
    sys.exit("the outputs of the 1- and 2-worker runs differ")
EOF
