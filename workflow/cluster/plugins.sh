# Sourced by run.sh and test.sh (after workflow/venv.sh's ensure_venv): the SLURM executor plugins
# live apart from .venv's site-packages, in $CLUSTER_PLUGINS_DIR, on PYTHONPATH only where a
# command needs them.
#
# Why: Snakemake imports every installed module named snakemake_executor_plugin_* on each call
# (snakemake_interface_common.plugin_registry: pkgutil.iter_modules), and
# snakemake-executor-plugin-slurm 2.8.0 runs `scontrol show config` while it is imported (the
# help text of its status_command setting), which waits 10 s for a controller whenever SLURM's
# client tools are installed and none answers (any machine where CI's .ci/slurm-up.sh ran).
# Installed in .venv, that made every local `./run.sh` about 10 s slower.
CLUSTER_PLUGINS_DIR=.venv/cluster-plugins

# Remove the plugins from .venv's site-packages, where requirements.txt put them before
# requirements-cluster.txt existed (pip install -r does not uninstall what a file no longer lists).
drop_cluster_plugins_from_venv() {
    if compgen -G ".venv/lib/python3*/site-packages/snakemake_executor_plugin_slurm*" > /dev/null; then
        echo "moving the SLURM executor plugins out of .venv's site-packages (requirements-cluster.txt)" >&2
        .venv/bin/python -m pip uninstall --quiet --yes snakemake-executor-plugin-slurm \
            snakemake-executor-plugin-slurm-jobstep
    fi
}

# Install requirements-cluster.txt into $CLUSTER_PLUGINS_DIR when missing or changed. --no-deps:
# their dependencies (snakemake's interface packages, numpy, pandas, PyYAML, throttler) are pinned
# in requirements.txt and already in .venv.
ensure_cluster_plugins() {
    local stamp want
    stamp=$CLUSTER_PLUGINS_DIR/.requirements.sha256
    want=$(sha256sum requirements-cluster.txt | cut -d' ' -f1)
    if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
        return 0
    fi
    rm -rf "$CLUSTER_PLUGINS_DIR"
    .venv/bin/python -m pip install --quiet --no-deps --target "$CLUSTER_PLUGINS_DIR" -r requirements-cluster.txt
    echo "$want" > "$stamp"
}

# true when a snakemake command line needs the SLURM executor: RINGSHEAR_CLUSTER=1, or an argument
# naming slurm (--workflow-profile profiles/slurm, --executor slurm, a profile of your own called so)
wants_cluster_plugins() {
    local arg
    [ "${RINGSHEAR_CLUSTER:-0}" = 1 ] && return 0
    for arg in "$@"; do
        case "$arg" in *slurm*) return 0 ;; esac
    done
    return 1
}

# Put the plugins on PYTHONPATH (installed first if needed); submitted jobs inherit it
# (the plugin submits with sbatch --export=ALL) and find the jobstep plugin there.
use_cluster_plugins() {
    ensure_cluster_plugins
    export PYTHONPATH="$PWD/$CLUSTER_PLUGINS_DIR${PYTHONPATH:+:$PYTHONPATH}"
}
