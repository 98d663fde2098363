"""The study's planner (analysis.study.planner) in the workflow's terms (rw.STUDY) on hand-made models with
known answers."""
import copy
import json
import math
import os

import pytest
import yaml

import ringshear_workflow as rw
from analysis.study import planner as P
from analysis.study.models import fit_model, fit_noise
from ringshear_workflow import STUDY as acc
from conftest import ROOT, SCHEMA, load_yaml

SMOKE = load_yaml(ROOT / "config" / "accuracy_smoke.yaml")
QUANTITIES = {"R_c": {"units": "m", "tolerance_key": "tol_R_c", "relative": False, "reference_value": 0.04,
                      "reference_sd": 0.001, "symbol": "R_c"},
              "mu_eff": {"units": "1", "tolerance_key": "tol_mu_eff", "relative": True, "reference_value": 0.4,
                         "reference_sd": 0.01, "symbol": "μ_eff"},
              "I_band": {"units": "1", "tolerance_key": "", "relative": False, "reference_value": 0.01,
                         "reference_sd": 0.001, "symbol": "I"}}


@pytest.fixture(scope="module")
def study_cfg():
    full = rw.validate_config(copy.deepcopy(SMOKE), SCHEMA)
    acc.validate(full)
    return full


@pytest.fixture(scope="module")
def models(study_cfg):
    ref = acc.reference_settings(study_cfg)
    x_ref = 1 / ref["dt_fraction"]
    # R_c deviation 0.2 m x (dt/t_c)^2 - ...: +0.8 mm at t_c/10 against t_c/12; mu_eff untouched by dt
    dt = {"R_c": fit_model("power", [0.1, 1 / 11], [0.2 * (0.01 - x_ref ** 2), 0.2 * (1 / 121 - x_ref ** 2)],
                           [1e-5, 1e-5], x_ref).to_dict(),
          "mu_eff": fit_model("power", [0.1], [0.0], [1e-3], x_ref).to_dict(),
          "I_band": fit_model("power", [0.1], [0.0], [1e-3], x_ref).to_dict()}
    # the rate moves mu_eff linearly in I: +0.04 at I = 0.02 against I = 0.01 (f_o 1 -> 2 s-1, I ~ f_o)
    rate = {"R_c": fit_model("linear", [0.02], [0.0], [1e-5], 0.01).to_dict(),
            "mu_eff": fit_model("linear", [0.02], [0.04], [1e-4], 0.01).to_dict(),
            "I_band": fit_model("linear", [0.02], [0.01], [1e-4], 0.01).to_dict()}
    window = {q: fit_noise([4, ref["window_snapshots"]], [2.0, 1.0], ref["window_snapshots"]).to_dict()
              for q in QUANTITIES}
    jobs = {"prepare": {"a": 3.0, "b": 0.0}, "shear": {"a": 2.0, "b": 1e-6, "c": 0.0}, "fields": {"a": 2.0, "b": 0.0},
            "bands": {"a": 1.0, "b": 0.0}}
    return {"reference": {"settings": ref, "dt": acc.full_scene(study_cfg, "acc_ref_s1").numerics.dt,
                          "dt_over_tc": x_ref, "n_particles": 500.0, "wedge_particles": {"30.0": 500.0}},
            "quantities": QUANTITIES, "bias": {"dt_fraction": dt, "rate": rate}, "noise": {"window_snapshots": window},
            "values": {"dt_fraction": [10.0]},
            "rate_inertial": {"f_o_slow": 1.0, "I_slow": 0.01, "b": 1.0, "f_o_values": [1.0, 2.0]},
            "cost": {"jobs": jobs, "wall_per_cpu": 1.0, "settle_time": 0.3}}


def test_parse_tolerance_and_budget():
    assert P.parse_tolerance("R_c=1mm", QUANTITIES) == ("R_c", pytest.approx(0.001))
    assert P.parse_tolerance("mu_eff=5%", QUANTITIES) == ("mu_eff", pytest.approx(0.02))
    assert P.parse_duration("30min") == 1800.0 and P.parse_duration("2h") == 7200.0 and P.parse_duration("90") == 90
    for bad, match in (("R_c", "QUANTITY=VALUE"), ("x=1", "allowed: R_c, mu_eff"), ("I_band=1", "allowed"),
                       ("R_c=0mm", "> 0"), ("mu_eff=1mm", "dimensionless")):
        with pytest.raises(P.PlanError, match=match):
            P.parse_tolerance(bad, QUANTITIES)
    with pytest.raises(P.PlanError, match="--budget"):
        P.parse_duration("soon")


