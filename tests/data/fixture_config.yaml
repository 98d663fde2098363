# Workflow config of the report fixture (tests/data/make_fixtures.py; tests/data/README.md).
# A real but tiny run: the smoke cell (config/smoke.yaml) with R_i = 0.020 m (room for the band
# inside the slit: with the smoke cell's 0.035 m the surface fits touch the inner wall and are
# not usable), taller and sheared longer, so that the band has a few dozen cells; 3 fill heights
# x 2 mu: enough for every fit of the report (beta, alpha with its CI). Physics is indicative
# only (1 s of shearing, f_o = 0.5 s-1); the tests check the pipeline and the report's logic.
grid:
  fill_height: [0.008, 0.012, 0.016]   # m
  mu: [0.0, 0.4]                       # 1
scene_defaults:
  geometry:
    R_i: 0.020
    R_s: 0.045
    R_o: 0.060
    wedge_angle_deg: 30.0
  shear:
    f_o: 0.5
    duration: 1.0
    snapshot_interval: 0.02
    energy_interval: 0.01
    checkpoint_interval: 0.5
  preparation:
    max_time: 0.3
    dt_factor: 1.0
    # added after the committed fixture was made (report_fixture/config.yaml is the config it was made with):
    # the wedge rule now holds for the settling skin too, and this wedge allows at most 0.72
    skin: 0.7
  numerics:
    dt: 2.0e-5
scene_overrides: {}
analysis:
  t_start: 0.3
  t_end: 1.0
  dr: 0.0025
  dz: 0.0025
  method: bins
  kernel_width: 0.0005
threads:
  simulation: 1
  analysis: 1
run_until: report
