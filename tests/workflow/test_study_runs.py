"""The accuracy-cost study in the workflow (rw.STUDY): study points, their scenes, and dry-run job counts.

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

from analysis.study.apply import APPLY, finish
from ringshear_workflow import STUDY as acc
import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, copy_project, job_counts, load_yaml, snakemake

pytestmark = pytest.mark.workflow

SMOKE = load_yaml(ROOT / "config" / "accuracy_smoke.yaml")
#: the smoke study with a one-knob rate point too (the scene tests below use it)
KNOBBED = copy.deepcopy(SMOKE)
KNOBBED["accuracy_cost"]["knobs"]["f_o"] = [2.0]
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


def test_points_seeds_and_sharing():
    cfg = validated(copy.deepcopy(KNOBBED))
    pts = acc.points(cfg)
    assert list(pts)[:2] == ["acc_ref", "acc_noise"]
    assert set(pts) == {"acc_ref", "acc_noise", "acc_dt10", "acc_fo2", "acc_kn50", "acc_win4", "acc_bin0.004",
                        "acc_rate1", "acc_rate2"}
    # every point runs the study's seeds; the noise floor the others, paired by position with the reference's
    assert acc.runs(cfg, "acc_dt10") == ["acc_dt10_s1", "acc_dt10_s2"]
    assert acc.runs(cfg, "acc_noise") == ["acc_noise_s3", "acc_noise_s4"]
    assert acc.split_run("acc_bin0.004_s2") == ("acc_bin0.004", 2)
    assert json.loads(acc.scene_json(cfg, "acc_dt10_s2", "shear"))["filling"]["seed"] == 2
    noise = acc.study_point(cfg, "acc_noise")
    assert noise.paired_with == "acc_ref" and [(r.seed, r.pair_seed) for r in noise.runs] == [(3, 1), (4, 2)]
    # the rate axis is paired with its slowest rate; the slowest is the axis's reference
    assert acc.paired_with(cfg, "acc_rate2") == "acc_rate1" and acc.paired_with(cfg, "acc_rate1") == ""
    # f_o changes the shear section only: the packing of the same seed is reused
    assert acc.packing_point(cfg, "acc_fo2_s2") == "acc_ref_s2" and acc.shear_point(cfg, "acc_fo2_s2") == "acc_fo2_s2"
    assert acc.packing_point(cfg, "acc_dt10_s1") == "acc_dt10_s1"
    assert acc.packing_point(cfg, "acc_rate2_s1") == "acc_dt10_s1"    # the rate base is the dt10 scene
    for p in ("acc_win4_s2", "acc_bin0.004_s2"):
        assert acc.shear_point(cfg, p) == "acc_ref_s2" and acc.packing_point(cfg, p) == "acc_ref_s2"


def test_knob_scenes():
    from simcore.scene import shortest_contact_time

    cfg = copy.deepcopy(KNOBBED)
    cfg["accuracy_cost"]["knobs"]["wedge_angle_deg"] = [15.0]
    cfg = validated(cfg)
    ref = acc.full_scene(cfg, "acc_ref_s1")
    tc = lambda s: shortest_contact_time(s)  # noqa: E731
    assert ref.numerics.dt <= tc(ref) / 12 * (1 + 1e-9)
    kn = acc.full_scene(cfg, "acc_kn50_s1")
    assert kn.material.k_n == 50.0 and kn.material.k_t == pytest.approx(ref.material.k_t / 2)
    assert kn.numerics.dt / tc(kn) == pytest.approx(ref.numerics.dt / tc(ref), rel=0.05)
    fo = acc.full_scene(cfg, "acc_fo2_s1")
    assert fo.shear.duration == pytest.approx(ref.shear.duration / 2) and fo.numerics.dt == ref.numerics.dt
    fs = acc.field_settings(cfg, "acc_fo2_s1")
    assert (fs["t_start"], fs["t_end"]) == (pytest.approx(0.03), pytest.approx(0.1))
    assert acc.field_settings(cfg, "acc_win4_s1")["t_end"] == pytest.approx(0.06 + 4 * 0.02)
    assert acc.field_settings(cfg, "acc_bin0.004_s1")["dr"] == 0.004
    w = acc.full_scene(cfg, "acc_wedge15_s1")
    cutoff = 2 * w.material.radius_max * (1 + max(w.numerics.skin, w.preparation.skin))
    assert w.geometry.R_i * math.sin(math.radians(7.5)) > cutoff and w.geometry.R_i >= ref.geometry.R_i
    # the prepare string carries the packing point's name; the shear string the point's own
    assert json.loads(acc.scene_json(cfg, "acc_fo2_s1", "prepare")) == \
        json.loads(acc.scene_json(cfg, "acc_ref_s1", "prepare"))
    assert json.loads(acc.scene_json(cfg, "acc_fo2_s1", "shear"))["name"] == "acc_fo2_s1"
    spec = acc.study_spec(cfg)
    win = next(r for r in spec["points"] if r["name"] == "acc_win4")["runs"][1]
    assert win["shear"] == "results/acc_ref_s2/shear.nc" and win["share"] == pytest.approx(0.14 / 0.2)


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
    assert acc.seeds(cfg) == (1, 2, 3) and len(acc.points(cfg)) == 19
    sims = {acc.shear_point(cfg, r) for r in acc.all_runs(cfg)}
    assert len(sims) == 3 * (1 + 5 + 5) + 3        # reference, 5 simulated knob points, 5 rates; noise floor
    # the rate axis shares one packing per seed; the paper's rate f_o = 0.01 s-1 is its reference
    assert {acc.packing_point(cfg, f"acc_rate{f}_s2") for f in (0.01, 0.02, 0.05, 0.1, 0.2)} == {"acc_rate0.01_s2"}
    assert acc.full_scene(cfg, "acc_rate0.01_s1").shear.duration == pytest.approx(40.0)


# ----------------------------------------------------------------------------- combinations

COMBOS = {
    "one": {"k_n": 50.0},
    "sim": {"dt_fraction": 10, "f_o": 2.0, "k_n": 50.0},
    "win": {"window_snapshots": 4, "f_o": 2.0},
    "ana": {"bin_size": 0.004, "window_snapshots": 4},
}


@pytest.fixture
def combo_cfg():
    cfg = copy.deepcopy(KNOBBED)
    cfg["accuracy_cost"]["combinations"] = copy.deepcopy(COMBOS)
    return validated(cfg)


def without_name(scene_text):
    out = json.loads(scene_text)
    out.pop("name")
    return out


def test_combination_names(combo_cfg):
    pts = acc.points(combo_cfg)
    assert list(pts)[-4:] == ["acc_comboone", "acc_combosim", "acc_combowin", "acc_comboana"]
    assert acc.paired_with(combo_cfg, "acc_combosim") == "acc_ref"
    assert pts["acc_combosim"].knob == "combination" and math.isnan(pts["acc_combosim"].value)
    # settings in the fixed ORDER, whatever the config order
    assert pts["acc_combosim"].settings == (("f_o", 2.0), ("k_n", 50.0), ("dt_fraction", 10.0))
    assert acc.describe_settings(pts["acc_combosim"].settings) == "fo2 kn50 dt10"
    import re
    for name in pts:
        assert re.fullmatch(acc.POINT_RE, name), name
        assert re.fullmatch(acc.STUDY_RUN_RE, name + "_s12"), name
    for bad in ("acc_combo", "acc_comboA", "acc_combo_x", "acc_x1"):
        assert not re.fullmatch(acc.POINT_RE, bad), bad
    assert not re.fullmatch(acc.STUDY_RUN_RE, "acc_ref")     # a run names its seed


def test_combination_is_the_knobs_one_after_the_other(combo_cfg):
    # one knob as a combination: the one-knob point's scene and analysis
    assert without_name(acc.scene_json(combo_cfg, "acc_comboone_s1", "shear")) == \
        without_name(acc.scene_json(combo_cfg, "acc_kn50_s1", "shear"))
    assert acc.field_settings(combo_cfg, "acc_comboone_s1") == acc.field_settings(combo_cfg, "acc_kn50_s1")
    # several: the per-knob functions applied in ORDER to the reference, then finish
    setup = acc.reference_setup(combo_cfg)
    for knob, v in (("f_o", 2.0), ("k_n", 50.0), ("dt_fraction", 10)):
        setup = APPLY[knob](setup, v)
    by_hand = rw.deep_merge(finish(setup, "acc_combosim_s1", analysis_only=False), {"filling": {"seed": 1}})
    assert acc.scene_partial(combo_cfg, "acc_combosim_s1") == by_hand
    # ... and each section is the one its knob's point has
    sim = json.loads(acc.scene_json(combo_cfg, "acc_combosim_s1", "shear"))
    assert sim["material"] == json.loads(acc.scene_json(combo_cfg, "acc_kn50_s1", "shear"))["material"]
    assert sim["shear"] == json.loads(acc.scene_json(combo_cfg, "acc_fo2_s1", "shear"))["shear"]
    from simcore.scene import shortest_contact_time

    s, d10 = acc.full_scene(combo_cfg, "acc_combosim_s1"), acc.full_scene(combo_cfg, "acc_dt10_s1")
    assert s.numerics.dt / shortest_contact_time(s) == pytest.approx(
        d10.numerics.dt / shortest_contact_time(d10), rel=0.05)
    assert acc.field_settings(combo_cfg, "acc_combosim_s1") == acc.field_settings(combo_cfg, "acc_fo2_s1")


def test_combination_with_a_shorter_window_cuts_its_run(combo_cfg):
    # f_o 2 halves the times: window [0.03, 0.03 + 4 x 0.01], the run ends there instead of at 0.1 s
    fs = acc.field_settings(combo_cfg, "acc_combowin_s1")
    assert (fs["t_start"], fs["t_end"]) == (pytest.approx(0.03), pytest.approx(0.07))
    win = acc.full_scene(combo_cfg, "acc_combowin_s1")
    assert win.shear.duration == pytest.approx(0.07) and acc.full_scene(combo_cfg, "acc_fo2_s1").shear.duration == 0.1
    assert acc.simulated_time(combo_cfg, "acc_combowin_s1") == pytest.approx(0.07)
    assert acc.shear_point(combo_cfg, "acc_combowin_s1") == "acc_combowin_s1"
    assert acc.packing_point(combo_cfg, "acc_combowin_s1") == "acc_ref_s1"    # duration is not a packing matter
    row = next(r for r in acc.study_spec(combo_cfg)["points"] if r["name"] == "acc_combowin")
    assert row["runs"][0]["share"] == 1.0 and row["settings"] == "win4 fo2"
    # analysis knobs only: stays analysis-only, on the reference's run, charged its share
    assert acc.shear_point(combo_cfg, "acc_comboana_s1") == "acc_ref_s1"
    fs = acc.field_settings(combo_cfg, "acc_comboana_s1")
    assert fs["dr"] == fs["dz"] == 0.004 and fs["t_end"] == pytest.approx(0.06 + 4 * 0.02)
    row = next(r for r in acc.study_spec(combo_cfg)["points"] if r["name"] == "acc_comboana")["runs"][0]
    assert row["shear"] == "results/acc_ref_s1/shear.nc" and row["share"] == pytest.approx(0.14 / 0.2)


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
    # per seed (2): packings of ref, noise, dt10 (shared by the rate axis, whose base is dt10), kn50;
    # shear runs of those and the two rates; 8 analysed points
    assert dry(project) == {"prepare": 8, "shear": 12, "fields": 16, "bands": 16, "accuracy_cost": 1}


def test_dry_run_combinations(project):
    cfg = copy.deepcopy(SMOKE)
    cfg["accuracy_cost"]["combinations"] = {"win": COMBOS["win"], "ana": COMBOS["ana"]}
    write_config(project, cfg)
    # + one shear run per seed (acc_combowin, from the reference packing); acc_comboana analyses the reference's
    assert dry(project) == {"prepare": 8, "shear": 14, "fields": 20, "bands": 20, "accuracy_cost": 1}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The smoke study "finished" once for the module: each test below only writes its config and dry-runs."""
    project = copy_project(tmp_path_factory.mktemp("finished") / "ringshear")
    write_config(project, SMOKE)
    cfg = validated(copy.deepcopy(SMOKE))
    files = list(acc.OUTPUTS.values())
    for r in acc.all_runs(cfg):
        files += [acc.path(r, "fields"), acc.path(r, "bands"), acc.path(acc.shear_point(cfg, r), "shear"),
                  acc.path(acc.packing_point(cfg, r), "prepare")]
    for f in set(files):
        (project / f).parent.mkdir(parents=True, exist_ok=True)
        (project / f).write_bytes(b"")
    snakemake(project, "--touch", "--forceall", *ARGS)
    assert dry(project) == {}
    return project


@pytest.mark.parametrize("knob, values, expected", [
    ("dt_fraction", [10, 8], {"prepare": 2, "shear": 2, "fields": 2, "bands": 2}),
    ("f_o", [2.0], {"shear": 2, "fields": 2, "bands": 2}),
    ("window_snapshots", [4, 5], {"fields": 2, "bands": 2}),
    ("bin_size", [0.004, 0.005], {"fields": 2, "bands": 2}),
    ("rate", [1.0, 2.0, 4.0], {"shear": 2, "fields": 2, "bands": 2}),
])
def test_one_more_value_adds_only_its_chain(finished, knob, values, expected):
    """Per seed (2 of them), only the new point's chain runs."""
    cfg = copy.deepcopy(SMOKE)
    if knob == "rate":
        cfg["accuracy_cost"]["rate"]["f_o"] = values
    else:
        cfg["accuracy_cost"]["knobs"][knob] = values
    write_config(finished, cfg)
    assert dry(finished) == {**expected, "accuracy_cost": 1}
