"""Names in file paths: the ONE spelling of a grid value, a scene, an ensemble and a scaling group.

Contract: ``format_number`` is the canonical spelling of a number in a file
name; every name is built from it and only from it, and each has a regex for
Snakemake's ``wildcard_constraints``:

- a scene is one (H, mu, seed): ``H0.037_mu0.4_s2`` (``scene_name``, ``SCENE_RE``);
- an ensemble is one (H, mu) over its seeds: ``H0.037_mu0.4`` (``ensemble_name``, ``ENSEMBLE_RE``);
- a scaling group is one mu over its fill heights: ``mu0.4`` (``mu_group``, ``GROUP_RE``).
"""
from __future__ import annotations

import re

from .errors import ConfigError

#: number spelling in names: digits, optionally a point and digits (no sign, no exponent)
NUMBER_RE = r"[0-9]+(?:\.[0-9]+)?"
#: regex of the ``{ensemble}`` wildcard: one (H, mu)
ENSEMBLE_RE = rf"H{NUMBER_RE}_mu{NUMBER_RE}"
#: regex of the ``{scene}`` wildcard: one (H, mu, packing seed)
SCENE_RE = rf"{ENSEMBLE_RE}_s[0-9]+"
#: regex of the ``{group}`` wildcard (one friction coefficient)
GROUP_RE = rf"mu{NUMBER_RE}"
#: decimals kept in names; grid values with more are refused
NAME_DECIMALS = 6


def format_number(x: float) -> str:
    """Canonical spelling of a grid value: ``0`` and ``0.0`` -> ``"0"``, ``0.30000000000000004`` -> ``"0.3"``.

    Fixed-point with at most NAME_DECIMALS decimals, trailing zeros dropped.
    Raises ConfigError for negative values, non-numbers and values with more decimals.
    """
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ConfigError(f"grid value {x!r}: allowed: a number (write 1.0e-3, not 1e-3)")
    if x < 0:
        raise ConfigError(f"grid value {x!r}: allowed: >= 0")
    rounded = round(float(x), NAME_DECIMALS)
    if abs(rounded - float(x)) > 1e-12 * max(1.0, abs(float(x))):
        raise ConfigError(f"grid value {x!r}: allowed: at most {NAME_DECIMALS} decimals")
    text = f"{rounded:.{NAME_DECIMALS}f}".rstrip("0").rstrip(".")
    return text or "0"


def ensemble_name(fill_height: float, mu: float) -> str:
    """Name of the ensemble (all seeds) at (H, mu), e.g. ``H0.037_mu0.4``."""
    return f"H{format_number(fill_height)}_mu{format_number(mu)}"


def scene_name(fill_height: float, mu: float, seed: int) -> str:
    """Name of the scene at (H, mu) with packing seed ``seed``, e.g. ``H0.037_mu0.4_s2``."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"grid seed {seed!r}: allowed: an integer >= 0")
    return f"{ensemble_name(fill_height, mu)}_s{seed}"


def ensemble_of(scene: str) -> str:
    """The ensemble a scene belongs to: ``H0.037_mu0.4_s2`` -> ``H0.037_mu0.4``."""
    if not re.fullmatch(SCENE_RE, scene):
        raise ConfigError(f"scene name {scene!r}: allowed: the pattern H<H>_mu<mu>_s<seed>")
    return scene.rsplit("_s", 1)[0]


def mu_group(mu: float) -> str:
    """Name of the scaling group of one friction coefficient, e.g. ``mu0.4``."""
    return f"mu{format_number(mu)}"
