# Manifests of every data set (docs/outputs.md): synthetic scenes are rendered
# here (images and masks are outputs, so a rerun replaces them whole), real data sets
# are read where they lie.

rule manifest_synthetic:
    input:
        synth_inputs,
    output:
        manifest="results/data/{dataset}/manifest.parquet",
        bad="results/data/{dataset}/bad_inputs.parquet",
        images=directory("results/data/{dataset}/images"),
        masks=directory("results/data/{dataset}/masks"),
    wildcard_constraints:
        dataset=_alternation(SYNTHETIC),
    params:
        dataset=lambda wc: DATASETS[wc.dataset],
        synth=synth_params,
        seed=config["seed"],
        on_bad_input=config["on_bad_input"],
    log:
        "results/logs/manifest_synthetic/{dataset}.log",
    benchmark:
        "results/benchmarks/manifest_synthetic/{dataset}.tsv"
    conda:
        ENV
    threads: 1  # numba kernels use both cores anyway; two data sets render side by side
    message:
        "Rendering the synthetic data set {wildcards.dataset}"
    script:
        "../scripts/data_manifest.py"


rule manifest:
    input:
        dataset_inputs,
    output:
        manifest="results/data/{dataset}/manifest.parquet",
        bad="results/data/{dataset}/bad_inputs.parquet",
    wildcard_constraints:
        dataset=_alternation(REAL),
    params:
        dataset=lambda wc: DATASETS[wc.dataset],
        synth={},
        seed=config["seed"],
        on_bad_input=config["on_bad_input"],
    log:
        "results/logs/manifest/{dataset}.log",
    benchmark:
        "results/benchmarks/manifest/{dataset}.tsv"
    conda:
        ENV
    message:
        "Reading the manifest of data set {wildcards.dataset}"
    script:
        "../scripts/data_manifest.py"


rule dataset_summary:
    input:
        manifests=[manifest_path(ds) for ds in DATASETS],
        bad=expand("results/data/{dataset}/bad_inputs.parquet", dataset=list(DATASETS)),
    output:
        "results/tables/datasets.parquet",
    params:
        missing=MISSING_DATASETS,
    log:
        "results/logs/dataset_summary/all.log",
    benchmark:
        "results/benchmarks/dataset_summary/all.tsv"
    conda:
        ENV
    message:
        "Summarizing the data sets"
    script:
        "../scripts/data_summary.py"


REPORT_TABLES.extend(str_outputs(rules.dataset_summary.output[0]))
