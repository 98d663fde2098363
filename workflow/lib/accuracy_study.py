"""The accuracy-cost study (issue 7): study points, their scenes and the files they need.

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

- ``scene_json(config, point, stage)`` is the canonical JSON of a point's
  validated scene, the same string ``ringshear_workflow.scene_json`` gives a
  grid scene, so the SAME workflow/scripts/prepare.py and shear.py run it.
- ``packing_point`` / ``shear_point`` say whose packing and shear run a point
  uses: a point whose prepare sections (the name aside) equal the reference's
  reuses the reference packing (f_o), analysis-only points reuse the
  reference shear run; so changing a value of one knob adds only that point's
  chain and analysis-only knobs add no simulation job.
- ``study_spec(config)`` is everything the collecting rule needs (files,
  cost parts, settings) as one JSON-able dict.
"""
from __future__ import annotations

import copy
import json
import math
from dataclasses import dataclass

import ringshear_workflow as rw

PREFIX = "acc_"
REFERENCE = "acc_ref"
#: knob -> (name tag, unit, long name, analysis only)
KNOBS: dict[str, tuple[str, str, str, bool]] = {
    "dt_fraction": ("dt", "1", "time step as t_c,min / n", False),
    "f_o": ("fo", "s-1", "rotation rate of the outer cylinder (strain kept)", False),
    "wedge_angle_deg": ("wedge", "degree", "opening angle of the periodic wedge", False),
    "k_n": ("kn", "N m-1", "normal stiffness (dt/t_c and restitution kept)", False),
    "t_start": ("tstart", "s", "shearing time before averaging (window length kept)", True),
    "window_snapshots": ("win", "1", "snapshots in the averaging window", True),
    "bin_size": ("bin", "m", "coarse-graining cell size dr = dz", True),
}
POINT_RE = PREFIX + r"(?:ref|(?:" + "|".join(t for t, *_ in KNOBS.values()) + r")" + rw.NUMBER_RE + ")"
#: R_i is raised to this factor times the smallest R_i that the wedge's periodic images allow
WEDGE_R_I_MARGIN = 1.05
#: files of one point under results/accuracy/<point>/
STAGE_FILES = {"prepare": "packing.nc", "shear": "shear.nc", "fields": "fields.nc", "bands": "bands.nc"}
OUTPUTS = {
    "dataset": "results/accuracy/accuracy.nc",
    "table": "reports/accuracy/accuracy.md",
    "figure": "reports/accuracy/accuracy_cost.png",
    "paragraph": "reports/accuracy/summary.md",
}


@dataclass(frozen=True)
class Point:
    name: str
    knob: str          # "reference" for acc_ref
    value: float       # the knob's value (for acc_ref: nan)
    analysis_only: bool


def enabled(config: dict) -> bool:
    return bool(config.get("accuracy_cost"))


def section(config: dict) -> dict:
    if not enabled(config):
        raise rw.ConfigError("config accuracy_cost: missing; allowed: a mapping with reference and knobs "
                             "(config/accuracy.yaml)")
    return config["accuracy_cost"]


def point_name(knob: str, value: float) -> str:
    return f"{PREFIX}{KNOBS[knob][0]}{rw.format_number(value)}"


def points(config: dict) -> dict[str, Point]:
    """Point name -> Point: the reference first, then the knobs in KNOBS order, values in config order."""
    sec = section(config)
    out = {REFERENCE: Point(REFERENCE, "reference", math.nan, False)}
    for knob in sec.get("knobs", {}):
        if knob not in KNOBS:
            raise rw.ConfigError(f"config accuracy_cost.knobs.{knob}: allowed: {', '.join(KNOBS)}")
    for knob in KNOBS:
        for v in sec.get("knobs", {}).get(knob, []):
            name = point_name(knob, v)
            if name in out:
                raise rw.ConfigError(f"config accuracy_cost.knobs.{knob}: value {v!r} gives point {name} twice; "
                                     "allowed: distinct values")
            out[name] = Point(name, knob, float(v), KNOBS[knob][3])
    return out


