#!/usr/bin/env bash
# Proves the scale-out recipes on a real single-node Slurm cluster and with
# GNU parallel: configs/cluster-test.yaml is run once in one process as the
# reference, then
#   1. as a Slurm array of 3 shards plus the dependent report job
#      (scripts/slurm-submit.sh) into one shared output directory;
#   2. the same, with one array task cancelled (scancel) after its first job
#      record and before its last, then resubmitted;
#   3. the GNU parallel recipe of docs/experiments.md with 3 shards, one killed
#      (SIGKILL) after its first record and run again;
# and each time table1.csv, ground_truth.csv and validation.csv must equal the
# reference byte for byte.
#
# The cluster is Debian's slurm-wlm and munge (installed with apt-get when
# missing): a generated munge key and slurm.conf for this host with its real
# CPUs and memory, munged, slurmctld and slurmd started here (no systemd) with
# all state in a temporary directory, and stopped on exit. Needs root; without
# root or the packages it prints SKIP and exits 0.
#
#   bash scripts/cluster-test.sh        # uses build/bin/thirdeye (THIRDEYE_BIN)
# Environment: THIRDEYE_DATA (default ../shared/data), CLUSTER_TEST_TIMEOUT
# (seconds to wait for each Slurm submission, default 240), KEEP=1 keeps the
# temporary directory.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
bin=${THIRDEYE_BIN:-$repo/build/bin/thirdeye}
export THIRDEYE_BIN=$bin
export THIRDEYE_DATA=${THIRDEYE_DATA:-$(cd .. && pwd)/shared/data}
config=configs/cluster-test.yaml
timeout_s=${CLUSTER_TEST_TIMEOUT:-240}
tables=(table1.csv ground_truth.csv validation.csv)
start=$(date +%s)
results=()
failed=0

say() { echo "cluster-test: $*"; }
skip() {
  say "SKIP: $*"
  exit 0
}
die() {
  say "FAIL: $*"
  exit 1
}

# --- Preconditions -----------------------------------------------------------
[[ $(id -u) == 0 ]] || skip "a private Slurm cluster needs root (slurmd runs jobs as their user)"
[[ -x $bin ]] || die "no thirdeye executable at $bin (build first: bash scripts/build.sh)"
[[ -d $THIRDEYE_DATA/middlebury/2001/tsukuba ]] ||
  die "no Tsukuba under THIRDEYE_DATA=$THIRDEYE_DATA (the test needs the real data)"
command -v parallel >/dev/null || die "GNU parallel is missing (scripts/install-deps.sh installs it)"
python3 -c 'import json' 2>/dev/null || die "python3 is missing"

install_packages() {
  command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null &&
    return 0
  command -v apt-get >/dev/null || skip "slurm-wlm and munge are not installed and there is no apt-get"
  say "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  if ! apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null 2>&1; then
    apt-get update >/dev/null 2>&1 || true
    apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null 2>&1 ||
      skip "apt-get could not install slurm-wlm and munge"
  fi
}
install_packages

