#!/usr/bin/env bash
# All the tests: the Rust workspace and the Python package, the latter built
# into a virtual environment (.venv, made on first use; maturin, numpy,
# pytest, matplotlib and the test extras (xarray, netCDF4, pandas, dask, tqdm)
# from PyPI, installed only when missing) and tested against the CLI binary
# the Rust build made. Arguments are passed to pytest.
#
# The order keeps both cores busy: the Python environment is made while the
# Rust tests compile; the extension is then built, reusing the libraries the
# Rust tests compiled; then the Rust tests and the Python tests run side by
# side, the Python tests' output shown when both are done. The exit status is
# non-zero if either fails.
set -euo pipefail
cd "$(dirname "$0")"
venv="${SMOLSED_VENV:-.venv}"
py="$venv/bin/python"
log="target/test-logs"
mkdir -p "$log"
# an interrupted run leaves nothing running behind it
trap 'kill $(jobs -p) 2>/dev/null || true' EXIT

python_environment() {
  if [ ! -x "$py" ]; then
    python3 -m venv "$venv"
  fi
  if ! "$py" -c "import maturin, numpy, pytest, matplotlib" >/dev/null 2>&1; then
    "$py" -m pip install --quiet --upgrade pip
    "$py" -m pip install --quiet "maturin>=1.7,<2" "numpy>=1.21" "pytest>=7" "matplotlib>=3.5"
  fi
  # the optional libraries the notebook tests use (python/pyproject.toml's
  # test extra), installed once; without them those tests skip
  if ! "$py" -c "import xarray, netCDF4, pandas, dask.distributed, tqdm" >/dev/null 2>&1; then
    "$py" -m pip install --quiet "xarray>=2022.6" "netCDF4>=1.6" "pandas>=1.4" \
      "dask[distributed]>=2022.6" "tqdm>=4.60"
  fi
}

python_environment >"$log/python-environment.txt" 2>&1 &
environment=$!
if ! cargo test --profile ci --workspace --no-run; then
  wait "$environment" || true
  exit 1
fi
if ! wait "$environment"; then
  cat "$log/python-environment.txt" >&2
  echo "test.sh: the Python environment ($venv) could not be made; pip's output is above" >&2
  exit 1
fi

# the extension is built by maturin in the workspace's target directory and
# ci profile (release without LTO), reusing every library the Rust tests
# compiled (python/Cargo.toml says how), with the venv's maturin (no build
# isolation, so nothing is fetched again)
PATH="$(cd "$venv/bin" && pwd):$PATH" MATURIN_PEP517_ARGS="--profile ci" \
  "$py" -m pip install --quiet --no-build-isolation --force-reinstall --no-deps ./python

SMOLSED_BIN="$PWD/target/ci/smolsed" "$py" -m pytest -q python/tests "$@" \
  >"$log/pytest.txt" 2>&1 &
python_tests=$!
rust=0
cargo test --profile ci --workspace || rust=$?
python=0
wait "$python_tests" || python=$?
echo
echo "Python tests (python/tests):"
cat "$log/pytest.txt"
if [ "$rust" -ne 0 ] || [ "$python" -ne 0 ]; then
  echo "test.sh: failed: Rust tests exit $rust, Python tests exit $python" >&2
  exit 1
fi
