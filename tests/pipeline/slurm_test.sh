#!/usr/bin/env bash
# The Slurm test (issue 13): starts a real single-node Slurm (munged, slurmctld, slurmd from
# Debian's munge and slurm-wlm, as root, with config, state and logs in a temporary folder),
# submits scripts/slurm/submit's array jobs for a tiny config (4 tasks), and checks that every
# output is byte-identical to an unsharded run's (run records and stage records, which hold
# wall times, aside). The daemons are stopped by PID afterwards. Exits 77 (CTest: skipped) with a
# message where Slurm cannot start here.
# Usage: slurm_test.sh CODEDVO_BINARY REPO_ROOT SHARED_DIR
set -uo pipefail
codedvo=${1:?} root=${2:?} shared=${3:?}
skip() { echo "slurm_test: SKIPPED: $*"; exit 77; }
fail() { echo "slurm_test: FAILED: $*"; exit 1; }

[[ $(id -u) -eq 0 ]] || skip "needs root to run slurmd (here uid $(id -u))"
for d in munged mungekey slurmctld slurmd sbatch squeue scontrol; do
  command -v "$d" >/dev/null || skip "$d is not installed (scripts/setup installs slurm-wlm, munge)"
done
t=$(mktemp -d /tmp/codedvo_slurm.XXXXXX)
pids=()
cleanup() {
  for f in "$t"/slurmd.pid "$t"/slurmctld.pid "$t"/munged.pid; do
    [[ -f $f ]] && kill "$(cat "$f")" 2>/dev/null
  done
  sleep 0.5
  for f in "$t"/slurmd.pid "$t"/slurmctld.pid "$t"/munged.pid; do
    [[ -f $f ]] && kill -9 "$(cat "$f")" 2>/dev/null
  done
  rm -rf "$t"
}
trap cleanup EXIT
mkdir -p "$t/state" "$t/spool" "$t/log"
mungekey --create --keyfile "$t/munge.key" >/dev/null 2>&1 || skip "mungekey failed"
munged --force --key-file="$t/munge.key" --socket="$t/munge.sock" --pid-file="$t/munged.pid" \
  --log-file="$t/log/munged.log" --seed-file="$t/munged.seed" ||
  skip "munged did not start: $(tail -1 "$t/log/munged.log" 2>/dev/null)"
port=$((20000 + ($$ % 10000) * 2))
host=$(hostname -s)
cat >"$t/slurm.conf" <<CONF
ClusterName=codedvo-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$t/munge.sock
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/log/slurmctld.log
SlurmdLogFile=$t/log/slurmd.log
ProctrackType=proctrack/pgid
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
CONF
export SLURM_CONF=$t/slurm.conf
slurmctld -i || skip "slurmctld did not start: $(tail -2 "$t/log/slurmctld.log" 2>/dev/null)"
slurmd || skip "slurmd did not start: $(tail -2 "$t/log/slurmd.log" 2>/dev/null)"
for _ in $(seq 50); do
  sinfo -h -o %t 2>/dev/null | grep -q idle && break
  sleep 0.2
done
sinfo -h -o %t 2>/dev/null | grep -q idle ||
  skip "the node did not come up: $(tail -2 "$t/log/slurmd.log" 2>/dev/null)"

# Without the depth net's libtorch module (a build with CODEDVO_WITH_TORCH=OFF) the final job
# stops after code.
until=figures
[[ -f $(dirname "$(dirname "$codedvo")")/lib/codedvo/codedvo_depthnet_module.so ]] || until=code
cat >"$t/tiny.json" <<JSON
{"scenes": {"train": ["builtin:livingroom"], "test": ["builtin:corridor"]},
 "render": {"width": 64, "height": 48, "train_frames": 5, "test_frames": 6, "spp": 1},
 "train": {"width": 4, "epochs": 1, "batch": 2, "crop": [32, 32]}, "track": {"trials": 1, "orbslam2": ""}}
JSON
args=(--config "$t/tiny.json" --shared "$shared")
start=$(date +%s)
"$root/scripts/slurm/submit" --out "$t/sharded" --tasks 4 --codedvo "$codedvo" --until "$until" \
  --threads 2 --wait -- "${args[@]}" || {
  tail -n 5 "$t"/sharded/slurm/*.log
  fail "the Slurm jobs failed"
}
echo "slurm_test: the array jobs and the final job took $(($(date +%s) - start)) s"
for i in 0 1 2 3; do
  grep -q "shard $i/4" "$t/sharded/slurm/render_$i.log" || fail "render task $i did not run its shard"
done
"$codedvo" bench "${args[@]}" --out "$t/whole" --until "$until" --threads 2 --quiet ||
  fail "the unsharded run failed"
# Every file's hash; in JSON files (the training runs' config.json names its data folders) the
# results folder's path is written as OUT first.
compare() {
  (cd "$1" && find . -type f ! -path './stages/*' ! -path './slurm/*' ! -name 'run*.json' |
    LC_ALL=C sort | while read -r f; do
      if [[ $f == *.json ]]; then
        echo "$(sed "s|$1|OUT|g" "$f" | sha256sum | cut -d' ' -f1)  $f"
      else
        sha256sum "$f"
      fi
    done)
}
diff <(compare "$t/whole") <(compare "$t/sharded") >"$t/diff" ||
  fail "outputs differ from the unsharded run's: $(head -5 "$t/diff")"
echo "slurm_test: $(compare "$t/whole" | wc -l) files byte-identical to the unsharded run (until $until)"
