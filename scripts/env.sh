# Sourced by the scripts: puts the project's tools on the environment.
export PATH="$PWD/.venv/bin:$PATH"
if [ -f .venv/onnxruntime-path ] && [ -z "${ORT_DYLIB_PATH:-}" ]; then
  ORT_DYLIB_PATH="$(cat .venv/onnxruntime-path)"
  export ORT_DYLIB_PATH
fi
# Tests and benchmarks share the release profile, so one build serves both.
export CARGO_TERM_COLOR=never
