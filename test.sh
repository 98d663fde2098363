#!/usr/bin/env bash
# Run every test: ./test.sh [pytest arguments]
# Creates .venv from requirements.txt when it is missing or requirements.txt changed,
# then runs pytest: the unit tests and the smoke workflow end to end, on
# $RINGSHEAR_TEST_WORKERS worker processes (default 2, one per core; 0: one process),
# each test file on one worker (pytest-xdist --dist loadfile).
# The SLURM executor plugins (requirements-cluster.txt) are installed into .venv/cluster-plugins,
# not on the tests' PYTHONPATH: only the cluster test's snakemake gets them
# (RINGSHEAR_CLUSTER_PLUGINS, workflow/cluster/plugins.sh).
set -euo pipefail
cd "$(dirname "$0")"
source workflow/venv.sh
source workflow/cluster/plugins.sh
ensure_venv
drop_cluster_plugins_from_venv
ensure_cluster_plugins
export RINGSHEAR_CLUSTER_PLUGINS="$PWD/$CLUSTER_PLUGINS_DIR"
exec .venv/bin/python -m pytest -n "${RINGSHEAR_TEST_WORKERS:-2}" --dist loadfile "$@"
