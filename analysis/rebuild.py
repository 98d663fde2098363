"""Rebuild a committed report from its derived data, without rerunning a simulation.

    python -m ringshear_workflow rebuild-report reports/reproduction
    python -m ringshear_workflow collect-report reports/reproduction --from .   # after a run, to commit it

Contract: ``rebuild_report(report_dir)`` reads ``<report_dir>/data/``:

- ``ensemble/H<H>_mu<mu>.nc``: the seed ensembles (per-seed values, means, SEs, seed-averaged fields);
- ``scaling/mu<mu>.nc``: the scaling fits against the measured H;
- ``benchmarks/<stage>/<job>.tsv``: the jobs' Snakemake benchmark files (the stages' wall times);
- optionally ``run.json``: the measured cost of the whole run (wall and CPU time, command, load);
- optionally ``comparison.json`` ({"campaign": "reproduction"}): the report is then the comparison of that
  sibling report's campaign with these runs (``analysis.paper_reference.write_comparison``);
- optionally ``accuracy_models.json`` (else ``reports/accuracy/data/models.json`` beside ``report_dir``'s
  parent, when present): the accuracy study's models, with which the report measures the causes;

and writes ``<report_dir>/figures/`` (Figs. 2-8 and 3b: PNG and caption) and ``report.md`` / ``report.html``.
Fig. 1 draws particles, which are not committed: its committed PNG and caption are kept and shown as
they are, and the report says that it was not redrawn. Every file is written to a temporary name and
moved into place, so an interrupted rebuild leaves the previous files whole.
"""
from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

#: figures a rebuild draws (Fig. 1 needs particle snapshots, which are not committed)
REDRAWN = ("fig2_fabric", "fig3_strain_rate", "fig3b_shear_planes", "fig4_stress", "fig5_stress_ratio",
           "fig6_viscosity", "fig7_scaling", "fig8_convergence")
SNAPSHOT_FIGURE = "fig1_snapshots"
#: in data/: {"campaign": "<a sibling report directory>"} makes the report a comparison with that campaign
#: (analysis.paper_reference)
COMPARISON_FILE = "comparison.json"


def data_files(report_dir: Path) -> tuple[dict, dict, list[Path]]:
    """(ensemble id -> path, 'mu<mu>' -> scaling path, benchmark files) of ``report_dir/data``."""
    data = Path(report_dir) / "data"
    ensembles = {p.stem: p for p in sorted((data / "ensemble").glob("*.nc"))}
    scaling = {p.stem: p for p in sorted((data / "scaling").glob("mu*.nc"))}
    if not ensembles:
        raise FileNotFoundError(f"{data / 'ensemble'}: no ensemble files (H<H>_mu<mu>.nc); a committed report "
                                "keeps them in data/ensemble/")
    if not scaling:
        raise FileNotFoundError(f"{data / 'scaling'}: no scaling files (mu<mu>.nc)")
    return ensembles, scaling, sorted((data / "benchmarks").glob("*/*.tsv"))


def collect_report_data(workdir, report_dir, only=None, runs: bool = False) -> dict:
    """Copy a finished run's derived files from ``workdir`` (results/ensemble, results/scaling,
    results/benchmarks, and Fig. 1's PNG and caption from reports/figures) into ``report_dir``'s data/ and
    figures/, the layout ``rebuild_report`` reads; the particle snapshots are not copied. ``only``: ensemble
    ids (``H0.0387_mu0``) to copy, with their scaling groups and the benchmark files of their jobs (default:
    everything); ``runs``: also each scene's fields.nc and bands.nc, to data/runs/<scene>/. Each file is copied
    to a temporary name and moved into place. Returns {"ensemble": n, "scaling": n, "benchmarks": n, "runs": n}."""
    workdir, report_dir = Path(workdir), Path(report_dir)
    res = workdir / "results"
    # an ensemble's own files (H0.03_mu0) and its scenes' (H0.03_mu0_s1), not another μ's (H0.03_mu0.4)
    keep = (lambda name: True) if only is None else (
        lambda name: any(name == e or name.startswith(f"{e}_s") for e in only))
    groups = None if only is None else {e.split("_mu", 1)[1] for e in only if "_mu" in e}
    plan = {"ensemble": [p for p in sorted((res / "ensemble").glob("*.nc")) if keep(p.stem)],
            "scaling": [p for p in sorted((res / "scaling").glob("mu*.nc"))
                        if groups is None or p.stem.removeprefix("mu") in groups],
            "benchmarks": [p for p in sorted((res / "benchmarks").glob("*/*.tsv")) if keep(p.stem)
                           or only is None                # every job's, figures and report included
                           or p.parent.name == "scaling" and p.stem.removeprefix("mu") in groups]}
    missing = sorted(set(only or []) - {p.stem for p in plan["ensemble"]})
    if missing:
        have = ", ".join(sorted(p.stem for p in (res / "ensemble").glob("*.nc"))) or "none"
        raise FileNotFoundError(f"--only {' '.join(missing)}: no such ensemble in {res / 'ensemble'}; allowed: {have}")
    if not plan["ensemble"] or not plan["scaling"]:
        raise FileNotFoundError(f"{res}: no ensemble or scaling files; run the profile to its report first")
    for kind, files in plan.items():
        for src in files:
            rel = src.relative_to(res / kind)
            _copy(src, report_dir / "data" / kind / rel)
    plan["runs"] = []
    if runs:
        for scene in sorted(p for p in res.iterdir() if p.is_dir() and keep(p.name)):
            for kind in ("fields", "bands"):
                if (scene / f"{kind}.nc").exists():
                    _copy(scene / f"{kind}.nc", report_dir / "data" / "runs" / scene.name / f"{kind}.nc")
                    plan["runs"].append(scene / f"{kind}.nc")
    for src in sorted((workdir / "reports" / "figures").glob(f"{SNAPSHOT_FIGURE}.*")):
        if src.suffix in (".png", ".rst"):
            _copy(src, report_dir / "figures" / src.name)
    return {k: len(v) for k, v in plan.items()}


