"""Rule `fusion_figure_4_11`: the steps of the fusion (thesis Figure 4.11): (a) query
image, (b) DCSI, (c) MSEE edges, (d) fused DCSI (eq. 4.3), (e) detected skyline, drawn
by :func:`skyline.experiments.report.dcsi.figure_4_11`."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from skyline.edgeless import dcsi, fusion
from skyline.dp import shortest_path
from skyline.data.image import load_image, to_gray, to_rgb8
from skyline.data.io import atomic_path, read_manifest
from skyline.experiments.report import dcsi as report_dcsi

with script_logging(snakemake) as log:
    p = snakemake.params
    boost = p.fusion["boost"]
    model, _ = dcsi.load_model(snakemake.input.model)
    man = read_manifest(snakemake.input.manifest)
    test = man[man["split"] == "test"]
    examples = []
    for rec in test.iloc[report_dcsi.evenly_spaced(len(test), p.n_images)].itertuples(index=False):
        image = load_image(rec.path)
        gray = to_gray(image)
        s = dcsi.dcsi(gray, model, p.dcsi["score_norm"])
        e = fusion.edge_map(gray, "msee", p.fusion)
        res = shortest_path(
            fusion.boosted_cost(s, e, boost),
            delta=p.dcsi["delta"],
            link_weight=p.dcsi["link_weight"],
        )
        examples.append(
            dict(
                image_id=rec.image_id,
                rgb=to_rgb8(image),
                score=s,
                edges=e,
                fused=fusion.boosted_score(s, e, boost),
                rows=res.rows,
            )
        )
    fig = report_dcsi.figure_4_11(examples, boost, p.dataset)
    with atomic_path(snakemake.output[0]) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    log.info("drew %d images", len(examples))
