#!/usr/bin/env bash
# The runtime crate is what games embed: its normal dependency tree must hold none of the
# CLI's or the build-time crates. Run from the workspace root.
set -euo pipefail
forbidden='^(clap|csv|rayon|criterion|indicatif|anyhow|png|image) '
tree=$(cargo tree -p crowdfit_runtime -e normal --prefix none --offline 2>/dev/null || cargo tree -p crowdfit_runtime -e normal --prefix none)
if bad=$(printf '%s\n' "$tree" | grep -E "$forbidden"); then
  echo "crowdfit_runtime depends on crates it must not:" >&2
  printf '%s\n' "$bad" | sort -u >&2
  exit 1
fi
echo "runtime boundary ok: $(printf '%s\n' "$tree" | sort -u | wc -l) crates, none of clap/csv/rayon/criterion/indicatif/anyhow/png"
