#!/usr/bin/env bash
# One preprocessing setting on rows of a fidelity matrix already run, with 5 fitter seeds:
#   tools/matrix-sweep.sh MATRIX_DIR OUT_DIR "preprocess flags" ROW...
# e.g. tools/matrix-sweep.sh out/matrix out/sweep/ev10 "--evidence-prior 10" store-front-s1-s2
# Each ROW folder of MATRIX_DIR holds train.csv and test.csv (`crowdfit eval --matrix`);
# writes OUT_DIR/ROW/{g/,fit1..5.csv,eval.csv,time.txt}. Summarise with tools/matrix-sweep-summary.py.
set -euo pipefail
bin=${CROWDFIT:-target/release/crowdfit}
matrix=$1 out=$2 flags=$3
shift 3
for row in "$@"; do
  d=$matrix/$row o=$out/$row
  mkdir -p "$o"
  # shellcheck disable=SC2086
  t0=$(date +%s.%N)
  "$bin" -q preprocess "$d/train.csv" --out "$o/g" $flags >/dev/null
  t1=$(date +%s.%N)
  printf '%s\n' 1 2 3 4 5 | xargs -P 2 -I{} "$bin" -q fit --graph "$o/g/graph.bin" \
    --input "$d/test.csv" --out "$o/fit{}.csv" --seed {}
  t2=$(date +%s.%N)
  # Wall seconds of the preprocessing and of the 5 fits (2 at a time).
  awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN { printf "preprocess %.1f\nfit %.1f\n", b - a, c - b }' >"$o/time.txt"
  "$bin" eval --truth "$d/test.csv" --fitted "$o"/fit{1,2,3,4,5}.csv --format csv >"$o/eval.csv"
done
