"""The rate knob on the claim rows' own statistics: every row's value is the mean of its per-seed values (on the
committed campaign ensembles at H = 38 mm), the paired bias is the mean of the seed differences matched by seed
number (synthetic ensembles with a known shift), scenes that differ are refused, the two-rate model reproduces
the pair through a JSON round trip, and the study's own rate axis is carried for R_c and W."""
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from analysis import ensemble as E
from analysis.files import open_output
from analysis.report_rows import friction_row_measures, row_measures
from analysis.study import rate_scenes as R
from analysis.study.models import ErrorModel

ROOT = Path(__file__).resolve().parents[3]
CAMPAIGN = ROOT / "reports" / "reproduction" / "data" / "ensemble"
ACCURACY = ROOT / "reports" / "accuracy" / "data"
#: the keys of one entry of models.json's rate_scenes, and of one end of a statistic
ENTRY_KEYS = {"fill_height", "mu", "friction", "variable", "rate_inertial", "f_o", "seeds", "wedge_angle_deg", "R_i",
              "statistics"}
END_KEYS = {"dev", "dev_se", "n", "per_seed", "model"}


@pytest.fixture(scope="module")
def campaign():
    return {mu: open_output(CAMPAIGN / f"H0.038_mu{name}.nc", "ensemble") for mu, name in ((0.0, "0"), (0.4, "0.4"))}


def _row_value(key: str, per_seed: np.ndarray) -> np.ndarray:
    """The row's value from its per-seed ends, as the row code averages them (per end)."""
    if key == "gamma_dot_c":
        return np.exp(np.nanmean(per_seed, axis=0))          # the geometric mean over the seeds with an onset
    if key in R.LOG_KEYS:
        return np.nanmean(np.exp(per_seed), axis=0)           # an arithmetic mean kept in ln per seed
    return np.nanmean(per_seed, axis=0)


def test_the_mean_of_the_per_seed_row_values_is_the_rows_value(campaign):
    for mu, ens in campaign.items():
        rows = R.per_seed_rows(mu, ens)
        measures = row_measures(mu, ens)
        assert rows.seeds == (1, 2, 3) and set(measures) <= set(rows.rows) and len(measures) >= 25
        spread = 0
        for key, m in measures.items():
            value = np.atleast_1d(np.asarray(m.value, float))
            assert rows.rows[key].shape == (3, value.size), key
            np.testing.assert_allclose(_row_value(key, rows.rows[key]), value, rtol=1e-10, err_msg=f"mu {mu} {key}")
            spread += int(np.nanstd(rows.rows[key]) > 0)
        assert spread >= len(measures) - 1        # each seed's own value, not the ensemble's mean three times
        np.testing.assert_array_equal(rows.rows["g2"][:, 0], ens["g2_per_seed"].values)
        np.testing.assert_array_equal(rows.rows["gamma_dot_c"][:, 0], np.log(ens["gamma_dot_c_paper_dev20_per_seed"]))
        ends = np.column_stack([ens["nu_min_per_seed"], ens["nu_max_per_seed"]])
        np.testing.assert_array_equal(rows.rows["nu"], ends)
        np.testing.assert_array_equal(rows.rows["surface_W"][:, 0], ens["surface_W_per_seed"].values)
    friction = R.per_seed_friction_rows(campaign[0.0], campaign[0.4])
    measures = friction_row_measures(campaign[0.0], campaign[0.4])
    assert friction.seeds == (1, 2, 3) and set(friction.rows) == set(measures) and "inward_prefactor" not in measures
    for key, m in measures.items():
        per = friction.rows[key]
        assert np.isfinite(per).all(), key           # every seed finite: the mean of differences is the difference
        np.testing.assert_allclose(per.mean(axis=0), np.atleast_1d(m.value), rtol=1e-10, atol=1e-15, err_msg=key)
    d = campaign[0.4]["surface_W_per_seed"].values - campaign[0.0]["surface_W_per_seed"].values
    np.testing.assert_allclose(friction.rows["narrower"][:, 0], d, rtol=1e-12)


# ----------------------------------------------------------------------------- synthetic ensembles

