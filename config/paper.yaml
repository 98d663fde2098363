# ringshear at the paper's scale (Luding, "The effect of friction on wide shear bands"):
# quarter ring (R_i = 0.0147 m, R_s = 0.085 m, R_o = 0.110 m, 90-degree wedge), radii
# 0.5-1.5 mm, 6000 to 64000 mobile particles (H = 0.0055 ... 0.0575 m), 60 s of shearing
# at f_o = 0.01 s-1 with dt = 5e-6 s, snapshots every 0.1 s, mu = 0 and 0.4.
# Averaging over the quasi-steady part (20-60 s) in toroidal bins of 2.5 mm x 2.8 mm.
grid:
  fill_height: [0.0055, 0.012, 0.018, 0.024, 0.030, 0.037, 0.044, 0.051, 0.0575]   # m (about 6100 to 63600 mobile particles)
  mu: [0.0, 0.4]                                                                 # 1
scene_defaults:
  geometry:
    R_i: 0.0147
    R_s: 0.085
    R_o: 0.110
    wedge_angle_deg: 90.0
  shear:
    f_o: 0.01
    duration: 60.0
    snapshot_interval: 0.1
    energy_interval: 0.01
    checkpoint_interval: 5.0
  preparation:
    max_time: 3.0
  numerics:
    dt: 5.0e-6
scene_overrides: {}
analysis:
  t_start: 20.0
  t_end: 60.0
  dr: 0.0025
  dz: 0.0028
  method: bins
  kernel_width: 0.0005
threads:
  simulation: 16
  analysis: 2
run_until: report
