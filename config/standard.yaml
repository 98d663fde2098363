# ringshear "standard" profile (snakemake --workflow-profile profiles/standard): the reduced-scale
# reproduction of every figure that was the default before the accuracy-cost study chose a cheaper one
# (config/config.yaml); about 25 min on 2 cores, three times the snapshots of the default.
# Every key is documented in config/README.md. Write numbers as 1.0e-3, never 1e-3.
# What is reduced against the paper (config/paper.yaml has the paper's scale), and why:
# - a 30-degree wedge instead of the quarter ring (periodic, so the physics is the same per unit
#   angle; 3x fewer particles); R_i = 0.016 m instead of 0.0147 m, because the periodic images
#   need R_i sin(15 deg) > the neighbour cut-off (the paper calls its small R_i artificial);
# - three fill heights per friction coefficient (enough to fit the 5/2 law) up to 0.03 m;
# - f_o = 0.1 s-1 instead of 0.01 s-1 (the flow is rate-independent in experiment), sheared
#   for 4 s (0.4 turns, as the paper's 40 s at 0.01 s-1) and averaged over 1-4 s (60 snapshots);
# - dt = 2e-5 s = t_c,min / 11 instead of 5e-6 s (the accuracy-cost study shows what this costs).
grid:
  fill_height: [0.012, 0.02, 0.03]   # m
  mu: [0.0, 0.4]                     # 1 (the paper's mu = 0 is run exactly frictionless)
scene_defaults:
  geometry:
    R_i: 0.016
    R_s: 0.085
    R_o: 0.110
    wedge_angle_deg: 30.0
  shear:
    f_o: 0.1
    duration: 4.0
    snapshot_interval: 0.05
    energy_interval: 0.01
    checkpoint_interval: 1.0
  preparation:
    max_time: 0.6
    dt_factor: 1.0     # dt is already near the stability limit; no larger settling step
    skin: 0.35         # the wedge's periodic images allow at most 0.38 (R_i sin(15 deg) = 4.1 mm)
  numerics:
    dt: 2.0e-5
scene_overrides: {}
analysis:
  t_start: 1.0
  t_end: 4.0
  dr: 0.0025
  dz: 0.0028
  method: bins
  kernel_width: 0.0005
threads:
  simulation: 1
  analysis: 1
run_until: report
