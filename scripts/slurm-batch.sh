#!/usr/bin/env bash
# A grasp dataset on a Slurm cluster: one array task per shard, each labelling the objects at
# positions k with k mod N = its index (baxter-grasp batch reads SLURM_ARRAY_TASK_ID,
# SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT itself). A task that dies is re-run with the
# same command: a shard already written for the same configuration is skipped, and a killed
# task leaves no partial file.
#
#   sbatch --array=0-99 scripts/slurm-batch.sh /shared/objects/manifest.jsonl /shared/dataset
#
#SBATCH --job-name=baxter-grasp-batch
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --time=02:00:00
#SBATCH --requeue
set -euo pipefail
MANIFEST=${1:?usage: sbatch --array=0-N scripts/slurm-batch.sh MANIFEST OUT [batch flags]}
OUT=${2:?usage: sbatch --array=0-N scripts/slurm-batch.sh MANIFEST OUT [batch flags]}
shift 2
# The rayon pool follows the task's CPUs, not the node's.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-2}"
exec "${BAXTER_GRASP:-baxter-grasp}" batch --manifest "$MANIFEST" --out "$OUT" --quiet "$@"
