# Stage rules: fusion (see CONTRIBUTING.md). Fusion of the DCSI with G_r, MSEE and Canny
# edges (thesis 4.5.5), Table 4.6, Figures 4.11 / 4.12, and the model shipped with
# `skyline detect` (exported from the default data, chosen by measured accuracy).

FUSION = config["fusion"]
DCSI_CONFIG = config["dcsi"]
# The columns of Table 4.6 are those of Tables 4.4 / 4.5 (config `dcsi.table_datasets`).
FUSION_TABLE_DATASETS = have(*DCSI_CONFIG["table_datasets"])


rule fusion_paths:
    input:
        manifest=lambda wc: manifest_path(wc.dataset),
        model=lambda wc: patch_model_path(wc.model),
    output:
        **{k: f"results/paths/{{dataset}}/{{model}}-dcsi+{k}.parquet" for k in FUSION["kinds"]},
        timings="results/benchmarks/fusion_paths/{dataset}_{model}.timings.parquet",
    wildcard_constraints:
        model="svm|cnn",
    params:
        dataset=lambda wc: wc.dataset,
        model=lambda wc: wc.model,
        kinds=FUSION["kinds"],
        fusion=FUSION,
        dcsi=DCSI_CONFIG,
    log:
        "results/logs/fusion_paths/{dataset}_{model}.log",
    benchmark:
        "results/benchmarks/fusion_paths/{dataset}_{model}.tsv"
    conda:
        ENV
    threads: 2
    message:
        "Fused DCSI + edges / G_r shortest paths of {wildcards.dataset} ({wildcards.model}, 4.5.5)"
    script:
        "../scripts/fusion_paths.py"


FUSION_TABLE_KEYS = [(ds, m) for ds in FUSION_TABLE_DATASETS for m in FUSION["table_4_6"].values()]


rule fusion_table_4_6:
    input:
        paths=[f"results/paths/{ds}/{m}.parquet" for ds, m in FUSION_TABLE_KEYS],
        manifests=[manifest_path(ds) for ds in FUSION_TABLE_DATASETS],
    output:
        "results/tables/table_4_6.parquet",
    params:
        table="table_4_6",
        rows=FUSION["table_4_6"],
        cells=FUSION_TABLE_KEYS,
        datasets=FUSION_TABLE_DATASETS,
    log:
        "results/logs/fusion_table_4_6/all.log",
    benchmark:
        "results/benchmarks/fusion_table_4_6/all.tsv"
    conda:
        ENV
    message:
        "Building table_4_6 (fusion, thesis 4.5.5)"
    script:
        "../scripts/dcsi_table.py"


REPORT_TABLES.extend(str_outputs(rules.fusion_table_4_6.output[0]))

FUSION_FIG_DATASET = have(FUSION["figure_dataset"], *DCSI_CONFIG["figure_datasets"])[:1]
FUSION_ALPS = have(*as_list(FUSION["alps_dataset"]))[:1]
FUSION_BEST = FUSION["table_4_6"].get("SVM-DCSI+Canny Edges", "svm-dcsi+canny")


if FUSION_FIG_DATASET:

    rule fusion_figure_4_11:
        input:
            manifest=manifest_path(FUSION_FIG_DATASET[0]),
            model=patch_model_path("svm"),
        output:
            report("results/figures/fig_4_11_fusion.png", category="Chapter 4",
                   caption="../report/fig_4_11_fusion.rst"),
        params:
            dataset=FUSION_FIG_DATASET[0],
            fusion=FUSION,
            dcsi=DCSI_CONFIG,
            n_images=DCSI_CONFIG["figure_images"],
        log:
            "results/logs/fusion_figure_4_11/all.log",
        benchmark:
            "results/benchmarks/fusion_figure_4_11/all.tsv"
        conda:
            ENV
        message:
            "Drawing Figure 4.11 (image, DCSI, MSEE edges, fused DCSI, detection)"
        script:
            "../scripts/fusion_figure_4_11.py"

    REPORT_FIGURES.extend(str_outputs(rules.fusion_figure_4_11.output[0]))


if FUSION_ALPS:

    rule fusion_figure_4_12:
        input:
            paths=f"results/paths/{FUSION_ALPS[0]}/{FUSION_BEST}.parquet",
            manifest=manifest_path(FUSION_ALPS[0]),
        output:
            figure=report("results/figures/fig_4_12_error_distribution.png", category="Chapter 4",
                          caption="../report/fig_4_12_error_distribution.rst"),
            table="results/tables/figure_4_12.parquet",
        params:
            dataset=FUSION_ALPS[0],
            method=FUSION_BEST,
        log:
            "results/logs/fusion_figure_4_12/all.log",
        benchmark:
            "results/benchmarks/fusion_figure_4_12/all.tsv"
        conda:
            ENV
        message:
            "Drawing Figure 4.12 (error distribution of the fusion on {params.dataset})"
        script:
            "../scripts/fusion_figure_4_12.py"

    REPORT_FIGURES.extend(str_outputs(rules.fusion_figure_4_12.output.figure))
    REPORT_TABLES.extend(str_outputs(rules.fusion_figure_4_12.output.table))


