"""The study's bias models at a setting: what the reductions of a run cost in accuracy, knob by knob.

Contract: ``knob_biases(models, settings)`` reads the fitted models of ``models.json``
(analysis.study.fit) and returns, per quantity, per knob of ``settings`` (the study's knob names, with
``f_o`` for the rate), the model's (bias, SE) at that value: 0 at the study reference's value, and 0 for
the rate at the study's slowest rate (the paper's f_o = 0.01 s-1). ``bias_bound`` sums them: the bound
is the sum of the knobs' |bias| (the knobs were measured one at a time, so their signs are not trusted
to cancel); the signed sum and the root-sum-square SE are given beside it. The planner
(analysis.study.planner) predicts with these; the report (analysis.causes, through the package's
``analysis.study.bias_bound``) asks how much of a deviation from the paper the run's reductions explain.

``scene_rate_bias(models, statistic, fill_height, mu, f_o)`` reads ``models["rate_scenes"]`` instead: the rate
knob measured seed-paired on a claim row's own statistic at scenes (H, μ) (analysis.study.rate_scenes), each
entry's model linear in its variable (f_o, or the band's inertial number) through the measured pair. It
predicts b(f_o) − b(f_o_ref) at (H, μ) from the entries of equal μ: linear in H between the two measured
heights that bracket H, held at the nearest measured height beyond them; μ is never interpolated; a rate
beyond the measured ones is held at the end of the measured range. Every hold is named in its ``held`` text.
"""
from __future__ import annotations

import math
from typing import NamedTuple

#: the knob of the rate axis and the setting that carries its value
RATE_KNOB, RATE_SETTING = "rate", "f_o"


class Bias(NamedTuple):
    bound: float     # sum of the knobs' |bias|, the quantity's units
    signed: float    # sum of the knobs' biases with their signs
    se: float        # root-sum-square of the models' prediction SEs
    terms: dict      # knob -> (bias, se)


def knob_x(models: dict, knob: str, value: float) -> float:
    """The variable a knob's model is fitted in: dt/t_c for ``dt_fraction`` (= t_c/dt), the band's inertial
    number I(f_o) for the rate (``rate_inertial``: I = I_slow (f_o/f_o_slow)^b), else the value itself."""
    if knob == "dt_fraction":
        return 1.0 / value
    if knob == RATE_KNOB:
        ri = models["rate_inertial"]
        return ri["I_slow"] * (value / ri["f_o_slow"]) ** ri["b"]
    return value


def knob_biases(models: dict, settings: dict) -> dict[str, dict[str, tuple[float, float]]]:
    """quantity -> knob -> (bias, SE) of the fitted model at ``settings[knob]`` (``f_o`` for the rate);
    knobs absent from ``settings`` are left out."""
    from .models import ErrorModel

    out: dict[str, dict] = {}
    for knob, per_q in models["bias"].items():
        key = RATE_SETTING if knob == RATE_KNOB else knob
        if key not in settings:
            continue
        for q, m in per_q.items():
            model, x = ErrorModel.from_dict(m), knob_x(models, knob, float(settings[key]))
            b, e = float(model.predict(x)), float(model.predict_se(x))
            out.setdefault(q, {})[knob] = (b, e if math.isfinite(e) else 0.0)
    return out


def knob_bias_differences(models: dict, a: dict, b: dict) -> dict[str, dict[str, tuple[float, float]]]:
    """quantity -> knob -> (b(a's value) − b(b's value), its SE) for every knob both settings give a value of,
    the SE of the difference by the delta method on the one fitted model (knobs at equal values: (0, 0))."""
    from .models import ErrorModel

    out: dict[str, dict] = {}
    for knob, per_q in models["bias"].items():
        key = RATE_SETTING if knob == RATE_KNOB else knob
        if key not in a or key not in b:
            continue
        xa, xb = knob_x(models, knob, float(a[key])), knob_x(models, knob, float(b[key]))
        for q, m in per_q.items():
            model = ErrorModel.from_dict(m)
            d = float(model.predict(xa)) - float(model.predict(xb)) if xa != xb else 0.0
            se = model.predict_difference_se(xa, xb)
            out.setdefault(q, {})[knob] = (d, se if math.isfinite(se) else 0.0)
    return out


