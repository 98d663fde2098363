"""Seed ensembles: per-seed values, mean, sd, across-seed SE = sd/sqrt(n), n and the mean within-run SE,
on synthetic runs with a known mean and scatter; fields averaged cell by cell; one seed works and is flagged."""
import json
import math

import numpy as np
import pytest

from analysis import ensemble as E
from analysis.files import open_output
from simcore.ncio import provenance_attrs, write_dataset_atomic

from .figure_data import make_bands, make_ensemble, make_fields

SEEDS = (3, 5, 7, 11)
R_C = np.array([0.0700, 0.0712, 0.0691, 0.0705])
TAU_OVER_P = np.array([0.30, 0.32, 0.28, 0.34])


@pytest.fixture(scope="module")
def runs():
    fields = [make_fields(0.4, tau_over_p=t, packing_seed=s, seed=s) for t, s in zip(TAU_OVER_P, SEEDS, strict=True)]
    bands = [make_bands(0.4, R_c=r, packing_seed=s, z=fields[0]["z"].values) for r, s in zip(R_C, SEEDS, strict=True)]
    return bands, fields


@pytest.fixture(scope="module")
def ens(runs):
    return E.ensemble_dataset(*runs)


def test_statistics_over_seeds_are_the_known_mean_and_scatter(ens):
    assert ens["seed"].values.tolist() == list(SEEDS) and int(ens["n_seeds"]) == 4
    np.testing.assert_array_equal(ens["surface_R_c_per_seed"].values, R_C)
    assert float(ens["surface_R_c_mean"]) == pytest.approx(R_C.mean(), rel=1e-12)
    assert float(ens["surface_R_c_sd"]) == pytest.approx(R_C.std(ddof=1), rel=1e-12)
    assert float(ens["surface_R_c_se"]) == pytest.approx(R_C.std(ddof=1) / 2, rel=1e-12)
    assert int(ens["surface_R_c_n"]) == 4
    assert float(ens["surface_R_c_run_se"]) == pytest.approx(np.mean(0.01 * R_C), rel=1e-12)  # make_bands: 1 %
    # a field-derived quantity, measured per seed: the band's |tau|/p
    np.testing.assert_allclose(ens["tau_over_p_per_seed"].values, TAU_OVER_P, rtol=1e-12)
    assert float(ens["tau_over_p_se"]) == pytest.approx(TAU_OVER_P.std(ddof=1) / 2, rel=1e-9)
    st = E.stat(ens, "tau_over_p")
    assert st.across_seeds and st.n == 4 and st.se == pytest.approx(TAU_OVER_P.std(ddof=1) / 2, rel=1e-9)
    assert float(ens["H_measured_mean"]) == pytest.approx(0.037)
    assert float(ens["viscosity_I_exponent_joint_n"]) == 4


