# ringshear default: a reduced-scale reproduction of every figure on a 2-core machine, in minutes.
# Every key is documented in config/README.md. Write numbers as 1.0e-3, never 1e-3.
# Re-chosen with the planner of the seed-paired accuracy study (reports/accuracy/,
# docs/accuracy.md) for the default's goal, R_c within 2 mm and mu_eff within 10 % at <= 0.1 of the study
# reference's cost, with the material and the window start held:
#   python -m ringshear_workflow plan --tolerance R_c=2mm --tolerance mu_eff=10% --max-cost-ratio 0.1 \
#       --fix k_n --fix t_start
# It refuses the cost: the cheapest setting that meets both tolerances costs 0.16 of the reference
# (32 CPU s per seed against 200 s; binding mu_eff) and is this profile's 15-degree wedge, f_o = 0.1 s-1,
# 20-snapshot window from t = 1 s, with dt = t_c,min/10; this profile keeps t_c,min/11, one step inside
# the stability limit, for 10 % more CPU time. f_o = 0.1 s-1 is justified by the study's rate table
# (reports/accuracy/rate.md) for R_c, W, mu_eff and nu (rate-independent within tolerance up to
# 0.1 s-1), not for C, which reads 0.40 +- 0.04 lower than at the paper's 0.01 s-1.
# config/standard.yaml has better statistics (30-degree wedge, 4 s, 60 snapshots: about 25 min on
# 2 cores); config/paper.yaml is the paper's scale.
# What is reduced against the paper, and why:
# - a 15-degree wedge instead of the quarter ring (periodic, so the physics is the same per unit
#   angle; 6x fewer particles); R_i = 0.0314 m instead of 0.0147 m, because the periodic images
#   need R_i sin(7.5 deg) > 1.05 x the neighbour cut-off (the paper calls its small R_i artificial);
# - three fill heights per friction coefficient (enough to fit the 5/2 law) up to 0.03 m;
# - f_o = 0.1 s-1 instead of 0.01 s-1 (the flow is rate-independent in experiment), sheared for
#   2 s (0.2 turns) and averaged over 1-2 s (21 snapshots);
# - dt = 2e-5 s = t_c,min / 11 instead of 5e-6 s (the study: t_c,min/10 is within noise of t_c,min/20).
grid:
  fill_height: [0.012, 0.02, 0.03]   # m
  mu: [0.0, 0.4]                     # 1 (the paper's mu = 0 is run exactly frictionless)
  seeds: [1, 2, 3]                   # packing seeds: every (H, mu) is an ensemble of 3 runs
scene_defaults:
  geometry:
    R_i: 0.0314
    R_s: 0.085
    R_o: 0.110
    wedge_angle_deg: 15.0
  shear:
    f_o: 0.1
    duration: 2.0
    snapshot_interval: 0.05
    energy_interval: 0.01
    checkpoint_interval: 0.5
  preparation:
    max_time: 1.5      # s: the frictionless packings meet the settling criterion at 0.45-0.92 s (5 of 5 seeds at
                       # H = 30 mm, benchmarks/bench_prepare.py --max-time 2.0); 0.6 s cut most of them short
    dt_factor: 1.0     # the settling step: 43 % of the step at which its 10x damped contacts grow (simcore.stability)
    skin: 0.35         # the wedge's periodic images allow at most 0.366 (R_i sin(7.5 deg) = 4.1 mm)
  numerics:
    dt: 2.0e-5
scene_overrides: {}
analysis:
  t_start: 1.0
  t_end: 2.0
  dr: 0.0025
  dz: 0.0028
  method: bins
  kernel_width: 0.0005
threads:
  simulation: 1
  analysis: 1
run_until: report
