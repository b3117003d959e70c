# Stage rules: geoloc (see CONTRIBUTING.md). Visual geo-localization, thesis chapter 7:
# camera orientation by PSO against the DEM, guided by the DCSI (7.1), on the geoloc
# data set (photos rendered from real SRTM terrain at known poses, noisy priors; 7.2).
# Tables 7.1 / 7.2 plus a summary, the convergence plot, Figure 7.2 and failures (7.5).

GEOLOC = config["geoloc"]
GEOLOC_DATASETS = have(*GEOLOC["datasets"])
GEOLOC_SCORES = list(GEOLOC["scores"])


rule geoloc_localize:
    input:
        unpack(geoloc_score_input(GEOLOC["model"])),
        manifest=lambda wc: manifest_path(wc.dataset),
    output:
        solutions="results/geoloc/{dataset}/{score}.parquet",
        timings="results/benchmarks/geoloc_localize/{dataset}_{score}.timings.parquet",
    wildcard_constraints:
        score="dcsi|dcsi_contrast|dcsi_reaches|oracle",
    params:
        score=lambda wc: wc.score,
        model=GEOLOC["model"],
        contrast_px=GEOLOC["contrast_px"],
        oracle_sigma_px=GEOLOC["oracle_sigma_px"],
        reaches=GEOLOC["reaches"],
        radius_m=GEOLOC["radius_m"],
        max_distance_m=GEOLOC["max_distance_m"],
        n_azimuths=GEOLOC["n_azimuths"],
        refraction=GEOLOC["refraction"],
        interpolation=GEOLOC["interpolation"],
        resample=GEOLOC["resample"],
        window_deg=GEOLOC["window_deg"],
        pso=GEOLOC["pso"],
        seed=config["seed"],
    log:
        "results/logs/geoloc_localize/{dataset}_{score}.log",
    benchmark:
        "results/benchmarks/geoloc_localize/{dataset}_{score}.tsv"
    conda:
        ENV
    threads: 1
    message:
        "Orientation of every {wildcards.dataset} photo by PSO on the {wildcards.score} score (7.1)"
    script:
        "../scripts/geoloc_localize.py"


rule geoloc_tables:
    input:
        solutions=[s for ds in GEOLOC_DATASETS for s in geoloc_solutions(ds, GEOLOC_SCORES)],
        timings=[f"results/benchmarks/geoloc_localize/{ds}_{score}.timings.parquet"
                 for ds in GEOLOC_DATASETS for score in GEOLOC_SCORES],
    output:
        table_7_1="results/tables/table_7_1.parquet",
        table_7_2="results/tables/table_7_2.parquet",
        summary="results/tables/table_7_summary.parquet",
        speed="results/benchmarks/tables/table_7_summary.parquet",
    params:
        datasets=GEOLOC_DATASETS,
        thresholds=GEOLOC["thresholds_deg"],
    log:
        "results/logs/geoloc_tables/all.log",
    benchmark:
        "results/benchmarks/geoloc_tables/all.tsv"
    conda:
        ENV
    message:
        "Tables 7.1 and 7.2: skyline distance and orientation errors of the PSO solutions"
    script:
        "../scripts/geoloc_tables.py"


rule geoloc_figures:
    input:
        solutions=[s for ds in GEOLOC_DATASETS for s in geoloc_solutions(ds, GEOLOC_SCORES)],
        manifests=[manifest_path(ds) for ds in GEOLOC_DATASETS],
        rasters=[f"results/dcsi/{ds}/{GEOLOC['model']}.parquet" for ds in GEOLOC_DATASETS],
    output:
        figure_7_2=report("results/figures/fig_7_2_rendered_skyline.png", category="Chapter 7",
                          caption="../report/fig_7_2_rendered_skyline.rst"),
        convergence=report("results/figures/fig_7_pso_convergence.png", category="Chapter 7",
                           caption="../report/fig_7_pso_convergence.rst"),
        failures=report("results/figures/fig_7_5_failures.png", category="Chapter 7",
                        caption="../report/fig_7_5_failures.rst"),
    params:
        datasets=GEOLOC_DATASETS,
        scores=GEOLOC_SCORES,
        model=GEOLOC["model"],
        n_examples=GEOLOC["figure_examples"],
        n_failures=GEOLOC["failure_examples"],
    log:
        "results/logs/geoloc_figures/all.log",
    benchmark:
        "results/benchmarks/geoloc_figures/all.tsv"
    conda:
        ENV
    message:
        "Figure 7.2 (rendered skyline over the DCSI), PSO convergence and failures (7.5)"
    script:
        "../scripts/geoloc_figures.py"


