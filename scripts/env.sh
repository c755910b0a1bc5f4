# Sourced by the scripts: puts the project's tools on the environment.
export PATH="$PWD/.venv/bin:$PATH"
if [ -f .venv/onnxruntime-path ] && [ -z "${ORT_DYLIB_PATH:-}" ]; then
  ORT_DYLIB_PATH="$(cat .venv/onnxruntime-path)"
  export ORT_DYLIB_PATH
fi
# Tests and benchmarks share the release profile, so one build serves both.
export CARGO_TERM_COLOR=never
# The static NetCDF/HDF5 build (netcdf-src, hdf5-metno-src) needs CMake >= 3.26: the pinned
# PyPI cmake (requirements-dev.txt), which the `cmake` crate finds through CMAKE.
if [ -x "$PWD/.venv/bin/cmake" ] && [ -z "${CMAKE:-}" ]; then
  export CMAKE="$PWD/.venv/bin/cmake"
fi
