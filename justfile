# crowdfit recipes. `just --list` shows them. Every stage recipe has defaulted parameters;
# freshness comes from the artifacts' provenance (a stage whose inputs and parameters are
# unchanged is not recomputed), since just is a command runner, not a build system.

crowdfit := "cargo run --release -q -p crowdfit_cli --"
out := "out"

# What CI runs (.ci/run): fmt, clippy, the runtime boundary and the tests.
ci:
    bash .ci/run

# The main job on the built-in default scene.
demo dir=(out / "demo"):
    {{crowdfit}} demo --out {{dir}}

# The README's test command.
test:
    cargo test --workspace

# Stage 0: the built-in annotated store-front scene.
storefront seed="1" seconds="300" file=(out / "storefront.csv"):
    mkdir -p {{out}}
    {{crowdfit}} simulate storefront --seed {{seed}} --seconds {{seconds}} --out {{file}}

# Stage 1: examples from annotated scenes.
extract scenes=(out / "storefront.csv") file=(out / "examples.bin"):
    {{crowdfit}} extract {{scenes}} --out {{file}}

# Stage 2: stimuli and validity maps.
maps examples=(out / "examples.bin") file=(out / "maps.bin"):
    {{crowdfit}} maps {{examples}} --out {{file}}

# Stage 3: clustered edges.
cluster examples=(out / "examples.bin") maps=(out / "maps.bin") file=(out / "clusters.bin"):
    {{crowdfit}} cluster {{examples}} --maps {{maps}} --out {{file}}

# Stage 4: the action graph.
graph examples=(out / "examples.bin") maps=(out / "maps.bin") clusters=(out / "clusters.bin") file=(out / "graph.bin"):
    {{crowdfit}} graph {{examples}} --maps {{maps}} --clusters {{clusters}} --out {{file}}

# Stages 1-4 in order, each skipped when up to date.
stages: storefront extract maps cluster graph

# Map pictures.
render maps=(out / "maps.bin") dir=(out / "maps"):
    {{crowdfit}} render maps {{maps}} --out {{dir}}

