# Stage rules: verify (see CONTRIBUTING.md). Verification of found skylines by Gaussian
# classifiers on the path costs (thesis 4.5.7, Table 4.7), detection of a missing
# horizon (5.1, Figures 5.1 / 5.2), partial horizons (5.2, Figures 5.3 / 5.4), and the
# verifiers of `skyline detect` (good / faulty / no_horizon).

VERIFY = dict(config["verify"])
# the Table 4.7 test set: the first available of a list (real CH1 before its synthetic role)
VERIFY["test_dataset"] = (have(*as_list(VERIFY["test_dataset"])) or as_list(VERIFY["test_dataset"]))[0]
VERIFY_METHOD_RE = r"(svm|cnn)-(dcsi|mdcsi)(\+(canny|msee|gr))?"


# Classifiers of Table 4.7 (1-D on mu, 1-D on sigma, 2-D on both) trained on the paths
# of one method on the training set (the Web set).
rule verify_train:
    input:
        paths=f"results/paths/{VERIFY['train_dataset']}/{{method}}.parquet",
        manifest=manifest_path(VERIFY["train_dataset"]),
    output:
        model="results/models/verify/{method}.npz",
        card="results/models/verify/{method}_card.parquet",
    wildcard_constraints:
        method=VERIFY_METHOD_RE,
    params:
        **verify_common_params(VERIFY, config["seed"]),
        dataset=VERIFY["train_dataset"],
        method=lambda wc: wc.method,
    log:
        "results/logs/verify_train/{method}.log",
    benchmark:
        "results/benchmarks/verify_train/{method}.tsv"
    conda:
        ENV
    message:
        "Training the path verifiers (4.5.7) on {params.dataset} paths of {wildcards.method}"
    script:
        "../scripts/verify_train.py"


if VERIFY["train_dataset"] in DATASETS and VERIFY["test_dataset"] in DATASETS:

    rule verify_table_4_7:
        input:
            model=f"results/models/verify/{VERIFY['method']}.npz",
            train_paths=f"results/paths/{VERIFY['train_dataset']}/{VERIFY['method']}.parquet",
            train_manifest=manifest_path(VERIFY["train_dataset"]),
            paths=f"results/paths/{VERIFY['test_dataset']}/{VERIFY['method']}.parquet",
            manifest=manifest_path(VERIFY["test_dataset"]),
        output:
            table="results/tables/table_4_7.parquet",
            verdicts=f"results/verify/{VERIFY['test_dataset']}/{VERIFY['method']}.parquet",
            figure=report("results/figures/fig_4_verification.png", category="Chapter 4",
                          caption="../report/fig_4_verification.rst"),
        params:
            **verify_common_params(VERIFY, config["seed"]),
            train_dataset=VERIFY["train_dataset"],
            test_dataset=VERIFY["test_dataset"],
            method=VERIFY["method"],
        log:
            "results/logs/verify_table_4_7/all.log",
        benchmark:
            "results/benchmarks/verify_table_4_7/all.tsv"
        conda:
            ENV
        message:
            "Table 4.7: verifying the {params.test_dataset} paths with {params.train_dataset}-trained Gaussians"
        script:
            "../scripts/verify_table.py"

    REPORT_TABLES.extend(str_outputs(rules.verify_table_4_7.output.table))
    REPORT_FIGURES.extend(str_outputs(rules.verify_table_4_7.output.figure))


_NH = VERIFY["nohorizon_dataset"]
_NH_REF = VERIFY["nohorizon_reference"]
_NH_METHOD = VERIFY["nohorizon_method"]
_NH_MODEL = _NH_METHOD.split("-")[0]

