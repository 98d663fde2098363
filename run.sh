#!/usr/bin/env bash
# Run the ringshear workflow: ./run.sh [snakemake arguments]
# Creates .venv from requirements.txt when it is missing or requirements.txt changed,
# then runs snakemake (config/config.yaml with profiles/default unless told otherwise),
# e.g. ./run.sh --workflow-profile profiles/smoke, ./run.sh -n;
# ./run.sh rebuild-report reports/reproduction rebuilds a committed report from its data/ (no simulation).
# The SLURM executor plugins (requirements-cluster.txt) are installed and put on PYTHONPATH only
# for a cluster run (an argument naming slurm, e.g. --workflow-profile profiles/slurm, or
# RINGSHEAR_CLUSTER=1): imported, they cost 10 s per call wherever SLURM's tools are installed
# and no controller answers (workflow/cluster/plugins.sh).
set -euo pipefail
cd "$(dirname "$0")"
source workflow/venv.sh
source workflow/cluster/plugins.sh
ensure_venv
drop_cluster_plugins_from_venv
if [ "${1:-}" = "rebuild-report" ]; then
    # ./run.sh rebuild-report reports/reproduction: a committed report rebuilt from its data/, no Snakemake
    shift
    exec .venv/bin/python -m ringshear_workflow rebuild-report "$@"
fi
if wants_cluster_plugins "$@"; then
    use_cluster_plugins
fi
exec .venv/bin/snakemake "$@"
