# Stage rules: dcsi (see CONTRIBUTING.md). Edge-less skyline detection, thesis 3.4-3.5:
# patch classifiers (SVM, CNN) trained on the key points of the training set, DCSIs and
# mDCSIs of every data set, their shortest paths, Tables 4.4 / 4.5, Figures 3.9 / 4.2.

DCSI_MODELS = {"svm": "results/models/svm_patches.npz", "cnn": "results/models/cnn_patches.pt"}
DCSI_TRAIN = config["dcsi"]["train_dataset"]


# The thesis's models (Tables 4.4-4.6): trained on DCSI_TRAIN. Variants trained on other
# training sets ("results/models/svm_patches_on_basalt+alps.npz") are candidates for the
# shipped model (rule export_model).
for _kind, _ext, _threads in (("svm", "npz", 1), ("cnn", "pt", 2)):

    rule:
        name:
            f"dcsi_train_{_kind}"
        input:
            **dcsi_train_inputs(DCSI_TRAIN),
        output:
            model=DCSI_MODELS[_kind],
            card=f"results/models/{_kind}_patches_card.parquet",
        params:
            **dcsi_train_params(_kind, DCSI_TRAIN),
        log:
            f"results/logs/dcsi_train_{_kind}/{_kind}.log",
        benchmark:
            f"results/benchmarks/dcsi_train_{_kind}/{_kind}.tsv"
        conda:
            ENV
        threads: _threads
        message:
            f"Training the patch {_kind.upper()} (thesis 3.4.1) on the {DCSI_TRAIN} key points"
        script:
            "../scripts/dcsi_train.py"

    rule:
        name:
            f"dcsi_train_{_kind}_on"
        input:
            unpack(lambda wc: dcsi_train_inputs(wc.trainset)),
        output:
            model=f"results/models/{_kind}_patches_on_{{trainset}}.{_ext}",
            card=f"results/models/{_kind}_patches_on_{{trainset}}_card.parquet",
        wildcard_constraints:
            trainset="[A-Za-z0-9_.+-]+",
        params:
            **{k: v for k, v in dcsi_train_params(_kind, "").items() if k != "train_dataset"},
            train_dataset=lambda wc: wc.trainset,
        log:
            f"results/logs/dcsi_train_{_kind}_on/{{trainset}}.log",
        benchmark:
            f"results/benchmarks/dcsi_train_{_kind}_on/{{trainset}}.tsv"
        conda:
            ENV
        threads: _threads
        message:
            f"Training the patch {_kind.upper()} (3.4.1) on the {{wildcards.trainset}} key points"
        script:
            "../scripts/dcsi_train.py"


rule dcsi_maps:
    input:
        manifest=lambda wc: manifest_path(wc.dataset),
        model=lambda wc: DCSI_MODELS[wc.model],
    output:
        rasters="results/dcsi/{dataset}/{model}.parquet",
        dcsi="results/paths/{dataset}/{model}-dcsi.parquet",
        mdcsi="results/paths/{dataset}/{model}-mdcsi.parquet",
        timings="results/benchmarks/dcsi_maps/{dataset}_{model}.timings.parquet",
    wildcard_constraints:
        model="svm|cnn",
    params:
        dataset=lambda wc: wc.dataset,
        model=lambda wc: wc.model,
        dcsi=config["dcsi"],
    log:
        "results/logs/dcsi_maps/{dataset}_{model}.log",
    benchmark:
        "results/benchmarks/dcsi_maps/{dataset}_{model}.tsv"
    conda:
        ENV
    threads: 2
    message:
        "DCSI, mDCSI and shortest paths of {wildcards.dataset} with the {wildcards.model} (3.5)"
    script:
        "../scripts/dcsi_maps.py"


# Table columns: the data sets of the thesis and the real development sets when present.
DCSI_TABLE_DATASETS = have(*config["dcsi"]["table_datasets"])


for _name, _rows in (("table_4_4", config["dcsi"]["table_4_4"]), ("table_4_5", config["dcsi"]["table_4_5"])):

    rule:
        name:
            f"dcsi_{_name}"
        input:
            paths=[f"results/paths/{ds}/{m}.parquet" for ds, m in dcsi_table_keys(_rows)],
            manifests=[manifest_path(ds) for ds in DCSI_TABLE_DATASETS],
        output:
            f"results/tables/{_name}.parquet",
        params:
            table=_name,
            rows=_rows,
            cells=dcsi_table_keys(_rows),
            datasets=DCSI_TABLE_DATASETS,
        log:
            f"results/logs/dcsi_tables/{_name}.log",
        benchmark:
            f"results/benchmarks/dcsi_tables/{_name}.tsv"
        conda:
            ENV
        message:
            f"Building {_name} (thesis 4.3 / 4.5)"
        script:
            "../scripts/dcsi_table.py"

    REPORT_TABLES.append(f"results/tables/{_name}.parquet")


DCSI_FIG_DATASETS = have(*config["dcsi"]["figure_datasets"])


rule dcsi_figures:
    input:
        manifests=[manifest_path(ds) for ds in DCSI_FIG_DATASETS],
        svm=[f"results/dcsi/{ds}/svm.parquet" for ds in DCSI_FIG_DATASETS],
        cnn=[f"results/dcsi/{ds}/cnn.parquet" for ds in DCSI_FIG_DATASETS],
        svm_paths=[f"results/paths/{ds}/svm-mdcsi.parquet" for ds in DCSI_FIG_DATASETS],
    output:
        fig_3_9=report("results/figures/figure_3_9.png", category="Chapter 3"),
        fig_4_2=report("results/figures/figure_4_2.png", category="Chapter 4"),
    params:
        datasets=DCSI_FIG_DATASETS,
        n_images=config["dcsi"]["figure_images"],
        dcsi=config["dcsi"],
        seed=config["seed"],
    log:
        "results/logs/dcsi_figures/all.log",
    benchmark:
        "results/benchmarks/dcsi_figures/all.tsv"
    conda:
        ENV
    message:
        "Drawing Figures 3.9 (DCSI, mDCSI, detections) and 4.2 (SVM vs CNN DCSIs)"
    script:
        "../scripts/dcsi_figures.py"


REPORT_FIGURES.extend(["results/figures/figure_3_9.png", "results/figures/figure_4_2.png"])
