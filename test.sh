#!/usr/bin/env bash
# Run every test: ./test.sh [pytest arguments]
# Creates .venv from requirements.txt when it is missing or requirements.txt changed,
# then runs pytest: the unit tests and the smoke workflow end to end, on
# $RINGSHEAR_TEST_WORKERS worker processes (default 2, one per core; 0: one process),
# each test file on one worker (pytest-xdist --dist loadfile).
set -euo pipefail
cd "$(dirname "$0")"
source workflow/venv.sh
ensure_venv
exec .venv/bin/python -m pytest -n "${RINGSHEAR_TEST_WORKERS:-2}" --dist loadfile "$@"
