# Shared helpers of every stage: config validation, the data sets, report registries.

import os
from pathlib import Path

from skyline.config import validate_config
from skyline.errors import ConfigError

# Validate before any job runs; the message names the key (skyline.config).
try:
    validate_config(config, workflow.source_path("../config.schema.yaml"))
except ConfigError as _exc:
    raise WorkflowError(str(_exc)) from None


wildcard_constraints:
    dataset="[A-Za-z0-9][A-Za-z0-9_.-]*",


ENV = "../envs/skyline.yaml"

# Data sets that can be built on this machine: optional real sets whose folder is
# absent are left out (and listed in the report as missing).
DATASETS = {}
MISSING_DATASETS = {}
for _d in config["datasets"]:
    if _d["kind"] != "synthetic" and _d.get("optional", False) and not os.path.exists(_d["path"]):
        MISSING_DATASETS[_d["name"]] = f"folder {_d['path']} is absent"
    else:
        DATASETS[_d["name"]] = _d

# Each stage appends the tables and figures the report shows.
REPORT_TABLES = []
REPORT_FIGURES = []


def manifest_path(dataset):
    return f"results/data/{dataset}/manifest.parquet"


def dataset_inputs(wildcards):
    """Files a manifest depends on: the real data set's folder contents (so an edited
    ground truth rebuilds it); synthetic sets depend only on their parameters."""
    d = DATASETS[wildcards.dataset]
    if d["kind"] == "synthetic":
        return []
    return sorted(str(p) for p in Path(d["path"]).rglob("*") if p.is_file())


def have(*names):
    """The subset of data set ``names`` that is available."""
    return [n for n in names if n in DATASETS]
