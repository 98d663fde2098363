# snakemake --workflow-profile profiles/smoke : the tiny config/smoke.yaml, whole DAG.
configfile: config/smoke.yaml
replace-workflow-config: true
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# content-based code tracking via params "code" (see Snakefile); no mtime-based code trigger
rerun-triggers: [mtime, params, input, software-env]
