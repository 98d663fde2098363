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
    type: [object, array]
    minItems: 1
    description: >
      one block {fill_height, mu, seeds} or a list of blocks; the scenes are the union of every
      block's products H x mu x seeds (each block is checked against $defs/grid_block)
  scene_defaults:
    type: object
    default: {}
    description: "partial scene shared by all scenes (simcore/scene.schema.yaml)"
  scene_overrides:
    type: object
    default: {}
    description: "ensemble (H0.037_mu0.4: every seed) or scene (H0.037_mu0.4_s2: one seed) -> partial scene applied last (the scene's after its ensemble's)"
    propertyNames: {pattern: "^H[0-9]+(\\.[0-9]+)?_mu[0-9]+(\\.[0-9]+)?(_s[0-9]+)?$"}
    additionalProperties: {type: object}
  analysis:
    # the analysis settings' schema lives with the analysis, analysis/settings.schema.yaml (one home of
    # their defaults); ringshear_workflow.config.load_schema puts it here
    $ref: analysis/settings.schema.yaml
  threads:
    type: object
    additionalProperties: false
    default: {}
    properties:
      simulation: {type: integer, minimum: 1, maximum: 1024, default: 2, description: "threads of each prepare and shear job"}
      analysis: {type: integer, minimum: 1, maximum: 1024, default: 1, description: "threads of each analysis job"}
  run_until:
    type: string
    enum: [packing, shear, fields, bands, ensemble, scaling, figures, report]
    default: shear
    description: "last stage that rule all asks for; every earlier stage is built too"
  accuracy_cost:
    type: object
    additionalProperties: false
    required: [reference]
    description: "the accuracy-cost study (snakemake accuracy_cost; workflow/lib/ringshear_workflow/study.py, config/accuracy.yaml)"
    properties:
      reference:
        type: object
        additionalProperties: false
        required: [fill_height, mu, dt_fraction]
        description: "the reference scene: scene_defaults + scene, at one (H, mu), dt = t_c,min / dt_fraction"
        properties:
          fill_height: {type: number, exclusiveMinimum: 0, maximum: 1.0, description: "fill height H of the reference, m"}
          mu: {type: number, minimum: 0, maximum: 10.0, description: "friction coefficient of the reference, 1"}
          dt_fraction: {type: number, minimum: 1, maximum: 10000, description: "reference dt = t_c,min / dt_fraction, 1"}
          scene: {type: object, default: {}, description: "partial scene merged over scene_defaults (simcore/scene.schema.yaml)"}
      seeds:
        type: array
        minItems: 2
        uniqueItems: true
        default: [1, 2, 3]
        description: "packing seeds of every point; the reference runs the same, deviations are paired by seed"
        items: {type: integer, minimum: 0, maximum: 1000000}
      noise_seeds:
        type: array
        uniqueItems: true
        default: []
        description: "seeds of the noise floor acc_noise: the reference again with these seeds, paired with seeds (as many, none the same)"
        items: {type: integer, minimum: 0, maximum: 1000000}
      rate:
        type: object
        additionalProperties: false
        description: "the rate axis acc_rate<f_o>: the reference with base's knobs and f_o changed (strain kept), deviations paired with its slowest rate"
        properties:
          base:
            type: object
            additionalProperties: false
            default: {}
            description: "knob -> value applied to the reference on the whole axis (ranges as under knobs; not f_o)"
            properties:
              dt_fraction: {type: number, minimum: 1, maximum: 10000, description: "dt = t_c,min / n, 1"}
              wedge_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 360, description: "wedge opening angle (360/n), degrees"}
              k_n: {type: number, exclusiveMinimum: 0, maximum: 1.0e+9, description: "normal stiffness, dt/t_c kept, N m-1"}
              t_start: {type: number, minimum: 0, maximum: 1.0e+5, description: "window start in the reference's time, s"}
              window_snapshots: {type: integer, minimum: 2, maximum: 1000000, description: "snapshots in the window, 1"}
              bin_size: {type: number, exclusiveMinimum: 0, maximum: 1.0, description: "coarse-graining cell size dr = dz, m"}
          f_o:
            type: array
            minItems: 2
            uniqueItems: true
            description: "rotation rates of the axis (strain kept), s-1"
            items: {type: number, exclusiveMinimum: 0, maximum: 100}
      knobs:
        type: object
        additionalProperties: false
        default: {}
        description: "per knob, the values of the study points (one knob changed per point)"
        properties:
          dt_fraction: {type: array, uniqueItems: true, items: {type: number, minimum: 1, maximum: 10000}, description: "dt = t_c,min / n, 1"}
          f_o: {type: array, uniqueItems: true, items: {type: number, exclusiveMinimum: 0, maximum: 100}, description: "rotation rates, strain kept, s-1"}
          wedge_angle_deg: {type: array, uniqueItems: true, items: {type: number, exclusiveMinimum: 0, maximum: 360}, description: "wedge opening angles (360/n), degrees"}
          k_n: {type: array, uniqueItems: true, items: {type: number, exclusiveMinimum: 0, maximum: 1.0e+9}, description: "normal stiffnesses, dt/t_c kept, N m-1"}
          t_start: {type: array, uniqueItems: true, items: {type: number, minimum: 0, maximum: 1.0e+5}, description: "window starts, window length kept (analysis only), s"}
          window_snapshots: {type: array, uniqueItems: true, items: {type: integer, minimum: 2, maximum: 1000000}, description: "snapshots in the window (analysis only), 1"}
          bin_size: {type: array, uniqueItems: true, items: {type: number, exclusiveMinimum: 0, maximum: 1.0}, description: "coarse-graining cell size dr = dz (analysis only), m"}
      combinations:
        type: object
        default: {}
        description: "combined points acc_combo<name>: several knobs of the reference changed at once, applied in a fixed order (analysis/study/apply.py ORDER)"
        propertyNames: {pattern: "^[a-z0-9]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          minProperties: 1
          description: "knob -> one value, ranges as under knobs"
          properties:
            dt_fraction: {type: number, minimum: 1, maximum: 10000, description: "dt = t_c,min / n, 1"}
            f_o: {type: number, exclusiveMinimum: 0, maximum: 100, description: "rotation rate, strain kept, s-1"}
            wedge_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 360, description: "wedge opening angle (360/n), degrees"}
            k_n: {type: number, exclusiveMinimum: 0, maximum: 1.0e+9, description: "normal stiffness, dt/t_c kept, N m-1"}
            t_start: {type: number, minimum: 0, maximum: 1.0e+5, description: "window start in the reference's time (scaled by f_o with the run), s"}
            window_snapshots: {type: integer, minimum: 2, maximum: 1000000, description: "snapshots in the window; a simulated combination runs only to the window's end, 1"}
            bin_size: {type: number, exclusiveMinimum: 0, maximum: 1.0, description: "coarse-graining cell size dr = dz, m"}
      compare:
        # the study's comparison settings live with the study, analysis/study/compare.schema.yaml (one home of
        # their defaults); ringshear_workflow.config.load_schema puts it here
        $ref: analysis/study/compare.schema.yaml
$defs:
  grid_block:
    type: object
    additionalProperties: false
    required: [fill_height, mu]
    description: "scenes: every (H, mu, seed) of these lists"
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
      seeds:
        type: array
        minItems: 1
        uniqueItems: true
        default: [1]
        description: "packing seeds (the scene's filling.seed): one scene, and one packing, per seed"
        items: {type: integer, minimum: 0, maximum: 4294967295}
