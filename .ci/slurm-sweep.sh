#!/usr/bin/env bash
# The cluster path of `levee sweep`, run end to end on a real Slurm:
#
#   levee sweep SCENE --plan DIR  ->  sbatch --wait DIR/sweep.slurm  ->  levee sweep --collect DIR
#
# on a private single-node Slurm brought up on this machine, then checks that every member is
# `complete` and that the collected summary.csv equals the one `levee sweep SCENE -o OUT` writes
# when it runs the same scene here, then submits the array again and checks that no member file
# changed. Exits non-zero, saying why, if a check fails.
#
# Usage (as root, from anywhere):
#   [LEVEE=path/to/levee] .ci/slurm-sweep.sh [--break-member]
#
#   LEVEE           the levee binary (default: target/release/levee of this checkout)
#   --break-member  self-test: make one member's scene invalid after planning, so the array
#                   has a failing task; the script must then exit non-zero
#   SLURM_SWEEP_KEEP=1     keep the work directory even on success
#   SLURM_SWEEP_TIMEOUT=S  give up on the array after S seconds (default 600)
#
# Root is needed to install slurm-wlm and munge (apt-get, only if missing) and to run slurmd.
# Everything else (munge key and socket, slurm.conf, state, spool, logs, pid files) lives in one
# temporary directory, so an installed munge or Slurm is neither used nor changed; only the
# ports 6817 (slurmctld) and 6818 (slurmd) must be free.
set -euo pipefail

t0=$(date +%s.%N)
tlast=$t0
# Print a step with the time since the start and since the previous step.
step() {
  local now
  now=$(date +%s.%N)
  awk -v t0="$t0" -v t1="$tlast" -v t="$now" -v msg="$*" \
    'BEGIN { printf "[slurm-sweep %6.1f s | +%5.1f s] %s\n", t - t0, t - t1, msg }'
  tlast=$now
}
die() {
  echo "slurm-sweep: FAIL: $*" >&2
  exit 1
}

break_member=0
for a in "$@"; do
  case $a in
    --break-member) break_member=1 ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "slurm-sweep: unknown argument: $a" >&2; exit 2 ;;
  esac
done

[ "$(id -u)" -eq 0 ] || die "run as root (it installs packages and starts slurmd)"

repo=$(cd "$(dirname "$0")/.." && pwd)
LEVEE=${LEVEE:-$repo/target/release/levee}
[ -x "$LEVEE" ] || die "no levee binary at $LEVEE (build it, or set LEVEE)"
# absolute, because the array tasks run it from the plan directory
LEVEE=$(realpath "$LEVEE")

work=$(mktemp -d "${TMPDIR:-/tmp}/slurm-sweep.XXXXXX")
# munged wants every directory above its socket searchable by all and writable by no one else
chmod 711 "$work"
mkdir -m 711 "$work/munge"
mkdir -p "$work/slurm/state" "$work/slurm/spool"
export SLURM_CONF=$work/slurm/slurm.conf # read by the daemons and by sbatch, sinfo, scancel
socket=$work/munge/munge.socket

ok=0
# On any exit: cancel what is left in the queue (so no job step outlives slurmd), stop the
# daemons by their pid files, and remove the work directory unless something failed.
cleanup() {
  set +e
  if [ -f "$work/slurm/slurmctld.pid" ]; then
    scancel --user=root >/dev/null 2>&1
  fi
  local pids=() pid
  for f in slurm/slurmd slurm/slurmctld munge/munged; do
    pid=$(cat "$work/$f.pid" 2>/dev/null) && kill "$pid" 2>/dev/null && pids+=("$pid")
  done
  # they stop in parallel, in a second or two (slurmctld saves its state); then no mercy
  for pid in "${pids[@]}"; do
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid"
  done
  if [ "$ok" = 1 ] && [ "${SLURM_SWEEP_KEEP:-0}" != 1 ]; then
    rm -rf "$work"
  else
    echo "slurm-sweep: work directory kept: $work" >&2
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- packages ----------------------------------------------------------------------------------
# recommends skipped (a mail server, docs): the daemons need none of them
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
  || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge; } \
    >"$work/apt.log" 2>&1 || { cat "$work/apt.log" >&2; die "apt-get install slurm-wlm munge failed"; }
