"""The shear band's own figures drawn from ringshear outputs: its shear planes (Fig. 3b, paper section 3), the
scaling of its surface centre and width with the fill height (Fig. 7, ``fig_scaling``) and the convergence of
its surface fits in time (Fig. 8).

Contract: as :mod:`analysis.figures` (which draws the paper's Figs. 1-6 and whose ``make_figures`` calls these):
one function per figure, ``figN(data_by_mu, stem, ...)``, each writing ``<stem>.png``, ``<stem>.pdf`` and the
caption ``<stem>.rst`` and returning those three paths; a missing mu or ensemble is left out and named in the
caption, a panel without finite data drawn empty with a note. The look and the saving are
:mod:`analysis.figure_style`'s, read from it at each call (``FS.STYLE``, ``FS._save``), so that one change
there (a test's lower dpi) reaches every figure.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from . import figure_style as FS  # noqa: E402  (STYLE and _save read at each call)
from .claim_measures import axis_angle_deg  # noqa: E402
from .figure_style import (  # noqa: E402  (the figures' shared style and helpers)
    PAGE_WIDTH, LAW_COLOR, SHEAR_NORMAL_COLOR, SPIN_COLOR, BAND_CENTRE_COLOR,
    FADED_ALPHA, WINDOW_SHADE_COLOR, ROLE_LINESTYLES, BAND_CELLS_TEXT, subplots, legend_outside, marker_proxy,
    _color, _marker, _by_mu, _missing_text, _ensemble_note, _empty, _settle, _rate_class_scatter,
)
from .files import cell_values, fill_height_of, mu_of, open_output  # noqa: E402
from .paper import PAPER_MU, PAPER_R_O, band_threshold  # noqa: E402
from .paper_measures import in_band, reference_scenes  # noqa: E402

# ----------------------------------------------------------------------------- Fig. 3b

#: the fields Fig. 3b reads beside gamma_dot: the velocity gradient of eq. (3) and the mean spin
SHEAR_PLANE_FIELDS = ("d1", "d2")
SPIN_FIELDS = ("spin_r", "spin_z")


def shear_normal(d1, d2) -> tuple[np.ndarray, np.ndarray]:
    """Unit normal (cos theta, sin theta) of the shear planes in the (r, z) plane (1), theta = arctan2(d2, d1).

    (d1, d2) (s-1) is the gradient of eq. (3), gamma_dot = |(d1, d2)|; theta equals the paper's
    arccos(d1/gamma_dot) where d2 >= 0 and keeps the sign of the tilt where d2 < 0. Fed with seed-averaged d1, d2,
    so that no angles are averaged. NaN where gamma_dot is 0 or not finite."""
    d1, d2 = np.asarray(d1, float), np.asarray(d2, float)
    g = np.hypot(d1, d2)
    ok = np.isfinite(g) & (g > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ok, d1 / g, np.nan), np.where(ok, d2 / g, np.nan)


def axis_segments(r, z, ur, uz, length: float) -> np.ndarray:
    """(n, 2, 2) segments of ``length`` (m) centred on the points (r, z) (m) along the axes (ur, uz) (any
    length; normalised here), points with a zero or non-finite axis left out: lines, not arrows."""
    r, z, ur, uz = (np.asarray(x, float).ravel() for x in (r, z, ur, uz))
    n = np.hypot(ur, uz)
    ok = np.isfinite(r) & np.isfinite(z) & np.isfinite(n) & (n > 0)
    half = 0.5 * length * np.column_stack([ur[ok], uz[ok]]) / n[ok, None]
    centre = np.column_stack([r[ok], z[ok]])
    return np.stack([centre - half, centre + half], axis=1)


def _cell_length(ds) -> float:
    """The smaller grid spacing of r and z (m): the scale of Fig. 3b's segments."""
    steps = [float(np.min(np.diff(ds[k].values))) for k in ("r", "z") if ds.sizes.get(k, 0) > 1]
    return min(steps) if steps else 1e-3


def _z_top(fields, bands) -> float:
    """Top of the (r, z) panels (m): the highest cell edge of the fields, else the highest fitted height."""
    tops = [float(z.max() + 0.5 * (np.min(np.diff(z)) if z.size > 1 else 0.0))
            for z in (ds["z"].values for ds in fields.values()) if z.size]
    tops += [float(bd["z"].values.max()) for bd in bands.values() if bd.sizes.get("z")]
    return max(tops or [0.04])


