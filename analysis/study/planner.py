"""The planner: the cheapest knob settings whose predicted deviations meet stated tolerances.

    python -m ringshear_workflow plan --tolerance R_c=1mm --tolerance mu_eff=5% [--budget 30min]
                                      [--seeds 3] -o planned.yaml

Contract: ``make_plan(study, models, study_config, tolerances, ...)`` reads the committed study results
(reports/accuracy/data/models.json, fitted by analysis.study.fit from the seed-paired study) and the
study's config (config/accuracy.yaml over config/config.yaml: the reference scene), searches every
combination of the knob values of :func:`candidates` (the values the study measured and the
reference's, never outside the measured range) with analysis.study.search, and returns a
:class:`Plan`. ``study`` is the study's layout in the workflow's terms
(analysis.study.layout.StudyLayout; the workflow's is ``rw.STUDY``): the planner reads configs, the
grid and the workflow's config errors through it, never importing the workflow; ``main(argv, study)``
is the command line (``python -m ringshear_workflow plan`` calls it), whose argument errors are
:class:`PlanError`. The prediction for a setting S, per quantity q:

- bias = the sum over the knobs of |the knob's fitted model at S's value| (0 at the reference's value),
  the rate model at the band's inertial number I(f_o) included (0 at the slowest rate): a bound on the
  deviation from the reference scene sheared at the study's slowest rate (the paper's f_o = 0.01 s-1).
  Each knob was measured alone, so the bound does not let their signs cancel (the signed sum is
  reported beside it);
- se = sqrt(sum of the models' prediction SEs^2 + (sd_q(S)/sqrt(seeds))^2), with sd_q(S) the
  reference's across-seed sd scaled by sqrt(n_ref/n) for the window's snapshots and sqrt(N_ref/N) for
  the particle count (the 1/sqrt(samples) noise models);
- a setting is feasible when |bias| + margin x se <= tolerance for every stated tolerance
  (margin 2 by default) and, with a budget, when its predicted wall time is within it.

Cost: per seed, CPU seconds = the fitted job models of analysis.study.fit (shear: its measured
fixed cost + particle-steps / throughput + the snapshots' cost; packing: settling particle-steps;
fields: particles x window snapshots; bands: a constant), particle-steps = N(wedge) x duration / dt,
duration the window's end at the planned rate, settling steps scaled from the study's with dt;
wall time on this machine = the seeds' job chains scheduled on
``cores`` workers, each job's CPU time times the measured wall/CPU ratio, plus the measured workflow
overhead. ``planned_config`` is the plan as a ready-to-run workflow config (the reference scene with
the planned knobs, applied by the study's own knob functions, and the grid of its (H, mu) x seeds);
``-o planned.yaml`` writes it and the prediction beside it (``planned.prediction.json``), which
benchmarks/validate_plan.py (analysis.study.validation) compares with a real run. Both record the command
that wrote them (:func:`recorded_command`) with its paths relative to the working directory, so that a
committed plan holds no absolute path of the computer that wrote it.
"""
from __future__ import annotations

import argparse
import dataclasses
import heapq
import json
import math
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..scene_dicts import deep_merge
from .apply import finish
from .layout import StudyLayout
from .predict import bias_bound

STUDY_CONFIG = ("config/config.yaml", "config/accuracy.yaml")
#: Snakemake start-up and DAG building plus the ensemble job of a one-scene config, s: a no-op
#: `./run.sh -n` takes about 5 s without the SLURM plugin (benchmarks/README.md) and an ensemble job
#: 2.3-2.9 s of wall time (reports/default/data/benchmarks/ensemble/)
WORKFLOW_OVERHEAD_S = 8.0
_UNITS = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "": 1.0}
_TIME = {"s": 1.0, "": 1.0, "min": 60.0, "h": 3600.0}


class PlanError(ValueError):
    """A bad argument of the planner (a tolerance, a budget, a knob to fix); the message names it and the
    allowed values."""


@dataclass(frozen=True)
class Plan:
    feasible: bool
    settings: dict | None
    predictions: dict        # q -> (bias bound, se)
    cpu_per_seed: float      # s
    wall: float              # s, all seeds on ``cores`` cores
    message: str
    binding: str | None
    tolerances: dict         # q -> absolute tolerance
    signed: dict = dataclasses.field(default_factory=dict)   # q -> (signed sum of the knobs' biases, se)


