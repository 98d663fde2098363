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

from ringshear_workflow import study as acc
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
    cutoff = 2 * w.material.radius_max * (1 + max(w.numerics.skin, w.preparation.skin))
    assert w.geometry.R_i * math.sin(math.radians(7.5)) > cutoff and w.geometry.R_i >= ref.geometry.R_i
    # the prepare string carries the packing point's name; the shear string the point's own
    assert json.loads(acc.scene_json(cfg, "acc_fo2", "prepare")) == \
        json.loads(acc.scene_json(cfg, "acc_ref", "prepare"))
    assert json.loads(acc.scene_json(cfg, "acc_fo2", "shear"))["name"] == "acc_fo2"
    spec = acc.study_spec(cfg)
    win = next(r for r in spec["points"] if r["name"] == "acc_win4")
    assert win["shear"] == "results/acc_ref/shear.nc" and win["share"] == pytest.approx(0.14 / 0.2)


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
    combos = cfg["accuracy_cost"]["combinations"]
    assert len(acc.points(cfg)) == 18 + len(combos)
    sims = {acc.shear_point(cfg, p) for p in acc.points(cfg)}
    assert len(sims) == 11 + len(combos)    # every committed combination changes the scene
    # combinations share a packing where their prepare sections agree (same dt, wedge, k_n)
    assert {acc.packing_point(cfg, p) for p in ("acc_combowedge", "acc_comboshort", "acc_combofast")} == \
        {"acc_combowedge"}
    assert acc.packing_point(cfg, "acc_combosoft") == "acc_combosoft"      # k_n 50: its own packing


# ----------------------------------------------------------------------------- combinations

COMBOS = {
    "one": {"k_n": 50.0},
    "sim": {"dt_fraction": 10, "f_o": 2.0, "k_n": 50.0},
    "win": {"window_snapshots": 4, "f_o": 2.0},
    "ana": {"bin_size": 0.004, "window_snapshots": 4},
}


@pytest.fixture
def combo_cfg():
    cfg = copy.deepcopy(SMOKE)
    cfg["accuracy_cost"]["combinations"] = copy.deepcopy(COMBOS)
    return validated(cfg)


def without_name(scene_text):
    out = json.loads(scene_text)
    out.pop("name")
    return out


def test_combination_names(combo_cfg):
    pts = acc.points(combo_cfg)
    assert list(pts)[-4:] == ["acc_comboone", "acc_combosim", "acc_combowin", "acc_comboana"]
    assert pts["acc_combosim"].knob == "combination" and math.isnan(pts["acc_combosim"].value)
    # settings in the fixed ORDER, whatever the config order
    assert pts["acc_combosim"].settings == (("f_o", 2.0), ("k_n", 50.0), ("dt_fraction", 10.0))
    assert acc.describe_settings(pts["acc_combosim"].settings) == "fo2 kn50 dt10"
    import re
    for name in pts:
        assert re.fullmatch(acc.POINT_RE, name), name
    for bad in ("acc_combo", "acc_comboA", "acc_combo_x", "acc_x1"):
        assert not re.fullmatch(acc.POINT_RE, bad), bad


def test_combination_is_the_knobs_one_after_the_other(combo_cfg):
    # one knob as a combination: the one-knob point's scene and analysis
    assert without_name(acc.scene_json(combo_cfg, "acc_comboone", "shear")) == \
        without_name(acc.scene_json(combo_cfg, "acc_kn50", "shear"))
    assert acc.field_settings(combo_cfg, "acc_comboone") == acc.field_settings(combo_cfg, "acc_kn50")
    # several: the per-knob functions applied in ORDER to the reference, then finish
    setup = acc.reference_setup(combo_cfg)
    for knob, v in (("f_o", 2.0), ("k_n", 50.0), ("dt_fraction", 10)):
        setup = acc.APPLY[knob](setup, v)
    by_hand = acc.finish(setup, "acc_combosim", analysis_only=False)
    assert acc.scene_partial(combo_cfg, "acc_combosim") == by_hand
    # ... and each section is the one its knob's point has
    sim = json.loads(acc.scene_json(combo_cfg, "acc_combosim", "shear"))
    assert sim["material"] == json.loads(acc.scene_json(combo_cfg, "acc_kn50", "shear"))["material"]
    assert sim["shear"] == json.loads(acc.scene_json(combo_cfg, "acc_fo2", "shear"))["shear"]
    from simcore.scene import shortest_contact_time

    s, d10 = acc.full_scene(combo_cfg, "acc_combosim"), acc.full_scene(combo_cfg, "acc_dt10")
    assert s.numerics.dt / shortest_contact_time(s) == pytest.approx(
        d10.numerics.dt / shortest_contact_time(d10), rel=0.05)
    assert acc.field_settings(combo_cfg, "acc_combosim") == acc.field_settings(combo_cfg, "acc_fo2")


