#!/usr/bin/env python3
"""The cirrus figures of the report card, from particle run directories.

    python3 validation/cirrus_figures.py local-df RUN OUT.png
    python3 validation/cirrus_figures.py fall-speed RUN OUT.png

local-df: the local d_f(m) of a crossover run (RUN/fractal.csv, after
`smolsed analyze RUN`) with its bootstrap error, against eq. 11 of the paper
at the run's own α_local(m) (RUN/fall_speed.csv): max[2, 1/(1 − α_local)]
for α_local ≤ 2/3, 3 above.

fall-speed: the fall speed against the maximum dimension of the clusters
of a physical run (RUN/fall_speed.csv: `d_m`, `v_m_s`, the factor-2 mass
bins of the recorded clusters) against the fall-speed relation Locatelli &
Hobbs (1974, J. Geophys. Res. 79, 2185) give for aggregates of unrimed
radiating assemblages of plates, side planes, bullets and columns,
V = 0.69 D^0.41 (V in m/s, D in mm, measured over 0.2 <= D <= 3 mm), drawn
over its measured range. Prints the ratio at each bin inside it.

Needs numpy and matplotlib (the test extras of the Python package).
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path


def columns(path: Path) -> dict[str, list[float]]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) if r[k] != "" else float("nan") for r in rows] for k in rows[0]}


def eq11(alpha: float) -> float:
    return 3.0 if alpha > 2.0 / 3.0 else max(2.0, 1.0 / (1.0 - alpha))


def local_df(run: Path, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fr = columns(run / "fractal.csv")
    fs = columns(run / "fall_speed.csv")
    lm, al = np.log(fs["m"]), np.array(fs["alpha_local"])
    m = np.array(fr["m"])
    a = np.interp(np.log(m), lm, al)
    theory = np.array([eq11(x) for x in a])
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(m, fr["df"], yerr=fr["df_err"], fmt="o", ms=3, label="particles: local $d_f(m)$")
    ax.plot(m, theory, "-", label=r"eq. 11 at $\alpha_{local}(m)$")
    ax.set_xscale("log")
    ax.set_xlabel("m (monomer masses)")
    ax.set_ylabel("$d_f$")
    ax.set_ylim(1.5, 3.4)
    ax.legend()
    import json

    law = json.loads((run / "run.json").read_text())["parameters"].get("fall_speed") or {}
    x1 = law.get("best_number")
    ax.set_title(f"particles, crossover fall speed, $X_1$ = {x1:g}" if x1 else str(run.name))
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    for x, d, e, t, aa in zip(m, fr["df"], fr["df_err"], theory, a):
        print(f"m {x:10.1f}  d_f {d:6.3f} ± {e:5.3f}  alpha_local {aa:5.3f}  eq. 11 {t:5.3f}")


def fall_speed(run: Path, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fs = columns(run / "fall_speed.csv")
    d = np.array(fs["d_m"]) * 1e3
    v = np.array(fs["v_m_s"])
    ok = np.isfinite(d) & np.isfinite(v)
    dd = np.geomspace(0.2, 3.0, 50)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(d[ok], v[ok], "o-", ms=3, label="particles: clusters' v(D)")
    ax.plot(dd, 0.69 * dd**0.41, "k--", label="Locatelli & Hobbs 1974: $0.69 D^{0.41}$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("D (mm)")
    ax.set_ylabel("v (m/s)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    for x, y in zip(d[ok], v[ok]):
        if 0.2 <= x <= 3.0:
            print(f"D {x:6.3f} mm  v {y:6.3f} m/s  LH74 {0.69 * x**0.41:6.3f}  ratio {y / (0.69 * x**0.41):5.3f}")


def main() -> None:
    if len(sys.argv) != 4 or sys.argv[1] not in ("local-df", "fall-speed"):
        sys.exit(__doc__)
    what, run, out = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
    for name in ("fall_speed.csv",) + (("fractal.csv",) if what == "local-df" else ()):
        if not (run / name).is_file():
            sys.exit(f"error: {run / name} is missing (a particle run, then `smolsed analyze {run}`)")
    (local_df if what == "local-df" else fall_speed)(run, out)


if __name__ == "__main__":
    main()