def point_names(config: dict) -> list[str]:
    return list(points(config))


def _point(config: dict, name: str) -> Point:
    pts = points(config)
    if name not in pts:
        raise rw.ConfigError(f"accuracy point {name!r}: not in the study; allowed: {', '.join(pts)}")
    return pts[name]


# ----------------------------------------------------------------------------- scenes


def reference_partial(config: dict) -> dict:
    """The reference's partial scene (without dt): scene_defaults + reference.scene + (name, H, mu)."""
    ref = section(config)["reference"]
    scene = rw.deep_merge(config.get("scene_defaults", {}), ref.get("scene", {}))
    return rw.deep_merge(scene, {"name": REFERENCE, "filling": {"fill_height": ref["fill_height"]},
                                 "material": {"mu": ref["mu"]}})


_SCENES: dict[str, object] = {}


def _load(partial: dict):
    """simcore.scene.load_scene, memoised by the partial's canonical JSON (Scenes are frozen)."""
    from simcore.scene import load_scene

    key = rw.canonical_json(partial)
    if key not in _SCENES:
        _SCENES[key] = load_scene(copy.deepcopy(partial))
    return _SCENES[key]


def snapped_dt(partial: dict, fraction: float) -> float:
    """dt = t_c,min / fraction, rounded down so that shear.energy_interval is a whole number of steps."""
    from simcore.scene import shortest_contact_time

    probe = rw.deep_merge(partial, {"numerics": {"allow_unstable_dt": True}})
    scene = _load(probe)
    target = shortest_contact_time(scene) / fraction
    interval = scene.shear.energy_interval
    return interval / math.ceil(interval / target - 1e-9)


def _with_dt(partial: dict, fraction: float) -> dict:
    """``partial`` with dt = t_c,min / fraction; allow_unstable_dt set only when fraction is coarser than the limit."""
    out = rw.deep_merge(partial, {"numerics": {"dt": snapped_dt(partial, fraction)}})
    limit = _load(rw.deep_merge(out, {"numerics": {"allow_unstable_dt": True}})).numerics.dt_max_fraction
    if 1.0 / fraction > limit * (1 + 1e-9):
        out["numerics"]["allow_unstable_dt"] = True
    return out


def reference_window(config: dict) -> tuple[float, float]:
    """(t_start, t_end) of the reference's averaging window, s (config analysis)."""
    a = config["analysis"]
    return float(a["t_start"]), float(a["t_end"])


def scene_partial(config: dict, name: str) -> dict:
    """The partial scene of one point (reference with its one knob changed), dt included."""
    p = _point(config, name)
    sec = section(config)
    base = reference_partial(config)
    n_ref = float(sec["reference"]["dt_fraction"])
    ref_scene = _load(_with_dt(base, n_ref))
    knob, v = p.knob, p.value
    if knob == "dt_fraction":
        return rw.deep_merge(_with_dt(base, v), {"name": name})
    if knob == "f_o":
        s = ref_scene.shear.f_o / v
        sh = ref_scene.shear
        part = rw.deep_merge(base, {"name": name, "shear": {
            "f_o": v, "duration": sh.duration * s, "snapshot_interval": sh.snapshot_interval * s,
            "energy_interval": sh.energy_interval * s, "checkpoint_interval": sh.checkpoint_interval * s}})
        # the reference's dt where it divides the scaled intervals (then the packing is shared), else snapped
        steps = part["shear"]["energy_interval"] / ref_scene.numerics.dt
        if abs(steps - round(steps)) < 1e-6 and round(steps) >= 1:
            return rw.deep_merge(part, {"numerics": {"dt": ref_scene.numerics.dt,
                                                     "allow_unstable_dt": ref_scene.numerics.allow_unstable_dt}})
        return _with_dt(part, n_ref)
    if knob == "wedge_angle_deg":
        g, m, nu = ref_scene.geometry, ref_scene.material, ref_scene.numerics
        cutoff = 2.0 * m.radius_max * (1.0 + nu.skin)
        r_i = g.R_i
        if round(360.0 / v) > 1:
            r_i = max(g.R_i, WEDGE_R_I_MARGIN * cutoff / math.sin(math.radians(v) / 2.0))
        return _with_dt(rw.deep_merge(base, {"name": name, "geometry": {"wedge_angle_deg": v,
                                                                        "R_i": round(r_i, 6)}}), n_ref)
    if knob == "k_n":
        m = ref_scene.material
        f = v / m.k_n
        part = rw.deep_merge(base, {"name": name, "material": {
            "k_n": v, "k_t": m.k_t * f, "gamma_n": m.gamma_n * math.sqrt(f), "gamma_t": m.gamma_t * math.sqrt(f)}})
        return _with_dt(part, n_ref)
    # reference and analysis-only points: the reference's scene
    return rw.deep_merge(_with_dt(base, n_ref), {"name": REFERENCE if p.analysis_only else name})


