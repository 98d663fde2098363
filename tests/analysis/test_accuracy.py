"""analysis.accuracy on synthetic point data with known answers (no simulation)."""
import json
import math

import numpy as np
import pytest

from analysis import accuracy as acc

QS = list(acc.QUANTITIES)
REF = {"R_c": 0.070, "W": 0.010, "tau_over_p": 0.40, "nu": 0.58, "C": 4.0}
SE = {"R_c": 0.0005, "W": 0.0005, "tau_over_p": 0.005, "nu": 0.002, "C": 0.02}


def rec(name, knob, value, wall, shift=None):
    r = {"name": name, "knob": knob, "value": value, "unit": "1", "wall_time": wall, "particle_steps": wall * 1e6,
         "overlap_rel": 0.01, "energy_error": 0.001}
    for q in QS:
        r[q] = REF[q] + (shift or {}).get(q, 0.0)
        r[q + "_se"] = SE[q]
    return r


@pytest.fixture
def study():
    records = [
        rec("acc_ref", "reference", math.nan, 100.0),
        rec("acc_dt10", "dt_fraction", 10, 50.0, {"R_c": 0.0004}),           # within noise (0.4 mm < 2*0.71)
        rec("acc_dt5", "dt_fraction", 5, 25.0, {"R_c": 0.005}),              # off: 5 mm > 2 mm tolerance
        rec("acc_fo0.4", "f_o", 0.4, 30.0, {"tau_over_p": 0.03}),            # outside noise, within 10 %
        rec("acc_bin0.004", "bin_size", 0.004, 101.0, {"nu": 0.001}),        # no saving
        rec("acc_kn25", "k_n", 25, 40.0, {"C": 1.0}),                        # off: C 5 tolerances
        rec("acc_win5", "window_snapshots", 5, 45.0, {"R_c": 0.003}),       # 3 mm, but noise is 2.5 mm:
    ]
    records[-1]["R_c_se"] = 0.0025                                            # within noise, not tolerance
    return acc.compare(records, "acc_ref", {"noise_sigmas": 2.0})


def test_pareto_front_known():
    cost = np.array([1.0, 2.0, 3.0, 1.5, 4.0, np.nan])
    err = np.array([5.0, 1.0, 0.5, 6.0, 0.5, 0.0])
    assert acc.pareto_front(cost, err).tolist() == [True, True, True, False, False, False]


def test_deviation_and_noise(study):
    d = study.sel(point="acc_dt10")
    assert float(d["R_c_dev"]) == pytest.approx(0.0004)
    assert float(d["R_c_dev_se"]) == pytest.approx(math.sqrt(2) * 0.0005)
    assert int(d["within_noise"]) == 1
    assert int(study.sel(point="acc_fo0.4")["within_noise"]) == 0
    assert int(study.sel(point="acc_fo0.4")["within_tolerance"]) == 1
    assert float(study.sel(point="acc_dt5")["score"]) == pytest.approx(2.5)
    assert float(study.sel(point="acc_ref")["score"]) == 0.0


def test_classification(study):
    v = acc.classify_knobs(study)
    assert v["dt_fraction"]["verdict"] == "cheap" and v["dt_fraction"]["best_point"] == "acc_dt10"
    assert v["f_o"]["verdict"] == "cheap_within_tolerance"
    assert v["k_n"]["verdict"] == "not_cheap" and v["k_n"]["worst_quantity"] == "C"
    assert v["bin_size"]["verdict"] == "no_saving"
    assert v["window_snapshots"]["verdict"] == "inconclusive"
    text = acc.summary_paragraph(study)
    assert "dt_fraction down to 10" in text and "Not cheap" in text and "No saving: bin_size" in text


def test_pareto_in_study(study):
    front = set(study["point"].values[study["pareto"].values == 1].tolist())
    # acc_dt5 (cheapest), acc_fo0.4 (score 0.75 at 30 s), acc_dt10 (0.2 at 50 s), acc_ref (0 at 100 s)
    assert front == {"acc_dt5", "acc_fo0.4", "acc_dt10", "acc_ref"}  # acc_win5 (1.5 at 45 s) is dominated


