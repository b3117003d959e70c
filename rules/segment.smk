# Stage rules: segment (thesis chapter 6, see CONTRIBUTING.md).
# Sky segmentation by DCSI + DP, an ALE-style classifier + DP, an FCN-8s-style and a
# SegNet-style network, all trained on the training split of `segment.train_dataset`
# (read from its manifest) and tested on the test split of each present
# `segment.test_datasets` set; scored raw and after post-processing I / II.

SEG = config["segment"]
SEG_TRAIN = SEG["train_dataset"]
SEG_TEST = have(*SEG["test_datasets"])
SEG_METHODS = list(SEG["methods"])
SEG_NETS = [m for m in SEG_METHODS if m in ("fcn8s", "fcn16s", "fcn32s", "segnet")]
SEG_MODEL_FILES = {"dcsi": "results/models/segment_dcsi.npz",
                   "ale": "results/models/segment_ale.skops",
                   **{n: f"results/models/segment_{n}.pt" for n in ("fcn8s", "fcn16s", "fcn32s", "segnet")}}


wildcard_constraints:
    segnet_arch="fcn8s|fcn16s|fcn32s|segnet",
    segmethod="dcsi|ale|fcn8s|fcn16s|fcn32s|segnet",


rule segment_train_dcsi:
    input:
        manifest=manifest_path(SEG_TRAIN),
    output:
        model="results/models/segment_dcsi.npz",
        card="results/models/segment_dcsi.card.parquet",
    params:
        dcsi=SEG["dcsi"],
        train_dataset=SEG_TRAIN,
        seed=config["seed"],
    log:
        "results/logs/segment_train_dcsi/all.log",
    benchmark:
        "results/benchmarks/segment_train_dcsi/all.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Training the chapter-6 DCSI SVM on the training split of {params.train_dataset}"
    script:
        "../scripts/segment_train_dcsi.py"


rule segment_train_ale:
    input:
        manifest=manifest_path(SEG_TRAIN),
    output:
        model="results/models/segment_ale.skops",
        card="results/models/segment_ale.card.parquet",
    params:
        ale=SEG["ale"],
        train_dataset=SEG_TRAIN,
        seed=config["seed"],
    log:
        "results/logs/segment_train_ale/all.log",
    benchmark:
        "results/benchmarks/segment_train_ale/all.tsv"
    conda:
        ENV
    threads: 2
    message:
        "Training the ALE-style pixel classifier on the training split of {params.train_dataset}"
    script:
        "../scripts/segment_train_ale.py"


rule segment_train_net:
    input:
        manifest=manifest_path(SEG_TRAIN),
    output:
        model="results/models/segment_{segnet_arch}.pt",
        card="results/models/segment_{segnet_arch}.card.parquet",
        curve=report("results/figures/fig_6_{segnet_arch}_training.png", category="Chapter 6",
                     caption="../report/fig_6_training_curve.rst"),
    params:
        net=lambda wc: seg_settings(SEG, wc.segnet_arch),
        train_dataset=SEG_TRAIN,
        seed=config["seed"],
    log:
        "results/logs/segment_train_net/{segnet_arch}.log",
    benchmark:
        "results/benchmarks/segment_train_net/{segnet_arch}.tsv"
    conda:
        ENV
    threads: 2
    message:
        "Training the {wildcards.segnet_arch} network from scratch on {params.train_dataset}"
    script:
        "../scripts/segment_train_net.py"


rule segment_predict:
    input:
        manifest=manifest_path("{dataset}"),
        model=lambda wc: SEG_MODEL_FILES[wc.segmethod],
    output:
        masks="results/segment/{dataset}/{segmethod}.parquet",
        paths="results/paths/{dataset}/segment_{segmethod}.parquet",
        timings="results/benchmarks/segment_predict/{dataset}_{segmethod}.timings.parquet",
    params:
        method=lambda wc: wc.segmethod,
        settings=lambda wc: seg_settings(SEG, wc.segmethod),
        seed=config["seed"],
    log:
        "results/logs/segment_predict/{dataset}_{segmethod}.log",
    benchmark:
        "results/benchmarks/segment_predict/{dataset}_{segmethod}.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Segmenting the sky of the {wildcards.dataset} test images by {wildcards.segmethod}"
    script:
        "../scripts/segment_predict.py"


