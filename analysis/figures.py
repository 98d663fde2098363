"""The paper's figures (Figs. 1–6) drawn from ringshear outputs, and ``make_figures``, which draws those and the
band's figures of :mod:`analysis.figures_band` (the shear planes, Fig. 3b; the R_c(H) scaling, Fig. 7; the
convergence of the surface fits in time, Fig. 8).

Contract: one function per figure, ``figN(data_by_mu, stem, ...)`` (their shared style and helpers:
:mod:`analysis.figure_style`, whose ``STYLE`` and ``_save`` every figure reads at each call), where
``data_by_mu`` maps a friction coefficient to a ringshear output (Dataset,
path or None). Each writes ``<stem>.png``, ``<stem>.pdf`` and the caption
``<stem>.rst`` (for ``snakemake --report``) and returns those three paths. A
missing mu is left out and named in the caption; a panel without finite data
is drawn empty, labelled, with a note. Nothing is drawn that was not passed in.
``make_figures(ensembles, scaling, snapshots, out)`` is the entry of the
workflow's ``figures`` rule (figure names of ``analysis.products.FIGURES``):
Figs. 2–6 and 3b are drawn from the seed ensembles' fields averaged cell by cell over
the seeds, and their captions say so; Fig. 1 shows the first seed's run; Fig. 8 each
seed's surface fits over sub-windows. A figure whose variables an (older) ensemble
lacks is written empty, its caption saying why.

Strain-rate thresholds (0.02, 0.08 s-1 and the classes of Fig. 3) and the
displacement classes of Fig. 1 are the paper's, scaled by the run's driving
(``analysis.paper.rate_scale``; wall speed Omega_o R_o for Fig. 1), so that they keep
their meaning in reduced-scale runs; the captions state the values used.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from simcore.azimuth import displacement_rate  # noqa: E402

from . import ensemble as E  # noqa: E402
from . import figure_style as FS  # noqa: E402  (STYLE and _save read at each call)
from .figure_style import (  # noqa: E402  (the figures' shared style and helpers)
    PAGE_WIDTH, DISPLACEMENT_CLASSES_MM, DISPLACEMENT_COLORS, RATE_MARKERS, RATE_COLORS,
    BELOW_CLASSES_COLOR, LAW_COLOR, BAND_CELLS_TEXT, subplots, legend_outside, marker_proxy,
    _color, _marker, _by_mu, _scatter_open, _missing_text, _ensemble_note, _empty,
    _finite, _settle, _rate_thresholds, _rate_class, _rate_class_scatter, _rate_legend_text,
)
from .figures_band import convergence_ensembles, fig3b, fig8, fig_scaling  # noqa: E402  (Figs. 3b, 7, 8)
from .products import FIGURE_NAMES  # noqa: E402
from .files import cell_values, mu_of, open_output, scene_of  # noqa: E402
from .paper import PAPER_F_O, PAPER_MU, PAPER_R_O, band_threshold, fig2_threshold, paper_scale  # noqa: E402
from .paper_measures import (band_friction, fit_through_origin, in_band, reference_scenes,  # noqa: E402
                             window_mask)

# ----------------------------------------------------------------------------- Fig. 1

def tangential_displacement_rate(snapshots, t_end: float | None = None, delta_t: float = 1.0):
    """r dphi / dt (m s-1) of the mobile particles between two snapshots about ``delta_t`` apart.

    Returns (positions at the later snapshot (n, 3), radii (n,), r dphi/dt (n,), dt used in s). dphi is the
    sum of the increments between consecutive snapshots, each unwrapped across the periodic seam of the
    wedge (angle Theta from the scene) into [-Theta/2, Theta/2) (simcore.azimuth, the one rule also used
    by the VTK export): exact as long as no particle turns by Theta/2 between two snapshots (a single
    difference over delta_t would alias when Omega_o delta_t is near Theta). None when the file holds
    fewer than two snapshots.
    """
    ds = open_output(snapshots, "shear")
    times = ds["time"].values
    if times.size < 2:
        return None
    i1 = int(np.argmin(np.abs(times - t_end))) if t_end is not None else times.size - 1
    i0 = int(np.argmin(np.abs(times - (times[i1] - delta_t))))
    i0 = min(i0, i1 - 1) if i1 > 0 else 0
    if i0 == i1:
        return None
    mobile = ds["glued"].values == 0
    wedge = math.radians(float(scene_of(ds).get("geometry", {}).get("wedge_angle_deg", 360.0)))
    pos = ds["position"].values[i0:i1 + 1][:, mobile]
    rate = displacement_rate(pos, times[i0:i1 + 1], wedge, at=-1)
    return pos[-1], ds["radius"].values[mobile], rate, float(times[i1] - times[i0])


def _discs(ax, x, y, radius, colors, clip=None):
    """Discs of true size (diameter 2 radius in data units) at (x, y), clipped to the patch ``clip`` if given."""
    discs = EllipseCollection(2 * radius, 2 * radius, np.zeros_like(radius), units="xy",
                              offsets=np.column_stack([x, y]), offset_transform=ax.transData,
                              facecolors=colors, edgecolors="none")
    ax.add_collection(discs)
    if clip is not None:
        discs.set_clip_path(clip)


def _sector_aspect(R_i: float, R_o: float, wedge: float) -> float:
    """Height / width of the annular sector R_i <= r <= R_o, 0 <= phi <= wedge (rad) seen from the top."""
    phi = np.linspace(0.0, wedge, 91)
    x = np.concatenate([R_o * np.cos(phi), R_i * np.cos(phi)])
    y = np.concatenate([R_o * np.sin(phi), R_i * np.sin(phi)])
    return float(np.ptp(y) / np.ptp(x))


def _top_view(ax, g: dict, wedge: float, margin: float):
    """The axes as the ring's sector R_i <= r <= R_o, 0 <= phi <= wedge (rad) seen from the top, to scale: the
    walls and the periodic edges drawn, the slit R_s dotted, no frame; the edge phi = 0 is the r axis (ticks,
    label), below it. Returns the sector as a patch (not drawn), to clip the discs to."""
    R_i, R_s, R_o = (float(g[k]) for k in ("R_i", "R_s", "R_o"))
    phi = np.linspace(0.0, wedge, 181)
    for r, style in ((R_i, "-"), (R_o, "-"), (R_s, ":")):
        ax.plot(r * np.cos(phi), r * np.sin(phi), style, color="0.2" if style == "-" else "0.3", lw=0.8,
                zorder=3 if style == ":" else 2)
    ax.plot([R_i * math.cos(wedge), R_o * math.cos(wedge)], [R_i * math.sin(wedge), R_o * math.sin(wedge)],
            "-", color="0.2", lw=0.8)
    x = np.concatenate([R_o * np.cos(phi), R_i * np.cos(phi)])
    y = np.concatenate([R_o * np.sin(phi), R_i * np.sin(phi)])
    ax.set(xlim=(x.min() - margin, x.max() + margin), ylim=(y.min() - margin, y.max() + margin), aspect="equal",
           xlabel="r / m")
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    ax.spines["bottom"].set_position(("data", y.min() - margin))
    ax.spines["bottom"].set_bounds(R_i, R_o)
    ax.set_xticks(np.linspace(R_i, R_o, 3) if R_o - R_i < 0.06 else
                  [R_i] + [t for t in np.arange(0.0, R_o, 0.02) if R_i + 0.01 < t < R_o - 0.01] + [R_o])
    ax.xaxis.set_major_formatter(plt.FormatStrFormatter("%.3g"))
    ax.set_yticks([])
    outline = np.column_stack([np.concatenate([R_o * np.cos(phi), R_i * np.cos(phi[::-1])]),
                               np.concatenate([R_o * np.sin(phi), R_i * np.sin(phi[::-1])])])
    return Polygon(outline, closed=True, transform=ax.transData)


def _geometry(runs: dict) -> dict:
    """R_i, R_s, R_o (m), wedge angle (rad) of the first run, the paper's cell where none."""
    for item in runs.values():
        g = scene_of(open_output(item, "shear")).get("geometry", {})
        if "R_o" in g:
            return {"R_i": float(g.get("R_i", 0.0147)), "R_s": float(g.get("R_s", 0.085)), "R_o": float(g["R_o"]),
                    "wedge": math.radians(float(g.get("wedge_angle_deg", 90.0)))}
    return {"R_i": 0.0147, "R_s": 0.085, "R_o": PAPER_R_O, "wedge": math.pi / 2}


