#!/usr/bin/env bash
# Run the ringshear workflow: ./run.sh [snakemake arguments]
# Creates .venv from requirements.txt when it is missing or requirements.txt changed,
# then runs snakemake (config/config.yaml with profiles/default unless told otherwise),
# e.g. ./run.sh --workflow-profile profiles/smoke, ./run.sh -n
set -euo pipefail
cd "$(dirname "$0")"
source workflow/venv.sh
ensure_venv
exec .venv/bin/snakemake "$@"
