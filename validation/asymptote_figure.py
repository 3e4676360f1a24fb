#!/usr/bin/env python3
"""The local d_f(m) of every size on one axis per α (the paper's fig. 3
right, 62 500 … 1.6·10⁷ rods), from the finite-size case's work directory
and the 1.6·10⁷-rod runs made outside it (`smolsed validate asymptote`
draws the same data as its figures `local_df_alpha_A`, every point; this
script leaves out points with σ > 0.3, as the paper does).

    python3 validation/asymptote_figure.py FINITE_SIZE_WORK OUT.png \\
        --runs 0.55 'DIR_A/*' --runs 0.6 'DIR_B/*' --runs 0.65 'DIR_C/*'

FINITE_SIZE_WORK is `WORK/finite-size` of `smolsed validate finite-size`
(its points `nN/alpha-A-nN/fractal.csv`); each `--runs A GLOB` names the
one-run directories of the largest size at α = A (each analysed:
`fractal.csv`, `exponents.json`). The largest size is shown as the mean
over its runs of the local d_f per pair of factor-2 bins ± the runs'
standard error (row i of every run, while their masses agree within √2),
as the case combines them. With `--df-alpha RESULTS OUT2.png` it also draws d_f
against α over 0 ≤ α ≤ 1 (the paper's fig. 4), as the case's `df_alpha_all`
does: the d_f claims of RESULTS/{finite-size,alpha-below-half,
alpha-above-two-thirds,df-alpha}/verdict.json (value ± sigma; results of
builds before the verdicts carried numbers are passed over), the largest
size's local d_f between its two largest well-filled bins, eq. 11's
max[2, 1/(1 − α)] (3 above ⅔) and the paper's 2.05 ± 0.1 (α = 0.5) and
2.2 ± 0.1 (α = 0.55). Needs matplotlib.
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
    """Row i of every run is the same pair of bins (they start at the same
    smallest mass); rows are combined while the runs' masses agree within
    a factor sqrt(2) and every run has them, as the case does."""
    tables = [fractal(Path(d) / "fractal.csv") for d in dirs]
    out = []
    n = len(tables)
    for i in range(min(len(t) for t in tables)):
        ms = [t[i][0] for t in tables]
        if n < 2 or max(ms) > math.sqrt(2) * min(ms):
            break
        m = sum(ms) / n
        df = sum(t[i][1] for t in tables) / n
        se = math.sqrt(sum((t[i][1] - df) ** 2 for t in tables) / (n - 1) / n)
        out.append((m, df, se))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("finite_size", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--runs", nargs=2, action="append", metavar=("ALPHA", "GLOB"), required=True)
    ap.add_argument("--df-alpha", nargs=2, metavar=("RESULTS", "OUT"), type=Path)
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
    if args.df_alpha:
        df_against_alpha(plt, args.df_alpha[0], args.df_alpha[1], alphas)


def top_bin(dirs: list[str]) -> tuple[float, float, float]:
    """The combined local d_f the case judges: at the largest mass below
    0.8 x the smallest top of the runs' default windows (`df_window`, whose
    bins hold >= 1000 clusters each) known to 0.1/3 over the runs."""
    import json

    top = min(json.load(open(Path(d) / "exponents.json"))["df_window"][1] for d in dirs)
    filled = [r for r in combined(dirs) if r[0] < 0.8 * top]
    known = [r for r in filled if r[2] <= 0.1 / 3]
    return (known or filled)[-1]


def df_against_alpha(plt, results: Path, out: Path, alphas) -> None:
    import json

    groups: dict[str, list[tuple[float, float, float]]] = {}
    for case in ["df-alpha", "finite-size", "alpha-below-half", "alpha-above-two-thirds"]:
        f = results / case / "verdict.json"
        if not f.is_file():
            continue
        data = json.load(open(f))
        if not isinstance(data, dict):
            continue
        for v in data["verdicts"]:
            parts = v["id"].split("/")
            if len(parts) < 2 or not parts[1].startswith("alpha=") or v.get("value") is None:
                continue
            a, rest = float(parts[1][6:]), parts[2:]
            if rest == [] and case == "df-alpha":
                label = "df-alpha (the paper's 250 000 rods)"
            elif rest == ["df"]:
                label = case
            elif len(rest) == 2 and rest[1] == "df" and rest[0].startswith("n="):
                label = f"finite-size, {rest[0][2:]} rods"
            else:
                continue
            groups.setdefault(label, []).append((a, v["value"], v.get("sigma") or 0.0))
    groups["1.6·10⁷ rods: the local d_f the asymptote case judges"] = [
        (a, *top_bin(dirs)[1:]) for a, dirs in alphas
    ]
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for label, pts in sorted(groups.items()):
        pts.sort()
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts], fmt="o",
                    ms=4, capsize=2, label=label)
    grid = [k / 200 for k in range(201)]
    ax.plot(grid, [3.0 if a > 2 / 3 else max(2.0, 1 / (1 - a)) for a in grid], "--",
            color="grey", label="eq. 11: max[2, 1/(1 − α)], 3 above ⅔")
    ax.errorbar([0.5, 0.55], [2.05, 2.2], [0.1, 0.1], fmt="D", color="black", capsize=3,
                label="paper (simulation)")
    ax.set_xlabel("α")
    ax.set_ylabel("d_f")
    ax.set_title("d_f against α, every size")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
