"""analysis.study (measure, compare, fit, render) on synthetic seeded runs with known answers (no simulation)."""
import json
import math

import numpy as np
import pytest

from analysis.study.compare import compare, noise_floor, paired_deviation, pareto_front
from analysis.study.fit import study_models
from analysis.study.knobs import NOISE, RATE, REFERENCE_KNOB, StudyPoint, StudyRun, StudySpec
from analysis.study.measure import QUANTITIES, cell_mean, interior_cells
from analysis.study.models import ErrorModel
from analysis.study.render import markdown_table, plot_rate, plot_study, rate_table, summary_paragraph

QS = list(QUANTITIES)
REF = {"R_c": 0.070, "W": 0.010, "mu_eff": 0.40, "nu": 0.58, "C": 4.0, "g2": 1.5, "I_band": 0.01}
#: per-packing scatter (the same packing seed moves every point alike: what pairing removes)
SEED_SD = {"R_c": 0.002, "W": 0.001, "mu_eff": 0.02, "nu": 0.005, "C": 0.1, "g2": 0.05, "I_band": 0.001}
SEEDS = (1, 2, 3, 4, 5, 6)
REFERENCE_SETTINGS = {"dt_fraction": 20.0, "f_o": 0.1, "wedge_angle_deg": 30.0, "k_n": 100.0, "t_start": 1.0,
                      "window_snapshots": 60.0, "bin_size": 0.0025}


def seed_effect(seed):
    rng = np.random.default_rng(seed)
    return {q: SEED_SD[q] * rng.standard_normal() for q in QS}


def point(name, knob, value, paired, seeds=SEEDS, pairs=None, combination=(), dt_over_tc=0.05):
    runs = tuple(StudyRun(f"{name}_s{s}", s, (pairs or seeds)[i], "f", "b", "s", 4.0, 1.0, ())
                 for i, s in enumerate(seeds))
    return StudyPoint(name, knob, value, False, "1", runs, paired, 1e-5, dt_over_tc, 0.016,
                      settings=" ".join(f"{k}{v:g}" for k, v in combination), combination=combination)


def records(name, seeds, shift, cpu, noise=0.0, rng=None, seed_of=lambda s: s, snapshots=81):
    """Runs whose values are REF + the packing's seed effect + ``shift`` (+ independent noise); the shear
    job costs 1 s + 1e-7 s per particle-step (cpu x 1e7 of them) + 2e-5 s per particle-snapshot."""
    out = []
    for s in seeds:
        eff = seed_effect(seed_of(s))
        r = {"point": name, "seed": s, "cpu_time": cpu, "wall_time": 1.1 * cpu, "particle_steps": cpu * 1e7,
             "cpu_prepare": 2.0, "cpu_shear": 1.0 + cpu + 2e-5 * 5000 * snapshots, "cpu_fields": 2.0,
             "cpu_bands": 2.0, "n_snapshots": snapshots, "shear_overhead_seconds": 1.0,
             "prepare_particle_steps": 5000 * 3e4, "n_particles": 5000.0, "overlap_rel": 0.01, "energy_error": 0.001}
        for q in QS:
            r[q] = REF[q] + eff[q] + shift.get(q, 0.0) + (noise * SEED_SD[q] * rng.standard_normal() if noise else 0)
            r[q + "_se"] = 0.2 * SEED_SD[q]
        out.append(r)
    return out


@pytest.fixture(scope="module")
def study():
    """Reference and knob points on seeds 1-6, the noise floor on 7-12 paired with 1-6, a rate axis."""
    rng = np.random.default_rng(0)
    spec = StudySpec("acc_ref", (
        point("acc_ref", REFERENCE_KNOB, math.nan, ""),
        point("acc_noise", NOISE, math.nan, "acc_ref", seeds=tuple(s + 6 for s in SEEDS), pairs=SEEDS),
        point("acc_dt10", "dt_fraction", 10.0, "acc_ref", combination=(("dt_fraction", 10.0),), dt_over_tc=0.1),
        point("acc_dt14", "dt_fraction", 14.0, "acc_ref", combination=(("dt_fraction", 14.0),),
              dt_over_tc=1 / 14),
        point("acc_kn25", "k_n", 25.0, "acc_ref", combination=(("k_n", 25.0),)),
        point("acc_rate0.01", RATE, 0.01, ""),
        point("acc_rate0.1", RATE, 0.1, "acc_rate0.01"),
    ), {"noise_sigmas": 2.0}, REFERENCE_SETTINGS)
    recs = (records("acc_ref", SEEDS, {}, 200.0)
            + records("acc_noise", [s + 6 for s in SEEDS], {}, 200.0)
            # dt: R_c deviation A (x^2 - x_ref^2) with A = 0.5 m: +3.75 mm at 1/10, +1.3 mm at 1/14
            + records("acc_dt10", SEEDS, {"R_c": 0.5 * (0.1 ** 2 - 0.05 ** 2)}, 100.0, 0.1, rng)
            + records("acc_dt14", SEEDS, {"R_c": 0.5 * ((1 / 14) ** 2 - 0.05 ** 2)}, 140.0, 0.1, rng, snapshots=21)
            + records("acc_kn25", SEEDS, {"C": 0.6, "nu": 0.001}, 100.0, 0.1, rng)
            + records("acc_rate0.01", SEEDS, {"I_band": -0.009}, 500.0)
            + records("acc_rate0.1", SEEDS, {"C": -0.5, "mu_eff": 0.01}, 50.0, 0.1, rng))
    return spec, recs, compare(recs, spec)