def fig3b(fields_by_mu, bands_by_mu, stem) -> list[Path]:
    """Fig. 3b (paper section 3, eq. 3): the shear planes. Per mu, on the band cells (``in_band``), the unit
    normal of the shear planes (``shear_normal`` of the averaged d1, d2) as segments, for mu > 0 the mean spin
    direction (spin_r, spin_z) as a second set; behind them the strain-rate classes of Fig. 3, faded, and the
    band centre R_c(z) of the usable fits; r and z to the same scale. A mu whose fields lack d1, d2 (an
    ensemble made before they were averaged) is drawn empty and named in the caption."""
    fields, bands = _by_mu(fields_by_mu, "fields"), _by_mu(bands_by_mu, "bands")
    mus = sorted(set(fields) | set(bands) | set(PAPER_MU))
    geo = next(iter(fields.values()), None)
    attrs = geo.attrs if geo is not None else {}
    R_i, R_o = float(attrs.get("R_i", 0.0147)), float(attrs.get("R_o", PAPER_R_O))
    z_top = _z_top(fields, bands)
    col = (PAGE_WIDTH - 0.5) / len(mus)   # in: a column's data width, less the tick labels
    notes, skipped = [], []
    with plt.rc_context(FS.STYLE):
        fig = plt.figure(figsize=(PAGE_WIDTH, col * z_top / (R_o - R_i) + 1.0), layout="compressed")
        fig.get_layout_engine().set(w_pad=2 / 72, h_pad=2 / 72, wspace=0.05, hspace=0.02)
        axes, first = [], None
        for j, mu in enumerate(mus):
            ax = fig.add_subplot(1, len(mus), j + 1, sharey=first)
            first = first or ax
            axes.append(ax)
            ax.set(xlabel="r / m", title=f"μ = {mu:g}", aspect="equal", xlim=(R_i, R_o), ylim=(0.0, z_top))
            ax.xaxis.set_major_locator(plt.MaxNLocator(5, steps=[1, 2, 2.5, 5, 10]))
            ax.yaxis.set_major_locator(plt.MaxNLocator(4))
            if j == 0:
                ax.set_ylabel("z / m")
            else:
                ax.tick_params(labelleft=False)
            ds, bd = fields.get(mu), bands.get(mu)
            if ds is None:
                _empty(ax, "no run passed in")
                continue
            if any(f not in ds for f in SHEAR_PLANE_FIELDS):
                _empty(ax, "no averaged d1, d2")
                skipped.append(mu)
                continue
            note = _draw_shear_planes(ax, ds, bd, mu)
            notes.append(f"μ = {mu:g}: {note}")
        legend_outside(fig, axes, 4)
        if skipped:
            notes.append("not drawn, the fields hold no averaged d1, d2 (an ensemble made before they were kept; "
                         "rerun the ensemble stage): " + ", ".join(f"μ = {m:g}" for m in skipped))
        caption = ("Shear planes (paper section 3, after eq. 3): black segments, the unit normal of the shear "
                   "planes γ̂ = (cos θ, sin θ) in the (r, z) plane with θ = arctan2(d2, d1) recomputed from the "
                   "seed-averaged d1, d2 (so that no angles are averaged; the paper's θ = arccos(d1/γ̇) where "
                   "d2 ≥ 0), on " + BAND_CELLS_TEXT + " (the cells of every band measure); segments, not "
                   "arrows, as a normal has no sign. "
                   "Orange segments (μ > 0): the direction of the seed-averaged mean particle spin (spin_r, "
                   "spin_z) on the same cells. Background: the strain-rate classes of Fig. 3, faded; grey solid: "
                   "the band centre R_c(z) of the usable erf fits of eq. (2); dotted: the slit R_s; r and z drawn "
                   "to the same scale, so that angles read true. Paper: the band centre indicates the direction of "
                   "γ̂, and with friction the mean spin is parallel to γ̂. " + "; ".join(notes) + "."
                   + _missing_text(set(fields) | set(bands)) + _ensemble_note(fields, bands))
        _settle(fig)
        return FS._save(fig, stem, caption)