def parse_tolerance(text: str, quantities: dict) -> tuple[str, float]:
    """'R_c=1mm' -> ('R_c', 0.001); 'mu_eff=5%' -> ('mu_eff', 0.05 x |reference value|)."""
    m = re.fullmatch(r"\s*([A-Za-z_0-9]+)\s*=\s*([0-9.eE+-]+)\s*(%|mm|um|µm|m)?\s*", text)
    if not m:
        raise PlanError(f"--tolerance {text!r}: allowed: QUANTITY=VALUE[unit], e.g. R_c=1mm or mu_eff=5%")
    q, value, unit = m.group(1), float(m.group(2)), m.group(3) or ""
    if q not in quantities or not quantities[q].get("tolerance_key"):
        allowed = ", ".join(k for k, v in quantities.items() if v.get("tolerance_key"))
        raise PlanError(f"--tolerance {text!r}: quantity {q!r}; allowed: {allowed}")
    if not value > 0:
        raise PlanError(f"--tolerance {text!r}: allowed: a value > 0")
    if unit == "%":
        ref = quantities[q]["reference_value"]
        if ref is None:
            raise PlanError(f"--tolerance {text!r}: the study has no reference value of {q} to take a percentage of")
        return q, value / 100.0 * abs(ref)
    if quantities[q]["units"] != "m" and unit not in ("",):
        raise PlanError(f"--tolerance {text!r}: {q} is dimensionless; allowed: a number or a percentage")
    return q, value * _UNITS[unit]


def parse_duration(text: str) -> float:
    """'30min' -> 1800.0, '2h', '90s', '600' (s)."""
    m = re.fullmatch(r"\s*([0-9.]+)\s*(s|min|h)?\s*", text)
    if not m or not float(m.group(1)) > 0:
        raise PlanError(f"--budget {text!r}: allowed: a positive duration such as 600, 90s, 30min or 2h")
    return float(m.group(1)) * _TIME[m.group(2) or ""]


def candidates(models: dict) -> dict[str, list[float]]:
    """Per knob the values to search: the study's measured values and the reference's (dt_fraction also
    every integer between), never outside the measured range."""
    ref = models["reference"]["settings"]
    out: dict[str, set] = {}
    for knob in models["bias"]:
        key = "f_o" if knob == "rate" else knob
        values = {float(ref[key])} if key in ref else set()
        if knob == "rate":
            values |= set(models["rate_inertial"].get("f_o_values", []))
        else:
            values |= {float(v) for v in models.get("values", {}).get(knob, [])}
        if knob == "dt_fraction":
            lo, hi = min(values), max(values)
            values |= set(range(int(math.ceil(lo)), int(hi) + 1))
        out[key] = values
    return {k: sorted(v) for k, v in out.items()}


