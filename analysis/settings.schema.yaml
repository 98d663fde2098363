# The closed schema of the analysis settings: the `analysis:` section of a workflow config
# (workflow/schemas/config.schema.yaml takes it from here) and the one home of their defaults, which
# analysis.fields.FieldSettings, analysis.bands and analysis.scaling read (analysis.settings).
# Lengths in m, times in s. Write floats as 1.0e-3, not 1e-3 (PyYAML reads the latter as a string).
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
  stress_integration: {type: string, enum: [point, line], default: point, description: "normal-force stress: each contact's f (x) l at the particle centre (the paper's eq. 4) or spread along its branch vector (MercuryCG line integral, contacts rebuilt from positions)"}
  line_points: {type: integer, minimum: 1, maximum: 1000, default: 4, description: "quadrature points per branch vector (stress_integration line only), 1"}
  weighting: {type: string, enum: [centre, volume], default: volume, description: "bins: each particle weighted by the fraction of its volume in each cell (paper eq. 1, Latzel-Luding) or put whole in the cell of its centre; method gauss ignores it"}
  bands:
    type: object
    additionalProperties: false
    default: {}
    description: "settings of the shear-band fits (paper eq. 2) of each scene"
    properties:
      flat_threshold: {type: number, minimum: 0, maximum: 1.0, default: 0.1, description: "a profile v_phi/(r Omega_o) with max - min below this has no band and is not fitted, 1"}
      sigma_floor: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.001, description: "smallest standard error used as a fit weight, 1 (units of v_phi/(r Omega_o))"}
  convergence:
    type: object
    additionalProperties: false
    default: {}
    description: "settings of the time-resolved surface profile of each run and its stationarity test (analysis.convergence)"
    properties:
      sub_windows: {type: integer, minimum: 2, maximum: 50, default: 4, description: "the averaging window [t_start, t_end] is split into this many equal sub-windows, and sub-windows of the same length are tiled back from t_start towards t = 0 (whole ones with >= 2 snapshots); each gets a surface profile v_phi_surface_t and an erf fit, and the drift of R_c, W over the sub-windows inside the window tests whether the band is stationary, 1"}
  scaling:
    type: object
    additionalProperties: false
    default: {}
    description: "settings of the fits of R_c(H), W(H) per friction coefficient"
    properties:
      max_H_over_R_s: {type: number, exclusiveMinimum: 0, maximum: 2.0, default: 0.6, description: "heights with H/R_s above this are left out of the fits (the band feels the inner cylinder), 1"}