# A batch of videos: every annotated CSV in a folder, preprocessed make-style into one graph.
batch folder dir=(out / "batch"):
    {{crowdfit}} preprocess {{folder}}/*.csv --out {{dir}}

# Fit any trajectories with a graph.
fit input graph=(out / "batch/graph.bin") file=(out / "fitted.csv"):
    {{crowdfit}} fit --graph {{graph}} --input {{input}} --out {{file}}

# docs/results.md: the store-front scene's action table beside the paper's.
storefront-table: (storefront "1" "300")
    {{crowdfit}} inspect {{out}}/storefront.csv --paper

# docs/results.md: examples per transition and the validity regions of the built-in scene.
preprocess-table: (storefront "1" "300")
    {{crowdfit}} preprocess {{out}}/storefront.csv --out {{out}}/pp --force
    {{crowdfit}} inspect {{out}}/pp/examples.bin
    {{crowdfit}} inspect {{out}}/pp/maps.bin

# docs/results.md: how clusters grow with examples (about 5k, 25k, 50k).
cluster-growth:
    mkdir -p {{out}}/growth
    for s in 51 255 420; do \
      {{crowdfit}} simulate storefront --seed 1 --seconds $s --out {{out}}/growth/sf$s.csv 2>/dev/null; \
      {{crowdfit}} preprocess {{out}}/growth/sf$s.csv --out {{out}}/growth/g$s 2>/dev/null | head -1; \
      {{crowdfit}} inspect {{out}}/growth/g$s/clusters.bin | grep representatives; \
    done

# docs/results.md: Sim for a pair, and one decision at 5k/25k/50k examples, fast vs exhaustive.
bench-query:
    cargo bench -p crowdfit_lab --bench query

# docs/results.md, "Speed and scale": §6.2 and large crowds, against ORCA in the same run.
bench-scale:
    {{crowdfit}} bench scale --csv {{out}}/scale.csv

# docs/results.md: where the fast query's time goes, per number of query stimuli.
query-profile:
    cargo run --release -p crowdfit_lab --example query_profile

# docs/matching.md: the four scoring modes on 20-minute training and held-out scenes.
scoring-modes:
    mkdir -p {{out}}/modes
    {{crowdfit}} simulate storefront --seed 11 --seconds 1200 --out {{out}}/modes/train.csv
    {{crowdfit}} simulate storefront --seed 12 --seconds 1200 --out {{out}}/modes/test.csv
    for mode in "spec map" "spec uniform" "symmetric map" "symmetric uniform"; do \
      set -- $mode; \
      {{crowdfit}} preprocess {{out}}/modes/train.csv --out {{out}}/modes/g-$1-$2 --similarity $1 --weights $2 >/dev/null 2>&1; \
      {{crowdfit}} fit --graph {{out}}/modes/g-$1-$2/graph.bin --input {{out}}/modes/test.csv --out {{out}}/modes/fit-$1-$2.csv 2>/dev/null; \
    done
    for g in spec-map spec-uniform symmetric-map symmetric-uniform; do echo "== $g"; {{crowdfit}} calibration --graph {{out}}/modes/g-$g/graph.bin --truth {{out}}/modes/test.csv; done
    {{crowdfit}} eval --truth {{out}}/modes/test.csv --fitted {{out}}/modes/fit-spec-map.csv {{out}}/modes/fit-spec-uniform.csv {{out}}/modes/fit-symmetric-map.csv {{out}}/modes/fit-symmetric-uniform.csv --labels spec-map,spec-uniform,symmetric-map,symmetric-uniform

# Paper Table 1, Table 2 and section 6.3 (all written by the demo into its report.md).
table1: demo
table2: demo
crowds: demo

# Refresh the golden outputs under fixtures/expected/ (review the diff before committing).
bless:
    CROWDFIT_BLESS=1 cargo test -p crowdfit_cli --test it golden
    git diff --stat fixtures/expected

# docs/results.md: the fidelity matrix (train → test rows from independent sources; default,
# tuned, random, random-vm). Real-data rows need ../shared/data.
fidelity-matrix dir=(out / "matrix"):
    {{crowdfit}} eval --matrix {{dir}}

# docs/results.md, "Crowds unlike the training": a store-front graph (600 s, seed 1) fitted
# to a JuPedSim corridor (needs Python with jupedsim, as .ci/run installs into target/venv)
# and to a dense store-front, seeds 1-5, with the actions per agent-minute of each.
crowds-unlike python=("target/venv/bin/python") dir=(out / "unlike"):
    mkdir -p {{dir}}
    {{crowdfit}} simulate storefront --seed 1 --seconds 600 --out {{dir}}/train.csv
    {{crowdfit}} simulate storefront --seed 2 --seconds 600 --arrivals-per-s 1.0 --out {{dir}}/dense.csv
    rm -f {{dir}}/corridor.sqlite
    {{python}} tools/jupedsim-test/simulate.py {{dir}}/corridor.sqlite
    {{crowdfit}} -q preprocess {{dir}}/train.csv --out {{dir}}/g
    {{crowdfit}} inspect {{dir}}/train.csv | grep "per agent-minute"
    for crowd in corridor.sqlite dense.csv; do for s in 1 2 3 4 5; do \
      rm -f {{dir}}/fit-$crowd-$s.csv; \
      {{crowdfit}} -q fit --graph {{dir}}/g/graph.bin --input {{dir}}/$crowd --out {{dir}}/fit-$crowd-$s.csv --seed $s; \
      echo "$crowd seed $s: $({{crowdfit}} inspect {{dir}}/fit-$crowd-$s.csv | grep 'per agent-minute')"; \
      {{crowdfit}} eval --truth {{dir}}/fit-$crowd-$s.csv --fitted {{dir}}/fit-$crowd-$s.csv --format csv | awk -F, 'NR > 1 && $1 != "truth" {print "  thin-air", $8; exit}'; \
    done; done

# docs/results.md: tuning time on the demo's 20-minute training scene.
tune-time:
    mkdir -p {{out}}/tune-time
    {{crowdfit}} simulate storefront --seed 1 --seconds 1200 --out {{out}}/tune-time/train.csv
    {{crowdfit}} tune {{out}}/tune-time/train.csv --out {{out}}/tune-time --force

# docs/reliability.md: a coverage-guided fuzz run (needs `cargo install cargo-fuzz` and nightly).
fuzz target="csv" seconds="60":
    cd fuzz && mkdir -p corpus/{{target}} && cargo +nightly fuzz run {{target}} corpus/{{target}} -- -max_total_time={{seconds}} -rss_limit_mb=4096

# The migration fuzz target's seeds: the payloads of the committed schema-8 and 9 graphs,
# behind the byte that picks their schema (fuzz/fuzz_targets/graph_migration.rs).
fuzz-seed-migration:
    mkdir -p fuzz/corpus/graph_migration
    (printf '\0'; tail -c +33 fixtures/graphs/tiny-v8.bin) > fuzz/corpus/graph_migration/v8
    (printf '\1'; tail -c +33 fixtures/graphs/tiny-v9.bin) > fuzz/corpus/graph_migration/v9
