# ringshear smoke test: the whole DAG on 2 cores in minutes. Physics is not meaningful
# here (a thin layer of a few hundred particles sheared for 0.2 s); it exercises every
# stage and file format. Used by ./test.sh and profiles/smoke.
grid:
  # one seed everywhere, and a second seed at one (H, mu), so that the ensemble stage
  # computes a real across-seed scatter in the smoke run too
  - fill_height: [0.005, 0.008]   # m
    mu: [0.0, 0.4]                # 1
    seeds: [1]
  - fill_height: [0.008]
    mu: [0.4]
    seeds: [2]
scene_defaults:
  geometry:
    R_i: 0.035
    R_s: 0.045
    R_o: 0.060
    wedge_angle_deg: 30.0
  shear:
    f_o: 1.0
    duration: 0.2
    snapshot_interval: 0.02
    energy_interval: 0.01
    checkpoint_interval: 0.1
  preparation:
    max_time: 0.3
    dt_factor: 1.0     # dt is already at the stability limit; no larger settling step
  numerics:
    dt: 2.0e-5
scene_overrides: {}
analysis:
  t_start: 0.05
  t_end: 0.2
  dr: 0.003
  dz: 0.003
  method: bins
  kernel_width: 0.0005
threads:
  simulation: 1
  analysis: 1
run_until: report