class Predictor:
    """Bias, SE and cost of a setting (the module docstring's formulas), from the fitted models."""

    def __init__(self, models: dict, reference_setup, seeds: int):
        self.models, self.seeds = models, seeds
        self.ref = models["reference"]
        self.ref_settings = self.ref["settings"]
        self.t_c = self.ref["dt"] / self.ref["dt_over_tc"]
        self.snapshot_interval = reference_setup.snapshot_interval
        self.quantities = models["quantities"]

    def particles(self, s: dict) -> float:
        table = {float(k): v for k, v in self.ref["wedge_particles"].items() if v}
        angle = float(s.get("wedge_angle_deg", self.ref_settings["wedge_angle_deg"]))
        if angle in table:
            return table[angle]
        ref_angle = float(self.ref_settings["wedge_angle_deg"])
        return table[ref_angle] * angle / ref_angle   # unmeasured angle: particles scale with the angle

    def predict(self, s: dict) -> dict:
        """Per quantity (bias bound, se): the bound is the sum of the knobs' |bias| (the knobs were
        measured one at a time, so their signs are not trusted to cancel in a combination)."""
        return {q: (bound, se) for q, (_, bound, se) in self.predict_terms(s).items()}

    def predict_signed(self, s: dict) -> dict:
        """Per quantity (signed sum of the knobs' biases, se): what the combination's deviation would be
        if the knobs' effects added with their signs."""
        return {q: (signed, se) for q, (signed, _, se) in self.predict_terms(s).items()}

    def predict_terms(self, s: dict) -> dict:
        out = {}
        n_win = float(s.get("window_snapshots", self.ref_settings["window_snapshots"]))
        n_ref_win = float(self.ref_settings["window_snapshots"])
        scale_noise = math.sqrt(n_ref_win / n_win) * math.sqrt(self.ref["n_particles"] / self.particles(s))
        biases = bias_bound(self.models, s)
        for q, info in self.quantities.items():
            b = biases.get(q)
            bias, bound, se = (b.signed, b.bound, b.se) if b is not None else (0.0, 0.0, 0.0)
            sd = info.get("reference_sd")
            sd = sd * scale_noise if sd is not None else math.nan
            out[q] = (bias, bound, math.sqrt(se * se + sd * sd / self.seeds))
        return out

    def job_cpu(self, s: dict, n_particles: float | None = None) -> dict[str, float]:
        """CPU seconds of each job of one seed (of ``n_particles`` mobile particles; default: the study
        scene's count in the planned wedge)."""
        jobs = self.models["cost"]["jobs"]
        n = self.particles(s) if n_particles is None else float(n_particles)
        k_n = float(s.get("k_n", self.ref_settings["k_n"]))
        dt = self.t_c * math.sqrt(float(self.ref_settings["k_n"]) / k_n) / float(
            s.get("dt_fraction", self.ref_settings["dt_fraction"]))
        n_win = float(s.get("window_snapshots", self.ref_settings["window_snapshots"]))
        t_start = float(s.get("t_start", self.ref_settings["t_start"]))
        time_scale = float(self.ref_settings["f_o"]) / float(s.get("f_o", self.ref_settings["f_o"]))  # strain kept
        duration = (t_start + n_win * self.snapshot_interval) * time_scale
        snapshots = round(duration / (self.snapshot_interval * time_scale)) + 1
        settle_steps = n * self.models["cost"]["settle_time"] / dt
        sh, pr, fi = jobs["shear"], jobs["prepare"], jobs["fields"]
        return {"prepare": pr["a"] + pr["b"] * settle_steps,
                "shear": sh["a"] + sh["b"] * n * duration / dt + sh["c"] * n * snapshots,
                "fields": fi["a"] + fi["b"] * n * n_win, "bands": jobs["bands"]["a"]}

    def cpu_per_seed(self, s: dict) -> float:
        return sum(self.job_cpu(s).values())

    def wall(self, s: dict, cores: int = 2) -> float:
        return schedule_wall([list(self.job_cpu(s).values())] * self.seeds, cores,
                             self.models["cost"]["wall_per_cpu"]) + WORKFLOW_OVERHEAD_S


#: the study-wide jobs after the scenes' chains (ensembles, scaling fits, figures, report), s of wall time:
#: 41 s summed over the default profile's 9 such jobs (reports/default/data/benchmarks/), run one after another
CAMPAIGN_TAIL_S = 45.0


@dataclass(frozen=True)
class CampaignCost:
    scenes: dict          # grid scene -> (mobile particles, {job: CPU s})
    cpu: float            # s, all jobs
    wall: float           # s on ``cores`` cores, the workflow overhead and the study-wide jobs included


def campaign_cost(study: StudyLayout, predictor: Predictor, settings: dict, config: dict,
                  cores: int = 2) -> CampaignCost:
    """The predicted cost of a whole grid (a campaign config): every scene's jobs from the planner's cost
    models with that scene's own particle count (simcore.prepare.mobile_count: fill height, wedge and
    packing-fraction guess) in place of the study scene's; the chains scheduled on ``cores`` workers,
    longest first (Snakemake runs the grid in its own order; longest-first bounds what a good order
    reaches)."""
    from simcore.prepare import mobile_count

    scenes = {}
    for name in study.terms.scene_names(config):
        n = mobile_count(study.terms.grid_scene(config, name))
        scenes[name] = (n, predictor.job_cpu(settings, n_particles=n))
    chains = sorted((list(jobs.values()) for _, jobs in scenes.values()), key=sum, reverse=True)
    cpu = sum(sum(jobs.values()) for _, jobs in scenes.values())
    wall = schedule_wall(chains, cores, predictor.models["cost"]["wall_per_cpu"]) + WORKFLOW_OVERHEAD_S + \
        CAMPAIGN_TAIL_S
    return CampaignCost(scenes, cpu, wall)