def _copy(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(f".{dst.name}.part")
    shutil.copyfile(src, tmp)
    tmp.replace(dst)


def rebuild_report(report_dir, accuracy_models=None) -> dict:
    """Rebuild ``report_dir``'s figures 2-8 and 3b and report from its ``data/`` (module docstring); returns
    {"figures": [png paths], "report": md path, "html": html path}."""
    from .figures import make_figures
    from .files import open_output
    from .report import config_summary_from, write_report

    report_dir = Path(report_dir)
    ensembles, scaling, benchmarks = data_files(report_dir)
    record_path = report_dir / "data" / "run.json"
    run_record = json.loads(record_path.read_text()) if record_path.exists() else None
    if accuracy_models is None:
        for cand in (report_dir / "data" / "accuracy_models.json",
                     report_dir.parent / "accuracy" / "data" / "models.json"):
            if cand.exists():
                accuracy_models = cand
                break
    figures = report_dir / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=report_dir, prefix=".rebuild-") as tmp:
        drawn = make_figures(ensembles=ensembles, scaling=scaling, snapshots={}, out_dir=tmp, names=REDRAWN)
        for paths in drawn.values():
            for p in paths:
                if p.suffix != ".pdf":            # PDFs are not kept in committed reports
                    shutil.move(str(p), figures / p.name)
    pngs = [figures / f"{SNAPSHOT_FIGURE}.png"] if (figures / f"{SNAPSHOT_FIGURE}.png").exists() else []
    pngs += [figures / f"{name}.png" for name in REDRAWN]
    comparison = report_dir / "data" / COMPARISON_FILE
    if comparison.exists():          # a paper-reference report: the comparison with its campaign's report
        from .paper_reference import write_comparison

        name = json.loads(comparison.read_text()).get("campaign")
        campaign = report_dir.parent / str(name)
        if not name or not (campaign / "data").is_dir():
            raise ValueError(f"{comparison}: campaign = {name!r}; allowed: the name of a sibling report directory "
                             f"with a data/ folder, e.g. \"reproduction\"")
        md, html = write_comparison(report_dir, campaign, accuracy_models, pngs, benchmarks, run_record)
        return {"figures": pngs, "report": md, "html": html}
    summary = config_summary_from(open_output(next(iter(ensembles.values())), "ensemble"))
    tmp_md = report_dir / ".report.rebuild.md"
    md, html = write_report(tmp_md, ensembles, scaling_by_mu={float(k.removeprefix("mu")): v
                                                             for k, v in scaling.items()},
                            figure_paths=pngs, config_summary=summary, benchmarks=benchmarks,
                            accuracy_models=accuracy_models, run_record=run_record, embed_figures=False)
    out_md, out_html = report_dir / "report.md", report_dir / "report.html"
    md.replace(out_md)
    html.replace(out_html)
    return {"figures": pngs, "report": out_md, "html": out_html}


__all__ = ["COMPARISON_FILE", "REDRAWN", "SNAPSHOT_FIGURE", "collect_report_data", "data_files", "rebuild_report"]
