"""Rule `context_thin_sky`: the thin-sky measure (skyline.experiments.thin_sky) by grouped
cross-validation: every real photo, its crops leaving 10 / 20 / 40 / 80 rows of sky above the
skyline and its sky-only / ground-only crops, detected with the fold networks of rules
`context_fold_net` and `context_fold_cnn` (never a network that saw the photo's place)."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

from skyline import context
from skyline.data.io import atomic_path, read_manifest, write_table
from skyline.data.real import photo_set
from skyline.data.split import group_folds
from skyline.detection import DetectParams
from skyline.edgeless import dcsi
from skyline.experiments.thin_sky import thin_sky_crossval, thin_sky_summary

with script_logging(snakemake) as log:
    p = snakemake.params
    threads(snakemake, 2)
    manifests = {ds: read_manifest(f) for ds, f in zip(p.datasets, snakemake.input.manifests)}
    photos = photo_set(manifests, radius_m=p.radius_m)
    folds = group_folds([ph.group for ph in photos], p.n_folds, seed=p.seed)
    nets = {}
    for f in snakemake.input.nets:
        net, meta = context.load_arrays(f)  # numpy: the shipped path of the detection
        nets[int(meta["fold"])] = net
    patch_models = {}
    for f in snakemake.input.cnns:
        model, meta = dcsi.load_model(f)
        patch_models[int(meta["fold"])] = model
    work_width = next(iter(nets.values())).work_width
    detect_params = DetectParams.from_context(
        dict(p.detect, **({} if work_width is None else {"work_width": work_width}))
    )
    log.info("%d photos, %d folds, %s", len(photos), len(set(folds.tolist())), p.method)
    records = thin_sky_crossval(
        photos, folds, nets, patch_models, p.method, detect_params, progress=log.info
    )
    records["rows"] = [r.astype("float32") for r in records["rows"]]
    records["rows_full"] = [r.astype("float32") for r in records["rows_full"]]
    with atomic_path(snakemake.output.records) as tmp:
        records.to_parquet(tmp, index=False)
    summary = thin_sky_summary(records)
    write_table(
        summary,
        snakemake.output.table,
        title="Thin skies by grouped cross-validation: the default detector on crops leaving "
        "10-80 rows of sky above the skyline",
        thesis_section="5.1 (ours: the verdict on thin skies, context-aware detection)",
        notes=f"{p.method}, each photo with its fold's sky network and patch CNN (places within "
        f"{p.radius_m:g} m share a fold). sky_rows 0: the uncropped photos (nohorizon_crops: "
        "the share of their sky-only and ground-only crops answered no_horizon). harmed: "
        "images worse with verdict and extent than the full-width path by more than 0.5 px, or "
        "a horizon rejected. n_within_0_5: crops whose error stays within 0.5 px of the "
        "uncropped photo's.",
    )
    for r in summary.itertuples(index=False):
        log.info(
            "%s, %d rows of sky: %d images, horizon %.1f %%, harmed %d",
            r.dataset,
            r.sky_rows,
            r.n_images,
            100 * r.horizon_share,
            r.harmed,
        )
