# Shared by every stage: config validation, the data sets, the paths that join stages,
# and the report registries. Nothing here reads a name another rule file defines.

import os
import re
from pathlib import Path

from skyline.config import dataset_name_problems, validate_config
from skyline.data import dataset_problems
from skyline.errors import ConfigError

# Validate before any job runs; the message names the key (skyline.config).
try:
    validate_config(config, workflow.source_path("../config.schema.yaml"))
except ConfigError as _exc:
    raise WorkflowError(str(_exc)) from None

# A key naming a data set the config does not define, a required real data set absent at the
# dry run, a split larger than the images its folder holds (counted by listing, no decoding):
# each named here, before any job, not as a missing input of some rule later.
_problems = dataset_name_problems(config) + dataset_problems(config["datasets"])
if _problems:
    raise WorkflowError("invalid configuration:\n  " + "\n  ".join(_problems))


wildcard_constraints:
    dataset="[A-Za-z0-9][A-Za-z0-9_.-]*",


ENV = "../envs/skyline.yaml"

# Data sets that can be built on this machine: optional real sets whose folder is
# absent are left out (and listed in the report as missing).
DATASETS = {}
MISSING_DATASETS = {}
for _d in config["datasets"]:
    if _d["kind"] != "synthetic" and not os.path.isdir(_d["path"]):
        MISSING_DATASETS[_d["name"]] = f"folder {_d['path']} is absent"
    else:
        DATASETS[_d["name"]] = _d

# Each stage appends the tables and figures the report shows, and its run-time tables
# (results/benchmarks/tables/: wall-clock seconds differ run to run, so they are kept
# out of the byte-identical results and shown in results/benchmarks/report/speed.md),
# as its rules' own outputs (`rules.NAME.output.KEY`), never as retyped paths.
REPORT_TABLES = []
REPORT_FIGURES = []
REPORT_SPEED = []


SYNTHETIC = [n for n, d in DATASETS.items() if d["kind"] == "synthetic"]
REAL = [n for n, d in DATASETS.items() if d["kind"] != "synthetic"]


def _alternation(names):
    # A regex that matches none of the names when the list is empty.
    return "|".join(re.escape(n) for n in names) if names else "(?!x)x"


def repo_path(path):
    """A path from the config, relative to the working directory, or else to the
    repository (so committed files such as data/dem/ are found when the workflow runs
    with --directory elsewhere)."""
    if os.path.isabs(path) or os.path.exists(path):
        return path
    candidate = os.path.join(workflow.basedir, path)
    return candidate if os.path.exists(candidate) else path


def manifest_path(dataset):
    return f"results/data/{dataset}/manifest.parquet"


def as_list(value):
    """A config value that may be one name or a list of names, as a list."""
    return list(value) if isinstance(value, (list, tuple)) else [value]


def have(*names):
    """The subset of data set ``names`` that is available."""
    return [n for n in names if n in DATASETS]


# The patch classifiers of thesis 3.4.1 (rules/dcsi.smk) that later stages read: the
# thesis's models trained on `dcsi.train_dataset`, or variants on another training set.
PATCH_MODEL_EXT = {"svm": "npz", "cnn": "pt"}


def patch_model_path(kind, trainset=None):
    """``results/models/svm_patches.npz`` (the thesis's model) or, for another training
    set, ``results/models/svm_patches_on_basalt+alps.npz``."""
    suffix = "" if trainset in (None, config["dcsi"]["train_dataset"]) else f"_on_{trainset}"
    return f"results/models/{kind}_patches{suffix}.{PATCH_MODEL_EXT[kind]}"


def patch_models(trainset=None):
    """Kind -> model file of the patch classifiers trained on ``trainset``."""
    return {kind: patch_model_path(kind, trainset) for kind in PATCH_MODEL_EXT}


def str_outputs(*files):
    """Rule outputs (``rules.NAME.output.KEY``, or lists of them) as plain path strings,
    without their flags (``report()``), for the registries above."""
    out = []
    for f in files:
        out.extend(str(x) for x in (f if isinstance(f, (list, tuple)) else [f]))
    return out