def campaign_report(study: StudyLayout, cost: CampaignCost) -> str:
    lines = [f"campaign: {len(cost.scenes)} scenes, predicted CPU time {cost.cpu:.0f} s, wall time "
             f"{cost.wall:.0f} s ({cost.wall / 60:.0f} min) on this 2-core machine"]
    by_ensemble: dict = {}
    for name, (n, jobs) in cost.scenes.items():
        by_ensemble.setdefault(study.terms.ensemble_of(name), []).append((n, sum(jobs.values())))
    for ens, rows in by_ensemble.items():
        lines.append(f"  {ens}: {rows[0][0]} mobile particles, {sum(c for _, c in rows) / len(rows):.0f} CPU s "
                     f"per seed")
    return "\n".join(lines)


def schedule_wall(chains: list[list[float]], cores: int, wall_per_cpu: float = 1.0) -> float:
    """Makespan of independent chains of jobs (each chain's jobs in order) on ``cores`` workers, a free
    worker taking the next job of the chain that has waited longest (Snakemake's order is similar)."""
    ready = [(0.0, i, 0) for i in range(len(chains))]   # (time the chain's next job is ready, chain, job)
    heapq.heapify(ready)
    workers = [0.0] * cores
    end = 0.0
    while ready:
        t_ready, i, j = heapq.heappop(ready)
        w = min(range(cores), key=lambda k: workers[k])
        start = max(workers[w], t_ready)
        finish = start + chains[i][j] * wall_per_cpu
        workers[w] = finish
        end = max(end, finish)
        if j + 1 < len(chains[i]):
            heapq.heappush(ready, (finish, i, j + 1))
    return end


def load_study_config(study: StudyLayout, paths=STUDY_CONFIG, root: Path = Path(".")) -> dict:
    """The study's config as the workflow sees it: the files merged in order and validated."""
    merged: dict = {}
    for p in paths:
        merged = deep_merge(merged, yaml.safe_load((root / p).read_text()) or {})
    return study.terms.validate_config(merged)


def make_plan(study: StudyLayout, models: dict, study_config: dict, tolerances: dict[str, float], *,
              seeds: int = 3, budget: float | None = None, margin: float = 2.0, cores: int = 2,
              max_cost_ratio: float | None = None, fixed: dict[str, float] | None = None) -> Plan:
    """The cheapest setting (module docstring); a refusal names the binding tolerance.

    ``budget``: the largest predicted wall time of the planned config (all seeds, ``cores`` cores), s;
    ``max_cost_ratio``: instead, the largest CPU time per seed as a fraction of the reference's (the
    cheapest is then the cheapest in CPU time); ``fixed``: knobs held at a value (e.g. k_n at the
    paper's material), not searched."""
    from .search import plan

    predictor = Predictor(models, study.reference_setup(study_config), seeds)
    options = candidates(models)
    for knob, value in (fixed or {}).items():
        if knob not in options:
            raise PlanError(f"--fix {knob}: allowed: {', '.join(options)}")
        options[knob] = [float(value)]
    if max_cost_ratio is not None:
        ref_cpu = predictor.cpu_per_seed(dict(predictor.ref_settings))
        result = plan(options, predictor.predict, predictor.cpu_per_seed, tolerances,
                      margin_sigmas=margin, budget=max_cost_ratio * ref_cpu)
    else:
        result = plan(options, predictor.predict, lambda s: predictor.wall(s, cores), tolerances,
                      margin_sigmas=margin, budget=budget)
    if not result.feasible:
        return Plan(False, None, {}, math.nan, math.nan, result.message, result.binding, tolerances)
    s = result.settings
    return Plan(True, dict(s), predictor.predict(s), predictor.cpu_per_seed(s), predictor.wall(s, cores),
                result.message, result.binding, tolerances, predictor.predict_signed(s))


def planned_config(study: StudyLayout, study_config: dict, settings: dict, seeds: int,
                   fill_heights: list[float] | None = None, mus: list[float] | None = None) -> dict:
    """A ready-to-run workflow config: the reference scene with ``settings`` applied by the study's knob
    functions (analysis.study.apply), on the grid of the reference's (H, mu) x seeds 1..seeds,
    or, for a campaign, of ``fill_heights`` x ``mus`` x seeds up to the report."""
    ref = study.section(study_config)["reference"]
    changed = tuple((k, float(v)) for k, v in settings.items()
                    if float(v) != float(study.reference_settings(study_config).get(k, math.nan)))
    setup = study.setup_of(study_config, changed)
    part = finish(setup, "planned", False)
    for key in ("name",):
        part.pop(key, None)
    part.get("filling", {}).pop("fill_height", None)
    part.get("filling", {}).pop("seed", None)
    part.get("material", {}).pop("mu", None)
    part["numerics"].pop("allow_unstable_dt", None)
    analysis = dict(study_config["analysis"])
    analysis["t_start"], analysis["t_end"] = (round(t, 9) for t in setup.window)
    if setup.bin_size is not None:
        analysis["dr"] = analysis["dz"] = setup.bin_size
    campaign = fill_heights is not None or mus is not None
    return {"grid": {"fill_height": [float(h) for h in fill_heights or [ref["fill_height"]]],
                     "mu": [float(m) for m in mus or [ref["mu"]]], "seeds": list(range(1, seeds + 1))},
            "scene_defaults": part, "analysis": analysis,
            "threads": {"simulation": 1, "analysis": 1}, "run_until": "report" if campaign else "ensemble"}


