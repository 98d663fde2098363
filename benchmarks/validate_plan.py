"""Run a planned config and compare it with the planner's prediction: ``validate_plan.py PLANNED.yaml``.

    .venv/bin/python -m ringshear_workflow plan --tolerance R_c=2mm --tolerance mu_eff=10% -o /tmp/loose.yaml
    .venv/bin/python benchmarks/validate_plan.py /tmp/loose.yaml --name loose

Runs the config the planner wrote with this checkout's Snakefile in a fresh working directory
(``--workdir``, default /tmp/ringshear_plan_<name>; the project's own results are not touched) on
``--cores`` cores, timing the whole ``snakemake`` call (wall clock, load average printed beside it).
Then, per seed, measures the run exactly as the accuracy study measures its runs
(analysis.accuracy.measure.measure_run) and pairs it with the study reference's run of the same seed
(results/acc_ref_s<seed>/ of this checkout: the study must have run here). The measured deviation
from the study's reference at the slowest rate is the paired deviation plus the study's measured
rate offset of the reference rate (models.json ``rate_offset``), with their SEs in quadrature.
Writes one JSON record (``--out``, default reports/accuracy/data/validation_<name>.json) and prints
the comparison: wall time within 20 %, each deviation within its tolerance; a miss is reported as a miss.
``validate_plan.py --table reports/accuracy/validation.md`` writes the table of all records.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "workflow" / "lib")]


def run_workflow(config: Path, workdir: Path, cores: int) -> tuple[float, float, float]:
    """(wall seconds, load average before, after) of one snakemake call of the planned config."""
    if workdir.exists():
        shutil.rmtree(workdir)
    workdir.mkdir(parents=True)
    cmd = [str(ROOT / ".venv" / "bin" / "snakemake"), "-s", str(ROOT / "Snakefile"), "-d", str(workdir),
           "--configfile", str(config.resolve()), "--replace-workflow-config", "-c", str(cores)]
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    with open(workdir / "snakemake.log", "w") as log:
        subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
    return time.perf_counter() - t0, load0, os.getloadavg()[0]


def measured_deviations(workdir: Path, cfg: dict, models: dict) -> dict:
    """Per quantity (mean, SE, n) of the seed-paired deviation from the study reference, rate offset added."""
    import numpy as np

    import ringshear_workflow as rw
    from analysis.accuracy.compare import paired_deviation, settings_with_defaults
    from analysis.accuracy.measure import QUANTITIES, measure_run

    options = settings_with_defaults(json.loads(json.dumps(models.get("compare", {}))))
    full = rw.validate_config(cfg)
    (h, mu), seeds = (full["grid"]["fill_height"][0], full["grid"]["mu"][0]), full["grid"]["seeds"]
    planned, reference = [], []
    for s in seeds:
        run = rw.scene_name(h, mu, s)
        kw = dict(gamma_dot_fraction=options["gamma_dot_fraction"], interior_margin=options["interior_margin"])
        planned.append(measure_run(workdir / f"results/{run}/fields.nc", workdir / f"results/{run}/bands.nc", **kw))
        ref = ROOT / f"results/acc_ref_s{s}"
        reference.append(measure_run(ref / "fields.nc", ref / "bands.nc", **kw))
    out = {}
    for q in QUANTITIES:
        mean, se, n = paired_deviation(np.array([p[q] for p in planned]), np.array([r[q] for r in reference]))
        offset, offset_se = (models.get("rate_offset", {}).get(q) or [0.0, 0.0])
        offset = 0.0 if offset is None else offset
        offset_se = 0.0 if offset_se is None else offset_se
        out[q] = {"paired": [mean, se], "rate_offset": [offset, offset_se],
                  "deviation": [mean + offset, math.sqrt(se * se + offset_se * offset_se)], "n": n}
    return out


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


def main(argv=None) -> int:
    import yaml

    from ringshear_workflow.plan import prediction_path

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", type=Path, nargs="?")
    ap.add_argument("--name")
    ap.add_argument("--table", type=Path, help="only write this markdown table from the validation_*.json records "
                                               "beside the models")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--workdir", type=Path)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--models", type=Path, default=ROOT / "reports/accuracy/data/models.json")
    args = ap.parse_args(argv)
    if args.table:
        records = []
        for p in sorted(args.models.parent.glob("*validation_*.json")):
            r = json.loads(p.read_text())
            r["name"] = p.stem.replace("validation_", "") if p.stem.startswith("round") else f"final_{r['name']}"
            records.append(r)
        args.table.write_text(validation_table(records))
        print(f"wrote {args.table} from {len(records)} records")
        return 0
    if args.config is None or args.name is None:
        ap.error("give a planned config and --name (or --table)")
    prediction = json.loads(prediction_path(args.config).read_text())
    models = json.loads(args.models.read_text())
    workdir = args.workdir or Path(f"/tmp/ringshear_plan_{args.name}")
    wall, load0, load1 = run_workflow(args.config, workdir, args.cores)
    devs = measured_deviations(workdir, yaml.safe_load(args.config.read_text()), models)
    record = {"name": args.name, "command": prediction["command"], "settings": prediction["settings"],
              "seeds": prediction["seeds"], "tolerances": prediction["tolerances"],
              "predicted": {"wall_s": prediction["wall_s"], "deviations": prediction["predictions"]},
              "measured": {"wall_s": wall, "load_average": [load0, load1], "cores": args.cores,
                           "deviations": devs}}
    ratio = wall / prediction["wall_s"]
    record["wall_within_20_percent"] = bool(abs(ratio - 1) <= 0.2)
    record["within_tolerance"] = {q: bool(abs(devs[q]["deviation"][0]) <= t)
                                  for q, t in prediction["tolerances"].items()}
    out = args.out or ROOT / f"reports/accuracy/data/validation_{args.name}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part")
    tmp.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    tmp.replace(out)
    print(f"{args.name}: wall {wall:.0f} s measured against {prediction['wall_s']:.0f} s predicted "
          f"(ratio {ratio:.2f}; load average {load0:.2f} -> {load1:.2f} on {os.cpu_count()} cores)")
    for q, tol in prediction["tolerances"].items():
        d, se = devs[q]["deviation"]
        b, pse = prediction["predictions"][q]
        print(f"  {q}: measured {d:+.3g} ± {se:.2g}, predicted {b:+.3g} ± {pse:.2g}, tolerance {tol:.3g}: "
              f"{'within' if abs(d) <= tol else 'MISS'}")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
