"""The accuracy-cost study: what each speed knob costs in accuracy and saves in time, seed-paired.

Contract: the workflow (workflow/lib/ringshear_workflow/study.py) plans the study from :data:`KNOBS` and hands
the analysis one typed :class:`StudySpec` (frozen :class:`StudyPoint` records, one :class:`StudyRun` per
seed); ``collect_study`` measures, compares, fits and writes it; the planner
(ringshear_workflow.plan) reads the fitted models. One concept per module, importing downward only:

* :mod:`~analysis.accuracy.point`      the seam: KNOBS, StudyRun, StudyPoint, StudySpec (standard library only)
* :mod:`~analysis.accuracy.measure`    one run's quantities (QUANTITIES) from its files, its cost
* :mod:`~analysis.accuracy.variables`  the ``ringshear.accuracy`` rows of the one schema table (simcore.ncio)
* :mod:`~analysis.accuracy.compare`    seed-paired deviations, noise floor, scores, Pareto front
* :mod:`~analysis.accuracy.models`     error-model forms and their weighted fits
* :mod:`~analysis.accuracy.fit`        the study's error models per knob and its cost model
* :mod:`~analysis.accuracy.planner`    the cheapest setting whose predicted deviations meet tolerances
* :mod:`~analysis.accuracy.render`     the paragraph, the tables (study, rate axis) and the figures
* :mod:`~analysis.accuracy.study`      the workflow's entry: run_records, collect_study

xarray and matplotlib are imported where used, so the workflow can read the seam at parse time cheaply.
"""
from .point import (COMBINATION, KNOBS, NOISE, RATE, REFERENCE_KNOB, Knob, StudyPoint, StudyRun,  # noqa: F401
                    StudySpec, knob_legend)
