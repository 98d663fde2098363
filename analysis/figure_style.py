"""The figures' shared look and plumbing: style, colours and markers per mu, the strain-rate and displacement
classes, saving a figure with its caption, and small helpers for empty or missing data.

Contract: everything here is used by several figures of :mod:`analysis.figures`; nothing here draws data.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .paper_measures import PAPER_MU, open_output, rate_scale  # noqa: E402

STYLE = {"font.size": 9, "axes.labelsize": 9, "axes.titlesize": 9, "legend.fontsize": 7, "xtick.labelsize": 8,
         "ytick.labelsize": 8, "figure.dpi": 150, "savefig.dpi": 200, "axes.grid": False, "lines.linewidth": 1.2,
         "savefig.bbox": "tight"}
MU_COLOR = {0.0: "#0072B2", 0.4: "#D55E00"}
MU_MARKER = {0.0: "x", 0.4: "o"}            # paper Fig. 2: crosses without, circles with friction
DISPLACEMENT_CLASSES_MM = (0.5, 2.0, 4.0)    # Fig. 1: r dphi per second <= 0.5, <= 2, <= 4, > 4 mm
DISPLACEMENT_COLORS = ("#1f4e9c", "#2ca02c", "#ff7f0e", "#d62728")   # blue, green, orange, red
RATE_CLASSES = (0.005, 0.01, 0.02, 0.04, 0.08)  # s-1 at f_o = 0.01 s-1: symbols of Figs. 3, 4 (gamma_dot >= g_i)
RATE_MARKERS = ("o", "s", "^", "D", "*")


def _color(mu):
    return MU_COLOR.get(float(mu), "#444444")


def _marker(mu):
    return MU_MARKER.get(float(mu), "s")


def _by_mu(data, stage: str) -> dict[float, object]:
    """{mu: Dataset} from {mu: Dataset|path|None}; None entries dropped."""
    out = {}
    for mu, item in (data or {}).items():
        ds = open_output(item, stage)
        if ds is not None:
            out[float(mu)] = ds
    return dict(sorted(out.items()))


def _scatter_open(ax, x, y, mu, s, label=None):
    """Open symbols of one mu: circles hollow, crosses (which have no face) in the mu's colour."""
    c, m = _color(mu), _marker(mu)
    if m in ("x", "+"):
        return ax.scatter(x, y, marker=m, s=s, color=c, lw=0.7, label=label)
    return ax.scatter(x, y, marker=m, s=s, facecolors="none", edgecolors=c, lw=0.7, label=label)


def _missing_text(present, expected=PAPER_MU) -> str:
    gone = [m for m in expected if m not in present]
    return (" Not drawn, no ringshear output passed in: " + ", ".join(f"μ = {m:g}" for m in gone) + ".") \
        if gone else ""


def _ensemble_note(*groups) -> str:
    """' Drawn from the fields averaged cell by cell over n seeds ...' for datasets that are ensemble views."""
    counts = {}
    for group in groups:
        for mu, ds in group.items():
            if ds is not None and "ensemble_n_seeds" in ds.attrs:
                counts[mu] = (int(ds.attrs["ensemble_n_seeds"]), ds.attrs.get("seeds", ""))
    if not counts:
        return ""
    parts = [f"μ = {mu:g}: {n} seed{'s' if n != 1 else ''} {seeds}" for mu, (n, seeds) in sorted(counts.items())]
    return (" Drawn from the fields (and fits) averaged cell by cell over the seeds of the reference (H, μ), "
            "each cell the mean over the seeds that have it: " + "; ".join(parts) + ".")


def _empty(ax, note="no finite data"):
    ax.text(0.5, 0.5, note, transform=ax.transAxes, ha="center", va="center", color="0.4", fontsize=8)


def _finite(*arrays):
    ok = np.ones(np.shape(arrays[0]), bool)
    for a in arrays:
        ok &= np.isfinite(a)
    return ok


def _save(fig, stem, caption: str) -> list[Path]:
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = [stem.parent / (stem.name + ext) for ext in (".png", ".pdf", ".rst")]
    fig.savefig(paths[0])
    fig.savefig(paths[1])
    plt.close(fig)
    # reStructuredText reads |x| as a substitution: escape the bars of |tau| (Markdown shows \| as | too)
    paths[2].write_text(caption.strip().replace("|", "\\|") + "\n")
    return paths


def _rate_thresholds(ds) -> np.ndarray:
    return np.array(RATE_CLASSES) * rate_scale(ds)


def _rate_class(gd, thresholds) -> np.ndarray:
    """Index of the highest class threshold <= gamma_dot (-1 below all / NaN)."""
    idx = np.searchsorted(thresholds, np.nan_to_num(gd, nan=-np.inf), side="right") - 1
    return np.where(np.isfinite(gd), idx, -1)


def _rate_legend_text(th) -> str:
    return ", ".join(f"{t:.3g}" for t in th)