def bias_bound(models: dict, settings: dict) -> dict[str, Bias]:
    """quantity -> Bias (the module docstring's sum) of ``settings``."""
    out = {}
    for q, terms in knob_biases(models, settings).items():
        out[q] = Bias(sum(abs(b) for b, _ in terms.values()), sum(b for b, _ in terms.values()),
                      math.sqrt(sum(e * e for _, e in terms.values())), terms)
    return out


#: the file beside models.json that holds its ``rate_scenes`` section (written by ``rate-scenes``, not by the
#: study's collect job, which rewrites models.json whole)
RATE_SCENES_FILE = "rate_scenes.json"


def load_models(path) -> dict:
    """The accuracy study's models (``models.json`` at ``path``), with the ``rate_scenes`` section of the
    RATE_SCENES_FILE beside it where that file exists. ValueError naming the file that is not JSON."""
    import json
    from pathlib import Path

    path = Path(path)
    out = {}
    for file, key in ((path, None), (path.with_name(RATE_SCENES_FILE), "rate_scenes")):
        if key is not None and not file.is_file():
            continue
        try:
            data = json.loads(file.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"{file}: not JSON ({exc}); allowed: the file the accuracy study or rate-scenes "
                             "wrote") from exc
        out.update(data) if key is None else out.__setitem__(key, data)
    return out


class SceneBias(NamedTuple):
    """The rate's predicted bias of one statistic at a scene (H, μ), per end of the statistic (one end for a
    value, two (low, high) for a range)."""
    value: tuple     # per end: b(f_o) − b(f_o_ref), the statistic's units (ln units for a log statistic)
    se: tuple        # per end: its SE (predict_difference_se; in quadrature over the two heights interpolated)
    heights: tuple   # the nominal fill heights (m) of the entries used, ascending
    held: str        # the settings held at the end of the measured range, named; "" when none was
    entries: tuple = ()   # the names of the entries used (keys of models["rate_scenes"]["scenes"])


#: two heights closer than this (m) are the same height
_SAME_HEIGHT = 1e-9


def _is_friction(entry: dict) -> bool:
    """Whether a rate_scenes entry holds the "0.4 − 0" friction rows' statistics."""
    return bool(entry.get("friction")) or isinstance(entry.get("mu"), str)


def _mu_text(mu, friction: bool) -> str:
    return "μ = 0.4 − 0" if friction else f"μ = {float(mu):g}"


def _scene_candidates(models: dict, statistic: str, mu, friction: bool) -> list[tuple[float, str, dict]]:
    """(nominal H in m, name, entry) of the rate_scenes entries of equal μ (or the friction entries) that hold
    ``statistic`` with at least one end, ascending in H; of several at one height the first by name."""
    scenes = ((models or {}).get("rate_scenes") or {}).get("scenes") or {}
    out: dict[float, tuple[float, str, dict]] = {}
    for name in sorted(scenes):
        e = scenes[name]
        if _is_friction(e) != bool(friction):
            continue
        if not friction and (mu is None or e.get("mu") is None or float(e["mu"]) != float(mu)):
            continue
        if not ((e.get("statistics") or {}).get(statistic) or {}).get("ends"):
            continue
        H = float(e["fill_height"])
        if not any(abs(H - h) <= _SAME_HEIGHT for h in out):
            out[H] = (H, name, e)
    return [out[h] for h in sorted(out)]


def _entry_x(entry: dict, f_o: float) -> float:
    """The entry's model variable at rate f_o (s-1): f_o itself, or I_slow (f_o/f_o_slow)^b for ``I_band``."""
    variable = entry.get("variable", "f_o")
    if variable == "f_o":
        return float(f_o)
    if variable == "I_band":
        return knob_x({"rate_inertial": entry["rate_inertial"]}, RATE_KNOB, float(f_o))
    raise ValueError(f"rate_scenes variable = {variable!r}; allowed: 'f_o', 'I_band'")


