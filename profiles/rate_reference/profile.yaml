# snakemake --workflow-profile profiles/rate_reference : the rate knob at the campaign's reference height
# (config/rate_reference.yaml over config/reproduction.yaml), 6 scenes in their own working directory
# results/rate_reference/ (the scene names carry no f_o: the campaign's results/ are not touched).
configfile: [config/reproduction.yaml, config/rate_reference.yaml]
replace-workflow-config: true
directory: results/rate_reference
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# content-based code tracking via params "code" (see Snakefile); no mtime-based code trigger
rerun-triggers: [mtime, params, input, software-env]
keep-going: true