# The model shipped with `skyline detect`: every classifier of every candidate training
# set, and every candidate method, is scored on the present `detect.select_on` data sets
# (real photos; `detect.fallback_select` when none is present); the lowest mean error
# wins (rule select_model). The verifiers of the confidence / verdict (4.5.7, 5.1) are
# trained on the selected model's paths (rules detect_verifier_paths, detect_verifiers).
# Run it explicitly (`snakemake --cores 2 export_model`): it rewrites skyline/models/,
# which is committed with the package.
DETECT = config["detect"]
DETECT_SELECT = have(*DETECT["select_on"]) or have(DETECT["fallback_select"])
DETECT_SELECTED = {k: f"results/models/detect/{f}" for k, f in
                   (("svm", "svm_patches.npz"), ("cnn", "cnn_patches.pt"), ("card", "model_card.json"))}
DETECT_VERIFIER_DATASETS = have(*DETECT["verifier_datasets"])
DETECT_NOHORIZON = have(config["verify"]["nohorizon_dataset"])


DETECT_CANDIDATES = [(t, k, f) for t in DETECT["train_sets"] for k, f in patch_models(t).items()]


rule select_model:
    input:
        models=[f for _, _, f in DETECT_CANDIDATES],
        cards=[f.rsplit(".", 1)[0] + "_card.parquet" for _, _, f in DETECT_CANDIDATES],
        manifests=[manifest_path(ds) for ds in DETECT_SELECT],
    output:
        **DETECT_SELECTED,
        table="results/tables/detect_selection.parquet",
        speed="results/benchmarks/tables/detect_selection.parquet",
    params:
        candidates=[[t, k] for t, k, _ in DETECT_CANDIDATES],
        methods=DETECT["methods"],
        select_on=DETECT_SELECT,
        dcsi=DCSI_CONFIG,
        fusion=FUSION,
    log:
        "results/logs/select_model/all.log",
    benchmark:
        "results/benchmarks/select_model/all.tsv"
    conda:
        ENV
    threads: 2
    message:
        "Choosing the default `skyline detect` model (on {params.select_on})"
    script:
        "../scripts/fusion_export_model.py"


# The selected model's paths, exactly as skyline.detect finds them (extent, DP, statistics)
rule detect_verifier_paths:
    input:
        **DETECT_SELECTED,
        manifest=lambda wc: manifest_path(wc.dataset),
    output:
        paths="results/models/detect/paths/{dataset}.parquet",
    params:
        dataset=lambda wc: wc.dataset,
        methods=DETECT["methods"],
        splits=lambda wc: ["test"] if wc.dataset in DETECT_NOHORIZON else DETECT["verifier_splits"],
        partial=DETECT["partial"],
    log:
        "results/logs/detect_verifier_paths/{dataset}.log",
    benchmark:
        "results/benchmarks/detect_verifier_paths/{dataset}.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Paths of the selected `skyline detect` model on {wildcards.dataset} (for its verifiers)"
    script:
        "../scripts/fusion_detect_paths.py"


rule detect_verifiers:
    input:
        paths=[f"results/models/detect/paths/{ds}.parquet" for ds in DETECT_VERIFIER_DATASETS],
        manifests=[manifest_path(ds) for ds in DETECT_VERIFIER_DATASETS],
        nohorizon=[f"results/models/detect/paths/{ds}.parquet" for ds in DETECT_NOHORIZON],
    output:
        model="results/models/detect/verifiers.npz",
        card="results/tables/detect_verifiers.parquet",
    params:
        good_error_px=config["verify"]["good_error_px"],
        priors=config["verify"]["priors"],
        covariance=config["verify"]["covariance"],
        seed=config["seed"],
        methods=DETECT["methods"],
        dataset="+".join(DETECT_VERIFIER_DATASETS),
        nohorizon_dataset="+".join(DETECT_NOHORIZON),
    log:
        "results/logs/detect_verifiers/all.log",
    benchmark:
        "results/benchmarks/detect_verifiers/all.tsv"
    conda:
        ENV
    message:
        "Training the `skyline detect` verifiers (good / faulty / no_horizon, 4.5.7 / 5.1)"
    script:
        "../scripts/verify_detect_model.py"


rule export_model:
    input:
        **DETECT_SELECTED,
        verifiers="results/models/detect/verifiers.npz",
        verifier_card="results/tables/detect_verifiers.parquet",
        verifier_paths=[f"results/models/detect/paths/{ds}.parquet"
                        for ds in DETECT_VERIFIER_DATASETS + DETECT_NOHORIZON],
    output:
        svm="skyline/models/svm_patches.npz",
        cnn="skyline/models/cnn_patches.pt",
        verifiers="skyline/models/verifiers.npz",
        card="skyline/models/model_card.json",
    params:
        verifier_datasets=DETECT_VERIFIER_DATASETS,
        verifier_splits=DETECT["verifier_splits"],
        nohorizon_dataset=DETECT_NOHORIZON,
        partial=DETECT["partial"],
        threshold=config["verify"]["threshold"],
    log:
        "results/logs/export_model/all.log",
    benchmark:
        "results/benchmarks/export_model/all.tsv"
    conda:
        ENV
    message:
        "Exporting the default `skyline detect` model and its verifiers into skyline/models/"
    script:
        "../scripts/fusion_export_shipped.py"
