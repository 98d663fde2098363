# ringshear rate knob at the campaign's reference height (snakemake --workflow-profile profiles/rate_reference),
# merged OVER config/reproduction.yaml: the campaign's H = 0.038 m scenes (the same packings, seeds 1-3, mu = 0 and
# 0.4) at the paper's f_o = 0.01 s-1 instead of 0.05 s-1, at the campaign's strain: 20 s of shearing (0.2 turns),
# averaged over 10-20 s (0.1-0.2 turns, 21 snapshots), every interval x5. Every key is documented in
# config/README.md. Write numbers as 1.0e-3, never 1e-3.
# The scene names carry no f_o, so the runs live in their own working directory (the profile's `directory`,
# results/rate_reference/): the campaign's results/ are not touched. Each (f_o = 0.01, f_o = 0.05) pair of one
# seed shares its packing; `python -m ringshear_workflow rate-scenes` measures every claim row's statistic per seed
# and the seed-paired bias, and adds it to the accuracy study's models (reports/accuracy/data/models.json).
# Particles: 14 818 per scene (13 952 mobile), 1.0e6 steps, 1.5e10 particle-steps per scene, 8.9e10 in all.
grid:
  fill_height: [0.038]   # m: the campaign's reference height
  mu: [0.0, 0.4]         # 1
  seeds: [1, 2, 3]       # packing seeds, as the campaign's
scene_defaults:
  shear:
    f_o: 0.01           # s-1: the paper's rate
    duration: 20.0      # s: 0.2 turns, the campaign's strain
    snapshot_interval: 0.5
    energy_interval: 0.1
    checkpoint_interval: 5.0
analysis:
  t_start: 10.0         # s: 0.1 turns, as the campaign's 2 s at 0.05 s-1
  t_end: 20.0
run_until: ensemble
