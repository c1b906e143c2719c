#!/usr/bin/env bash
# Do two crowdfit binaries fit the fidelity matrix's rows alike? For each row of MATRIX
# (written by `crowdfit eval --matrix MATRIX`), each binary preprocesses the row's
# train.csv into a graph of its own and fits the row's test.csv with it; the two fits
# are compared byte for byte.
#
#   tools/compare-fits.sh BASE_CROWDFIT NEW_CROWDFIT out/matrix [WORK_DIR]
set -euo pipefail
base=$1 new=$2 matrix=$3 work=${4:-$(mktemp -d)}
same=0 differ=0
for row in "$matrix"/*/; do
  row=${row%/}; name=$(basename "$row")
  [ -f "$row/train.csv" ] && [ -f "$row/test.csv" ] || continue
  for which in base new; do
    bin=${!which}
    "$bin" preprocess "$row/train.csv" --out "$work/$name/$which" >/dev/null 2>&1
    "$bin" fit --graph "$work/$name/$which/graph.bin" --input "$row/test.csv" \
      --out "$work/$name/$which.csv" 2>/dev/null
  done
  if cmp -s "$work/$name/base.csv" "$work/$name/new.csv"; then
    echo "$name: identical"; same=$((same + 1))
  else
    echo "$name: DIFFERENT"; differ=$((differ + 1))
  fi
done
echo "$same rows identical, $differ different"
[ "$differ" -eq 0 ]
