# Loaded automatically by `snakemake` in this folder (disable: --workflow-profile none).
# Runs config/config.yaml (the Snakefile's configfile) on 2 cores.
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# content-based code tracking via params "code" (see Snakefile); no mtime-based code trigger
rerun-triggers: [mtime, params, input, software-env]