def prediction_path(config_path: Path) -> Path:
    """Where the planner puts the prediction of a planned config: ``planned.yaml`` -> ``planned.prediction.json``."""
    return config_path.with_name(config_path.stem + ".prediction.json")


def relative_path(text: str, cwd: Path) -> str:
    """``text`` as a recorded path: an absolute path relative to the directory ``cwd`` (one outside it climbs
    with ``..``), anything else (a relative path, a number, a tolerance) unchanged."""
    return os.path.relpath(text, cwd) if os.path.isabs(text) else text


def recorded_command(argv: list[str], cwd: Path | None = None) -> str:
    """The planner's command line as a plan records it: ``python -m ringshear_workflow plan`` and ``argv``, each
    absolute path, given alone or as ``--option=PATH``, relative to the working directory ``cwd`` (default: the
    current one) by :func:`relative_path`; the other arguments as given."""
    cwd = Path.cwd() if cwd is None else Path(cwd)
    words = []
    for arg in argv:
        option, eq, value = arg.partition("=")
        words.append(option + eq + relative_path(value, cwd) if eq and option.startswith("--")
                     else relative_path(arg, cwd))
    return " ".join(["python -m ringshear_workflow plan", *words])


def _fmt(q: str, value: float, info: dict) -> str:
    return f"{value * 1e3:.3g} mm" if info["units"] == "m" else f"{value:.3g}"


def report(plan: Plan, models: dict) -> str:
    lines = [plan.message]
    if plan.feasible:
        lines.append("settings: " + ", ".join(f"{k} = {v:g}" for k, v in plan.settings.items()))
        for q, (b, se) in plan.predictions.items():
            info = models["quantities"][q]
            tol = plan.tolerances.get(q)
            signed = plan.signed.get(q, (math.nan,))[0]
            lines.append(f"  {q}: predicted |deviation| <= {_fmt(q, b, info)} ± {_fmt(q, se, info)} "
                         f"(signed sum {_fmt(q, signed, info)})" + (f", tolerance {_fmt(q, tol, info)}" if tol else ""))
        lines.append(f"predicted CPU time {plan.cpu_per_seed:.0f} s per seed; wall time {plan.wall:.0f} s "
                     f"({plan.wall / 60:.1f} min) on this 2-core machine")
    return "\n".join(lines)


