"""The Python package's overhead against the CLI, measured side by side.

    python validation/python_overhead.py [REPEATS]

(with the package installed, e.g. `.venv/bin/python`, after `./test.sh` or
`pip install ./python`, and the CLI built by `cargo build --release`).

Prints, as medians of REPEATS alternating repetitions:
* a whole `smolsed run` process against `smolsed.run()` in a running
  interpreter, for the default run and a fully discrete 1000-mass run;
* the ODE's table build (`run.json` solver.stats.table_seconds, summed over
  the grid's growth) with the built-in diffsed kernel (scaled tables, and
  the full pair tables) against the same kernel as a numpy callable (full
  pair tables), and the whole solve.
"""

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import smolsed

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / "target" / "release" / "smolsed"
REPEATS = int(sys.argv[1]) if len(sys.argv) > 1 else 9


def cli_seconds(args):
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        subprocess.run([str(BIN), "run", *args, "--out", f"{d}/r"], check=True, capture_output=True)
        return time.perf_counter() - t0


def py_seconds(kw):
    t0 = time.perf_counter()
    smolsed.run(**kw)
    return time.perf_counter() - t0


def diffsed(alpha):
    df = max(2.0, 1 / (1 - alpha))
    a, b = alpha - 1 / df, 1 / df

    def k(x, y):
        return np.abs(x**a - y**a) * (x**b + y**b) ** 2

    return k


cases = [
    ("default run", [], {}),
    ("discrete 1000 masses, sum kernel to t = 1",
     ["--kernel", "sum", "--init", "monodisperse", "--exact-below", "1000", "--max-mass", "1000", "--times", "1"],
     dict(kernel="sum", init="monodisperse", exact_below=1000, max_mass=1000, times=[1.0])),
]
print(f"{'case':44} {'CLI process':>12} {'Python call':>12} {'overhead':>10}")
for name, args, kw in cases:
    c, p = [], []
    for _ in range(REPEATS):
        c.append(cli_seconds(args))
        p.append(py_seconds(kw))
    mc, mp = statistics.median(c), statistics.median(p)
    print(f"{name:44} {mc * 1e3:10.1f} ms {mp * 1e3:10.1f} ms {100 * (mp / mc - 1):+9.1f}%")

print()
print(f"{'kernel':28} {'tables':>10} {'whole solve':>12}")
# the built-in kernel takes the scaled tables; a callable (no degree of
# homogeneity) the full pair tables, which the built-in gives with
# discrete_sums="tables"
for label, kw in [
    ("built-in diffsed (scaled)", {}),
    ("built-in diffsed, full tables", dict(discrete_sums="tables")),
    ("numpy callable diffsed", dict(kernel=diffsed(0.55))),
]:
    tab, tot = [], []
    for _ in range(REPEATS):
        r = smolsed.run(**kw)
        st = r.parameters["solver"]["stats"]
        tab.append(st["table_seconds"])
        tot.append(st["wall_seconds"])
    print(f"{label:28} {statistics.median(tab) * 1e3:8.1f} ms {statistics.median(tot) * 1e3:10.1f} ms")
