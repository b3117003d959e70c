"""Rule `run_time`: where the time of the workflow went, written to
results/benchmarks/tables/run_time.parquet and shown on the report's run-time page
(results/benchmarks/report/speed.md).

Per rule the job count, the sum and maximum of the job seconds, CPU seconds and peak
memory (Snakemake's benchmark files); then the critical path through the job graph and
the wall and idle core time of the runs (start / end / inputs of every job from
.snakemake/metadata, cores from .snakemake/log). Wall-clock figures differ from run to
run, so the table lives under results/benchmarks/, outside the byte-identical results.
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import (
    read_benchmarks,
    read_job_records,
    read_snakemake_runs,
    script_logging,
)

from skyline.data.io import write_timings
from skyline.experiments.run_time import critical_path, run_time_table

with script_logging(snakemake) as log:
    benchmarks = read_benchmarks(snakemake.params.benchmarks)
    jobs = read_job_records(snakemake.params.metadata)
    runs = read_snakemake_runs(snakemake.params.logs)
    table = run_time_table(benchmarks, jobs, runs)
    write_timings(
        table,
        snakemake.output.table,
        title="Run time per rule, the critical path and the idle core time",
    )
    path, seconds = critical_path(jobs)
    log.info(
        "run time: %d benchmark files, %d job records, %d runs; critical path %.0f s: %s",
        len(benchmarks),
        len(jobs),
        len(runs),
        seconds,
        " -> ".join(path),
    )