def fig1(snapshots_by_mu, stem, *, delta_t: float = 1.0, slab: float | None = None,
         scale_classes: bool = True, note: str = "") -> list[Path]:
    """Fig. 1: top view (the ring's sector, to scale) and front view (r, z, thin slab through the wedge's
    mid-plane), one column per mu, particles coloured by |r dphi| per second in the paper's four classes
    (<= 0.5, <= 2, <= 4, > 4 mm s-1), those times Omega_o R_o / (2 pi 0.01 s-1 0.110 m) if ``scale_classes``.
    ``slab``: thickness in m (default 3 mean diameters)."""
    runs = {float(mu): item for mu, item in (snapshots_by_mu or {}).items() if item is not None}
    mus = sorted(set(runs) | set(PAPER_MU))
    notes = []
    geo = _geometry(runs)
    res = {mu: tangential_displacement_rate(runs[mu], delta_t=delta_t) if mu in runs else None for mu in mus}
    z_top = max([float(np.max(r[0][:, 2] + r[1])) for r in res.values() if r is not None] or [0.04])
    width_r = geo["R_o"] - geo["R_i"]
    margin = 1.5e-3   # m: the discs of the particles at the walls
    a_top = _sector_aspect(geo["R_i"] - margin, geo["R_o"] + margin, geo["wedge"])
    a_front = z_top / width_r
    col = (PAGE_WIDTH - 0.45) / len(mus)   # in: a column's data width, less the tick labels
    with plt.rc_context(FS.STYLE):
        fig = plt.figure(figsize=(PAGE_WIDTH, col * (a_top + a_front) + 1.15), layout="compressed")
        fig.get_layout_engine().set(w_pad=2 / 72, h_pad=2 / 72, wspace=0.05, hspace=0.02)
        grid = fig.add_gridspec(2, len(mus), height_ratios=[a_top, a_front])
        cmap = ListedColormap(DISPLACEMENT_COLORS)
        legend_edges = np.array(DISPLACEMENT_CLASSES_MM) * 1e-3
        front0 = None
        for j, mu in enumerate(mus):
            top = fig.add_subplot(grid[0, j])
            front = fig.add_subplot(grid[1, j], sharey=front0)
            front0 = front0 or front
            sector = _top_view(top, geo, geo["wedge"], margin)
            top.set_title(f"μ = {mu:g}: top view ({math.degrees(geo['wedge']):.3g}° wedge)")
            front.set(xlabel="r / m", title=f"μ = {mu:g}: front view", aspect="equal",
                      xlim=(geo["R_i"], geo["R_o"]), ylim=(0.0, z_top))
            front.xaxis.set_major_locator(plt.MaxNLocator(5, steps=[1, 2, 2.5, 5, 10]))
            front.yaxis.set_major_locator(plt.MaxNLocator(4))
            front.axvline(geo["R_s"], color="0.3", lw=0.8, ls=":")
            if j == 0:
                front.set_ylabel("z / m")
            else:
                front.tick_params(labelleft=False)
            if res[mu] is None:
                why = "no run passed in" if mu not in runs else "fewer than two snapshots"
                _empty(front, why)
                _empty(top, why)
                notes.append(f"μ = {mu:g}: {why}")
                continue
            ds = open_output(runs[mu], "shear")
            g = scene_of(ds).get("geometry", {})
            R_o = float(g.get("R_o", PAPER_R_O))
            f_o = float(scene_of(ds).get("shear", {}).get("f_o", PAPER_F_O))
            k = (f_o * R_o) / (PAPER_F_O * PAPER_R_O) if scale_classes else 1.0
            edges = np.array(DISPLACEMENT_CLASSES_MM) * 1e-3 * k
            legend_edges = edges
            pos, rad, rate, dt = res[mu]
            cls = np.searchsorted(edges, np.abs(rate), side="left")  # <= edge belongs to the lower class
            colors = cmap(cls)
            order = np.argsort(pos[:, 2])  # top view: the highest particles on top
            _discs(top, pos[order, 0], pos[order, 1], rad[order], colors[order], clip=sector)
            wedge = math.radians(float(g.get("wedge_angle_deg", 90.0)))
            r = np.hypot(pos[:, 0], pos[:, 1])
            phi_mid = wedge / 2
            dist = r * np.sin(np.arctan2(pos[:, 1], pos[:, 0]) - phi_mid)
            thick = slab if slab is not None else 3 * 2 * float(np.mean(rad))
            sel = np.abs(dist) < thick / 2
            _discs(front, r[sel], pos[sel, 2], rad[sel], colors[sel])
            counts = np.bincount(cls, minlength=4)
            notes.append(f"μ = {mu:g}: {rate.size} mobile particles, Δt = {dt:.3g} s, classes ≤ "
                         + ", ≤ ".join(f"{e * 1e3:.3g}" for e in edges) + f" mm s-1, > {edges[-1] * 1e3:.3g}; "
                         f"counts {counts.tolist()}; front slab {thick * 1e3:.2g} mm, {int(sel.sum())} particles")
        handles = [plt.Line2D([], [], ls="", marker="o", color=c) for c in DISPLACEMENT_COLORS]
        e_mm = [f"{e * 1e3:.3g}" for e in legend_edges]
        fig.legend(handles, [f"|r dφ|/Δt ≤ {e_mm[0]} mm s-1", f"≤ {e_mm[1]} mm s-1", f"≤ {e_mm[2]} mm s-1",
                             f"> {e_mm[2]} mm s-1"], loc="outside lower center", ncol=4)
        caption = ("Fig. 1 (paper): top view (the sector of the ring, to scale; r tick labels along its edge) and "
                   "front view (a slab through the wedge's mid-plane) of the shear runs, mobile particles coloured "
                   "by the magnitude of the tangential displacement per second |r dφ|/Δt between two snapshots, "
                   "in the paper's four classes (0.5, 2, 4 mm s-1" + (", scaled by the wall speed Ω_o R_o "
                                                                      "relative to the paper's" if scale_classes
                                                                      else "")
                   + "); dotted: the slit R_s. dφ is unwrapped across the periodic seam of the wedge. "
                   + "; ".join(notes) + "." + _missing_text(runs) + (" " + note if note else ""))
        _settle(fig)   # the compressed layout's second pass is the one saved
        return FS._save(fig, stem, caption)