def test_energy_balance_error_known():
    t = np.array([0.0, 1.0, 2.0])
    w = np.array([0.0, 5.0, 10.0])
    d = np.array([0.0, 4.0, 8.0])
    e = np.array([1.0, 1.5, 2.5])        # dE = 1.5: |10 - 8 - 1.5| / 10 = 0.05
    z = np.zeros(3)
    assert acc.energy_balance_error(t, e, z, z, w, d) == pytest.approx(0.05)
    assert acc.energy_balance_error(t, e, z, z, w, d, t_max=1.0) == pytest.approx(abs(5 - 4 - 0.5) / 5)


def test_cell_selections():
    g = np.array([[0.0, 1.0], [10.0, 6.0], [np.nan, 4.0]])
    assert acc.band_cells(g, 0.5).tolist() == [[False, False], [True, True], [False, False]]
    m, se = acc.cell_mean(np.array([1.0, 3.0, np.nan]), np.array([0.3, 0.4, 1.0]), np.array([True, True, True]))
    assert (m, se) == (pytest.approx(2.0), pytest.approx(0.25))
    inner = acc.interior_cells(np.array([0.01, 0.05, 0.106]), np.array([0.001, 0.01, 0.03]),
                               np.array([0.02, 0.02, 0.02]), 0.005, 0.11, 0.006)
    assert inner.tolist() == [[False, False, False], [False, True, False], [False, False, False]]


def test_outputs(study, tmp_path):
    table = acc.markdown_table(study)
    assert table.count("\n| acc_") == len(study["point"]) and "| acc_ref | reference |" in table
    assert acc.plot_study(study, tmp_path / "f.png").stat().st_size > 0
    from simcore.ncio import open_checked, provenance_attrs, write_dataset_atomic

    write_dataset_atomic(study, tmp_path / "a.nc", provenance_attrs("accuracy"))
    back = open_checked(tmp_path / "a.nc", "accuracy")
    assert back["R_c_dev"].attrs["units"] == "m" and "knob" in back.coords and back.sizes["point"] == 7
    assert json.loads(back.attrs["settings"])["noise_sigmas"] == 2.0


# ----------------------------------------------------------------------------- combinations and the goal


def combo(name, wall, shift=None, pairs=(("dt_fraction", 10), ("f_o", 0.4))):
    r = rec(name, "combination", math.nan, wall, shift)
    r["settings"] = " ".join(f"{k}{v:g}" for k, v in pairs)
    r["combination"] = [list(p) for p in pairs]
    return r


def combo_study(wall, shift):
    records = [rec("acc_ref", "reference", math.nan, 100.0),
               rec("acc_dt10", "dt_fraction", 10, 50.0, {"R_c": 0.0004}),
               rec("acc_dt5", "dt_fraction", 5, 25.0),
               combo("acc_combox", wall, shift)]
    return acc.compare(records, "acc_ref")


@pytest.mark.parametrize("wall, shift, met, why", [
    (9.0, {"R_c": 0.0019, "tau_over_p": 0.039}, True, ""),            # goal: 2 mm, 10 % of 0.40, 0.1 of 100 s
    (10.5, {"R_c": 0.0019, "tau_over_p": 0.039}, False, "cost 0.105 > 0.1"),
    (9.0, {"R_c": -0.0021}, False, "R_c off by 2.1 mm > 2 mm"),
    (9.0, {"tau_over_p": -0.041}, False, "|τ|/p off by 10.2 % > 10 %"),
    (9.0, {"R_c": 0.0019, "C": 5.0, "nu": 0.1}, True, ""),           # nu, C, W are not part of the goal
])
def test_goal_verdict_flips_at_the_goal(wall, shift, met, why):
    ds = combo_study(wall, shift)
    assert int(ds.sel(point="acc_combox")["goal_met"]) == int(met)
    text = " ".join(acc.combination_sentences(ds))
    assert "acc_combox (dt_fraction10 f_o0.4)" in text and (": meets the goal, " in text) == met
    if not met:
        assert f"does not meet the goal ({why})" in text
        assert "No combination meets the goal; the closest is acc_combox" in text
    else:   # 1.9 mm + its 0.71 mm standard error would leave the goal
        assert ("Cheapest combination that meets the goal (none with one standard error to spare): acc_combox "
                "(9 % of the reference's cost)") in text
    assert acc.summary_paragraph(ds).endswith(text)


