# skyline: reproduction of Ahmad, "Machine Learning based Mountainous Skyline Detection
# and Visual Geo-Localization", as a workflow. `snakemake --cores 2` runs everything and
# writes results/report/index.html; see README.md.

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
include: "rules/report.smk"
include: "rules/collection.smk"


rule all:
    default_target: True
    input:
        "results/report/index.html",
        "results/report/report.md",