def full_scene(config: dict, name: str):
    return _load(scene_partial(config, name))


def scene_json(config: dict, name: str, stage: str) -> str:
    """Canonical JSON of the scene a job of ``stage`` ('prepare' or 'shear') of point ``name`` runs."""
    full = rw._drop_none(json.loads(full_scene(config, name).to_json()))
    if stage == "prepare":
        full = {k: v for k, v in full.items() if k in rw.PREPARE_SECTIONS}
        full["name"] = packing_point(config, name)
    elif stage != "shear":
        raise ValueError(f"stage {stage!r}: allowed: 'prepare', 'shear'")
    return rw.canonical_json(full)


def _prepare_key(config: dict, name: str) -> str:
    full = json.loads(full_scene(config, name).to_json())
    return rw.canonical_json({k: v for k, v in full.items() if k in rw.PREPARE_SECTIONS and k != "name"})


def shear_point(config: dict, name: str) -> str:
    """The point whose shear run ``name`` analyses: the reference for analysis-only knobs, else itself."""
    return REFERENCE if _point(config, name).analysis_only else name


def packing_point(config: dict, name: str) -> str:
    """The point whose packing the shear run of ``name`` starts from (the reference's if identical)."""
    name = shear_point(config, name)
    if name == REFERENCE or _prepare_key(config, name) == _prepare_key(config, REFERENCE):
        return REFERENCE
    return name


def path(point: str, stage: str) -> str:
    return f"results/accuracy/{point}/{STAGE_FILES[stage]}"


def benchmark(point: str, stage: str) -> str:
    return f"results/benchmarks/acc_{stage}/{point}.tsv"


# ----------------------------------------------------------------------------- analysis settings


def field_settings(config: dict, name: str) -> dict:
    """Keyword arguments of analysis.fields.FieldSettings of one point."""
    p = _point(config, name)
    out = rw.field_settings(config)
    t0, t1 = reference_window(config)
    ref = full_scene(config, REFERENCE)
    dt_snap = ref.shear.snapshot_interval
    n_ref = round((t1 - t0) / dt_snap)
    if p.knob == "f_o":
        s = ref.shear.f_o / p.value
        out.update(t_start=t0 * s, t_end=t1 * s)
    elif p.knob == "t_start":
        out.update(t_start=p.value, t_end=p.value + n_ref * dt_snap)
    elif p.knob == "window_snapshots":
        out.update(t_end=t0 + p.value * dt_snap)
    elif p.knob == "bin_size":
        out.update(dr=p.value, dz=p.value)
    out["t_start"], out["t_end"] = round(out["t_start"], 9), round(out["t_end"], 9)
    return dict(sorted(out.items()))


def simulated_time(config: dict, name: str) -> float:
    """Shearing time this point needs: the run's duration, or the window's end for analysis-only points, s."""
    p = _point(config, name)
    if p.analysis_only:
        return float(field_settings(config, name)["t_end"])
    return float(full_scene(config, name).shear.duration)


