"""The accuracy-cost study's workflow: study points, their scenes, and dry-run job counts.

The rerun tests "finish" the study without the engine (every file of the DAG
created empty, then `snakemake --touch --forceall` records params and code, as
tests/workflow/test_reruns.py does), then change one knob value and count the
jobs `snakemake -n accuracy_cost` would run.
"""
import copy
import json
import math

import pytest
import yaml

import accuracy_study as acc
import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, job_counts, load_yaml, snakemake

pytestmark = pytest.mark.workflow

SMOKE = load_yaml(ROOT / "config" / "accuracy_smoke.yaml")
ARGS = ("accuracy_cost", "--configfile", "config/test.yaml", "--replace-workflow-config", "--cores", "1")


def validated(cfg):
    full = rw.validate_config(cfg, SCHEMA)
    acc.validate(full)
    return full


def write_config(project, cfg):
    (project / "config" / "test.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))


def dry(project):
    return job_counts(snakemake(project, "-n", *ARGS))


# ----------------------------------------------------------------------------- points and scenes (no Snakemake)


def test_points_and_sharing():
    cfg = validated(copy.deepcopy(SMOKE))
    pts = acc.points(cfg)
    assert list(pts)[0] == "acc_ref"
    assert set(pts) == {"acc_ref", "acc_dt10", "acc_fo2", "acc_kn50", "acc_win4", "acc_bin0.004"}
    # f_o changes the shear section only: the reference packing is reused
    assert acc.packing_point(cfg, "acc_fo2") == "acc_ref" and acc.shear_point(cfg, "acc_fo2") == "acc_fo2"
    assert acc.packing_point(cfg, "acc_dt10") == "acc_dt10"
    for p in ("acc_win4", "acc_bin0.004"):
        assert acc.shear_point(cfg, p) == "acc_ref" and acc.packing_point(cfg, p) == "acc_ref"


def test_knob_scenes():
    from simcore.scene import shortest_contact_time

    cfg = copy.deepcopy(SMOKE)
    cfg["accuracy_cost"]["knobs"]["wedge_angle_deg"] = [15.0]
    cfg = validated(cfg)
    ref = acc.full_scene(cfg, "acc_ref")
    tc = lambda s: shortest_contact_time(s)  # noqa: E731
    assert ref.numerics.dt <= tc(ref) / 12 * (1 + 1e-9)
    kn = acc.full_scene(cfg, "acc_kn50")
    assert kn.material.k_n == 50.0 and kn.material.k_t == pytest.approx(ref.material.k_t / 2)
    assert kn.numerics.dt / tc(kn) == pytest.approx(ref.numerics.dt / tc(ref), rel=0.05)
    fo = acc.full_scene(cfg, "acc_fo2")
    assert fo.shear.duration == pytest.approx(ref.shear.duration / 2) and fo.numerics.dt == ref.numerics.dt
    fs = acc.field_settings(cfg, "acc_fo2")
    assert (fs["t_start"], fs["t_end"]) == (pytest.approx(0.03), pytest.approx(0.1))
    assert acc.field_settings(cfg, "acc_win4")["t_end"] == pytest.approx(0.06 + 4 * 0.02)
    assert acc.field_settings(cfg, "acc_bin0.004")["dr"] == 0.004
    w = acc.full_scene(cfg, "acc_wedge15")
    cutoff = 2 * w.material.radius_max * (1 + w.numerics.skin)
    assert w.geometry.R_i * math.sin(math.radians(7.5)) > cutoff and w.geometry.R_i >= ref.geometry.R_i
    # the prepare string carries the packing point's name; the shear string the point's own
    assert json.loads(acc.scene_json(cfg, "acc_fo2", "prepare")) == \
        json.loads(acc.scene_json(cfg, "acc_ref", "prepare"))
    assert json.loads(acc.scene_json(cfg, "acc_fo2", "shear"))["name"] == "acc_fo2"
    spec = acc.study_spec(cfg)
    win = next(r for r in spec["points"] if r["name"] == "acc_win4")
    assert win["shear"] == "results/accuracy/acc_ref/shear.nc" and win["share"] == pytest.approx(0.14 / 0.2)


def test_schema_closed_and_ranges():
    bad = copy.deepcopy(SMOKE)
    bad["accuracy_cost"]["knobs"]["dt"] = [10]
    with pytest.raises(rw.ConfigError, match="dt"):
        validated(bad)
    bad = copy.deepcopy(SMOKE)
    bad["accuracy_cost"]["knobs"]["dt_fraction"] = [0.5]
    with pytest.raises(rw.ConfigError, match="dt_fraction"):
        validated(bad)
    bad = copy.deepcopy(SMOKE)
    bad["accuracy_cost"]["knobs"]["window_snapshots"] = [50]   # window past the reference's duration
    with pytest.raises(rw.ConfigError, match="acc_win50"):
        validated(bad)


def test_full_study_config_loads():
    cfg = rw.deep_merge(load_yaml(ROOT / "config" / "config.yaml"), load_yaml(ROOT / "config" / "accuracy.yaml"))
    cfg = validated(cfg)
    assert len(acc.points(cfg)) == 18
    sims = {acc.shear_point(cfg, p) for p in acc.points(cfg)}
    assert len(sims) == 11


# ----------------------------------------------------------------------------- dry runs


def test_dry_run_job_counts(project):
    write_config(project, SMOKE)
    # 3 packings (ref, dt10, kn50), 4 shear runs (+ fo2), 6 analysed points
    assert dry(project) == {"acc_prepare": 3, "acc_shear": 4, "acc_fields": 6, "acc_bands": 6, "accuracy_cost": 1}


@pytest.fixture
def finished(project):
    write_config(project, SMOKE)
    cfg = validated(copy.deepcopy(SMOKE))
    files = list(acc.OUTPUTS.values())
    for p in acc.points(cfg):
        files += [acc.path(p, "fields"), acc.path(p, "bands"), acc.path(acc.shear_point(cfg, p), "shear"),
                  acc.path(acc.packing_point(cfg, p), "prepare")]
    for f in set(files):
        (project / f).parent.mkdir(parents=True, exist_ok=True)
        (project / f).write_bytes(b"")
    snakemake(project, "--touch", "--forceall", *ARGS)
    assert dry(project) == {}
    return project


@pytest.mark.parametrize("knob, values, expected", [
    ("dt_fraction", [10, 8], {"acc_prepare": 1, "acc_shear": 1, "acc_fields": 1, "acc_bands": 1}),
    ("f_o", [2.0, 4.0], {"acc_shear": 1, "acc_fields": 1, "acc_bands": 1}),
    ("window_snapshots", [4, 5], {"acc_fields": 1, "acc_bands": 1}),
    ("bin_size", [0.004, 0.005], {"acc_fields": 1, "acc_bands": 1}),
])
def test_one_more_value_adds_only_its_chain(finished, knob, values, expected):
    cfg = copy.deepcopy(SMOKE)
    cfg["accuracy_cost"]["knobs"][knob] = values
    write_config(finished, cfg)
    assert dry(finished) == {**expected, "accuracy_cost": 1}
