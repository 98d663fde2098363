# The accuracy-cost study, merged OVER config/config.yaml:
#   snakemake accuracy_cost --configfile config/accuracy.yaml -c2
# The reference is one scene: H = 0.012 m, mu = 0.4, a 30-degree wedge at R_i = 0.016 m,
# f_o = 0.1 s-1 sheared 4 s (0.4 turns), averaged over 1-4 s (60 snapshots), dt = t_c,min / 20.
# Every point runs with the packing seeds 1, 2, 3 and its deviation is the mean of the paired
# differences (point - reference, same seed), its SE across the pairs; the noise floor
# acc_noise is the reference again with seeds 4, 5, 6 paired with 1, 2, 3.
# The rate axis (acc_rate<f_o>) runs on a cheaper base (the default profile's 15-degree wedge at
# dt = t_c,min / 11) at constant strain, paired with its slowest rate, f_o = 0.01 s-1 (the paper's).
# Against the paper: about 1/40 of its particles, dt 2.3x larger than its 5e-6 s.
# Cost on 2 cores (2 jobs of 1 thread): about 60-75 min (reference ~4 min per seed; the rate
# axis's f_o = 0.01 s-1, 40 s of shearing, ~10 min per seed).
# The reference is pinned here (scene_defaults' geometry, shear and dt, and the analysis window),
# so the study does not move when config/config.yaml's default profile is changed.
scene_defaults:
  geometry: {R_i: 0.016, R_s: 0.085, R_o: 0.110, wedge_angle_deg: 30.0}
  shear: {f_o: 0.1, duration: 4.0, snapshot_interval: 0.05, energy_interval: 0.01, checkpoint_interval: 1.0}
  preparation: {max_time: 0.6, dt_factor: 1.0, skin: 0.35}  # skin: at most 0.38 in the 30-degree wedge at R_i = 0.016 m
  numerics: {dt: 2.0e-5}
analysis:
  t_start: 1.0
  t_end: 4.0
  dr: 0.0025
  dz: 0.0028
accuracy_cost:
  reference:
    fill_height: 0.012
    mu: 0.4
    dt_fraction: 20
  seeds: [1, 2, 3]
  noise_seeds: [4, 5, 6]
  knobs:
    dt_fraction: [10, 14]              # t_c,min/10 is the stability limit; the default runs /11
    wedge_angle_deg: [15.0]            # 15 degrees needs R_i ~ 0.031 m (raised automatically)
    k_n: [25.0, 50.0]                  # N m-1 (reference 100); dt ~ 1/sqrt(k_n)
    t_start: [0.25, 0.5]               # s; window length kept (60 snapshots)
    window_snapshots: [10, 20, 40]     # from t_start = 1 s
    bin_size: [0.0015, 0.004]          # m (reference dr = 2.5 mm, dz = 2.8 mm)
  rate:
    base: {wedge_angle_deg: 15.0, dt_fraction: 11}
    f_o: [0.01, 0.02, 0.05, 0.1, 0.2]  # s-1; duration, intervals and window scale as 1/f_o
  compare:
    interior_margin: 0.006
    noise_sigmas: 2.0
    tol_R_c: 0.002
    tol_W: 0.002
    tol_mu_eff: 0.1
    tol_nu: 0.01
    tol_C: 0.2