def _entry_bias(entry: dict, statistic: str, f_o: float, f_o_ref: float | None, where: str):
    """(values, SEs, held texts) per end of one entry: b(f_o) − b(f_o_ref), both rates held inside the entry's
    measured rates (f_o_ref None: its slowest)."""
    from .models import ErrorModel

    rates = [float(f) for f in entry["f_o"]]
    lo, hi = min(rates), max(rates)
    held, xs = [], []
    for f in (float(f_o), lo if f_o_ref is None else float(f_o_ref)):
        kept = min(max(f, lo), hi)
        if kept != f:
            held.append(f"f_o = {f:g} s-1 held at {kept:g} s-1, the {'fastest' if f > hi else 'slowest'} rate "
                        f"measured at {where}")
        xs.append(_entry_x(entry, kept))
    values, ses = [], []
    for end in entry["statistics"][statistic]["ends"]:
        model = ErrorModel.from_dict(end["model"]) if end.get("model") else None
        if model is None or model.n_points == 0:
            values.append(math.nan)
            ses.append(math.nan)
            continue
        same = xs[0] == xs[1]
        values.append(0.0 if same else float(model.predict(xs[0])) - float(model.predict(xs[1])))
        ses.append(model.predict_difference_se(xs[0], xs[1]))
    return values, ses, held


def scene_rate_bias(models: dict | None, statistic: str, fill_height: float, mu, f_o: float,
                    f_o_ref: float | None = None, friction: bool = False) -> SceneBias | None:
    """The rate's bias b(f_o) − b(f_o_ref) of ``statistic`` (a claim row's key, or ``surface_R_c`` /
    ``surface_W``) at nominal fill height ``fill_height`` (m) and friction ``mu``, from ``models["rate_scenes"]``
    (the module docstring); ``friction``: the "0.4 − 0" rows' entries instead (``mu`` unused). f_o and f_o_ref
    in s-1; f_o_ref None: each entry's slowest rate. None when no entry of equal μ (or friction entry) holds the
    statistic. Several heights: linear in H between the bracketing two (w, 1 − w; SE² = w² se₁² + (1 − w)²
    se₂²), held at the nearest beyond them; an f_o beyond an entry's measured rates is held at the end.
    ValueError for a non-finite fill_height or when two heights give a different number of ends."""
    cands = _scene_candidates(models, statistic, mu, friction)
    if not cands:
        return None
    H = float(fill_height)
    if not math.isfinite(H):
        raise ValueError(f"fill_height = {fill_height!r}; allowed: a finite height in m")
    mu_text = _mu_text(mu, friction)
    held: list[str] = []
    if H <= cands[0][0] + _SAME_HEIGHT or H >= cands[-1][0] - _SAME_HEIGHT:
        use = [cands[0] if H <= cands[0][0] + _SAME_HEIGHT else cands[-1]]
        if abs(H - use[0][0]) > _SAME_HEIGHT:
            held.append(f"H = {H * 1e3:.3g} mm held at {use[0][0] * 1e3:.3g} mm, the "
                        f"{'lowest' if H < use[0][0] else 'highest'} height measured at {mu_text}")
    else:
        i = next(k for k in range(len(cands) - 1) if cands[k][0] <= H <= cands[k + 1][0])
        near = [c for c in cands[i:i + 2] if abs(H - c[0]) <= _SAME_HEIGHT]
        use = near[:1] or cands[i:i + 2]
    parts = []
    for h, _, e in use:
        v, s, hd = _entry_bias(e, statistic, f_o, f_o_ref, f"H = {h * 1e3:.3g} mm, {mu_text}")
        parts.append((v, s))
        held += [t for t in hd if t not in held]
    if len(parts) == 1:
        value, se = parts[0]
    else:
        (v1, s1), (v2, s2) = parts
        if len(v1) != len(v2):
            raise ValueError(f"statistic {statistic!r} has {len(v1)} end(s) at H = {use[0][0]:g} m and "
                             f"{len(v2)} at H = {use[1][0]:g} m; allowed: the same number")
        w = (use[1][0] - H) / (use[1][0] - use[0][0])
        value = [w * a + (1.0 - w) * b for a, b in zip(v1, v2, strict=True)]
        se = [math.sqrt((w * a) ** 2 + ((1.0 - w) * b) ** 2) for a, b in zip(s1, s2, strict=True)]
    return SceneBias(tuple(float(v) for v in value), tuple(float(v) for v in se),
                     tuple(h for h, _, _ in use), "; ".join(held), tuple(n for _, n, _ in use))


__all__ = ["Bias", "RATE_KNOB", "RATE_SCENES_FILE", "RATE_SETTING", "SceneBias", "bias_bound", "knob_bias_differences",
           "knob_biases", "knob_x", "load_models", "scene_rate_bias"]