rule segment_tables:
    input:
        manifests=[manifest_path(d) for d in SEG_TEST],
        masks=expand("results/segment/{dataset}/{segmethod}.parquet", dataset=SEG_TEST,
                     segmethod=SEG_METHODS),
        paths=expand("results/paths/{dataset}/segment_{segmethod}.parquet", dataset=SEG_TEST,
                     segmethod=SEG_METHODS),
        timings=expand("results/benchmarks/segment_predict/{dataset}_{segmethod}.timings.parquet",
                       dataset=SEG_TEST, segmethod=SEG_METHODS),
    output:
        scores="results/segment/scores.parquet",
        speed="results/benchmarks/tables/table_6_speed.parquet",
        t61="results/tables/table_6_1.parquet",
        t62="results/tables/table_6_2.parquet",
        t63="results/tables/table_6_3.parquet",
    params:
        datasets=SEG_TEST,
        methods=SEG_METHODS,
        postprocessing=SEG["postprocessing"],
        train_dataset=SEG_TRAIN,
    log:
        "results/logs/segment_tables/all.log",
    benchmark:
        "results/benchmarks/segment_tables/all.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Scoring the segmentations raw and post-processed: Tables 6.1, 6.2, 6.3"
    script:
        "../scripts/segment_tables.py"


rule segment_figure:
    input:
        manifests=[manifest_path(d) for d in SEG_TEST],
        masks=expand("results/segment/{dataset}/{segmethod}.parquet", dataset=SEG_TEST,
                     segmethod=SEG_METHODS),
    output:
        figure=report("results/figures/fig_6_3_segmentation.png", category="Chapter 6",
                      caption="../report/fig_6_3_segmentation.rst"),
    params:
        datasets=SEG_TEST,
        methods=SEG_METHODS,
        examples=SEG["figure_examples"],
        seed=config["seed"],
    log:
        "results/logs/segment_figure/all.log",
    benchmark:
        "results/benchmarks/segment_figure/all.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Drawing the segmentation grid of Figure 6.3"
    script:
        "../scripts/segment_figure.py"


REPORT_TABLES.extend(str_outputs(rules.segment_tables.output.t61, rules.segment_tables.output.t62,
                                 rules.segment_tables.output.t63))
REPORT_SPEED.extend(str_outputs(rules.segment_tables.output.speed))
REPORT_FIGURES.extend(str_outputs(rules.segment_figure.output.figure,
                                  expand(rules.segment_train_net.output.curve, segnet_arch=SEG_NETS)))


# Chapter 6 on real photos: every method trained fold by fold on the other folds' photos
# (grouped by camera place) and scored on its own fold (skyline.experiments.segment_crossval).
SEG_CV = SEG["crossval"]
SEG_CV_SETS = have(*SEG_CV["datasets"])


if SEG_CV_SETS:

    rule segment_crossval:
        input:
            manifests=[manifest_path(ds) for ds in SEG_CV_SETS],
        output:
            scores="results/segment/crossval_scores.parquet",
            table="results/tables/table_6_1_real.parquet",
        params:
            datasets=SEG_CV_SETS,
            methods=SEG_CV["methods"],
            settings={m: seg_settings(SEG, m) for m in SEG_CV["methods"]},
            postprocessing=SEG["postprocessing"],
            radius_m=SEG_CV["radius_m"],
            n_folds=SEG_CV["n_folds"],
            seed=config["seed"],
        log:
            "results/logs/segment_crossval/all.log",
        benchmark:
            "results/benchmarks/segment_crossval/all.tsv"
        conda:
            ENV
        threads: 2
        message:
            "Tables 6.1 - 6.3 on the real photos of {params.datasets} by grouped cross-validation"
        script:
            "../scripts/segment_crossval.py"

    REPORT_TABLES.extend(str_outputs(rules.segment_crossval.output.table))
