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
combines them. With `--df-alpha RESULTS OUT2.png` it also draws d_f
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
    """The combined local d_f between the two largest bins with >= 1000
    clusters in every run: below 0.8 x the smallest top of the runs'
    default windows (`df_window`), as the case takes it."""
    import json

    top = min(json.load(open(Path(d) / "exponents.json"))["df_window"][1] for d in dirs)
    return [r for r in combined(dirs) if r[0] < 0.8 * top][-1]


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
    groups["1.6·10⁷ rods: local d_f at the largest well-filled mass"] = [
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