# --- The cluster ---------------------------------------------------------------
tmp=$(mktemp -d /tmp/thirdeye-cluster.XXXXXX)
chmod 755 "$tmp"
daemon_pids=()
par=""
cleanup() {
  local rc=$?
  # A failure while the GNU parallel shards run leaves no runner behind.
  if [[ -n $par ]] && kill -0 "$par" 2>/dev/null; then
    for f in "$tmp"/runs/shard-*.pid; do kill -KILL "$(cat "$f" 2>/dev/null)" 2>/dev/null || true; done
    kill "$par" 2>/dev/null || true
  fi
  # Jobs first, while slurmctld is up, then the daemons in reverse order, then
  # any job step daemon of this cluster that outlived them.
  if [[ -f $tmp/slurmctld.pid ]]; then
    scancel --quiet --user=root 2>/dev/null || true
    for _ in $(seq 30); do
      squeue --noheader 2>/dev/null | grep -q . || break
      sleep 0.5
    done
  fi
  for ((i = ${#daemon_pids[@]} - 1; i >= 0; i--)); do
    kill "${daemon_pids[i]}" 2>/dev/null || true
  done
  for pid in $(pgrep -x slurmstepd); do
    tr '\0' '\n' 2>/dev/null <"/proc/$pid/environ" | grep -qx "SLURM_CONF=$tmp/slurm.conf" &&
      daemon_pids+=("$pid") && { kill "$pid" 2>/dev/null || true; }
  done
  for pid in "${daemon_pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [[ ${KEEP:-0} == 1 ]]; then say "kept $tmp"; else rm -rf "$tmp"; fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

start_munge() {
  mkdir -p "$tmp/munge"
  chmod 700 "$tmp/munge"
  dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$tmp/munge/munge.key"
  munged --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/munge.socket" \
    --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munge/munged.log" \
    --seed-file="$tmp/munge/munged.seed" || die "munged did not start: $(tail -3 "$tmp/munge/munged.log")"
  daemon_pids+=("$(cat "$tmp/munge/munged.pid")")
}

write_slurm_conf() {
  local host cpus mem_mb
  host=$(hostname -s)
  cpus=$(nproc)
  mem_mb=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10))
  mkdir -p "$tmp/state" "$tmp/spool"
  cat >"$tmp/slurm.conf" <<EOF
ClusterName=thirdeye-ci
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool/%n
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
ReturnToService=2
MinJobAge=600
SlurmdTimeout=60
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF=$tmp/slurm.conf
  say "slurm.conf: node $host, $cpus CPUs, $mem_mb MB"
}

start_slurm() {
  slurmctld -i || die "slurmctld did not start: $(tail -5 "$tmp/slurmctld.log" 2>/dev/null)"
  wait_for_file "$tmp/slurmctld.pid" || die "slurmctld wrote no pid file: $(tail -5 "$tmp/slurmctld.log")"
  daemon_pids+=("$(cat "$tmp/slurmctld.pid")")
  slurmd || die "slurmd did not start: $(tail -5 "$tmp/slurmd.log" 2>/dev/null)"
  wait_for_file "$tmp/slurmd.pid" || die "slurmd wrote no pid file: $(tail -5 "$tmp/slurmd.log")"
  daemon_pids+=("$(cat "$tmp/slurmd.pid")")
  local i
  for i in $(seq 100); do
    if sinfo --noheader --states=idle --format=%n 2>/dev/null | grep -q .; then
      say "cluster up: $(sinfo --noheader --format='%P %D nodes %c CPUs %m MB %T')"
      return 0
    fi
    sleep 0.2
  done
  die "the node never became idle: $(sinfo 2>&1 | tail -2); $(tail -3 "$tmp/slurmd.log")"
}

wait_for_file() {
  local i
  for i in $(seq 100); do
    [[ -s $1 ]] && return 0
    sleep 0.1
  done
  return 1
}

# --- Helpers for the runs ------------------------------------------------------
# The record files of one shard's jobs, from the plan in DIR.
shard_records() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
out, shard = sys.argv[1], int(sys.argv[2])
plan = json.load(open(f"{out}/plan.json"))
for j in plan["jobs"]:
    if j["ordinal"] % 3 == shard - 1:
        print(f"{out}/jobs/{j['case']}/{j['frame']}/{j['matcher']}.json")
EOF
}

count_existing() {
  local n=0 f
  while read -r f; do [[ -f $f ]] && n=$((n + 1)); done
  echo "$n"
}

# Waits until shard N in DIR has written at least one record; prints the count.
wait_first_record() {
  local out=$1 shard=$2 deadline=$(($(date +%s) + timeout_s)) n
  until [[ -f $out/plan.json ]]; do
    (($(date +%s) < deadline)) || die "no plan.json in $out after ${timeout_s} s"
    sleep 0.05
  done
  while :; do
    n=$(shard_records "$out" "$shard" | count_existing)
    ((n > 0)) && return 0
    (($(date +%s) < deadline)) || die "shard $shard wrote no record in ${timeout_s} s"
    sleep 0.05
  done
}

# Asserts shard N in DIR stopped part-way (some, not all, of its records).
assert_partial() {
  local total done_
  total=$(shard_records "$1" "$2" | wc -l)
  done_=$(shard_records "$1" "$2" | count_existing)
  say "shard $2 stopped after $done_ of $total records"
  ((done_ > 0 && done_ < total)) || die "shard $2 was not interrupted mid-run ($done_ of $total records)"
}

compare_tables() {
  local name=$1 dir=$2 t ok=1
  for t in "${tables[@]}"; do
    if ! cmp -s "$ref/$t" "$dir/$t"; then
      ok=0
      say "$name: $t differs from the one-process run:"
      diff "$ref/$t" "$dir/$t" | head -10 || true
    fi
  done
  if ((ok)); then
    results+=("PASS  $name: ${tables[*]} byte-identical to the one-process run")
  else
    results+=("FAIL  $name: tables differ (see above)")
    failed=1
  fi
}

# Waits until none of the given Slurm jobs is queued or running.
wait_jobs() {
  local deadline=$(($(date +%s) + timeout_s)) ids
  ids=$(IFS=,; echo "$*")
  while squeue --noheader --jobs="$ids" 2>/dev/null | grep -q .; do
    (($(date +%s) < deadline)) || die "jobs $ids still queued after ${timeout_s} s: $(squeue --jobs="$ids")"
    sleep 0.5
  done
}

# The final state of a Slurm job (kept by slurmctld for MinJobAge).
job_state() {
  scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2
}

submit() {
  local out
  out=$(bash scripts/slurm-submit.sh "$config" "$@" --cpus-per-task=1 --mem=1G --time=10) ||
    die "slurm-submit.sh failed: $out"
  array=$(awk '/^array/ {print $2}' <<<"$out")
  report=$(awk '/^report/ {print $2}' <<<"$out")
  say "submitted array $array, report $report"
}

expect_report_ok() {
  local state
  state=$(job_state "$1")
  [[ $state == COMPLETED ]] ||
    die "report job $1 ended $state: $(cat "$2"/logs/slurm/"$1"_report.log 2>/dev/null | tail -5)"
}

# --- The tests -----------------------------------------------------------------
work=$tmp/runs
mkdir -p "$work"
ref=$work/reference

t0=$(date +%s)
say "reference: one process"
"$bin" --quiet run "$config" --out "$ref" >"$work/reference.log" 2>&1 ||
  die "the one-process run failed: $(tail -5 "$work/reference.log")"
say "reference took $(($(date +%s) - t0)) s"

start_munge
write_slurm_conf
start_slurm

slurm_array() {
  local out=$work/slurm
  submit "$out" 3
  wait_jobs "$array" "$report"
  expect_report_ok "$report" "$out"
  for t in 1 2 3; do
    [[ $(job_state "${array}_$t") == COMPLETED ]] || die "array task $t ended $(job_state "${array}_$t")"
    [[ -s $out/logs/slurm/${array}_$t.log ]] || die "no task log $out/logs/slurm/${array}_$t.log"
  done
  compare_tables "slurm array of 3" "$out"
}

slurm_cancel_resume() {
  local out=$work/slurm-cancel first_report
  submit "$out" 3
  first_report=$report
  wait_first_record "$out" 2
  scancel "${array}_2"
  wait_jobs "${array}_2"
  say "cancelled task ${array}_2: $(job_state "${array}_2")"
  assert_partial "$out" 2
  wait_jobs "$array"
  # afterok can no longer be met: the report job is cancelled with it
  # (--kill-on-invalid-dep); the resubmission brings its own.
  wait_jobs "$first_report"
  submit "$out" 3 --array=2
  wait_jobs "$array" "$report"
  expect_report_ok "$report" "$out"
  compare_tables "slurm array, task 2 cancelled and resubmitted" "$out"
}

parallel_kill_rerun() {
  local out=$work/parallel pid
  # The recipe of docs/experiments.md; each shard records its pid so that
  # exactly shard 2 can be killed.
  parallel --line-buffer "echo \$\$ > $work/shard-{}.pid; exec $bin --quiet run $config --out $out --shard {}/3 --jobs 1 --no-report" ::: 1 2 3 \
    >"$work/parallel.log" 2>&1 &
  par=$!
  wait_first_record "$out" 2
  wait_for_file "$work/shard-2.pid" || die "shard 2 wrote no pid file"
  pid=$(cat "$work/shard-2.pid")
  kill -KILL "$pid"
  say "killed shard 2 (pid $pid) with SIGKILL"
  if wait "$par"; then die "parallel reported success although shard 2 was killed"; fi
  par=""
  assert_partial "$out" 2
  parallel "$bin" --quiet run "$config" --out "$out" --shard {}/3 --jobs 1 --no-report ::: 2 \
    >"$work/parallel-rerun.log" 2>&1 || die "the rerun of shard 2 failed: $(tail -5 "$work/parallel-rerun.log")"
  "$bin" --quiet report "$out" >"$work/parallel-report.log" 2>&1 ||
    die "thirdeye report failed: $(tail -5 "$work/parallel-report.log")"
  compare_tables "GNU parallel, shard 2 killed and rerun" "$out"
}

slurm_array
slurm_cancel_resume
parallel_kill_rerun

echo
echo "== cluster-test summary ($(($(date +%s) - start)) s) =="
printf '%s\n' "${results[@]}"
((failed == 0)) || die "some runs differ from the one-process reference"
say "PASS"
