#!/bin/bash
# CTest: a sweep through a real single-node Slurm (plan -> sbatch --array scripts/slurm-sweep.sh ->
# collect), compared with the same rows run through GNU parallel.
#
# The private Slurm (tests/headless/private_slurm.sh: its own munged, slurmctld and slurmd on free
# ports, everything under OUT/slurm, stopped on exit, the test fails if a process of it is left)
# runs the rows. Exit 77 (CTest skip) when not root or a binary is missing (Debian packages
# slurm-wlm, munge and parallel; scripts/setup installs them).
#
#   sweep_slurm.sh AUTORVO SOURCE_DIR SCENE OUT
set -euo pipefail
CLI=$1
SRC=$2
SCENE=$3
OUT=$4

. "$SRC/tests/headless/private_slurm.sh"
slurm_require
command -v parallel >/dev/null 2>&1 || skip "GNU parallel is not installed (Debian package 'parallel')"
slurm_init "$OUT/slurm"
rm -rf "$OUT"
mkdir -p "$OUT/logs"
slurm_start

# The rows: sweep_parallel.sh's grid, 3 s long, where the two speed factors differ in the metrics.
cat >"$OUT/grid.json" <<JSON
{"command": "run", "scene": "$SCENE", "method": "direct", "duration": 3, "seeds": [1, 2, 3],
 "grid": {"direct.speed_factor": [0.3, 0.8]}}
JSON
"$CLI" sweep plan "$OUT/grid.json" --out "$OUT/jobs.csv"
N=$(($(wc -l <"$OUT/jobs.csv") - 1))
test "$N" -eq 6

# The README's line (its logs, slurm-sweep-JOB_TASK.log, go to the submit folder).
AUTORVO=$CLI slurm_array "$OUT/logs" "$N" "$SRC/scripts/slurm-sweep.sh" "$OUT/jobs.csv" "$OUT/rows-slurm"
test "$(find "$OUT/logs" -name 'slurm-sweep-*_*.log' | wc -l)" -eq "$N"
"$CLI" sweep collect "$OUT/rows-slurm" --out "$OUT/results-slurm.csv"

parallel --will-cite -j 2 --halt now,fail=1 "$CLI" sweep run "$OUT/jobs.csv" --row {} \
  --out "$OUT/rows-parallel/{}" -q ::: $(seq 0 $((N - 1)))
"$CLI" sweep collect "$OUT/rows-parallel" --out "$OUT/results-parallel.csv"
log "GNU parallel done"

test "$(grep -c ',ok,' "$OUT/results-slurm.csv")" -eq "$N"
# Identical in every column but the two timings (mean_update_us, wall_s: the machine's speed, not
# the simulation's result); and every row's trajectories.csv byte-identical.
python3 - "$OUT" "$N" <<'PY'
import csv, json, sys
out, n = sys.argv[1], int(sys.argv[2])
timing = {"mean_update_us", "wall_s"}
def table(name):
    with open(f"{out}/results-{name}.csv", newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, h in enumerate(rows[0]) if h not in timing]
    assert len(keep) == len(rows[0]) - len(timing), rows[0]
    return [[r[i] for i in keep] for r in rows]
slurm, par = table("slurm"), table("parallel")
assert len(slurm) == n + 1, slurm
assert slurm == par, f"results differ:\n{slurm}\n{par}"
# The grid values reached the rows: row 0 (speed factor 0.3) and row 3 (0.8) differ.
assert slurm[1][4:] != slurm[4][4:], (slurm[1], slurm[4])
for row in range(n):
    a, b = (open(f"{out}/rows-{k}/{row}/trajectories.csv", "rb").read() for k in ("slurm", "parallel"))
    assert a == b, f"row {row}: trajectories.csv differs"
    a, b = (json.load(open(f"{out}/rows-{k}/{row}/metrics.json")) for k in ("slurm", "parallel"))
    for m in (a, b):
        for k in timing:
            m.pop(k)
    assert a == b, f"row {row}: metrics.json differs"
print(f"{n} rows: results.csv identical but for {sorted(timing)}; trajectories.csv byte-identical")
PY
echo "sweep through Slurm: $N rows ok, identical to GNU parallel"