# ----------------------------------------------------------------------------- Fig. 2

def fig2(fields_by_mu, stem) -> list[Path]:
    """Fig. 2: trF vs nu C (identity dashed, fitted g2 solid per mu) and p vs trF (filled: gamma_dot > 0.08 s-1,
    scaled), cells of the paper's window (scaled by R_o/0.110)."""
    fields = _by_mu(fields_by_mu, "fields")
    notes = []
    with plt.rc_context(FS.STYLE):
        fig, ((a, b),) = subplots(1, 2, 3.0)
        a.set(xlabel="ν C / 1", ylabel="trF / 1")
        b.set(xlabel="trF / 1", ylabel="p / Pa")
        drawn, thrs = False, []
        for mu, ds in fields.items():
            sel = window_mask(ds)
            nu, C, trF, p, gd = (cell_values(ds, n)[sel] for n in ("nu", "C", "trF", "p", "gamma_dot"))
            ok = _finite(nu, C, trF)
            if not ok.any():
                notes.append(f"μ = {mu:g}: no finite cells in the window")
                continue
            drawn = True
            x, y = nu[ok] * C[ok], trF[ok]
            g2, g2_se, n = fit_through_origin(x, y)
            c = _color(mu)
            _scatter_open(a, x, y, mu, s=12, label=f"μ = {mu:g}")
            xs = np.array([0, np.nanmax(x) * 1.05])
            a.plot(xs, g2 * xs, "-", color=c, label=f"μ = {mu:g}: g2 = {g2:.3f} ± {g2_se:.2g}")
            thr = fig2_threshold(ds)
            thrs.append(thr)
            okp = _finite(trF, p)
            hot = okp & (np.nan_to_num(gd, nan=-1) > thr)
            b.scatter(trF[okp & ~hot], p[okp & ~hot], marker="o", s=12, facecolors="none", edgecolors=c, lw=0.7)
            b.scatter(trF[hot], p[hot], marker="o", s=12, color=c, lw=0)
            notes.append(f"μ = {mu:g}: {n} cells, window ×{paper_scale(ds):.3g}, g2 = {g2:.3f} ± {g2_se:.2g}, "
                         f"filled γ̇ > {thr:.3g} s-1")
        if drawn:
            lim = np.array(a.get_xlim())
            (identity,) = a.plot(lim, lim, "--", color=LAW_COLOR, lw=0.8)
            a.set_xlim(lim)
            thr = f"{thrs[0]:.3g} s-1" if len(set(thrs)) == 1 else "0.08 s-1 × f_o/0.01 s-1"
            legend_outside(fig, [a], 4, extra=[(marker_proxy(filled=False), f"right: γ̇ ≤ {thr}"),
                                               (marker_proxy(), f"right: γ̇ > {thr}"), (identity, "identity")])
        else:
            _empty(a)
            _empty(b)
        caption = ("Fig. 2 (paper): left, trace of the fabric trF against νC in the paper's window "
                   "0.03 ≤ r ≤ 0.10 m, 0.005 ≤ z ≤ 0.030 m (times R_o/0.110) and at least 7 mm (times R_o/0.110) "
                   "below the local free surface and 10 mm from the inner cylinder, as the paper's window is; "
                   "dashed identity, "
                   "solid trF = g2 νC fitted by least squares through the origin. Right, pressure p against trF, "
                   "filled symbols γ̇ > 0.08 s-1 (times f_o/0.01 s-1). " + "; ".join(notes) + "."
                   + _missing_text(fields) + _ensemble_note(fields))
        return FS._save(fig, stem, caption)


