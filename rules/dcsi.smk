# Stage rules: dcsi (see CONTRIBUTING.md). Edge-less skyline detection, thesis 3.4-3.5:
# patch classifiers (SVM, CNN) trained on the key points of the training set, DCSIs and
# mDCSIs of every data set, their shortest paths, Tables 4.4 / 4.5, Figures 3.9 / 4.2.

DCSI = config["dcsi"]
DCSI_TRAIN = DCSI["train_dataset"]
DCSI_MODELS = patch_models()   # the thesis's models (rules/common.smk names the files)
DCSI_THREADS = {"svm": 1, "cnn": 2}


# The thesis's models (Tables 4.4-4.6), trained on DCSI_TRAIN; the SVM and the CNN differ
# in their file type (.npz / .pt), so each is a rule of its own, the CNN's derived from
# the SVM's. Variants trained on other training sets
# ("results/models/svm_patches_on_basalt+alps.npz") are candidates for the shipped model
# (rule select_model).
rule dcsi_train_svm:
    input:
        **dcsi_train_inputs(DCSI_TRAIN),
    output:
        model=patch_model_path("svm"),
        card="results/models/svm_patches_card.parquet",
    params:
        **dcsi_train_params("svm"),
        train_dataset=DCSI_TRAIN,
    log:
        "results/logs/dcsi_train_svm/svm.log",
    benchmark:
        "results/benchmarks/dcsi_train_svm/svm.tsv"
    conda:
        ENV
    threads: DCSI_THREADS["svm"]
    message:
        "Training the patch SVM (thesis 3.4.1) on the {params.train_dataset} key points"
    script:
        "../scripts/dcsi_train.py"


use rule dcsi_train_svm as dcsi_train_cnn with:
    output:
        model=patch_model_path("cnn"),
        card="results/models/cnn_patches_card.parquet",
    params:
        **dcsi_train_params("cnn"),
        train_dataset=DCSI_TRAIN,
    log:
        "results/logs/dcsi_train_cnn/cnn.log",
    benchmark:
        "results/benchmarks/dcsi_train_cnn/cnn.tsv"
    threads: DCSI_THREADS["cnn"]
    message:
        "Training the patch CNN (thesis 3.4.1) on the {params.train_dataset} key points"


rule dcsi_train_svm_on:
    input:
        unpack(lambda wc: dcsi_train_inputs(wc.trainset)),
    output:
        model="results/models/svm_patches_on_{trainset}.npz",
        card="results/models/svm_patches_on_{trainset}_card.parquet",
    wildcard_constraints:
        trainset="[A-Za-z0-9_.+-]+",
    params:
        **dcsi_train_params("svm"),
        train_dataset=lambda wc: wc.trainset,
    log:
        "results/logs/dcsi_train_svm_on/{trainset}.log",
    benchmark:
        "results/benchmarks/dcsi_train_svm_on/{trainset}.tsv"
    conda:
        ENV
    threads: DCSI_THREADS["svm"]
    message:
        "Training the patch SVM (3.4.1) on the {wildcards.trainset} key points"
    script:
        "../scripts/dcsi_train.py"


use rule dcsi_train_svm_on as dcsi_train_cnn_on with:
    output:
        model="results/models/cnn_patches_on_{trainset}.pt",
        card="results/models/cnn_patches_on_{trainset}_card.parquet",
    params:
        **dcsi_train_params("cnn"),
        train_dataset=lambda wc: wc.trainset,
    log:
        "results/logs/dcsi_train_cnn_on/{trainset}.log",
    benchmark:
        "results/benchmarks/dcsi_train_cnn_on/{trainset}.tsv"
    threads: DCSI_THREADS["cnn"]
    message:
        "Training the patch CNN (3.4.1) on the {wildcards.trainset} key points"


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
        dcsi=DCSI,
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
DCSI_TABLE_DATASETS = have(*DCSI["table_datasets"])


rule dcsi_table:
    input:
        paths=lambda wc: [f"results/paths/{ds}/{m}.parquet"
                          for ds, m in dcsi_table_keys(DCSI_TABLE_DATASETS, DCSI[wc.table])],
        manifests=[manifest_path(ds) for ds in DCSI_TABLE_DATASETS],
    output:
        "results/tables/{table}.parquet",
    wildcard_constraints:
        table="table_4_4|table_4_5",
    params:
        table=lambda wc: wc.table,
        rows=lambda wc: DCSI[wc.table],
        cells=lambda wc: dcsi_table_keys(DCSI_TABLE_DATASETS, DCSI[wc.table]),
        datasets=DCSI_TABLE_DATASETS,
    log:
        "results/logs/dcsi_tables/{table}.log",
    benchmark:
        "results/benchmarks/dcsi_tables/{table}.tsv"
    conda:
        ENV
    message:
        "Building {wildcards.table} (thesis 4.3 / 4.5)"
    script:
        "../scripts/dcsi_table.py"


REPORT_TABLES.extend(expand(rules.dcsi_table.output[0], table=["table_4_4", "table_4_5"]))


DCSI_FIG_DATASETS = have(*DCSI["figure_datasets"])


rule dcsi_figures:
    input:
        manifests=[manifest_path(ds) for ds in DCSI_FIG_DATASETS],
        svm=[f"results/dcsi/{ds}/svm.parquet" for ds in DCSI_FIG_DATASETS],
        cnn=[f"results/dcsi/{ds}/cnn.parquet" for ds in DCSI_FIG_DATASETS],
        svm_paths=[f"results/paths/{ds}/svm-mdcsi.parquet" for ds in DCSI_FIG_DATASETS],
    output:
        fig_3_9=report("results/figures/fig_3_9_edgeless_detection.png", category="Chapter 3",
                       caption="../report/fig_3_9_edgeless_detection.rst"),
        fig_4_2=report("results/figures/fig_4_2_svm_cnn_dcsi.png", category="Chapter 4",
                       caption="../report/fig_4_2_svm_cnn_dcsi.rst"),
    params:
        datasets=DCSI_FIG_DATASETS,
        n_images=DCSI["figure_images"],
        dcsi=DCSI,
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


REPORT_FIGURES.extend(str_outputs(rules.dcsi_figures.output.fig_3_9, rules.dcsi_figures.output.fig_4_2))