def _floats(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: allowed: numbers separated by commas, e.g. 0.01,0.02") from None
    if not values:
        raise argparse.ArgumentTypeError(f"{text!r}: allowed: at least one number")
    return values


def main(argv: list[str], study: StudyLayout) -> int:
    """The command line (``python -m ringshear_workflow plan --help``) of ``study`` (the workflow's
    StudyLayout): exit status 0 with a plan, 1 for a refusal, 2 for a bad argument or config."""
    parser = argparse.ArgumentParser(prog="python -m ringshear_workflow plan", description=__doc__.splitlines()[0])
    parser.add_argument("--tolerance", action="append", required=True, metavar="Q=VALUE",
                        help="e.g. R_c=1mm, W=2mm, mu_eff=5%% (relative to the reference), nu=0.01, C=0.2")
    parser.add_argument("--budget", help="largest wall time on this machine, e.g. 30min")
    parser.add_argument("--max-cost-ratio", type=float,
                        help="largest CPU time per seed as a fraction of the study reference's, e.g. 0.1")
    parser.add_argument("--fix", action="append", default=[], metavar="KNOB[=VALUE]",
                        help="hold a knob at VALUE (default: the reference's), e.g. --fix k_n to keep the material")
    parser.add_argument("--seeds", type=int, default=3, help="packing seeds of the planned run (default 3)")
    parser.add_argument("--margin", type=float, default=2.0, help="safety margin in predicted SEs (default 2)")
    parser.add_argument("--models", type=Path, default=Path(study.OUTPUTS["models"]))
    parser.add_argument("--study-config", action="append", type=Path,
                        help="the study's config files, merged in order (default: config/config.yaml "
                             "config/accuracy.yaml, as `snakemake --configfile config/accuracy.yaml` merges them)")
    parser.add_argument("--fill-heights", type=_floats, metavar="H1,H2,...",
                        help="a campaign: plan at the study's scene, write the config for this grid of fill "
                             "heights / m (with --mu) up to the report, and predict the whole grid's cost")
    parser.add_argument("--mu", type=_floats, metavar="MU1,MU2", help="the campaign's friction coefficients")
    parser.add_argument("-o", "--output", type=Path, help="write the planned config here")
    args = parser.parse_args(argv)
    try:
        if not args.models.exists():
            raise PlanError(f"--models {args.models}: not found; run the study first "
                              "(snakemake accuracy_cost --configfile config/accuracy.yaml -c2)")
        if args.seeds < 2:
            raise PlanError(f"--seeds {args.seeds}: allowed: >= 2 (an across-seed error needs 2)")
        models = json.loads(args.models.read_text())
        tolerances = dict(parse_tolerance(t, models["quantities"]) for t in args.tolerance)
        budget = parse_duration(args.budget) if args.budget else None
        paths = args.study_config or [Path(p) for p in STUDY_CONFIG]
        for path in paths:
            if not path.exists():
                raise PlanError(f"--study-config {path}: not found")
        cfg = load_study_config(study, paths)
        if args.max_cost_ratio is not None and not 0 < args.max_cost_ratio:
            raise PlanError(f"--max-cost-ratio {args.max_cost_ratio}: allowed: > 0")
        fixed = {}
        for text in args.fix:
            knob, _, value = text.partition("=")
            try:
                fixed[knob] = float(value) if value else float(models["reference"]["settings"][knob])
            except (KeyError, ValueError):
                raise PlanError(f"--fix {text!r}: allowed: KNOB or KNOB=NUMBER, KNOB one of "
                                  f"{', '.join(models['reference']['settings'])}") from None
        result = make_plan(study, models, cfg, tolerances, seeds=args.seeds, budget=budget, margin=args.margin,
                           max_cost_ratio=args.max_cost_ratio, fixed=fixed)
    except (PlanError, study.terms.error) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    text = report(result, models)
    if not result.feasible:
        print(text)
        return 1
    out = planned_config(study, cfg, result.settings, args.seeds, args.fill_heights, args.mu)
    cost = None
    if args.fill_heights is not None or args.mu is not None:
        try:
            cost = campaign_cost(study, Predictor(models, study.reference_setup(cfg), args.seeds), result.settings,
                                 study.terms.validate_config(out))
        except (PlanError, study.terms.error) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        text += "\n" + campaign_report(study, cost)
    print(text)
    if args.output:
        command = recorded_command(argv or sys.argv[1:])
        header = "# Planned by `" + command + "`\n# " + text.replace("\n", "\n# ") + "\n"
        prediction = {"command": command,
                      "settings": result.settings, "seeds": args.seeds, "margin": args.margin,
                      "tolerances": result.tolerances, "binding": result.binding,
                      "predictions": {q: list(v) for q, v in result.predictions.items()},
                      "predictions_signed": {q: list(v) for q, v in result.signed.items()},
                      "cpu_per_seed_s": result.cpu_per_seed, "wall_s": result.wall,
                      "models": relative_path(str(args.models), Path.cwd())}
        if cost is not None:
            prediction["campaign"] = {"cpu_s": cost.cpu, "wall_s": cost.wall,
                                      "scenes": {k: {"n_mobile": n, "cpu_s": jobs} for k, (n, jobs) in
                                                 cost.scenes.items()}}
        side = prediction_path(args.output)
        for path, text in ((args.output, header + yaml.safe_dump(out, sort_keys=False)),
                           (side, json.dumps(prediction, indent=1, sort_keys=True) + "\n")):
            tmp = path.with_name(path.name + ".part")
            tmp.write_text(text)
            tmp.replace(path)
        print(f"wrote {args.output} and the prediction {side}")
    return 0


__all__ = ["CampaignCost", "Plan", "PlanError", "Predictor", "campaign_cost", "candidates", "load_study_config",
           "main", "make_plan", "parse_duration", "parse_tolerance", "planned_config", "recorded_command",
           "relative_path", "schedule_wall"]
