"""The accuracy-cost study: what each speed knob costs in accuracy and saves in time, seed-paired.

Contract: the study is laid out from a workflow config (:mod:`~analysis.study.layout`, in the workflow's
terms, which ringshear_workflow.study_runs binds) from :data:`~analysis.study.knobs.KNOBS`, and handed to
the analysis as one typed :class:`~analysis.study.knobs.StudySpec` (frozen StudyPoint records, one
StudyRun per seed); ``collect.collect_study`` measures, compares, fits and writes it; the planner reads
the fitted models. One concept per module, importing downward only (nothing here imports the workflow):

* :mod:`~analysis.study.knobs`      the seam: KNOBS, StudyRun, StudyPoint, StudySpec (standard library only)
* :mod:`~analysis.study.apply`      one knob applied to a point's Setup, the fixed ORDER, finish
* :mod:`~analysis.study.layout`     points, runs, scenes and files from a config: StudyLayout, WorkflowTerms
* :mod:`~analysis.study.measure`    one run's quantities (QUANTITIES) from its files, its cost
* :mod:`~analysis.study.compare`    seed-paired deviations, noise floor, scores, Pareto front
* :mod:`~analysis.study.models`     error-model forms and their weighted fits
* :mod:`~analysis.study.fit`        the study's error models per knob and its cost model
* :mod:`~analysis.study.predict`    the bias the fitted models predict at a setting, summed over the knobs
* :mod:`~analysis.study.render`     the paragraph, the tables (study, rate axis) and the figures
* :mod:`~analysis.study.collect`    the collecting rule's entry: run_records, collect_study
* :mod:`~analysis.study.search`     the cheapest setting of a product of candidates that meets tolerances
* :mod:`~analysis.study.planner`    the planner: predicted bias, SE and cost of a setting, the plan, the
  planned config, its command line (``python -m ringshear_workflow plan``)
* :mod:`~analysis.study.validation` a planned config run for real against its prediction
  (benchmarks/validate_plan.py)

Outside the study, the report (analysis.causes) reads its predictions through two functions:
:func:`bias_bound` ``(models, settings)``: per quantity, the bias (bound, signed sum, SE, per-knob terms)
that the fitted models of ``models.json`` predict for a run's reductions (predict.bias_bound), and, where
``models.json`` holds the rate measured at a row's own scene (its ``rate_scenes``), :func:`scene_rate_bias`
``(models, statistic, fill_height, mu, f_o)``: the rate's bias of that statistic at (H, μ), a
:class:`SceneBias` (predict.scene_rate_bias).

xarray, scipy and matplotlib are imported where used, so the workflow can read the layout at parse time
cheaply.
"""
from .predict import SceneBias, bias_bound, load_models, scene_rate_bias  # noqa: F401  (the report's entries)
