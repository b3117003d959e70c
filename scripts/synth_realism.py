"""Rule `synth_realism`: statistics near the skyline, synthetic presets against real photos.

Outputs
-------
results/synth/realism_per_image.parquet
    one row per measured image: dataset str, kind str (synthetic | real), image_id str,
    and the float64 statistics of :data:`skyline.experiments.realism.STATS`.
results/tables/synth_realism.parquet
    one row per data set (:func:`skyline.experiments.realism.compare`): dataset, kind,
    n_images, the mean of every statistic, ``z_<stat>`` (difference from the pooled
    real photos in units of their standard deviation) and ``realism_gap`` (mean |z|).
"""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import numpy as np
import pandas as pd

from skyline.data.image import load_image
from skyline.data.io import atomic_path, read_manifest, write_table
from skyline.experiments.realism import compare, image_statistics

with script_logging(snakemake) as log:
    p = snakemake.params
    rows = []
    for name, path in zip(p.datasets, snakemake.input.manifests):
        df = read_manifest(path)
        df = df[df["has_horizon"]]
        if df.empty:
            log.info("%s: no image with a skyline, skipped", name)
            continue
        rng = np.random.default_rng([int(p.seed), len(rows)])
        take = rng.choice(len(df), size=min(int(p.n_images), len(df)), replace=False)
        for rec in df.iloc[np.sort(take)].itertuples():
            stats = image_statistics(load_image(rec.path), rec.gt_rows, band_px=int(p.band_px))
            rows.append(dict(dataset=name, kind=p.kinds[name], image_id=rec.image_id, **stats))
        log.info("%s: %d images measured", name, len(take))
    per_image = pd.DataFrame(rows)
    with atomic_path(snakemake.output.per_image) as tmp:
        per_image.to_parquet(tmp, index=False)
    table = compare(per_image)
    write_table(
        table,
        snakemake.output.table,
        title="Realism of the synthetic scenes",
        thesis_section="4.1 (data sets; ours: synthetic stand-ins)",
        notes="Means per data set of statistics near the skyline (skyline.experiments.realism); "
        "z_* = (synthetic - real mean) / real std over the real photos; "
        "realism_gap = mean |z| (0 = like the real photos).",
    )
