$schema: "https://json-schema.org/draft/2020-12/schema"
title: ringshear workflow configuration
description: >
  The configuration of the ringshear Snakemake workflow (config/README.md
  documents every key). Closed at every level: an unknown key is an error.
  Numbers must be YAML numbers: write 1.0e-3, not 1e-3 (YAML reads the latter
  as a string, which this schema refuses). The partial scenes under
  scene_defaults and scene_overrides are validated by simcore's own closed
  scene schema (simcore/scene.schema.yaml), not here.
type: object
additionalProperties: false
required: [grid]
properties:
  grid:
    type: object
    additionalProperties: false
    required: [fill_height, mu]
    description: "the scenes are every pair (H, mu) of these two lists"
    properties:
      fill_height:
        type: array
        minItems: 1
        uniqueItems: true
        description: "filling heights H, m"
        items: {type: number, exclusiveMinimum: 0, maximum: 1.0}
      mu:
        type: array
        minItems: 1
        uniqueItems: true
        description: "Coulomb friction coefficients mu, 1"
        items: {type: number, minimum: 0, maximum: 10.0}
  scene_defaults:
    type: object
    default: {}
    description: "partial scene shared by all scenes (simcore/scene.schema.yaml)"
  scene_overrides:
    type: object
    default: {}
    description: "scene name (e.g. H0.037_mu0.4) -> partial scene applied last"
    propertyNames: {pattern: "^H[0-9]+(\\.[0-9]+)?_mu[0-9]+(\\.[0-9]+)?$"}
    additionalProperties: {type: object}
  analysis:
    type: object
    additionalProperties: false
    default: {}
    properties:
      t_start: {type: number, minimum: 0, default: 20.0, description: "start of the time-averaging window (shear time), s"}
      t_end: {type: number, exclusiveMinimum: 0, default: 60.0, description: "end of the time-averaging window (shear time), s"}
      dr: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.0025, description: "radial bin width / grid spacing, m"}
      dz: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.0028, description: "vertical bin width / grid spacing, m"}
      method: {type: string, enum: [bins, gauss], default: bins, description: "coarse-graining: toroidal Heaviside bins or a Gaussian kernel"}
      kernel_width: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.001, description: "width w of the Gaussian kernel, cut at 3 w (method gauss only), m"}
      bands:
        type: object
        additionalProperties: false
        default: {}
        description: "settings of the shear-band fits (paper eq. 2) of each scene"
        properties:
          flat_threshold: {type: number, minimum: 0, maximum: 1.0, default: 0.1, description: "a profile v_phi/(r Omega_o) with max - min below this has no band and is not fitted, 1"}
          sigma_floor: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.001, description: "smallest standard error used as a fit weight, 1 (units of v_phi/(r Omega_o))"}
      scaling:
        type: object
        additionalProperties: false
        default: {}
        description: "settings of the fits of R_c(H), W(H) per friction coefficient"
        properties:
          max_H_over_R_s: {type: number, exclusiveMinimum: 0, maximum: 2.0, default: 0.6, description: "heights with H/R_s above this are left out of the fits (the band feels the inner cylinder), 1"}
  threads:
    type: object
    additionalProperties: false
    default: {}
    properties:
      simulation: {type: integer, minimum: 1, maximum: 1024, default: 2, description: "threads of each prepare and shear job"}
      analysis: {type: integer, minimum: 1, maximum: 1024, default: 1, description: "threads of each analysis job"}
  run_until:
    type: string
    enum: [packing, shear, fields, bands, scaling, report]
    default: shear
    description: "last stage that rule all asks for; every earlier stage is built too"
