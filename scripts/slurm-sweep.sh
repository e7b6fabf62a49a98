#!/bin/bash
# One row of an `autorvo sweep` per Slurm array task; rows share nothing, so any order works.
#
#   build/bin/autorvo sweep plan grid.json --out jobs.csv
#   N=$(( $(wc -l < jobs.csv) - 1 ))
#   sbatch --array=0-$((N - 1)) scripts/slurm-sweep.sh jobs.csv out/sweep
#   # after the array finishes:
#   build/bin/autorvo sweep collect out/sweep --out results.csv
#
# AUTORVO overrides the binary (default build/bin/autorvo, relative to the submit directory).
#SBATCH --job-name=autorvo-sweep
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --output=slurm-sweep-%A_%a.log
set -euo pipefail
JOBS=${1:?usage: sbatch --array=0-N scripts/slurm-sweep.sh jobs.csv OUT_DIR}
OUT=${2:?usage: sbatch --array=0-N scripts/slurm-sweep.sh jobs.csv OUT_DIR}
ROW=${SLURM_ARRAY_TASK_ID:?run this through sbatch --array}
AUTORVO=${AUTORVO:-build/bin/autorvo}
exec "$AUTORVO" sweep run "$JOBS" --row "$ROW" --out "$OUT/$ROW" --threads "${SLURM_CPUS_PER_TASK:-1}"