def test_schedule_wall_known():
    # two chains of (1, 4) on 2 cores run side by side: 5 s; three chains: the third waits for a core
    assert P.schedule_wall([[1.0, 4.0]] * 2, 2) == pytest.approx(5.0)
    assert P.schedule_wall([[1.0, 4.0]] * 3, 2) == pytest.approx(9.0)
    assert P.schedule_wall([[1.0, 4.0]] * 3, 2, wall_per_cpu=2.0) == pytest.approx(18.0)


def test_cost_and_prediction(models, study_cfg):
    pred = P.Predictor(models, acc.reference_setup(study_cfg), seeds=3)
    ref = dict(models["reference"]["settings"])
    jobs = pred.job_cpu(ref)
    steps = 500.0 * models["reference"]["settings"]["t_start"] + 500.0 * 7 * 0.02   # N x window end ...
    assert jobs["shear"] == pytest.approx(2.0 + 1e-6 * steps / models["reference"]["dt"], rel=1e-6)
    # half the rate: twice the shearing time at the same strain
    slow = pred.job_cpu({**ref, "f_o": 0.5})
    assert slow["shear"] - 2.0 == pytest.approx(2 * (jobs["shear"] - 2.0))
    # at the reference every bias is 0 and the SE is the seed scatter / sqrt(3)
    (b, se) = pred.predict({**ref, "f_o": 1.0})["R_c"]
    assert b == 0.0 and se == pytest.approx(0.001 / math.sqrt(3))
    b, _ = pred.predict({**ref, "f_o": 2.0})["mu_eff"]
    assert b == pytest.approx(0.04)
    _, se4 = pred.predict({**ref, "f_o": 1.0, "window_snapshots": 4.0})["R_c"]
    assert se4 == pytest.approx(se * math.sqrt(7 / 4))


def test_plan_picks_cheapest_and_refuses(models, study_cfg):
    loose = P.make_plan(acc, models, study_cfg, {"R_c": 0.002, "mu_eff": 0.06})
    assert loose.feasible and loose.settings["f_o"] == 2.0 and loose.settings["dt_fraction"] == 10.0
    tight = P.make_plan(acc, models, study_cfg, {"R_c": 0.002, "mu_eff": 0.03})
    assert tight.feasible and tight.settings["f_o"] == 1.0 and tight.wall >= loose.wall
    none = P.make_plan(acc, models, study_cfg, {"R_c": 0.0001})
    assert not none.feasible and none.binding == "R_c" and "R_c" in none.message
    budget = P.make_plan(acc, models, study_cfg, {"R_c": 0.002}, budget=1.0)
    assert not budget.feasible and "budget" in budget.message


def test_planned_config_runs_the_planned_scene(models, study_cfg, tmp_path):
    settings = {**acc.reference_settings(study_cfg), "dt_fraction": 10.0, "f_o": 2.0, "window_snapshots": 4.0}
    cfg = P.planned_config(acc, study_cfg, settings, seeds=3)
    path = tmp_path / "planned.yaml"
    path.write_text(yaml.safe_dump(cfg))
    full = rw.validate_config(yaml.safe_load(path.read_text()), SCHEMA)
    assert full["grid"]["seeds"] == [1, 2, 3] and full["run_until"] == "ensemble"
    scene = rw.full_scene(full, "H0.005_mu0.4_s2")
    # the study's own point with the same knobs: the same physics
    combo = copy.deepcopy(SMOKE)
    combo["accuracy_cost"]["combinations"] = {"p": {"dt_fraction": 10, "f_o": 2.0, "window_snapshots": 4}}
    combo = rw.validate_config(combo, SCHEMA)
    point = acc.full_scene(combo, "acc_combop_s2")
    assert scene.shear == point.shear and scene.numerics.dt == point.numerics.dt
    assert scene.material == point.material and scene.geometry == point.geometry
    assert (full["analysis"]["t_start"], full["analysis"]["t_end"]) == tuple(
        acc.field_settings(combo, "acc_combop_s2")[k] for k in ("t_start", "t_end"))


def test_cost_ratio_budget(models, study_cfg):
    pred = P.Predictor(models, acc.reference_setup(study_cfg), seeds=3)
    ref_cpu = pred.cpu_per_seed(dict(pred.ref_settings))
    ok = P.make_plan(acc, models, study_cfg, {"R_c": 0.002, "mu_eff": 0.06}, max_cost_ratio=1.0)
    assert ok.feasible and ok.cpu_per_seed <= ref_cpu
    refused = P.make_plan(acc, models, study_cfg, {"R_c": 0.002, "mu_eff": 0.06}, max_cost_ratio=0.01)
    assert not refused.feasible and "budget" in refused.message


