"""Fixtures for the analysis tests: synthetic snapshot datasets in the snapshot schema (in memory)."""
import math

import pytest

from analysis.synthetic import erf_velocity, make_scene_dict, make_synthetic_snapshots

OMEGA_O = 2 * math.pi * 0.01


@pytest.fixture
def scene():
    return make_scene_dict()


@pytest.fixture
def make_snapshots():
    """Factory fixture: ``make_snapshots(n_mobile, n_snapshots, **options)`` -> xarray Dataset."""
    def _make(n_mobile=5000, n_snapshots=4, **options):
        return make_synthetic_snapshots(n_mobile, n_snapshots, **options)
    return _make


@pytest.fixture
def erf_snapshots(make_snapshots):
    """Many equal particles (Sobol-placed, low discrepancy) with v_phi = r Omega_o (1/2 + 1/2 erf((r - R_c)/W)),
    R_c = 0.07 m, W = 0.015 m. Equal masses and low discrepancy remove the sampling noise of the cell means,
    so the test sees the derivative scheme, not the placement."""
    mono = make_scene_dict(radius_min=1e-3, radius_max=1e-3)  # equal masses: cell means are unweighted
    return make_snapshots(2 ** 17, 2, seed=3, sampling="sobol", scene=mono,
                          v_phi_fn=erf_velocity(OMEGA_O, 0.07, 0.015))