def test_combination_rows():
    ds = combo_study(9.0, {"R_c": 0.001, "tau_over_p": 0.02})
    # a combination is no knob of its own: the verdicts are per knob only
    assert set(acc.classify_knobs(ds)) == {"dt_fraction"}
    assert acc.combination_points(ds) == ["acc_combox"]
    assert acc.component_points(ds) == ["acc_dt10"]          # dt_fraction 10 is a part; acc_dt5 is not
    sentence = acc.combination_sentences(ds)[1]
    assert "R_c +1 ± 0.71 mm" in sentence and "|τ|/p +5 ± 1.8 %" in sentence and "0.09 of the reference" in sentence
    table = acc.markdown_table(ds)
    assert "| acc_combox | combination | dt_fraction10 f_o0.4 |" in table
    report = acc.combinations_report(ds)
    assert report.count("\n| acc_") == 3 and "acc_dt5" not in report     # reference, the part, the combination
    # the cheapest that meets the goal is chosen; with none, the closest
    two = acc.compare([rec("acc_ref", "reference", math.nan, 100.0), combo("acc_comboa", 8.0, {"R_c": 0.001}),
                       combo("acc_combob", 6.0, {"R_c": 0.0015}), combo("acc_comboc", 4.0, {"R_c": 0.003})],
                      "acc_ref")
    assert acc.chosen_combination(two)["point"] == "acc_comboa"      # b meets the goal, not with 1 se to spare
    assert int(two["goal_met"].sel(point="acc_combob")) == 1 and int(two["goal_met_1se"].sel(point="acc_combob")) == 0
    assert "acc_combob (dt_fraction10 f_o0.4): 6 s" in " ".join(acc.combination_sentences(two))
    assert "but not with one standard error added to its deviations" in " ".join(acc.combination_sentences(two))
    three = acc.compare([rec("acc_ref", "reference", math.nan, 100.0), combo("acc_combob", 6.0, {"R_c": 0.0015}),
                         combo("acc_comboc", 4.0, {"R_c": 0.003})], "acc_ref")
    assert acc.chosen_combination(three)["point"] == "acc_combob"    # none with 1 se to spare: the cheapest met
    none = acc.compare([rec("acc_ref", "reference", math.nan, 100.0), combo("acc_comboa", 30.0),
                        combo("acc_combob", 12.0, {"R_c": 0.0021})], "acc_ref")
    best = acc.chosen_combination(none)
    assert best["point"] == "acc_combob" and not best["meets_goal"] and best["worst_goal"] == "cost"


def test_combination_outputs(tmp_path):
    ds = combo_study(9.0, {"R_c": 0.001})
    assert acc.plot_study(ds, tmp_path / "f.png").stat().st_size > 0
    from simcore.ncio import open_checked, provenance_attrs, write_dataset_atomic

    write_dataset_atomic(ds, tmp_path / "a.nc", provenance_attrs("accuracy"))
    back = open_checked(tmp_path / "a.nc", "accuracy")
    assert str(back["settings"].sel(point="acc_combox").values) == "dt_fraction10 f_o0.4"
    assert json.loads(back.attrs["combinations"]) == {"acc_combox": [["dt_fraction", 10.0], ["f_o", 0.4]]}
    assert back["goal_met"].attrs["units"] == "1"