def test_fields_are_averaged_cell_by_cell(ens, runs):
    _, fields = runs
    taus = np.stack([f["tau"].values for f in fields])
    np.testing.assert_allclose(ens["field_tau_mean"].values, taus.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(ens["field_tau_se"].values, taus.std(axis=0, ddof=1) / 2, rtol=1e-9, atol=1e-15)
    assert (ens["field_tau_n"].values == 4).all()
    view = E.fields_view(ens)
    np.testing.assert_allclose(view["tau"].values, taus.mean(axis=0), rtol=1e-12)
    assert view.attrs["ensemble_n_seeds"] == 4 and view.attrs["R_o"] == fields[0].attrs["R_o"]
    bands = E.bands_view(ens)
    assert float(bands["surface_R_c"]) == pytest.approx(R_C.mean()) and int(bands["surface_usable"]) == 1


def test_unusable_fits_are_left_out_of_the_band_statistics(runs):
    bands, fields = runs
    bad = bands[1].copy(deep=True)
    bad["surface_usable"] = bad["surface_usable"] * 0
    ens = E.ensemble_dataset([bands[0], bad, *bands[2:]], fields)
    keep = R_C[[0, 2, 3]]
    assert int(ens["surface_R_c_n"]) == 3 and math.isnan(float(ens["surface_R_c_per_seed"][1]))
    assert float(ens["surface_R_c_mean"]) == pytest.approx(keep.mean())
    assert float(ens["surface_R_c_se"]) == pytest.approx(keep.std(ddof=1) / math.sqrt(3))


def test_one_seed_gives_nan_across_seed_se_and_says_so():
    ens = make_ensemble(seeds=(2,))
    assert ens.attrs["single_seed"] == 1 and "understates" in ens.attrs["se_note"]
    assert math.isnan(float(ens["surface_R_c_se"])) and math.isnan(float(ens["surface_R_c_sd"]))
    st = E.stat(ens, "surface_R_c")
    assert not st.across_seeds and st.n == 1 and st.se == pytest.approx(0.01 * 0.07)
    assert "within-run" in st.source
    view = E.fields_view(ens)
    assert np.isfinite(view["nu_se"].values).any()           # the within-run SE where one seed has the cell


def test_seeds_must_differ_and_share_the_scene(runs):
    bands, fields = runs
    with pytest.raises(ValueError, match="repeat"):
        E.ensemble_dataset([bands[0], bands[0]], [fields[0], fields[0]])
    with pytest.raises(ValueError, match="mu"):
        E.ensemble_dataset([bands[0], make_bands(0.0, packing_seed=9)], [None, None])
    with pytest.raises(ValueError, match="one of each"):
        E.ensemble_dataset(bands, fields[:2])
    with pytest.raises(ValueError, match="cell centres"):
        E.ensemble_dataset([make_bands(0.4, packing_seed=1)], [fields[0]])


def test_compute_ensemble_writes_the_schema_file(tmp_path, runs):
    bands, fields = runs
    paths = []
    for i, (b, f) in enumerate(zip(bands[:2], fields[:2], strict=True)):
        pb = write_dataset_atomic(b.drop_attrs(), tmp_path / f"b{i}.nc", provenance_attrs("bands", b.attrs["scene"]))
        pf = write_dataset_atomic(f.drop_attrs(), tmp_path / f"f{i}.nc", provenance_attrs("fields", f.attrs["scene"]))
        for p, src in ((pb, b), (pf, f)):    # the attributes the analysis reads, as the pipeline writes them
            import netCDF4
            with netCDF4.Dataset(p, "a") as nc:
                nc.setncatts({k: v for k, v in src.attrs.items() if k != "scene"})
        paths.append((pb, pf))
    out = E.compute_ensemble([p for p, _ in paths], [q for _, q in paths], tmp_path / "ens.nc", config_hash="abc")
    ds = open_output(out, "ensemble")
    assert ds.attrs["schema_name"] == "ringshear.ensemble" and json.loads(ds.attrs["seeds"]) == list(SEEDS[:2])
    assert float(ds["surface_R_c_mean"]) == pytest.approx(R_C[:2].mean())
    for name in ds.data_vars:
        assert ds[name].attrs.get("units") is not None and ds[name].attrs.get("long_name"), name


#: fields the ensemble averages that a run may lack (spin without rotation; d1, d2, theta, stresses in old files)
OPTIONAL = ("spin_r", "spin_z", "d1", "d2", "theta", "sigma_rphi", "sigma_zphi")


def _without(ds, names=OPTIONAL):
    return ds.drop_vars([n for base in names for n in (base, base + "_se") if n in ds])


def test_seed_quantities_give_every_row_and_the_bands_ones_without_fields(runs):
    bands, fields = runs
    q = E.seed_quantities(bands[0], _without(fields[0]))
    assert set(q) == set(E.ENSEMBLE_SCALARS)
    for name in ("tau_over_p_unmasked", "band_cells_unmasked", "nu_dz_slope", "p_dz_slope", "C_window_mean",
                 "viscosity_column_slope", "shift_fraction_half_height", "surface_dip"):
        assert np.isfinite(q[name][0]), name
    assert q["tau_over_p"][0] == pytest.approx(TAU_OVER_P[0])               # the masked band of make_fields
    assert q["band_cells"][0] < q["band_cells_unmasked"][0]                  # the mask leaves cells out
    for name in ("spin_gamma_angle_deg", "stress_strain_angle_deg", "tilt_band_deg", "stationary",
                 "surface_R_c_drift"):                                        # no spin, d1, theta, drift here
        assert math.isnan(q[name][0]), name
    bare = E.seed_quantities(bands[0], None)
    assert bare["shift_fraction_half_height"][0] == pytest.approx(1.0)      # R_c(z) = surface R_c everywhere
    assert math.isnan(bare["surface_dip"][0]) and math.isnan(bare["nu_dz_slope"][0])


def test_fields_a_seed_lacks_average_over_the_seeds_that_have_them(runs):
    bands, fields = runs
    with_spin = _without(fields[0])
    for name in ("spin_r", "spin_z", "d1", "d2", "theta"):
        with_spin[name] = with_spin["nu"] * 0 + 0.01
        with_spin[name + "_se"] = with_spin["nu"] * 0 + 0.001
    ens = E.ensemble_dataset(bands[:2], [with_spin, _without(fields[1])])
    assert (ens["field_spin_r_n"].values == 1).all() and np.allclose(ens["field_spin_r_mean"].values, 0.01)
    assert np.allclose(ens["field_spin_r_run_se"].values, 0.001)
    assert (ens["field_sigma_rphi_n"].values == 0).all() and np.isnan(ens["field_sigma_rphi_mean"].values).all()
    view = E.fields_view(ens)
    assert np.allclose(view["theta"].values, 0.01) and np.allclose(view["theta_se"].values, 0.001)
