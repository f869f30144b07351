#!/usr/bin/env bash
# The Slurm job array of scenarios/slurm/ on a real, single-node Slurm started here on localhost
# (Debian's slurm-wlm and munge): its own munge key and munged (own socket and folders), its own
# slurm.conf (no cgroups, no systemd, free ports, state in a temporary folder), slurmctld and
# slurmd started and stopped by this script (a trap stops them, by their PIDs, on any exit).
# Submits a small suite as an array of 3 shards plus the dependent merge job, waits, and checks
# that the merged output equals a local `reflex run` of the same files byte for byte: every file
# of every run folder except the wall times (timing.csv, timing.json, record.yaml, and the solver
# plot solver.png/svg, which draws the QP's solve time), and
# summary.md with its timing figures masked.
#
# usage: slurm_array_test.sh REFLEX_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
reflex=$(realpath "$1")
src=$(realpath "$2")
work=$3
shards=3
files=("$src/scenarios/paper_s1_obstacle.yaml" "$src/scenarios/self_collision.yaml")

fail() {
  echo "slurm_array_test: FAIL: $*" >&2
  exit 1
}
if [ "$(id -u)" -ne 0 ]; then
  echo "slurm_array_test: skipped: needs root (slurmd runs the jobs as root here)"
  exit 77
fi
# Debian 12's slurmd (22.05) always initialises a cgroup plugin ("autodetect"; 22.05 has no
# CgroupPlugin=disabled) and refuses to start without a cgroup filesystem at /sys/fs/cgroup: a
# cgroup2 mount, or a tmpfs holding the v1 hierarchies (systemd or unified among them). A bare
# chroot (such as a pristine Debian root without /sys mounted) has none: skip there, saying why.
cgroup_fs=$(stat -f -c %T /sys/fs/cgroup 2>/dev/null || echo none)
if [ "$cgroup_fs" != cgroup2fs ] &&
  ! { [ "$cgroup_fs" = tmpfs ] &&
    { [ -d /sys/fs/cgroup/systemd ] || [ -d /sys/fs/cgroup/unified ]; }; }; then
  echo "slurm_array_test: skipped: no cgroup filesystem at /sys/fs/cgroup (found: $cgroup_fs);" \
    "Debian 12's slurmd cannot start without one"
  exit 77
fi
for tool in munged slurmctld slurmd sbatch scontrol sinfo; do
  command -v "$tool" >/dev/null 2>&1 ||
    fail "$tool not found; install Debian's slurm-wlm and munge (apt-get install slurm-wlm munge)"
done

rm -rf "$work"
mkdir -p "$work"
work=$(realpath "$work")
tmp=$(mktemp -d /tmp/reflex-slurm.XXXXXX)
chmod 755 "$tmp"
pids=()
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ "$status" -ne 0 ]; then
    for log in "$tmp"/*.log; do
      [ -f "$log" ] && { echo "--- $log"; tail -n 30 "$log"; }
    done
    for log in "$work"/out/slurm/*.log; do
      [ -f "$log" ] && { echo "--- $log"; tail -n 30 "$log"; }
    done
  fi
  rm -rf "$tmp"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# A free TCP port on localhost (nothing answers a connection to it).
free_port() {
  local p
  for _ in $(seq 200); do
    p=$((20000 + RANDOM % 40000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return
    fi
  done
  fail "no free TCP port found"
}

# munge: its own key, socket, log, PID and seed files.
mkdir -p "$tmp/munge"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
munged -F --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/munge.sock" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munged.log" \
  --seed-file="$tmp/munge/munged.seed" >>"$tmp/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$tmp/munge/munge.sock" ] && break; sleep 0.1; done
[ -S "$tmp/munge/munge.sock" ] || fail "munged did not start"

# slurm.conf: this host as controller and the one node, its real CPU count and memory.
host=$(hostname -s)
read -r cpus memory < <(slurmd -C 2>/dev/null |
  sed -n 's/.*CPUs=\([0-9]*\).*RealMemory=\([0-9]*\).*/\1 \2/p') || true
cpus=${cpus:-$(nproc)}
memory=${memory:-1000}
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
mkdir -p "$tmp/state" "$tmp/spool"
export SLURM_CONF="$tmp/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=reflextest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=reflex Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -i -f "$SLURM_CONF" >>"$tmp/slurmctld.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >>"$tmp/slurmd.log" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 300); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [ "$state" = "idle" ] && break
  sleep 0.2
done
[ "$state" = "idle" ] || fail "the Slurm node did not come up (state '$state')"

# The array and its merge, submitted as a user would (scenarios/slurm/submit.sh).
cd "$work"
start=$(date +%s)
submit=$("$src/scenarios/slurm/submit.sh" --shards "$shards" --out "$work/out" --reflex "$reflex" \
  -- "${files[@]}" --no-images)
echo "$submit"
merge_job=$(sed -n 's/^merge job: \([0-9]*\).*/\1/p' <<<"$submit")
[ -n "$merge_job" ] || fail "submit.sh printed no merge job id"

# The local run of the same files, meanwhile (the node has its own CPUs).
"$reflex" run "${files[@]}" --no-images --quiet --out "$work/local"

merge_state=""
for _ in $(seq 600); do
  merge_state=$(scontrol show job "$merge_job" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  case "$merge_state" in
    COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) break ;;
  esac
  sleep 0.2
done
echo "merge job $merge_job: $merge_state after $(($(date +%s) - start)) s"
[ "$merge_state" = "COMPLETED" ] || fail "the merge job ended $merge_state"
for k in $(seq "$shards"); do
  [ -f "$work/out/shards/$k/summary.md" ] || fail "shard $k wrote no summary.md"
done
grep -q "merged by \`reflex report\` from $shards folders" "$work/out/summary.md" ||
  fail "out/summary.md is not the merge of $shards shards"

# The merged run folders equal the local ones, file for file, byte for byte (wall times aside).
list() { (cd "$1" && find . -path ./shards -prune -o -path ./slurm -prune -o -type f -print |
  grep -Ev '/(timing\.csv|timing\.json|record\.yaml|solver\.png|solver\.svg)$' | grep -E '^\./[^/]+/[^/]+/' | LC_ALL=C sort); }
diff <(list "$work/local") <(list "$work/out") || fail "the merged run folders differ from the local ones"
runs=0
while read -r f; do
  cmp "$work/local/$f" "$work/out/$f" || fail "$f differs"
  runs=$((runs + 1))
done < <(list "$work/local")
[ "$runs" -gt 10 ] || fail "only $runs files compared"
# summary.md: the same but for the wall times (µs figures, the real-time factor, the wall line).
mask() {
  sed -E -e 's/[0-9.]+ µs/T µs/g' -e '3d' "$1" |
    awk -F'|' -v OFS='|' '/^\| (scenario|paper_|self_|moving_|relaxation_|faults_)/ && NF > 20 {$(NF-1) = " T "; $(NF-2) = " T "} {print}' |
    sed -n '/^## Tick phases/q;p'
}
diff <(mask "$work/local/summary.md") <(mask "$work/out/summary.md") ||
  fail "the merged summary.md differs from the local one (timings masked)"
[ -s "$work/out/report.html" ] || fail "no merged report.html"
echo "slurm_array_test: ok: $runs files of $(find "$work/local" -name record.yaml | wc -l) runs identical; merge job $merge_state in $(($(date +%s) - start)) s"
