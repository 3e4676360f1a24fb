#!/usr/bin/env python3
"""The local d_f(m) of every size on one axis per α (the paper's fig. 3
right, 62 500 … 1.6·10⁷ rods), from the finite-size case's work directory
and the 1.6·10⁷-rod runs, drawn as `smolsed validate asymptote` draws it
(its figures `local_df_alpha_A`) when both are in one work root.

    python3 validation/asymptote_figure.py FINITE_SIZE_WORK OUT.png \\
        --runs 0.55 'DIR_A/*' --runs 0.6 'DIR_B/*' --runs 0.65 'DIR_C/*'

FINITE_SIZE_WORK is `WORK/finite-size` of `smolsed validate finite-size`
(its points `nN/alpha-A-nN/fractal.csv`); each `--runs A GLOB` names the
one-run directories of the largest size at α = A (each analysed:
`fractal.csv`, `exponents.json`). The largest size is shown as the mean
over its runs of the local d_f per factor-2 bin ± the runs' standard error
(bins matched by round(2 log₂ m), bins every run has), as the case
combines them. Needs matplotlib.
"""

from __future__ import annotations

import argparse
import csv
import glob
import math
from pathlib import Path


def fractal(path: Path) -> list[tuple[float, float, float]]:
    with open(path) as f:
        return [(float(r["m"]), float(r["df"]), float(r["df_err"])) for r in csv.DictReader(f)]


def combined(dirs: list[str]) -> list[tuple[float, float, float]]:
    bins: dict[int, list[tuple[float, float]]] = {}
    for d in dirs:
        for m, df, _ in fractal(Path(d) / "fractal.csv"):
            bins.setdefault(round(2 * math.log2(m)), []).append((m, df))
    out = []
    for k in sorted(bins):
        v = bins[k]
        if len(v) != len(dirs):
            continue
        n = len(v)
        m = sum(x[0] for x in v) / n
        df = sum(x[1] for x in v) / n
        se = math.sqrt(sum((x[1] - df) ** 2 for x in v) / (n - 1) / n)
        out.append((m, df, se))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("finite_size", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--runs", nargs=2, action="append", metavar=("ALPHA", "GLOB"), required=True)
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    alphas = [(float(a), sorted(glob.glob(g))) for a, g in args.runs]
    fig, axes = plt.subplots(1, len(alphas), figsize=(5 * len(alphas), 4.2), sharey=True)
    for ax, (a, dirs) in zip(axes, alphas):
        sizes = sorted(
            (int(p.name[1:]), p) for p in args.finite_size.glob("n*") if p.name[1:].isdigit()
        )
        for n, p in sizes:
            point = p / f"alpha-{a:.3f}-n{n}" / "fractal.csv"
            if point.is_file():
                rows = [r for r in fractal(point) if r[2] <= 0.3]
                ax.errorbar([r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows],
                            fmt="o", ms=3, capsize=2, label=f"{n:,} rods".replace(",", " "))
        rows = [r for r in combined(dirs) if r[2] <= 0.3]
        ax.errorbar([r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows], fmt="s",
                    ms=4, capsize=2, color="black",
                    label=f"1.6·10⁷ rods, mean of {len(dirs)} runs ± SE")
        theory = 1 / (1 - a)
        ax.axhline(theory, ls="--", color="grey", label=f"1/(1 − α) = {theory:.3f}")
        ax.set_xscale("log")
        ax.set_xlabel("mass m (total rod length)")
        ax.set_title(f"α = {a}")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("local d_f = d ln m / d ln R_g")
    axes[0].legend(fontsize=7)
    fig.suptitle("Local fractal dimension, every size (points with σ > 0.3 not drawn, as in the paper)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
