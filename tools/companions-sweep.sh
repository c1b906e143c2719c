#!/usr/bin/env bash
# The companion detector on every ETH/UCY video with human groups, over a grid of its
# parameters (docs/results.md, "Whom"): one line per setting, the F1 of each video and
# the worst of them, worst first last:
#   tools/companions-sweep.sh [DATA_DIR] | sort -k1 -n | tail
set -euo pipefail
bin=${CROWDFIT:-target/release/crowdfit}
data=${1:-../shared/data}
videos=(
  "ucy/crowds_zara01.vsp ucy/yamaguchi/data_zara01/groups.txt"
  "ucy/crowds_zara02.vsp ucy/yamaguchi/data_zara02/groups.txt"
  "ucy/students003.vsp ucy/yamaguchi/data_students03/groups.txt"
  "eth/seq_eth/obsmat.txt eth/seq_eth/groups.txt"
  "eth/seq_hotel/obsmat.txt eth/seq_hotel/groups.txt"
)
for near in 1.0 1.2 1.5 1.8; do
  for diff in 0.3 0.4 0.5; do
    for together in 1.5 2 3; do
      for window in 0.4 1.0; do
        flags="--near-m $near --speed-diff-mps $diff --together-s $together --velocity-s $window"
        line=""
        worst=1
        for v in "${videos[@]}"; do
          set -- $v
          # shellcheck disable=SC2086
          f=$("$bin" companions "$data/$1" --truth "$data/$2" $flags 2>/dev/null | sed 's/.*F1 //')
          line="$line $f"
          worst=$(awk -v a="$worst" -v b="$f" 'BEGIN { print (b < a) ? b : a }')
        done
        echo "$worst$line  $flags"
      done
    done
  done
done