if all(d in DATASETS for d in (VERIFY["train_dataset"], _NH, _NH_REF)):

    rule verify_nohorizon:
        input:
            model=f"results/models/verify/{_NH_METHOD}.npz",
            paths=f"results/paths/{_NH}/{_NH_METHOD}.parquet",
            manifest=manifest_path(_NH),
            ref_paths=f"results/paths/{_NH_REF}/{_NH_METHOD}.parquet",
            ref_manifest=manifest_path(_NH_REF),
            rasters=f"results/dcsi/{_NH}/{_NH_MODEL}.parquet",
            ref_rasters=f"results/dcsi/{_NH_REF}/{_NH_MODEL}.parquet",
        output:
            table="results/tables/table_5_1.parquet",
            fig_5_1=report("results/figures/fig_5_1_nohorizon_costs.png", category="Chapter 5",
                           caption="../report/fig_5_1_nohorizon_costs.rst"),
            fig_5_2=report("results/figures/fig_5_2_nohorizon_examples.png", category="Chapter 5",
                           caption="../report/fig_5_2_nohorizon_examples.rst"),
        params:
            **verify_common_params(VERIFY, config["seed"]),
            method=_NH_METHOD,
            dataset=_NH,
            reference=_NH_REF,
            dcsi=config["dcsi"],
            n_images=VERIFY["figure_images"],
        log:
            "results/logs/verify_nohorizon/all.log",
        benchmark:
            "results/benchmarks/verify_nohorizon/all.tsv"
        conda:
            ENV
        message:
            "Thesis 5.1: rejecting the paths of {params.dataset} (no horizon) with the {params.method} verifiers"
        script:
            "../scripts/verify_nohorizon.py"

    REPORT_TABLES.extend(str_outputs(rules.verify_nohorizon.output.table))
    REPORT_FIGURES.extend(str_outputs(rules.verify_nohorizon.output.fig_5_1, rules.verify_nohorizon.output.fig_5_2))


_PA = VERIFY["partial_dataset"]
_PA_MODEL = VERIFY["partial_model"]

if _PA in DATASETS:

    rule verify_partial:
        input:
            rasters=f"results/dcsi/{_PA}/{_PA_MODEL}.parquet",
            manifest=manifest_path(_PA),
            full_paths=f"results/paths/{_PA}/{_PA_MODEL}-mdcsi.parquet",
        output:
            paths=f"results/paths/{_PA}/{_PA_MODEL}-mdcsi-partial.parquet",
            timings="results/benchmarks/verify_partial/all.timings.parquet",
            table="results/tables/table_5_2.parquet",
            fig_5_3=report("results/figures/fig_5_3_partial_steps.png", category="Chapter 5",
                           caption="../report/fig_5_3_partial_steps.rst"),
            fig_5_4=report("results/figures/fig_5_4_partial_examples.png", category="Chapter 5",
                           caption="../report/fig_5_4_partial_examples.rst"),
        params:
            good_error_px=VERIFY["good_error_px"],
            found_min_overlap=VERIFY["found_min_overlap"],
            window=VERIFY["window"],
            rel_level=VERIFY["rel_level"],
            min_contrast=VERIFY["min_contrast"],
            snap=VERIFY["snap"],
            model=_PA_MODEL,
            dataset=_PA,
            dcsi=config["dcsi"],
            n_images=VERIFY["figure_images"],
        log:
            "results/logs/verify_partial/all.log",
        benchmark:
            "results/benchmarks/verify_partial/all.tsv"
        conda:
            ENV
        threads: 1
        message:
            "Thesis 5.2: partial horizons of {params.dataset} (start / end columns from the mDCSI)"
        script:
            "../scripts/verify_partial.py"

    REPORT_TABLES.extend(str_outputs(rules.verify_partial.output.table))
    REPORT_FIGURES.extend(str_outputs(rules.verify_partial.output.fig_5_3, rules.verify_partial.output.fig_5_4))


# Three-class verifiers (good / faulty from the training set's paths, plus a no_horizon
# class from the paths of the images without a horizon, 5.1) for the pipeline's own
# paths, per method. The verifiers shipped with `skyline detect` are trained on the
# shipped model's paths instead (rule detect_verifiers, rules/fusion.smk).
# Not part of the report: run `snakemake --cores 2 verify_detect_models`.
rule verify_detect_model:
    input:
        paths=f"results/paths/{VERIFY['train_dataset']}/{{method}}.parquet",
        manifest=manifest_path(VERIFY["train_dataset"]),
        nohorizon=f"results/paths/{_NH}/{{method}}.parquet",
    output:
        model="results/models/verify/detect_{method}.npz",
        card="results/models/verify/detect_{method}_card.parquet",
    wildcard_constraints:
        method=VERIFY_METHOD_RE,
    params:
        **verify_common_params(VERIFY, config["seed"]),
        dataset=VERIFY["train_dataset"],
        nohorizon_dataset=_NH,
        method=lambda wc: wc.method,
    log:
        "results/logs/verify_detect_model/{method}.log",
    benchmark:
        "results/benchmarks/verify_detect_model/{method}.tsv"
    conda:
        ENV
    message:
        "Training the 3-class `skyline detect` verifier of {wildcards.method}"
    script:
        "../scripts/verify_detect_model.py"


rule verify_detect_models:
    input:
        expand("results/models/verify/detect_{method}.npz", method=VERIFY["detect_methods"]),
