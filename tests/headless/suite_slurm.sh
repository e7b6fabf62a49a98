#!/bin/bash
# CTest (label suite): the benchmark suite through a real single-node Slurm, the README's lines word
# for word (suite plan -> sbatch --array scripts/slurm-suite.sh -> suite report, from a submit
# folder holding build/bin/autorvo and scripts/, so the script's default binary path is the one
# used), compared with the same plan run by `suite run --jobs 2`: plan.csv byte-identical; rows.csv,
# report.csv, every row's metrics.json and row.json identical but for timing; scene.json
# byte-identical; the report's numbers recomputed from the rows (suite_check.py).
#
# The private Slurm (tests/headless/private_slurm.sh: its own munged, slurmctld and slurmd on free
# ports, everything under OUT/slurm, stopped on exit, the test fails if a process of it is left)
# runs the rows. Exit 77 (CTest skip) when not root or a binary is missing (Debian packages
# slurm-wlm and munge; scripts/setup installs them).
#
#   suite_slurm.sh AUTORVO SOURCE_DIR OUT
set -euo pipefail
CLI=$1
SRC=$2
OUT=$3
PY=${PYTHON:-/usr/bin/python3}
CHECK="$PY $SRC/tests/headless/suite_check.py"
# Two families x 2 development seeds x 3 methods = 12 rows of 8 agents for 15 s (a second each).
# shellcheck disable=SC2054 # the commas are the options' own
ARGS=(--families open-square,bidirectional-corridor --seeds 1-2 --methods autorvo,cnd,orca
  --agents 8 --duration 15)

. "$SRC/tests/headless/private_slurm.sh"
slurm_require
slurm_init "$OUT/slurm"
rm -rf "$OUT"
# The submit folder, laid out like a checkout: scripts/ and build/bin/autorvo.
W=$OUT/work
mkdir -p "$W/build/bin"
ln -s "$CLI" "$W/build/bin/autorvo"
ln -s "$SRC/scripts" "$W/scripts"
slurm_start

cd "$W"
"$CLI" suite plan "${ARGS[@]}" --out out/suite-rep
N=$(($(wc -l <out/suite-rep/plan.csv) - 1))
test "$N" -eq 12
# The README's line: sbatch --array=0-$((N - 1)) scripts/slurm-suite.sh out/suite-rep
slurm_array "$W" "$N" scripts/slurm-suite.sh out/suite-rep
test "$(find "$W" -maxdepth 1 -name "slurm-suite-${JOB}_*.log" | wc -l)" -eq "$N"
"$CLI" suite report out/suite-rep
for f in report.md report.csv rows.csv report.json; do test -s "out/suite-rep/report/$f"; done
if "$PY" -c "import matplotlib" 2>/dev/null; then
  for fam in open-square bidirectional-corridor; do test -s "out/suite-rep/report/plot-$fam.png"; done
fi
$CHECK report out/suite-rep

# The same plan without Slurm.
"$CLI" suite run "${ARGS[@]}" --jobs 2 --out "$OUT/run" -q
log "suite run --jobs 2 done"
cmp out/suite-rep/plan.csv "$OUT/run/plan.csv"
$CHECK same-rows "$OUT/run/report/rows.csv" out/suite-rep/report/rows.csv
$CHECK same-rows "$OUT/run/report/report.csv" out/suite-rep/report/report.csv
# Per row: scene.json byte-identical; metrics.json and row.json identical but for the timings
# (suite_check.py's TIMING: cpu_s, wall_s, mean_update_us, decisions_per_cpu_s) and, in row.json,
# load_average (the machine's) and command (which process ran the row: under Slurm it must be the
# script's `suite row`).
"$PY" - out/suite-rep "$OUT/run" "$N" "$SRC/tests/headless" <<'PY'
import json, sys
slurm, run, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
sys.path.insert(0, sys.argv[4])
from suite_check import TIMING
skip = TIMING | {"load_average", "command"}
for k in range(n):
    a, b = (open(f"{d}/rows/{k}/scene.json", "rb").read() for d in (slurm, run))
    assert a == b, f"row {k}: scene.json differs"
    for name in ("metrics.json", "row.json"):
        a, b = (json.load(open(f"{d}/rows/{k}/{name}")) for d in (slurm, run))
        if name == "row.json":
            want = f"build/bin/autorvo suite row out/suite-rep --row {k} --quiet"
            assert a["command"] == want, (a["command"], want)
        diff = sorted(x for x in set(a) | set(b) if x not in skip and a.get(x) != b.get(x))
        assert not diff, f"row {k}: {name} differs in {diff}"
print(f"{n} rows: scene.json byte-identical, metrics.json and row.json identical but for {sorted(skip)}")
PY
echo "suite through Slurm: $N rows ok, same results as suite run --jobs 2"
