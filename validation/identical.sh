#!/usr/bin/env bash
# Runs a fixed set of commands with two smolsed binaries and compares every
# file they write, byte for byte, except the fields that must differ
# between builds (wall times, the program version, the command line).
#
#   bash validation/identical.sh OLD_BINARY NEW_BINARY [WORK_DIR]
#
# Build the old binary from an earlier commit, e.g.
#   git worktree add /tmp/old <commit> && (cd /tmp/old && cargo build --release)
# and pass /tmp/old/target/release/smolsed and target/release/smolsed.
# Exits non-zero and lists the files that differ if any does.
set -euo pipefail
old=$(realpath "$1")
new=$(realpath "$2")
work=${3:-$(mktemp -d)}
mkdir -p "$work"

commands() {
  local bin=$1
  "$bin" run --out run-default
  "$bin" run --kernel sum --init monodisperse --s-values 10,100,1000,10000 --out run-sum
  "$bin" run --kernel constant --init monodisperse --times 1,10,100 --bins-per-decade 10 --out run-const
  "$bin" run --alpha 0.45 --method rodas4 --s-values 20,50 --out run-rodas
  "$bin" run --alpha 0.55 --scheme fixed-pivot --s-values 20,50,150 --out run-fp
  "$bin" run --alpha 0.55 --exact-below 200 --max-mass 200 --times 1,2,3 --out run-discrete
  "$bin" analyze run-default
  "$bin" analyze run-sum --tau-window 1e-3:1e-2
  "$bin" mc --particles 20000 --runs 3 --seed 7 --out mc
  "$bin" analyze mc
  "$bin" particles --monomers 20000 --runs 2 --s-values 10,20,40 --seed 3 --out parts
  "$bin" analyze parts --df-window 5:200
  "$bin" scan --engine mc --alpha 0.55:0.65:0.05 --particles 20000 --runs 2 --seed 4 --out scan-mc
  "$bin" scan --engine ode --alpha 0.55,0.6 --df 2.2,2.4 --s-values 20,100,400 --out scan-ode
  "$bin" scan --engine particles --alpha 0.5,0.55 --monomers 10000 --runs 2 --s-values 10,20,40 --df-window 5:100 --out scan-p
  for i in 0 1; do
    "$bin" scan --engine mc --alpha 0.55:0.65:0.05 --particles 20000 --runs 2 --seed 4 --shard $i/2 --out shard-$i
  done
  "$bin" merge shard-0 shard-1 --out merged
  "$bin" plot run-default
  "$bin" plot run-default --with mc parts
  "$bin" plot scan-p
  "$bin" validate all --quick --out vq --work vw
}

for side in old new; do
  bin=$old
  [[ $side == new ]] && bin=$new
  rm -rf "${work:?}/$side"
  mkdir -p "$work/$side"
  (cd "$work/$side" && commands "$bin" > stdout.txt 2> stderr.txt)
done

# the fields that may differ: wall times, the version, the command line;
# format_version is new in run.json (the layout's own version)
normalise() {
  sed -E \
    -e '/"command_line": \[/,/\]/d' \
    -e 's/"(wall_seconds|wall_seconds_this_session|table_seconds|events_per_second|version)": [^,]*(,?)$/"\1": X\2/' \
    -e '/"format_version": /d' "$1" | round
}

# Numbers to 14 significant digits: the old point.json and summary.csv held
# values re-read from exponents.json's text by serde_json's fast float
# parser, which can be 1 ulp off; the library now passes the exact values.
round() {
  python3 -c '
import re, sys
num = re.compile(r"-?\d+\.\d+(?:e[-+]?\d+)?")
for line in sys.stdin:
    sys.stdout.write(num.sub(lambda m: "%.14g" % float(m.group()), line))'
}

# summary.csv without its wall_seconds and note columns
summary() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_seconds" || $i == "note") drop[i] = 1 }
           { out = ""; for (i = 1; i <= NF; i++) if (!(i in drop)) out = out (out == "" ? "" : ",") $i; print out }' "$1" | round
}

status=0
cd "$work/old"
while IFS= read -r f; do
  case "$f" in
    ./stdout.txt | ./stderr.txt) continue ;;
    # scan.json holds the scan's typed options now, not the engine's argv
    */scan.json) continue ;;
  esac
  if [[ ! -f "$work/new/$f" ]]; then
    echo "missing in new: $f"
    status=1
    continue
  fi
  case "$f" in
    *.json)
      if ! cmp -s <(normalise "$f") <(normalise "$work/new/$f"); then
        echo "differs: $f"
        status=1
      fi
      ;;
    */summary.csv)
      if ! cmp -s <(summary "$f") <(summary "$work/new/$f"); then
        echo "differs: $f"
        status=1
      fi
      ;;
    *)
      if ! cmp -s "$f" "$work/new/$f"; then
        echo "differs: $f"
        status=1
      fi
      ;;
  esac
done < <(find . -type f | sort)
(cd "$work/new" && find . -type f | sort) | while IFS= read -r f; do
  [[ -f "$work/old/$f" ]] || echo "new file: $f"
done
if ((status == 0)); then
  echo "identical: every file of the fixed commands (wall times, version and command line aside) in $work"
fi
exit $status
