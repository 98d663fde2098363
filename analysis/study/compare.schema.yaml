# The closed schema of how the accuracy-cost study compares its points with the reference: the
# `accuracy_cost.compare:` section of a workflow config (workflow/schemas/config.schema.yaml takes it from
# here) and the one home of its defaults (analysis.study.compare.DEFAULTS). Lengths in m.
type: object
additionalProperties: false
default: {}
description: "how points are compared with the reference (analysis/study/compare.py)"
properties:
  interior_margin: {type: number, minimum: 0, maximum: 1.0, default: 0.006, description: "bulk cells: this far from the walls, the bottom and the free surface, m"}
  noise_sigmas: {type: number, exclusiveMinimum: 0, maximum: 100, default: 2.0, description: "a deviation within this many combined standard errors reads as noise, 1"}
  tol_R_c: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.002, description: "tolerance of surface R_c, m"}
  tol_W: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.002, description: "tolerance of surface W, m"}
  tol_mu_eff: {type: number, exclusiveMinimum: 0, maximum: 10.0, default: 0.1, description: "relative tolerance of the band mu_eff, 1"}
  tol_g2: {type: number, exclusiveMinimum: 0, maximum: 10.0, default: 0.1, description: "relative tolerance of g2, 1"}
  tol_nu: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.01, description: "tolerance of bulk nu, 1"}
  tol_C: {type: number, exclusiveMinimum: 0, maximum: 20.0, default: 0.2, description: "tolerance of bulk C, 1"}
