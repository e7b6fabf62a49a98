# shellcheck shell=bash
# A private single-node Slurm for one CTest run, sourced (bash) by the tests that submit through
# it: sweep_slurm.sh (cli/sweep-through-slurm) and suite_slurm.sh (suite/through-slurm).
#
# It starts its own munged, slurmctld and slurmd (as root, SlurmUser=root) on free ports, with the
# key, slurm.conf, state, spool, logs and sockets all under one folder of the test's; SLURM_CONF
# points the daemons and the clients there, so no system-wide Slurm or MUNGE configuration is read
# or touched. Every daemon is stopped on exit (also on failure) and the test fails if a process of
# it is left behind.
#
#   . private_slurm.sh
#   slurm_require              # exit 77 (CTest skip) unless root with slurm-wlm, munge and python3
#   slurm_init DIR             # the private Slurm's folder (its own, under the test's output);
#                              # stops what an earlier, killed run on DIR left and removes DIR
#   ...                        # the test clears its output folder, checks its own tools
#   slurm_start                # daemons up, node idle, SLURM_CONF exported; EXIT trap stops them
#   slurm_array SUBMIT_DIR N SCRIPT ARGS...   # sbatch --array=0-(N-1) SCRIPT ARGS from SUBMIT_DIR
#                              # (its logs land there), polled until every task COMPLETED with
#                              # exit code 0 (else FAIL with the tasks' states and logs); sets JOB
#
# Processes are told apart by their private folder alone: a process is this run's when its command
# line names DIR/ (munged, slurmctld, slurmd) or its environment holds AUTORVO_TEST_SLURM=DIR
# exactly, a variable exported just before the daemons start, which slurmscriptd, slurmstepd and the
# tasks inherit (not SLURM_CONF, which a developer may have exported in the shell that runs ctest).
# Two tests on different folders (e.g. under ctest -j) therefore never stop each other's daemons,
# and need no lock.

SLURM_T0=${EPOCHREALTIME/./}
log() {
  local ds=$(((${EPOCHREALTIME/./} - SLURM_T0) / 100000))
  echo "[$((ds / 10)).$((ds % 10)) s] $*"
}
skip() {
  echo "skipped: $*"
  exit 77
}

slurm_require() {
  local b
  [ "$(id -u)" -eq 0 ] || skip "needs root (starts slurmctld and slurmd with SlurmUser=root)"
  for b in munged mungekey slurmctld slurmd sbatch sinfo squeue scancel scontrol; do
    command -v "$b" >/dev/null 2>&1 ||
      skip "$b is not on PATH (Debian packages slurm-wlm and munge; scripts/setup installs them)"
  done
  command -v python3 >/dev/null 2>&1 || skip "python3 is not installed"
}

