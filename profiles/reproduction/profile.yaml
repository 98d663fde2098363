# snakemake --workflow-profile profiles/reproduction : the reproduction campaign (config/reproduction.yaml),
# 36 scenes, about 75 min on 2 cores; committed in reports/reproduction/.
configfile: config/reproduction.yaml
replace-workflow-config: true
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# content-based code tracking via params "code" (see Snakefile); no mtime-based code trigger
rerun-triggers: [mtime, params, input, software-env]
keep-going: true
