"""The figures' shared look and plumbing: journal widths, style, colours and markers per mu, the strain-rate and
displacement classes, figures with constrained layout and legends outside the data, saving a figure with its
caption, and small helpers for empty or missing data.

Contract: everything here is used by several figures of :mod:`analysis.figures` and :mod:`analysis.figures_band`;
nothing here draws data. Both read ``STYLE`` and ``_save`` from this module at each call (``figure_style.STYLE``),
so that one change here (a test's lower dpi) reaches every figure. Every
colour of the figures is defined here, once: mu = 0 and 0.4 have the same colour and marker in every figure
(Okabe & Ito's colour-blind-safe blue and vermillion; the paper's crosses and circles), the ordered classes of
strain rate a truncated viridis (ordered in lightness, colour-blind safe, no pale yellow on white), the
displacement classes of Fig. 1 the paper's blue, green, orange and red in Okabe & Ito's shades. A figure is
``COLUMN_WIDTH`` or ``PAGE_WIDTH`` wide and saved at exactly that width (constrained layout, no tight bbox).
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.legend_handler import HandlerTuple  # noqa: E402

from .files import cell_values, open_output  # noqa: E402
from .paper import (GAMMA_DOT_BAND, PAPER_MU, PAPER_WALL_GAP, PAPER_WINDOW_DEPTH, PAPER_WINDOW_Z,  # noqa: E402
                    rate_scale)

COLUMN_WIDTH = 3.4   # in: one journal column
PAGE_WIDTH = 7.0     # in: two columns
STYLE = {"font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8, "legend.fontsize": 7, "xtick.labelsize": 7,
         "ytick.labelsize": 7, "figure.dpi": 150, "savefig.dpi": 300, "axes.grid": False, "lines.linewidth": 1.0,
         "lines.markersize": 4, "axes.linewidth": 0.6, "xtick.major.width": 0.6, "ytick.major.width": 0.6,
         "legend.frameon": False, "legend.handlelength": 1.6, "legend.columnspacing": 1.2,
         "figure.constrained_layout.use": True, "savefig.bbox": "standard", "pdf.fonttype": 42,
         "axes.formatter.use_mathtext": True}
MU_COLOR = {0.0: "#0072B2", 0.4: "#D55E00"}   # Okabe-Ito blue, vermillion
MU_MARKER = {0.0: "x", 0.4: "o"}            # paper Fig. 2: crosses without, circles with friction
DISPLACEMENT_CLASSES_MM = (0.5, 2.0, 4.0)    # Fig. 1: r dphi per second <= 0.5, <= 2, <= 4, > 4 mm
DISPLACEMENT_COLORS = ("#0072B2", "#009E73", "#E69F00", "#D55E00")   # blue, green, orange, red (Okabe-Ito)
RATE_CLASSES = (0.005, 0.01, 0.02, 0.04, 0.08)  # s-1 at f_o = 0.01 s-1: symbols of Figs. 3, 4 (gamma_dot >= g_i)
RATE_MARKERS = ("o", "s", "^", "D", "*")
RATE_COLORS = tuple(matplotlib.colors.to_hex(plt.cm.viridis(v)) for v in np.linspace(0.0, 0.85, len(RATE_CLASSES)))
BELOW_CLASSES_COLOR = "0.65"   # cells below the lowest strain-rate class
LAW_COLOR = "k"                # the paper's / the experiment's laws and reference slopes
SHEAR_NORMAL_COLOR = "k"       # Fig. 3b: the shear-plane normal
SPIN_COLOR = "#E69F00"         # Fig. 3b: the mean spin direction (Okabe-Ito orange, apart from the viridis classes)
BAND_CENTRE_COLOR = "0.45"     # Fig. 3b: R_c(z) under the black normals
FADED_ALPHA = 0.35             # Fig. 3b: the strain-rate classes as a background
WINDOW_SHADE_COLOR = "0.88"    # Fig. 8: the averaging window
ROLE_LINESTYLES = {"reference": "-", "deepest": "--"}   # Fig. 8: line style per height (its role)
#: the captions' definition of the band cells, those of analysis.paper_measures.in_band (Figs. 3b, 4, 5)
BAND_CELLS_TEXT = (f"the band cells, those of analysis.paper_measures.in_band: γ̇ above the threshold "
                   f"{GAMMA_DOT_BAND:g} s-1 (times f_o/0.01 s-1) and at least {PAPER_WINDOW_DEPTH * 1e3:g} mm below "
                   f"the local free surface, {PAPER_WALL_GAP * 1e3:g} mm from both cylinders and "
                   f"{PAPER_WINDOW_Z[0] * 1e3:g} mm above the bottom (times R_o/0.110)")


def subplots(nrows: int, ncols: int, height: float, width: float = PAGE_WIDTH, **kw):
    """``plt.subplots`` at a journal width (in), constrained layout, axes always a 2-d array."""
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, height), squeeze=False, layout="constrained", **kw)
    fig.get_layout_engine().set(w_pad=2 / 72, h_pad=2 / 72, wspace=0.04, hspace=0.04)
    return fig, axes


def _handles(axes):
    """Handles and labels of the axes, each label once (first seen), '_'-labels left out."""
    out = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab and not lab.startswith("_"):
                out.setdefault(lab, h)
    return list(out.values()), list(out)


def legend_outside(fig, axes, ncol: int, where: str = "upper center", extra=(), before=()):
    """One legend for the figure, outside every axes (constrained layout makes room: ``loc='outside ...'``),
    from the (handle, label) pairs ``before``, the entries of ``axes`` (each label once) and the pairs
    ``extra``, in that order (filled column by column); a handle may be a tuple of artists (a line over its
    band). None when there is nothing to show."""
    handles, labels = _handles(axes)
    handles = [h for h, _ in before] + handles + [h for h, _ in extra]
    labels = [lab for _, lab in before] + labels + [lab for _, lab in extra]
    if not handles:
        return None
    return fig.legend(handles, labels, loc=f"outside {where}", ncol=min(ncol, len(handles)),
                      handler_map={tuple: HandlerTuple(ndivide=1)})   # a tuple: its artists drawn over each other


def marker_proxy(marker: str = "o", color: str = "0.2", filled: bool = True):
    """A legend entry for a symbol alone (no data)."""
    return plt.Line2D([], [], ls="", marker=marker, color=color, markerfacecolor=color if filled else "none",
                      markeredgewidth=0.7)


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


def _settle(fig):
    """One layout pass before saving, for a compressed layout (fixed-aspect axes): its second pass still moves
    the axes (by a few points; the third by under one), and the saved draw would otherwise show the first."""
    fig.draw_without_rendering()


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


def _rate_class_scatter(ax, ds, alpha: float = 1.0):
    """The strain-rate classes of Fig. 3 drawn on ``ax`` from the fields ``ds`` (symbols by class gamma_dot >= g_i,
    larger symbols for larger classes): (R, Z, thresholds, whether any cell was drawn), R and Z the (r, z) grid."""
    th = _rate_thresholds(ds)
    gd = cell_values(ds, "gamma_dot")
    R, Z = np.meshgrid(ds["r"].values, ds["z"].values, indexing="ij")
    cls = _rate_class(gd, th)
    for i, (t, mk) in enumerate(zip(th, RATE_MARKERS, strict=True)):
        sel = cls == i
        ax.scatter(R[sel], Z[sel], marker=mk, s=6 + 6 * i, color=RATE_COLORS[i], lw=0, alpha=alpha,
                   label=f"γ̇ ≥ {t:.3g} s-1")
    return R, Z, th, bool((cls >= 0).any())


def _rate_legend_text(th) -> str:
    return ", ".join(f"{t:.3g}" for t in th)
