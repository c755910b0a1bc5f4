#!/usr/bin/env bash
# The main job: builds the library and runs the C examples on analytic and real data.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
source scripts/env.sh

cargo build --release --quiet
lib_dir="${CARGO_TARGET_DIR:-$PWD/target}/release"
# The library's soname is libocean_nav.so.MAJOR (build.rs): give the in-tree copy that name too.
soname=$(readelf -d "$lib_dir/libocean_nav.so" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
if [ -n "$soname" ]; then ln -sf libocean_nav.so "$lib_dir/$soname"; fi
mkdir -p build/examples
for src in examples-c/*.c; do
  exe="build/examples/$(basename "${src%.c}")"
  cc -std=c99 -Wall -Wextra -Wpedantic -Werror -Iinclude "$src" -o "$exe" -L"$lib_dir" -locean_nav -Wl,-rpath,"$lib_dir" -lm
  echo "== $exe"
  "$exe"
done
