"""Every figure function writes a non-empty PNG, PDF and caption, also with one mu missing or all-NaN data."""
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from analysis import figure_style as FS, figures as F, figures_band as FB
from analysis.synthetic import erf_velocity, make_scene_dict, make_synthetic_snapshots

from .figure_data import make_bands, make_ensemble, make_fields, make_scaling


def _check(paths):
    assert [p.suffix for p in paths] == [".png", ".pdf", ".rst"]
    for p in paths:
        assert p.exists() and p.stat().st_size > 0
    return paths[2].read_text()


LOW_DPI = 40   # dpi of the figures drawn here (analysis.figure_style.STYLE patched: every figure reads it)


@pytest.fixture(autouse=True)
def low_dpi(monkeypatch):
    """Same drawing code, fewer pixels: keeps the suite fast."""
    monkeypatch.setattr(FS, "STYLE", dict(FS.STYLE, **{"figure.dpi": LOW_DPI, "savefig.dpi": LOW_DPI}))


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
            _check(F.fig6(fields, tmp_path / "fig6")), _check(FB.fig_scaling(scaling, tmp_path / "fig_scaling"))]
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
        width_px = int.from_bytes(paths[0].read_bytes()[16:20], "big")   # the PNG's IHDR
        assert width_px == round(FS.PAGE_WIDTH * LOW_DPI), name   # the patched style reaches every figure
    assert "μ = 0.4: no run passed in" in (tmp_path / "figs" / "fig1_snapshots.rst").read_text()
    for name in ("fig3b_shear_planes", "fig4_stress", "fig5_stress_ratio"):   # the band: in_band's cells
        cap = (tmp_path / "figs" / f"{name}.rst").read_text()
        assert ("analysis.paper_measures.in_band: γ̇ above the threshold 0.02 s-1 (times f_o/0.01 s-1) and at "
                "least 7 mm below the local free surface, 10 mm from both cylinders and 5 mm above the bottom "
                "(times R_o/0.110)") in cap, name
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

    monkeypatch.setattr(FS, "_save", check_instead_of_save)
    F.make_figures(ensemble_paths(), scaling_paths(), snapshot_paths(), "unused")
    assert set(problems) == set(F.WORKFLOW_FIGURES)
    bad = [f"{name}: {p}" for name, ps in problems.items() for p in ps]
    assert not bad, "\n".join(bad)


# ----------------------------------------------------------------------------- Fig. 3b: shear planes

def _recording_save(monkeypatch):
    """Make the figures' ``_save`` record each figure's axes (by stem name) before saving as usual."""
    seen, save = {}, FS._save

    def record(fig, stem, caption):
        seen[Path(stem).name] = fig.axes
        return save(fig, stem, caption)

    monkeypatch.setattr(FS, "_save", record)
    return seen


def _segment_angles_deg(collection):
    """Angles (degrees, mod 180) and centres of a LineCollection's segments."""
    seg = np.array(collection.get_segments())
    d = seg[:, 1] - seg[:, 0]
    return np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 180.0, seg.mean(axis=1)


def _collections(ax, label):
    from matplotlib.collections import LineCollection

    return [c for c in ax.collections if isinstance(c, LineCollection) and c.get_label() == label]


def test_shear_normal_is_the_gradient_direction():
    theta = np.radians([0.0, 30.0, 90.0, 150.0, -40.0])
    g = np.array([0.1, 2.0, 0.5, 1.0, 0.3])
    cr, cz = FB.shear_normal(g * np.cos(theta), g * np.sin(theta))
    np.testing.assert_allclose(np.arctan2(cz, cr), theta, atol=1e-12)
    np.testing.assert_allclose(np.hypot(cr, cz), 1.0)
    up = theta >= 0   # where d2 >= 0 it is the paper's arccos(d1/gamma_dot)
    np.testing.assert_allclose(np.arccos(cr[up]), np.arccos(np.cos(theta[up])))
    assert np.isnan(FB.shear_normal([0.0, np.nan], [0.0, 1.0])[0]).all()


