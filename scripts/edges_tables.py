"""Rules `edges_table_4_1` and `edges_table_4_3`: Table 4.1 (MSEE against plain Canny)
and Table 4.3 (eq. 4.1 errors of Lie et al. and the nodal costs of 3.3 on the test
splits), built by :mod:`skyline.experiments.report.edges`."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import pandas as pd

from skyline.data.io import read_manifest, read_paths, read_table
from skyline.experiments.report import edges


with script_logging(snakemake) as log:
    p = snakemake.params
    if p.table == "table_4_1":
        stats = {ds: pd.read_parquet(f) for ds, f in zip(p.datasets, snakemake.input.stats)}
        seconds = {
            ds: read_table(f)["seconds"] for ds, f in zip(p.datasets, snakemake.input.timings)
        }
        table, speed = edges.table_4_1(stats, seconds)
        speed.write(snakemake.output.speed)
        table.write(snakemake.output.table)
    else:
        path_of = {tuple(k): v for k, v in zip(p.cells, snakemake.input.paths)}
        errors, fallbacks = {}, {}
        for ds, man_path in zip(p.datasets, snakemake.input.manifests):
            man = read_manifest(man_path)
            test = set(man.loc[man["split"] == "test", "image_id"])
            for m in p.methods:
                df = read_paths(path_of[(ds, m)])
                df = df[df["image_id"].isin(test)]
                errors[ds, m] = df["error"].astype(float).to_numpy()
                if m == "lie" and "fallback" in df.columns:
                    fallbacks[ds] = int(df["fallback"].sum())
        table = edges.table_4_3(errors, fallbacks, p.datasets, p.methods, p.descriptor)
        table.write(snakemake.output[0])
        log.info("\n%s", table.df.to_string())
