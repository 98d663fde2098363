"""Selective reruns: `snakemake -n` job counts after one change to a finished workflow.

A "finished" workflow is made without running the engine: every output of the
whole DAG (run_until: report) is created empty, then `snakemake --touch --forceall` marks
them complete in DAG order and records each job's params and code in
.snakemake/metadata (checked on snakemake 9.27: --touch writes the same record
as a real run). A change is then judged by the params/input/mtime triggers exactly as after a
real run. The runs use the project's profiles/default, as a user's would (it
drops Snakemake's mtime-based "code" trigger; code is tracked by content).
"""
import copy
import shutil

import pytest
import yaml

import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, copy_project, job_counts, load_yaml, snakemake

pytestmark = pytest.mark.workflow

SMOKE = load_yaml(ROOT / "config" / "smoke.yaml")
# the smoke grid: one block of every (H, mu) with seed 1, one block with seed 2 at one (H, mu)
BASE, EXTRA = SMOKE["grid"]
N_H, N_MU = len(BASE["fill_height"]), len(BASE["mu"])
N_ENS = N_H * N_MU  # ensembles (H, mu)
N = N_ENS + 1  # scenes: one seed each, and the extra seed
CONFIG_ARGS = ("--configfile", "config/test.yaml", "--replace-workflow-config", "--cores", "1")


def write_config(project, cfg):
    (project / "config" / "test.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))


def dry(project):
    return job_counts(snakemake(project, "-n", *CONFIG_ARGS))


def chain(n_scenes, n_ensembles, n_groups, sims=True, prepare=True):
    """Expected job counts of n_scenes rerun scenes feeding n_ensembles ensembles in n_groups scaling groups."""
    out = {}
    if sims and n_scenes:
        if prepare:
            out["prepare"] = n_scenes
        out["shear"] = n_scenes
    if n_scenes:
        out |= {"fields": n_scenes, "bands": n_scenes}
    out |= {"ensemble": n_ensembles, "scaling": n_groups, "figures": 1, "report": 1, "all": 1}
    return out


@pytest.fixture(scope="module")
def finished_once(tmp_path_factory):
    """One finished project per module (marking the whole DAG complete takes ~10 s); each test gets a copy."""
    project = copy_project(tmp_path_factory.mktemp("finished") / "ringshear")
    cfg = copy.deepcopy(SMOKE)
    cfg["run_until"] = "report"
    write_config(project, cfg)
    full = rw.validate_config(cfg, SCHEMA)
    for target in rw.targets(full):
        path = project / target
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"")
    snakemake(project, "--touch", "--forceall", *CONFIG_ARGS)
    assert dry(project) == {}
    return project, cfg


@pytest.fixture
def finished(finished_once, tmp_path):
    """A copy of the finished project (files with their times, and Snakemake's metadata) to change."""
    source, cfg = finished_once
    project = tmp_path / "ringshear"
    shutil.copytree(source, project, symlinks=True)
    return project, copy.deepcopy(cfg)


def test_full_dag_job_counts(project):
    cfg = copy.deepcopy(SMOKE)
    cfg["run_until"] = "report"
    write_config(project, cfg)
    assert dry(project) == chain(N, N_ENS, N_MU)
    cfg["run_until"] = "shear"
    write_config(project, cfg)
    assert dry(project) == {"prepare": N, "shear": N, "all": 1}


def test_touch_without_change_reruns_nothing(finished):
    project, _ = finished
    for pattern in ("simcore/*", "analysis/*", "workflow/**/*", "config/*", "Snakefile"):
        for path in project.glob(pattern):
            if path.is_file():
                path.touch()
    assert dry(project) == {}


def test_shear_value_of_one_scene_reruns_its_chain_but_not_its_packing(finished):
    project, cfg = finished
    name = rw.scene_name(BASE["fill_height"][0], BASE["mu"][-1], 1)
    cfg["scene_overrides"] = {name: {"shear": {"duration": 0.3}}}
    write_config(project, cfg)
    assert dry(project) == chain(1, 1, 1, prepare=False)


def test_material_value_of_one_scene_reruns_its_whole_chain(finished):
    project, cfg = finished
    name = rw.scene_name(BASE["fill_height"][-1], BASE["mu"][0], 1)
    cfg["scene_overrides"] = {name: {"material": {"k_n": 120.0}}}
    write_config(project, cfg)
    assert dry(project) == chain(1, 1, 1)


def test_ensemble_override_reruns_every_seed_of_it(finished):
    project, cfg = finished
    ensemble = rw.ensemble_name(EXTRA["fill_height"][0], EXTRA["mu"][0])  # the one with two seeds
    cfg["scene_overrides"] = {ensemble: {"shear": {"duration": 0.3}}}
    write_config(project, cfg)
    assert dry(project) == chain(2, 1, 1, prepare=False)


