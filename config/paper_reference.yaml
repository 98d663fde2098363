# ringshear paper-scale reference pair (snakemake --workflow-profile profiles/paper_reference): the paper's
# geometry, rate and duration, one seed per friction coefficient, to check the reduced-scale chain against.
# Every key is documented in config/README.md. Write numbers as 1.0e-3, never 1e-3.
# Geometry: the paper's quarter ring, R_i = 0.0147, R_s = 0.085, R_o = 0.110 m. Rate: f_o = 0.01 s-1. 50 s of
# shearing (0.5 turns), averaged from 20 s; a snapshot every 0.5 s (61 in the window, the paper's "typically
# 40-60"), 4 sub-windows of 7.5 s for the stationarity test.
# dt = 2e-5 s = t_c,min/11.4 (the paper's 5e-6 s is t_c,min/46): the accuracy study (reports/accuracy/) measured
# dt = t_c,min/10 against t_c,min/20 within noise, its worst statistic nu at 0.12 of its tolerance.
# One seed; mu = 0 and mu = 0.4 with the same particle number (the paper's comparison): the configured H gives
# both the same N, and the frictional packing comes out about 2 mm higher (the campaign: 38 mm configured gives
# 36.3 mm at mu = 0 and 39.2 mm at mu = 0.4). 2 threads per job.
# Each scene is its own target; run them one at a time, e.g.
#   ./run.sh --workflow-profile profiles/paper_reference results/H0.0387_mu0_s1/shear.nc
# Checkpoints every 2 s of simulated time (a few minutes of wall time): an interrupted scene resumes there.
grid:
  fill_height: [0.0387]   # m: the paper's H = 37 mm at mu = 0 (measured H runs about 4 % below the configured)
  mu: [0.0, 0.4]          # 1
  seeds: [1]              # packing seeds
scene_defaults:
  geometry:
    R_i: 0.0147
    R_s: 0.085
    R_o: 0.110
    wedge_angle_deg: 90.0
  shear:
    f_o: 0.01           # s-1
    duration: 50.0      # s
    snapshot_interval: 0.5
    energy_interval: 0.1
    checkpoint_interval: 2.0
  preparation:
    max_time: 1.5
    dt_factor: 1.0
  numerics:
    dt: 2.0e-5          # s
scene_overrides: {}
analysis:
  t_start: 20.0
  t_end: 50.0
  dr: 0.0025
  dz: 0.0028
  method: bins
  kernel_width: 0.0005
  stress_integration: point
  weighting: volume
  scaling:
    max_H_over_R_s: 0.6
threads:
  simulation: 2
  analysis: 1
run_until: report
