"""seed_subset: the ensemble of some of its seeds, every statistic recomputed from their per-seed values, on a
hand-built 3-seed ensemble (a scalar and a (seed, z) profile with an unusable fit) whose stored statistics are
wrong on purpose, and on a committed ensemble, whose statistics over all its seeds it must reproduce."""
import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from analysis import ensemble as E
from analysis.files import open_output

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "reports" / "reproduction" / "data" / "ensemble" / "H0.038_mu0.4.nc"
SEEDS = [2, 3, 1]                       # the coordinate's order is not the seeds' order
G2 = np.array([1.4, 0.9, 1.1])          # per seed, in SEEDS order
G2_SE = np.array([0.04, 0.03, 0.05])
R_C_Z = np.array([[0.070, 0.071], [0.072, 0.073], [0.068, 0.069]])   # (seed, z)
USABLE_Z = np.array([[1, 1], [1, 0], [1, 1]], np.int8)                # seed 3's fit at the second z is unusable
WRONG = -999.0                          # the stored statistics: a subset must not keep them


def _hand_built() -> xr.Dataset:
    data = {"g2_per_seed": ("seed", G2), "g2_per_seed_se": ("seed", G2_SE),
            "R_c_z_per_seed": (("seed", "z"), R_C_Z), "R_c_z_per_seed_se": (("seed", "z"), 1e-4 * np.ones((3, 2))),
            "usable_z_per_seed": (("seed", "z"), USABLE_Z), "surface_usable_per_seed": ("seed", np.ones(3, np.int8)),
            "gamma_dot_c_bound_per_seed": ("seed", np.array([0.0, 1.0, 0.0])),
            "gamma_dot_c_bound_any": ((), np.int8(1)), "n_seeds": ((), np.int32(3)),
            "field_nu_mean": (("r", "z"), np.ones((4, 2)))}
    for name, dims in (("g2", ()), ("R_c_z", ("z",)), ("gamma_dot_c_bound", ())):
        shape = (2,) if dims else ()
        for key in ("mean", "sd", "se", "run_se"):
            data[f"{name}_{key}"] = (dims, np.full(shape, WRONG))
        data[f"{name}_n"] = (dims, np.full(shape, 7, np.int32))
    ds = xr.Dataset(data, coords={"seed": np.array(SEEDS, np.int32), "z": [0.005, 0.010], "r": np.arange(4.0)})
    ds.attrs.update(Omega_o=2 * math.pi * 0.05, R_o=0.11, fill_height=0.038, mu=0.4, seeds=json.dumps(SEEDS),
                    n_seeds=3, single_seed=0, scenes=json.dumps(["h2", "h3", "h1"]), se_note="three seeds")
    return ds


def test_a_seed_subset_recomputes_every_statistic_from_its_seeds():
    ens = _hand_built()
    one = E.seed_subset(ens, [3])
    assert one["seed"].values.tolist() == [3]
    assert float(one["g2_mean"]) == G2[1] and int(one["g2_n"]) == 1
    assert math.isnan(float(one["g2_se"])) and math.isnan(float(one["g2_sd"]))
    assert float(one["g2_run_se"]) == G2_SE[1]                                    # its own within-run SE
    np.testing.assert_array_equal(one["R_c_z_mean"].values, [0.072, np.nan])     # unusable there: no value
    assert one["R_c_z_n"].values.tolist() == [1, 0]
    assert int(one["gamma_dot_c_bound_any"]) == 1 and int(one["n_seeds"]) == 1
    assert one.attrs["seeds"] == "[3]" and one.attrs["n_seeds"] == 1 and one.attrs["single_seed"] == 1
    assert one.attrs["scenes"] == '["h3"]' and one.attrs["se_note"] == E.se_note(1)
    assert one.attrs["Omega_o"] == ens.attrs["Omega_o"] and one.attrs["R_o"] == 0.11   # the thresholds' attrs kept
    assert not [v for v in one.data_vars if str(v).startswith("field_")] and "r" not in one.coords
    two = E.seed_subset(ens, [1, 3])
    pair = np.array([G2[2], G2[1]])
    assert float(two["g2_mean"]) == pytest.approx(pair.mean(), rel=1e-14)
    assert float(two["g2_sd"]) == pytest.approx(pair.std(ddof=1), rel=1e-14)
    assert float(two["g2_se"]) == pytest.approx(pair.std(ddof=1) / math.sqrt(2), rel=1e-14)
    assert float(two["g2_run_se"]) == pytest.approx((G2_SE[2] + G2_SE[1]) / 2, rel=1e-14)
    assert int(two["g2_n"]) == 2 and two.attrs["single_seed"] == 0 and two.attrs["scenes"] == '["h1", "h3"]'
    np.testing.assert_allclose(two["R_c_z_mean"].values, [(0.068 + 0.072) / 2, 0.069], rtol=1e-14)
    assert two["R_c_z_n"].values.tolist() == [2, 1]
    assert int(two["gamma_dot_c_bound_any"]) == 1 and int(E.seed_subset(ens, [1, 2])["gamma_dot_c_bound_any"]) == 0
    assert float(ens["g2_mean"]) == WRONG and ens.attrs["n_seeds"] == 3             # the input is left as it was
    for bad in ([4], [1, 1], []):
        with pytest.raises(ValueError, match="seed_subset"):
            E.seed_subset(ens, bad)


def test_all_seeds_of_a_committed_ensemble_give_its_own_statistics():
    ens = open_output(COMMITTED, "ensemble")
    seeds = [int(s) for s in ens["seed"].values]
    again = E.seed_subset(ens, seeds)
    names = [str(v)[:-len("_per_seed")] for v in ens.data_vars
             if str(v).endswith("_per_seed") and f"{str(v)[:-len('_per_seed')]}_mean" in ens]
    assert len(names) > 60 and "R_c_z" in names and "g2" in names
    for name in names:
        for key in ("mean", "sd", "se", "n", "run_se"):
            np.testing.assert_allclose(again[f"{name}_{key}"].values, ens[f"{name}_{key}"].values, rtol=1e-12,
                                       atol=0, equal_nan=True, err_msg=f"{name}_{key}")
    reordered = E.seed_subset(ens, seeds[::-1])
    assert reordered["seed"].values.tolist() == seeds[::-1]
    assert float(reordered["surface_R_c_mean"]) == pytest.approx(float(ens["surface_R_c_mean"]), rel=1e-14)