def test_axis_segments_are_centred_and_of_the_given_length():
    seg = FB.axis_segments([0.05, 0.06, 0.07], [0.01, 0.02, 0.03], [3.0, np.nan, 0.0], [4.0, 1.0, 2.0], 0.002)
    assert seg.shape == (2, 2, 2)   # the NaN axis is left out
    np.testing.assert_allclose(seg.mean(axis=1), [[0.05, 0.01], [0.07, 0.03]])
    np.testing.assert_allclose(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1), 0.002)
    np.testing.assert_allclose(seg[0, 1] - seg[0, 0], [0.0012, 0.0016])


def test_fig3b_draws_the_normals_of_the_band_cells_and_the_spin_with_friction(tmp_path, monkeypatch):
    from analysis.paper_measures import in_band

    from .figure_data import shear_tilt

    seen = _recording_save(monkeypatch)
    fields = {mu: make_fields(mu, nr=16, nz=10) for mu in (0.0, 0.4)}
    cap = _check(FB.fig3b(fields, {mu: make_bands(mu) for mu in (0.0, 0.4)}, tmp_path / "fig3b"))
    for ax, mu in zip(seen["fig3b"], (0.0, 0.4), strict=True):
        ds = fields[mu]
        (normals,) = _collections(ax, "γ̂: shear-plane normal")
        angle, centre = _segment_angles_deg(normals)
        assert angle.size == int(in_band(ds).sum()) > 0
        np.testing.assert_allclose(angle, np.degrees(shear_tilt(centre[:, 1], 0.037)), atol=1e-6)
        spins = _collections(ax, "mean spin direction")
        if mu == 0.0:
            assert not spins   # no rotation without friction
        else:
            s_angle, s_centre = _segment_angles_deg(spins[0])
            np.testing.assert_allclose(s_centre, centre)
            np.testing.assert_allclose(s_angle, (angle + 90.0) % 180.0, atol=1e-6)   # the fixture's spin_offset
        assert ax.get_aspect() == 1.0   # angles read true
    assert "angle between spin and γ̂: median 90°" in cap and "(threshold 0.02 s-1)" in cap


def test_fig3b_uses_the_averaged_gradient_not_the_averaged_angle(tmp_path, monkeypatch):
    """Seeds of gamma_dot 1 at theta = 0 and 0.1 at 90 degrees: the mean gradient is (0.55, 0.05), at 5.2
    degrees; the mean of the angles (45 degrees) is what a view's theta would hold."""
    seen = _recording_save(monkeypatch)
    ds = make_fields(0.0, nr=12, nz=8)
    band = np.isfinite(ds["gamma_dot"].values)
    ds["d1"] = (("r", "z"), np.where(band, 0.55, np.nan))
    ds["d2"] = (("r", "z"), np.where(band, 0.05, np.nan))
    ds["theta"] = (("r", "z"), np.full(band.shape, math.pi / 4))
    _check(FB.fig3b({0.0: ds}, {}, tmp_path / "fig3b"))
    (normals,) = _collections(seen["fig3b"][0], "γ̂: shear-plane normal")
    np.testing.assert_allclose(_segment_angles_deg(normals)[0], math.degrees(math.atan2(0.05, 0.55)))


def test_fig3b_without_d1_d2_is_written_empty_and_says_why(tmp_path):
    fields = {mu: make_fields(mu, nr=10, nz=6).drop_vars(["d1", "d2", "d1_se", "d2_se"]) for mu in (0.0, 0.4)}
    cap = _check(FB.fig3b(fields, {}, tmp_path / "fig3b"))
    assert "not drawn, the fields hold no averaged d1, d2" in cap and "μ = 0, μ = 0.4" in cap


# ----------------------------------------------------------------------------- Fig. 8: convergence

@pytest.fixture(scope="module")
def windowed():
    from .figure_data import with_windows

    return {"H0.037_mu0": with_windows(make_ensemble(0.0, seeds=(1, 2), fields=False)),
            "H0.037_mu0.4": with_windows(make_ensemble(0.4, seeds=(1, 2), fields=False)),
            "H0.02_mu0.4": with_windows(make_ensemble(0.4, seeds=(1, 2), fields=False, fill_height=0.02)),
            # configured deeper, measured shallower: the deepest is the highest measured H
            "H0.06_mu0.4": with_windows(make_ensemble(0.4, seeds=(1, 2), fields=False, fill_height=0.06,
                                                      height_measured=0.04)),
            "H0.05_mu0.4": with_windows(make_ensemble(0.4, seeds=(4, 5, 6), fields=False, fill_height=0.05,
                                                      R_c=0.06))}


