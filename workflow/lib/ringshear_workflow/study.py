"""The accuracy-cost study's planning: study points, their scenes and the files they need.

Contract (nothing here imports Snakemake; simcore is imported lazily):

- The config section ``accuracy_cost`` names a **reference** (a partial scene
  merged over ``scene_defaults``, one fill height, one mu, and the time step as
  a fraction ``dt_fraction`` of the shortest contact duration) and, per
  **knob**, a list of values. ``points(config)`` is the ordered mapping
  point name -> :class:`Point`; the reference is ``acc_ref``, every other
  point changes ONE knob of it:

  ============== ========== ==============================================================
  knob           name       what changes
  ============== ========== ==============================================================
  dt_fraction    acc_dt<n>  dt = t_c,min / n (snapped down to divide energy_interval)
  f_o            acc_fo<v>  rotation rate; duration, intervals and the averaging window
                            scale with f_o,ref / f_o (same strain, same number of snapshots)
  wedge_angle_deg acc_wedge<v> opening angle; R_i raised where R_i sin(angle/2) would not
                            exceed 1.05 x the neighbour cut-off 2 a_max (1 + skin)
  k_n            acc_kn<v>  normal stiffness; k_t scales with k_n, gamma_n, gamma_t with
                            sqrt(k_n) (same restitution), dt with 1/sqrt(k_n) (same dt/t_c)
  t_start        acc_tstart<v> analysis only: window starts at v, same number of snapshots
  window_snapshots acc_win<n> analysis only: window [t_start, t_start + n snapshot intervals]
  bin_size       acc_bin<v> analysis only: coarse-graining cell dr = dz = v (m)
  ============== ========== ==============================================================

- ``accuracy_cost.combinations`` ({name: {knob: value, ...}}, names [a-z0-9]+)
  adds **combined points** ``acc_combo<name>`` that change several knobs at once.
  Every point is the reference's :class:`Setup` with its (knob, value) pairs
  applied by the per-knob functions ``apply_<knob>`` in the fixed order
  :data:`ORDER`, then :func:`finish`:

  1. ``t_start``, ``window_snapshots``: the averaging window, in the reference's
     time (t_start = 0.5 s is the strain the reference reaches at 0.5 s);
  2. ``f_o``: duration, intervals and the window scale with f_o,ref / f_o;
  3. ``wedge_angle_deg`` (R_i raised), 4. ``k_n`` (k_t, damping scaled),
     5. ``bin_size`` (analysis), 6. ``dt_fraction`` (recorded);
  7. finish: a simulated point whose window a knob shortened runs only to the
     window's end (its own ``shear.duration``), and dt is snapped last.

  A combination of analysis-only knobs stays analysis-only (it analyses the
  reference's run); a one-knob point is the combination of its one knob.
- ``scene_json(config, point, stage)`` is the canonical JSON of a point's
  validated scene, the same string ``ringshear_workflow.scene_json`` gives a
  grid scene, so the SAME rules and scripts run it (results/<point>/, see ``runs``).
- ``packing_point`` / ``shear_point`` say whose packing and shear run a point
  uses: a point whose prepare sections (the name aside) equal those of an
  earlier point reuses that packing (the reference's for f_o; combinations with
  the same dt, wedge and k_n share one), analysis-only points reuse the
  reference shear run; so changing a value of one knob adds only that point's
  chain and analysis-only knobs add no simulation job.
- ``study_spec(config)`` is everything the collecting rule needs (files,
  cost parts, settings): the typed seam ``analysis.accuracy.StudySpec`` of
  frozen ``StudyPoint`` records, as its JSON-able dict (one params string of
  the rule; ``StudySpec.from_json`` reads it back). The knobs (tags, units,
  long names, analysis-only) are ``analysis.accuracy.KNOBS``, defined there once.
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass

from .errors import ConfigError
from .names import NUMBER_RE, format_number
from .scenes import PREPARE_SECTIONS, canonical_json, deep_merge, drop_none, field_settings as grid_field_settings
from .study_knobs import (  # noqa: F401  (the study's public names)
    APPLY, ORDER, REFERENCE, WEDGE_R_I_MARGIN, Setup, _load, _probe, _with_dt, apply_bin_size, apply_dt_fraction,
    apply_f_o, apply_k_n, apply_t_start, apply_wedge_angle_deg, apply_window_snapshots, finish, snapped_dt,
)
from analysis.accuracy.point import COMBINATION, KNOBS, NOISE, RATE, REFERENCE_KNOB, StudyPoint, StudyRun, StudySpec

PREFIX = "acc_"
COMBO_TAG = "combo"
RATE_TAG = "rate"
#: the noise floor: the reference's settings with the seeds accuracy_cost.noise_seeds
NOISE_POINT = PREFIX + "noise"
#: names of combinations (config accuracy_cost.combinations)
COMBO_NAME_RE = r"[a-z0-9]+"
POINT_RE = (PREFIX + r"(?:ref|noise|(?:" + "|".join([k.tag for k in KNOBS.values()] + [RATE_TAG]) + r")"
            + NUMBER_RE + "|" + COMBO_TAG + COMBO_NAME_RE + ")")
#: one seed of a point: acc_dt10_s2 (the same seed spelling as a grid scene's)
STUDY_RUN_RE = POINT_RE + r"_s[0-9]+"
#: packing seeds when accuracy_cost.seeds is not given
DEFAULT_SEEDS = (1, 2, 3)
#: files of one run under results/<run>/
STAGE_FILES = {"prepare": "packing.nc", "shear": "shear.nc", "fields": "fields.nc", "bands": "bands.nc"}
OUTPUTS = {
    "dataset": "results/accuracy/accuracy.nc",
    "table": "reports/accuracy/accuracy.md",
    "figure": "reports/accuracy/accuracy_cost.png",
    "paragraph": "reports/accuracy/summary.md",
    "rate_table": "reports/accuracy/rate.md",
    "rate_figure": "reports/accuracy/rate.png",
    "models": "reports/accuracy/data/models.json",
    "data": "reports/accuracy/data/accuracy.nc",
}


@dataclass(frozen=True)
class Point:
    name: str
    knob: str          # the knob, REFERENCE_KNOB, COMBINATION, RATE or NOISE
    value: float       # the knob's value (the rate axis: f_o; reference, combinations, noise: nan)
    analysis_only: bool
    settings: tuple[tuple[str, float], ...] = ()   # (knob, value) pairs applied to the reference, in ORDER


def enabled(config: dict) -> bool:
    return bool(config.get("accuracy_cost"))


def section(config: dict) -> dict:
    if not enabled(config):
        raise ConfigError("config accuracy_cost: missing; allowed: a mapping with reference and knobs "
                             "(config/accuracy.yaml)")
    return config["accuracy_cost"]


def point_name(knob: str, value: float) -> str:
    return f"{PREFIX}{KNOBS[knob].tag}{format_number(value)}"


def combination_name(name: str) -> str:
    return f"{PREFIX}{COMBO_TAG}{name}"


def rate_name(f_o: float) -> str:
    return f"{PREFIX}{RATE_TAG}{format_number(f_o)}"


def _settings_of(where: str, knobs) -> tuple[tuple[str, float], ...]:
    if not isinstance(knobs, dict):
        raise ConfigError(f"{where}: {knobs!r}: allowed: a mapping knob -> value")
    for knob, v in knobs.items():
        if knob not in KNOBS:
            raise ConfigError(f"{where}.{knob}: allowed: {', '.join(KNOBS)}")
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError(f"{where}.{knob} = {v!r}: allowed: a number")
    return tuple((k, float(knobs[k])) for k in ORDER if k in knobs)


def combination_settings(config: dict) -> dict[str, tuple[tuple[str, float], ...]]:
    """Combination name -> its (knob, value) pairs in ORDER, checked (the schema checks types and ranges)."""
    out = {}
    for name, knobs in section(config).get("combinations", {}).items():
        where = f"config accuracy_cost.combinations.{name}"
        if not re.fullmatch(COMBO_NAME_RE, str(name)):
            raise ConfigError(f"{where}: name {name!r}: allowed: lower-case letters and digits ([a-z0-9]+)")
        if not isinstance(knobs, dict) or not knobs:
            raise ConfigError(f"{where}: {knobs!r}: allowed: a mapping knob -> value, at least one knob")
        out[str(name)] = _settings_of(where, knobs)
    return out


def rate_section(config: dict) -> tuple[tuple[tuple[str, float], ...], list[float]]:
    """(base settings, rates) of accuracy_cost.rate; ((), []) when there is no rate axis."""
    rate = section(config).get("rate") or {}
    base = _settings_of("config accuracy_cost.rate.base", rate.get("base", {}))
    if any(k == "f_o" for k, _ in base):
        raise ConfigError("config accuracy_cost.rate.base.f_o: allowed: not set (the axis varies f_o)")
    return base, [float(v) for v in rate.get("f_o", [])]


def describe_settings(settings) -> str:
    """Compact text of (knob, value) pairs in the point-name tags: 'win20 fo0.2 wedge15 dt11'."""
    return " ".join(f"{KNOBS[k].tag}{format_number(v)}" for k, v in settings)


def points(config: dict) -> dict[str, Point]:
    """Point name -> Point: the reference, the noise floor (if noise_seeds), the knobs in KNOBS order
    (values in config order), the rate axis (rates in config order), then the combinations."""
    sec = section(config)
    out = {REFERENCE: Point(REFERENCE, REFERENCE_KNOB, math.nan, False)}
    if sec.get("noise_seeds"):
        out[NOISE_POINT] = Point(NOISE_POINT, NOISE, math.nan, False)
    for knob in sec.get("knobs", {}):
        if knob not in KNOBS:
            raise ConfigError(f"config accuracy_cost.knobs.{knob}: allowed: {', '.join(KNOBS)}")
    for knob in KNOBS:
        for v in sec.get("knobs", {}).get(knob, []):
            name = point_name(knob, v)
            if name in out:
                raise ConfigError(f"config accuracy_cost.knobs.{knob}: value {v!r} gives point {name} twice; "
                                     "allowed: distinct values")
            out[name] = Point(name, knob, float(v), KNOBS[knob].analysis_only, ((knob, float(v)),))
    base, rates = rate_section(config)
    for v in rates:
        settings = tuple(sorted(base + (("f_o", v),), key=lambda kv: ORDER.index(kv[0])))
        out[rate_name(v)] = Point(rate_name(v), RATE, v, False, settings)
    for combo, settings in combination_settings(config).items():
        name = combination_name(combo)
        out[name] = Point(name, COMBINATION, math.nan, all(KNOBS[k].analysis_only for k, _ in settings), settings)
    return out


def point_names(config: dict) -> list[str]:
    return list(points(config))


def _point(config: dict, name: str) -> Point:
    pts = points(config)
    if name not in pts:
        raise ConfigError(f"accuracy point {name!r}: not in the study; allowed: {', '.join(pts)}")
    return pts[name]


def paired_with(config: dict, name: str) -> str:
    """The point whose runs (same seed; the noise floor: the reference's seed at the same position)
    the deviations of ``name`` are taken from: the reference, or for the rate axis its slowest
    rate; '' for the reference itself and the slowest rate."""
    p = _point(config, name)
    if p.knob == REFERENCE_KNOB:
        return ""
    if p.knob == RATE:
        slowest = rate_name(min(rate_section(config)[1]))
        return "" if name == slowest else slowest
    return REFERENCE


# ----------------------------------------------------------------------------- seeds and runs


def seeds(config: dict) -> tuple[int, ...]:
    """Packing seeds of every point (accuracy_cost.seeds, default 1, 2, 3); the reference runs the same."""
    return tuple(int(s) for s in section(config).get("seeds", DEFAULT_SEEDS))


def point_seeds(config: dict, name: str) -> tuple[int, ...]:
    """The seeds a point runs: accuracy_cost.noise_seeds for the noise floor, else the study's seeds."""
    if name == NOISE_POINT:
        return tuple(int(s) for s in section(config).get("noise_seeds", []))
    return seeds(config)


def run_name(point: str, seed: int) -> str:
    return f"{point}_s{int(seed)}"


def split_run(run: str) -> tuple[str, int]:
    """``acc_dt10_s2`` -> ("acc_dt10", 2)."""
    m = re.fullmatch(rf"({POINT_RE})_s([0-9]+)", run)
    if not m:
        raise ConfigError(f"study run {run!r}: allowed: the pattern acc_<point>_s<seed>")
    return m.group(1), int(m.group(2))


def runs(config: dict, name: str) -> list[str]:
    """The run names of one point, one per seed."""
    return [run_name(name, s) for s in point_seeds(config, name)]


def all_runs(config: dict) -> list[str]:
    """Every run the study analyses, in study order."""
    return [r for p in points(config) for r in runs(config, p)]


def _check_seeds(config: dict) -> None:
    sec = section(config)
    s, noise = seeds(config), point_seeds(config, NOISE_POINT)
    if len(s) < 2:
        raise ConfigError(f"config accuracy_cost.seeds = {list(s)}: allowed: at least 2 distinct seeds "
                             "(a paired standard error needs 2; the study uses 3)")
    if noise and (len(noise) != len(s) or set(noise) & set(s)):
        raise ConfigError(f"config accuracy_cost.noise_seeds = {list(noise)}: allowed: as many seeds as "
                             f"accuracy_cost.seeds = {list(s)}, none of them the same")
    if "rate" in sec and len(rate_section(config)[1]) < 2:
        raise ConfigError("config accuracy_cost.rate.f_o: allowed: at least 2 rates (the slowest is the axis's "
                             "reference)")


# ----------------------------------------------------------------------------- scenes


def reference_partial(config: dict) -> dict:
    """The reference's partial scene (without dt): scene_defaults + reference.scene + (name, H, mu)."""
    ref = section(config)["reference"]
    scene = deep_merge(config.get("scene_defaults", {}), ref.get("scene", {}))
    return deep_merge(scene, {"name": REFERENCE, "filling": {"fill_height": ref["fill_height"]},
                                 "material": {"mu": ref["mu"]}})


def reference_window(config: dict) -> tuple[float, float]:
    """(t_start, t_end) of the reference's averaging window, s (config analysis)."""
    a = config["analysis"]
    return float(a["t_start"]), float(a["t_end"])


def reference_setup(config: dict) -> Setup:
    """The reference's Setup: its partial scene, the analysis window, dt_fraction of the reference."""
    base = reference_partial(config)
    sh = _probe(_with_dt(base, float(section(config)["reference"]["dt_fraction"]))).shear
    return Setup(partial=base, window=reference_window(config), snapshot_interval=sh.snapshot_interval,
                 time_scale=1.0, window_changed=False, bin_size=None,
                 dt_fraction=float(section(config)["reference"]["dt_fraction"]))


def reference_settings(config: dict) -> dict[str, float]:
    """The reference's value of every knob (knob -> value in the knob's units)."""
    setup = reference_setup(config)
    scene = _probe(setup.partial)
    t0, t1 = setup.window
    return {"dt_fraction": setup.dt_fraction, "f_o": scene.shear.f_o,
            "wedge_angle_deg": scene.geometry.wedge_angle_deg, "k_n": scene.material.k_n, "t_start": t0,
            "window_snapshots": round((t1 - t0) / setup.snapshot_interval, 6),
            "bin_size": float(grid_field_settings(config)["dr"])}


def setup_of(config: dict, settings) -> Setup:
    """The reference's Setup with ``settings`` ((knob, value) pairs) applied in ORDER."""
    setup = reference_setup(config)
    given = dict(settings)
    for knob in ORDER:
        if knob in given:
            setup = APPLY[knob](setup, float(given[knob]))
    return setup


def _run_point(run: str) -> tuple[str, int]:
    return split_run(run)


def scene_partial(config: dict, run: str) -> dict:
    """The partial scene of one run (its point's knobs applied in ORDER to the reference, its seed), dt included."""
    name, seed = _run_point(run)
    p = _point(config, name)
    part = finish(setup_of(config, p.settings), shear_point(config, run), p.analysis_only)
    return deep_merge(part, {"filling": {"seed": seed}})


def full_scene(config: dict, run: str):
    return _load(scene_partial(config, run))


def scene_json(config: dict, run: str, stage: str) -> str:
    """Canonical JSON of the scene a job of ``stage`` ('prepare' or 'shear') of study run ``run`` runs."""
    full = drop_none(json.loads(full_scene(config, run).to_json()))
    if stage == "prepare":
        full = {k: v for k, v in full.items() if k in PREPARE_SECTIONS}
        full["name"] = packing_point(config, run)
    elif stage != "shear":
        raise ValueError(f"stage {stage!r}: allowed: 'prepare', 'shear'")
    return canonical_json(full)


def _prepare_key(config: dict, run: str) -> str:
    full = json.loads(full_scene(config, run).to_json())
    return canonical_json({k: v for k, v in full.items() if k in PREPARE_SECTIONS and k != "name"})


def shear_point(config: dict, run: str) -> str:
    """The run whose shear run ``run`` analyses: the reference's of its seed for analysis-only knobs, else itself."""
    name, seed = _run_point(run)
    return run_name(REFERENCE, seed) if _point(config, name).analysis_only else run


def packing_point(config: dict, run: str) -> str:
    """The run whose packing the shear run of ``run`` starts from: the first run of the same seed (the
    reference first, in study order) whose prepare sections equal those of ``run``'s shear run."""
    run = shear_point(config, run)
    name, seed = _run_point(run)
    if name == REFERENCE:
        return run
    key = _prepare_key(config, run)
    for other in points(config):
        if seed not in point_seeds(config, other):
            continue
        candidate = run_name(other, seed)
        if candidate == run or (shear_point(config, candidate) == candidate
                                and _prepare_key(config, candidate) == key):
            return candidate
    return run


def path(run: str, stage: str) -> str:
    """A run's file of ``stage`` ('prepare', 'shear', 'fields', 'bands'): results/<run>/<file>, made by the
    same rules as a grid scene's (workflow/rules/simulate.smk, analyse.smk)."""
    return f"results/{run}/{STAGE_FILES[stage]}"


def benchmark(run: str, stage: str) -> str:
    """The benchmark file of a run's ``stage`` job (the rules' benchmark: results/benchmarks/<rule>/<run>.tsv)."""
    return f"results/benchmarks/{stage}/{run}.tsv"


# ----------------------------------------------------------------------------- analysis settings


def field_settings(config: dict, run: str) -> dict:
    """Keyword arguments of analysis.fields.FieldSettings of one run."""
    name, _ = _run_point(run)
    setup = setup_of(config, _point(config, name).settings)
    out = grid_field_settings(config)
    out["t_start"], out["t_end"] = (round(t, 9) for t in setup.window)
    if setup.bin_size is not None:
        out.update(dr=setup.bin_size, dz=setup.bin_size)
    return dict(sorted(out.items()))


def simulated_time(config: dict, run: str) -> float:
    """Shearing time this run needs: the run's duration, or the window's end for analysis-only points, s."""
    name, _ = _run_point(run)
    if _point(config, name).analysis_only:
        return float(field_settings(config, run)["t_end"])
    return float(full_scene(config, run).shear.duration)


def cost_parts(config: dict, run: str) -> list[tuple[str, str, float]]:
    """(output file, benchmark file, factor) triples whose weighted job costs are what producing ``run`` alone
    costs: its packing, (the share it needs of) its shear run, its fields and its bands.

    An analysis-only point is charged the reference packing and the share t_end / duration of the
    reference shear run that its window needs.
    """
    sp, pp = shear_point(config, run), packing_point(config, run)
    share = simulated_time(config, run) / float(full_scene(config, sp).shear.duration)
    return [(path(pp, "prepare"), benchmark(pp, "prepare"), 1.0), (path(sp, "shear"), benchmark(sp, "shear"), share),
            (path(run, "fields"), benchmark(run, "fields"), 1.0), (path(run, "bands"), benchmark(run, "bands"), 1.0)]


def study_run(config: dict, run: str, pair_seed: int) -> StudyRun:
    _, seed = _run_point(run)
    parts = cost_parts(config, run)
    return StudyRun(run=run, seed=seed, pair_seed=pair_seed, fields=path(run, "fields"), bands=path(run, "bands"),
                    shear=path(shear_point(config, run), "shear"), t_max=simulated_time(config, run),
                    share=parts[1][2], cost_parts=tuple(parts))


def study_point(config: dict, name: str) -> StudyPoint:
    """The analysis's record of one point: its knob, runs per seed (files, cost parts), pairing, time step."""
    from simcore.scene import shortest_contact_time

    p = _point(config, name)
    point_runs = runs(config, name)
    scene = full_scene(config, point_runs[0])
    pairs = dict(zip(point_seeds(config, name), seeds(config), strict=True))  # the noise floor pairs by position
    return StudyPoint(
        name=name, knob=p.knob, value=p.value, analysis_only=p.analysis_only,
        unit=KNOBS[p.knob].unit if p.knob in KNOBS else ("s-1" if p.knob == RATE else ""),
        runs=tuple(study_run(config, r, pairs[split_run(r)[1]]) for r in point_runs),
        paired_with=paired_with(config, name), dt=scene.numerics.dt,
        dt_over_tc=scene.numerics.dt / shortest_contact_time(scene), R_i=scene.geometry.R_i,
        settings=describe_settings(p.settings), combination=p.settings)


def study(config: dict) -> StudySpec:
    """The typed study the collecting rule hands the analysis (analysis.accuracy.StudySpec)."""
    return StudySpec(REFERENCE, tuple(study_point(config, name) for name in points(config)),
                     dict(sorted(section(config).get("compare", {}).items())), reference_settings(config))


def study_spec(config: dict) -> dict:
    """Everything the collecting rule needs, JSON-able (passed as ONE params string): ``study(config)`` as a dict."""
    return study(config).to_dict()


def targets(config: dict) -> list[str]:
    return list(OUTPUTS.values())


def validate(config: dict) -> None:
    """Cross-key checks of accuracy_cost (the config schema checked types and ranges): seeds, and every
    point's scene loads."""
    from simcore.scene import SceneError

    if not enabled(config):
        return
    errors = []
    _check_seeds(config)
    names = point_names(config)
    for name in names:
        run = runs(config, name)[0]
        try:
            scene = full_scene(config, run)
            fs = field_settings(config, run)
        except (SceneError, ConfigError) as exc:
            errors.append(f"config accuracy_cost point {name}: {exc}")
            continue
        sh = scene.shear
        ratio = sh.snapshot_interval / sh.energy_interval
        if abs(ratio - round(ratio)) > 1e-6:
            errors.append(f"config accuracy_cost point {name}: shear.snapshot_interval = {sh.snapshot_interval} s "
                          f"must be a whole multiple of energy_interval = {sh.energy_interval} s")
        sp = shear_point(config, run)
        if fs["t_end"] > simulated_time(config, sp) + 1e-9:
            errors.append(f"config accuracy_cost point {name}: averaging window ends at {fs['t_end']} s; allowed: "
                          f"<= shear.duration = {simulated_time(config, sp)} s of the run it analyses ({sp})")
    if errors:
        raise ConfigError("\n".join(errors))
