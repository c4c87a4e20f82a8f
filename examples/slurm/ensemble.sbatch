#!/bin/bash
# One Slurm array task per shard of a mesogeo ensemble.
#
#   sbatch --array=0-15 examples/slurm/ensemble.sbatch examples/case1_gravity.toml 1812 /scratch/case1
#
# Task K of an array of N runs the experiments i with i mod N == K into the shared folder
# (`mesogeo ensemble` reads SLURM_ARRAY_TASK_ID). The shard count N is the ensemble's: the
# first submission's array size, stored in OUT/ensemble.json, so that
#   - a 1-based array (--array=1-16) covers every shard as well as a 0-based one;
#   - one failed or preempted index is resubmitted alone (sbatch --array=5 ...) and reruns
#     shard 5 of 16: finished parts are skipped, killed ones redone;
#   - an array two of whose tasks would share a shard (a stepped --array=0-30:2 over 16) is
#     refused before any work.
# Set MESOGEO_SHARDS=N (sbatch --export=ALL,MESOGEO_SHARDS=16 ...) to fix N yourself.
# Tasks may start at any time into one folder and be killed at any time: each experiment
# is claimed by the task computing it (docs/ensembles.md), none is lost or computed twice.
# Seeds depend only on the scene's base seed and i: the union of the shards is exactly the
# unsharded ensemble. Analyse when all tasks are done:
#
#   mesogeo analyze /scratch/case1
#
# The binary: $MESOGEO if set (sbatch --export=ALL,MESOGEO=/path/to/mesogeo ...), else
# `mesogeo` on the PATH of the node the task runs on.
#
# Resources (defaults to edit): 2 cores a task; the wall time of one task is about
# (experiments / tasks) x the time of one experiment / cores (rapier `fast`, 5000 disks:
# 5 s on one core; the DEM at E = 1e10 Pa: 30-50 s). Memory: one experiment in flight per
# core, 62 MB peak for 5000 disks on rapier, 34 MB on the DEM (`/usr/bin/time -v mesogeo
# run examples/case1_gravity.toml`); request it only where the cluster schedules memory (a
# node without configured memory refuses --mem): remove one '#' from the --mem line below.
#SBATCH --job-name=mesogeo
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=mesogeo-%A_%a.log
##SBATCH --mem=1G
set -euo pipefail
scene=${1:?usage: sbatch --array=0-N ensemble.sbatch SCENE EXPERIMENTS OUT}
experiments=${2:?experiments}
out=${3:?output folder}
bin=${MESOGEO:-mesogeo}
command -v "$bin" >/dev/null || { echo "ensemble.sbatch: $bin not found (set MESOGEO=/path/to/mesogeo)" >&2; exit 127; }
exec "$bin" ensemble "$scene" --experiments "$experiments" --out "$out" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" ${MESOGEO_SHARDS:+--shards "$MESOGEO_SHARDS"}
