#!/usr/bin/env bash
# The main job: builds the library, runs the C examples (a real ROMS forecast file loaded and
# sampled, an iLQR plan through it, the minimum travel time, missions through the paper's
# patterns, the learned policy flying closed-loop), then a short seeded evaluation on the paper's
# patterns and on three areas of the real file, with tables and pictures in out/demo-eval/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
source scripts/env.sh

cargo build --release --quiet --features eval
lib_dir="${CARGO_TARGET_DIR:-$PWD/target}/release"
# The library's soname is libocean_nav.so.MAJOR (build.rs): give the in-tree copy that name too.
soname=$(readelf -d "$lib_dir/libocean_nav.so" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
if [ -n "$soname" ]; then ln -sf libocean_nav.so "$lib_dir/$soname"; fi
mkdir -p build/examples
for src in examples-c/*.c; do
  name=$(basename "${src%.c}")
  if [ "$name" = policy_mission ] && [ ! -f models/policy.onnx ]; then
    echo "== $name: skipped, no trained model at models/policy.onnx yet (see README, Training)"
    continue
  fi
  exe="build/examples/$name"
  cc -std=c99 -Wall -Wextra -Wpedantic -Werror -Iinclude "$src" -o "$exe" -L"$lib_dir" -locean_nav -Wl,-rpath,"$lib_dir" -lm
  echo "== $exe"
  "$exe"
done

methods="ilqr-mpc,time-optimal,straight,compensating"
if [ -f models/policy.onnx ]; then methods="policy,$methods"; fi
echo "== ocean-nav eval (short: 10 trials per pattern, 5 per real area; the full suite is in the README)"
"${CARGO_TARGET_DIR:-$PWD/target}/release/ocean-nav" eval --trials 10 --real-trials 5 --methods "$methods" --out out/demo-eval --quiet
