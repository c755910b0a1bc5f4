#!/usr/bin/env bash
# Builds the Python wheel of ocean-nav: a manylinux platform wheel that carries libocean_nav.so
# (the default build has libnetcdf, HDF5 and zlib inside it, built from source; auditwheel bundles
# and renames whatever else it links, e.g. the system's libnetcdf of a --no-default-features
# build), so `pip install` of it needs nothing from the system but glibc.
#
#   scripts/build-wheel.sh [--lib PATH] [--out DIR]
#
# --lib: the built library to ship (default: $OCEAN_NAV_LIB, else target/release/libocean_nav.so
#        from `cargo build --release --all-features --lib`, which reuses the test build's
#        artefacts); --out: where the wheel goes (default dist/). Prints the wheel's path last.
# Needs the pinned tools of requirements-dev.txt in .venv (setuptools, wheel, auditwheel, patchelf).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
lib="${OCEAN_NAV_LIB:-}"
out="$root/dist"
while [ $# -gt 0 ]; do
  case "$1" in
    --lib) lib="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "build-wheel: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
python="${PYTHON:-$root/.venv/bin/python}"
if [ -z "$lib" ]; then
  # scripts/env.sh: the CMake >= 3.26 that building libnetcdf and HDF5 from source needs.
  (source scripts/env.sh && cargo build --release --all-features --lib >&2)
  lib="${CARGO_TARGET_DIR:-$root/target}/release/libocean_nav.so"
fi
[ -f "$lib" ] || { echo "build-wheel: no library at $lib" >&2; exit 1; }
mkdir -p "$out"
out=$(cd "$out" && pwd)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# A clean copy of the package (no caches, no test files) and a stripped copy of the library:
# the debug information stays in the build tree.
mkdir -p "$work/src"
cp -r bindings/python/ocean_nav bindings/python/setup.py bindings/python/pyproject.toml bindings/python/README.md "$work/src/"
find "$work/src" -name '__pycache__' -prune -exec rm -rf {} +
strip --strip-debug -o "$work/libocean_nav.so" "$lib"

OCEAN_NAV_LIB="$work/libocean_nav.so" "$python" -m pip wheel --no-deps --no-build-isolation --no-index -q -w "$work/raw" "$work/src" >&2
raw=$(ls "$work"/raw/*.whl)
# auditwheel picks the oldest manylinux policy the library's symbols allow, copies the
# libraries it needs that are not part of that policy into ocean_nav.libs/ and points the
# library's RPATH there.
PATH="$(dirname "$python"):$PATH" "$python" -m auditwheel repair --strip -w "$work/repaired" "$raw" >&2
wheel=$(ls "$work"/repaired/*.whl)
rm -f "$out/$(basename "$wheel")"
mv "$wheel" "$out/"
echo "$out/$(basename "$wheel")"
