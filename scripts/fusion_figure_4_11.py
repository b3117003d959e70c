"""Rule `fusion_figure_4_11`: the steps of the fusion (thesis Figure 4.11): (a) query
image, (b) DCSI, (c) MSEE edges, (d) fused DCSI (eq. 4.3), (e) detected skyline."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from skyline import dcsi, fusion
from skyline.dp import shortest_path
from skyline.image import load_image, to_gray, to_rgb8
from skyline.io import atomic_path, read_manifest
from skyline.workflow import script_logging

with script_logging(snakemake) as log:
    p = snakemake.params
    model, _ = dcsi.load_model(snakemake.input.model)
    man = read_manifest(snakemake.input.manifest)
    test = man[man["split"] == "test"]
    idx = np.unique(np.linspace(0, len(test) - 1, min(p.n_images, len(test))).round().astype(int))
    picks = test.iloc[idx]
    fig, axes = plt.subplots(len(picks), 5, figsize=(16, 1.9 * len(picks) + 0.4), squeeze=False)
    for i, rec in enumerate(picks.itertuples(index=False)):
        image = load_image(rec.path)
        gray = to_gray(image)
        s = dcsi.dcsi(gray, model, p.dcsi["score_norm"])
        e = fusion.edge_map(gray, "msee", p.fusion)
        fused = fusion.boosted_score(s, e, p.fusion["boost"])
        res = shortest_path(fusion.boosted_cost(s, e, p.fusion["boost"]), delta=p.dcsi["delta"],
                            link_weight=p.dcsi["link_weight"])
        rgb = to_rgb8(image)
        axes[i, 0].imshow(rgb)
        axes[i, 1].imshow(s, cmap="gray", vmin=0, vmax=1)
        axes[i, 2].imshow(e, cmap="gray")
        axes[i, 3].imshow(fused, cmap="gray", vmin=0, vmax=1 + p.fusion["boost"])
        axes[i, 4].imshow(rgb)
        axes[i, 4].plot(np.arange(len(res.rows)), res.rows, color="red", lw=0.8)
        axes[i, 0].set_ylabel(rec.image_id, fontsize=6)
    for ax, t in zip(axes[0], ["(a) query image", "(b) DCSI", "(c) MSEE edges", "(d) fused DCSI",
                               "(e) detected skyline"]):
        ax.set_title(t, fontsize=8)
    for ax in axes.ravel():
        ax.set_xticks([]), ax.set_yticks([])
    fig.suptitle(f"Figure 4.11: fusion based skyline detection ({p.dataset}, b = {p.fusion['boost']})",
                 fontsize=9)
    fig.tight_layout()
    with atomic_path(snakemake.output[0]) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    log.info("drew %d images", len(picks))
