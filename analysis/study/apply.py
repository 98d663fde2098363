"""How one knob changes the accuracy study's reference: a :class:`Setup` and one ``apply_<knob>`` per knob.

Contract: a point under construction is a :class:`Setup` (its partial scene
without dt, its averaging window, its time scale); ``APPLY[knob](setup,
value)`` returns the Setup with that knob changed, and a point applies its
knobs in the fixed :data:`ORDER`, then :func:`finish` (its run cut at the
window's end, dt snapped). Scenes read on the way are probes
(``load_scene(..., unfitted_intervals=True)``: any dt, intervals not yet
fitted to it); only a finished point's scene is loaded as a scene that runs.
The points, names and files of the study are analysis.study.layout.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass

from ..scene_dicts import canonical_json, deep_merge

#: R_i is raised to this factor times the smallest R_i that the wedge's periodic images allow
WEDGE_R_I_MARGIN = 1.05

_SCENES: dict[tuple[str, bool], object] = {}


def _load(partial: dict):
    """simcore.scene.load_scene of a point's final partial, memoised by its canonical JSON (Scenes are frozen)."""
    from simcore.scene import load_scene

    key = (canonical_json(partial), False)
    if key not in _SCENES:
        _SCENES[key] = load_scene(copy.deepcopy(partial))
    return _SCENES[key]


def _probe(partial: dict):
    """A probe scene of a point under construction: any dt (allow_unstable_dt) and intervals not yet fitted to it
    (``load_scene(..., unfitted_intervals=True)``); read for its values, never run."""
    from simcore.scene import load_scene

    probe = deep_merge(partial, {"numerics": {"allow_unstable_dt": True}})
    key = (canonical_json(probe), True)
    if key not in _SCENES:
        _SCENES[key] = load_scene(copy.deepcopy(probe), unfitted_intervals=True)
    return _SCENES[key]


def snapped_dt(partial: dict, fraction: float) -> float:
    """dt = t_c,min / fraction, rounded down so that shear.energy_interval is a whole number of steps."""
    from simcore.scene import shortest_contact_time

    scene = _probe(partial)
    target = shortest_contact_time(scene) / fraction
    interval = scene.shear.energy_interval
    return interval / math.ceil(interval / target - 1e-9)


def _with_dt(partial: dict, fraction: float) -> dict:
    """``partial`` with dt = t_c,min / fraction; allow_unstable_dt set only when fraction is coarser than the limit."""
    out = deep_merge(partial, {"numerics": {"dt": snapped_dt(partial, fraction)}})
    limit = _probe(out).numerics.dt_max_fraction
    if 1.0 / fraction > limit * (1 + 1e-9):
        out["numerics"]["allow_unstable_dt"] = True
    return out


@dataclass(frozen=True)
class Setup:
    """A point's settings while its knobs are applied: the partial scene (without dt) and the analysis.

    ``window`` is the averaging window (t_start, t_end) in s of the point's own run,
    ``snapshot_interval`` its snapshot interval, s; ``time_scale`` = f_o,ref / f_o (1 at the
    reference rate); ``window_changed`` says a window knob shortened or moved the window;
    ``bin_size`` is the coarse-graining cell (None: the analysis config's); ``dt_fraction`` is
    the n of dt = t_c,min / n applied by :func:`finish` after all knobs.
    """
    partial: dict
    window: tuple[float, float]
    snapshot_interval: float
    time_scale: float
    window_changed: bool
    bin_size: float | None
    dt_fraction: float


def _replace(setup: Setup, **changes) -> Setup:
    return Setup(**{**setup.__dict__, **changes})


# One function per knob: (Setup, value) -> Setup. A combination applies them in ORDER; the window
# knobs come first and speak in the reference's time (t_start = 0.5 s means the strain the
# reference reaches at 0.5 s), f_o then rescales every time of the run and the window alike.


def apply_t_start(setup: Setup, v: float) -> Setup:
    """The window starts at v (s, reference time) and keeps its number of snapshots."""
    t0, t1 = setup.window
    return _replace(setup, window=(v, v + (t1 - t0)), window_changed=True)


def apply_window_snapshots(setup: Setup, v: float) -> Setup:
    """The window is v snapshot intervals long from its start."""
    t0, _ = setup.window
    return _replace(setup, window=(t0, t0 + v * setup.snapshot_interval), window_changed=True)


