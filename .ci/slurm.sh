#!/usr/bin/env bash
# CI: a real single-node SLURM cluster (Debian slurm-wlm + munge), the collection target
# run through it with `snakemake --executor slurm --profile profiles/slurm`, and the
# merged table compared with a local run of the same folder. Needs root and apt-get
# (skipped with a message otherwise); the cluster is torn down on exit.
#   bash .ci/slurm.sh [N_PHOTOS]    (default 300 photos of 128x320, shards of about 100)
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD
N=${1:-300}
SHARD=${SLURM_CI_SHARD:-100}
PY=${PYTHON:-$REPO/.venv/bin/python}
SMK=$(dirname "$PY")/snakemake
WORK=$(mktemp -d /tmp/skyline-slurm-ci.XXXXXX)
CONF=/etc/slurm/slurm.conf
STATE=$WORK/slurm

log() { echo "slurm-ci: $*" >&2; }

if [ "$(id -u)" != "0" ] || ! command -v apt-get >/dev/null; then
  log "skipped: needs root and apt-get to install slurm-wlm"
  exit 0
fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  log "installing slurm-wlm and munge"
  apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
export PYTHONPATH=$REPO${PYTHONPATH:+:$PYTHONPATH}
if ! "$PY" -c "import snakemake_executor_plugin_slurm" 2>/dev/null; then
  "$(dirname "$PY")/pip" install --quiet "$(grep -E '^snakemake-executor-plugin-slurm==' requirements.txt)"
fi

# --------------------------------------------------------------------------- the cluster
PIDS=()
teardown() {
  set +e
  scancel --quiet --user=root 2>/dev/null
  # only the daemons this script started, by their pid
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  done
  if [ -f "$CONF.skyline-ci-backup" ]; then mv "$CONF.skyline-ci-backup" "$CONF"; else rm -f "$CONF"; fi
  [ -n "${KEEP_SLURM_CI:-}" ] || rm -rf "$WORK"
  log "cluster torn down"
}
trap teardown EXIT

HOST=$(hostname -s)
mkdir -p "$STATE/ctld" "$STATE/d" /etc/slurm /run/munge /var/log/munge /var/lib/munge
[ -f "$CONF" ] && cp "$CONF" "$CONF.skyline-ci-backup"
# the node line as slurmd detects this machine (its real CPUs and memory)
NODE=$(slurmd -C | head -n 1)
cat > "$CONF" <<EOF
# written by skyline .ci/slurm.sh: one node, no cgroups, no accounting daemon
ClusterName=skyline-ci
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
# finished jobs stay visible to squeue for 10 minutes: the executor's status queries
# use squeue, since there is no slurmdbd for sacct
MinJobAge=600
$NODE State=UNKNOWN
PartitionName=normal Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF

if ! pgrep -u munge -x munged >/dev/null; then
  chown -R munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge
  [ -s /etc/munge/munge.key ] || runuser -u munge -- mungekey --create
  runuser -u munge -- /usr/sbin/munged
  sleep 0.5
  PIDS+=("$(cat /run/munge/munged.pid)")
fi
munge -n | unmunge >/dev/null
slurmctld -i
slurmd
sleep 1
PIDS+=("$(cat "$STATE/slurmd.pid")" "$(cat "$STATE/slurmctld.pid")")
for _ in $(seq 60); do
  state=$(sinfo -h -n "$HOST" -o %t 2>/dev/null || true)
  [ "$state" = "idle" ] && break
  sleep 1
done
if [ "$state" != "idle" ]; then
  log "node $HOST did not become idle (state '$state'):"
  tail -n 20 "$STATE/slurmctld.log" "$STATE/slurmd.log" >&2
  exit 1
fi
log "cluster up: $(sinfo -h -o '%P %D %c CPUs %m MB %t')"

# --------------------------------------------------------------------------- the runs
PHOTOS=$WORK/photos
"$PY" - "$PHOTOS" "$N" <<'EOF'
import sys
sys.path.insert(0, "tests")
from constructed import write_ridge_collection
photos = write_ridge_collection(sys.argv[1], int(sys.argv[2]), seed=0)
open(f"{sys.argv[1]}/{photos[0].split('/')[0]}/corrupt.jpg", "wb").write(b"not a photo")
EOF
export OMP_NUM_THREADS=2
ARGS=(detect_collection -s "$REPO/Snakefile" --configfile "$REPO/config.yaml"
      --config "collection=$PHOTOS" "collection_shard=$SHARD")
