#!/usr/bin/env bash
# The runtime crate is what games embed: its normal dependency tree must hold none of the
# CLI's or the build-time crates, and a game loop must build with crowdfit_runtime as its
# only crowdfit dependency. Run from the workspace root.
set -euo pipefail
forbidden='^(clap|csv|rayon|criterion|indicatif|anyhow|png|image|plotters|serde_json) '
tree=$(cargo tree -p crowdfit_runtime -e normal --prefix none --offline 2>/dev/null || cargo tree -p crowdfit_runtime -e normal --prefix none)
if bad=$(printf '%s\n' "$tree" | grep -E "$forbidden"); then
  echo "crowdfit_runtime depends on crates it must not:" >&2
  printf '%s\n' "$bad" | sort -u >&2
  exit 1
fi
echo "runtime boundary ok: $(printf '%s\n' "$tree" | sort -u | wc -l) crates, none of clap/csv/rayon/criterion/indicatif/anyhow/png/plotters"

# The C ABI wraps the runtime alone, and is the one crate allowed `unsafe`: every other
# crate takes the workspace lints, which forbid it.
ffi=$(cargo tree -p crowdfit_ffi -e normal --prefix none --offline 2>/dev/null || cargo tree -p crowdfit_ffi -e normal --prefix none)
if bad=$(printf '%s\n' "$ffi" | grep -E "$forbidden"); then
  echo "crowdfit_ffi depends on crates it must not:" >&2
  printf '%s\n' "$bad" | sort -u >&2
  exit 1
fi
for toml in crates/*/Cargo.toml; do
  case "$toml" in crates/ffi/*) continue ;; esac
  if ! grep -q '^workspace = true' <(sed -n '/^\[lints\]/,/^\[/p' "$toml"); then
    echo "$toml does not take the workspace lints (which forbid unsafe code)" >&2
    exit 1
  fi
done
echo "ffi boundary ok: crowdfit_ffi wraps the runtime; unsafe code only in crates/ffi"

# The CLI is argument parsing over the pipeline: it depends on no stage crate directly,
# and no command module uses another.
cli=$(cargo tree -p crowdfit_cli -e normal --depth 1 --prefix none --offline 2>/dev/null || cargo tree -p crowdfit_cli -e normal --depth 1 --prefix none)
if printf '%s\n' "$cli" | grep -E '^crowdfit_(artifact|traj|sim|extract|maps|cluster|runtime) ' >&2; then
  echo "crowdfit_cli depends on a stage crate directly; go through crowdfit_pipeline" >&2
  exit 1
fi
if grep -nE 'crate::cmd_' crates/cli/src/*.rs >&2; then
  echo "a command module uses another; move the shared part into crowdfit_pipeline or flags.rs" >&2
  exit 1
fi
echo "cli layering ok: crowdfit_cli -> crowdfit_pipeline -> stage crates"

# The pipeline (and so the Python package, preprocess and fit) builds no plotting crate:
# the charts, pictures, viewer, demo and matrix are the lab's (crates/lab).
plotting='^(plotters|plotters-[a-z]+|png|image|ab_glyph|epaint_default_fonts|crowdfit_lab) '
for what in "-p crowdfit_pipeline" "--manifest-path python/Cargo.toml"; do
  t=$(cargo tree $what -e normal --prefix none --offline 2>/dev/null || cargo tree $what -e normal --prefix none)
  if bad=$(printf '%s\n' "$t" | grep -E "$plotting"); then
    echo "cargo tree $what holds a plotting crate (the lab's):" >&2
    printf '%s\n' "$bad" | sort -u >&2
    exit 1
  fi
done
echo "lab boundary ok: crowdfit_pipeline and the Python package hold no plotting crate"

# A game outside the workspace, with the workspace's locked versions.
cp Cargo.lock tools/game-loop/Cargo.lock
cargo build --quiet --manifest-path tools/game-loop/Cargo.toml --target-dir target/game-loop
echo "game loop ok: tools/game-loop builds with crowdfit_runtime as its only crowdfit dependency"
