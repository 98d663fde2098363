"""simcore.azimuth: r dphi/dt across the wedge's periodic seam, where one difference aliases."""
import math

import numpy as np
import pytest

from simcore import azimuth
from simcore.vtk_export import displacement_rate as vtk_rate

WEDGE = math.radians(30.0)


def turning(phi0, dphi, n, r=0.1, wedge=WEDGE):
    """(n, particles, 3) positions of particles turning by dphi per snapshot, stored inside the wedge."""
    phi = np.mod(np.asarray(phi0)[None, :] + dphi * np.arange(n)[:, None], wedge)
    return np.stack([r * np.cos(phi), r * np.sin(phi), np.zeros_like(phi)], axis=-1)


def test_sum_of_increments_is_right_where_one_difference_aliases():
    # 10 deg per snapshot: 20 deg from i-1 to i+1 is more than half the 30 deg wedge
    step, dt = math.radians(10.0), 0.5
    pos, t = turning([0.001, 0.2, 0.5], step, 3), np.array([0.0, dt, 2 * dt])
    one = np.arctan2(pos[2, :, 1], pos[2, :, 0]) - np.arctan2(pos[0, :, 1], pos[0, :, 0])
    one -= WEDGE * np.round(one / WEDGE)                # the single wrapped difference: -10 deg, wrong
    assert np.allclose(one, -math.radians(10.0))
    assert np.allclose(azimuth.azimuth_change(pos, WEDGE), 2 * step)
    expected = 0.1 * step / dt
    assert np.allclose(azimuth.displacement_rate(pos, t, WEDGE, at=1), expected)
    assert np.allclose(vtk_rate(pos, t, 1, WEDGE), expected)          # the VTK export: central, summed
    assert np.allclose(vtk_rate(pos, t, 0, WEDGE), expected)          # one-sided at the ends
    assert np.allclose(vtk_rate(pos, t, 2, WEDGE), expected)


def test_backwards_and_across_the_seam():
    pos = turning([0.01, 0.3], -math.radians(12.0), 6)
    t = np.linspace(0.0, 1.0, 6)
    assert np.allclose(azimuth.displacement_rate(pos, t, WEDGE), 0.1 * 5 * -math.radians(12.0) / 1.0)


def test_shapes_are_checked():
    with pytest.raises(ValueError, match="positions"):
        azimuth.azimuth_change(np.zeros((1, 3, 3)), WEDGE)
    with pytest.raises(ValueError, match="times"):
        azimuth.displacement_rate(np.zeros((3, 2, 3)), [0.0, 1.0], WEDGE)
