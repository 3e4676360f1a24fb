#!/usr/bin/env bash
# All the tests: the Rust workspace, then the Python package, built into a
# virtual environment (.venv, made on first use; maturin, numpy, pytest,
# matplotlib and the test extras (xarray, netCDF4, pandas, dask, tqdm) from
# PyPI, installed only when missing)
# and tested against the CLI binary the first step built. Arguments are
# passed to pytest.
set -euo pipefail
cd "$(dirname "$0")"
cargo test --profile ci --workspace
python_tests() {
  local venv="${SMOLSED_VENV:-.venv}"
  if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
  fi
  local py="$venv/bin/python"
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
  # the extension is built by maturin in the workspace's target directory and
  # ci profile (release without LTO), reusing every library the Rust tests
  # compiled (python/Cargo.toml says how), with the venv's maturin (no build
  # isolation, so nothing is fetched again)
  PATH="$(cd "$venv/bin" && pwd):$PATH" MATURIN_PEP517_ARGS="--profile ci" \
    "$py" -m pip install --quiet --no-build-isolation --force-reinstall --no-deps ./python
  SMOLSED_BIN="$PWD/target/ci/smolsed" "$py" -m pytest -q python/tests "$@"
}
python_tests "$@"
