# The final report: every table and figure, chapter by chapter, beside the thesis values.
# Included after the stages, so REPORT_TABLES / REPORT_FIGURES / REPORT_SPEED (rules/
# common.smk) hold the outputs every stage registered from its own rules.


# Where the run's time went: it waits on everything the report shows, so every other job
# of the run has its benchmark file and metadata record by then (the report's own job is
# the one left out). Under benchmarks/: wall-clock figures are not byte-identical.
RUN_TIME_INPUTS = dict(
    tables=list(REPORT_TABLES),
    figures=list(REPORT_FIGURES),
    speed=list(REPORT_SPEED),
    bad=expand("results/data/{dataset}/bad_inputs.parquet", dataset=list(DATASETS)),
)


rule run_time:
    input:
        **RUN_TIME_INPUTS,
    output:
        table="results/benchmarks/tables/run_time.parquet",
    params:
        # the benchmark folder this table lives in (results/benchmarks)
        benchmarks=lambda wildcards, output: os.path.dirname(os.path.dirname(output.table)),
        metadata=".snakemake/metadata",
        logs=".snakemake/log",
    log:
        "results/logs/run_time/all.log",
    benchmark:
        "results/benchmarks/run_time/all.tsv"
    conda:
        ENV
    message:
        "Run time per rule, critical path and idle core time (results/benchmarks/tables/run_time.parquet)"
    script:
        "../scripts/report_run_time.py"


REPORT_SPEED.extend(str_outputs(rules.run_time.output.table))


rule report:
    input:
        tables=REPORT_TABLES,
        figures=REPORT_FIGURES,
        speed=list(REPORT_SPEED),
        bad=expand("results/data/{dataset}/bad_inputs.parquet", dataset=list(DATASETS)),
    output:
        html="results/report/index.html",
        md="results/report/report.md",
        speed="results/benchmarks/report/speed.md",
    params:
        title=config.get("report", {}).get("title", "skyline report"),
        missing_datasets=MISSING_DATASETS,
    log:
        "results/logs/report/all.log",
    benchmark:
        "results/benchmarks/report/all.tsv"
    conda:
        ENV
    message:
        "Assembling the report (results/report/index.html)"
    script:
        "../scripts/report_build.py"
