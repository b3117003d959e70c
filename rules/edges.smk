# Stage rules: edges (see CONTRIBUTING.md). The edge-based method of the thesis and its
# baseline: Canny / MSEE (3.1.1), training key points (3.1.2), SIFT / LBP / HOG edge
# classifiers with 5-fold CV (3.1.3, 4.2.2), Lie et al. (2.1.1) and the nodal costs of
# 3.3 as shortest paths; Tables 4.1-4.3, Figures 3.1, 3.3, 3.6, 3.7, 4.1, 4.3, 4.5.

EDGES = config["edges"]
EDGE_SVM = config["edge_svm"]
EDGE_COSTS = config["costs"]
EDGE_METHODS = ["lie", "gr", "cls_edges", "cls_scores", "cls_scores_gr"]
EDGE_SVM_TRAIN = EDGE_SVM["train_dataset"]
EDGE_CV = EDGE_SVM["cv_dataset"]
EDGE_T41_DATASETS = have(*EDGES["table_datasets"])
EDGE_T43_DATASETS = have(*EDGE_COSTS["table_datasets"])
EDGE_FIG_DATASET = EDGES["figure_dataset"]


rule edges_msee:
    input:
        manifest=lambda wc: manifest_path(wc.dataset),
    output:
        msee="results/edges/{dataset}/msee.parquet",
        sweep="results/edges/{dataset}/canny_count.parquet",
        stats="results/edges/{dataset}/edge_counts.parquet",
        timings="results/benchmarks/edges_msee/{dataset}.timings.parquet",
    params:
        edges=EDGES,
    log:
        "results/logs/edges_msee/{dataset}.log",
    benchmark:
        "results/benchmarks/edges_msee/{dataset}.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Canny sweep and MSEE images (eq. 3.1) of {wildcards.dataset}"
    script:
        "../scripts/edges_msee.py"


rule edges_keypoints:
    input:
        manifest=lambda wc: manifest_path(wc.dataset),
        msee="results/edges/{dataset}/msee.parquet",
    output:
        "results/samples/{dataset}/keypoints.parquet",
    params:
        sampling=config["sampling"],
        seed=config["seed"],
    log:
        "results/logs/edges_keypoints/{dataset}.log",
    benchmark:
        "results/benchmarks/edges_keypoints/{dataset}.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Training key points (3.1.2) of the {wildcards.dataset} training split"
    script:
        "../scripts/edges_keypoints.py"


rule edges_svm_train:
    input:
        manifest=manifest_path(EDGE_SVM_TRAIN),
        keypoints=f"results/samples/{EDGE_SVM_TRAIN}/keypoints.parquet",
    output:
        model="results/models/edge_svm.npz",
        card="results/models/edge_svm_card.parquet",
    params:
        edge_svm=EDGE_SVM,
        train_dataset=EDGE_SVM_TRAIN,
        seed=config["seed"],
    log:
        "results/logs/edges_svm_train/edge_svm.log",
    benchmark:
        "results/benchmarks/edges_svm_train/edge_svm.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Training the {EDGE_SVM[descriptor]} edge SVM (3.1.3) on the {EDGE_SVM_TRAIN} key points"
    script:
        "../scripts/edges_svm_train.py"


rule edges_cv:
    input:
        manifest=manifest_path(EDGE_CV),
        msee=f"results/edges/{EDGE_CV}/msee.parquet",
    output:
        table="results/tables/table_4_2.parquet",
        figure=report("results/figures/fig_4_1_feature_errors.png", category="Chapter 4",
                      caption="../report/fig_4_1_feature_errors.rst"),
        folds=f"results/edges/{EDGE_CV}/cv_folds.parquet",
        results=f"results/edges/{EDGE_CV}/cv_results.parquet",
    params:
        dataset=EDGE_CV,
        descriptors=config["features"]["descriptors"],
        sampling=config["sampling"],
        edge_svm=EDGE_SVM,
        seed=config["seed"],
    log:
        "results/logs/edges_cv/table_4_2.log",
    benchmark:
        "results/benchmarks/edges_cv/table_4_2.tsv"
    conda:
        ENV
    threads: 1
    message:
        "{EDGE_SVM[n_folds]}-fold cross validation of the edge classifiers on {EDGE_CV} (Table 4.2)"
    script:
        "../scripts/edges_cv.py"


rule edges_classify:
    input:
        manifest=lambda wc: manifest_path(wc.dataset),
        msee="results/edges/{dataset}/msee.parquet",
        model="results/models/edge_svm.npz",
    output:
        eplus="results/edges/{dataset}/eplus.parquet",
        scores="results/edges/{dataset}/scores.parquet",
    log:
        "results/logs/edges_classify/{dataset}.log",
    benchmark:
        "results/benchmarks/edges_classify/{dataset}.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Classifying the MSEE pixels of {wildcards.dataset} (3.2.1)"
    script:
        "../scripts/edges_classify.py"


