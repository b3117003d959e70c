# Picked up automatically by `snakemake` in this folder (workflow-specific profile).
cores: 2
printshellcmds: true
keep-going: false
rerun-incomplete: true
rerun-triggers: [mtime, params, input, software-env, code]
show-failed-logs: true
