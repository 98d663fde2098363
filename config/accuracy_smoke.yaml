# A tiny accuracy-cost study that runs end-to-end in a few minutes on 2 cores (physics not
# meaningful: a thin layer of config/smoke.yaml's cell sheared 0.2 s). Standalone:
#   snakemake accuracy_cost --configfile config/accuracy_smoke.yaml --replace-workflow-config -c2
grid:
  fill_height: [0.005]
  mu: [0.4]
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
    dt_factor: 1.0
    skin: 0.3          # the settling list obeys the wedge rule too: a 15-degree point fits below R_s
  numerics:
    dt: 2.0e-5
analysis:
  t_start: 0.06
  t_end: 0.2
  dr: 0.003
  dz: 0.003
  method: bins
threads:
  simulation: 1
  analysis: 1
run_until: packing
accuracy_cost:
  reference:
    fill_height: 0.005
    mu: 0.4
    dt_fraction: 12
  seeds: [1, 2]          # the study uses 3; 2 is the least a paired SE needs
  noise_seeds: [3, 4]
  knobs:
    dt_fraction: [10]
    k_n: [50.0]
    window_snapshots: [4]
    bin_size: [0.004]
  rate:
    base: {dt_fraction: 10}
    f_o: [1.0, 2.0]
  compare:
    interior_margin: 0.001   # the layer is 5 mm thin
