"""``python -m ringshear_workflow validate CONFIG...``: check workflow config files as the workflow does;
``python -m ringshear_workflow plan --tolerance Q=V ...``: the study's planner (analysis.study.planner, in the
workflow's terms: study_runs.STUDY);
``python -m ringshear_workflow rebuild-report reports/reproduction``: a committed report's figures 2-7 and
report from its committed data/ (analysis.rebuild), without rerunning a simulation;
``python -m ringshear_workflow collect-report reports/reproduction --from DIR``: copy a finished run's derived
files (ensembles, scaling, benchmark files, Fig. 1) into that data/;
``python -m ringshear_workflow rate-scenes --slow DIR --fast DIR --models PATH``: the rate knob measured seed-paired
on every claim row's statistic at the scenes both folders of ensembles hold, written beside the accuracy study's
models.json as rate_scenes.json, which analysis.study.load_models merges as its ``rate_scenes``
(analysis.study.rate_scenes);
``python -m ringshear_workflow predict-cost config/paper_reference.yaml``: a few seconds' probe of the step on
this machine and each scene's calibrated settling and shearing wall time (analysis.study.probe).

Each file is validated alone (not merged over config/config.yaml, as
``snakemake --configfile`` would), so a missing ``grid`` is reported. Exit
status 0 if every file is valid, 1 if any is not, 2 on a usage error. A scene
file given here is recognised and sent to ``ringshear validate``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from .config import describe_grid, validate_config
from .errors import ConfigError

#: top-level sections of a simcore scene (simcore/scene.schema.yaml), to recognise a scene given by mistake
SCENE_SECTIONS = {"geometry", "material", "effects", "filling", "preparation", "shear", "numerics"}


def check_file(path: Path) -> tuple[bool, str]:
    """(valid, message) of one config file."""
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        return False, f"{path}: cannot read: {exc.strerror}"
    except yaml.YAMLError as exc:
        return False, f"{path}: not YAML: {exc}"
    if data is None:
        return False, f"{path}: empty; expected a workflow config (top-level keys grid, scene_defaults, ...)"
    if isinstance(data, dict) and "grid" not in data and set(data) & SCENE_SECTIONS and "scene_defaults" not in data:
        return False, f"{path}: a scene, not a workflow config: check it with `ringshear validate {path}`"
    try:
        cfg = validate_config(data)
    except ConfigError as exc:
        return False, f"{path}: invalid\n{exc}"
    return True, f"{path}: valid workflow config: {describe_grid(cfg)}"


def rebuild(report_dir: Path, accuracy_models: Path | None) -> int:
    from analysis.rebuild import rebuild_report

    if not report_dir.is_dir():
        print(f"error: {report_dir}: not a directory; allowed: a committed report such as reports/reproduction",
              file=sys.stderr)
        return 2
    if accuracy_models is not None and not accuracy_models.is_file():
        print(f"error: --accuracy-models {accuracy_models}: not found", file=sys.stderr)
        return 2
    try:
        done = rebuild_report(report_dir, accuracy_models)
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"rebuilt {done['report']}, {done['html']} and {len(done['figures'])} figures in "
          f"{report_dir / 'figures'} from {report_dir / 'data'}")
    return 0


def predict_cost(path: Path, only: list[str] | None) -> int:
    """Print the probe's rates and each scene's calibrated settling and shearing wall time (exit 0; 2 on a bad
    config or an unknown scene)."""
    from analysis.study.probe import probe_lines, probe_rates

    from .grid import scene_names
    from .scenes import full_scene

    good, message = check_file(path)
    if not good:
        print(message, file=sys.stderr)
        return 2
    cfg = validate_config(yaml.safe_load(path.read_text()))
    names = scene_names(cfg)
    unknown = sorted(set(only or []) - set(names))
    if unknown:
        print(f"error: --scenes {' '.join(unknown)}: not in {path}; allowed: {', '.join(names)}", file=sys.stderr)
        return 2
    threads = int(cfg["threads"]["simulation"])
    scenes = {n: full_scene(cfg, n) for n in (only or names)}
    rates = probe_rates(threads=sorted({1, threads}))
    print("\n".join(probe_lines(rates, scenes, threads)))
    return 0


def rate_scenes(slow: Path, fast: Path, models_path: Path, copy_to: Path | None) -> int:
    """Write the ``rate_scenes`` section beside ``models_path`` (rate_scenes.json) from the ensembles of ``slow`` and
    ``fast`` (the study's
    ``accuracy.nc`` beside it, where present, gives the study's own measured pair), and copy the slow ensembles
    into ``copy_to`` as ``<ensemble>_fo<f_o>.nc`` (exit 0; 2 on a missing file or a pair that is not one scene
    at two rates, with the file and the reason)."""
    import json
    import os
    import shutil

    from analysis.files import open_output
    from analysis.study.rate_scenes import common_ensembles, rate_scenes_from_dirs, write_rate_scenes
    from simcore.ncio import NetCDFSchemaError

    from .names import format_number

    if not models_path.is_file():
        print(f"error: --models {models_path}: not found; allowed: the accuracy study's models.json",
              file=sys.stderr)
        return 2
    try:
        models = json.loads(models_path.read_text())
        study_path = models_path.parent / "accuracy.nc"
        study = open_output(study_path, "accuracy").load() if study_path.is_file() else None
        section = rate_scenes_from_dirs(slow, fast, models, study)
        pairs = common_ensembles(slow, fast)
    except (FileNotFoundError, ValueError, NetCDFSchemaError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    written = write_rate_scenes(models_path, section)
    print(f"wrote rate_scenes ({', '.join(section['scenes'])}) into {written}")
    if copy_to is not None:
        copy_to.mkdir(parents=True, exist_ok=True)
        for name, (path, _) in pairs.items():
            dest = copy_to / f"{name}_fo{format_number(section['scenes'][name]['f_o'][0])}.nc"
            part = dest.with_name(dest.name + ".part")
            shutil.copy2(path, part)
            os.replace(part, dest)
            print(f"copied {path} to {dest}")
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["plan"]:
        from analysis.study.planner import main as plan_main

        from .study_runs import STUDY

        return plan_main(argv[1:], STUDY)
    parser = argparse.ArgumentParser(prog="python -m ringshear_workflow", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    val = sub.add_parser("validate", help="validate workflow config files")
    val.add_argument("configs", nargs="+", type=Path)
    sub.add_parser("plan", help="the cheapest settings for stated tolerances (plan --help)")
    reb = sub.add_parser("rebuild-report", help="rebuild a committed report from its data/ (no simulation)")
    reb.add_argument("report_dir", type=Path, help="e.g. reports/reproduction")
    reb.add_argument("--accuracy-models", type=Path,
                     help="the accuracy study's models.json (default: reports/accuracy/data/models.json)")
    col = sub.add_parser("collect-report", help="copy a finished run's derived files into a report's data/")
    col.add_argument("report_dir", type=Path, help="e.g. reports/reproduction")
    col.add_argument("--from", dest="workdir", type=Path, default=Path("."),
                     help="the run's working directory (with results/ and reports/figures/; default: .)")
    col.add_argument("--only", nargs="+", metavar="ENSEMBLE",
                     help="copy only these ensembles (e.g. H0.0387_mu0), their scaling groups and their jobs' "
                          "benchmark files (default: every file of the run)")
    col.add_argument("--runs", action="store_true",
                     help="also copy each scene's fields.nc and bands.nc to data/runs/<scene>/")
    rs = sub.add_parser("rate-scenes", help="the rate knob's seed-paired bias on every claim row at the scenes of "
                        "two folders of ensembles, into rate_scenes.json beside models.json "
                        "(analysis.study.rate_scenes)")
    rs.add_argument("--slow", type=Path, required=True,
                    help="the slower rate's ensemble files, e.g. results/rate_reference/results/ensemble")
    rs.add_argument("--fast", type=Path, required=True,
                    help="the faster rate's ensemble files, e.g. reports/reproduction/data/ensemble")
    rs.add_argument("--models", type=Path, required=True,
                    help="the accuracy study's models.json, e.g. reports/accuracy/data/models.json; only its key "
                         "rate_scenes is rewritten")
    rs.add_argument("--copy-to", type=Path,
                    help="copy the slow ensembles here as <ensemble>_fo<f_o>.nc, e.g. "
                         "reports/accuracy/data/rate_scenes")
    pc = sub.add_parser("predict-cost", help="probe the step on this machine and predict each scene's settling "
                        "and shearing wall time (analysis.study.probe)")
    pc.add_argument("config", type=Path, help="a workflow config, e.g. config/paper_reference.yaml")
    pc.add_argument("--scenes", nargs="+", metavar="SCENE", help="only these scenes (default: every scene)")
    args = parser.parse_args(argv)
    if args.command == "rate-scenes":
        return rate_scenes(args.slow, args.fast, args.models, args.copy_to)
    if args.command == "predict-cost":
        return predict_cost(args.config, args.scenes)
    if args.command == "collect-report":
        from analysis.rebuild import collect_report_data

        try:
            counts = collect_report_data(args.workdir, args.report_dir, args.only, args.runs)
        except FileNotFoundError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"copied {counts} into {args.report_dir / 'data'}; rebuild with "
              f"python -m ringshear_workflow rebuild-report {args.report_dir}")
        return 0
    if args.command == "rebuild-report":
        return rebuild(args.report_dir, args.accuracy_models)
    ok = True
    for path in args.configs:
        good, message = check_file(path)
        print(message, file=sys.stdout if good else sys.stderr)
        ok &= good
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
