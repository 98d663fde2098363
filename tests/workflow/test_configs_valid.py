"""Every config under config/ and every workflow profile under profiles/ is valid, and a broken one is refused.

* ``config/*.yaml``: each file alone, by the workflow's own validator (``python -m ringshear_workflow validate``,
  i.e. ``ringshear_workflow.__main__.check_file``: the closed schema, the partial scenes, every assembled scene);
  an overlay, a file without ``grid`` that is meant to be merged over config/config.yaml (config/accuracy.yaml:
  ``snakemake --configfile config/accuracy.yaml``), by ``validate_config`` on the merge that snakemake makes.
* ``profiles/*/``: one ``profile.yaml``, a YAML mapping whose every key is exactly a long option of snakemake
  (with the executor plugins of $RINGSHEAR_CLUSTER_PLUGINS, which the slurm profile needs), read by snakemake's
  own argument parser as a run reads it (values of the wrong type or choice are refused there); a
  ``configfile`` it names exists and validates: alone with ``replace-workflow-config``, else merged over
  config/config.yaml as snakemake merges it.

Both lists are globbed, so a new file is checked without editing this test.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.utils import update_config

import ringshear_workflow as rw
from conftest import ROOT, load_yaml
from ringshear_workflow.__main__ import check_file

CONFIGS = sorted((ROOT / "config").glob("*.yaml"))
PROFILES = sorted(p for p in (ROOT / "profiles").iterdir() if p.is_dir())
#: where ./test.sh installs requirements-cluster.txt (workflow/cluster/plugins.sh: CLUSTER_PLUGINS_DIR)
CLUSTER_PLUGINS = Path(os.environ.get("RINGSHEAR_CLUSTER_PLUGINS", ROOT / ".venv" / "cluster-plugins"))
#: the file names snakemake takes as a profile (snakemake.cli.get_profile_dir)
PROFILE_FILE_RE = re.compile(r"(profile|config)(\.v\d+\+)?\.yaml")
#: snakemake's own executors; any other needs its plugin
BUILTIN_EXECUTORS = ("local", "dryrun", "touch")

# Run in a new process (the executor plugins must be importable before snakemake's parser is built): for each
# profile file, snakemake's own parser reads it as a run does; prints {file: {error, configfile, options}}.
_READ_PROFILES = r"""
import contextlib, io, json, sys
from snakemake.cli import get_argument_parser
out = {}
for path in sys.argv[1:]:
    err = io.StringIO()
    parser = get_argument_parser(profiles=[path])
    options = sorted(o for o in parser._option_string_actions if o.startswith("--"))
    try:
        with contextlib.redirect_stderr(err):
            args = parser.parse_args([])
    except SystemExit as exc:
        errors = [line for line in err.getvalue().splitlines() if "error:" in line]
        out[path] = {"error": "\n".join(errors) or f"exit {exc.code}: {err.getvalue()[-2000:]}", "configfile": [],
                     "replace": False, "options": options}
        continue
    configfiles = args.configfile or []
    out[path] = {"error": "", "configfile": [str(c) for c in configfiles],
                 "replace": bool(args.replace_workflow_config), "options": options}
