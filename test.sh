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

# The report's browser test (tests/analysis/test_report_browser.py) opens report.html in headless Chromium:
# Debian's chromium is installed where it is missing and this runs as root with apt-get. A failed install
# never fails the run: the test then skips and says why.
ensure_chromium() {
    if [ -x /usr/bin/chromium ] || command -v chromium >/dev/null 2>&1 \
        || command -v chromium-browser >/dev/null 2>&1; then
        return 0
    fi
    if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null 2>&1; then
        return 0
    fi
    echo "test.sh: installing Debian's chromium for the report's browser test (apt-get)" >&2
    local install=(apt-get install -y -qq --no-install-recommends chromium)
    if ! { DEBIAN_FRONTEND=noninteractive "${install[@]}" >/dev/null 2>&1 \
        || { apt-get update -qq >/dev/null 2>&1 && DEBIAN_FRONTEND=noninteractive "${install[@]}" >/dev/null 2>&1; }; }; then
        echo "test.sh: chromium could not be installed; the browser test will skip" >&2
    fi
    return 0
}
ensure_chromium
exec .venv/bin/python -m pytest -n "${RINGSHEAR_TEST_WORKERS:-2}" --dist loadfile "$@"