def test_knob_biases_do_not_cancel(models, study_cfg):
    """Knobs measured one at a time: the tolerance check uses the sum of |bias|, the signed sum is beside it."""
    opposite = copy.deepcopy(models)
    opposite["bias"]["rate"]["R_c"] = fit_model("linear", [0.02], [-0.0008], [1e-5], 0.01).to_dict()
    pred = P.Predictor(opposite, acc.reference_setup(study_cfg), seeds=3)
    s = {**opposite["reference"]["settings"], "dt_fraction": 10.0, "f_o": 2.0}
    dt_bias = 0.2 * (0.01 - (1 / 12) ** 2)
    assert pred.predict(s)["R_c"][0] == pytest.approx(abs(dt_bias) + 0.0008, rel=1e-3)
    assert pred.predict_signed(s)["R_c"][0] == pytest.approx(dt_bias - 0.0008, rel=1e-3)


def test_a_campaign_config_covers_its_grid_and_costs_each_scene_by_its_particles(models, study_cfg):
    settings = {**acc.reference_settings(study_cfg), "dt_fraction": 10.0}
    cfg = rw.validate_config(P.planned_config(acc, study_cfg, settings, seeds=2, fill_heights=[0.004, 0.008],
                                              mus=[0.0, 0.4]), SCHEMA)
    assert cfg["run_until"] == "report" and cfg["grid"]["fill_height"] == [0.004, 0.008]
    pred = P.Predictor(models, acc.reference_setup(study_cfg), seeds=2)
    cost = P.campaign_cost(acc, pred, settings, cfg)
    assert sorted(cost.scenes) == sorted(rw.scene_names(cfg)) and len(cost.scenes) == 8
    n_low, jobs_low = cost.scenes["H0.004_mu0.4_s1"]
    n_high, jobs_high = cost.scenes["H0.008_mu0.4_s1"]
    assert n_high > 1.8 * n_low                       # twice the height, about twice the particles
    # shear = fixed cost + b x particle-steps: its variable part scales with the particle count
    assert (jobs_high["shear"] - 2.0) / (jobs_low["shear"] - 2.0) == pytest.approx(n_high / n_low)
    assert cost.cpu == pytest.approx(sum(sum(j.values()) for _, j in cost.scenes.values()))
    # 8 chains on 2 cores: at least half the CPU time, at most all of it, plus the fixed overheads
    assert cost.cpu / 2 - 1e-9 <= cost.wall - P.WORKFLOW_OVERHEAD_S - P.CAMPAIGN_TAIL_S <= cost.cpu + 1e-9


def test_the_recorded_command_holds_no_absolute_path():
    argv = ["--tolerance", "R_c=2mm", "-o", "/repo/reports/accuracy/planned/loose.yaml", "--models=/repo/m.json",
            "--study-config", "/elsewhere/x.yaml", "--fix", "f_o=0.1", "-o", "rel/x.yaml",
            "--fill-heights", "0.01,0.02"]
    assert P.recorded_command(argv, cwd="/repo") == (
        "python -m ringshear_workflow plan --tolerance R_c=2mm -o reports/accuracy/planned/loose.yaml "
        "--models=m.json --study-config ../elsewhere/x.yaml --fix f_o=0.1 -o rel/x.yaml --fill-heights 0.01,0.02")
    assert P.relative_path("/repo", "/repo") == "." and P.relative_path("R_c=1mm", "/repo") == "R_c=1mm"


def test_a_written_plan_records_its_command_relative_to_the_working_directory(models, tmp_path, monkeypatch):
    """Given absolute paths (as a shell's $PWD/... gives them), the plan's header, its prediction's command and
    its models path name them relative to the working directory."""
    tmp_path = tmp_path.resolve()                    # as the working directory names it
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "models.json").write_text(json.dumps(models))
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "planned" / "loose.yaml"
    out.parent.mkdir()
    argv = ["--tolerance", "R_c=2mm", "--tolerance", "mu_eff=15%", "--models", str(tmp_path / "data" / "models.json"),
            "--study-config", str(ROOT / "config" / "accuracy_smoke.yaml"), "-o", str(out)]
    assert P.main(argv, acc) == 0
    prediction = json.loads(P.prediction_path(out).read_text())
    study_config = os.path.relpath(ROOT / "config" / "accuracy_smoke.yaml", tmp_path)   # climbs with ../
    expected = ("python -m ringshear_workflow plan --tolerance R_c=2mm --tolerance mu_eff=15% --models "
                f"data/models.json --study-config {study_config} -o planned/loose.yaml")
    assert prediction["command"] == expected and prediction["models"] == "data/models.json"
    assert out.read_text().splitlines()[0] == f"# Planned by `{expected}`"
    assert str(tmp_path) not in out.read_text() + P.prediction_path(out).read_text()
