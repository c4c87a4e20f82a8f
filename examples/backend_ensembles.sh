#!/usr/bin/env bash
# The ensembles behind docs/backends.md: full-size Case 1 (5000 disks, E = 1e10 Pa) sampled in
# rows at 0.10 / 0.20 / 0.29 / 0.38 m (examples/case1_rows.toml) on rapier's three presets and
# the DEM, and the study's single point C on rapier `fast` (examples/case1_gravity.toml).
# Every ensemble is resumable: rerun the script (or one line of it) to finish or extend it.
#
#   examples/backend_ensembles.sh [RUNS_DIR]        (default: runs/backends)
#   then: mesogeo compare RUNS_DIR/dem RUNS_DIR/rapier_fast RUNS_DIR/rapier_balanced \
#             RUNS_DIR/rapier_accurate --out docs/backends
#
# Counts: FAST, BALANCED, ACCURATE, DEM and C override the defaults below (the issue's
# minimum sizes). Only the tables the comparison reads are written (stress for the row
# correlation; particles and contacts are 90 % of the bytes).
set -euo pipefail
RUNS=${1:-runs/backends}
BIN=${MESOGEO:-target/release/mesogeo}
TABLES='output.tables=["stress","samples","profile"]'
run() { # name scene experiments [extra args]
    local name=$1 scene=$2 m=$3; shift 3
    echo "== $name: $m experiments ($(date -u +%FT%TZ))"
    "$BIN" ensemble "$scene" --experiments "$m" --out "$RUNS/$name" --set "$TABLES" "$@"
}
ORDER=${ORDER:-"fast dem balanced accurate c"}
for what in $ORDER; do
    case $what in
        fast) run rapier_fast examples/case1_rows.toml "${FAST:-100}" --backend rapier --preset fast ;;
        balanced) run rapier_balanced examples/case1_rows.toml "${BALANCED:-100}" --backend rapier --preset balanced ;;
        accurate) run rapier_accurate examples/case1_rows.toml "${ACCURATE:-100}" --backend rapier --preset accurate ;;
        dem) run dem examples/case1_rows.toml "${DEM:-40}" --backend dem --preset fast ;;
        c) run rapier_fast_C examples/case1_gravity.toml "${C:-600}" --backend rapier --preset fast ;;
        *) echo "unknown ensemble $what" >&2; exit 2 ;;
    esac
done