# PIDs of the processes this run (or an earlier, killed run on the same folder) started; never
# this process's own ancestors (the test, ctest, the shell that ran it).
slurm_ours() {
  python3 - "$SLURM_DIR/" "AUTORVO_TEST_SLURM=$SLURM_DIR" <<'PY'
import os, sys
folder, mark = (a.encode() for a in sys.argv[1:])
mine, p = {os.getpid()}, os.getppid()
while p > 1 and p not in mine:
    mine.add(p)
    try:
        p = int(open(f"/proc/{p}/stat").read().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        break
for p in filter(str.isdigit, os.listdir("/proc")):
    if int(p) in mine:
        continue
    try:
        cmd = open(f"/proc/{p}/cmdline", "rb").read()
        env = open(f"/proc/{p}/environ", "rb").read().split(b"\0")
    except OSError:  # ended meanwhile, or a kernel thread
        continue
    if folder in cmd or mark in env:
        print(p)
PY
}
slurm_show() { for p in "$@"; do echo "  $p: $(tr '\0' ' ' 2>/dev/null <"/proc/$p/cmdline")"; done; }
# Wait up to $1 tenths of a second for PIDs $2... to end.
slurm_wait_gone() {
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
slurm_kill() { # PIDs: TERM, then KILL after 10 s
  [ $# -gt 0 ] || return 0
  kill -TERM "$@" 2>/dev/null || true
  slurm_wait_gone 100 "$@" || { kill -KILL "$@" 2>/dev/null || true; slurm_wait_gone 20 "$@" || true; }
}

slurm_init() {
  local v stale
  SLURM_DIR=${1:?slurm_init DIR}
  SLURM_CONF_FILE=$SLURM_DIR/slurm.conf
  SLURM_MUNGED=() SLURM_DAEMONS=() SLURM_SHORT=
  # Nothing of a surrounding Slurm (e.g. ctest run inside an allocation) reaches the private one.
  for v in $(env | sed -n 's/^\(SLURM_[A-Za-z0-9_]*\|SBATCH_[A-Za-z0-9_]*\|SQUEUE_[A-Za-z0-9_]*\|SINFO_[A-Za-z0-9_]*\)=.*/\1/p'); do
    unset "$v"
  done
  unset AUTORVO_TEST_SLURM
  # Leftovers of an earlier run that was killed before its cleanup (e.g. a CTest timeout).
  mapfile -t stale < <(slurm_ours)
  if [ ${#stale[@]} -gt 0 ]; then
    echo "stopping processes left by an earlier run:"
    slurm_show "${stale[@]}"
    kill -KILL "${stale[@]}" 2>/dev/null || true
    slurm_wait_gone 50 "${stale[@]}" || true
  fi
  if [ -f "$SLURM_DIR/short-dir" ]; then
    case $(cat "$SLURM_DIR/short-dir") in /tmp/autorvo-slurm.*) rm -rf "$(cat "$SLURM_DIR/short-dir")" ;; esac
  fi
  rm -rf "$SLURM_DIR"
}

slurm_cleanup() {
  local rc=$? left f
  set +e
  trap - EXIT INT TERM HUP
  if [ ${#SLURM_DAEMONS[@]} -gt 0 ] && kill -0 "${SLURM_DAEMONS[0]}" 2>/dev/null; then
    scancel --quiet --user=root 2>/dev/null
    for _ in $(seq 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  slurm_kill "${SLURM_DAEMONS[@]}"
  slurm_kill "${SLURM_MUNGED[@]}"
  # slurmstepd and slurmscriptd end on their own shortly after their daemon.
  for _ in $(seq 50); do [ -z "$(slurm_ours)" ] && break; sleep 0.2; done
  mapfile -t left < <(slurm_ours)
  if [ ${#left[@]} -gt 0 ]; then
    echo "FAIL: processes left behind (now killed):"
    slurm_show "${left[@]}"
    slurm_kill "${left[@]}"
    rc=1
  else
    log "munged, slurmctld and slurmd stopped, no process left"
  fi
  [ -n "$SLURM_SHORT" ] && rm -rf "$SLURM_SHORT"
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for f in munged.out slurmctld.log slurmd.log; do
      [ -f "$SLURM_DIR/log/$f" ] || continue
      echo "---- $SLURM_DIR/log/$f (last 30 lines)"
      tail -n 30 "$SLURM_DIR/log/$f"
    done
  fi
  exit "$rc"
}

slurm_start() {
  local S=$SLURM_DIR CONF=$SLURM_CONF_FILE RUN CTLD_PORT SLURMD_PORT HOST CPUS MEM_MB state
  mkdir -p "$S/state" "$S/log" "$S/key"
  chmod 700 "$S/key"
  # Unix sockets (munged's, and slurmd's per step in its spool) have a 108-byte path limit: a deep
  # build folder puts them in a short folder under /tmp instead, removed at the end.
  if [ ${#S} -le 60 ]; then
    RUN=$S/run
    mkdir -p "$RUN"
  else
    SLURM_SHORT=$(mktemp -d /tmp/autorvo-slurm.XXXXXX)
    echo "$SLURM_SHORT" >"$S/short-dir"
    RUN=$SLURM_SHORT
  fi
  chmod 755 "$RUN"
  mkdir -p "$RUN/spool"

  trap slurm_cleanup EXIT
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

  export AUTORVO_TEST_SLURM=$S # marks every process started from here on (slurm_ours)
  # The daemons stay in the foreground as children of the test's shell (logging to stderr), so
  # that a CTest timeout, which kills the test's process tree, takes them too.
  mungekey --create --keyfile="$S/key/munge.key"
  munged --foreground --force --socket="$RUN/munge.socket" --key-file="$S/key/munge.key" \
    --pid-file="$S/key/munged.pid" --seed-file="$S/key/munged.seed" \
    >"$S/log/munged.out" 2>&1 &
  SLURM_MUNGED=($!)

  HOST=$(hostname -s)
  CPUS=$(nproc)
  MEM_MB=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) * 9 / 10 / 1024))
  touch "$S/plugstack.conf"
  cat >"$CONF" <<EOF
# Written by tests/headless/private_slurm.sh: a private single-node Slurm for one test run.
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
  SLURM_DAEMONS=($!)
  slurmd -D -f "$CONF" -N localhost >"$S/log/slurmd.out" 2>&1 &
  SLURM_DAEMONS+=($!)

  # The node registers and becomes idle.
  state=
  for _ in $(seq 150); do
    state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.2
  done
  [ "$state" = idle ] || { echo "FAIL: node not idle after 30 s (state: '${state}')"; exit 1; }
  log "private Slurm up: node localhost idle (slurmctld port $CTLD_PORT, slurmd port $SLURMD_PORT)"
}

# The tasks' states, one line each (scontrol's one-line form of every task of the array).
slurm_tasks() { scontrol show job -o "$JOB"; }

slurm_array() {
  local dir=$1 n=$2 done=0 end
  shift 2
  # Polled rather than `sbatch --wait`, which sleeps 2 s then 8 s between its checks.
  JOB=$(cd "$dir" && sbatch --parsable --array=0-$((n - 1)) "$@")
  JOB=${JOB%%;*}
  end=$((SECONDS + 120)) # well inside the tests' CTest TIMEOUT (300 s), so that the cleanup runs
  while [ "$SECONDS" -lt "$end" ]; do
    done=$(slurm_tasks | grep -c 'JobState=COMPLETED ' || true)
    [ "$done" -eq "$n" ] && break
    if slurm_tasks | grep -Eq 'JobState=(FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED) '; then
      break
    fi
    sleep 0.2
  done
  if [ "$done" -ne "$n" ] || [ "$(slurm_tasks | grep -c 'ExitCode=0:0 ')" -ne "$n" ]; then
    echo "FAIL: array job $JOB: not every one of its $n tasks COMPLETED with exit code 0:0"
    slurm_tasks | sed -E 's/.* ArrayTaskId=([^ ]*) .* JobState=([^ ]*) .* ExitCode=([^ ]*) .*/  task \1: \2, exit code \3/'
    cat "$dir"/*.log
    exit 1
  fi
  log "array job $JOB done: $n tasks COMPLETED, exit code 0"
}
