#!/usr/bin/env bash
# The mean-field tau(alpha): diffsed ODE with the self-consistent d_f, rods,
# to s = 1e5 on the default grid (B = 20) and on B = 40, each analysed with
# `smolsed analyze`. Prints a markdown table. Needs only the built binary.
#   bash validation/tau-alpha.sh > validation/results/tau-alpha.md
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
bin=target/release/smolsed
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
key() { grep "\"$2\":" "$1/exponents.json" | head -1 | sed 's/.*: //; s/,$//; s/"//g'; }
echo "| α | d_f | B | τ ± err (x ∈ [3/s, 10⁻²]) | small-x shape | x_max | λ_growth | w | p_λ | τ_predicted | θ | δ |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for a in 0.40 0.45 0.50 0.55 0.60 0.65; do
  for b in 20 40; do
    d="$work/a$a-b$b"
    if ! err=$("$bin" run --alpha "$a" --bins-per-decade "$b" --s-values 100,300,1000,3000,10000,30000,100000 --out "$d" 2>&1 >/dev/null); then
      echo "| $a | — | $b | no run: ${err#error: } | | | | | | | | |"
      continue
    fi
    "$bin" analyze "$d" >/dev/null
    df=$(grep '"df":' "$d/run.json" | head -1 | sed 's/.*: //; s/,$//')
    printf "| %s | %.4f | %s | %.3f ± %.3f | %s | %s | %.4f | %.4f | %.4f | %.3f | %.3f | %.3f |\n" \
      "$a" "$df" "$b" "$(key "$d" tau)" "$(key "$d" tau_err)" "$(key "$d" small_x_shape)" "$(key "$d" x_max)" \
      "$(key "$d" lambda_growth)" "$(key "$d" w)" "$(key "$d" p_lambda)" "$(key "$d" tau_predicted)" \
      "$(key "$d" theta)" "$(key "$d" delta)"
  done
done