# ----------------------------------------------------------------------------- Fig. 3

def fig3(fields_by_mu, bands_by_mu, stem) -> list[Path]:
    """Fig. 3: strain-rate maps in (r, z), symbols by gamma_dot class (gamma_dot >= g_i), with R_c(z) and
    R_c(z) ± W(z) of the usable erf fits."""
    fields, bands = _by_mu(fields_by_mu, "fields"), _by_mu(bands_by_mu, "bands")
    mus = sorted(set(fields) | set(bands) | set(PAPER_MU))
    notes = []
    with plt.rc_context(FS.STYLE):
        fig, axes = subplots(1, len(mus), 3.0, sharey=True)
        for j, (ax, mu) in enumerate(zip(axes[0], mus, strict=True)):
            ax.set(xlabel="r / m", ylabel="z / m" if j == 0 else "", title=f"μ = {mu:g}")
            ax.xaxis.set_major_locator(plt.MaxNLocator(5, steps=[1, 2, 2.5, 5, 10]))
            ds, bd = fields.get(mu), bands.get(mu)
            if ds is None and bd is None:
                _empty(ax, "no run passed in")
                continue
            finite = False
            if ds is not None:
                R, Z, th, finite = _rate_class_scatter(ax, ds)
                ax.set_xlim(float(ds.attrs.get("R_i", R.min())), float(ds.attrs.get("R_o", R.max())))
                notes.append(f"μ = {mu:g}: classes γ̇ ≥ {_rate_legend_text(th)} s-1")
                if "R_s" in ds.attrs:
                    ax.axvline(float(ds.attrs["R_s"]), color="0.3", lw=0.8, ls=":", label="slit R_s")
            if bd is not None and "usable" in bd:
                u = bd["usable"].values.astype(bool)
                z, Rc, W = bd["z"].values[u], bd["R_c"].values[u], bd["W"].values[u]
                if u.any():
                    finite = True
                    ax.plot(Rc, z, "-", color=LAW_COLOR, label="R_c (erf fit)")
                    ax.plot(Rc - W, z, "--", color=LAW_COLOR, lw=0.8, label="R_c ± W")
                    ax.plot(Rc + W, z, "--", color=LAW_COLOR, lw=0.8)
                notes.append(f"μ = {mu:g}: {int(u.sum())} of {u.size} heights with a usable fit")
            if not finite:
                _empty(ax)
        legend_outside(fig, axes[0], 4)
        caption = ("Fig. 3 (paper): strain rate γ̇ (tensor norm, eq. 3) against r and z; symbols by class "
                   "γ̇ ≥ γ̇_i (larger symbols, larger γ̇; the paper's classes are in an inset, these are 0.005–0.08 "
                   "s-1 times f_o/0.01 s-1). Solid: centre R_c(z), dashed: R_c ± W of eq. (2) at the heights "
                   "with a usable fit; dotted: the slit R_s. " + "; ".join(notes) + "."
                   + _missing_text(set(fields) | set(bands)) + _ensemble_note(fields, bands))
        return FS._save(fig, stem, caption)


