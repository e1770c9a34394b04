#!/bin/bash
# The parts of `ir converge` as a Slurm job array, one part per array task:
#
#   ir converge --reference-only --study cornell --reference-cache "$OUT/refs"   # once
#   sbatch --array=1-8 --export=ALL,OUT="$OUT" scripts/slurm-converge.sh
#   ir converge merge "$OUT"/part-* -o "$OUT/merged"                             # at the end
#
# (`sbatch --dependency=afterok:JOBID` chains the merge after the array.) Every task gets the
# same settings and seed; SLURM_ARRAY_TASK_ID picks the part, SLURM_ARRAY_TASK_COUNT is N.
# IR_CONVERGE_ARGS replaces the studies and their settings.
#SBATCH --job-name=ir-converge
#SBATCH --cpus-per-task=8
#SBATCH --time=02:00:00
#SBATCH --output=ir-converge-%A_%a.log
set -euo pipefail
OUT=${OUT:-$PWD/converge}
ARGS=${IR_CONVERGE_ARGS:---study cornell}
# shellcheck disable=SC2086 # ARGS is a list of options
ir converge $ARGS --threads "${SLURM_CPUS_PER_TASK:-1}" --reference-cache "$OUT/refs" --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" -o "$OUT/part-${SLURM_ARRAY_TASK_ID}"
