# ringshear default: a reduced-scale reproduction on 2 cores (aimed at under an hour).
# Every key is documented in config/README.md. Write numbers as 1.0e-3, never 1e-3.
# Reductions against the paper (config/paper.yaml), same particles and contact law:
# - a 30-degree wedge with a larger inner radius (R_i sin 15 deg must exceed twice the
#   neighbour cut-off); the band stays far from it (R_c - 2 W >> R_i at these heights);
# - two low fill heights (about 4000 and 6700 mobile particles);
# - 15 times faster rotation, f_o = 0.15 s-1, for the paper's total rotation (0.6 turn)
#   in 4 s instead of 60 s (inertial number I about 15 times larger, still dense flow);
# - the largest time step simcore's stability check allows (dt <= 0.1 t_c,min).
# Measured on a busy 2-core machine: 0.7-2e6 particle-steps/s in shear, prepare of
# H0.02 630 s: the whole config still takes over an hour there (README, cost table).
grid:
  fill_height: [0.012, 0.02]    # m
  mu: [0.0, 0.4]                # 1
scene_defaults:
  geometry:
    R_i: 0.035
    R_s: 0.085
    R_o: 0.110
    wedge_angle_deg: 30.0
  shear:
    f_o: 0.15
    duration: 4.0
    snapshot_interval: 0.04
    energy_interval: 0.01
    checkpoint_interval: 1.0
  preparation:
    max_time: 1.0
    dt_factor: 1.0     # dt is already at the stability limit; no larger settling step
  numerics:
    dt: 2.0e-5
scene_overrides: {}
analysis:
  t_start: 1.5
  t_end: 4.0
  dr: 0.0025
  dz: 0.0028
  method: bins
  kernel_width: 0.0005
threads:
  simulation: 2
  analysis: 1
run_until: report