#: per-seed values of the slow synthetic scene, seeds 1, 2, 3
SLOW = {"window_cells": [40.0, 42.0, 41.0], "band_cells": [30.0, 31.0, 29.0], "g2": [1.20, 1.26, 1.22],
        "nu_min": [0.55, 0.57, 0.56], "nu_max": [0.66, 0.69, 0.67], "C_min": [4.0, 4.4, 4.2], "C_max": [6.1, 6.5, 6.3],
        "gamma_dot_c_paper_dev10": [1.0e-3, 1.2e-3, 0.9e-3], "gamma_dot_c_paper_dev20": [1.5e-3, 1.9e-3, 1.6e-3],
        "gamma_dot_c_paper_dev30": [2.0e-3, 2.4e-3, 2.1e-3], "tau_over_p": [0.31, 0.33, 0.32],
        "mu_eff": [0.30, 0.32, 0.31], "surface_R_c": [0.0731, 0.0729, 0.0735], "surface_W": [0.0110, 0.0112, 0.0109],
        "H_measured": [0.039, 0.0392, 0.0391], "tau_over_p_I_spearman": [0.1, 0.2, 0.15],
        "tau_over_p_p_spearman": [0.3, 0.35, 0.32], "viscosity_exponent": [math.nan, math.nan, -1.0]}
#: the fast scene: value + SHIFT[q] + EPS[seed] (g2, the ν range's ends, R_c); γ̇_c at every criterion × 2
SHIFT = {"g2": 0.05, "nu_min": -0.02, "nu_max": 0.03, "surface_R_c": 4.0e-4, "viscosity_exponent": 0.1}
EPS = {1: 0.004, 2: -0.001, 3: 0.006}
FAST_ORDER = [3, 1, 2, 4]         # another order, and a seed the slow scene lacks (never paired)


def synthetic(values: dict, seeds, *, f_o=0.01, mu=0.4, fill_height=0.038, **attrs) -> xr.Dataset:
    """A hand-built ensemble: ``<q>_per_seed`` (SE 1 % of it) and their statistics, the scene's attributes."""
    data = {}
    for q, v in values.items():
        v = np.asarray(v, float)
        st = E.seed_statistics(v, 0.01 * np.abs(v))
        data[f"{q}_per_seed"], data[f"{q}_per_seed_se"] = ("seed", v), ("seed", 0.01 * np.abs(v))
        for key in ("mean", "sd", "se", "n", "run_se"):
            data[f"{q}_{key}"] = ((), st[key])
    ds = xr.Dataset(data, coords={"seed": np.array(seeds, np.int32)})
    ds.attrs.update(dict(mu=mu, fill_height=fill_height, Omega_o=2 * math.pi * f_o, R_i=0.016, R_s=0.085, R_o=0.11,
                         wedge_angle_deg=30.0, seeds=json.dumps(list(seeds)), n_seeds=len(seeds)), **attrs)
    return ds


def slow_scene(**kw) -> xr.Dataset:
    return synthetic(SLOW, [1, 2, 3], **kw)


def fast_scene(mu=0.4, f_o=0.05, **kw) -> xr.Dataset:
    values = {}
    for q, v in SLOW.items():
        by_seed = dict(zip([1, 2, 3], v, strict=True))
        by_seed[4] = 10 * by_seed[1]                          # the unpaired seed: far off, must not count
        if q in SHIFT:
            by_seed = {s: x + SHIFT[q] + EPS.get(s, 0.0) for s, x in by_seed.items()}
        elif q.startswith("gamma_dot_c_paper"):
            by_seed = {s: 2 * x for s, x in by_seed.items()}
        values[q] = [by_seed[s] for s in FAST_ORDER]
    return synthetic(values, FAST_ORDER, mu=mu, f_o=f_o, **kw)