def test_paired_deviation_known():
    values, ref = np.array([1.1, 2.3, 2.9, np.nan]), np.array([1.0, 2.0, 3.0, 4.0])
    mean, se, n = paired_deviation(values, ref)
    d = np.array([0.1, 0.3, -0.1])
    assert n == 3 and mean == pytest.approx(d.mean()) and se == pytest.approx(d.std(ddof=1) / math.sqrt(3))


def test_pairing_recovers_the_offset_below_the_seed_scatter(study):
    _, _, ds = study
    row = ds.sel(point="acc_kn25")
    # the offset (0.6) is recovered within 3 paired SE, and pairing removed the packing scatter:
    assert abs(float(row["C_dev"]) - 0.6) < 3 * float(row["C_dev_se"])
    assert float(row["C_dev_se"]) < 0.3 * float(ds.sel(point="acc_ref")["C_se"])
    assert int(row["C_dev_n"]) == len(SEEDS) and int(row["C_within_noise"]) == 0
    # exactly identical seeds: zero scatter of the differences
    assert float(ds.sel(point="acc_rate0.01")["C_dev"]) == 0.0


def test_noise_floor_is_unpaired_scatter(study):
    _, _, ds = study
    floor = noise_floor(ds)
    # other packings: the differences scatter with sqrt(2) x the seed sd; the floor's SE says so
    assert floor["R_c"][1] > 0.5 * math.sqrt(2) * SEED_SD["R_c"] / math.sqrt(len(SEEDS))
    assert int(ds.sel(point="acc_noise")["R_c_within_noise"]) == 1
    # the reference's across-seed SE, the unpaired view, is several times the within-run SE
    ref = ds.sel(point="acc_ref")
    assert float(ref["R_c_se"]) > 2 * float(ref["R_c_run_se"])


def test_scores_costs_and_pareto(study):
    _, _, ds = study
    dt10 = ds.sel(point="acc_dt10")
    assert float(dt10["R_c_score"]) == pytest.approx(float(dt10["R_c_dev"]) / 0.002)
    assert float(dt10["cost_ratio"]) == pytest.approx(0.5)
    assert float(ds.sel(point="acc_kn25")["mu_eff_tolerance"]) == pytest.approx(0.1 * float(ds.sel(
        point="acc_ref")["mu_eff"]))
    assert float(ds.sel(point="acc_ref")["I_band_tolerance"]) == math.inf   # reported only
    assert pareto_front([1.0, 2.0, 3.0, 1.5], [3.0, 1.0, 0.5, 3.5]).tolist() == [True, True, True, False]


def test_models_recover_the_dt_law(study):
    _, _, ds = study
    models = study_models(ds)
    m = ErrorModel.from_dict(models["bias"]["dt_fraction"]["R_c"])
    assert m.form == "power" and m.params["p"] == pytest.approx(2.0, abs=0.5)
    assert m.predict(0.1) == pytest.approx(0.5 * (0.1 ** 2 - 0.05 ** 2), rel=0.2) and m.predict(0.05) == 0.0
    rate = ErrorModel.from_dict(models["bias"][RATE]["C"])
    assert rate.form == "linear" and rate.predict(float(ds.sel(point="acc_rate0.1")["I_band"])) == pytest.approx(
        -0.5, abs=0.1)
    assert models["noise_floor"]["R_c"][1] > 0 and models["rate_offset"]["C"][0] == pytest.approx(-0.5, abs=0.1)
    shear = models["cost"]["jobs"]["shear"]
    assert shear["a"] == 1.0 and shear["b"] == pytest.approx(1e-7, rel=1e-6) and shear["c"] == pytest.approx(2e-5)
    json.dumps(models, allow_nan=False)


def test_outputs(study, tmp_path):
    spec, recs, ds = study
    table = markdown_table(ds)
    assert table.count("\n| acc_") == len(spec.points) and "| acc_ref | 1 2 3 4 5 6 |" in table
    text = summary_paragraph(ds, study_models(ds))
    assert "Noise floor" in text and "dt_fraction: 10" in text and "Rate axis" in text
    rates = rate_table(ds)
    assert "| rate-independent friction" in rates and "0.1 s-1" in rates
    # C moved by 0.5 > its 0.2 tolerance at 0.1 s-1: rate-independent only up to the slowest rate
    line = next(row for row in rates.splitlines() if row.startswith("| coordination number"))
    assert line.endswith("| 0.01 s-1 | 0.01 s-1 |")
    models = study_models(ds)
    assert plot_study(ds, models, tmp_path / "f.png").stat().st_size > 0
    assert plot_rate(ds, tmp_path / "r.png").stat().st_size > 0
    from simcore.ncio import open_checked, provenance_attrs, write_dataset_atomic

    write_dataset_atomic(ds, tmp_path / "a.nc", provenance_attrs("accuracy"))
    back = open_checked(tmp_path / "a.nc", "accuracy")
    assert back["R_c_dev"].attrs["units"] == "m" and back.sizes["pair"] == len(SEEDS)
    assert back["R_c_per_seed"].dims == ("point", "pair") and "job_cpu_seconds" in back.attrs


def test_cell_selections():
    m, se = cell_mean(np.array([1.0, 3.0, np.nan]), np.array([0.3, 0.4, 1.0]), np.array([True, True, True]))
    assert (m, se) == (pytest.approx(2.0), pytest.approx(0.25))
    inner = interior_cells(np.array([0.01, 0.05, 0.106]), np.array([0.001, 0.01, 0.03]),
                           np.array([0.02, 0.02, 0.02]), 0.005, 0.11, 0.006)
    assert inner.tolist() == [[False, False, False], [False, True, False], [False, False, False]]
