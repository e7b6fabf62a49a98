#!/bin/sh
# CTest (label suite): a small suite end to end. `suite run --jobs 2` over two generated families
# x 2 seeds x autorvo, cnd, orca; the report's numbers recomputed from the rows; one row run again
# gives the same metrics; a resumed run skips the rows already done. With "parallel" as $4 the same
# plan runs through GNU parallel instead and must give the same results as the first run (exit 77,
# CTest skip, when GNU parallel is not installed). The README's commands, word for word.
set -eu
CLI=$1
SRC=$2
OUT=$3
MODE=${4:-run}
PY=${PYTHON:-/usr/bin/python3}
CHECK="$PY $SRC/tests/headless/suite_check.py"
ARGS="--families open-square,bidirectional-corridor --seeds 1-2 --methods autorvo,cnd,orca --agents 12 --duration 15"

if [ "$MODE" = parallel ]; then
  if ! command -v parallel >/dev/null 2>&1; then
    echo "skipped: GNU parallel is not installed (Debian package 'parallel')"
    exit 77
  fi
  test -f "$OUT/a/report/rows.csv" || { echo "run the suite/smoke test first (fixture)"; exit 1; }
  rm -rf "$OUT/p"
  # shellcheck disable=SC2086
  "$CLI" suite plan $ARGS --out "$OUT/p"
  N=$(($(wc -l <"$OUT/p/plan.csv") - 1))
  test "$N" -eq 12
  parallel --will-cite -j 2 "$CLI" suite row "$OUT/p" --row {} -q ::: $(seq 0 $((N - 1)))
  "$CLI" suite report "$OUT/p" -q
  $CHECK report "$OUT/p"
  $CHECK same-rows "$OUT/a/report/rows.csv" "$OUT/p/report/rows.csv"
  $CHECK same-rows "$OUT/a/report/report.csv" "$OUT/p/report/report.csv"
  echo "suite through GNU parallel: $N rows, same results as suite run --jobs 2"
  exit 0
fi

rm -rf "$OUT"
mkdir -p "$OUT"
# shellcheck disable=SC2086
"$CLI" suite run $ARGS --jobs 2 --out "$OUT/a" >"$OUT/run1.txt"
cat "$OUT/run1.txt"
grep -q "suite: 12 rows, 0 already done, 12 to run, 2 at once" "$OUT/run1.txt"
for f in report.md report.csv rows.csv report.json; do test -s "$OUT/a/report/$f"; done
if "$PY" -c "import matplotlib" 2>/dev/null; then
  for fam in open-square bidirectional-corridor; do test -s "$OUT/a/report/plot-$fam.png"; done
fi
test ! -e "$OUT/a/rows/0/trajectories.csv"
grep -q "development" "$OUT/a/report/report.md"
$CHECK report "$OUT/a"

# One row again: identical metrics (timing aside).
cp "$OUT/a/rows/4/metrics.json" "$OUT/metrics-4-first.json"
"$CLI" suite row "$OUT/a" --row 4 -q
$CHECK same-metrics "$OUT/metrics-4-first.json" "$OUT/a/rows/4/metrics.json"

# Resume: a row whose row.json is gone (an interrupted run) is the only one run again.
rm "$OUT/a/rows/7/row.json"
# shellcheck disable=SC2086
"$CLI" suite run $ARGS --jobs 2 --out "$OUT/a" >"$OUT/run2.txt"
cat "$OUT/run2.txt"
grep -q "suite: 12 rows, 11 already done, 1 to run" "$OUT/run2.txt"
test -s "$OUT/a/rows/7/row.json"
$CHECK report "$OUT/a"
echo "suite smoke: ok"