def test_the_paired_bias_is_the_mean_of_the_seed_differences():
    bias = R.paired_row_bias(slow_scene(), fast_scene(), 0.4)
    eps = np.array([EPS[s] for s in (1, 2, 3)])
    for key, shifts in (("g2", [SHIFT["g2"]]), ("nu", [SHIFT["nu_min"], SHIFT["nu_max"]]),
                        ("surface_R_c", [SHIFT["surface_R_c"]])):
        b = bias[key]
        assert b.seeds == (1, 2, 3) and b.n == (3,) * len(shifts) and not b.log
        np.testing.assert_allclose(b.dev, np.array(shifts) + eps.mean(), rtol=1e-10)
        np.testing.assert_allclose(b.dev_se, [eps.std(ddof=1) / math.sqrt(3)] * len(shifts), rtol=1e-8)
        for end, shift in zip(b.per_seed, shifts, strict=True):
            np.testing.assert_allclose(end, shift + eps, rtol=1e-9)     # in seed order 1, 2, 3
    g = bias["gamma_dot_c"]
    assert g.log and g.dev[0] == pytest.approx(math.log(2), rel=1e-12) and g.dev_se[0] < 1e-12
    for key in ("C", "mu_eff", "surface_W"):                 # unchanged: no bias, exactly
        assert bias[key].dev == (0.0,) * len(bias[key].dev), key


def test_scenes_that_differ_or_share_the_rate_are_refused():
    slow = slow_scene()
    for attr, value in (("fill_height", 0.030), ("mu", 0.0), ("wedge_angle_deg", 15.0), ("R_i", 0.031),
                        ("R_o", 0.12)):
        fast = fast_scene()
        fast.attrs[attr] = value
        with pytest.raises(ValueError, match=f"{attr} = .*allowed: the same scene"):
            R.paired_row_bias(slow, fast)
    with pytest.raises(ValueError, match="f_o = 0.01 against 0.01 s-1.*equal"):
        R.paired_row_bias(slow, fast_scene(f_o=0.01))
    with pytest.raises(ValueError, match="the slow one smaller"):
        R.paired_row_bias(fast_scene(), slow)
    few = synthetic({q: v[:2] for q, v in SLOW.items()}, [1, 5], f_o=0.05)
    with pytest.raises(ValueError, match=r"common seeds \[1\].*at least 2"):
        R.paired_row_bias(slow, few)
    with pytest.raises(ValueError, match="mu = 0.4, asked for mu = 0"):
        R.paired_row_bias(slow, fast_scene(), 0.0)


#: a scene attribute of the synthetic ensembles (simcore Scene sections), the rate aside
SCENE = {"material": {"k_n": 100.0, "k_t": 12.0, "mu": 0.4, "density": 2000.0, "gamma_n": 0.002, "gamma_t": 5e-4,
                      "radius_min": 5e-4, "radius_max": 1.5e-3},
         "geometry": {"R_i": 0.016, "R_o": 0.11, "R_s": 0.085, "wedge_angle_deg": 30.0},
         "effects": {"friction": True, "gravity": True},
         "filling": {"fill_height": 0.038, "seed": 1, "packing_fraction_guess": 0.62, "wall_coverage": 0.45},
         "preparation": {"damping_factor": 10.0, "ke_ratio": 1e-3},
         "numerics": {"dt": 2e-5, "threads": 1, "skin": 0.3}}


def _with_scene(ens, f_o, window, n_snapshots=21, change=None):
    """``ens`` with a scene attribute (SCENE at ``f_o``, ``change``: {"section.key": value}) and an averaging
    window (start, end) in s."""
    scene = json.loads(json.dumps(SCENE))
    scene["shear"] = {"f_o": f_o, "duration": 0.2 / f_o}
    for name, value in (change or {}).items():
        section, key = name.split(".")
        scene[section][key] = value
    ens.attrs.update(scene=json.dumps(scene), window_start=window[0], window_end=window[1], n_snapshots=n_snapshots)
    return ens


