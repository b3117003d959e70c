# Where was it taken? (issue 32, ours): the camera position from the skyline alone. The
# horizon index of the region (every 1x1 degree tile of locate.dem_dir, one job a tile,
# locally or through an executor profile), then the CH1 photos located in three search
# areas, from their truth and their detected skylines: table_7_position and its figures.
LOCATE = config.get("locate") or {"dem_dir": "", "datasets": [], "areas": {}, "skylines": []}
LOCATE_DEM = repo_path(LOCATE["dem_dir"]) if LOCATE["dem_dir"] else ""
if LOCATE_DEM and os.path.isdir(LOCATE_DEM):
    # imported here: skyline.geoloc.dem loads numba and scipy (0.5 CPU s), which every parse
    # of the Snakefile would pay otherwise
    from skyline.geoloc.dem import DEM_SUFFIXES
    from skyline.geoloc.index import index_tiles

    LOCATE_TILES = index_tiles(LOCATE_DEM)
    LOCATE_DEM_FILES = sorted(str(p) for p in Path(LOCATE_DEM).iterdir()
                              if p.name.lower().endswith(DEM_SUFFIXES))
else:
    LOCATE_TILES, LOCATE_DEM_FILES = [], []
# the detected skylines come from the context cross-validation (config `context.datasets`)
LOCATE_DATASETS = [ds for ds in have(*LOCATE["datasets"])
                   if "detected" not in LOCATE["skylines"] or ds in config["context"]["datasets"]] \
    if LOCATE_TILES else []


rule locate_index_tile:
    input:
        tiles=LOCATE_DEM_FILES,
    output:
        "results/locate/index/{tile}.parquet",
    wildcard_constraints:
        tile="[NS][0-9]{2}[EW][0-9]{3}",
    params:
        dem_dir=lambda wc, input: os.path.dirname(input.tiles[0]),
        index=LOCATE.get("index", {}),
    log:
        "results/logs/locate_index_tile/{tile}.log",
    benchmark:
        "results/benchmarks/locate_index_tile/{tile}.tsv"
    conda:
        ENV
    threads: 2
    resources:
        mem_mb=4000,
    message:
        "Horizon index of tile {wildcards.tile}: the 360-degree horizon of every grid point"
    script:
        "../scripts/locate_index_tile.py"


rule locate_index:
    input:
        expand(rules.locate_index_tile.output[0], tile=LOCATE_TILES),
    output:
        "results/locate/index/manifest.parquet",
    log:
        "results/logs/locate_index/manifest.log",
    benchmark:
        "results/benchmarks/locate_index/manifest.tsv"
    conda:
        ENV
    message:
        "Horizon index manifest: every tile shard, its parameters and digest"
    script:
        "../scripts/locate_index.py"


if LOCATE_DATASETS:

    rule locate_real:
        input:
            manifest=lambda wc: manifest_path(wc.dataset),
            crossval="results/context/crossval.parquet" if "detected" in LOCATE["skylines"] else [],
            index=rules.locate_index.output[0],
            tiles=LOCATE_DEM_FILES,
        output:
            results="results/locate/{dataset}/{area}_{skyline}.parquet",
            timings="results/benchmarks/locate/{dataset}/{area}_{skyline}.timings.parquet",
        wildcard_constraints:
            dataset="|".join(re.escape(d) for d in LOCATE_DATASETS),
            area="|".join(re.escape(a) for a in LOCATE["areas"]),
            skyline="truth|detected",
        params:
            dem_dir=lambda wc, input: os.path.dirname(input.tiles[0]),
            area=lambda wc: LOCATE["areas"][wc.area],
            method=config["context"]["method"],
            shortlist=LOCATE["shortlist"],
            focal_range=LOCATE["focal_range"],
            seed=config["seed"],
        log:
            "results/logs/locate_real/{dataset}_{area}_{skyline}.log",
        benchmark:
            "results/benchmarks/locate_real/{dataset}_{area}_{skyline}.tsv"
        conda:
            ENV
        threads: 1
        resources:
            mem_mb=6000,
        message:
            "Locating the {wildcards.dataset} photos ({wildcards.skyline} skylines) in the {wildcards.area} search area"
        script:
            "../scripts/locate_real.py"

    rule locate_report:
        input:
            results=expand(rules.locate_real.output.results, dataset=LOCATE_DATASETS,
                           area=list(LOCATE["areas"]), skyline=LOCATE["skylines"]),
            timings=expand(rules.locate_real.output.timings, dataset=LOCATE_DATASETS,
                           area=list(LOCATE["areas"]), skyline=LOCATE["skylines"]),
            index=rules.locate_index.output[0],
            manifests=[manifest_path(ds) for ds in LOCATE_DATASETS],
        output:
            table="results/tables/table_7_position.parquet",
            speed="results/benchmarks/tables/table_7_position.parquet",
            errors=report("results/figures/fig_7_position_errors.png", category="Chapter 7",
                          caption="../report/fig_7_position_errors.rst"),
            landscape=report("results/figures/fig_7_position_landscape.png", category="Chapter 7",
                             caption="../report/fig_7_position_landscape.rst"),
        params:
            areas=LOCATE["areas"],
            seed=config["seed"],
        log:
            "results/logs/locate_report/all.log",
        benchmark:
            "results/benchmarks/locate_report/all.tsv"
        conda:
            ENV
        message:
            "Table 7.position: where the CH1 photos were taken, beside Baatz et al. and CrossLocate"
        script:
            "../scripts/locate_report.py"

    REPORT_TABLES.extend(str_outputs(rules.locate_report.output.table))
    REPORT_FIGURES.extend(str_outputs(rules.locate_report.output.errors, rules.locate_report.output.landscape))
    REPORT_SPEED.extend(str_outputs(rules.locate_report.output.speed))
