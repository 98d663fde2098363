# snakemake --workflow-profile profiles/paper_reference : the paper-scale reference pair
# (config/paper_reference.yaml), two scenes at the paper's geometry, rate and duration, one at a time.
configfile: config/paper_reference.yaml
replace-workflow-config: true
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# content-based code tracking via params "code" (see Snakefile); no mtime-based code trigger
rerun-triggers: [mtime, params, input, software-env]
keep-going: true
