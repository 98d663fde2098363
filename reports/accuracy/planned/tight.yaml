# Planned by `python -m ringshear_workflow plan --tolerance R_c=1mm --tolerance mu_eff=5% -o reports/accuracy/planned/tight.yaml`
# cheapest setting meeting all 2 tolerance(s): bin_size = 0.0025, dt_fraction = 10, k_n = 100, f_o = 0.05, t_start = 1, wedge_angle_deg = 30, window_snapshots = 20 at 222.183 s; the closest to its tolerance is mu_eff (score 0.96 of 1, margin 2 se)
# settings: bin_size = 0.0025, dt_fraction = 10, k_n = 100, f_o = 0.05, t_start = 1, wedge_angle_deg = 30, window_snapshots = 20
#   C: predicted |deviation| <= 0.269 ± 0.152 (signed sum -0.269)
#   I_band: predicted |deviation| <= 0.00722 ± 0.000887 (signed sum 0.00689)
#   R_c: predicted |deviation| <= 0.0716 mm ± 0.332 mm (signed sum -0.0232 mm), tolerance 1 mm
#   W: predicted |deviation| <= 0.212 mm ± 0.159 mm (signed sum -0.212 mm)
#   g2: predicted |deviation| <= 0 ± nan (signed sum 0)
#   mu_eff: predicted |deviation| <= 0.00784 ± 0.00327 (signed sum 0.00784), tolerance 0.015
#   nu: predicted |deviation| <= 0.00242 ± 0.00464 (signed sum -0.00225)
# predicted CPU time 103 s per seed; wall time 222 s (3.7 min) on this 2-core machine
grid:
  fill_height:
  - 0.012
  mu:
  - 0.4
  seeds:
  - 1
  - 2
  - 3
scene_defaults:
  geometry:
    R_i: 0.016
    R_s: 0.085
    R_o: 0.11
    wedge_angle_deg: 30.0
  shear:
    f_o: 0.05
    duration: 4.0
    snapshot_interval: 0.1
    energy_interval: 0.02
    checkpoint_interval: 2.0
  preparation:
    max_time: 0.6
    dt_factor: 1.0
    skin: 0.35
  numerics:
    dt: 2.272727272727273e-05
  filling: {}
  material: {}
analysis:
  t_start: 2.0
  t_end: 4.0
  dr: 0.0025
  dz: 0.0028
  method: bins
  kernel_width: 0.0005
  stress_integration: point
  line_points: 4
  weighting: volume
  bands:
    flat_threshold: 0.1
    sigma_floor: 0.001
  scaling:
    max_H_over_R_s: 0.6
threads:
  simulation: 1
  analysis: 1
run_until: ensemble
