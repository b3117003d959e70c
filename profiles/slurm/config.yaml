# Example cluster profile: `pip install snakemake-executor-plugin-slurm`, then
#   snakemake --profile profiles/slurm
# Jobs are per data set (never per image), so a few dozen jobs cover the full run.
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
