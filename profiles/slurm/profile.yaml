# snakemake --workflow-profile profiles/slurm [--configfile config/paper.yaml --replace-workflow-config]
# Every prepare/shear/fields job is one SLURM job (snakemake-executor-plugin-slurm, pinned in
# requirements-cluster.txt); bands, ensemble, scaling, figures and report run on the submitting node
# (workflow/rules/local.smk). See docs/cluster.md.
executor: slurm
jobs: 100                 # jobs queued or running at once
local-cores: 1            # cores of the submitting node for the local rules
latency-wait: 60          # shared file systems show a job's outputs with a delay
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
keep-going: true
# content-based code tracking via params "code" (see Snakefile); no mtime-based code trigger
rerun-triggers: [mtime, params, input, software-env]
# A shear job stopped at its time limit (or by scancel / preemption) leaves
# results/{scene}/shear.nc.part and results/checkpoints/{scene}/<hash>/checkpoint.npz;
# the resubmitted job resumes from them. Scenes longer than 3 x the max runtime per job
# need more (docs/cluster.md, rw.job_attempts).
retries: 2
# Job status from squeue, not sacct: sacct needs accounting (slurmdbd), which not every
# cluster (and not the CI's single-node SLURM) has; without it the plugin's default
# hangs forever. Keep MinJobAge of slurm.conf >= 3 x slurm-init-seconds-before-status-checks.
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 20
seconds-between-status-checks: 20
# Per-rule resources of prepare and shear (cpus_per_task, mem_mb, runtime) are derived
# from the scene in workflow/rules/simulate.smk; fields gets Snakemake's default mem_mb
# (2 x its input, 1-8 GB) and the runtime below.
# No default-resources here on purpose: partition and account are yours, given on the
# command line (--default-resources slurm_partition=compute slurm_account=myproject) or
# in a profile of your own (--profile ~/.config/snakemake/mycluster, docs/cluster.md);
# a default-resources key in this workflow profile would override that profile.
set-resources:
  fields:
    runtime: 60
