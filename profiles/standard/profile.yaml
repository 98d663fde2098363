# snakemake --workflow-profile profiles/standard : config/standard.yaml (the former default), whole DAG.
configfile: config/standard.yaml
replace-workflow-config: true
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# content-based code tracking via params "code" (see Snakefile); no mtime-based code trigger
rerun-triggers: [mtime, params, input, software-env]
