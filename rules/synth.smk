# Stage rules: synth (see CONTRIBUTING.md). The synthetic data sets themselves are
# rendered by rule manifest_synthetic (rules/data.smk, skyline.synth.generate_dataset);
# this stage measures how real they look (issue "Synthetic mountain scenes", item 6).

_REALISM = config.get("synth", {}).get("realism", {})


rule synth_realism:
    input:
        manifests=expand("results/data/{dataset}/manifest.parquet", dataset=list(DATASETS)),
    output:
        table="results/tables/synth_realism.parquet",
        per_image="results/synth/realism_per_image.parquet",
    params:
        datasets=list(DATASETS),
        kinds={n: ("synthetic" if d["kind"] == "synthetic" else "real") for n, d in DATASETS.items()},
        n_images=_REALISM.get("n_images", 12),
        band_px=_REALISM.get("band_px", 12),
        seed=config["seed"],
    log:
        "results/logs/synth_realism/all.log",
    benchmark:
        "results/benchmarks/synth_realism/all.tsv"
    conda:
        ENV
    message:
        "Comparing synthetic and real photos near the skyline (results/tables/synth_realism.parquet)"
    script:
        "../scripts/synth_realism.py"


rule synth_gallery:
    input:
        manifests=expand("results/data/{dataset}/manifest.parquet", dataset=list(DATASETS)),
    output:
        figure=report("results/figures/fig_data_synth_gallery.png", category="Data",
                      caption="../report/fig_data_synth_gallery.rst"),
    params:
        datasets=list(DATASETS),
        per_dataset=_REALISM.get("gallery_per_dataset", 3),
        seed=config["seed"],
    log:
        "results/logs/synth_gallery/all.log",
    benchmark:
        "results/benchmarks/synth_gallery/all.tsv"
    conda:
        ENV
    message:
        "Drawing the gallery of synthetic presets beside real photos"
    script:
        "../scripts/synth_gallery.py"


REPORT_TABLES.extend(str_outputs(rules.synth_realism.output.table))
REPORT_FIGURES.extend(str_outputs(rules.synth_gallery.output.figure))
