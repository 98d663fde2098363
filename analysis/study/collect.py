"""The workflow's entry of the accuracy study: measure every run of a StudySpec, compare, fit, write.

Contract: ``run_records(spec)`` measures each run of each :class:`~analysis.study.knobs.StudyPoint`
(its quantities, cost from its files and benchmark files, particle-steps) into the records
compare.compare takes; ``collect_study(spec, outputs)`` writes the ``ringshear.accuracy`` NetCDF (and
a copy for the report's data), the error models and cost model (JSON), the markdown table, the rate
table, the figures and the paragraph, and returns the paragraph.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

from .compare import compare, settings_with_defaults
from .fit import study_models
from .measure import measure_run, run_cost
from .knobs import StudySpec
from .render import markdown_table, plot_rate, plot_study, rate_table, summary_paragraph


def run_records(spec: StudySpec, measure=measure_run, cost=run_cost) -> list[dict]:
    """One record per run of the spec: its point, seeds, measured quantities and cost."""
    options = settings_with_defaults(spec.compare)
    records = []
    for p in spec.points:
        for r in p.runs:
            m = measure(r.fields, r.bands, r.shear, t_max=r.t_max, interior_margin=options["interior_margin"])
            records.append({"point": p.name, "run": r.run, "seed": r.seed, "pair_seed": r.pair_seed, **m,
                            **cost(r.cost_parts),
                            "particle_steps": m.get("particle_steps_run", float("nan")) * r.share})
    return records


def collect_study(spec: StudySpec | dict, outputs: dict, *, config_hash: str = "", records=None) -> str:
    """Measure every run, compare, fit the models, write every output of ``outputs`` (the keys of
    analysis.study.layout.StudyLayout.OUTPUTS); return the paragraph."""
    from simcore.ncio import provenance_attrs, write_dataset_atomic

    if isinstance(spec, dict):
        spec = StudySpec.from_dict(spec)
    ds = compare(run_records(spec) if records is None else records, spec)
    ds.attrs["knob_long_names"] = json.dumps(spec.knob_long_names, sort_keys=True)
    models = study_models(ds)
    text = summary_paragraph(ds, models)
    ds.attrs["summary"] = text
    for key in ("dataset", "models", "table", "figure", "paragraph", "rate_table", "rate_figure", "data"):
        Path(outputs[key]).parent.mkdir(parents=True, exist_ok=True)
    inputs = sorted({f for p in spec.points for r in p.runs for f in (r.fields, r.bands, r.shear)})
    write_dataset_atomic(ds, outputs["dataset"], provenance_attrs("accuracy", None, inputs=inputs,
                                                                  config_hash=config_hash))
    tmp = Path(outputs["data"] + ".part")
    shutil.copyfile(outputs["dataset"], tmp)
    tmp.replace(outputs["data"])
    tmp = Path(outputs["models"] + ".part")
    tmp.write_text(json.dumps(models, indent=1, sort_keys=True, allow_nan=False) + "\n")
    tmp.replace(outputs["models"])
    Path(outputs["table"]).write_text("# Accuracy against cost\n\n" + markdown_table(ds) + "\n\n" + text + "\n")
    Path(outputs["paragraph"]).write_text(text + "\n")
    Path(outputs["rate_table"]).write_text(rate_table(ds))
    plot_study(ds, models, outputs["figure"])
    plot_rate(ds, outputs["rate_figure"])
    return text
