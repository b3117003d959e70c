"""Rule `segment_figure`: the visual grid of Figure 6.3 (green = correct, red = misclassified).

One row per example test image (drawn round-robin from the test data sets, seeded),
column 0 the photo, then one column per method's raw segmentation overlaid on it.
"""

import os

# OpenMP (scikit-learn, torch) must not spin more threads than the job was given
os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))

# then, before the library: a job's imports run without the garbage collector
# (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging, threads

import matplotlib

matplotlib.use("Agg")
import cv2  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skyline.data.sky_mask import read_truth_sky  # noqa: E402
from skyline.data.image import load_image, to_rgb8  # noqa: E402
from skyline.data.io import atomic_path, read_manifest, read_rasters  # noqa: E402
from skyline.data.masks import resize_sky  # noqa: E402

PANEL_WIDTH = 240
LABELS = {
    "dcsi": "DCSI + DP",
    "ale": "ALE-style",
    "fcn8s": "FCN-8s (scratch)",
    "fcn16s": "FCN-16s (scratch)",
    "fcn32s": "FCN-32s (scratch)",
    "segnet": "SegNet (scratch)",
}


def overlay(rgb, pred, gt):
    out = rgb.astype(np.float64)
    colour = np.where((pred == gt)[..., None], [0, 200, 0], [230, 0, 0])
    return (0.55 * out + 0.45 * colour).clip(0, 255).astype(np.uint8)


with script_logging(snakemake) as log:
    threads(snakemake)
    datasets, methods = list(snakemake.params.datasets), list(snakemake.params.methods)
    # the rule lists the masks as expand(dataset x method), in that order
    mask_files = dict(zip([(ds, m) for ds in datasets for m in methods], snakemake.input.masks))
    rng = np.random.default_rng(int(snakemake.params.seed))
    pools = {}
    for ds, mpath in zip(datasets, snakemake.input.manifests):
        man = read_manifest(mpath)
        test = man[man["split"] == "test"]
        pools[ds] = test.iloc[rng.permutation(len(test))] if len(test) else test
    picks, k = [], 0
    while len(picks) < snakemake.params.examples and any(k < len(p) for p in pools.values()):
        for ds in datasets:
            if k < len(pools[ds]) and len(picks) < snakemake.params.examples:
                picks.append((ds, pools[ds].iloc[k]))
        k += 1
    n_rows, n_cols = max(1, len(picks)), 1 + len(methods)
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(2.4 * n_cols, 1.9 * n_rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    cache = {}
    for i, (ds, rec) in enumerate(picks):
        image = to_rgb8(load_image(rec["path"]))
        h, w = image.shape[:2]
        gt = read_truth_sky(
            rec["gt_rows"], rec["has_horizon"], rec.get("sky_mask_path", None), (h, w)
        )
        ph = max(1, int(round(h * PANEL_WIDTH / w)))
        small = cv2.resize(image, (PANEL_WIDTH, ph), interpolation=cv2.INTER_AREA)
        gt_small = resize_sky(gt, (ph, PANEL_WIDTH))
        axes[i, 0].imshow(small)
        axes[i, 0].set_title(f"{ds}: {rec['image_id']}"[:34], fontsize=6)
        for j, m in enumerate(methods, start=1):
            if (ds, m) not in cache:
                cache[(ds, m)] = read_rasters(
                    mask_files[ds, m], image_ids=list(pools[ds]["image_id"][: len(picks)])
                )
            pred = resize_sky(cache[(ds, m)][rec["image_id"]], (ph, PANEL_WIDTH))
            axes[i, j].imshow(overlay(small, pred, gt_small))
            acc = float(np.mean(cache[(ds, m)][rec["image_id"]] == gt))
            axes[i, j].set_title(f"({j}) {LABELS.get(m, m)} {acc:.3f}", fontsize=6)
    fig.suptitle("Figure 6.3: raw segmentations, green = correct, red = misclassified", fontsize=8)
    fig.tight_layout()
    with atomic_path(snakemake.output.figure) as tmp:
        fig.savefig(tmp, format="png", dpi=120)
    plt.close(fig)
    log.info("Figure 6.3: %d examples x %d methods", len(picks), len(methods))
