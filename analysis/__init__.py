"""ringshear analysis: coarse-grained continuum fields, shear-band fits and scaling with fill height.

Modules, one concept each (layers import downward only; ``analysis`` sits above ``simcore``):

* :mod:`analysis.cg`         grid of toroidal cells in (r, z) and the kernels (bins, Gaussian)
* :mod:`analysis.continuum`  the paper's laws on a grid: strain rate (eq. 3), |tau| (eq. 5), I (eq. 6), surface
* :mod:`analysis.fields`     ``ContinuumFields`` / ``compute_fields``: snapshots -> ringshear.fields
* :mod:`analysis.bands`      erf fits of eq. (2) per height and at the surface -> ringshear.bands
* :mod:`analysis.scaling`    R_c(H), W(H) across fill heights -> ringshear.scaling
* :mod:`analysis.schema`     units / long_name tables of those files
* :mod:`analysis.synthetic`  synthetic snapshot datasets for tests and benchmarks
"""
