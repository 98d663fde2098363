"""The one energy balance of a run (simcore.energy): W = D + dE, its residual relative to the largest term."""
import math

import numpy as np
import pytest

from simcore.energy import ENERGY_SERIES, energy_balance, has_energy_records


def test_energy_balance_is_relative_to_the_largest_of_W_D_and_dE():
    """A short run at the paper's size: W = 6.6e-6 J, D = 9.6e-5 J, dE = -8.8e-5 J (residual ~1.5 % of D,
    not 0.2 of W)."""
    zero = np.zeros(3)
    ds = {"kinetic_energy": np.array([1.0e-4, 5.0e-5, 2.0e-5]), "potential_energy": zero,
          "elastic_energy": np.array([0.0, 0.0, -8.0e-6]), "wall_work": np.array([0.0, 3.0e-6, 6.6e-6]),
          "dissipated_energy": np.array([0.0, 5.0e-5, 9.6e-5])}
    W, D, dE, res = energy_balance(ds)
    assert (W, D, dE) == pytest.approx((6.6e-6, 9.6e-5, -8.8e-5))
    assert res == pytest.approx(abs(6.6e-6 - 9.6e-5 + 8.8e-5) / 9.6e-5)
    # a long run, where W dominates, keeps the residual relative to W
    ds["wall_work"] = np.array([0.0, 1.0e-3, 2.0e-3])
    assert energy_balance(ds)[3] == pytest.approx(abs(2.0e-3 - 9.6e-5 + 8.8e-5) / 2.0e-3)
    assert np.isnan(energy_balance({k: np.zeros(2) for k in ds})[3])


def test_energy_balance_over_a_time_window():
    """Between the first record and the last at energy_time <= t_max; W dominates: relative to W."""
    t = np.array([0.0, 1.0, 2.0])
    w = np.array([0.0, 5.0, 10.0])
    d = np.array([0.0, 4.0, 8.0])
    e = np.array([1.0, 1.5, 2.5])        # dE = 1.5: |10 - 8 - 1.5| / 10 = 0.05
    z = np.zeros(3)
    records = {"energy_time": t, "kinetic_energy": e, "potential_energy": z, "elastic_energy": z, "wall_work": w,
               "dissipated_energy": d}
    assert has_energy_records(records) and set(records) == set(ENERGY_SERIES)
    assert energy_balance(records) == pytest.approx((10.0, 8.0, 1.5, 0.05))
    assert energy_balance(records, t_max=1.0).residual == pytest.approx(abs(5 - 4 - 0.5) / 5)
    assert math.isnan(energy_balance(records, t_max=0.5).residual)  # one record: no balance
    assert not has_energy_records({k: v for k, v in records.items() if k != "wall_work"})