def test_added_seed_runs_its_chain_and_the_aggregates_it_feeds(finished):
    project, cfg = finished
    cfg["grid"][1]["seeds"] = EXTRA["seeds"] + [3]
    write_config(project, cfg)
    assert dry(project) == chain(1, 1, 1)


def test_removed_seed_reruns_only_the_aggregates(finished):
    project, cfg = finished
    cfg["grid"] = [BASE]
    write_config(project, cfg)
    assert dry(project) == chain(0, 1, 1)


def test_scene_default_reruns_every_chain(finished):
    project, cfg = finished
    cfg["scene_defaults"]["preparation"]["max_time"] = 0.4
    write_config(project, cfg)
    assert dry(project) == chain(N, N_ENS, N_MU)


def test_new_fill_height_runs_only_the_new_chains(finished):
    project, cfg = finished
    cfg["grid"][0]["fill_height"] = BASE["fill_height"] + [0.011]
    write_config(project, cfg)
    assert dry(project) == chain(N_MU, N_MU, N_MU)  # one new scene per mu; every group gains a member


def test_new_mu_runs_only_the_new_chains(finished):
    project, cfg = finished
    cfg["grid"][0]["mu"] = BASE["mu"] + [0.2]
    write_config(project, cfg)
    assert dry(project) == chain(N_H, N_H, 1)  # N_H new scenes, one new group


def test_analysis_setting_reruns_analysis_only(finished):
    project, cfg = finished
    cfg["analysis"]["dr"] = 0.004
    write_config(project, cfg)
    assert dry(project) == chain(N, N_ENS, N_MU, sims=False)


def test_band_setting_reruns_fits_only(finished):
    project, cfg = finished
    cfg["analysis"]["bands"] = {"flat_threshold": 0.2}
    write_config(project, cfg)
    expected = chain(N, N_ENS, N_MU, sims=False)
    del expected["fields"]
    assert dry(project) == expected


def test_scaling_setting_reruns_scaling_and_report(finished):
    project, cfg = finished
    cfg["analysis"]["scaling"] = {"max_H_over_R_s": 0.5}
    write_config(project, cfg)
    assert dry(project) == {"scaling": N_MU, "figures": 1, "report": 1, "all": 1}


def test_threads_rerun_nothing(finished):
    project, cfg = finished
    cfg["threads"] = {"simulation": 2, "analysis": 2}
    write_config(project, cfg)
    assert dry(project) == {}


def test_simcore_docstring_and_comment_edits_rerun_nothing(finished):
    project, _ = finished
    path = project / "simcore" / "kernels" / "forces.py"
    text = path.read_text()
    old = '"""One contact between i and a partner'
    assert old in text
    path.write_text(text.replace(old, '"""One contact (a docstring edit) between i and a partner') + "\n# a comment\n")
    schema = project / "simcore" / "scene.schema.yaml"
    schema.write_text(schema.read_text() + "\n# a comment\n")
    assert dry(project) == {}


def test_one_token_of_a_kernel_reruns_simulations(finished):
    project, _ = finished
    path = project / "simcore" / "kernels" / "forces.py"
    text = path.read_text()
    assert text.count("def _contact(dx, dy, dz, ai, aj,") == 1
    path.write_text(text.replace("def _contact(dx, dy, dz, ai, aj,", "def _contact(dx, dy, dz, ai, a_j,"))
    assert dry(project) == chain(N, N_ENS, N_MU)


def test_simcore_schema_edit_reruns_simulations(finished):
    project, _ = finished
    path = project / "simcore" / "scene.schema.yaml"
    text = path.read_text()
    assert text.count("default: 2000.0") == 1
    path.write_text(text.replace("default: 2000.0", "default: 2001.0"))
    assert dry(project) == chain(N, N_ENS, N_MU)


def test_script_edit_reruns_its_rule_and_touch_does_not(finished):
    project, _ = finished
    path = project / "workflow" / "scripts" / "bands.py"
    path.touch()
    assert dry(project) == {}
    path.write_text(path.read_text() + "\n# a comment\n")
    assert dry(project) == {}
    path.write_text(path.read_text() + "\nEDITED = 1\n")
    expected = chain(N, N_ENS, N_MU, sims=False)
    del expected["fields"]
    assert dry(project) == expected


def test_analysis_edit_reruns_analysis_only(finished):
    project, _ = finished
    path = project / "analysis" / "cg.py"  # imported by every analysis stage
    path.write_text(path.read_text() + "\nEDITED = 1\n")
    assert dry(project) == chain(N, N_ENS, N_MU, sims=False)


def test_edit_of_a_module_no_rule_imports_reruns_nothing(finished):
    project, _ = finished
    (project / "analysis" / "new_module.py").write_text("X = 1\n")
    path = project / "analysis" / "study" / "render.py"  # only the accuracy study's collecting rule imports it
    path.write_text(path.read_text() + "\nEDITED = 1\n")
    assert dry(project) == {}