print(json.dumps(out))
"""


def _executor(profile_file: Path) -> str:
    data = yaml.safe_load(profile_file.read_text())
    return data.get("executor", "local") if isinstance(data, dict) else "local"


def read_profiles(files: list[Path]) -> dict[str, dict]:
    """snakemake's reading of each profile file (one process for all), in the project root as a run is. The
    executor plugins go on its PYTHONPATH only where a profile names a plugin's executor: importing the SLURM
    one costs 10 s wherever SLURM's tools are installed and no controller answers (workflow/cluster/plugins.sh)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if CLUSTER_PLUGINS.is_dir() and any(_executor(f) not in BUILTIN_EXECUTORS for f in files):
        env["PYTHONPATH"] = str(CLUSTER_PLUGINS)
    proc = subprocess.run([sys.executable, "-c", _READ_PROFILES, *map(str, files)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def merged_problem(path: Path) -> str:
    """'' if the config file merged over config/config.yaml (as snakemake merges a --configfile over the
    Snakefile's configfile) is valid, else the validator's message (naming each key)."""
    merged = load_yaml(ROOT / "config" / "config.yaml")
    update_config(merged, load_yaml(path))
    try:
        rw.validate_config(merged)
    except rw.ConfigError as exc:
        return f"{path} over config/config.yaml: invalid\n{exc}"
    return ""


def config_problem(path: Path) -> str:
    """'' if the workflow's validator accepts the config file (alone; an overlay without grid merged over
    config/config.yaml), else its message (naming each key)."""
    data = yaml.safe_load(path.read_text())
    if isinstance(data, dict) and data and "grid" not in data:
        return merged_problem(path)
    ok, message = check_file(path)
    return "" if ok else message


def profile_problems(profile_file: Path, reading: dict) -> list[str]:
    """What is wrong with one profile file, given snakemake's reading of it (read_profiles)."""
    data = yaml.safe_load(profile_file.read_text())
    if not isinstance(data, dict) or not data:
        return [f"{profile_file}: not a YAML mapping of snakemake options ({type(data).__name__})"]
    problems = [f"{profile_file}: {key!r}: not a snakemake option (no --{key}); allowed: the long options of "
                "`snakemake --help`" for key in data if f"--{key}" not in reading["options"]]
    if reading["error"]:
        problems.append(f"{profile_file}: snakemake refuses it: {reading['error']}")
    for name in reading["configfile"]:
        path = Path(name) if Path(name).is_absolute() else ROOT / name
        if not path.is_file():
            problems.append(f"{profile_file}: configfile {name}: not found")
        elif reading["replace"]:  # alone: check_file, never the overlay rule (its grid must be there)
            ok, message = check_file(path)
            if not ok:
                problems.append(f"{profile_file}: configfile {name}: {message}")
        elif problem := merged_problem(path):  # merged over the Snakefile's config/config.yaml
            problems.append(f"{profile_file}: configfile {name}: {problem}")
    return problems


@pytest.fixture(scope="module")
def readings() -> dict[str, dict]:
    return read_profiles([p / "profile.yaml" for p in PROFILES if (p / "profile.yaml").is_file()])


def test_the_globs_find_the_configs_and_profiles():
    assert ROOT / "config" / "config.yaml" in CONFIGS and ROOT / "config" / "smoke.yaml" in CONFIGS
    assert {"default", "smoke", "slurm"} <= {p.name for p in PROFILES}


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_config_is_valid(path):
    problem = config_problem(path)
    assert not problem, problem


@pytest.mark.parametrize("profile_dir", PROFILES, ids=lambda p: p.name)
def test_profile_is_read_by_snakemake_and_names_a_valid_config(profile_dir, readings):
    files = sorted(f.name for f in profile_dir.iterdir() if PROFILE_FILE_RE.fullmatch(f.name))
    assert files == ["profile.yaml"], f"{profile_dir}: profile files {files}; allowed: one profile.yaml"
    profile_file = profile_dir / "profile.yaml"
    executor = _executor(profile_file)
    if executor not in BUILTIN_EXECUTORS and not CLUSTER_PLUGINS.is_dir():
        pytest.skip(f"executor {executor}: no executor plugins in {CLUSTER_PLUGINS} (./test.sh installs them)")
    problems = profile_problems(profile_file, readings[str(profile_file)])
    assert not problems, "\n".join(problems)


def test_a_broken_config_is_refused_naming_the_key(tmp_path):
    cfg = load_yaml(ROOT / "config" / "smoke.yaml")
    cfg["analysis"]["t_stopp"] = 0.2  # a typo of t_end
    bad = tmp_path / "typo.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    assert "t_stopp" in config_problem(bad)
    cfg["analysis"].pop("t_stopp")
    cfg["grid"][0]["mu"] = [-0.1]
    bad.write_text(yaml.safe_dump(cfg))
    assert "grid.0.mu.0 = -0.1" in config_problem(bad)
    bad.write_text("analysis: {t_stopp: 1.0}\n")  # no grid: an overlay, checked merged over config/config.yaml
    assert "over config/config.yaml: invalid" in config_problem(bad) and "t_stopp" in config_problem(bad)


def test_a_broken_profile_is_refused_naming_the_key_and_the_config(tmp_path):
    cfg = load_yaml(ROOT / "config" / "smoke.yaml")
    cfg["analysis"]["t_stopp"] = 0.2
    (tmp_path / "typo.yaml").write_text(yaml.safe_dump(cfg))
    profiles = {
        "typo": "corse: 2\nprintshellcmds: true\n",  # a misspelt option
        "abbreviated": "latency: 5\n",  # snakemake's parser takes it for --latency-wait (an abbreviation)
        "wrong_choice": "rerun-triggers: [mtime, parameters]\n",
        "bad_config": f"configfile: {tmp_path / 'typo.yaml'}\nreplace-workflow-config: true\n",
        "missing_config": "configfile: config/no-such-config.yaml\nreplace-workflow-config: true\n",
        "merged_config": f"configfile: {tmp_path / 'typo.yaml'}\n",
    }
    files = []
    for name, text in profiles.items():
        (tmp_path / name).mkdir()
        files.append(tmp_path / name / "profile.yaml")
        files[-1].write_text(text)
    readings = read_profiles(files)
    found = {f.parent.name: "\n".join(profile_problems(f, readings[str(f)])) for f in files}
    assert "'corse': not a snakemake option" in found["typo"] and "printshellcmds" not in found["typo"]
    assert "'latency': not a snakemake option" in found["abbreviated"] and "refuses" not in found["abbreviated"]
    assert "snakemake refuses it" in found["wrong_choice"] and "parameters" in found["wrong_choice"]
    assert "t_stopp" in found["bad_config"]
    assert "config/no-such-config.yaml: not found" in found["missing_config"]
    assert "over config/config.yaml: invalid" in found["merged_config"] and "t_stopp" in found["merged_config"]