def test_rates_that_differ_in_window_snapshots_material_packing_or_dt_are_refused():
    slow = _with_scene(slow_scene(), 0.01, (10.0, 20.0))
    # the same turns (0.1–0.2), snapshots and scene; the packing seed, threads and the shear may differ
    R.check_pair(slow, _with_scene(fast_scene(), 0.05, (2.0, 4.0), change={"filling.seed": 3, "numerics.threads": 4}))
    shared = R.shared_fields(slow)
    assert shared["window_start × f_o"] == pytest.approx(0.1) and "shear.f_o" not in shared
    for fast, field in ((_with_scene(fast_scene(), 0.05, (1.0, 4.0)), "window_start × f_o"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 3.0)), "window_end × f_o"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 4.0), n_snapshots=41), "n_snapshots"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 4.0), change={"numerics.dt": 1e-5}), "numerics.dt"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 4.0), change={"material.k_n": 50.0}), "material.k_n"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 4.0), change={"material.density": 2500.0}),
                         "material.density"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 4.0), change={"material.radius_max": 2e-3}),
                         "material.radius_max"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 4.0), change={"material.gamma_n": 0.004}),
                         "material.gamma_n"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 4.0), change={"filling.wall_coverage": 0.3}),
                         "filling.wall_coverage"),
                        (_with_scene(fast_scene(), 0.05, (2.0, 4.0), change={"preparation.ke_ratio": 1e-2}),
                         "preparation.ke_ratio")):
        fast.encoding["source"] = "fast/H0.038_mu0.4.nc"
        slow.encoding["source"] = "slow/H0.038_mu0.4.nc"
        with pytest.raises(ValueError, match=rf"slow/H0.038_mu0.4.nc \(slow\) against fast/H0.038_mu0.4.nc "
                                             rf"\(fast\): {re.escape(field)} = .*allowed: the same scene"):
            R.check_pair(slow, fast)
    # a field one file carries and the other lacks: refused, named
    with pytest.raises(ValueError, match=r"\(fast\): effects.friction = 'absent' against True"):
        R.check_pair(slow_scene(), _with_scene(fast_scene(), 0.05, (2.0, 4.0)))
    no_window = _with_scene(fast_scene(), 0.05, (2.0, 4.0))
    del no_window.attrs["window_end"]
    with pytest.raises(ValueError, match=r"\(fast\): window_end × f_o = 0.2 against 'absent'"):
        R.check_pair(slow, no_window)


def test_the_two_rate_model_reproduces_the_measured_pair():
    entry = json.loads(json.dumps(R.scene_entry(slow_scene(), fast_scene()), allow_nan=False))
    assert set(entry) == ENTRY_KEYS
    assert entry["f_o"] == [0.01, 0.05] and entry["seeds"] == [1, 2, 3] and entry["variable"] == "f_o"
    assert entry["mu"] == 0.4 and entry["friction"] is False and entry["rate_inertial"] is None
    assert entry["fill_height"] == 0.038 and entry["wedge_angle_deg"] == 30.0 and entry["R_i"] == 0.016
    for key in ("g2", "nu", "gamma_dot_c", "surface_R_c"):
        stat = entry["statistics"][key]
        assert stat["log"] is (key == "gamma_dot_c") and len(stat["ends"]) == (2 if key == "nu" else 1)
        for end in stat["ends"]:
            assert set(end) == END_KEYS and end["n"] == 3 and len(end["per_seed"]) == 3
            model = ErrorModel.from_dict(end["model"])
            assert model.form == "linear" and model.x_ref == 0.01 and model.knob == "rate" and model.quantity == key
            assert model.predict(0.05) == pytest.approx(end["dev"], rel=1e-12) and model.predict(0.01) == 0.0
            assert model.predict_difference_se(0.05, 0.01) == pytest.approx(end["dev_se"], rel=1e-9)
    (one_pair,) = entry["statistics"]["viscosity_1var"]["ends"]      # only seed 3 has a value: no SE
    assert one_pair["n"] == 1 and one_pair["dev"] == pytest.approx(SHIFT["viscosity_exponent"] + EPS[3])
    assert one_pair["dev_se"] is None and one_pair["per_seed"][:2] == [None, None]
    model = ErrorModel.from_dict(one_pair["model"])
    assert model.predict(0.05) == pytest.approx(one_pair["dev"], rel=1e-12)
    assert math.isnan(model.predict_difference_se(0.05, 0.01))
    (same,) = entry["statistics"]["mu_eff"]["ends"]                # no seed moved: the line 0, SE 0
    model = ErrorModel.from_dict(same["model"])
    assert same["dev"] == same["dev_se"] == 0.0 and model.n_points == 1 and "SE 0" in model.note
    assert model.predict(0.05) == 0.0 and model.predict_difference_se(0.05, 0.01) == 0.0
    assert entry["statistics"]["gamma_dot_c"]["ends"][0]["dev"] == pytest.approx(math.log(2))
    assert entry["statistics"]["tau_I_vs_p"]["ends"][0]["dev"] == 0.0
    assert entry["statistics"]["viscosity"]["ends"][0]["dev"] is None        # not measured: null, not NaN
    section = R.rate_scene_section({"H0.038_mu0.4": entry})
    assert set(section) == {"definition", "scenes"} and json.loads(json.dumps(section, allow_nan=False)) == section