# --- the helpers of each stage: functions of the config, the data sets and their
# arguments only (the linter keeps functions out of the rule files; a stage passes
# its own settings in, so nothing here reads a name a rule file defines).

# rules/data.smk


def _synth_with_resolved_paths(synth):
    import copy

    synth = copy.deepcopy(synth or {})
    for preset in synth.get("presets", {}).values():
        terrain = preset.get("terrain", {})
        if "path" in terrain:
            terrain["path"] = repo_path(terrain["path"])
    return synth


SYNTH = _synth_with_resolved_paths(config.get("synth"))


def synth_inputs(wildcards):
    """Files a synthetic data set is rendered from (the DEM tiles of its preset)."""
    preset = SYNTH.get("presets", {}).get(DATASETS[wildcards.dataset]["preset"], {})
    path = preset.get("terrain", {}).get("path")
    return [path] if path else []


def synth_params(wildcards):
    """Only what the data set's rendering depends on: its preset and the image size (so
    editing one preset re-renders only the data sets that use it)."""
    name = DATASETS[wildcards.dataset]["preset"]
    return {"height": SYNTH.get("height", 519), "width": SYNTH.get("width", 1388),
            "presets": {name: SYNTH.get("presets", {}).get(name, {})}}


def dataset_inputs(wildcards):
    """Files a manifest depends on: the real data set's folder contents (so an edited
    ground truth rebuilds it); synthetic sets depend only on their parameters."""
    d = DATASETS[wildcards.dataset]
    if d["kind"] == "synthetic":
        return []
    return sorted(str(p) for p in Path(d["path"]).rglob("*") if p.is_file())


# rules/dcsi.smk


def dcsi_train_inputs(trainset):
    """Manifests and key points of the data sets of a training set ("basalt+alps")."""
    names = trainset.split("+")
    return dict(manifest=[manifest_path(ds) for ds in names],
                keypoints=[f"results/samples/{ds}/keypoints.parquet" for ds in names])


def dcsi_train_params(kind):
    """The parameters of the patch classifier ``kind`` (``svm`` / ``cnn``, thesis 3.4.1)."""
    return dict(kind=kind, model=kind, normalization=config["patches"]["normalization"], svm=config["svm"],
                cnn=config["cnn"], seed=config["seed"])


def dcsi_table_keys(datasets, rows):
    """(data set, method) of every cell of a table whose rows map label -> method."""
    return [(ds, m) for ds in datasets for m in rows.values()]


# rules/verify.smk


def verify_common_params(verify, seed):
    """The parameters every verifier rule shares, from the `verify` config section."""
    return dict(good_error_px=verify["good_error_px"], priors=verify["priors"],
                covariance=verify["covariance"], seed=seed)


# rules/context.smk


def context_params():
    """The detection parameters of the context method from the config, keyed as the
    context card keys them (skyline.detection.CONTEXT_PARAMETERS: the one table of their
    config keys, card keys and DetectParams fields)."""
    from skyline.detection import context_config

    return context_config(config["context"])


# rules/segment.smk


def seg_settings(seg, method):
    """The `segment` config section ``seg``'s settings of a method (the FCN variants share
    `segment.fcn`)."""
    return seg["fcn"] if method.startswith("fcn") else seg[method]


# rules/geoloc.smk


def geoloc_solutions(dataset, scores):
    """The PSO solutions of a data set, one file per fitness score."""
    return [f"results/geoloc/{dataset}/{score}.parquet" for score in scores]


def geoloc_score_input(model):
    """An input function: the DCSI rasters of the patch classifier ``model`` for the
    thesis's fitness; the oracle band needs only the manifest."""

    def inputs(wc):
        if wc.score.startswith("dcsi"):
            return {"rasters": f"results/dcsi/{wc.dataset}/{model}.parquet"}
        return {}

    return inputs
