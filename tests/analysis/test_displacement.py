"""Fig. 1's r dphi/dt (analysis.figures) is simcore.azimuth's: right where one difference over delta_t aliases."""
import json
import math

import numpy as np
import xarray as xr

from analysis.figures import tangential_displacement_rate


def test_fig1_rate_sums_the_unwrapped_increments():
    wedge, step, dt, n = math.radians(30.0), math.radians(10.0), 0.25, 5     # 40 deg over delta_t = 1 s
    phi = np.mod(np.array([0.02, 0.4])[None, :] + step * np.arange(n)[:, None], wedge)
    pos = np.stack([0.1 * np.cos(phi), 0.1 * np.sin(phi), np.full_like(phi, 0.01)], axis=-1)
    ds = xr.Dataset({"position": (("time", "particle", "vec3"), pos), "radius": ("particle", [1e-3, 1e-3]),
                     "glued": ("particle", np.zeros(2, np.int8))}, coords={"time": dt * np.arange(n)})
    ds.attrs["scene"] = json.dumps({"geometry": {"wedge_angle_deg": 30.0}})
    p1, radius, rate, used = tangential_displacement_rate(ds, delta_t=1.0)
    assert used == 1.0 and np.allclose(p1, pos[-1])
    assert np.allclose(rate, 0.1 * 4 * step / 1.0)      # one difference over 1 s would give 0.1 * 10 deg
