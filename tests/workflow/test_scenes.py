"""Per-scene scenes as canonical JSON params: what each job depends on, and nothing more."""
import json

import pytest

import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, load_yaml


@pytest.fixture
def cfg():
    return rw.validate_config(load_yaml(ROOT / "config" / "smoke.yaml"), SCHEMA)


def test_scene_json_is_canonical_and_named(cfg):
    for name, (h, mu, seed) in rw.grid(cfg).items():
        text = rw.scene_json(cfg, name, "shear")
        data = json.loads(text)
        assert text == json.dumps(data, sort_keys=True, separators=(",", ":"))
        assert data["name"] == name
        assert data["filling"]["fill_height"] == h and data["material"]["mu"] == mu
        assert data["filling"]["seed"] == seed


def test_prepare_scene_leaves_out_shear(cfg):
    name = rw.scene_names(cfg)[0]
    assert "shear" not in json.loads(rw.scene_json(cfg, name, "prepare"))
    cfg["scene_overrides"] = {name: {"shear": {"duration": 0.5}}}
    cfg2 = rw.validate_config(cfg, SCHEMA)
    assert rw.scene_json(cfg2, name, "prepare") == rw.scene_json(rw.validate_config(load_yaml(
        ROOT / "config" / "smoke.yaml"), SCHEMA), name, "prepare")


def test_override_changes_only_its_scene(cfg):
    before = {n: rw.scene_json(cfg, n, "shear") for n in rw.scene_names(cfg)}
    target = rw.scene_names(cfg)[1]
    cfg["scene_overrides"] = {target: {"material": {"k_n": 120.0}}}
    cfg = rw.validate_config(cfg, SCHEMA)
    after = {n: rw.scene_json(cfg, n, "shear") for n in rw.scene_names(cfg)}
    assert [n for n in before if before[n] != after[n]] == [target]


def test_threads_are_not_part_of_the_scene_param(cfg):
    name = rw.scene_names(cfg)[0]
    text = rw.scene_json(cfg, name, "shear")
    assert rw.job_scene(text, 3).numerics.threads == 3
    cfg["threads"]["simulation"] = 7
    assert rw.scene_json(cfg, name, "shear") == text


@pytest.mark.parametrize("config_name", ["config.yaml", "standard.yaml", "smoke.yaml", "paper.yaml"])
def test_shipped_configs_are_valid(config_name):
    cfg = rw.validate_config(load_yaml(ROOT / "config" / config_name), SCHEMA)
    for name in rw.scene_names(cfg):
        rw.full_scene(cfg, name)


def test_paper_config_is_the_paper_scale():
    cfg = rw.validate_config(load_yaml(ROOT / "config" / "paper.yaml"), SCHEMA)
    scenes = [rw.full_scene(cfg, n) for n in rw.scene_names(cfg)]
    for s in scenes:
        assert s.geometry.wedge_angle_deg == 90.0
        assert (s.geometry.R_i, s.geometry.R_s, s.geometry.R_o) == (0.0147, 0.085, 0.110)
        assert s.shear.f_o == 0.01 and s.shear.duration >= 50.0 and s.numerics.dt == 5.0e-6
    assert sorted(cfg["grid"]["mu"]) == [0.0, 0.4]