# ----------------------------------------------------------------------------- Figs. 4–6

def fig4(fields_by_mu, stem) -> list[Path]:
    """Fig. 4: |tau| vs p per mu, symbols by gamma_dot class, line |tau| = mu_eff p fitted through the origin
    over the band cells (``in_band``: gamma_dot > 0.02 s-1 scaled, away from the walls and the free surface)."""
    fields = _by_mu(fields_by_mu, "fields")
    mus = sorted(set(fields) | set(PAPER_MU))
    notes = []
    with plt.rc_context(FS.STYLE):
        fig, axes = subplots(1, len(mus), 3.0)
        for ax, mu in zip(axes[0], mus, strict=True):
            ax.set(xlabel="p / Pa", ylabel="|τ| / Pa", title=f"μ = {mu:g}")
            ds = fields.get(mu)
            if ds is None:
                _empty(ax, "no run passed in")
                continue
            p, tau, gd = cell_values(ds, "p"), cell_values(ds, "tau"), cell_values(ds, "gamma_dot")
            ok = _finite(p, tau)
            if not ok.any():
                _empty(ax)
                notes.append(f"μ = {mu:g}: no finite cells")
                continue
            th = _rate_thresholds(ds)
            cls = _rate_class(gd, th)
            ax.scatter(p[ok & (cls < 0)], tau[ok & (cls < 0)], marker=".", s=6, color=BELOW_CLASSES_COLOR, lw=0,
                       label=f"γ̇ < {th[0]:.3g} s-1")
            for i, (t, mk) in enumerate(zip(th, RATE_MARKERS, strict=True)):
                sel = ok & (cls == i)
                ax.scatter(p[sel], tau[sel], marker=mk, s=8 + 5 * i, facecolors="none",
                           edgecolors=RATE_COLORS[i], lw=0.7, label=f"γ̇ ≥ {t:.3g} s-1")
            thr = band_threshold(ds)
            bf = band_friction(ds)
            if np.isfinite(bf.mu_eff):
                xs = np.array([0, np.nanmax(p[ok])])
                ax.plot(xs, bf.mu_eff * xs, "-", color=LAW_COLOR, label="|τ| = μ_eff p (fit)")
                ax.set_title(f"μ = {mu:g}: μ_eff = {bf.mu_eff:.3f}")
            notes.append(f"μ = {mu:g}: μ_eff = {bf.mu_eff:.3g} ± {bf.mu_eff_se:.2g} from {bf.n_cells} cells of "
                         f"the band (threshold {thr:.3g} s-1)")
        legend_outside(fig, axes[0], 4)
        caption = ("Fig. 4 (paper): shear stress |τ| (eq. 5, normal forces) against pressure p; symbols by "
                   "strain-rate class as in Fig. 3; solid line |τ| = μ_eff p, least squares through the origin "
                   "over " + BAND_CELLS_TEXT + "; paper μ_eff = 0.14 and 0.33. "
                   + "; ".join(notes) + "." + _missing_text(fields) + _ensemble_note(fields))
        return FS._save(fig, stem, caption)


