#!/usr/bin/env bash
# All the tests: the Rust workspace, then the Python package, built into a
# virtual environment (.venv, made on first use with maturin, numpy, pytest
# and matplotlib from PyPI) and tested against the CLI binary the first step
# built. Arguments are passed to pytest.
set -euo pipefail
cd "$(dirname "$0")"
cargo test --profile ci --workspace
python_tests() {
  local venv="${SMOLSED_VENV:-.venv}"
  if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
  fi
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet "maturin>=1.7,<2" "numpy>=1.21" "pytest>=7" "matplotlib>=3.5"
  # the extension is built by maturin in a target directory of its own
  CARGO_TARGET_DIR="$PWD/target/python" "$venv/bin/python" -m pip install --quiet ./python
  SMOLSED_BIN="$PWD/target/ci/smolsed" "$venv/bin/python" -m pytest -q python/tests "$@"
}
python_tests "$@"
