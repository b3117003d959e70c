"""Rule `synth_gallery`: example images of every data set, synthetic beside real."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skyline.data.image import load_image, to_rgb8  # noqa: E402
from skyline.data.io import atomic_path, read_manifest  # noqa: E402

with script_logging(snakemake) as log:
    p = snakemake.params
    k = int(p.per_dataset)
    names = list(p.datasets)
    fig, axes = plt.subplots(
        len(names), k, figsize=(4.2 * k, 1.75 * len(names) + 0.3), squeeze=False
    )
    for i, (name, path) in enumerate(zip(names, snakemake.input.manifests)):
        df = read_manifest(path)
        rng = np.random.default_rng([int(p.seed), i])
        take = np.sort(rng.choice(len(df), size=min(k, len(df)), replace=False))
        for j in range(k):
            ax = axes[i, j]
            ax.set_xticks([])
            ax.set_yticks([])
            if j >= len(take):
                ax.axis("off")
                continue
            rec = df.iloc[take[j]]
            img = to_rgb8(load_image(rec["path"]))
            ax.imshow(img, aspect="auto")
            if j == 0:
                ax.set_ylabel(name, fontsize=9)
            ax.set_title(str(rec["image_id"]), fontsize=7)
        log.info("%s: %d examples", name, len(take))
    fig.suptitle(
        "Synthetic presets (rows 1..) beside the real photos (web-dev10, alps5, when present)",
        fontsize=9,
    )
    fig.tight_layout()
    with atomic_path(snakemake.output.figure) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