def fig5(fields_by_mu, stem) -> list[Path]:
    """Fig. 5: |tau|/p vs p and vs I, both mu per panel; filled: the band cells (``in_band``: gamma_dot > 0.02
    s-1 scaled, away from the walls and the free surface), open: the other cells."""
    fields = _by_mu(fields_by_mu, "fields")
    notes = []
    with plt.rc_context(FS.STYLE):
        fig, ((a, b),) = subplots(1, 2, 3.0, sharey=True)
        a.set(xlabel="p / Pa", ylabel="|τ|/p / 1")
        b.set(xlabel="I / 1", xscale="log")
        drawn = {a: False, b: False}
        for mu, ds in fields.items():
            p, tau, I, gd = (cell_values(ds, n) for n in ("p", "tau", "I", "gamma_dot"))
            ratio = np.where(p > 0, tau / np.where(p > 0, p, 1), np.nan)
            thr = band_threshold(ds)
            band = in_band(ds)
            c = _color(mu)
            for ax, x in ((a, p), (b, np.where(I > 0, I, np.nan))):
                ok = _finite(x, ratio)
                if ok.any():
                    drawn[ax] = True
                _scatter_open(ax, x[ok & ~band], ratio[ok & ~band], mu, s=10, label=f"μ = {mu:g}, outside the band")
                ax.scatter(x[ok & band], ratio[ok & band], marker="o", s=10, color=c, lw=0,
                           label=f"μ = {mu:g}, band cells")
            notes.append(f"μ = {mu:g}: band threshold {thr:.3g} s-1, {int(band.sum())} band cells")
        for ax in (a, b):
            if not drawn[ax]:
                _empty(ax)
        legend_outside(fig, [a, b], 4)
        caption = ("Fig. 5 (paper): shear-stress intensity |τ|/p against pressure p (left) and inertial number "
                   "I = γ̇ d0 sqrt(ρ/p), eq. (6) (right); filled symbols: " + BAND_CELLS_TEXT + "; open: the "
                   "other cells. " + "; ".join(notes) + "."
                   + _missing_text(fields) + _ensemble_note(fields))
        return FS._save(fig, stem, caption)


