"""ringshear analysis: coarse-grained continuum fields, shear-band fits, seed ensembles, scaling, figures, report.

Modules, one concept each (layers import downward only; ``analysis`` sits above ``simcore``):

* :mod:`analysis.products`   the pipeline's stages and figures, one table each (read by the workflow too)
* :mod:`analysis.schema`     every analysis file kind (fields, bands, scaling, ensemble, accuracy) in simcore.ncio's
  one variable table, registered on import
* :mod:`analysis.settings`   the analysis settings' schema (settings.schema.yaml): the one home of their defaults
* :mod:`analysis.files`      the one opener of an output (schema checked) and what its attributes say of its run
* :mod:`analysis.paper`      the paper's numbers and their scaling to a run (window, rate, the band threshold)
* :mod:`analysis.number_format` numbers as text (value ± SE, durations), for the report and the study
* :mod:`analysis.cg`         grid of toroidal cells in (r, z) and the kernels (bins, Gaussian)
* :mod:`analysis.contacts`   contacts rebuilt from positions for the line (branch-vector) stress integration
* :mod:`analysis.continuum`  the paper's laws on a grid: strain rate (eq. 3), |tau| (eq. 5), I (eq. 6), surface
* :mod:`analysis.fields`     ``ContinuumFields`` / ``compute_fields``: snapshots -> ringshear.fields
* :mod:`analysis.bands`      erf fits of eq. (2) per height and at the surface -> ringshear.bands
* :mod:`analysis.paper_measures` the paper's quantities measured from fields and bands (window stats, the band
  ``in_band`` and its friction, exponents, plateau onset, measured H), each with its error
* :mod:`analysis.claim_measures` the paper's further claims measured per run (tilt, spin, structure, stress,
  depth, onset per criterion, ...), name -> (value, SE), and their definitions ``MEASURE_DEFINITIONS``
* :mod:`analysis.ensemble`   statistics across the seeds of one (H, mu) and the seed-averaged fields
  -> ringshear.ensemble
* :mod:`analysis.scaling`    R_c(H), W(H) across fill heights from the ensembles -> ringshear.scaling
* :mod:`analysis.verdicts`   tolerances and verdicts against the paper
* :mod:`analysis.timings`    the stages' wall and CPU times from Snakemake's benchmark files
* :mod:`analysis.figure_style` the figures' look: colours, markers, rate classes, saving with captions
* :mod:`analysis.figures_band` the band's figures: its shear planes (Fig. 3b), its scaling R_c(H), W(H) (Fig. 7)
  and the convergence of its surface fits (Fig. 8)
* :mod:`analysis.figures`    the paper's Figs. 1-6 and ``make_figures``, the figures rule's entry (all figures)
* :mod:`analysis.causes`     why a claim is not reproduced: reduction, definition or physics, measured where it can be
* :mod:`analysis.report_stats` statistics of the report's rows (differences of ensembles, friction shifts)
* :mod:`analysis.claims` the paper's claims: the sentence each row tests, and a claim's verdict from its readings
* :mod:`analysis.convergence` sub-windows of a run, the drift of its surface band and the stationarity test
* :mod:`analysis.report_rows` the report's claim rows: reading, paper, ringshear ± SE, deviation, tolerance, verdict
* :mod:`analysis.report_sections` the report's claim counts, convergence, particle number and per-height tables
* :mod:`analysis.report_html` the report's Markdown as a standalone HTML page (markdown-it-py)
* :mod:`analysis.report`     the reproduction report, claim by claim, assembled
* :mod:`analysis.rebuild`    a committed report rebuilt from its data/ (no simulation)
* :mod:`analysis.scene_dicts` a scene as plain data: deep_merge, drop_none, canonical_json, PREPARE_SECTIONS
* :mod:`analysis.study`      the accuracy-cost study, one package: knobs, layout, measures, comparison, error
  and cost models, fits, predictions, the planner and its command line, rendering, plan validation
* :mod:`analysis.synthetic`  synthetic snapshot datasets for tests and benchmarks
"""
