#!/bin/bash
# Checks examples/slurm/ensemble.sbatch on a running Slurm: two arrays over one ensemble
# folder at once (a 0-based and a 1-based one, so that each shard has two tasks running it
# at the same time), one index resubmitted alone meanwhile, two running tasks cancelled;
# then compares every part with a clean unsharded run, byte for byte.
#
#   MESOGEO=target/release/mesogeo examples/slurm/check_arrays.sh SCENE EXPERIMENTS WORKDIR
#
# Needs sbatch, squeue and scancel, and task slots for 8 one-core tasks at once to see the
# contention (fewer slots still pass, with less of it).
set -euo pipefail
scene=$(realpath "${1:?usage: check_arrays.sh SCENE EXPERIMENTS WORKDIR}")
m=${2:?experiments}
work=${3:?work folder}
bin=$(realpath "${MESOGEO:-$(command -v mesogeo)}")
here=$(dirname "$(realpath "$0")")
mkdir -p "$work" && cd "$work"
rm -rf clean arrays mesogeo-*.log
"$bin" ensemble "$scene" --experiments "$m" --out clean --threads 2 >/dev/null 2>&1
x=(--parsable --cpus-per-task=1 --export="ALL,MESOGEO=$bin")
a=$(sbatch "${x[@]}" --array=0-3 "$here/ensemble.sbatch" "$scene" "$m" "$work/arrays")
b=$(sbatch "${x[@]}" --array=1-4 "$here/ensemble.sbatch" "$scene" "$m" "$work/arrays")
sbatch "${x[@]}" --array=2 "$here/ensemble.sbatch" "$scene" "$m" "$work/arrays" >/dev/null
sleep 3
scancel "${a}_0" "${b}_2"
while [ -n "$(squeue -h)" ]; do sleep 1; done
# A cancelled shard whose twin finished is complete; resubmit any that is not.
"$bin" ensemble "$scene" --experiments "$m" --out arrays --threads 2 --json 2>/dev/null
echo
grep -h "^shard\|CANCELLED" mesogeo-*.log
hidden=$(find arrays/parts -mindepth 1 -maxdepth 1 -name '.*' | wc -l)
diffs=0
for p in clean/parts/e*; do
    n=$(basename "$p")
    for f in particles.parquet contacts.parquet samples.parquet scene.toml; do
        cmp -s "$p/$f" "arrays/parts/$n/$f" || { echo "differs: $n/$f"; diffs=$((diffs + 1)); }
    done
done
parts=$(find arrays/parts -mindepth 1 -maxdepth 1 -name 'e*' | wc -l)
echo "parts $parts of $m, hidden entries left $hidden, files differing from the clean run $diffs"
[ "$parts" -eq "$m" ] && [ "$hidden" -eq 0 ] && [ "$diffs" -eq 0 ]