def fig6(fields_by_mu, stem) -> list[Path]:
    """Fig. 6: 'viscosity' |tau|/gamma_dot vs I per mu (log–log), reference slopes -1 (dashed) and -2 (dotted),
    thin solid lines joining cells of the same r (vertically above each other)."""
    fields = _by_mu(fields_by_mu, "fields")
    mus = sorted(set(fields) | set(PAPER_MU))
    with plt.rc_context(FS.STYLE):
        fig, axes = subplots(1, len(mus), 3.0)
        for ax, mu in zip(axes[0], mus, strict=True):
            ax.set(xlabel="I / 1", ylabel="|τ|/γ̇ / (Pa s)", title=f"μ = {mu:g}", xscale="log", yscale="log")
            ds = fields.get(mu)
            if ds is None:
                _empty(ax, "no run passed in")
                continue
            I, tau, gd = cell_values(ds, "I"), cell_values(ds, "tau"), cell_values(ds, "gamma_dot")
            visc = np.where(gd > 0, tau / np.where(gd > 0, gd, 1), np.nan)
            ok = _finite(I, visc) & (np.nan_to_num(I) > 0) & (np.nan_to_num(visc) > 0)
            if not ok.any():
                _empty(ax)
                continue
            c = _color(mu)
            for i in range(I.shape[0]):  # one r column: cells vertically above each other
                col = ok[i]
                if col.sum() >= 2:
                    ax.plot(I[i, col], visc[i, col], "-", color=c, lw=0.4, alpha=0.6)
            _scatter_open(ax, I[ok], visc[ok], mu, s=10)
            x0, y0 = np.exp(np.median(np.log(I[ok]))), np.exp(np.median(np.log(visc[ok])))
            for slope, ls in ((-1, "--"), (-2, ":")):   # over the data's I, within the data's |tau|/gamma_dot
                lo = max(I[ok].min(), x0 * (visc[ok].max() / y0) ** (1 / slope))
                hi = min(I[ok].max(), x0 * (visc[ok].min() / y0) ** (1 / slope))
                xs = np.array([lo, hi])
                ax.plot(xs, y0 * (xs / x0) ** slope, ls, color=LAW_COLOR, label=f"slope −{-slope}")
        joined = plt.Line2D([], [], color="0.4", lw=0.4)
        shown = [(marker_proxy(_marker(mu), _color(mu), filled=False), f"μ = {mu:g}") for mu in mus if mu in fields]
        legend_outside(fig, axes[0], 5, before=shown, extra=[(joined, "cells at one r, joined")])
        caption = ("Fig. 6 (paper): shear 'viscosity' |τ|/γ̇ against I; dashed and dotted: slopes −1 and −2 "
                   "through the median point; thin lines join cells at the same r. Paper: |τ|/γ̇ ∝ I^-1 and ∝ p."
                   + _missing_text(fields) + _ensemble_note(fields))
        return FS._save(fig, stem, caption)


