# ringshear: split-bottom ring shear cell over a grid of fill heights H x friction mu.
# Table of contents: config -> validation -> environment -> rules -> targets.
# The logic lives in the package workflow/lib/ringshear_workflow/ (tested in tests/workflow).
import os
import sys
from pathlib import Path

from snakemake.utils import min_version

min_version("9.0")

ROOT = Path(workflow.basedir)
sys.path[:0] = [str(ROOT), str(ROOT / "workflow" / "lib")]
import ringshear_workflow as rw  # noqa: E402


# The embedded default config, unless a run replaces it (--replace-workflow-config, as the profiles smoke,
# standard and paper do). Snakemake does not hand that flag on to the jobs it submits to a cluster, which
# parse this file again: without this switch a job on SLURM would merge config/config.yaml under the given
# config and run other scenes than the submitting process planned. The submitting process therefore leaves
# the choice in the environment, which the cluster jobs inherit.
REPLACE_CONFIG_ENV = "RINGSHEAR_REPLACE_WORKFLOW_CONFIG"
if workflow.config_settings.replace_workflow_config or os.environ.get(REPLACE_CONFIG_ENV) == "1":
    os.environ[REPLACE_CONFIG_ENV] = "1"
else:

    configfile: "config/config.yaml"


# closed schema + simcore's scene schema + cross-key checks; fills defaults
config.update(rw.validate_config(config, ROOT / "workflow" / "schemas" / "config.schema.yaml"))

# scripts run in a new process: let them import simcore, analysis and
# ringshear_workflow, and keep numba's on-disk cache inside the project
rw.set_job_environment(ROOT)

# Code tracking is by content (params "code" of each rule: rw.rule_code_hash of
# simcore/ or analysis/ plus the rule's script); the profiles drop Snakemake's own
# "code" trigger, which reruns on a mere touch of a script.


wildcard_constraints:
    run=rw.RUN_RE,
    ensemble=rw.ENSEMBLE_RE,
    group=rw.GROUP_RE,


include: "workflow/rules/local.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyse.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/accuracy.smk"


rule all:
    input:
        rw.targets(config),
    default_target: True


# `snakemake validate`: the config was validated above, at parse time (a bad one stops there)
rule validate:
    log:
        "logs/validate.log",
    run:
        message = f"config valid: {rw.describe_grid(config)}"
        Path(log[0]).write_text(message + "\n")
        print(message)


localrules:
    validate,
