#!/bin/bash
# CTest: a sweep through a real single-node Slurm (plan -> sbatch --array scripts/slurm-sweep.sh ->
# collect), compared with the same rows run through GNU parallel.
#
# The test starts its own munged, slurmctld and slurmd (as root, SlurmUser=root) on free ports,
# with the key, slurm.conf, state, spool, logs and sockets all under OUT/slurm; SLURM_CONF points
# the daemons and the clients there, so no system-wide Slurm or MUNGE configuration is read or
# touched. Every daemon is stopped on exit (also on failure) and the test fails if a process of it
# is left behind. Exit 77 (CTest skip) when not root or a binary is missing (Debian packages
# slurm-wlm and munge; scripts/setup installs them).
#
#   sweep_slurm.sh AUTORVO SOURCE_DIR SCENE OUT
set -euo pipefail
CLI=$1
SRC=$2
SCENE=$3
OUT=$4

T0=${EPOCHREALTIME/./}
log() {
  local ds=$(((${EPOCHREALTIME/./} - T0) / 100000))
  echo "[$((ds / 10)).$((ds % 10)) s] $*"
}
skip() {
  echo "skipped: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "needs root (starts slurmctld and slurmd with SlurmUser=root)"
for b in munged mungekey slurmctld slurmd sbatch sinfo squeue scancel scontrol; do
  command -v "$b" >/dev/null 2>&1 ||
    skip "$b is not on PATH (Debian packages slurm-wlm and munge; scripts/setup installs them)"
done
command -v parallel >/dev/null 2>&1 || skip "GNU parallel is not installed (Debian package 'parallel')"
command -v python3 >/dev/null 2>&1 || skip "python3 is not installed"

# Nothing of a surrounding Slurm (e.g. ctest run inside an allocation) reaches the private one.
for v in $(env | sed -n 's/^\(SLURM_[A-Za-z0-9_]*\|SBATCH_[A-Za-z0-9_]*\|SQUEUE_[A-Za-z0-9_]*\|SINFO_[A-Za-z0-9_]*\)=.*/\1/p'); do
  unset "$v"
done

S=$OUT/slurm # the private Slurm: slurm.conf, munge key, state, spool, logs, sockets
CONF=$S/slurm.conf

# PIDs of the processes this test (or an earlier, killed run of it) started: their command line
# names the private folder (munged, slurmctld, slurmd) or their environment points SLURM_CONF at it
# (slurmscriptd, slurmstepd, the rows it runs).
ours() {
  python3 - "$S/" "SLURM_CONF=$CONF" <<'PY'
import os, sys
folder, conf = (a.encode() for a in sys.argv[1:])
for p in filter(str.isdigit, os.listdir("/proc")):
    if int(p) == os.getpid():
        continue
    try:
        cmd = open(f"/proc/{p}/cmdline", "rb").read()
        env = open(f"/proc/{p}/environ", "rb").read().split(b"\0")
    except OSError:  # ended meanwhile, or a kernel thread
        continue
    if folder in cmd or conf in env:
        print(p)
PY
}
show() { for p in "$@"; do echo "  $p: $(tr '\0' ' ' 2>/dev/null <"/proc/$p/cmdline")"; done; }
# Wait up to $1 tenths of a second for PIDs $2... to end.
wait_gone() {
  local n=$1 p alive
  shift
  while [ "$n" -gt 0 ]; do
    alive=
    for p in "$@"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ -z "$alive" ] && return 0
    sleep 0.1
    n=$((n - 1))
  done
  return 1
}
stop() { # PIDs: TERM, then KILL after 10 s
  [ $# -gt 0 ] || return 0
  kill -TERM "$@" 2>/dev/null || true
  wait_gone 100 "$@" || { kill -KILL "$@" 2>/dev/null || true; wait_gone 20 "$@" || true; }
}

# Leftovers of an earlier run that was killed before its cleanup (e.g. a CTest timeout).
mapfile -t stale < <(ours)
if [ ${#stale[@]} -gt 0 ]; then
  echo "stopping processes left by an earlier run:"
  show "${stale[@]}"
  kill -KILL "${stale[@]}" 2>/dev/null || true
  wait_gone 50 "${stale[@]}" || true
fi
if [ -f "$OUT/short-dir" ]; then
  case $(cat "$OUT/short-dir") in /tmp/autorvo-slurm.*) rm -rf "$(cat "$OUT/short-dir")" ;; esac
fi
rm -rf "$OUT"
mkdir -p "$S/state" "$S/log" "$S/key" "$OUT/logs"
chmod 700 "$S/key"

# Unix sockets (munged's, and slurmd's per step in its spool) have a 108-byte path limit: a deep
# build folder puts them in a short folder under /tmp instead, removed at the end.
SHORT=
if [ ${#S} -le 60 ]; then
  RUN=$S/run
  mkdir -p "$RUN"
else
  SHORT=$(mktemp -d /tmp/autorvo-slurm.XXXXXX)
  echo "$SHORT" >"$OUT/short-dir"
  RUN=$SHORT
fi
chmod 755 "$RUN"
mkdir -p "$RUN/spool"

MUNGED=() SLURM=() # the daemons' PIDs
cleanup() {
  local rc=$? left
  set +e
  trap - EXIT INT TERM HUP
  if [ ${#SLURM[@]} -gt 0 ] && kill -0 "${SLURM[0]}" 2>/dev/null; then
    scancel --quiet --user=root 2>/dev/null
    for _ in $(seq 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  stop "${SLURM[@]}"
  stop "${MUNGED[@]}"
  # slurmstepd and slurmscriptd end on their own shortly after their daemon.
  for _ in $(seq 50); do [ -z "$(ours)" ] && break; sleep 0.2; done
  mapfile -t left < <(ours)
  if [ ${#left[@]} -gt 0 ]; then
    echo "FAIL: processes left behind (now killed):"
    show "${left[@]}"
    stop "${left[@]}"
    rc=1
  else
    log "munged, slurmctld and slurmd stopped, no process left"
  fi
  [ -n "$SHORT" ] && rm -rf "$SHORT"
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for f in munged.out slurmctld.log slurmd.log; do
      [ -f "$S/log/$f" ] || continue
      echo "---- $S/log/$f (last 30 lines)"
      tail -n 30 "$S/log/$f"
    done
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP

# Two free TCP ports for slurmctld and slurmd.
read -r CTLD_PORT SLURMD_PORT < <(python3 -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss:
    s.bind(("", 0))
print(*[s.getsockname()[1] for s in ss])')
[ -n "$SLURMD_PORT" ] || { echo "FAIL: no free ports"; exit 1; }

# The daemons stay in the foreground as children of this script (logging to stderr), so that a
# CTest timeout, which kills the test's process tree, takes them too.
mungekey --create --keyfile="$S/key/munge.key"
munged --foreground --force --socket="$RUN/munge.socket" --key-file="$S/key/munge.key" \
  --pid-file="$S/key/munged.pid" --seed-file="$S/key/munged.seed" \
  >"$S/log/munged.out" 2>&1 &
MUNGED=($!)

HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) * 9 / 10 / 1024))
touch "$S/plugstack.conf"
cat >"$CONF" <<EOF
# Written by tests/headless/sweep_slurm.sh: a private single-node Slurm for one test run.
ClusterName=autorvo-test
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$RUN/munge.socket
StateSaveLocation=$S/state
SlurmdSpoolDir=$RUN/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
PlugStackConfig=$S/plugstack.conf
MailProg=/bin/true
# No cgroups (a container or VM may not delegate them): processes tracked through /proc.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
NodeName=localhost NodeHostname=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$CONF

for _ in $(seq 50); do [ -S "$RUN/munge.socket" ] && break; sleep 0.1; done
[ -S "$RUN/munge.socket" ] || { echo "FAIL: munged did not create its socket"; exit 1; }
slurmctld -D -f "$CONF" >"$S/log/slurmctld.out" 2>&1 &
SLURM=($!)
slurmd -D -f "$CONF" -N localhost >"$S/log/slurmd.out" 2>&1 &
SLURM+=($!)

# The node registers and becomes idle.
state=
for _ in $(seq 150); do
  state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || { echo "FAIL: node not idle after 30 s (state: '${state}')"; exit 1; }
log "private Slurm up: node localhost idle (slurmctld port $CTLD_PORT, slurmd port $SLURMD_PORT)"

# The rows: sweep_parallel.sh's grid, 3 s long, where the two speed factors differ in the metrics.
cat >"$OUT/grid.json" <<JSON
{"command": "run", "scene": "$SCENE", "method": "direct", "duration": 3, "seeds": [1, 2, 3],
 "grid": {"direct.speed_factor": [0.3, 0.8]}}
JSON
"$CLI" sweep plan "$OUT/grid.json" --out "$OUT/jobs.csv"
N=$(($(wc -l <"$OUT/jobs.csv") - 1))
test "$N" -eq 6

# The README's line (its logs, slurm-sweep-JOB_TASK.log, go to the submit folder). Polled rather
# than `sbatch --wait`, which sleeps 2 s then 8 s between its checks.
cd "$OUT/logs"
JOB=$(AUTORVO=$CLI sbatch --parsable --array=0-$((N - 1)) \
  "$SRC/scripts/slurm-sweep.sh" "$OUT/jobs.csv" "$OUT/rows-slurm")
JOB=${JOB%%;*}
cd "$OUT"
tasks() { scontrol show job -o "$JOB"; }
done=0
end=$((SECONDS + 120)) # well inside the CTest TIMEOUT (300 s), so that the cleanup runs
while [ "$SECONDS" -lt "$end" ]; do
  done=$(tasks | grep -c 'JobState=COMPLETED ' || true)
  [ "$done" -eq "$N" ] && break
  if tasks | grep -Eq 'JobState=(FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED) '; then
    break
  fi
  sleep 0.2
done
if [ "$done" -ne "$N" ] || [ "$(tasks | grep -c 'ExitCode=0:0 ')" -ne "$N" ]; then
  echo "FAIL: array job $JOB: not every one of its $N tasks COMPLETED with exit code 0:0"
  tasks | sed -E 's/.* ArrayTaskId=([^ ]*) .* JobState=([^ ]*) .* ExitCode=([^ ]*) .*/  task \1: \2, exit code \3/'
  cat "$OUT"/logs/*.log
  exit 1
fi
log "array job $JOB done: $N tasks COMPLETED, exit code 0"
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
