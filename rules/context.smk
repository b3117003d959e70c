# Context-aware detection on real photos (ours, beyond the thesis; skyline.context):
# grouped cross-validation of the sky context network on the real data sets (every
# real-photo figure of the report comes from it), and the export of the shipped network.

CONTEXT = config["context"]
CONTEXT_SETS = [d for d in CONTEXT["datasets"] if d in DATASETS]


if CONTEXT_SETS:

    # One job per fold: the network of fold k, trained on the photos of the other folds
    # (a change of the detection or verdict parameters reruns only context_crossval)
    rule context_fold_net:
        input:
            manifests=[manifest_path(ds) for ds in CONTEXT_SETS],
        output:
            net="results/models/context/folds/fold_{fold}.pt",
            history="results/models/context/folds/fold_{fold}_history.parquet",
        wildcard_constraints:
            fold=r"\d+",
        params:
            datasets=CONTEXT_SETS,
            train=CONTEXT["train"],
            radius_m=CONTEXT["radius_m"],
            n_folds=CONTEXT["n_folds"],
            fold=lambda w: int(w.fold),
            seed=config["seed"],
        log:
            "results/logs/context_fold_net/fold_{fold}.log",
        benchmark:
            "results/benchmarks/context_fold_net/fold_{fold}.tsv"
        conda:
            ENV
        # one thread: two trainings side by side use 2 cores better than one on both,
        # and the bytes do not depend on --cores
        threads: 1
        message:
            "Training the sky context network of fold {wildcards.fold} (the other folds' photos)"
        script:
            "../scripts/context_train.py"

    # The DCSI's patch CNN of fold k, trained on the key points of the other folds' photos
    # (the thesis's is trained on rendered scenes); 95-100 s each on 2 cores
    rule context_fold_cnn:
        input:
            manifests=[manifest_path(ds) for ds in CONTEXT_SETS],
        output:
            model="results/models/context/folds/cnn_fold_{fold}.pt",
        wildcard_constraints:
            fold=r"\d+",
        params:
            datasets=CONTEXT_SETS,
            patches=CONTEXT["patches"],
            cnn=config["cnn"],
            sampling=config["sampling"],
            edges=config["edges"],
            radius_m=CONTEXT["radius_m"],
            n_folds=CONTEXT["n_folds"],
            fold=lambda w: int(w.fold),
            seed=config["seed"],
        log:
            "results/logs/context_fold_cnn/fold_{fold}.log",
        benchmark:
            "results/benchmarks/context_fold_cnn/fold_{fold}.tsv"
        conda:
            ENV
        threads: 2
        message:
            "Training the patch CNN of fold {wildcards.fold} on the other folds' real key points"
        script:
            "../scripts/context_train_cnn.py"

    rule context_crossval:
        input:
            manifests=[manifest_path(ds) for ds in CONTEXT_SETS],
            nets=expand("results/models/context/folds/fold_{fold}.pt", fold=range(CONTEXT["n_folds"])),
            cnns=expand("results/models/context/folds/cnn_fold_{fold}.pt", fold=range(CONTEXT["n_folds"])),
        output:
            records="results/context/crossval.parquet",
            timings="results/benchmarks/context_crossval/all.timings.parquet",
            table="results/tables/table_context_cv.parquet",
            weights="results/tables/table_context_weight.parquet",
            figure=report("results/figures/fig_4_real_failures.png", category="Real photos",
                          caption="../report/fig_4_real_failures.rst"),
            errors=report("results/figures/fig_4_real_errors.png", category="Real photos",
                          caption="../report/fig_4_real_errors.rst"),
            weight_figure=report("results/figures/fig_4_real_weight.png", category="Real photos",
                                 caption="../report/fig_4_real_weight.rst"),
        params:
            datasets=CONTEXT_SETS,
            method=CONTEXT["method"],
            baseline=CONTEXT["baseline"],
            detect=context_params(),
            train=CONTEXT["train"],
            radius_m=CONTEXT["radius_m"],
            n_folds=CONTEXT["n_folds"],
            failure_examples=CONTEXT["failure_examples"],
            weight_grid=CONTEXT["weight_grid"],
            seed=config["seed"],
        log:
            "results/logs/context_crossval/all.log",
        benchmark:
            "results/benchmarks/context_crossval/all.tsv"
        conda:
            ENV
        threads: 2
        message:
            "Grouped cross-validation of {params.method} on the real photos of {params.datasets}"
        script:
            "../scripts/context_crossval.py"

    # Thin skies (ours): the photos cut to 10-80 rows of sky above the skyline, each detected with
    # its fold's networks (skyline.experiments.thin_sky; docs/context-detector.md, "Thin skies")
    rule context_thin_sky:
        input:
            manifests=[manifest_path(ds) for ds in CONTEXT_SETS],
            nets=expand("results/models/context/folds/fold_{fold}.pt", fold=range(CONTEXT["n_folds"])),
            cnns=expand("results/models/context/folds/cnn_fold_{fold}.pt", fold=range(CONTEXT["n_folds"])),
        output:
            records="results/context/thin_sky.parquet",
            table="results/tables/table_context_thin_sky.parquet",
        params:
            datasets=CONTEXT_SETS,
            method=CONTEXT["method"],
            detect=context_params(),
            radius_m=CONTEXT["radius_m"],
            n_folds=CONTEXT["n_folds"],
            seed=config["seed"],
        log:
            "results/logs/context_thin_sky/all.log",
        benchmark:
            "results/benchmarks/context_thin_sky/all.tsv"
        conda:
            ENV
        threads: 2
        message:
            "Thin skies by grouped cross-validation on the real photos of {params.datasets}"
        script:
            "../scripts/context_thin_sky.py"

    REPORT_TABLES.extend(str_outputs(rules.context_thin_sky.output.table))
    REPORT_TABLES.extend(str_outputs(rules.context_crossval.output.table, rules.context_crossval.output.weights))
    REPORT_FIGURES.extend(str_outputs(rules.context_crossval.output.figure, rules.context_crossval.output.errors,
                                      rules.context_crossval.output.weight_figure))

    # The shipped network: trained on every real photo (runs beside the cross-validation)
    rule context_net:
        input:
            manifests=[manifest_path(ds) for ds in CONTEXT_SETS],
        output:
            net="results/models/context/context_net.pt",
            history="results/models/context/context_net_history.parquet",
        params:
            datasets=CONTEXT_SETS,
            train=CONTEXT["train"],
            seed=config["seed"],
        log:
            "results/logs/context_net/all.log",
        benchmark:
            "results/benchmarks/context_net/all.tsv"
        conda:
            ENV
        threads: 1
        message:
            "Training the sky context network on every real photo of {params.datasets}"
        script:
            "../scripts/context_train.py"

    # The shipped patch CNN of the context method: the key points of every real photo
    rule context_cnn:
        input:
            manifests=[manifest_path(ds) for ds in CONTEXT_SETS],
        output:
            model="results/models/context/cnn_patches.pt",
        params:
            datasets=CONTEXT_SETS,
            patches=CONTEXT["patches"],
            cnn=config["cnn"],
            sampling=config["sampling"],
            edges=config["edges"],
            seed=config["seed"],
        log:
            "results/logs/context_cnn/all.log",
        benchmark:
            "results/benchmarks/context_cnn/all.tsv"
        conda:
            ENV
        threads: 2
        message:
            "Training the patch CNN of the context method on every real photo of {params.datasets}"
        script:
            "../scripts/context_train_cnn.py"

    # Not part of `all`: it writes into the package (`snakemake --cores 2 export_context`).
    rule export_context:
        input:
            manifests=[manifest_path(ds) for ds in CONTEXT_SETS],
            net="results/models/context/context_net.pt",
            history="results/models/context/context_net_history.parquet",
            cnn="results/models/context/cnn_patches.pt",
            table="results/tables/table_context_cv.parquet",
        output:
            net="skyline/models/context_net.pt",
            cnn="skyline/models/context_cnn_patches.pt",
            card="skyline/models/context_card.json",
        params:
            datasets=CONTEXT_SETS,
            method=CONTEXT["method"],
            detect=context_params(),
            train=CONTEXT["train"],
            seed=config["seed"],
        log:
            "results/logs/export_context/all.log",
        benchmark:
            "results/benchmarks/export_context/all.tsv"
        conda:
            ENV
        message:
            "Exporting the sky context network and its card into skyline/models/"
        script:
            "../scripts/context_export.py"
