#!/usr/bin/env bash
# Installs what ocean-nav needs on a fresh Debian machine with Rust and a C compiler:
# Debian packages (when missing) and the Python test tools in .venv/ (pinned versions).
# Idempotent: a second run only checks.
set -euo pipefail
cd "$(dirname "$0")/.."

# libnetcdf and HDF5 are built from source by cargo (feature static-netcdf, with the PyPI CMake
# below): no libnetcdf-dev. netcdf-bin (ncgen) writes the tests' files; valgrind runs the C tests.
debian_packages=(netcdf-bin pkg-config cmake g++ make fonts-dejavu-core protobuf-compiler octave liboctave-dev valgrind)
missing=()
for p in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  python3 -m venv .venv
fi
stamp=.venv/.requirements-installed
if [ ! -f "$stamp" ] || ! cmp -s requirements-dev.txt "$stamp"; then
  echo "setup: installing Python tools into .venv (requirements-dev.txt)"
  .venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip
  .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements-dev.txt
  cp requirements-dev.txt "$stamp"
fi

# ONNX Runtime for the library's policy inference: the shared library the onnxruntime wheel ships.
ort_lib=$(ls .venv/lib/python3*/site-packages/onnxruntime/capi/libonnxruntime.so* 2>/dev/null | head -n 1 || true)
if [ -n "$ort_lib" ]; then
  echo "$(cd "$(dirname "$ort_lib")" && pwd)/$(basename "$ort_lib")" > .venv/onnxruntime-path
fi
