"""The accuracy-cost study laid out from a workflow config: its points, runs, scenes and the files they need.

Contract (nothing here imports Snakemake or the workflow; simcore is imported lazily):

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
  Every point is the reference's :class:`~analysis.study.apply.Setup` with its
  (knob, value) pairs applied by the per-knob functions ``apply_<knob>`` in the
  fixed order ``ORDER`` (analysis.study.apply), then ``finish``:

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
  grid scene, so the SAME rules and scripts run it (results/<point>/, see
  ``ringshear_workflow.runs``).
- ``packing_point`` / ``shear_point`` say whose packing and shear run a point
  uses: a point whose prepare sections (the name aside) equal those of an
  earlier point reuses that packing (the reference's for f_o; combinations with
  the same dt, wedge and k_n share one), analysis-only points reuse the
  reference shear run; so changing a value of one knob adds only that point's
  chain and analysis-only knobs add no simulation job.
- ``study_spec(config)`` is everything the collecting rule needs (files,
  cost parts, settings): the typed seam ``analysis.study.knobs.StudySpec`` of
  frozen ``StudyPoint`` records, as its JSON-able dict (one params string of
  the rule; ``StudySpec.from_json`` reads it back). The knobs (tags, units,
  long names, analysis-only) are ``analysis.study.knobs.KNOBS``, defined there once.

The workflow's own terms (its config error, the one spelling of a number in a file name, the analysis
settings of its config, its config validation and grid) reach the study as ONE :class:`WorkflowTerms`
record: ``StudyLayout(terms)`` is the study in those terms, and ringshear_workflow.study_runs binds the
one the workflow runs (``rw.STUDY``). The planner (analysis.study.planner) reads the terms from it too.
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any, Callable

from ..scene_dicts import PREPARE_SECTIONS, canonical_json, deep_merge, drop_none
from .apply import APPLY, ORDER, Setup, _load, _probe, _with_dt, finish
from .knobs import COMBINATION, KNOBS, NOISE, RATE, REFERENCE_KNOB, StudyPoint, StudyRun, StudySpec


@dataclass(frozen=True)
class WorkflowTerms:
    """What the study takes from the workflow that runs it (``analysis`` never imports the workflow).

    ``error`` is raised for a bad config (naming the key, the value and the allowed range);
    ``format_number`` / ``number_re`` the one spelling of a number in a file name and its regex;
    ``field_settings(config)`` the keywords of analysis.fields.FieldSettings from config ``analysis``;
    for the planner: ``validate_config(config)`` (closed schema, defaults filled), a grid's
    ``scene_names(config)``, ``grid_scene(config, name)`` (its validated simcore Scene),
    ``scene_name(H, mu, seed)`` and ``ensemble_of(scene)``.
    """
    error: type[Exception]
    format_number: Callable[[float], str]
    number_re: str
    field_settings: Callable[[dict], dict]
    validate_config: Callable[[dict], dict]
    scene_names: Callable[[dict], list]
    grid_scene: Callable[[dict, str], Any]
    scene_name: Callable[[float, float, int], str]
    ensemble_of: Callable[[str], str]


@dataclass(frozen=True)
class Point:
    name: str
    knob: str          # the knob, REFERENCE_KNOB, COMBINATION, RATE or NOISE
    value: float       # the knob's value (the rate axis: f_o; reference, combinations, noise: nan)
    analysis_only: bool
    settings: tuple[tuple[str, float], ...] = ()   # (knob, value) pairs applied to the reference, in ORDER


@dataclass(frozen=True)
class StudyLayout:
    """The study's points, runs, scenes and files from a workflow config (module docstring), in ``terms``."""
    terms: WorkflowTerms

    #: the name of the study's reference point
    REFERENCE = "acc_ref"
    PREFIX = "acc_"
    COMBO_TAG = "combo"
    RATE_TAG = "rate"
    #: the noise floor: the reference's settings with the seeds accuracy_cost.noise_seeds
    NOISE_POINT = PREFIX + "noise"
    #: names of combinations (config accuracy_cost.combinations)
    COMBO_NAME_RE = r"[a-z0-9]+"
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

    @property
    def POINT_RE(self) -> str:
        """Regex of a study point's name: acc_ref, acc_noise, acc_<tag><number>, acc_combo<name>."""
        return (self.PREFIX + r"(?:ref|noise|(?:" + "|".join([k.tag for k in KNOBS.values()] + [self.RATE_TAG])
                + r")" + self.terms.number_re + "|" + self.COMBO_TAG + self.COMBO_NAME_RE + ")")

    @property
    def STUDY_RUN_RE(self) -> str:
        """One seed of a point: acc_dt10_s2 (the same seed spelling as a grid scene's)."""
        return self.POINT_RE + r"_s[0-9]+"

    @staticmethod
    def enabled(config: dict) -> bool:
        return bool(config.get("accuracy_cost"))

    def section(self, config: dict) -> dict:
        if not self.enabled(config):
            raise self.terms.error("config accuracy_cost: missing; allowed: a mapping with reference and knobs "
                                   "(config/accuracy.yaml)")
        return config["accuracy_cost"]

    def point_name(self, knob: str, value: float) -> str:
        return f"{self.PREFIX}{KNOBS[knob].tag}{self.terms.format_number(value)}"

    @classmethod
    def combination_name(cls, name: str) -> str:
        return f"{cls.PREFIX}{cls.COMBO_TAG}{name}"

    def rate_name(self, f_o: float) -> str:
        return f"{self.PREFIX}{self.RATE_TAG}{self.terms.format_number(f_o)}"

    def _settings_of(self, where: str, knobs) -> tuple[tuple[str, float], ...]:
        if not isinstance(knobs, dict):
            raise self.terms.error(f"{where}: {knobs!r}: allowed: a mapping knob -> value")
        for knob, v in knobs.items():
            if knob not in KNOBS:
                raise self.terms.error(f"{where}.{knob}: allowed: {', '.join(KNOBS)}")
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise self.terms.error(f"{where}.{knob} = {v!r}: allowed: a number")
        return tuple((k, float(knobs[k])) for k in ORDER if k in knobs)

    def combination_settings(self, config: dict) -> dict[str, tuple[tuple[str, float], ...]]:
        """Combination name -> its (knob, value) pairs in ORDER, checked (the schema checks types and ranges)."""
        out = {}
        for name, knobs in self.section(config).get("combinations", {}).items():
            where = f"config accuracy_cost.combinations.{name}"
            if not re.fullmatch(self.COMBO_NAME_RE, str(name)):
                raise self.terms.error(f"{where}: name {name!r}: allowed: lower-case letters and digits ([a-z0-9]+)")
            if not isinstance(knobs, dict) or not knobs:
                raise self.terms.error(f"{where}: {knobs!r}: allowed: a mapping knob -> value, at least one knob")
            out[str(name)] = self._settings_of(where, knobs)
        return out

    def rate_section(self, config: dict) -> tuple[tuple[tuple[str, float], ...], list[float]]:
        """(base settings, rates) of accuracy_cost.rate; ((), []) when there is no rate axis."""
        rate = self.section(config).get("rate") or {}
        base = self._settings_of("config accuracy_cost.rate.base", rate.get("base", {}))
        if any(k == "f_o" for k, _ in base):
            raise self.terms.error("config accuracy_cost.rate.base.f_o: allowed: not set (the axis varies f_o)")
        return base, [float(v) for v in rate.get("f_o", [])]

    def describe_settings(self, settings) -> str:
        """Compact text of (knob, value) pairs in the point-name tags: 'win20 fo0.2 wedge15 dt11'."""
        return " ".join(f"{KNOBS[k].tag}{self.terms.format_number(v)}" for k, v in settings)

    def points(self, config: dict) -> dict[str, Point]:
        """Point name -> Point: the reference, the noise floor (if noise_seeds), the knobs in KNOBS order
        (values in config order), the rate axis (rates in config order), then the combinations."""
        sec = self.section(config)
        out = {self.REFERENCE: Point(self.REFERENCE, REFERENCE_KNOB, math.nan, False)}
        if sec.get("noise_seeds"):
            out[self.NOISE_POINT] = Point(self.NOISE_POINT, NOISE, math.nan, False)
        for knob in sec.get("knobs", {}):
            if knob not in KNOBS:
                raise self.terms.error(f"config accuracy_cost.knobs.{knob}: allowed: {', '.join(KNOBS)}")
        for knob in KNOBS:
            for v in sec.get("knobs", {}).get(knob, []):
                name = self.point_name(knob, v)
                if name in out:
                    raise self.terms.error(f"config accuracy_cost.knobs.{knob}: value {v!r} gives point {name} "
                                           "twice; allowed: distinct values")
                out[name] = Point(name, knob, float(v), KNOBS[knob].analysis_only, ((knob, float(v)),))
        base, rates = self.rate_section(config)
        for v in rates:
            settings = tuple(sorted(base + (("f_o", v),), key=lambda kv: ORDER.index(kv[0])))
            out[self.rate_name(v)] = Point(self.rate_name(v), RATE, v, False, settings)
        for combo, settings in self.combination_settings(config).items():
            name = self.combination_name(combo)
            out[name] = Point(name, COMBINATION, math.nan, all(KNOBS[k].analysis_only for k, _ in settings),
                              settings)
        return out

    def point_names(self, config: dict) -> list[str]:
        return list(self.points(config))

    def _point(self, config: dict, name: str) -> Point:
        pts = self.points(config)
        if name not in pts:
            raise self.terms.error(f"accuracy point {name!r}: not in the study; allowed: {', '.join(pts)}")
        return pts[name]

    def paired_with(self, config: dict, name: str) -> str:
        """The point whose runs (same seed; the noise floor: the reference's seed at the same position)
        the deviations of ``name`` are taken from: the reference, or for the rate axis its slowest
        rate; '' for the reference itself and the slowest rate."""
        p = self._point(config, name)
        if p.knob == REFERENCE_KNOB:
            return ""
        if p.knob == RATE:
            slowest = self.rate_name(min(self.rate_section(config)[1]))
            return "" if name == slowest else slowest
        return self.REFERENCE

    # ------------------------------------------------------------------------- seeds and runs

    def seeds(self, config: dict) -> tuple[int, ...]:
        """Packing seeds of every point (accuracy_cost.seeds, default 1, 2, 3); the reference runs the same."""
        return tuple(int(s) for s in self.section(config).get("seeds", self.DEFAULT_SEEDS))

    def point_seeds(self, config: dict, name: str) -> tuple[int, ...]:
        """The seeds a point runs: accuracy_cost.noise_seeds for the noise floor, else the study's seeds."""
        if name == self.NOISE_POINT:
            return tuple(int(s) for s in self.section(config).get("noise_seeds", []))
        return self.seeds(config)

    @staticmethod
    def run_name(point: str, seed: int) -> str:
        return f"{point}_s{int(seed)}"

    def split_run(self, run: str) -> tuple[str, int]:
        """``acc_dt10_s2`` -> ("acc_dt10", 2)."""
        m = re.fullmatch(rf"({self.POINT_RE})_s([0-9]+)", run)
        if not m:
            raise self.terms.error(f"study run {run!r}: allowed: the pattern acc_<point>_s<seed>")
        return m.group(1), int(m.group(2))

    def runs(self, config: dict, name: str) -> list[str]:
        """The run names of one point, one per seed."""
        return [self.run_name(name, s) for s in self.point_seeds(config, name)]

    def all_runs(self, config: dict) -> list[str]:
        """Every run the study analyses, in study order."""
        return [r for p in self.points(config) for r in self.runs(config, p)]

    def _check_seeds(self, config: dict) -> None:
        sec = self.section(config)
        s, noise = self.seeds(config), self.point_seeds(config, self.NOISE_POINT)
        if len(s) < 2:
            raise self.terms.error(f"config accuracy_cost.seeds = {list(s)}: allowed: at least 2 distinct seeds "
                                   "(a paired standard error needs 2; the study uses 3)")
        if noise and (len(noise) != len(s) or set(noise) & set(s)):
            raise self.terms.error(f"config accuracy_cost.noise_seeds = {list(noise)}: allowed: as many seeds as "
                                   f"accuracy_cost.seeds = {list(s)}, none of them the same")
        if "rate" in sec and len(self.rate_section(config)[1]) < 2:
            raise self.terms.error("config accuracy_cost.rate.f_o: allowed: at least 2 rates (the slowest is the "
                                   "axis's reference)")

    # ------------------------------------------------------------------------- scenes

    def reference_partial(self, config: dict) -> dict:
        """The reference's partial scene (without dt): scene_defaults + reference.scene + (name, H, mu)."""
        ref = self.section(config)["reference"]
        scene = deep_merge(config.get("scene_defaults", {}), ref.get("scene", {}))
        return deep_merge(scene, {"name": self.REFERENCE, "filling": {"fill_height": ref["fill_height"]},
                                  "material": {"mu": ref["mu"]}})

    @staticmethod
    def reference_window(config: dict) -> tuple[float, float]:
        """(t_start, t_end) of the reference's averaging window, s (config analysis)."""
        a = config["analysis"]
        return float(a["t_start"]), float(a["t_end"])

    def reference_setup(self, config: dict) -> Setup:
        """The reference's Setup: its partial scene, the analysis window, dt_fraction of the reference."""
        base = self.reference_partial(config)
        sh = _probe(_with_dt(base, float(self.section(config)["reference"]["dt_fraction"]))).shear
        return Setup(partial=base, window=self.reference_window(config), snapshot_interval=sh.snapshot_interval,
                     time_scale=1.0, window_changed=False, bin_size=None,
                     dt_fraction=float(self.section(config)["reference"]["dt_fraction"]))

    def reference_settings(self, config: dict) -> dict[str, float]:
        """The reference's value of every knob (knob -> value in the knob's units)."""
        setup = self.reference_setup(config)
        scene = _probe(setup.partial)
        t0, t1 = setup.window
        return {"dt_fraction": setup.dt_fraction, "f_o": scene.shear.f_o,
                "wedge_angle_deg": scene.geometry.wedge_angle_deg, "k_n": scene.material.k_n, "t_start": t0,
                "window_snapshots": round((t1 - t0) / setup.snapshot_interval, 6),
                "bin_size": float(self.terms.field_settings(config)["dr"])}

    def setup_of(self, config: dict, settings) -> Setup:
        """The reference's Setup with ``settings`` ((knob, value) pairs) applied in ORDER."""
        setup = self.reference_setup(config)
        given = dict(settings)
        for knob in ORDER:
            if knob in given:
                setup = APPLY[knob](setup, float(given[knob]))
        return setup

    def _run_point(self, run: str) -> tuple[str, int]:
        return self.split_run(run)

    def scene_partial(self, config: dict, run: str) -> dict:
        """The partial scene of one run (its point's knobs applied in ORDER to the reference, its seed), dt
        included."""
        name, seed = self._run_point(run)
        p = self._point(config, name)
        part = finish(self.setup_of(config, p.settings), self.shear_point(config, run), p.analysis_only)
        return deep_merge(part, {"filling": {"seed": seed}})

    def full_scene(self, config: dict, run: str):
        return _load(self.scene_partial(config, run))

    def scene_json(self, config: dict, run: str, stage: str) -> str:
        """Canonical JSON of the scene a job of ``stage`` ('prepare' or 'shear') of study run ``run`` runs."""
        full = drop_none(json.loads(self.full_scene(config, run).to_json()))
        if stage == "prepare":
            full = {k: v for k, v in full.items() if k in PREPARE_SECTIONS}
            full["name"] = self.packing_point(config, run)
        elif stage != "shear":
            raise ValueError(f"stage {stage!r}: allowed: 'prepare', 'shear'")
        return canonical_json(full)

    def _prepare_key(self, config: dict, run: str) -> str:
        full = json.loads(self.full_scene(config, run).to_json())
        return canonical_json({k: v for k, v in full.items() if k in PREPARE_SECTIONS and k != "name"})

    def shear_point(self, config: dict, run: str) -> str:
        """The run whose shear run ``run`` analyses: the reference's of its seed for analysis-only knobs, else
        itself."""
        name, seed = self._run_point(run)
        return self.run_name(self.REFERENCE, seed) if self._point(config, name).analysis_only else run

    def packing_point(self, config: dict, run: str) -> str:
        """The run whose packing the shear run of ``run`` starts from: the first run of the same seed (the
        reference first, in study order) whose prepare sections equal those of ``run``'s shear run."""
        run = self.shear_point(config, run)
        name, seed = self._run_point(run)
        if name == self.REFERENCE:
            return run
        key = self._prepare_key(config, run)
        for other in self.points(config):
            if seed not in self.point_seeds(config, other):
                continue
            candidate = self.run_name(other, seed)
            if candidate == run or (self.shear_point(config, candidate) == candidate
                                    and self._prepare_key(config, candidate) == key):
                return candidate
        return run

    @classmethod
    def path(cls, run: str, stage: str) -> str:
        """A run's file of ``stage`` ('prepare', 'shear', 'fields', 'bands'): results/<run>/<file>, made by the
        same rules as a grid scene's (workflow/rules/simulate.smk, analyse.smk)."""
        return f"results/{run}/{cls.STAGE_FILES[stage]}"

    @staticmethod
    def benchmark(run: str, stage: str) -> str:
        """The benchmark file of a run's ``stage`` job (the rules' benchmark: results/benchmarks/<rule>/<run>.tsv)."""
        return f"results/benchmarks/{stage}/{run}.tsv"

    # ------------------------------------------------------------------------- analysis settings

    def field_settings(self, config: dict, run: str) -> dict:
        """Keyword arguments of analysis.fields.FieldSettings of one run."""
        name, _ = self._run_point(run)
        setup = self.setup_of(config, self._point(config, name).settings)
        out = self.terms.field_settings(config)
        out["t_start"], out["t_end"] = (round(t, 9) for t in setup.window)
        if setup.bin_size is not None:
            out.update(dr=setup.bin_size, dz=setup.bin_size)
        return dict(sorted(out.items()))

    def simulated_time(self, config: dict, run: str) -> float:
        """Shearing time this run needs: the run's duration, or the window's end for analysis-only points, s."""
        name, _ = self._run_point(run)
        if self._point(config, name).analysis_only:
            return float(self.field_settings(config, run)["t_end"])
        return float(self.full_scene(config, run).shear.duration)

    def cost_parts(self, config: dict, run: str) -> list[tuple[str, str, float]]:
        """(output file, benchmark file, factor) triples whose weighted job costs are what producing ``run`` alone
        costs: its packing, (the share it needs of) its shear run, its fields and its bands.

        An analysis-only point is charged the reference packing and the share t_end / duration of the
        reference shear run that its window needs.
        """
        sp, pp = self.shear_point(config, run), self.packing_point(config, run)
        share = self.simulated_time(config, run) / float(self.full_scene(config, sp).shear.duration)
        path, benchmark = self.path, self.benchmark
        return [(path(pp, "prepare"), benchmark(pp, "prepare"), 1.0),
                (path(sp, "shear"), benchmark(sp, "shear"), share),
                (path(run, "fields"), benchmark(run, "fields"), 1.0),
                (path(run, "bands"), benchmark(run, "bands"), 1.0)]

    def study_run(self, config: dict, run: str, pair_seed: int) -> StudyRun:
        _, seed = self._run_point(run)
        parts = self.cost_parts(config, run)
        return StudyRun(run=run, seed=seed, pair_seed=pair_seed, fields=self.path(run, "fields"),
                        bands=self.path(run, "bands"), shear=self.path(self.shear_point(config, run), "shear"),
                        t_max=self.simulated_time(config, run), share=parts[1][2], cost_parts=tuple(parts))

    def study_point(self, config: dict, name: str) -> StudyPoint:
        """The analysis's record of one point: its knob, runs per seed (files, cost parts), pairing, time step."""
        from simcore.scene import shortest_contact_time

        p = self._point(config, name)
        point_runs = self.runs(config, name)
        scene = self.full_scene(config, point_runs[0])
        # the noise floor pairs by position
        pairs = dict(zip(self.point_seeds(config, name), self.seeds(config), strict=True))
        return StudyPoint(
            name=name, knob=p.knob, value=p.value, analysis_only=p.analysis_only,
            unit=KNOBS[p.knob].unit if p.knob in KNOBS else ("s-1" if p.knob == RATE else ""),
            runs=tuple(self.study_run(config, r, pairs[self.split_run(r)[1]]) for r in point_runs),
            paired_with=self.paired_with(config, name), dt=scene.numerics.dt,
            dt_over_tc=scene.numerics.dt / shortest_contact_time(scene), R_i=scene.geometry.R_i,
            settings=self.describe_settings(p.settings), combination=p.settings)

    def study(self, config: dict) -> StudySpec:
        """The typed study the collecting rule hands the analysis (analysis.study.knobs.StudySpec)."""
        return StudySpec(self.REFERENCE, tuple(self.study_point(config, name) for name in self.points(config)),
                         dict(sorted(self.section(config).get("compare", {}).items())),
                         self.reference_settings(config))

    def study_spec(self, config: dict) -> dict:
        """Everything the collecting rule needs, JSON-able (passed as ONE params string): ``study(config)`` as a
        dict."""
        return self.study(config).to_dict()

    @classmethod
    def targets(cls, config: dict) -> list[str]:
        return list(cls.OUTPUTS.values())

    def validate(self, config: dict) -> None:
        """Cross-key checks of accuracy_cost (the config schema checked types and ranges): seeds, and every
        point's scene loads."""
        from simcore.scene import SceneError

        if not self.enabled(config):
            return
        errors = []
        self._check_seeds(config)
        names = self.point_names(config)
        for name in names:
            run = self.runs(config, name)[0]
            try:
                scene = self.full_scene(config, run)
                fs = self.field_settings(config, run)
            except (SceneError, self.terms.error) as exc:
                errors.append(f"config accuracy_cost point {name}: {exc}")
                continue
            sh = scene.shear
            ratio = sh.snapshot_interval / sh.energy_interval
            if abs(ratio - round(ratio)) > 1e-6:
                errors.append(f"config accuracy_cost point {name}: shear.snapshot_interval = {sh.snapshot_interval} "
                              f"s must be a whole multiple of energy_interval = {sh.energy_interval} s")
            sp = self.shear_point(config, run)
            if fs["t_end"] > self.simulated_time(config, sp) + 1e-9:
                errors.append(f"config accuracy_cost point {name}: averaging window ends at {fs['t_end']} s; "
                              f"allowed: <= shear.duration = {self.simulated_time(config, sp)} s of the run it "
                              f"analyses ({sp})")
        if errors:
            raise self.terms.error("\n".join(errors))