def cost_parts(config: dict, name: str) -> list[tuple[str, float]]:
    """(benchmark file, factor) whose sum of wall seconds is what producing ``name`` alone costs.

    An analysis-only point is charged the reference packing and the share
    t_end / duration of the reference shear run that its window needs.
    """
    sp, pp = shear_point(config, name), packing_point(config, name)
    share = simulated_time(config, name) / float(full_scene(config, sp).shear.duration)
    return [(benchmark(pp, "prepare"), 1.0), (benchmark(sp, "shear"), share),
            (benchmark(name, "fields"), 1.0), (benchmark(name, "bands"), 1.0)]


def study_spec(config: dict) -> dict:
    """Everything the collecting rule needs, JSON-able (passed as ONE params string)."""
    sec = section(config)
    rows = []
    for name, p in points(config).items():
        scene = full_scene(config, name)
        from simcore.scene import shortest_contact_time

        sp = shear_point(config, name)
        rows.append({
            "name": name, "knob": p.knob, "value": p.value, "analysis_only": p.analysis_only,
            "unit": KNOBS[p.knob][1] if p.knob in KNOBS else "",
            "fields": path(name, "fields"), "bands": path(name, "bands"), "shear": path(sp, "shear"),
            "t_max": simulated_time(config, name), "share": cost_parts(config, name)[1][1],
            "cost_parts": cost_parts(config, name), "dt": scene.numerics.dt,
            "dt_over_tc": scene.numerics.dt / shortest_contact_time(scene),
            "R_i": scene.geometry.R_i,
        })
    return {"reference": REFERENCE, "points": rows, "compare": dict(sorted(sec.get("compare", {}).items())),
            "knob_long_names": {k: v[2] for k, v in KNOBS.items()}}


def targets(config: dict) -> list[str]:
    return list(OUTPUTS.values())


def validate(config: dict) -> None:
    """Cross-key checks of accuracy_cost (the config schema checked types and ranges): every point's scene loads."""
    from simcore.scene import SceneError

    if not enabled(config):
        return
    errors = []
    t0, t1 = reference_window(config)
    try:
        names = point_names(config)
    except rw.ConfigError as exc:
        raise rw.ConfigError(str(exc)) from exc
    for name in names:
        try:
            scene = full_scene(config, name)
            fs = field_settings(config, name)
        except (SceneError, rw.ConfigError) as exc:
            errors.append(f"config accuracy_cost point {name}: {exc}")
            continue
        sh = scene.shear
        ratio = sh.snapshot_interval / sh.energy_interval
        if abs(ratio - round(ratio)) > 1e-6:
            errors.append(f"config accuracy_cost point {name}: shear.snapshot_interval = {sh.snapshot_interval} s "
                          f"must be a whole multiple of energy_interval = {sh.energy_interval} s")
        if fs["t_end"] > simulated_time(config, shear_point(config, name)) + 1e-9:
            errors.append(f"config accuracy_cost point {name}: averaging window ends at {fs['t_end']} s; allowed: "
                          f"<= the reference's shear.duration = {sh.duration} s")
    if errors:
        raise rw.ConfigError("\n".join(errors))


# ----------------------------------------------------------------------------- cluster resources


def job_mem_mb(config: dict, name: str) -> int:
    n = rw.estimated_particles(full_scene(config, name))
    mb = (rw.RESOURCE_BASE_MB + rw.RESOURCE_BYTES_PER_PARTICLE * n / 2**20) * rw.RESOURCE_MEM_SAFETY
    return int(-(-mb // 100) * 100)


def job_runtime_minutes(config: dict, name: str, stage: str, threads: int) -> int:
    steps = rw.particle_steps(full_scene(config, name), stage)
    minutes = steps / (rw.THROUGHPUT_PER_THREAD * max(1, int(threads))) * rw.RUNTIME_SAFETY / 60.0
    return max(1, min(int(-(-minutes // 1)) + rw.RUNTIME_STARTUP_MINUTES, rw.max_runtime_minutes()))