def test_the_friction_entry_pairs_the_two_frictions_differences():
    slow0, fast0 = slow_scene(mu=0.0), fast_scene(mu=0.0)
    slow4 = synthetic({**SLOW, "surface_W": [0.0100, 0.0101, 0.0099]}, [1, 2, 3])
    fast4 = synthetic({**SLOW, "surface_W": [0.0105, 0.0104, 0.0103]}, [1, 2, 3], f_o=0.05)
    entry = R.friction_entry(slow0, slow4, fast0, fast4)
    assert entry["friction"] is True and entry["mu"] is None and entry["f_o"] == [0.01, 0.05]
    narrower = entry["statistics"]["narrower"]["ends"][0]
    # per seed: (W4 - W0)_fast - (W4 - W0)_slow; W0 is the same at both rates
    np.testing.assert_allclose(narrower["per_seed"], [0.0005, 0.0003, 0.0004], rtol=1e-9)
    assert narrower["dev"] == pytest.approx(0.0004, rel=1e-9)
    inward = entry["statistics"]["inward"]["ends"][0]            # R_c(0.4) - R_c(0): mu = 0 moved by SHIFT + EPS
    np.testing.assert_allclose(inward["per_seed"], [-(SHIFT["surface_R_c"] + EPS[s]) for s in (1, 2, 3)], rtol=1e-9)
    with pytest.raises(ValueError, match="mu = 0.4; allowed: 0"):
        R.friction_entry(slow4, slow4, fast4, fast4)


def test_the_study_entry_carries_the_rate_axis_for_R_c_and_W():
    models = json.loads((ACCURACY / "models.json").read_text())
    study = open_output(ACCURACY / "accuracy.nc", "accuracy").load()
    entry = json.loads(json.dumps(R.study_entry(models, 0.05, study), allow_nan=False))
    assert set(entry) == ENTRY_KEYS and set(entry["statistics"]) == {"surface_R_c", "surface_W"}
    assert entry["variable"] == "I_band" and entry["rate_inertial"] == models["rate_inertial"]
    assert entry["f_o"] == [0.01, 0.05] and entry["seeds"] == [1, 2, 3] and entry["wedge_angle_deg"] == 15.0
    assert entry["R_i"] == pytest.approx(float(study["R_i"].sel(point="acc_rate0.05")))
    for key, q in (("surface_R_c", "R_c"), ("surface_W", "W")):
        (end,) = entry["statistics"][key]["ends"]
        assert end["model"] == models["bias"]["rate"][q]
        point = study.sel(point="acc_rate0.05")
        assert end["dev"] == pytest.approx(float(point[f"{q}_dev"])) and end["n"] == 3
        assert end["dev_se"] == pytest.approx(float(point[f"{q}_dev_se"]))
        assert np.mean(end["per_seed"]) == pytest.approx(end["dev"], rel=1e-9, abs=1e-15)
    bare = R.study_entry(models, 0.05)                 # models.json alone: no measured point at 0.05
    assert [bare["statistics"][k]["ends"][0]["dev"] for k in ("surface_R_c", "surface_W")] == [None, None]
    at_reference = R.study_entry(models, models["reference"]["settings"]["f_o"])   # rate_offset is measured there
    assert at_reference["statistics"]["surface_W"]["ends"][0]["dev"] == models["rate_offset"]["W"][0]
    reference = yaml.safe_load((ROOT / "config" / "accuracy.yaml").read_text())["accuracy_cost"]["reference"]
    assert (entry["fill_height"], entry["mu"]) == (reference["fill_height"], reference["mu"])
    with pytest.raises(ValueError, match="no rate axis"):
        R.study_entry({"bias": {}}, 0.05)
