#!/usr/bin/env bash
# Runs every test: Rust unit and integration tests (including the C ABI, header and examples),
# then the Python tests. Does its own set-up first.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
source scripts/env.sh

echo "== cargo test (release profile, all features)"
cargo test --release --all-features --all-targets
echo "== cargo test --doc"
cargo test --release --all-features --doc

if compgen -G "bindings/*/tests/test_*.py" > /dev/null || compgen -G "tests/python/test_*.py" > /dev/null; then
  echo "== pytest"
  # The Python bindings load the library the cargo run above built (cargo test leaves it in
  # target/release/deps; this build, with the same features, only copies it up).
  cargo build --release --all-features --lib --quiet
  export OCEAN_NAV_LIB="${CARGO_TARGET_DIR:-$PWD/target}/release/libocean_nav.so"
  set +e
  .venv/bin/python -m pytest -q $(ls -d bindings/python/tests bindings/matlab/tests tests/python 2>/dev/null)
  rc=$?
  set -e
  # 5 = no tests collected: not a failure of the code.
  if [ $rc -ne 0 ] && [ $rc -ne 5 ]; then exit $rc; fi
fi
