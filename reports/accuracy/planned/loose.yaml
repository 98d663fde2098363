# Planned by `python -m ringshear_workflow plan --tolerance R_c=2mm --tolerance mu_eff=10% -o reports/accuracy/planned/loose.yaml`
# cheapest setting meeting all 2 tolerance(s): bin_size = 0.0025, dt_fraction = 10, k_n = 100, f_o = 0.1, t_start = 0.25, wedge_angle_deg = 15, window_snapshots = 20 at 51.1205 s; the closest to its tolerance is mu_eff (score 0.956 of 1, margin 2 se)
# settings: bin_size = 0.0025, dt_fraction = 10, k_n = 100, f_o = 0.1, t_start = 0.25, wedge_angle_deg = 15, window_snapshots = 20
#   C: predicted |deviation| <= 0.606 ± 0.239 (signed sum -0.606)
#   I_band: predicted |deviation| <= 0.0176 ± 0.00137 (signed sum 0.0126)
#   R_c: predicted |deviation| <= 0.722 mm ± 0.465 mm (signed sum 0.499 mm), tolerance 2 mm
#   W: predicted |deviation| <= 0.435 mm ± 0.257 mm (signed sum -0.263 mm)
#   g2: predicted |deviation| <= 0 ± nan (signed sum 0)
#   mu_eff: predicted |deviation| <= 0.0152 ± 0.0067 (signed sum 0.00819), tolerance 0.03
#   nu: predicted |deviation| <= 0.00619 ± 0.00691 (signed sum -0.0058)
# predicted CPU time 23 s per seed; wall time 51 s (0.9 min) on this 2-core machine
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
    R_i: 0.03258
    R_s: 0.085
    R_o: 0.11
    wedge_angle_deg: 15.0
  shear:
    f_o: 0.1
    duration: 1.25
    snapshot_interval: 0.05
    energy_interval: 0.01
    checkpoint_interval: 1.0
  preparation:
    max_time: 0.6
    dt_factor: 1.0
    skin: 0.35
  numerics:
    dt: 2.272727272727273e-05
  filling: {}
  material: {}
analysis:
  t_start: 0.25
  t_end: 1.25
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