def test_convergence_picks_each_mus_reference_and_deepest_measured_height(windowed):
    assert FB.convergence_ensembles(windowed) == {"H0.037_mu0": "reference, deepest", "H0.037_mu0.4": "reference",
                                                 "H0.05_mu0.4": "deepest"}


def test_fig8_draws_every_seed_over_the_sub_windows(tmp_path, monkeypatch, windowed):
    seen = _recording_save(monkeypatch)
    roles = FB.convergence_ensembles(windowed)
    cap = _check(FB.fig8({k: windowed[k] for k in roles}, tmp_path / "fig8", roles=roles))
    a, b = seen["fig8"]
    for ax, p in ((a, "R_c"), (b, "W")):
        lines = [c.lines[0] for c in ax.containers]
        assert len(lines) == 2 + 2 + 3   # one line per seed
        ds = windowed["H0.05_mu0.4"]
        mid = 0.5 * (ds["window_t0"].values + ds["window_t1"].values)
        for line in lines:
            np.testing.assert_allclose(line.get_xdata(), mid)
        ys = np.array([line.get_ydata() for line in lines[-3:]], float)   # the deepest, drawn last
        usable = ds["surface_usable_t_per_seed"].values > 0
        assert not usable.all()   # the first seed's first window: unusable, left out
        np.testing.assert_allclose(ys, np.where(usable, ds[f"surface_{p}_t_per_seed"].values, np.nan))
        assert [line.get_linestyle() for line in lines] == ["-"] * 4 + ["--"] * 3
        (span,) = [pt for pt in ax.patches]
        np.testing.assert_allclose(span.get_x(), 1.5)   # the averaging window: the last 3 of 6 windows of 3 s
        np.testing.assert_allclose(span.get_width(), 1.5)
    assert "H0.05_mu0.4 (μ = 0.4, measured H = 0.05 m, deepest): seeds [4, 5, 6]" in cap
    assert "R_c drift over the averaging window per seed: seed 4: 0.0001 ± 5e-05 m, seed 5: 0.0002" in cap
    assert "W drift over the averaging window per seed: seed 4: 5e-05 ± 2.5e-05 m" in cap


def test_fig8_without_per_window_fits_is_written_empty_and_says_why(tmp_path, windowed):
    old = {"H0.037_mu0.4": make_ensemble(0.4, seeds=(1, 2), fields=False)}
    cap = _check(FB.fig8(old, tmp_path / "fig8"))
    assert "not drawn, no per-window surface fits in the ensemble" in cap and "H0.037_mu0.4" in cap
    assert "mid time" not in cap   # nothing drawn is described
    mixed = dict(old, H0_mu0=windowed["H0.037_mu0"])
    cap = _check(FB.fig8(mixed, tmp_path / "fig8_mixed"))
    assert "H0_mu0 (μ = 0" in cap and "no per-window surface fits in the ensemble (made before" in cap


def test_make_figures_draws_convergence_of_all_ensembles(tmp_path, windowed):
    done = F.make_figures(windowed, {}, {}, tmp_path, names=("fig8_convergence",))
    cap = done["fig8_convergence"][2].read_text()
    assert "H0.05_mu0.4" in cap and "H0.037_mu0.4" in cap and "H0.02_mu0.4" not in cap and "H0.06_mu0.4" not in cap


def test_make_figures_draws_the_shear_planes_from_the_seed_averaged_fields(tmp_path):
    ens = {f"H0.037_mu{m:g}": make_ensemble(m, seeds=(1, 2), fields_kw={"nr": 12, "nz": 8}) for m in (0.0, 0.4)}
    cap = F.make_figures(ens, {}, {}, tmp_path, names=("fig3b_shear_planes",))["fig3b_shear_planes"][2].read_text()
    assert "averaged cell by cell over the seeds" in cap and "μ = 0.4: 2 seeds [1, 2]" in cap
    assert "angle between spin and γ̂: median 90°" in cap and "not drawn" not in cap