def _draw_shear_planes(ax, ds, bd, mu) -> str:
    """Fig. 3b's layers on one axes (see fig3b); returns the panel's caption note."""
    R, Z, _, _ = _rate_class_scatter(ax, ds, FADED_ALPHA)
    if "R_s" in ds.attrs:
        ax.axvline(float(ds.attrs["R_s"]), color="0.3", lw=0.8, ls=":", label="slit R_s")
    if bd is not None and "usable" in bd:
        u = bd["usable"].values.astype(bool)
        if u.any():
            ax.plot(bd["R_c"].values[u], bd["z"].values[u], "-", color=BAND_CENTRE_COLOR, lw=1.2,
                    label="R_c(z) (erf fit)")
    band = in_band(ds)
    thr = band_threshold(ds)
    nr, nz = shear_normal(cell_values(ds, "d1"), cell_values(ds, "d2"))
    length = 0.9 * _cell_length(ds)
    seg = axis_segments(R[band], Z[band], nr[band], nz[band], length)
    ax.add_collection(LineCollection(seg, colors=SHEAR_NORMAL_COLOR, linewidths=0.8, zorder=3,
                                     label="γ̂: shear-plane normal"))
    theta = np.degrees(np.arctan2(nz[band], nr[band]))
    note = (f"{int(band.sum())} band cells (threshold {thr:.3g} s-1), {seg.shape[0]} with a normal"
            + (f", median θ = {np.nanmedian(theta):.3g}°" if np.isfinite(theta).any() else ""))
    if mu > 0:
        sr, sz = (cell_values(ds, f) for f in SPIN_FIELDS)
        spin = axis_segments(R[band], Z[band], sr[band], sz[band], 0.6 * length)
        if spin.shape[0]:
            ax.add_collection(LineCollection(spin, colors=SPIN_COLOR, linewidths=1.6, zorder=4,
                                             label="mean spin direction"))
            angle = axis_angle_deg(nr[band], nz[band], sr[band], sz[band])
            ok = np.isfinite(angle)
            note += (f"; mean spin on {spin.shape[0]} of them, angle between spin and γ̂: median "
                     f"{np.median(angle[ok]):.3g}° over {int(ok.sum())} cells" if ok.any() else "")
        else:
            note += "; no finite mean spin on the band cells"
    if not band.any():
        _empty(ax, "no band cells")
    return note


# ----------------------------------------------------------------------------- Fig. 7: scaling

def _law_band(ax, R_s, hs, a_fit, lo, hi, color, label):
    """R_c = R_s (1 - a (H/R_s)^(5/2)) of the fitted prefactor a, with its 95 % CI band [lo, hi]; returns the
    legend handle (line over band)."""
    x = (hs / R_s) ** 2.5
    (line,) = ax.plot(hs, R_s * (1 - a_fit * x), "-", color=color, lw=0.9)
    handle = (line,)
    if np.isfinite(lo) and np.isfinite(hi):
        band = ax.fill_between(hs, R_s * (1 - lo * x), R_s * (1 - hi * x), color=color, alpha=0.2, lw=0)
        handle = (band, line)
    return handle, label


