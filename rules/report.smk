# The final report: every table and figure, chapter by chapter, beside the thesis values.
# Included last, so REPORT_TABLES / REPORT_FIGURES hold every stage's outputs.


rule report:
    input:
        tables=REPORT_TABLES,
        figures=REPORT_FIGURES,
        speed=REPORT_SPEED,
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
