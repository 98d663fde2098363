# ringshear default: a reduced-scale reproduction of every figure on a 2-core machine, in minutes.
# Every key is documented in config/README.md. Write numbers as 1.0e-3, never 1e-3.
# Chosen from the accuracy-cost study (reports/accuracy/combinations.md, point acc_comboslow): against
# its reference (the standard profile's H = 0.012 m, mu = 0.4 scene at dt = t_c,min/20) this setting
# moves R_c by +0.14 +- 0.24 mm, W by +0.59 +- 0.30 mm and |tau|/p by +3 +- 3.5 %, at 0.094 of the
# reference's wall time. config/standard.yaml is the former default (30-degree wedge, 4 s, 60
# snapshots: about 25 min on 2 cores) for better statistics; config/paper.yaml the paper's scale.
# What is reduced against the paper, and why:
# - a 15-degree wedge instead of the quarter ring (periodic, so the physics is the same per unit
#   angle; 6x fewer particles); R_i = 0.0314 m instead of 0.0147 m, because the periodic images
#   need R_i sin(7.5 deg) > 1.05 x the neighbour cut-off (the paper calls its small R_i artificial);
# - three fill heights per friction coefficient (enough to fit the 5/2 law) up to 0.03 m;
# - f_o = 0.1 s-1 instead of 0.01 s-1 (the flow is rate-independent in experiment), sheared for
#   1.05 s and averaged over 0.25-1.05 s (17 snapshots; the study: window and start within noise);
# - dt = 2e-5 s = t_c,min / 11 instead of 5e-6 s (the study: within tolerance at 55 % of the cost).
grid:
  fill_height: [0.012, 0.02, 0.03]   # m
  mu: [0.0, 0.4]                     # 1 (the paper's mu = 0 is run exactly frictionless)
scene_defaults:
  geometry:
    R_i: 0.0314
    R_s: 0.085
    R_o: 0.110
    wedge_angle_deg: 15.0
  shear:
    f_o: 0.1
    duration: 1.05
    snapshot_interval: 0.05
    energy_interval: 0.01
    checkpoint_interval: 0.5
  preparation:
    max_time: 0.6
    dt_factor: 1.0     # dt is already near the stability limit; no larger settling step
  numerics:
    dt: 2.0e-5
scene_overrides: {}
analysis:
  t_start: 0.25
  t_end: 1.05
  dr: 0.0025
  dz: 0.0028
  method: bins
  kernel_width: 0.0005
threads:
  simulation: 1
  analysis: 1
run_until: report