def fig_scaling(scaling_by_mu, stem) -> list[Path]:
    """Surface R_c(H) against the measured H: per-height means with their errors across seeds (H and R_c),
    the experimental law R_c = R_s (1 − (H/R_s)^(5/2)) and the fitted R_c = R_s (1 − a (H/R_s)^(5/2)) with
    the 95 % CI band of a, per mu; W(H) with the fitted W = c H^alpha. Heights excluded from the fits are drawn
    faded and open, without a fit through them."""
    scal = _by_mu(scaling_by_mu, "scaling")
    notes = []
    with plt.rc_context(FS.STYLE):
        fig, ((a, b),) = subplots(1, 2, 3.2)
        a.set(xlabel="measured H / m", ylabel="surface R_c / m")
        b.set(xlabel="measured H / m", ylabel="surface W / m")
        drawn = False
        law_drawn = set()
        entries, law, excluded = {}, [], False   # legend: per mu its data and fits, the law, the excluded
        for mu, s in scal.items():
            H = s["H"].values
            R_c, W = s["R_c"].values, s["W"].values
            # the errors the fits use: the larger of the across-seed and the within-run SE (analysis.scaling)
            R_c_se = s["R_c_err"].values if "R_c_err" in s else s["R_c_se"].values
            W_se = s["W_err"].values if "W_err" in s else s["W_se"].values
            used = s["used"].values.astype(bool)
            c, m = _color(mu), _marker(mu)
            H_se = s["H_se"].values if "H_se" in s else np.zeros_like(H)
            mine = entries.setdefault(mu, [])
            for ax, y, e in ((a, R_c, R_c_se), (b, W, W_se)):
                ok = np.isfinite(y) & np.isfinite(H)
                drawn |= bool(ok.any())
                u, x = ok & used, ok & ~used
                bars = ax.errorbar(H[u], y[u], yerr=np.nan_to_num(e[u]), xerr=np.nan_to_num(H_se[u]), fmt=m,
                                   color=c, ms=4, mew=0.9, capsize=2, elinewidth=0.7)
                if ax is a and u.any():
                    mine.append((bars, f"μ = {mu:g}: mean over seeds ± the fits' error"))
                if x.any():
                    excluded = True
                    ax.errorbar(H[x], y[x], yerr=np.nan_to_num(e[x]), xerr=np.nan_to_num(H_se[x]), fmt=m, color=c,
                                mfc="none", ms=4, mew=0.7, capsize=2, elinewidth=0.5, alpha=0.4)
            R_s = float(s.attrs.get("R_s", math.nan))
            H_max = float(np.nanmax(H)) if np.isfinite(H).any() else math.nan
            hs = np.linspace(0, H_max * 1.05, 100) if np.isfinite(H_max) else np.zeros(0)
            if np.isfinite(R_s) and hs.size and R_s not in law_drawn:
                law_drawn.add(R_s)
                (line,) = a.plot(hs, R_s * (1 - (hs / R_s) ** 2.5), "--", color=LAW_COLOR, lw=0.8)
                law = [(line, "experiment: (R_s − R_c)/R_s = (H/R_s)^(5/2)")]
            get = lambda k, s=s: float(s[k]) if k in s else math.nan  # noqa: E731
            pf, lo, hi = get("prefactor"), get("prefactor_ci_low"), get("prefactor_ci_high")
            if np.isfinite(R_s) and np.isfinite(pf) and hs.size:
                mine.append(_law_band(a, R_s, hs, pf, lo, hi, c,
                                      f"μ = {mu:g}: fit a (H/R_s)^(5/2), a = {pf:.3g} [{lo:.3g}, {hi:.3g}]"))
            alpha, cW = float(s["alpha"]), float(s["W_prefactor"])
            if np.isfinite(alpha) and np.isfinite(cW) and used.any():
                hw = np.linspace(H[used].min(), H[used].max(), 50)
                (line,) = b.plot(hw, cW * hw ** alpha, "-", color=c, lw=0.9)
                mine.append((line, f"μ = {mu:g}, right: fit W ∝ H^α, α = {alpha:.2f}"))
            notes.append(f"μ = {mu:g}: β with a free prefactor = {get('beta_free'):.3g} "
                         f"[{get('beta_free_ci_low'):.3g}, "
                         f"{get('beta_free_ci_high'):.3g}], α = {alpha:.3g}, prefactor a = {pf:.3g} "
                         f"[{lo:.3g}, {hi:.3g}], largest share of one height "
                         f"{get('prefactor_weight_max') * 100:.0f} %, "
                         f"agreement = {get('agreement_above_bin'):.3g} over "
                         f"{int(s['n_agreement_above_bin']) if 'n_agreement_above_bin' in s else 0} heights above a "
                         f"bin, {int(used.sum())} of {used.size} heights used; errors: "
                         f"{s.attrs.get('error_source', 'n/a')}")
            for h, why in zip(H[~used], s["reason"].values[~used], strict=True):
                notes.append(f"μ = {mu:g}, H = {h:.4g} m excluded: {why}")
        if drawn:
            a.set_xlim(left=0.0)
            for ax in (a, b):
                ax.xaxis.set_major_locator(plt.MaxNLocator(5, steps=[1, 2, 2.5, 5, 10]))
            groups = list(entries.values())
            groups[0] = groups[0] + law   # one column per mu (filled column by column), the rest after the first
            if excluded:
                groups[-1] = groups[-1] + [(marker_proxy("o", "0.3", filled=False), "excluded from the fits")]
            legend_outside(fig, [], len(groups), before=[e for g in groups for e in g])
        else:
            _empty(a)
            _empty(b)
        caption = ("Scaling (paper section 3, experiment of Fenistein & van Hecke): surface shear-band centre R_c "
                   "and width W, means over the seeds of each height, against the measured fill height H (mean over "
                   "the seeds of the median free-surface height) from the erf fits of eq. (2); error bars: the "
                   "fits' errors of R_c (W), the larger of the SE across seeds and the within-run SE, and the SE "
                   "across seeds of H; black dashed: the experimental "
                   "law (R_s − R_c)/R_s = (H/R_s)^(5/2); solid with band: the fitted (R_s − R_c)/R_s = "
                   "a (H/R_s)^(5/2) with the 95 % confidence band of a, per μ; right, solid: W = c H^α fitted; "
                   "faded open symbols: heights excluded from the fits. " + "; ".join(notes)
                   + "." + _missing_text(scal))
        return FS._save(fig, stem, caption)


