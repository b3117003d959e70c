"""Rule `dcsi_figures`: Figure 3.9 (test images, DCSIs, mDCSIs, detected skylines) and
Figure 4.2 (test images, SVM-DCSIs, CNN-DCSIs), on a few test images of each data set,
drawn by :mod:`skyline.experiments.report.dcsi`."""

# first: a job's imports run without the garbage collector (skyline.experiments.workflow)
from skyline.experiments.workflow import script_logging

import matplotlib

matplotlib.use("Agg")

from skyline.data.image import load_image, to_rgb8
from skyline.data.io import read_manifest, read_paths, read_rasters, write_figure
from skyline.experiments.report import dcsi as report_dcsi

with script_logging(snakemake) as log:
    p = snakemake.params
    examples = []
    for i, ds in enumerate(p.datasets):
        man = read_manifest(snakemake.input.manifests[i])
        test = man[man["split"] == "test"]
        if test.empty:
            continue
        ids = test["image_id"].iloc[report_dcsi.evenly_spaced(len(test), p.n_images)].tolist()
        svm = read_rasters(snakemake.input.svm[i], ids)
        cnn = read_rasters(snakemake.input.cnn[i], ids)
        paths = read_paths(snakemake.input.svm_paths[i]).set_index("image_id")
        path_of = dict(zip(test["image_id"], test["path"]))
        examples += [
            dict(
                dataset=ds,
                image_id=k,
                rgb=to_rgb8(load_image(path_of[k])),
                svm=svm[k],
                cnn=cnn[k],
                rows=paths.loc[k, "rows"],
            )
            for k in ids
        ]
    if not examples:
        raise ValueError("no test images to draw")
    write_figure(
        report_dcsi.figure_3_9(examples, p.dcsi["m"], p.dcsi["c"]), snakemake.output.fig_3_9
    )
    write_figure(report_dcsi.figure_4_2(examples), snakemake.output.fig_4_2)
    log.info("drew %d images", len(examples))