rule edges_paths:
    input:
        manifest=lambda wc: manifest_path(wc.dataset),
        eplus="results/edges/{dataset}/eplus.parquet",
        scores="results/edges/{dataset}/scores.parquet",
    output:
        **{m: f"results/paths/{{dataset}}/{m}.parquet" for m in EDGE_METHODS},
        timings="results/benchmarks/edges_paths/{dataset}.timings.parquet",
    params:
        lie=config["lie"],
        costs=EDGE_COSTS,
        dp=config["dp"],
    log:
        "results/logs/edges_paths/{dataset}.log",
    benchmark:
        "results/benchmarks/edges_paths/{dataset}.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Lie et al. and nodal-cost shortest paths (2.1.1, 3.3) of {wildcards.dataset}"
    script:
        "../scripts/edges_paths.py"


rule edges_table_4_1:
    input:
        stats=[f"results/edges/{ds}/edge_counts.parquet" for ds in EDGE_T41_DATASETS],
        timings=[f"results/benchmarks/edges_msee/{ds}.timings.parquet" for ds in EDGE_T41_DATASETS],
    output:
        table="results/tables/table_4_1.parquet",
        speed="results/benchmarks/tables/table_4_1.parquet",
    params:
        table="table_4_1",
        datasets=EDGE_T41_DATASETS,
    log:
        "results/logs/edges_tables/table_4_1.log",
    benchmark:
        "results/benchmarks/edges_tables/table_4_1.tsv"
    conda:
        ENV
    message:
        "Building Table 4.1 (importance of MSEE)"
    script:
        "../scripts/edges_tables.py"


rule edges_table_4_3:
    input:
        manifests=[manifest_path(ds) for ds in EDGE_T43_DATASETS],
        paths=[f"results/paths/{ds}/{m}.parquet" for ds in EDGE_T43_DATASETS for m in EDGE_METHODS],
    output:
        "results/tables/table_4_3.parquet",
    params:
        table="table_4_3",
        datasets=EDGE_T43_DATASETS,
        methods=EDGE_METHODS,
        cells=[(ds, m) for ds in EDGE_T43_DATASETS for m in EDGE_METHODS],
        descriptor=EDGE_SVM["descriptor"],
    log:
        "results/logs/edges_tables/table_4_3.log",
    benchmark:
        "results/benchmarks/edges_tables/table_4_3.tsv"
    conda:
        ENV
    message:
        "Building Table 4.3 (edge-based approach: average absolute errors)"
    script:
        "../scripts/edges_tables.py"


rule edges_figures:
    input:
        manifest=manifest_path(EDGE_FIG_DATASET),
        msee=f"results/edges/{EDGE_FIG_DATASET}/msee.parquet",
        keypoints=f"results/samples/{EDGE_SVM_TRAIN}/keypoints.parquet",
        train_manifest=manifest_path(EDGE_SVM_TRAIN),
        eplus=f"results/edges/{EDGE_FIG_DATASET}/eplus.parquet",
        scores=f"results/edges/{EDGE_FIG_DATASET}/scores.parquet",
        failure_manifests=[manifest_path(ds) for ds in EDGE_T43_DATASETS],
        lie_paths=[f"results/paths/{ds}/lie.parquet" for ds in EDGE_T43_DATASETS],
        dcsi_paths=[f"results/paths/{ds}/svm-dcsi.parquet" for ds in EDGE_T43_DATASETS],
    output:
        fig_3_1=report("results/figures/fig_3_1_msee_edges.png", category="Chapter 3",
                       caption="../report/fig_3_1_msee_edges.rst"),
        fig_3_3=report("results/figures/fig_3_3_keypoints.png", category="Chapter 3",
                       caption="../report/fig_3_3_keypoints.rst"),
        fig_3_6=report("results/figures/fig_3_6_classified_edges.png", category="Chapter 3",
                       caption="../report/fig_3_6_classified_edges.rst"),
        fig_3_7=report("results/figures/fig_3_7_nodal_costs.png", category="Chapter 3",
                       caption="../report/fig_3_7_nodal_costs.rst"),
        fig_4_3=report("results/figures/fig_4_3_lie_failures.png", category="Chapter 4",
                       caption="../report/fig_4_3_lie_failures.rst"),
        fig_4_5=report("results/figures/fig_4_5_edge_failures.png", category="Chapter 4",
                       caption="../report/fig_4_5_edge_failures.rst"),
    params:
        edges=EDGES,
        costs=EDGE_COSTS,
        descriptor=EDGE_SVM["descriptor"],
        failure_datasets=EDGE_T43_DATASETS,
        n_fail=EDGE_COSTS["failure_examples"],
    log:
        "results/logs/edges_figures/all.log",
    benchmark:
        "results/benchmarks/edges_figures/all.tsv"
    conda:
        ENV
    message:
        "Figures 3.1, 3.3, 3.6, 3.7, 4.3 and 4.5 (edge-based method, Lie et al. failures)"
    script:
        "../scripts/edges_figures.py"


REPORT_TABLES.extend(str_outputs(rules.edges_table_4_1.output.table, rules.edges_cv.output.table,
                                 rules.edges_table_4_3.output[0]))
REPORT_SPEED.extend(str_outputs(rules.edges_table_4_1.output.speed))
REPORT_FIGURES.extend(str_outputs(*rules.edges_figures.output, rules.edges_cv.output.figure))
