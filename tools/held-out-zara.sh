#!/usr/bin/env bash
# The held-out test of issue 26: UCY zara01 + zara02 tagged by `abreast` → fit zara03,
# 5 fitter seeds per column (default, paper timing, prior, random-vm).
#   tools/held-out-zara.sh [DATA_DIR] [OUT_DIR]      (defaults ../shared/data, out/zara3)
# Writes OUT_DIR/COLUMN/{fit1..5.csv,eval.csv}; summarise with
#   tools/matrix-sweep-summary.py OUT_DIR
set -euo pipefail
bin=${CROWDFIT:-target/release/crowdfit}
data=${1:-../shared/data} out=${2:-out/zara3}
mkdir -p "$out"
for v in 01 02 03; do
  "$bin" -q annotate "$data/ucy/crowds_zara$v.vsp" --convention abreast --out "$out/zara$v.csv"
done
"$bin" -q preprocess "$out/zara01.csv" "$out/zara02.csv" --out "$out/g" >/dev/null
"$bin" -q preprocess "$out/zara01.csv" "$out/zara02.csv" --out "$out/g-paper" --timing paper >/dev/null
for col in default paper prior random-vm; do
  g=$out/g method=graph
  case $col in
    paper) g=$out/g-paper ;;
    prior | random-vm) method=$col ;;
  esac
  mkdir -p "$out/$col"
  for s in 1 2 3 4 5; do
    rm -f "$out/$col/fit$s.csv"
    "$bin" -q fit --graph "$g/graph.bin" --input "$out/zara03.csv" --out "$out/$col/fit$s.csv" \
      --seed "$s" --method "$method"
  done
  "$bin" eval --truth "$out/zara03.csv" --fitted "$out/$col"/fit{1,2,3,4,5}.csv --format csv \
    >"$out/$col/eval.csv"
done