rule geoloc_ablation:
    input:
        manifest=lambda wc: manifest_path(wc.dataset),
        rasters=lambda wc: f"results/dcsi/{wc.dataset}/{GEOLOC['model']}.parquet",
    output:
        table="results/tables/table_7_search_{dataset}.parquet",
        speed="results/benchmarks/tables/table_7_search_{dataset}.parquet",
    params:
        model=GEOLOC["model"],
        oracle_sigma_px=GEOLOC["oracle_sigma_px"],
        radius_m=GEOLOC["radius_m"],
        max_distance_m=GEOLOC["max_distance_m"],
        n_azimuths=GEOLOC["n_azimuths"],
        refraction=GEOLOC["refraction"],
        interpolation=GEOLOC["interpolation"],
        resample=GEOLOC["resample"],
        window_deg=GEOLOC["window_deg"],
        pso=GEOLOC["pso"],
        ablation=GEOLOC["ablation"],
        thresholds=GEOLOC["thresholds_deg"],
        seed=config["seed"],
    log:
        "results/logs/geoloc_ablation/{dataset}.log",
    benchmark:
        "results/benchmarks/geoloc_ablation/{dataset}.tsv"
    conda:
        ENV
    threads: 1
    message:
        "PSO search variants on {wildcards.dataset}: single swarm, restarts, yaw sweep (7.1.2)"
    script:
        "../scripts/geoloc_ablation.py"


if GEOLOC_DATASETS:
    _GEOLOC_ABLATION_SETS = GEOLOC_DATASETS if GEOLOC["ablation"] else []
    REPORT_SPEED.extend(str_outputs(rules.geoloc_tables.output.speed,
                                    expand(rules.geoloc_ablation.output.speed, dataset=_GEOLOC_ABLATION_SETS)))
    REPORT_TABLES.extend(str_outputs(rules.geoloc_tables.output.table_7_1, rules.geoloc_tables.output.table_7_2,
                                     rules.geoloc_tables.output.summary,
                                     expand(rules.geoloc_ablation.output.table, dataset=_GEOLOC_ABLATION_SETS)))
    REPORT_FIGURES.extend(str_outputs(*rules.geoloc_figures.output))


# Chapter 7 on real photos (issue 13): CH1 photos with GPS and focal length against the
# Alpine SRTM tiles; reference orientations by aligning the sky mask's skyline with the
# DEM, then the orientation from the photo's detected skyline (the out-of-fold result of
# the grouped cross-validation, rules/context.smk) with no prior and in the thesis window,
# and (geoloc.real.dcsi) the thesis's PSO on eq. 7.1 over the photo's DCSI in that window.
GEOLOC_REAL = GEOLOC.get("real") or {"datasets": [], "dem_dir": ""}
# the photos' detected skylines come from the context cross-validation (config `context.datasets`)
GEOLOC_REAL_DATASETS = [ds for ds in have(*GEOLOC_REAL["datasets"]) if ds in config["context"]["datasets"]] \
    if os.path.isdir(repo_path(GEOLOC_REAL["dem_dir"])) else []


