#!/bin/bash
# One Slurm array task per shard of a mesogeo ensemble.
#
#   sbatch --array=0-15 examples/slurm/ensemble.sbatch examples/case1_gravity.toml 1812 /scratch/case1
#
# `mesogeo ensemble` reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT when --shard is
# absent, so task K of N runs the experiments i with i mod N == K into the shared folder.
# Seeds depend only on the scene's base seed and i: the union of the shards is exactly the
# unsharded ensemble, and a task that is killed or preempted resumes when resubmitted
# (finished parts are skipped). Analyse when all tasks are done:
#
#   mesogeo analyze /scratch/case1
#
#SBATCH --job-name=mesogeo
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=04:00:00
#SBATCH --output=mesogeo-%A_%a.log
set -euo pipefail
scene=${1:?usage: sbatch --array=0-N ensemble.sbatch SCENE EXPERIMENTS OUT}
experiments=${2:?experiments}
out=${3:?output folder}
exec mesogeo ensemble "$scene" --experiments "$experiments" --out "$out" \
    --threads "${SLURM_CPUS_PER_TASK:-1}"
