"""ringshear analysis: coarse-grained continuum fields, shear-band fits, seed ensembles, scaling, figures, report.

Modules, one concept each (layers import downward only; ``analysis`` sits above ``simcore``):

* :mod:`analysis.products`   the pipeline's stages and figures, one table each (read by the workflow too)
* :mod:`analysis.schema`     the analysis file kinds (fields, bands, scaling) in simcore.ncio's one variable table
* :mod:`analysis.cg`         grid of toroidal cells in (r, z) and the kernels (bins, Gaussian)
* :mod:`analysis.contacts`   contacts rebuilt from positions for the line (branch-vector) stress integration
* :mod:`analysis.continuum`  the paper's laws on a grid: strain rate (eq. 3), |tau| (eq. 5), I (eq. 6), surface
* :mod:`analysis.fields`     ``ContinuumFields`` / ``compute_fields``: snapshots -> ringshear.fields
* :mod:`analysis.bands`      erf fits of eq. (2) per height and at the surface -> ringshear.bands
* :mod:`analysis.paper_measures` the paper's quantities measured from fields and bands (window stats, band
  friction, exponents, plateau onset, measured H), each with its error
* :mod:`analysis.ensemble`   statistics across the seeds of one (H, mu) and the seed-averaged fields
  -> ringshear.ensemble
* :mod:`analysis.scaling`    R_c(H), W(H) across fill heights from the ensembles -> ringshear.scaling
* :mod:`analysis.verdicts`   tolerances and verdicts against the paper, number formatting
* :mod:`analysis.timings`    the stages' wall and CPU times from Snakemake's benchmark files
* :mod:`analysis.figures`    the paper's Figs. 1-6 and the scaling figure
* :mod:`analysis.report`     the reproduction report, claim by claim
* :mod:`analysis.scene_dicts` a scene as plain data: deep_merge, drop_none, canonical_json, PREPARE_SECTIONS
* :mod:`analysis.study`      the accuracy-cost study, one package: knobs, layout, measures, comparison, error
  and cost models, fits, predictions, the planner and its command line, rendering, plan validation
* :mod:`analysis.synthetic`  synthetic snapshot datasets for tests and benchmarks
"""
