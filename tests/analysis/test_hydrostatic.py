"""Engine + coarse-graining together: a settled frictionless packing at rest carries its own weight.

For frictionless walls the walls take no vertical load, so the vertical stress at height z equals the
weight of the material above per unit area: sigma_zz(z) = g * integral_z^top rho dz'. (The pressure
p = tr(sigma)/3 is not sigma_zz: the lateral stresses are K sigma_zz with K < 1.)
"""
import numpy as np
import pytest

from analysis.fields import ContinuumFields, FieldSettings
from simcore.geometry import GRAVITY_ACCELERATION
from simcore.prepare import prepare_packing
from simcore.scene import load_scene
from simcore.shear import run_shear

SCENE = {"name": "hydrostatic", "geometry": {"R_i": 0.01, "R_s": 0.022, "R_o": 0.03},
         "material": {"mu": 0.0}, "effects": {"rough_walls": False},
         "filling": {"n_mobile": 1500, "seed": 4}, "preparation": {"max_time": 0.5, "ke_ratio": 1.0e-3},
         "shear": {"f_o": 0.0, "duration": 0.04, "snapshot_interval": 0.01, "energy_interval": 0.01,
                   "checkpoint_interval": 1.0}}


@pytest.mark.slow
def test_settled_packing_vertical_stress_is_the_weight_above(tmp_path):
    sc = load_scene(SCENE)
    pack = prepare_packing(sc, tmp_path / "packing.nc", log=lambda *_: None)
    run = run_shear(sc, pack, tmp_path / "shear.nc", log=lambda *_: None)
    f = ContinuumFields(FieldSettings(dr=0.005, dz=0.004, t_start=0.0)).compute(run).to_dataset()
    rho = f["rho"].values            # (r, z), kg m-3
    szz = f["sigma_zz"].values       # (r, z), Pa, normal forces only, compressive positive
    z = f["z"].values
    dz = float(np.diff(z).mean())
    rho = np.nan_to_num(rho)
    above = np.cumsum(rho[:, ::-1], axis=1)[:, ::-1] - 0.5 * rho  # material above the cell centre
    weight = GRAVITY_ACCELERATION * above * dz
    top = f["surface_height"].values if "surface_height" in f else np.full(len(f["r"]), z.max())
    H = float(np.nanmedian(top))
    inner = slice(1, len(f["r"]) - 1)  # away from the cylinder walls
    sel = (z > 0.25 * H) & (z < 0.7 * H)
    ratio = np.nanmean(szz[inner][:, sel], axis=0) / np.nanmean(weight[inner][:, sel], axis=0)
    assert sel.sum() >= 2
    # cells two diameters high still feel the layering of the packing (particle-centre binning)
    np.testing.assert_allclose(ratio, 1.0, atol=0.10)
    assert np.mean(ratio) == pytest.approx(1.0, abs=0.05)
