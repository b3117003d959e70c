# skyline: reproduction of Ahmad, "Machine Learning based Mountainous Skyline Detection
# and Visual Geo-Localization", as a workflow. `snakemake --cores 2` runs everything and
# writes results/report/index.html; see README.md.

# Snakemake's own imports made most of this process's objects, which live as long as it does:
# frozen, the garbage collector no longer walks them again and again while the rules are
# read and the DAG is built (a dry run of the tiny test config: 1.7 -> 1.4 CPU s).
import gc as _gc

_gc.freeze()

# A YAML syntax error in the workflow's config is reported with its file and line
# (Snakemake's own message names neither). Files given with --configfile are parsed by
# Snakemake before this line; `skyline datasets --config FILE` locates their errors.
import os as _os

from skyline.config import read_yaml as _read_yaml
from skyline.errors import ConfigError as _ConfigError

if _os.path.exists("config.yaml"):
    try:
        _read_yaml("config.yaml")
    except _ConfigError as _exc:
        raise WorkflowError(str(_exc)) from None


configfile: "config.yaml"


include: "rules/common.smk"
include: "rules/data.smk"
include: "rules/synth.smk"
include: "rules/edges.smk"
include: "rules/dcsi.smk"
include: "rules/fusion.smk"
include: "rules/verify.smk"
include: "rules/context.smk"
include: "rules/segment.smk"
include: "rules/geoloc.smk"
include: "rules/locate.smk"
include: "rules/report.smk"
include: "rules/collection.smk"


rule all:
    default_target: True
    input:
        "results/report/index.html",
        "results/report/report.md",