# ----------------------------------------------------------------------------- Fig. 8: convergence

#: the per-window surface fits Fig. 8 reads from an ensemble (seed, window)
CONVERGENCE_VARS = ("window_t0", "window_t1", "surface_R_c_t_per_seed", "surface_W_t_per_seed")


def has_windows(ens) -> bool:
    """Whether an ensemble holds the per-seed surface fits over sub-windows that Fig. 8 draws."""
    return ens is not None and all(v in ens for v in CONVERGENCE_VARS)


def measured_H(ens) -> float:
    """An ensemble's measured fill height (m): H_measured_mean, else its configured fill height."""
    H = float(ens["H_measured_mean"]) if "H_measured_mean" in ens else math.nan
    return H if np.isfinite(H) else fill_height_of(ens)


def convergence_ensembles(ensembles: dict) -> dict[str, str]:
    """The ensembles Fig. 8 draws: per mu the reference ensemble (``reference_scenes``) and the deepest one
    (highest ``measured_H``), id -> role ('reference', 'deepest', or 'reference, deepest' where they are one),
    ordered by mu, then H."""
    ens = {k: open_output(v, "ensemble") for k, v in ensembles.items()}
    ens = {k: v for k, v in ens.items() if v is not None}
    roles: dict[str, list[str]] = {}
    for name in reference_scenes(ens, {}).values():
        roles.setdefault(name, []).append("reference")
    deepest: dict[float, tuple[float, str]] = {}
    for name in sorted(ens):
        mu, H = mu_of(ens[name]), measured_H(ens[name])
        if np.isfinite(mu) and np.isfinite(H) and (mu not in deepest or H > deepest[mu][0]):
            deepest[mu] = (H, name)
    for _, name in deepest.values():
        roles.setdefault(name, []).append("deepest")
    order = sorted(roles, key=lambda k: (mu_of(ens[k]), measured_H(ens[k])))
    return {k: ", ".join(roles[k]) for k in order}


def _drift_text(ens, p: str) -> str:
    """'R_c drift over the averaging window per seed: seed 1: x ± se m, ...' from surface_<p>_drift_per_seed
    (and its _se, _mean, _se across seeds where present); '' without it."""
    name = f"surface_{p}_drift"
    if f"{name}_per_seed" not in ens:
        return ""
    units = ens[f"{name}_per_seed"].attrs.get("units", "m")
    v = np.atleast_1d(ens[f"{name}_per_seed"].values).astype(float)
    se = (np.atleast_1d(ens[f"{name}_per_seed_se"].values).astype(float) if f"{name}_per_seed_se" in ens
          else np.full(v.shape, np.nan))
    seeds = np.atleast_1d(ens["seed"].values)
    parts = [f"seed {int(s)}: {x:.3g} ± {e:.2g} {units}" for s, x, e in zip(seeds, v, se, strict=True)]
    text = f"{p} drift over the averaging window per seed: " + ", ".join(parts)
    if f"{name}_mean" in ens and f"{name}_se" in ens:
        text += f" (mean {float(ens[f'{name}_mean']):.3g} ± {float(ens[f'{name}_se']):.2g} {units} across seeds)"
    return text