if GEOLOC_REAL_DATASETS:
    # imported here: skyline.geoloc.dem loads numba and scipy (0.5 CPU s), which every
    # parse of the Snakefile (each dry run, each workflow test) would pay otherwise
    from skyline.geoloc.dem import DEM_SUFFIXES

    rule geoloc_real:
        input:
            manifest=lambda wc: manifest_path(wc.dataset),
            crossval="results/context/crossval.parquet",
            model=DCSI_MODELS[GEOLOC["model"]] if GEOLOC_REAL["dcsi"] else [],
            # every raster skyline.geoloc.dem.find_tiles considers (.hgt, .hgt.zip, GeoTIFF, VRT)
            tiles=sorted(str(p) for p in Path(repo_path(GEOLOC_REAL["dem_dir"])).iterdir()
                         if p.name.lower().endswith(DEM_SUFFIXES)),
        output:
            solutions="results/geoloc_real/{dataset}/solutions.parquet",
            timings="results/benchmarks/geoloc_real/{dataset}.timings.parquet",
        wildcard_constraints:
            dataset="|".join(re.escape(d) for d in GEOLOC_REAL_DATASETS),
        params:
            method=config["context"]["method"],
            dem_dir=lambda wc, input: os.path.dirname(input.tiles[0]),
            radius_m=GEOLOC_REAL["radius_m"],
            min_distance_m=GEOLOC_REAL["min_distance_m"],
            eye_height_m=GEOLOC_REAL["eye_height_m"],
            missing_tiles=GEOLOC_REAL["missing_tiles"],
            refraction=GEOLOC["refraction"],
            trim=GEOLOC_REAL["trim"],
            cap_px=GEOLOC_REAL["cap_px"],
            distortion=GEOLOC_REAL["distortion"],
            focal_range=GEOLOC_REAL["focal_range"],
            dcsi=GEOLOC_REAL["dcsi"],
            score_norm=config["dcsi"]["score_norm"],
            pso=GEOLOC["pso"],
            reference_max_px=GEOLOC_REAL["reference_max_px"],
            window_deg=GEOLOC["window_deg"],
            prior_sigma_deg=GEOLOC_REAL["prior_sigma_deg"],
            seed=config["seed"],
        log:
            "results/logs/geoloc_real/{dataset}.log",
        benchmark:
            "results/benchmarks/geoloc_real/{dataset}.tsv"
        conda:
            ENV
        threads: 1
        message:
            "Chapter 7 on the real {wildcards.dataset} photos: reference orientations, then localization from the photo"
        script:
            "../scripts/geoloc_real.py"

    rule geoloc_real_report:
        input:
            solutions=[f"results/geoloc_real/{ds}/solutions.parquet" for ds in GEOLOC_REAL_DATASETS],
            timings=[f"results/benchmarks/geoloc_real/{ds}.timings.parquet" for ds in GEOLOC_REAL_DATASETS],
            manifests=[manifest_path(ds) for ds in GEOLOC_REAL_DATASETS],
        output:
            table_7_1="results/tables/table_7_1_real.parquet",
            table_7_2="results/tables/table_7_2_real.parquet",
            summary="results/tables/table_7_real_summary.parquet",
            speed="results/benchmarks/tables/table_7_real_summary.parquet",
            figure=report("results/figures/fig_7_real_localization.png", category="Chapter 7",
                          caption="../report/fig_7_real_localization.rst"),
        params:
            datasets=GEOLOC_REAL_DATASETS,
            thresholds=GEOLOC_REAL["thresholds_deg"],
            n_examples=GEOLOC_REAL["figure_examples"],
        log:
            "results/logs/geoloc_real_report/all.log",
        benchmark:
            "results/benchmarks/geoloc_real_report/all.tsv"
        conda:
            ENV
        message:
            "Tables 7.1 / 7.2 on real photos beside the thesis, and rendered against photographed skylines"
        script:
            "../scripts/geoloc_real_report.py"

    _GEOLOC_REAL_OUT = rules.geoloc_real_report.output
    REPORT_TABLES.extend(str_outputs(_GEOLOC_REAL_OUT.table_7_1, _GEOLOC_REAL_OUT.table_7_2, _GEOLOC_REAL_OUT.summary))
    REPORT_FIGURES.extend(str_outputs(_GEOLOC_REAL_OUT.figure))
    REPORT_SPEED.extend(str_outputs(_GEOLOC_REAL_OUT.speed))
