"""Every figure function writes a non-empty PNG, PDF and caption, also with one mu missing or all-NaN data."""
import math

import numpy as np
import pytest

from analysis import figures as F
from analysis.synthetic import erf_velocity, make_scene_dict, make_synthetic_snapshots

from .figure_data import make_bands, make_ensemble, make_fields, make_scaling


def _check(paths):
    assert [p.suffix for p in paths] == [".png", ".pdf", ".rst"]
    for p in paths:
        assert p.exists() and p.stat().st_size > 0
    return paths[2].read_text()


@pytest.fixture(autouse=True)
def low_dpi(monkeypatch):
    """Same drawing code, fewer pixels: keeps the suite fast."""
    monkeypatch.setattr(F, "STYLE", dict(F.STYLE, **{"figure.dpi": 40, "savefig.dpi": 40}))


@pytest.fixture(scope="module")
def both():
    return ({0.0: make_fields(0.0, tau_over_p=0.14), 0.4: make_fields(0.4)},
            {0.0: make_bands(0.0, W=0.014), 0.4: make_bands(0.4)},
            {0.0: make_scaling(0.0, beta=2.2), 0.4: make_scaling(0.4)})


@pytest.mark.parametrize("case", ["both", "mu0_missing", "all_nan"])
def test_field_figures(tmp_path, both, case):
    fields, bands, scaling = both
    if case == "mu0_missing":
        fields, bands, scaling = ({0.4: d[0.4], 0.0: None} for d in (fields, bands, scaling))
    elif case == "all_nan":
        fields = {mu: make_fields(mu, all_nan=True) for mu in (0.0, 0.4)}
        bands = {mu: make_bands(mu, all_nan=True) for mu in (0.0, 0.4)}
        scaling = {mu: make_scaling(mu, all_nan=True) for mu in (0.0, 0.4)}
    caps = [_check(F.fig2(fields, tmp_path / "fig2")), _check(F.fig3(fields, bands, tmp_path / "fig3")),
            _check(F.fig4(fields, tmp_path / "fig4")), _check(F.fig5(fields, tmp_path / "fig5")),
            _check(F.fig6(fields, tmp_path / "fig6")), _check(F.fig_scaling(scaling, tmp_path / "fig_scaling"))]
    if case == "mu0_missing":
        assert all("no ringshear output passed in: μ = 0." in c for c in caps)
    if case == "both":
        assert "g2 = 1.100" in caps[0]
        assert "μ_eff = 0.3 " in caps[2]
        assert "excluded" in caps[5]  # H = 0.06 m: H/R_s > 0.6


def test_fig1_displacement_classes_and_seam(tmp_path):
    scene = make_scene_dict(mu=0.4, f_o=0.01)
    omega_o = 2 * math.pi * 0.01
    snaps = make_synthetic_snapshots(400, 2, scene=scene, dt=1.0, v_phi_fn=erf_velocity(omega_o, 0.07, 0.01))
    # move the particles rigidly by their v_phi over 1 s, across the seam of the 90 degree wedge
    pos = snaps["position"].values.copy()
    x, y, z = pos[0, :, 0], pos[0, :, 1], pos[0, :, 2]
    r, phi = np.hypot(x, y), np.arctan2(y, x)
    v = erf_velocity(omega_o, 0.07, 0.01)(r, z)
    phi1 = np.mod(phi + v / r * 1.0, math.pi / 2)
    pos[1, :, 0], pos[1, :, 1], pos[1, :, 2] = r * np.cos(phi1), r * np.sin(phi1), z
    snaps["position"] = (("time", "particle", "vec3"), pos)
    _, _, rate, dt = F.tangential_displacement_rate(snaps, delta_t=1.0)
    mobile = snaps["glued"].values == 0
    assert dt == 1.0
    assert np.allclose(rate, v[mobile], atol=1e-12)
    cap = _check(F.fig1({0.4: snaps}, tmp_path / "fig1"))
    assert "μ = 0: no run passed in" in cap and "≤ 0.5" in cap


def test_fig1_single_snapshot(tmp_path):
    snaps = make_synthetic_snapshots(100, 1)
    assert F.tangential_displacement_rate(snaps) is None
    assert "fewer than two snapshots" in _check(F.fig1({0.0: snaps}, tmp_path / "fig1"))


def test_make_figures_draws_every_workflow_figure(tmp_path, both):
    _, _, scaling = both
    ens = {"H0.037_mu0": make_ensemble(0.0, seeds=(1, 2), fields_kw={"tau_over_p": 0.14}),
           "H0.037_mu0.4": make_ensemble(0.4, seeds=(1, 2))}
    snaps = {"H0.037_mu0": make_synthetic_snapshots(100, 3)}  # mu = 0.4 has no snapshots: fig1 says so
    done = F.make_figures(ens, {f"mu{m:g}": scaling[m] for m in (0.0, 0.4)}, snaps, tmp_path / "figs")
    assert tuple(done) == F.WORKFLOW_FIGURES
    for name, paths in done.items():
        assert [p.suffix for p in paths] == [".png", ".pdf", ".rst"], name
        assert all(p.stat().st_size > 0 for p in paths)
    assert "μ = 0.4: no run passed in" in (tmp_path / "figs" / "fig1_snapshots.rst").read_text()
    for name in ("fig2_fabric", "fig3_strain_rate", "fig4_stress", "fig5_stress_ratio", "fig6_viscosity"):
        cap = (tmp_path / "figs" / f"{name}.rst").read_text()
        assert "averaged cell by cell over the seeds" in cap and "μ = 0.4: 2 seeds [1, 2]" in cap, name
    # captions are reStructuredText for snakemake --report: |tau| must not read as a substitution
    import re

    for name in done:
        assert re.search(r"(?<!\\)\|", (tmp_path / "figs" / f"{name}.rst").read_text()) is None, name


def test_displacement_rate_does_not_alias_when_particles_turn_more_than_half_the_wedge(tmp_path):
    """Omega dt over the whole delta_t exceeds Theta/2 (30 degree wedge, fast wall): the rate is still exact,
    because the increments of consecutive snapshots are unwrapped one by one."""
    scene = make_scene_dict()
    scene["geometry"]["wedge_angle_deg"] = 30.0
    wedge = math.radians(30.0)
    omega = 0.628  # rad/s: turns 0.628 rad > wedge/2 = 0.26 rad in 1 s
    n_snap = 21  # every 0.05 s
    snaps = make_synthetic_snapshots(200, n_snap, scene=scene, dt=0.05)
    pos = snaps["position"].values.copy()
    x0, y0 = pos[0, :, 0], pos[0, :, 1]
    r, phi0 = np.hypot(x0, y0), np.arctan2(y0, x0)
    for k in range(n_snap):
        phi = np.mod(phi0 + omega * 0.05 * k, wedge)
        pos[k, :, 0], pos[k, :, 1] = r * np.cos(phi), r * np.sin(phi)
        pos[k, :, 2] = pos[0, :, 2]
    snaps["position"] = (("time", "particle", "vec3"), pos)
    _, _, rate, dt = F.tangential_displacement_rate(snaps, delta_t=1.0)
    mobile = snaps["glued"].values == 0
    assert dt == pytest.approx(1.0)
    np.testing.assert_allclose(rate, (r * omega)[mobile], rtol=1e-9)
