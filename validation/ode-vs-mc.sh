#!/usr/bin/env bash
# ODE against Monte Carlo for the diffsed kernel (self-consistent d_f, rods)
# at alpha = 0.45, 0.55, 0.65: t, M0 and the binned distribution at
# s = 20, 50, 150, 400, as deviations in units of the MC standard error.
#   bash validation/ode-vs-mc.sh [particles] [runs] > validation/results/ode-vs-mc.md
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
bin=target/release/smolsed
particles=${1:-100000}
runs=${2:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
s=20,50,150,400
echo "MC: $particles particles × $runs runs. z = (ODE − MC)/SE(MC); bins: those with MC count > 0 and SE > 0."
echo
echo "| α | s | t ODE | t MC ± SE | z(t) | M0 ODE | M0 MC ± SE | z(M0) | bins | max \|z\| over bins | bins with \|z\| > 3 |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for a in 0.45 0.55 0.65; do
  "$bin" run --alpha "$a" --s-values "$s" --out "$work/ode-$a" >/dev/null
  "$bin" mc --alpha "$a" --s-values "$s" --particles "$particles" --runs "$runs" --out "$work/mc-$a" >/dev/null
  awk -F, -v a="$a" '
    FNR == 1 { file++; next }
    file == 1 { ot[FNR-1] = $1; om0[FNR-1] = $2; os[FNR-1] = $5 }
    file == 2 { mt[FNR-1] = $1; mm0[FNR-1] = $2; m0se[FNR-1] = $6; tse[FNR-1] = $10; idx[$1] = FNR-1 }
    file == 3 { oc[$1 "," $2] = $6 }
    file == 4 { k = idx[$1]; if ($6 > 0 && $8 > 0) { key = ot[k] "," $2; z = (oc[key] - $6) / $8; if (z < 0) z = -z;
                 nb[k]++; if (z > zmax[k]) zmax[k] = z; if (z > 3) n3[k]++ } }
    END { for (k = 1; k <= 4; k++) printf "| %s | %g | %.4f | %.4f ± %.4f | %+.2f | %.5f | %.5f ± %.5f | %+.2f | %d | %.2f | %d |\n",
            a, os[k], ot[k], mt[k], tse[k], (ot[k]-mt[k])/tse[k], om0[k], mm0[k], m0se[k], (om0[k]-mm0[k])/m0se[k], nb[k], zmax[k], n3[k] }
  ' "$work/ode-$a/moments.csv" "$work/mc-$a/moments.csv" "$work/ode-$a/distribution.csv" "$work/mc-$a/distribution.csv"
done
