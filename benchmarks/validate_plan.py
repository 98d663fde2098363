"""Run a planned config and compare it with the planner's prediction: ``validate_plan.py PLANNED.yaml``.

    .venv/bin/python -m ringshear_workflow plan --tolerance R_c=2mm --tolerance mu_eff=10% -o /tmp/loose.yaml
    .venv/bin/python benchmarks/validate_plan.py /tmp/loose.yaml --name loose

Runs the config the planner wrote with this checkout's Snakefile in a fresh working directory
(``--workdir``, default /tmp/ringshear_plan_<name>; the project's own results are not touched) on
``--cores`` cores, timing the whole ``snakemake`` call (wall clock, load average printed beside it).
Then, per seed, measures the run exactly as the accuracy study measures its runs
(analysis.study.measure.measure_run) and pairs it with the study reference's run of the same seed
(results/acc_ref_s<seed>/ of this checkout: the study must have run here). The measured deviation
from the study's reference at the slowest rate is the paired deviation plus the study's measured
rate offset of the reference rate (models.json ``rate_offset``), with their SEs in quadrature.
Writes one JSON record (``--out``, default reports/accuracy/data/validation_<name>.json) and prints
the comparison: wall time within 20 %, each deviation within its tolerance; a miss is reported as a miss.
``validate_plan.py --table reports/accuracy/validation.md`` writes the table of all records.
The measuring, the record and the table are analysis.study.validation; this script runs the workflow.
"""
from __future__ import annotations

import argparse
import json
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


def main(argv=None) -> int:
    import yaml

    from analysis.study.planner import prediction_path
    from analysis.study.validation import measured_deviations, read_records, validation_record, validation_table
    from ringshear_workflow import STUDY

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", type=Path, nargs="?")
    ap.add_argument("--name")
    ap.add_argument("--table", type=Path, help="only write this markdown table from the validation_*.json records "
                                               "beside the models")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--workdir", type=Path)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--models", type=Path, default=ROOT / STUDY.OUTPUTS["models"])
    args = ap.parse_args(argv)
    if args.table:
        records = read_records(args.models.parent)
        args.table.write_text(validation_table(records))
        print(f"wrote {args.table} from {len(records)} records")
        return 0
    if args.config is None or args.name is None:
        ap.error("give a planned config and --name (or --table)")
    prediction = json.loads(prediction_path(args.config).read_text())
    models = json.loads(args.models.read_text())
    workdir = args.workdir or Path(f"/tmp/ringshear_plan_{args.name}")
    wall, load0, load1 = run_workflow(args.config, workdir, args.cores)
    devs = measured_deviations(STUDY, workdir, yaml.safe_load(args.config.read_text()), models, ROOT)
    record = validation_record(args.name, prediction, wall, (load0, load1), args.cores, devs)
    ratio = wall / prediction["wall_s"]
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
