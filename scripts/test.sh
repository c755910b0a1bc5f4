#!/usr/bin/env bash
# Runs every test: Rust unit and integration tests (including the C ABI, header and examples),
# then the Python tests. Does its own set-up first.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
source scripts/env.sh

echo "== cargo test (release profile, all features)"
cargo test --release --all-features --all-targets --no-fail-fast
echo "== cargo test --doc"
cargo test --release --all-features --doc

if compgen -G "bindings/*/tests/test_*.py" > /dev/null || compgen -G "tests/python/test_*.py" > /dev/null; then
  echo "== pytest"
  # The Python bindings load the library the cargo run above built and tested (cargo test
  # leaves it in target/release/deps; the copy in target/release is cargo build's, maybe stale).
  export OCEAN_NAV_LIB="${CARGO_TARGET_DIR:-$PWD/target}/release/deps/libocean_nav.so"
  # The binaries the same run built (bindings/python/tests/test_distributed.py runs a sharded
  # `ocean-nav eval` and Ray training episodes on a local Ray with 2 workers against them).
  export OCEAN_NAV_BIN_DIR="${CARGO_TARGET_DIR:-$PWD/target}/release"
  set +e
  .venv/bin/python -m pytest -q $(ls -d bindings/python/tests bindings/matlab/tests tests/python 2>/dev/null)
  rc=$?
  set -e
  # 5 = no tests collected: not a failure of the code.
  if [ $rc -ne 0 ] && [ $rc -ne 5 ]; then exit $rc; fi
fi
