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

if compgen -G "bindings/python/tests/test_*.py" > /dev/null || compgen -G "tests/python/test_*.py" > /dev/null; then
  echo "== pytest"
  set +e
  .venv/bin/python -m pytest -q $(ls -d bindings/python/tests tests/python 2>/dev/null)
  rc=$?
  set -e
  # 5 = no tests collected: not a failure of the code.
  if [ $rc -ne 0 ] && [ $rc -ne 5 ]; then exit $rc; fi
fi
