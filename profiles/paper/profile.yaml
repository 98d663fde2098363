# snakemake --workflow-profile profiles/paper : the paper's scale (config/paper.yaml).
# Many hours per scene; run on a large machine or a cluster (see shared cluster notes).
configfile: config/paper.yaml
replace-workflow-config: true
cores: all
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# content-based code tracking via params "code" (see Snakefile); no mtime-based code trigger
rerun-triggers: [mtime, params, input, software-env]
keep-going: true
