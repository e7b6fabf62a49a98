#!/bin/sh
# CTest: a small sweep through GNU parallel (plan -> parallel sweep run -> collect), exactly the
# README's line. Exit 77 (CTest skip) when GNU parallel is not installed.
set -eu
CLI=$1
SCENE=$2
OUT=$3
if ! command -v parallel >/dev/null 2>&1; then
  echo "skipped: GNU parallel is not installed (Debian package 'parallel')"
  exit 77
fi
rm -rf "$OUT"
mkdir -p "$OUT"
cat >"$OUT/grid.json" <<JSON
{"command": "run", "scene": "$SCENE", "method": "direct", "duration": 0.5, "seeds": [1, 2, 3],
 "grid": {"direct.speed_factor": [0.3, 0.8]}}
JSON
"$CLI" sweep plan "$OUT/grid.json" --out "$OUT/jobs.csv"
N=$(($(wc -l <"$OUT/jobs.csv") - 1))
test "$N" -eq 6
parallel --will-cite -j 2 --halt now,fail=1 "$CLI" sweep run "$OUT/jobs.csv" --row {} --out "$OUT/rows/{}" -q ::: $(seq 0 $((N - 1)))
"$CLI" sweep collect "$OUT/rows" --out "$OUT/results.csv"
test "$(grep -c ',ok,' "$OUT/results.csv")" -eq 6
# Same seed, different speed factor -> different rows: the grid values reached the runs.
grep -q '"direct.speed_factor": 0.8' "$OUT/rows/5/run.json"
echo "sweep through GNU parallel: $N rows ok"
