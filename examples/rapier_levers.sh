#!/usr/bin/env bash
# The rapier lever screen behind docs/benchmarks/tuning.md: the full-size Case 1 rows scene
# (examples/case1_rows.toml, 5000 disks, E = 1e10 Pa) poured N times (default 20, seeds of
# experiments 0..N-1, the DEM reference's first N) per lever, each lever one change from
# rapier `balanced`; then the packing of each against the DEM's reference ensemble.
# Resumable: rerun to finish or extend.
#
#   MESOGEO=target/release/mesogeo examples/rapier_levers.sh RUNS_DIR [LEVER ...]
#   mesogeo ensemble examples/case1_rows.toml --experiments 40 --backend dem \
#       --out RUNS_DIR/dem --set 'output.tables=["stress","samples","profile"]'
#   mesogeo compare RUNS_DIR/dem RUNS_DIR/base RUNS_DIR/mu2 ... --out DIR
#
# Levers (default: all): base, norecycle, zeta1, bias, e0, it8, mu15, mu175, mu2, mu2soft,
# mu25soft, mu225soft, mu225mid, mu25mid (friction_scale x dt). `e0` changes the physical scene (restitution 0), so `compare` refuses it against
# the DEM: read its summary.parquet files directly.
set -euo pipefail
RUNS=${1:?usage: rapier_levers.sh RUNS_DIR [LEVER ...]}
shift
BIN=${MESOGEO:-target/release/mesogeo}
N=${N:-20}
TABLES='output.tables=["stress","samples","profile"]'
lever() { # name [extra args]
    local name=$1; shift
    echo "== $name: $N experiments ($(date -u +%FT%TZ))"
    "$BIN" ensemble examples/case1_rows.toml --experiments "$N" --out "$RUNS/$name" \
        --backend rapier --preset balanced --set "$TABLES" "$@"
}
LEVERS=${*:-"base norecycle zeta1 bias e0 it8 mu15 mu175 mu2 mu2soft mu25soft mu225soft mu225mid mu25mid"}
for l in $LEVERS; do
    case $l in
        base) lever base ;;
        norecycle) lever norecycle --set backend.contact_recycling=false ;;
        zeta1) lever zeta1 --set backend.damping_ratio=1 ;;
        bias) lever bias --set backend.friction_in_bias_pass=true ;;
        e0) lever e0 --set particles.restitution=0 ;;
        it8) lever it8 --set backend.iterations=8 ;;
        mu15) lever mu15 --set backend.friction_scale=1.5 ;;
        mu175) lever mu175 --set backend.friction_scale=1.75 ;;
        mu2) lever mu2 --set backend.friction_scale=2 ;;
        mu2soft) lever mu2soft --set backend.friction_scale=2 --set backend.dt=3.5e-4 ;;
        mu25soft) lever mu25soft --set backend.friction_scale=2.5 --set backend.dt=5e-4 ;;
        mu225soft) lever mu225soft --set backend.friction_scale=2.25 --set backend.dt=5e-4 ;;
        mu225mid) lever mu225mid --set backend.friction_scale=2.25 --set backend.dt=4.25e-4 ;;
        mu25mid) lever mu25mid --set backend.friction_scale=2.5 --set backend.dt=4e-4 ;;
        *) echo "unknown lever $l" >&2; exit 2 ;;
    esac
done