fi
step "packages: $(slurmctld -V), $(munged --version | awk '{print $1}')"

# --- a private munge and Slurm -----------------------------------------------------------------
# munge signs Slurm's messages with a key that all nodes share; this one-node cluster gets a
# fresh one.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --socket="$socket" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munged.seed"
munge -n -S "$socket" | unmunge -S "$socket" >/dev/null || die "munge does not work: $work/munge/munged.log"

host=$(hostname -s)
# CPUs, sockets, cores and RealMemory as slurmd detects them, so that the node registers
# without a mismatch (its first line: "NodeName=HOST CPUs=... RealMemory=...")
node=$(slurmd -C | head -n 1)
cat >"$SLURM_CONF" <<EOF
ClusterName=levee-ci
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=6817
SlurmdPort=6818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$work/slurm/state
SlurmdSpoolDir=$work/slurm/spool
SlurmctldPidFile=$work/slurm/slurmctld.pid
SlurmdPidFile=$work/slurm/slurmd.pid
SlurmctldLogFile=$work/slurm/slurmctld.log
SlurmdLogFile=$work/slurm/slurmd.log
# No cgroups: containers often lack cgroup v2 delegation, and one test node needs no
# confinement. Processes are tracked through /proc.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
# one array task per CPU at a time; memory is not a consumable here
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MailProg=/bin/true
# Quick turns for a short array. sbatch --wait first polls after 2 s and quadruples its pause
# (2, 8, 32 s) while the pause is under MinJobAge/2: with MinJobAge=5 it polls every 2 s, and
# a finished task's record stays 5 s, long enough to be seen. batch_sched_delay=0 starts the
# next task as soon as a CPU is free instead of at the next 3-second scheduling round.
MinJobAge=5
SchedulerParameters=batch_sched_delay=0
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld
slurmd
for _ in $(seq 100); do
  [ "$(sinfo -h -n "$host" -o %T 2>/dev/null)" = idle ] && break
  sleep 0.3
done
[ "$(sinfo -h -n "$host" -o %T 2>/dev/null)" = idle ] \
  || die "node $host not idle: $(sinfo -N 2>&1); see $work/slurm/*.log"
step "slurm up: $node"

# --- the sweep ---------------------------------------------------------------------------------
# 8 members (mu_s x alpha = 4 x 2) on N = 250 cells, each well under a second: to t = 1000
# the liquid passes all four stages and some escapes the crests, so every column of the
# summary carries a value worth comparing.
cat >"$work/scene.toml" <<'EOF'
name = "slurm-ci"
t_end = 1000.0

[domain]
cells = 250

[output]
trajectory = false

