# Cluster profile for SLURM (snakemake-executor-plugin-slurm, in requirements.txt):
#   snakemake --profile profiles/slurm                       # the whole report
#   snakemake --profile profiles/slurm detect_collection --config collection=DIR
# Jobs are per data set or per collection shard (never per image), so a few dozen jobs
# cover the full run. Rules that need more than the defaults below declare their own
# `resources:` (rules/collection.smk) or are listed under set-resources. .ci/slurm.sh runs
# this profile against a single-node cluster in CI.
executor: slurm
jobs: 50
latency-wait: 60
retries: 1
rerun-incomplete: true
default-resources:
  slurm_partition: "normal"
  runtime: 60
  mem_mb: 8000
  cpus_per_task: 2
set-threads:
  manifest: 2
set-resources:
  context_crossval:
    runtime: 180
  context_net:
    runtime: 60
  context_fold_net:
    runtime: 60
# Without slurmdbd (no `sacct`), query the job states with squeue and keep finished jobs
# visible for longer than the status interval (slurm.conf MinJobAge >= 120 s):
# slurm-status-command: squeue
