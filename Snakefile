# ringshear: split-bottom ring shear cell over a grid of fill heights H x friction mu.
# Table of contents: config -> validation -> environment -> rules -> targets.
# The logic lives in the package workflow/lib/ringshear_workflow/ (tested in tests/workflow).
import sys
from pathlib import Path

from snakemake.utils import min_version

min_version("9.0")

ROOT = Path(workflow.basedir)
sys.path[:0] = [str(ROOT), str(ROOT / "workflow" / "lib")]
import ringshear_workflow as rw  # noqa: E402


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
    run:
        print(f"config valid: {rw.describe_grid(config)}")


localrules:
    validate,
