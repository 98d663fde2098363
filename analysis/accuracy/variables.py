"""The schema table of ``ringshear.accuracy`` files, registered into the one table of simcore.ncio.

Contract: importing this module registers the file kind ``accuracy`` (dim ``point``): per point the
cost, the numerics, and per compared quantity (measure.QUANTITIES) its value, deviation from the
reference, the deviation's standard error and noise / tolerance / goal flags. Long names with
``{key}`` are filled at write time from the settings the study ran with (the file's ``settings``
attribute, compare.DEFAULTS merged with the config's accuracy_cost.compare).
"""
from __future__ import annotations

from simcore.ncio import FileKind, Var, register

from .measure import QUANTITIES

P = ("point",)


def _row(name, units, long_name, dtype="f8") -> Var:
    return Var(name, P, dtype, units, long_name)


def _quantity_rows(q: str) -> list[Var]:
    units, long = QUANTITIES[q].units, QUANTITIES[q].long_name
    return [_row(q, units, long), _row(q + "_se", units, "standard error of " + long),
            _row(q + "_dev", units, "deviation from the reference of " + long),
            _row(q + "_dev_se", units, "standard error of the deviation (quadrature with the reference)"),
            _row(q + "_sigmas", "1", "|deviation| / its standard error, " + q),
            _row(q + "_within_noise", "1", "1 if |deviation| <= {noise_sigmas} standard errors, " + q, "i1"),
            _row(q + "_score", "1", "|deviation| / tolerance, " + q)]


ACCURACY = register(FileKind(
    "accuracy", "the accuracy-cost study: per study point its cost and its deviations from the reference",
    "results/accuracy/accuracy.nc", "analysis.accuracy.collect_study", (
        _row("point", "1", "name of the study point", "U"),
        _row("knob", "1", "the knob changed at this point ('reference' for the reference)", "U"),
        _row("value", "1", "value of the knob (units in value_units)"),
        _row("value_units", "1", "units of value", "U"),
        _row("settings", "1", "knobs of a combination, in the point-name tags ('' for one-knob points)", "U"),
        _row("wall_time", "s", "wall time to produce the point alone: packing + (share of) shear run + fields "
                               "+ bands"),
        _row("cost_ratio", "1", "wall_time / wall_time of the reference"),
        _row("cpu_time", "s", "CPU time to produce the point alone (benchmark cpu_time, same parts as "
                              "wall_time)"),
        _row("cpu_cost_ratio", "1", "cpu_time / cpu_time of the reference (less sensitive to other load)"),
        _row("particle_steps", "1", "particle-steps of the shear run the point needs (share of the reference's "
                                    "for analysis-only points)"),
        _row("dt", "s", "time step"),
        _row("dt_over_tc", "1", "dt / t_c,min"),
        _row("R_i", "m", "inner cylinder radius"),
        _row("t_max", "s", "shearing time the point needs"),
        _row("overlap_max", "m", "largest overlap over the snapshots"),
        _row("overlap_rel", "1", "largest overlap / smallest mobile radius"),
        _row("energy_error", "1", "energy-balance error |W - D - dE| / |W| over the run (wall work W, "
                                  "dissipation D)"),
        *(row for q in QUANTITIES for row in _quantity_rows(q)),
        _row("score", "1", "max over quantities of |deviation| / tolerance"),
        _row("max_sigmas", "1", "max over quantities of |deviation| / its standard error"),
        _row("within_noise", "1", "1 if every deviation is within {noise_sigmas} standard errors", "i1"),
        _row("within_tolerance", "1", "1 if score <= 1", "i1"),
        _row("pareto", "1", "1 if on the Pareto front of (wall_time, score)", "i1"),
        _row("goal_R_c_ratio", "1", "|R_c deviation| / {goal_R_c:g} m (goal of the default profile)"),
        _row("goal_tau_over_p_ratio", "1", "|tau_over_p deviation| / ({goal_tau_over_p:g} x the reference's)"),
        _row("goal_cost_ratio", "1", "cost_ratio / {goal_cost_ratio:g}"),
        _row("goal_met", "1", "1 if every goal ratio is <= 1", "i1"),
        _row("goal_met_1se", "1", "1 if the goal is met also with one standard error added to the R_c and "
                                  "tau_over_p deviations", "i1"))))