def fig8(ensembles_by_id, stem, roles: dict[str, str] | None = None) -> list[Path]:
    """Fig. 8: convergence of the surface fits: R_c(t) (top) and W(t) (bottom) of each seed against the
    sub-window mid time (t0 + t1)/2 (s), within-run SE as error bars, the averaging window shaded, for the
    ensembles passed in (id -> Dataset or path; ``roles``: id -> its role, e.g. from ``convergence_ensembles``,
    the line style: reference solid, deepest dashed); colour and marker per mu. Ensembles without per-window
    fits (``has_windows``) are left out and named in the caption; with none the axes are empty."""
    ens = {k: open_output(v, "ensemble") for k, v in (ensembles_by_id or {}).items()}
    ens = {k: v for k, v in ens.items() if v is not None}
    roles = roles or {}
    drawn = [k for k in ens if has_windows(ens[k])]
    lacking = [k for k in ens if k not in drawn]
    notes, spans, handles = [], set(), []
    with plt.rc_context(FS.STYLE):
        fig, axes = subplots(2, 1, 4.2, sharex=True)
        a, b = axes[0, 0], axes[1, 0]
        a.set(ylabel="surface R_c / m")
        b.set(xlabel="sub-window mid time (t0 + t1)/2 / s", ylabel="surface W / m")
        for name in drawn:
            ds = ens[name]
            mu, H, role = mu_of(ds), measured_H(ds), roles.get(name, "")
            c, m = _color(mu), _marker(mu)
            ls = ROLE_LINESTYLES.get(role.split(",")[0], "-")
            t0, t1 = ds["window_t0"].values.astype(float), ds["window_t1"].values.astype(float)
            t = 0.5 * (t0 + t1)
            inside = (ds["window_in_average"].values.astype(bool) if "window_in_average" in ds
                      else np.zeros(t.shape, bool))
            if inside.any():
                spans.add((float(t0[inside].min()), float(t1[inside].max())))
            seeds = np.atleast_1d(ds["seed"].values)
            for ax, p in ((a, "R_c"), (b, "W")):
                y = np.atleast_2d(ds[f"surface_{p}_t_per_seed"].transpose("seed", "window").values.astype(float))
                key = f"surface_{p}_t_per_seed_se"
                e = (np.atleast_2d(ds[key].transpose("seed", "window").values.astype(float)) if key in ds
                     else np.zeros_like(y))
                if "surface_usable_t_per_seed" in ds:
                    ok = np.atleast_2d(ds["surface_usable_t_per_seed"].transpose("seed", "window").values) > 0
                    y = np.where(ok, y, np.nan)
                if p == "R_c":
                    n_ok = int(np.isfinite(y).sum())
                for k in range(y.shape[0]):
                    ax.errorbar(t, y[k], yerr=np.nan_to_num(e[k]), fmt=m, ls=ls, color=c, ms=3, mew=0.7,
                                mfc="none", lw=0.8, capsize=1.5, elinewidth=0.6)
            handles.append((plt.Line2D([], [], ls=ls, marker=m, color=c, mfc="none", ms=3, lw=0.8),
                            f"μ = {mu:g}, H = {H:.3g} m ({role or name}): {seeds.size} seeds"))
            note = (f"{name} (μ = {mu:g}, measured H = {H:.3g} m{', ' + role if role else ''}): seeds "
                    f"{[int(s) for s in seeds]}, {t.size} sub-windows, {int(inside.sum())} inside the averaging "
                    f"window, {n_ok} usable R_c fits")
            drift = "; ".join(x for x in (_drift_text(ds, "R_c"), _drift_text(ds, "W")) if x)
            notes.append(note + (f"; {drift}" if drift else ""))
        for lo, hi in sorted(spans):
            for ax in (a, b):
                ax.axvspan(lo, hi, color=WINDOW_SHADE_COLOR, lw=0, zorder=0)
        if drawn:
            shade = [(Patch(color=WINDOW_SHADE_COLOR), "averaging window")] if spans else []
            legend_outside(fig, [], 3, before=handles + shade)
        else:
            _empty(a, "no per-window surface fits")
            _empty(b, "no per-window surface fits")
        why = ("Not drawn, no per-window surface fits in the ensemble (made before they were kept; rerun the "
               "ensemble stage): " + ", ".join(lacking) + ".") if lacking else ""
        if not drawn:
            why = "Convergence of the surface band fits R_c(t), W(t) per seed over sub-windows of the runs: " + (
                why[0].lower() + why[1:] if why else "not drawn, no ensemble passed in.")
        caption = ("Convergence of the surface band fits: centre R_c (top) and width W (bottom) of eq. (2) fitted "
                   "per seed to the free-surface velocity of sub-windows of each run, against the sub-window's "
                   "mid time (t0 + t1)/2; one line per seed, error bars the within-run SE of each fit; shaded: "
                   "the averaging window of the fields and fits; colour and marker per μ, solid the reference "
                   "ensemble of each μ (fill height closest to 0.037 m × R_o/0.110), dashed its deepest (highest "
                   "measured H). " + "; ".join(notes) + ". " + why) if drawn else why
        return FS._save(fig, stem, caption)
