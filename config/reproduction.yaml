# ringshear "reproduction" campaign (snakemake --workflow-profile profiles/reproduction): the reduced-scale
# run that resolves the paper's claims, committed in reports/reproduction/ (README "What the reproduction
# shows"). Every key is documented in config/README.md. Write numbers as 1.0e-3, never 1e-3.
# Chosen with the planner of the seed-paired accuracy study (reports/accuracy/):
#   python -m ringshear_workflow plan --tolerance R_c=0.7mm --tolerance mu_eff=5% --seeds 3 --fix k_n \
#       --fill-heights 0.009,0.016,0.023,0.03,0.038,0.043 --mu 0,0.4 -o config/reproduction.yaml
# settings: 30-degree wedge, dt = t_c,min/11, f_o = 0.05 s-1, window from 0.1 turn (t_start 2 s) with
# 20 snapshots to t = 4 s (0.2 turns); bins of 2.5 mm; material (k_n = 100 N/m) held.
# Predicted at the study's scene (H = 12 mm, mu = 0.4), 3 seeds, deviation bound from the study
# reference (the paper's f_o = 0.01 s-1, quarter-ring-like statistics) +- SE:
#   R_c <= 0.069 +- 0.289 mm (tolerance 0.7 mm), mu_eff <= 0.0076 +- 0.0036 (tolerance 5 % = 0.015),
#   W <= 0.20 +- 0.16 mm, nu <= 0.002 +- 0.005, C <= 0.26 +- 0.14 (the rate's C bias)
# Predicted campaign cost (the planner's cost models with every scene's own particle count):
#   36 scenes, 7 650 CPU s, 71 min wall time on 2 cores.
# Why R_c = 0.7 mm and not a looser 1 mm: the friction shift of the surface R_c at H = 30 mm was
# -1.45 mm in the standard profile; resolving it at 3 SE needs an SE of the difference <= 0.48 mm, i.e.
# <= 0.34 mm per mu at 30 mm, where the seed scatter is about twice that at the study's 12 mm. The 0.7 mm
# plan predicts 0.29 mm at 12 mm; the deeper heights (shift about 2-3 mm) carry the significance. The
# 0.5 mm plan (40 snapshots from 1 s) was predicted at 94 min, too close to the 2-hour budget given the
# cost model's +-30 % on this machine.
# What the planner does not know: its error models were measured at H = 12 mm and mu = 0.4 only. The
# transient before the window (0.1 turn) and the rate's effect are assumed to hold at every height and
# for mu = 0; the report states which verdicts depend on that.
# Heights: H/R_s = 0.11-0.51 (configured; the paper's 9 heights run from 5.5 to 57.5 mm). The reference
# ensemble of the tables is H = 0.038 m (nearest the paper's 0.037 m). Heights whose band touches the
# inner region (H/R_s > max_H_over_R_s) are run and left out of the fits.
grid:
  fill_height: [0.009, 0.016, 0.023, 0.03, 0.038, 0.043]   # m
  mu: [0.0, 0.4]                                            # 1
  seeds: [1, 2, 3]                                          # packing seeds
scene_defaults:
  geometry:
    R_i: 0.016          # m: the periodic images need R_i sin(15 deg) > the neighbour cut-off
    R_s: 0.085
    R_o: 0.110
    wedge_angle_deg: 30.0
  shear:
    f_o: 0.05           # s-1
    duration: 4.0       # s
    snapshot_interval: 0.1
    energy_interval: 0.02
    checkpoint_interval: 1.0
  preparation:
    max_time: 1.5       # s: the frictionless packings meet the settling criterion at 0.45-1.11 s; 0.6 s cut most
                        # of them short (the packing files' `settled` record; the report's ensembles table)
    dt_factor: 1.0
    skin: 0.35
  numerics:
    dt: 2.0e-5          # s = t_c,min / 11.4 (the plan: t_c,min / 11 = 2.066e-5 s, rounded down so that
                        # the snapshot and energy intervals are whole numbers of steps; 3 % more CPU)
scene_overrides: {}
analysis:
  t_start: 2.0
  t_end: 4.0
  dr: 0.0025
  dz: 0.0028
  method: bins
  kernel_width: 0.0005
  stress_integration: point
  line_points: 4
  weighting: volume
  bands:
    flat_threshold: 0.1
    sigma_floor: 0.001
  scaling:
    max_H_over_R_s: 0.6
threads:
  simulation: 1
  analysis: 1
run_until: report