def test_combination_with_a_shorter_window_cuts_its_run(combo_cfg):
    # f_o 2 halves the times: window [0.03, 0.03 + 4 x 0.01], the run ends there instead of at 0.1 s
    fs = acc.field_settings(combo_cfg, "acc_combowin")
    assert (fs["t_start"], fs["t_end"]) == (pytest.approx(0.03), pytest.approx(0.07))
    win = acc.full_scene(combo_cfg, "acc_combowin")
    assert win.shear.duration == pytest.approx(0.07) and acc.full_scene(combo_cfg, "acc_fo2").shear.duration == 0.1
    assert acc.simulated_time(combo_cfg, "acc_combowin") == pytest.approx(0.07)
    assert acc.shear_point(combo_cfg, "acc_combowin") == "acc_combowin"
    assert acc.packing_point(combo_cfg, "acc_combowin") == "acc_ref"    # duration is not a packing matter
    row = next(r for r in acc.study_spec(combo_cfg)["points"] if r["name"] == "acc_combowin")
    assert row["share"] == 1.0 and row["settings"] == "win4 fo2"
    # analysis knobs only: stays analysis-only, on the reference's run, charged its share
    assert acc.shear_point(combo_cfg, "acc_comboana") == "acc_ref"
    fs = acc.field_settings(combo_cfg, "acc_comboana")
    assert fs["dr"] == fs["dz"] == 0.004 and fs["t_end"] == pytest.approx(0.06 + 4 * 0.02)
    row = next(r for r in acc.study_spec(combo_cfg)["points"] if r["name"] == "acc_comboana")
    assert row["shear"] == "results/acc_ref/shear.nc" and row["share"] == pytest.approx(0.14 / 0.2)


@pytest.mark.parametrize("combos, match", [
    ({"Bad-1": {"k_n": 50.0}}, "combinations"),
    ({"x": {"dt": 10}}, "combinations.x"),
    ({"x": {"dt_fraction": 0.5}}, "dt_fraction"),
    ({"x": {"window_snapshots": 2.5}}, "window_snapshots"),
    ({"x": {}}, "combinations.x"),
    ({"x": {"f_o": 2.0, "window_snapshots": 50}}, "acc_combox"),      # window past the run's end
    ({"x": {"window_snapshots": 50, "bin_size": 0.004}}, "acc_combox"),
])
def test_combination_errors_name_the_key(combos, match):
    cfg = copy.deepcopy(SMOKE)
    cfg["accuracy_cost"]["combinations"] = combos
    with pytest.raises(rw.ConfigError, match=match):
        validated(cfg)


# ----------------------------------------------------------------------------- dry runs


def test_dry_run_job_counts(project):
    write_config(project, SMOKE)
    # 3 packings (ref, dt10, kn50), 4 shear runs (+ fo2), 6 analysed points
    assert dry(project) == {"prepare": 3, "shear": 4, "fields": 6, "bands": 6, "accuracy_cost": 1}


def test_dry_run_combinations(project):
    cfg = copy.deepcopy(SMOKE)
    cfg["accuracy_cost"]["combinations"] = {"win": COMBOS["win"], "ana": COMBOS["ana"]}
    write_config(project, cfg)
    # + one shear run (acc_combowin, from the reference packing); acc_comboana analyses the reference's run
    assert dry(project) == {"prepare": 3, "shear": 5, "fields": 8, "bands": 8, "accuracy_cost": 1}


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
    ("dt_fraction", [10, 8], {"prepare": 1, "shear": 1, "fields": 1, "bands": 1}),
    ("f_o", [2.0, 4.0], {"shear": 1, "fields": 1, "bands": 1}),
    ("window_snapshots", [4, 5], {"fields": 1, "bands": 1}),
    ("bin_size", [0.004, 0.005], {"fields": 1, "bands": 1}),
])
def test_one_more_value_adds_only_its_chain(finished, knob, values, expected):
    cfg = copy.deepcopy(SMOKE)
    cfg["accuracy_cost"]["knobs"][knob] = values
    write_config(finished, cfg)
    assert dry(finished) == {**expected, "accuracy_cost": 1}