def apply_f_o(setup: Setup, v: float) -> Setup:
    """Rotation rate v; duration, snapshot/energy/checkpoint intervals and the window scale with f_o / v."""
    sh = _probe(setup.partial).shear
    s = sh.f_o / v
    part = deep_merge(setup.partial, {"shear": {
        "f_o": v, "duration": sh.duration * s, "snapshot_interval": sh.snapshot_interval * s,
        "energy_interval": sh.energy_interval * s, "checkpoint_interval": sh.checkpoint_interval * s}})
    t0, t1 = setup.window
    return _replace(setup, partial=part, window=(t0 * s, t1 * s), snapshot_interval=setup.snapshot_interval * s,
                    time_scale=setup.time_scale * s)


def apply_wedge_angle_deg(setup: Setup, v: float) -> Setup:
    """Opening angle v; R_i raised to WEDGE_R_I_MARGIN x the smallest R_i the periodic images allow."""
    from simcore.scene import smallest_inner_radius

    scene = _probe(setup.partial)
    g, m = scene.geometry, scene.material
    skin = max(scene.numerics.skin, scene.preparation.skin)  # the rule holds for the settling skin too
    r_i = g.R_i
    if round(360.0 / v) > 1:
        r_i = max(g.R_i, WEDGE_R_I_MARGIN * smallest_inner_radius(v, m.radius_max, skin))
    return _replace(setup, partial=deep_merge(setup.partial, {"geometry": {"wedge_angle_deg": v,
                                                                                "R_i": round(r_i, 6)}}))


def apply_k_n(setup: Setup, v: float) -> Setup:
    """Normal stiffness v; k_t scales with k_n, gamma_n and gamma_t with sqrt(k_n) (restitution kept)."""
    m = _probe(setup.partial).material
    f = v / m.k_n
    return _replace(setup, partial=deep_merge(setup.partial, {"material": {
        "k_n": v, "k_t": m.k_t * f, "gamma_n": m.gamma_n * math.sqrt(f), "gamma_t": m.gamma_t * math.sqrt(f)}}))


def apply_bin_size(setup: Setup, v: float) -> Setup:
    """Coarse-graining cell dr = dz = v (m)."""
    return _replace(setup, bin_size=v)


def apply_dt_fraction(setup: Setup, v: float) -> Setup:
    """dt = t_c,min / v, applied last (by finish)."""
    return _replace(setup, dt_fraction=v)


APPLY = {"t_start": apply_t_start, "window_snapshots": apply_window_snapshots, "f_o": apply_f_o,
         "wedge_angle_deg": apply_wedge_angle_deg, "k_n": apply_k_n, "bin_size": apply_bin_size,
         "dt_fraction": apply_dt_fraction}
#: the fixed order in which a point's knobs are applied (then finish: duration cut, dt)
ORDER = tuple(APPLY)


def finish(setup: Setup, name: str, analysis_only: bool) -> dict:
    """The point's partial scene with dt, named ``name`` (an analysis-only point's: the reference run it
    analyses): the shear run cut at the window's end, dt snapped.

    A simulation point whose window a knob shortened runs only to the window's end
    (``shear.duration = t_end``), so a shorter window saves simulation (a window past
    the run's end is left for ``StudyLayout.validate`` to refuse). dt =
    t_c,min / dt_fraction snapped so the energy interval is a whole number of steps;
    where the dt snapped at the reference rate also divides this point's (f_o-scaled)
    energy interval it is kept, so an f_o change alone shares its packing.
    """
    part = deep_merge(setup.partial, {"name": name})
    if setup.window_changed and not analysis_only:
        duration = _probe(part).shear.duration
        if setup.window[1] < duration - 1e-9:   # only ever shortened: a window past the run is an error
            part = deep_merge(part, {"shear": {"duration": round(setup.window[1], 9)}})
    if setup.time_scale != 1.0:
        sh = _probe(part).shear
        unscaled = deep_merge(part, {"shear": {"energy_interval": sh.energy_interval / setup.time_scale}})
        numerics = _with_dt(unscaled, setup.dt_fraction)["numerics"]
        steps = sh.energy_interval / numerics["dt"]
        if abs(steps - round(steps)) < 1e-6 and round(steps) >= 1:
            return deep_merge(part, {"numerics": numerics})
    return _with_dt(part, setup.dt_fraction)