t0=$(date +%s)
"$SMK" "${ARGS[@]}" -d "$WORK/local" --cores 2 --quiet rules >"$WORK/local.log" 2>&1 \
  || { tail -n 40 "$WORK/local.log" >&2; exit 1; }
t1=$(date +%s)
( cd "$WORK" && "$SMK" "${ARGS[@]}" -d "$WORK/slurm-run" --profile "$REPO/profiles/slurm" \
    --slurm-status-command squeue --slurm-init-seconds-before-status-checks 5 \
    --seconds-between-status-checks 5 >"$WORK/slurm.log" 2>&1 ) \
  || { tail -n 60 "$WORK/slurm.log" >&2; exit 1; }
t2=$(date +%s)
jobs=$(squeue -h --states=all -o %i | wc -l)
log "$N photos: local run $((t1 - t0)) s, SLURM run $((t2 - t1)) s ($jobs SLURM jobs)"
"$PY" - "$WORK/local/results/collection" "$WORK/slurm-run/results/collection" "$N" <<'EOF'
import sys
import numpy as np
from skyline.data.io import read_collection, read_table
a, b = (read_collection(f"{d}/detections.parquet") for d in sys.argv[1:3])
n = int(sys.argv[3])
assert len(a) == n, f"local run: {len(a)} photos, expected {n}"
# wall times (if a column holds any) differ between runs; everything else must not
timing = [c for c in ("seconds",) if c in a.columns or c in b.columns]
x, y = a.drop(columns=timing, errors="ignore"), b.drop(columns=timing, errors="ignore")
assert list(x.columns) == list(y.columns)
for col in x.columns:
    if col == "rows":
        same = all(np.array_equal(p, q, equal_nan=True) for p, q in zip(x[col], y[col]))
    else:
        same = x[col].equals(y[col])
    assert same, f"column {col} differs between the local and the SLURM run"
bad_a, bad_b = (read_table(f"{d}/bad_inputs.parquet") for d in sys.argv[1:3])
assert bad_a.equals(bad_b) and len(bad_a) == 1, (bad_a, bad_b)
print(f"slurm-ci: identical tables ({len(a)} photos, {a['shard'].nunique()} shards, "
      f"{len(bad_a)} bad input listed, median error {a['error'].median():.2f} px)", file=sys.stderr)
EOF

# ------------------------------------------------------------- the horizon index, by tile
# a constructed two-tile region (tests/constructed.py), one job a tile, locally and on the
# cluster: the shards and the manifest must be the same bytes
DEMDIR=$WORK/dem
"$PY" - "$DEMDIR" <<'PYEOF'
import sys
sys.path.insert(0, "tests")
from constructed import write_peaks_folder
write_peaks_folder(sys.argv[1])
PYEOF
cat > "$WORK/index.yaml" <<YAMLEOF
locate:
  dem_dir: $DEMDIR
  datasets: []
  index: {spacing_m: 3000.0, reach_m: 30000.0, n_azimuths: 360, eye_height_m: 1.7, refraction: 0.13}
YAMLEOF
IARGS=(results/locate/index/manifest.parquet -s "$REPO/Snakefile" --configfile "$REPO/config.yaml"
       "$WORK/index.yaml")
t0=$(date +%s)
"$SMK" "${IARGS[@]}" -d "$WORK/index-local" --cores 2 --quiet rules >"$WORK/index-local.log" 2>&1 \
  || { tail -n 40 "$WORK/index-local.log" >&2; exit 1; }
t1=$(date +%s)
( cd "$WORK" && "$SMK" "${IARGS[@]}" -d "$WORK/index-slurm" --profile "$REPO/profiles/slurm" \
    --slurm-status-command squeue --slurm-init-seconds-before-status-checks 5 \
    --seconds-between-status-checks 5 >"$WORK/index-slurm.log" 2>&1 ) \
  || { tail -n 60 "$WORK/index-slurm.log" >&2; exit 1; }
t2=$(date +%s)
n=0
for f in "$WORK"/index-local/results/locate/index/*.parquet; do
  cmp "$f" "$WORK/index-slurm/results/locate/index/$(basename "$f")" \
    || { log "horizon index: $(basename "$f") differs between the local and the SLURM run"; exit 1; }
  n=$((n + 1))
done
[ "$n" -ge 3 ] || { log "horizon index: expected 2 shards and a manifest, got $n files"; exit 1; }
log "horizon index: local run $((t1 - t0)) s, SLURM run $((t2 - t1)) s; $n files byte-identical"
