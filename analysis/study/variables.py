"""The schema table of ``ringshear.accuracy`` files, registered into the one table of simcore.ncio.

Contract: importing this module registers the file kind ``accuracy`` (dims ``point``, ``pair``): per
point the seeds, cost, numerics, and per compared quantity (measure.QUANTITIES) its values per seed,
mean, across-seed SE, seed-paired deviation with its SE, noise and tolerance flags. Long names with
``{key}`` are filled at write time from the settings the study ran with (the file's ``settings``
attribute, compare.DEFAULTS merged with the config's accuracy_cost.compare).
"""
from __future__ import annotations

from simcore.ncio import FileKind, Var, register

from .measure import QUANTITIES

P = ("point",)
PP = ("point", "pair")


def _row(name, units, long_name, dtype="f8", dims=P) -> Var:
    return Var(name, dims, dtype, units, long_name)


def _quantity_rows(q: str) -> list[Var]:
    units, long = QUANTITIES[q].units, QUANTITIES[q].long_name
    return [_row(q + "_per_seed", units, "per pair index (seed): " + long, dims=PP),
            _row(q, units, "mean over the seeds of " + long),
            _row(q + "_sd", units, "sd over the seeds (n - 1 dof) of " + long),
            _row(q + "_se", units, "across-seed standard error sd/sqrt(n) of " + long),
            _row(q + "_run_se", units, "mean within-run standard error of " + long),
            _row(q + "_dev", units, "mean seed-paired deviation from the paired point of " + long),
            _row(q + "_dev_se", units, "standard error across the pairs of the paired deviation, " + q),
            _row(q + "_dev_n", "1", "number of seed pairs with a finite deviation, " + q, "i8"),
            _row(q + "_sigmas", "1", "|deviation| / its paired standard error, " + q),
            _row(q + "_within_noise", "1", "1 if |deviation| <= {noise_sigmas} paired standard errors, " + q, "i1"),
            _row(q + "_tolerance", units, "absolute tolerance of " + q + " (inf: reported only)"),
            _row(q + "_score", "1", "|deviation| / tolerance, " + q)]


ACCURACY = register(FileKind(
    "accuracy", "the accuracy-cost study: per study point its seeds, cost and seed-paired deviations",
    "results/accuracy/accuracy.nc", "analysis.study.collect.collect_study", (
        _row("point", "1", "name of the study point", "U"),
        _row("pair", "1", "index of the seed pair (the point's seeds in order)", "i8", dims=("pair",)),
        _row("knob", "1", "the knob changed at this point ('reference', 'noise', 'rate', 'combination')", "U"),
        _row("value", "1", "value of the knob (units in value_units; the rate axis: f_o)"),
        _row("value_units", "1", "units of value", "U"),
        _row("settings", "1", "knobs applied to the reference, in the point-name tags", "U"),
        _row("paired_with", "1", "the point whose runs of the same seed the deviations are taken from", "U"),
        _row("seeds", "1", "packing seeds of the point's runs", "U"),
        _row("n_seeds", "1", "number of seeds (runs) of the point", "i4"),
        _row("cpu_time", "s", "CPU time to produce one seed of the point alone, median over seeds: packing + "
                              "(share of) shear run + fields + bands, whole jobs (job_cpu_seconds)"),
        *(_row(f"cpu_{s}", "s", f"CPU time of the {s} job (its share), median over seeds")
          for s in ("prepare", "shear", "fields", "bands")),
        _row("cost_ratio", "1", "cpu_time / cpu_time of the reference"),
        _row("wall_time", "s", "wall time of the same jobs (Snakemake benchmark), median over seeds"),
        _row("wall_cost_ratio", "1", "wall_time / wall_time of the reference"),
        _row("particle_steps", "1", "particle-steps of the shear run one seed needs (share for analysis-only points)"),
        _row("n_particles", "1", "particles (mobile + glued) of the run"),
        _row("n_snapshots", "1", "snapshots of the shear run up to the time the point needs, median over seeds"),
        _row("prepare_particle_steps", "1", "particle-steps of the settling (particles x settle time / its dt), "
                                            "median over seeds"),
        _row("shear_overhead_seconds", "s", "wall time of the shear job outside its stepping loop (start-up, "
                                            "kernel loading, files), median over seeds"),
        _row("dt", "s", "time step"),
        _row("dt_over_tc", "1", "dt / t_c,min"),
        _row("R_i", "m", "inner cylinder radius"),
        _row("t_max", "s", "shearing time the point needs"),
        _row("overlap_max", "m", "largest overlap over the snapshots, max over seeds"),
        _row("overlap_rel", "1", "largest overlap / smallest mobile radius, max over seeds"),
        _row("energy_error", "1", "energy-balance error |W - D - dE| / |W| over the run, max over seeds"),
        *(row for q in QUANTITIES for row in _quantity_rows(q)),
        _row("score", "1", "max over quantities with a tolerance of |deviation| / tolerance"),
        _row("max_sigmas", "1", "max over quantities of |deviation| / its paired standard error"),
        _row("within_noise", "1", "1 if every deviation is within {noise_sigmas} paired standard errors", "i1"),
        _row("within_tolerance", "1", "1 if score <= 1", "i1"),
        _row("pareto", "1", "1 if on the Pareto front of (cpu_time, score)", "i1"))))