# ----------------------------------------------------------------------------- workflow entry

#: the workflow's figure names, after the paper's numbering (the one table: analysis.products.FIGURES)
WORKFLOW_FIGURES = FIGURE_NAMES


def make_figures(ensembles: dict, scaling: dict, snapshots: dict, out_dir, names=WORKFLOW_FIGURES
                 ) -> dict[str, list[Path]]:
    """Entry of the workflow's ``figures`` rule: draw the figures ``names`` (default: every figure of
    WORKFLOW_FIGURES) into ``out_dir``.

    ``ensembles``: (H, mu) id ('H0.02_mu0.4') -> ringshear.ensemble path (or Dataset); ``snapshots``: the same
    id -> the FIRST seed's shear.nc (Fig. 1 shows one run); ``scaling``: group ('mu<value>') -> path.
    Figs. 2–6 draw each mu's reference ensemble (``reference_scenes``: fill height closest to 0.037 m ×
    R_o/0.110) from its fields averaged cell by cell over the seeds (``ensemble.fields_view``), Fig. 3's
    R_c(z), W(z) from the mean fits (``ensemble.bands_view``), Fig. 3b the same views; Fig. 8 the per-seed
    surface fits over sub-windows of each mu's reference and deepest ensemble (``convergence_ensembles``: hence
    every ensemble of the study is passed in). Returns figure name -> [png, pdf, rst].
    """
    ens = {k: open_output(v, "ensemble") for k, v in ensembles.items()}
    refs = reference_scenes(ens, {})
    f_mu = {mu: E.fields_view(ens[name]) for mu, name in refs.items()}
    b_mu = {mu: E.bands_view(ens[name]) for mu, name in refs.items()}
    snap_mu = {mu: snapshots.get(name) for mu, name in refs.items() if snapshots.get(name) is not None}
    first = {mu: int(np.atleast_1d(ens[name]["seed"].values)[0]) for mu, name in refs.items()}
    conv = convergence_ensembles(ens)
    s_mu = {}
    for group, path in scaling.items():
        ds = open_output(path, "scaling")
        mu = mu_of(ds)
        s_mu[mu if np.isfinite(mu) else float(str(group).removeprefix("mu"))] = ds
    seeds = "; ".join(f"μ = {mu:g}: seed {s}" for mu, s in sorted(first.items()) if mu in snap_mu)
    draw = {"fig1_snapshots": lambda stem: fig1(snap_mu, stem, note=f"One run per μ, the first seed ({seeds})."
                                                 if seeds else ""),
            "fig2_fabric": lambda stem: fig2(f_mu, stem),
            "fig3_strain_rate": lambda stem: fig3(f_mu, b_mu, stem),
            "fig3b_shear_planes": lambda stem: fig3b(f_mu, b_mu, stem),
            "fig4_stress": lambda stem: fig4(f_mu, stem),
            "fig5_stress_ratio": lambda stem: fig5(f_mu, stem),
            "fig6_viscosity": lambda stem: fig6(f_mu, stem),
            "fig7_scaling": lambda stem: fig_scaling(s_mu, stem),
            "fig8_convergence": lambda stem: fig8({k: ens[k] for k in conv}, stem, roles=conv)}
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    unknown = [n for n in names if n not in draw]
    if unknown:
        raise ValueError(f"figures {unknown}: allowed: {', '.join(draw)}")
    return {name: draw[name](out_dir / name) for name in names}
