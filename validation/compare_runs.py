#!/usr/bin/env python3
"""Bin by bin between two fully discrete runs (validation/README.md, issue 14).

    python3 validation/compare_runs.py RUN_A RUN_B [FLOOR] [KMAX]

For each output (the i-th of A against the i-th of B), over the masses
k <= min(len A, len B, KMAX) where either count exceeds FLOOR (default
1e-30): the largest relative difference |a - b| / max(|a|, |b|), the mass it
is at and the number of bins compared. Reads distribution.csv of each run
(column `count`); standard library only.
"""

import csv
import sys


def load(run):
    by_t = {}
    with open(f"{run}/distribution.csv", newline="") as f:
        for row in csv.DictReader(f):
            by_t.setdefault(float(row["t"]), []).append(float(row["count"]))
    times = sorted(by_t)
    return times, [by_t[t] for t in times]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    ta, a = load(sys.argv[1])
    tb, b = load(sys.argv[2])
    floor = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-30
    kmax = int(sys.argv[4]) if len(sys.argv) > 4 else None
    for i, (x, y) in enumerate(zip(a, b)):
        n = min(len(x), len(y), kmax or len(x))
        worst, at, bins = 0.0, 0, 0
        for k in range(n):
            if abs(x[k]) > floor or abs(y[k]) > floor:
                bins += 1
                d = abs(x[k] - y[k]) / max(abs(x[k]), abs(y[k]))
                if d > worst:
                    worst, at = d, k + 1
        print(
            f"output {i}: t = {ta[i]:.6f} / {tb[i]:.6f}: {bins} bins with n > {floor:g}, "
            f"worst relative difference {worst:.2e} at k = {at}"
        )


if __name__ == "__main__":
    main()
