# Sourced by run.sh and test.sh: ensure_venv creates .venv from requirements.txt
# (Python >= 3.11; python3.11 preferred) when it is missing, and reinstalls the
# pinned requirements (and the project, editable) when requirements.txt or
# pyproject.toml changed since the last install.
ensure_venv() {
    local py stamp want
    stamp=.venv/.requirements.sha256
    want=$(cat requirements.txt pyproject.toml | sha256sum | cut -d' ' -f1)
    if [ -x .venv/bin/python ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
        return 0
    fi
    py=$(command -v python3.11 || command -v python3 || true)
    if [ -z "$py" ] || ! "$py" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
        echo "ringshear needs Python >= 3.11 (python3.11 or python3 on PATH)" >&2
        return 1
    fi
    if [ ! -x .venv/bin/python ]; then
        echo "creating .venv with $py" >&2
        if ! "$py" -m venv .venv; then
            # Debian's python without python3-venv: fall back to virtualenv from pip
            rm -rf .venv
            "$py" -m pip install --quiet virtualenv
            "$py" -m virtualenv --quiet .venv
        fi
    fi
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -r requirements.txt
    # the project itself (simcore, analysis, the `ringshear` command), editable
    .venv/bin/python -m pip install --quiet --no-deps -e .
    echo "$want" > "$stamp"
}
