#!/bin/bash
# One row of an `autorvo suite` per Slurm array task; rows share nothing, so any order works, and a
# task rerun after a failure or a preemption simply redoes its row.
#
#   build/bin/autorvo suite plan --families all --seeds 1000-1029 --out out/suite-rep
#   N=$(( $(wc -l < out/suite-rep/plan.csv) - 1 ))
#   sbatch --array=0-$((N - 1)) scripts/slurm-suite.sh out/suite-rep
#   # after the array finishes:
#   build/bin/autorvo suite report out/suite-rep
#
# AUTORVO overrides the binary (default build/bin/autorvo, relative to the submit directory).
#SBATCH --job-name=autorvo-suite
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --output=slurm-suite-%A_%a.log
set -euo pipefail
DIR=${1:?usage: sbatch --array=0-N scripts/slurm-suite.sh SUITE_DIR}
ROW=${SLURM_ARRAY_TASK_ID:?run this through sbatch --array}
AUTORVO=${AUTORVO:-build/bin/autorvo}
exec "$AUTORVO" suite row "$DIR" --row "$ROW" --quiet
