# Stage rules: fusion (see CONTRIBUTING.md). Fusion of the DCSI with G_r, MSEE and Canny
# edges (thesis 4.5.5), Table 4.6, Figures 4.11 / 4.12, and the model shipped with
# `skyline detect` (exported from the default data, chosen by measured accuracy).

FUSION = config["fusion"]


rule fusion_paths:
    input:
        manifest=lambda wc: manifest_path(wc.dataset),
        model=lambda wc: DCSI_MODELS[wc.model],
    output:
        **{k: f"results/paths/{{dataset}}/{{model}}-dcsi+{k}.parquet" for k in FUSION["kinds"]},
    wildcard_constraints:
        model="svm|cnn",
    params:
        dataset=lambda wc: wc.dataset,
        model=lambda wc: wc.model,
        kinds=FUSION["kinds"],
        fusion=FUSION,
        dcsi=config["dcsi"],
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


FUSION_TABLE_KEYS = [(ds, m) for ds in DCSI_TABLE_DATASETS for m in FUSION["table_4_6"].values()]


rule fusion_table_4_6:
    input:
        paths=[f"results/paths/{ds}/{m}.parquet" for ds, m in FUSION_TABLE_KEYS],
        manifests=[manifest_path(ds) for ds in DCSI_TABLE_DATASETS],
    output:
        "results/tables/table_4_6.parquet",
    params:
        table="table_4_6",
        rows=FUSION["table_4_6"],
        cells=FUSION_TABLE_KEYS,
        datasets=DCSI_TABLE_DATASETS,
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


REPORT_TABLES.append("results/tables/table_4_6.parquet")

FUSION_FIG_DATASET = have(FUSION["figure_dataset"], *config["dcsi"]["figure_datasets"])[:1]
FUSION_ALPS = have(FUSION["alps_dataset"])
FUSION_BEST = FUSION["table_4_6"].get("SVM-DCSI+Canny Edges", "svm-dcsi+canny")


if FUSION_FIG_DATASET:

    rule fusion_figure_4_11:
        input:
            manifest=manifest_path(FUSION_FIG_DATASET[0]),
            model=DCSI_MODELS["svm"],
        output:
            report("results/figures/figure_4_11.png", category="Chapter 4"),
        params:
            dataset=FUSION_FIG_DATASET[0],
            fusion=FUSION,
            dcsi=config["dcsi"],
            n_images=config["dcsi"]["figure_images"],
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

    REPORT_FIGURES.append("results/figures/figure_4_11.png")


if FUSION_ALPS:

    rule fusion_figure_4_12:
        input:
            paths=f"results/paths/{FUSION_ALPS[0]}/{FUSION_BEST}.parquet",
            manifest=manifest_path(FUSION_ALPS[0]),
        output:
            figure=report("results/figures/figure_4_12.png", category="Chapter 4"),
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

    REPORT_FIGURES.append("results/figures/figure_4_12.png")
    REPORT_TABLES.append("results/tables/figure_4_12.parquet")


# The model shipped with `skyline detect`: every classifier of every candidate training
# set, and every candidate method, is scored on the present `detect.select_on` data sets
# (real photos; `detect.fallback_select` when none is present); the lowest mean error
# wins. Run it explicitly (`snakemake --cores 2 export_model`): it rewrites
# skyline/models/, which is committed with the package.
DETECT = config["detect"]
DETECT_SELECT = have(*DETECT["select_on"]) or have(DETECT["fallback_select"])


def detect_model_files(trainset):
    if trainset == DCSI_TRAIN:
        return dict(DCSI_MODELS)
    return {"svm": f"results/models/svm_patches_on_{trainset}.npz",
            "cnn": f"results/models/cnn_patches_on_{trainset}.pt"}


DETECT_CANDIDATES = [(t, k, f) for t in DETECT["train_sets"] for k, f in detect_model_files(t).items()]


rule export_model:
    input:
        models=[f for _, _, f in DETECT_CANDIDATES],
        cards=[f.rsplit(".", 1)[0] + "_card.parquet" for _, _, f in DETECT_CANDIDATES],
        manifests=[manifest_path(ds) for ds in DETECT_SELECT],
    output:
        svm="skyline/models/svm_patches.npz",
        cnn="skyline/models/cnn_patches.pt",
        card="skyline/models/model_card.json",
        table="results/tables/detect_selection.parquet",
    params:
        candidates=[[t, k] for t, k, _ in DETECT_CANDIDATES],
        methods=DETECT["methods"],
        select_on=DETECT_SELECT,
        dcsi=config["dcsi"],
        fusion=FUSION,
    log:
        "results/logs/export_model/all.log",
    benchmark:
        "results/benchmarks/export_model/all.tsv"
    conda:
        ENV
    threads: 2
    message:
        "Exporting the default `skyline detect` model (chosen on {params.select_on})"
    script:
        "../scripts/fusion_export_model.py"
