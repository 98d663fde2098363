"""The planner validated by running a planned config: its measured deviations and cost against the prediction.

Contract: ``measured_deviations(study, workdir, cfg, models, root)`` measures every seed of a planned
config's finished run (under ``workdir``) exactly as the study measures its runs (measure.measure_run),
pairs it with the study reference's run of the same seed (``root``/results/acc_ref_s<seed>/: the study
must have run there) and returns per quantity the paired deviation plus the study's measured rate offset
of the reference rate (models.json ``rate_offset``), their SEs in quadrature: the deviation from the
study's reference at the slowest rate, which is what the planner predicts. ``validation_record`` is the
JSON record of one planned run (predicted against measured; wall time within 20 %, each deviation within
its tolerance: a miss is a miss), ``read_records`` the records beside the models and
``validation_table`` their markdown table (reports/accuracy/validation.md). benchmarks/validate_plan.py
runs the config and writes these.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from .compare import paired_deviation, settings_with_defaults
from .layout import StudyLayout
from .measure import QUANTITIES, measure_run

#: largest relative miss of the predicted wall time that still counts as met
WALL_TOLERANCE = 0.2


def measured_deviations(study: StudyLayout, workdir: Path, cfg: dict, models: dict, root: Path) -> dict:
    """Per quantity (mean, SE, n) of the seed-paired deviation from the study reference, rate offset added."""
    import numpy as np

    options = settings_with_defaults(json.loads(json.dumps(models.get("compare", {}))))
    full = study.terms.validate_config(cfg)
    (h, mu), seeds = (full["grid"]["fill_height"][0], full["grid"]["mu"][0]), full["grid"]["seeds"]
    planned, reference = [], []
    for s in seeds:
        run = study.terms.scene_name(h, mu, s)
        kw = dict(interior_margin=options["interior_margin"])
        planned.append(measure_run(workdir / study.path(run, "fields"), workdir / study.path(run, "bands"), **kw))
        ref = study.run_name(study.REFERENCE, s)
        reference.append(measure_run(root / study.path(ref, "fields"), root / study.path(ref, "bands"), **kw))
    out = {}
    for q in QUANTITIES:
        mean, se, n = paired_deviation(np.array([p[q] for p in planned]), np.array([r[q] for r in reference]))
        offset, offset_se = (models.get("rate_offset", {}).get(q) or [0.0, 0.0])
        offset = 0.0 if offset is None else offset
        offset_se = 0.0 if offset_se is None else offset_se
        out[q] = {"paired": [mean, se], "rate_offset": [offset, offset_se],
                  "deviation": [mean + offset, math.sqrt(se * se + offset_se * offset_se)], "n": n}
    return out


def validation_record(name: str, prediction: dict, wall: float, load_average: tuple[float, float], cores: int,
                      deviations: dict) -> dict:
    """The record of one planned run: its plan (``prediction``, the planner's ``planned.prediction.json``), the
    measured wall time (s) and deviations, and whether each is within its tolerance."""
    record = {"name": name, "command": prediction["command"], "settings": prediction["settings"],
              "seeds": prediction["seeds"], "tolerances": prediction["tolerances"],
              "predicted": {"wall_s": prediction["wall_s"], "deviations": prediction["predictions"]},
              "measured": {"wall_s": wall, "load_average": list(load_average), "cores": cores,
                           "deviations": deviations}}
    ratio = wall / prediction["wall_s"]
    record["wall_within_20_percent"] = bool(abs(ratio - 1) <= WALL_TOLERANCE)
    record["within_tolerance"] = {q: bool(abs(deviations[q]["deviation"][0]) <= t)
                                  for q, t in prediction["tolerances"].items()}
    return record


def read_records(models_dir: Path) -> list[dict]:
    """The validation records beside the models (``*validation_*.json``), named as the table names them: a
    round's by its file (``round1_loose``), the committed planner's ``final_<name>``."""
    records = []
    for p in sorted(Path(models_dir).glob("*validation_*.json")):
        r = json.loads(p.read_text())
        r["name"] = p.stem.replace("validation_", "") if p.stem.startswith("round") else f"final_{r['name']}"
        records.append(r)
    return records


def validation_table(records: list[dict]) -> str:
    """Markdown of predicted against measured, one block of rows per planned run."""
    lines = ["# The planner validated by running it", "",
             "Each planned config (`python -m ringshear_workflow plan ...`, the command below) was run on this "
             "machine with `benchmarks/validate_plan.py` (3 seeds, 2 cores). Deviations are from the study's "
             "reference scene at the slowest rate: the seed-paired deviation from the study reference plus the "
             "study's measured rate offset of the reference rate; ± is the SE (across the seed pairs, the rate "
             "offset's in quadrature). A miss is a miss. Rounds: `round1_*` predicted with the first cost "
             "model (job intercepts extrapolated from long jobs, wall/CPU from a study slowed by other load); "
             "`round2_*` with the refitted cost model (measured fixed costs, snapshot term, quiet-machine "
             "wall/CPU) and signed bias sums; `final_*` with the planner as committed (the knobs' |bias| "
             "summed, which changed both plans), each a fresh run.", "",
             "| plan | quantity | tolerance | predicted | measured | within tolerance |", "|---|---|---|---|---|---|"]
    for r in records:
        p, m = r["predicted"], r["measured"]
        ratio = m["wall_s"] / p["wall_s"]
        lines.append(f"| {r['name']} | wall time | ±20 % | {p['wall_s']:.0f} s | {m['wall_s']:.0f} s "
                     f"(ratio {ratio:.2f}, load {m['load_average'][0]:.1f}) | "
                     f"{'yes' if r['wall_within_20_percent'] else 'no'} |")
        for q, tol in r["tolerances"].items():
            scale, unit = (1e3, " mm") if q in ("R_c", "W") else (1.0, "")
            b, bse = p["deviations"][q]
            d, dse = m["deviations"][q]["deviation"]
            lines.append(f"| {r['name']} | {q} | {scale * tol:.3g}{unit} | {scale * b:+.3g} ± {scale * bse:.2g}{unit} "
                         f"| {scale * d:+.3g} ± {scale * dse:.2g}{unit} | "
                         f"{'yes' if r['within_tolerance'][q] else 'no'} |")
    lines.append("")
    for r in records:
        lines.append(f"- {r['name']}: `{r['command']}`; settings " + ", ".join(
            f"{k} = {v:g}" for k, v in r["settings"].items()))
    return "\n".join(lines) + "\n"


__all__ = ["WALL_TOLERANCE", "measured_deviations", "read_records", "validation_record", "validation_table"]
