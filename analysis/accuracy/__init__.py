"""The accuracy-cost study (issue 7): what each speed knob costs in accuracy and saves in time.

Contract: the workflow (workflow/lib/ringshear_workflow/study.py) plans the study from :data:`KNOBS` and hands
the analysis one typed :class:`StudySpec` (frozen :class:`StudyPoint` records); ``collect_study``
measures, compares and writes it. One concept per module, importing downward only:

* :mod:`~analysis.accuracy.point`      the seam: KNOBS, StudyPoint, StudySpec (standard library only)
* :mod:`~analysis.accuracy.measure`    one point's quantities (QUANTITIES) from its files, its cost
* :mod:`~analysis.accuracy.variables`  the ``ringshear.accuracy`` rows of the one schema table (simcore.ncio)
* :mod:`~analysis.accuracy.compare`    deviations from the reference, noise, scores, Pareto front, goal;
  the verdicts per knob and the chosen combination
* :mod:`~analysis.accuracy.render`     the paragraph, the tables and the figure
* :mod:`~analysis.accuracy.study`      the workflow's entry: point_records, collect_study

xarray and matplotlib are imported where used, so the workflow can read the seam at parse time cheaply.
"""
from .compare import (DEFAULTS, GOAL_RATIOS, chosen_combination, classify_knobs, combination_points,  # noqa: F401
                      compare, component_points, goal_checks, one_knob_names, pareto_front,
                      settings_with_defaults, within_noise)
from .measure import (QUANTITIES, Quantity, band_cells, cell_mean, energy_balance_error,  # noqa: F401
                      interior_cells, measure_point, point_seconds)
from .point import COMBINATION, KNOBS, REFERENCE_KNOB, Knob, StudyPoint, StudySpec, knob_legend  # noqa: F401
from .render import (combination_sentences, combinations_report, markdown_table, plot_study,  # noqa: F401
                     summary_paragraph)
from .study import collect_study, point_records  # noqa: F401
from .variables import ACCURACY  # noqa: F401
