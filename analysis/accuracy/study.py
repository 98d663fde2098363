"""The workflow's entry of the accuracy study: measure every point of a StudySpec, compare, write.

Contract: ``point_records(spec)`` measures each :class:`~analysis.accuracy.point.StudyPoint` (its
quantities, cost from the benchmark files, particle-steps) into the records compare.compare
takes; ``collect_study(spec, dataset=..., table=..., figure=..., paragraph=..., ...)`` writes the
``ringshear.accuracy`` NetCDF, the markdown table, the figure, the paragraph (and the combinations'
report and figure) and returns the paragraph.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from .compare import combination_points, compare, component_points, settings_with_defaults
from .measure import measure_point, point_seconds
from .point import StudySpec
from .render import combinations_report, markdown_table, plot_study, summary_paragraph


def point_records(spec: StudySpec, measure=measure_point, seconds=point_seconds) -> list[dict]:
    """One record per point of the spec: its knob, cost and measured quantities."""
    options = settings_with_defaults(spec.compare)
    records = []
    for p in spec.points:
        m = measure(p.fields, p.bands, p.shear, t_max=p.t_max, gamma_dot_fraction=options["gamma_dot_fraction"],
                    interior_margin=options["interior_margin"])
        wall = sum(seconds(path) * f for path, f in p.cost_parts)
        cpu = sum(seconds(path, "cpu_time") * f for path, f in p.cost_parts)
        records.append({"name": p.name, "knob": p.knob, "value": p.value, "unit": p.unit, "dt": p.dt,
                        "dt_over_tc": p.dt_over_tc, "R_i": p.R_i, "t_max": p.t_max, "settings": p.settings,
                        "combination": [list(c) for c in p.combination],
                        **m, "wall_time": wall, "cpu_time": cpu,
                        "particle_steps": m.get("particle_steps_run", math.nan) * p.share})
    return records


def collect_study(spec: StudySpec | dict, *, dataset, table, figure, paragraph, combinations=None,
                  combinations_figure=None, config_hash: str = "") -> str:
    """Measure every point, compare, write the NetCDF, table, figure and paragraph; return the paragraph."""
    from simcore.ncio import provenance_attrs, write_dataset_atomic

    if isinstance(spec, dict):
        spec = StudySpec.from_dict(spec)
    ds = compare(point_records(spec), spec.reference, spec.compare)
    ds.attrs["knob_long_names"] = json.dumps(spec.knob_long_names, sort_keys=True)
    text = summary_paragraph(ds)
    ds.attrs["summary"] = text
    Path(dataset).parent.mkdir(parents=True, exist_ok=True)
    inputs = sorted({f for p in spec.points for f in (p.fields, p.bands, p.shear)})
    write_dataset_atomic(ds, dataset, provenance_attrs("accuracy", None, inputs=inputs, config_hash=config_hash))
    Path(table).parent.mkdir(parents=True, exist_ok=True)
    Path(table).write_text("# Accuracy against cost\n\n" + markdown_table(ds) + "\n\n" + text + "\n")
    Path(paragraph).write_text(text + "\n")
    plot_study(ds, figure)
    if combinations is not None:
        Path(combinations).write_text(combinations_report(ds))
    if combinations_figure is not None:
        keep = [ds.attrs["reference"]] + component_points(ds) + combination_points(ds)
        plot_study(ds.sel(point=list(dict.fromkeys(keep))), combinations_figure)
    return text
