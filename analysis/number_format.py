"""Numbers as text: the one way the report, its causes, the stage timings and the accuracy study write a number.

Contract: pure functions from numbers to strings, nothing else. A value that is None or not finite is
written ``n/a``. ``fmt_number(x, digits)``: ``digits`` significant figures; ``fmt_pm(x, se, digits)``: a
value and its standard error, the SE to 2 significant figures (``(SE n/a)`` where it is not finite);
``fmt_pm_each(x, se, digits)``: both through ``fmt_number`` at the same ``digits``; ``fmt_duration(s)``: a
wall or CPU time in seconds as ``s``, ``min s`` or ``h min``. What a number is (its units, its seeds, its
notes) is the caller's to write. The module sits below the report and the study and imports neither.
(Named ``number_format`` rather than ``numbers``, which would shadow the standard library's module for a
script run from inside analysis/.)
"""
from __future__ import annotations

import numpy as np


def fmt_number(x: float | None, digits: int = 3) -> str:
    """``x`` to ``digits`` significant figures (``g`` format); ``n/a`` for None or a non-finite value."""
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def fmt_pm(x: float, se: float, digits: int = 3) -> str:
    """'x ± se': ``x`` to ``digits`` significant figures, ``se`` to 2; 'x (SE n/a)' without a finite SE."""
    if not np.isfinite(x):
        return "n/a"
    return f"{x:.{digits}g} ± {se:.2g}" if np.isfinite(se) else f"{x:.{digits}g} (SE n/a)"


def fmt_pm_each(x: float, se: float, digits: int = 2) -> str:
    """'x ± se' with each side written by ``fmt_number`` to the same ``digits`` (each ``n/a`` on its own)."""
    return f"{fmt_number(x, digits)} ± {fmt_number(se, digits)}"


def fmt_duration(seconds: float) -> str:
    """'12.3 s' under a minute, '26 min 38 s' under an hour, else '2 h 01 min'; ``n/a`` if not finite."""
    if not np.isfinite(seconds):
        return "n/a"
    if seconds < 60:
        return f"{seconds:.1f} s"
    m, s = divmod(int(round(seconds)), 60)
    return f"{m} min {s:02d} s" if m < 60 else f"{m // 60} h {m % 60:02d} min"


__all__ = ["fmt_duration", "fmt_number", "fmt_pm", "fmt_pm_each"]
