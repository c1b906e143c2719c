#!/usr/bin/env bash
# What building the library costs, for a checkout: a clean release build of
# crowdfit_pipeline (what `preprocess` and `fit` build on), the crates its tree holds,
# and the Python wheel built from scratch (its size and time). Run two checkouts back to
# back on an idle machine and compare (docs/results.md, "The lab out of the library").
#
#   tools/build-cost.sh CHECKOUT PYTHON_WITH_MATURIN [SCRATCH]
set -euo pipefail
repo=$(cd "$1" && pwd) python=$2 scratch=${3:-$(mktemp -d)}
export CARGO_INCREMENTAL=0 CARGO_TERM_COLOR=never
rm -rf "$scratch/lib" "$scratch/wheel" "$scratch/dist"
cd "$repo"
rev=$(git rev-parse --short HEAD)
t0=$(date +%s.%N)
CARGO_TARGET_DIR="$scratch/lib" cargo build --quiet --release -p crowdfit_pipeline
t1=$(date +%s.%N)
crates=$(cargo tree -p crowdfit_pipeline -e normal --prefix none --offline | sort -u | wc -l)
plotting=$(cargo tree -p crowdfit_pipeline -e normal --prefix none --offline | sort -u |
  grep -cE '^(plotters|png|ab_glyph|epaint_default_fonts) ' || true)
t2=$(date +%s.%N)
CARGO_TARGET_DIR="$scratch/wheel" "$python" -m maturin build --quiet --release \
  -m python/Cargo.toml -o "$scratch/dist" >/dev/null 2>&1
t3=$(date +%s.%N)
wheel=$(ls "$scratch"/dist/*.whl)
printf '%s: pipeline release build %.0f s, %d crates (%d plotting); wheel %.0f s, %d bytes (%s)\n' \
  "$rev" "$(echo "$t1 - $t0" | bc)" "$crates" "$plotting" "$(echo "$t3 - $t2" | bc)" \
  "$(stat -c %s "$wheel")" "$(basename "$wheel")"