[sweep]
mu_s = [0.1, 0.2, 0.3, 0.4]
alpha = [1.0, 10.0]
EOF
plan=$work/plan
"$LEVEE" sweep "$work/scene.toml" --plan "$plan" --levee "$LEVEE"
members=$(wc -l <"$plan/commands.txt")
if [ "$break_member" = 1 ]; then
  scenes=("$plan"/*.toml)
  bad=${scenes[0]}
  echo 'not_a_scene_key = 1' >>"$bad"
  echo "slurm-sweep: --break-member: made $(basename "$bad") invalid" >&2
fi

# sbatch --wait returns when the whole array has ended, with the highest exit code of its tasks
sbatch_rc=0
(cd "$plan" && timeout "${SLURM_SWEEP_TIMEOUT:-600}" sbatch --wait --parsable sweep.slurm) \
  >"$work/jobid" || sbatch_rc=$?
step "slurm array of $members members done (job $(cat "$work/jobid"), sbatch exit $sbatch_rc)"

collect_rc=0
"$LEVEE" sweep --collect "$plan" >"$work/collect.txt" 2>&1 || collect_rc=$?
cat "$work/collect.txt"
step "collected (exit $collect_rc)"

local_rc=0
"$LEVEE" sweep "$work/scene.toml" -o "$work/local" >"$work/local.txt" 2>&1 || local_rc=$?
step "the same sweep run locally (exit $local_rc)"

# --- checks ------------------------------------------------------------------------------------
fail=()
# print every failure found so far and exit 1, or return if there is none
fail_if_any() {
  [ ${#fail[@]} -eq 0 ] && return
  for f in "${fail[@]}"; do echo "slurm-sweep: FAIL: $f" >&2; done
  exit 1
}
[ "$sbatch_rc" = 0 ] || fail+=("sbatch --wait exited $sbatch_rc: some array task failed")
[ "$collect_rc" = 0 ] || fail+=("levee sweep --collect exited $collect_rc: $(grep '^missing' "$work/collect.txt" | tr '\n' ' ')")
[ "$local_rc" = 0 ] || fail+=("local levee sweep exited $local_rc: $(tail -n 3 "$work/local.txt" | tr '\n' ' ')")

summary=$plan/summary.csv
for f in "$summary" "$work/local/summary.csv"; do
  [ -f "$f" ] || { fail+=("no $f"); fail_if_any; }
done

# every member of commands.txt has a row in summary.csv, says `complete` there and in its file
status_col=$(head -n 1 "$summary" | tr ',' '\n' | grep -n -x status | cut -d: -f1)
rows=$(($(wc -l <"$summary") - 1))
[ "$rows" = "$members" ] || fail+=("summary.csv has $rows rows for $members members")
task=0 # array task ids count the lines of commands.txt from 0
while IFS= read -r line; do
  out=$(echo "$line" | awk '{for (i = 1; i < NF; i++) if ($i == "-o") print $(i + 1)}')
  name=${out%.h5}
  row_status=$(awk -F, -v m="$name" -v c="$status_col" '$1 == m {print $c}' "$summary")
  [ "$row_status" = complete ] || fail+=("member $name: status in summary.csv is '${row_status:-missing}'")
  if [ -f "$plan/$out" ]; then
    "$LEVEE" inspect "$plan/$out" | grep -q -x 'status: *complete' \
      || fail+=("member $name: levee inspect: $("$LEVEE" inspect "$plan/$out" 2>&1 | grep -m1 status)")
  else
    fail+=("member $name: no file $out; its task log ends: $(tail -n 3 "$plan"/slurm-*_"$task".out 2>/dev/null | tr '\n' ' ')")
  fi
  task=$((task + 1))
done <"$plan/commands.txt"

# The two summaries must agree exactly (Rust prints each float in its shortest round-trip form,
# so equal text is equal bits), except the last column, `file`: it is the member file's path,
# under the plan directory in one and under the local output directory in the other. Of it
# only the file name is compared.
strip_dir() {
  awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "file") f = i }
    { if (f) { n = split($f, p, "/"); $f = p[n] } print }' "$1"
}
if ! diff <(strip_dir "$summary") <(strip_dir "$work/local/summary.csv") >"$work/summary.diff"; then
  fail+=("the Slurm summary differs from the local one (< slurm, > local):
$(head -n 40 "$work/summary.diff")")
fi

fail_if_any
step "$members members complete on Slurm, summary.csv equal to the local sweep's"

# The same array submitted again (a re-submission, or every task requeued): each task finds its
# member complete from its scene and changes nothing.
(cd "$plan" && md5sum ./*.h5) >"$work/before.md5"
resubmit_rc=0
(cd "$plan" && timeout "${SLURM_SWEEP_TIMEOUT:-600}" sbatch --wait --parsable sweep.slurm) \
  >"$work/jobid2" || resubmit_rc=$?
step "the array submitted again (job $(cat "$work/jobid2"), sbatch exit $resubmit_rc)"
[ "$resubmit_rc" = 0 ] || fail+=("the re-submitted array exited $resubmit_rc")
(cd "$plan" && md5sum --quiet -c "$work/before.md5") >"$work/after.md5" 2>&1 \
  || fail+=("the re-submitted array changed member files: $(tr '\n' ' ' <"$work/after.md5")")
done_logs=$(grep -l 'nothing to do' "$plan"/slurm-"$(cat "$work/jobid2")"_*.out 2>/dev/null | wc -l)
[ "$done_logs" = "$members" ] || fail+=("$done_logs of $members re-submitted tasks said 'nothing to do'")
fail_if_any
ok=1
step "OK: $members members complete on Slurm, summary.csv equal to the local sweep's, a re-submitted array changed nothing"
