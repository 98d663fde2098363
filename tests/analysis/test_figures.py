"""Every figure function writes a non-empty PNG, PDF and caption, also with one mu missing or all-NaN data."""
import math
from pathlib import Path

import matplotlib.pyplot as plt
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


# ----------------------------------------------------------------------------- layout: no text box overlaps another

OVERLAP_PT = 0.75   # tolerance: boxes may touch, 0.75 pt (1 px at 96 dpi) of overlap allowed


def _drawn_texts(fig):
    """(artist, window extent) of every Text the renderer actually draws with non-empty text: titles, axis and
    tick labels (only those of ticks in view: out-of-view ticks keep stale Text objects that are never drawn),
    legend texts, annotations. Recorded by wrapping ``Text.draw`` during one ``canvas.draw``."""
    import matplotlib.text as mtext

    drawn, original = [], mtext.Text.draw

    def record(self, renderer):
        original(self, renderer)
        if self.get_visible() and self.get_text().strip():
            drawn.append((self, self.get_window_extent(renderer)))

    mtext.Text.draw = record
    try:
        fig.canvas.draw()
    finally:
        mtext.Text.draw = original
    return drawn


def _hit(a, b, tol):
    return min(a.x1, b.x1) - max(a.x0, b.x0) > tol and min(a.y1, b.y1) - max(a.y0, b.y0) > tol


def _overlaps(fig):
    """What a referee would flag in the layout, as messages: two drawn texts of different artists whose boxes
    overlap by more than OVERLAP_PT in x and in y (tick labels of one axis included); a text of one axes (its
    labels, ticks, title) on the data area of another axes; a legend on any data area; a text outside the
    canvas. Data areas are the axes' patches (a polar sector's own extent)."""
    tol = OVERLAP_PT * fig.dpi / 72
    boxes = _drawn_texts(fig)
    renderer = fig.canvas.get_renderer()
    areas = [(ax, ax.patch.get_window_extent(renderer)) for ax in fig.axes if ax.get_visible()]
    owner = {id(t): ax for ax in fig.axes for t in ax.findobj(lambda o: hasattr(o, "get_text"))}  # Text.axes is
    # None for axis and tick labels
    bad = []
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1:]:
            if a is not b and _hit(ba, bb, tol):
                bad.append(f"{a.get_text()!r} overlaps {b.get_text()!r}")
        for ax, area in areas:
            mine = owner.get(id(a))
            if mine is not None and mine is not ax and _hit(ba, area, tol):
                bad.append(f"{a.get_text()!r} (of the axes {mine.get_title()!r}) lies on the axes {ax.get_title()!r}")
    W, H = fig.bbox.width, fig.bbox.height
    for a, ba in boxes:
        if ba.x0 < -tol or ba.y0 < -tol or ba.x1 > W + tol or ba.y1 > H + tol:
            bad.append(f"{a.get_text()!r} reaches outside the figure")
    legends = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    for leg in legends:
        lb = leg.get_window_extent(renderer)
        for ax, area in areas:
            if _hit(lb, area, tol):
                bad.append(f"legend {[t.get_text() for t in leg.get_texts()]} covers the axes {ax.get_title()!r}")
    return bad


def test_no_text_overlaps_in_any_figure_drawn_from_the_fixture(monkeypatch):
    """Every workflow figure, drawn once from the committed report fixture (the outputs of a real tiny run): no
    two text boxes overlap (matplotlib's own renderer extents), nothing leaves the canvas, no legend sits on
    the data. The figures are drawn, not saved (the saving is tested above and in test_report_fixture)."""
    from .fixture_data import ensemble_paths, scaling_paths, snapshot_paths

    problems = {}

    def check_instead_of_save(fig, stem, caption):
        problems[Path(stem).name] = _overlaps(fig)
        plt.close(fig)
        return [Path(stem).with_suffix(s) for s in (".png", ".pdf", ".rst")]

    monkeypatch.setattr(F, "_save", check_instead_of_save)
    F.make_figures(ensemble_paths(), scaling_paths(), snapshot_paths(), "unused")
    assert set(problems) == set(F.WORKFLOW_FIGURES)
    bad = [f"{name}: {p}" for name, ps in problems.items() for p in ps]
    assert not bad, "\n".join(bad)
