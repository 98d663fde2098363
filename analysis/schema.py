"""Schema tables of the analysis files fields, bands and scaling: rows of the one table of simcore.ncio.

Contract: the one schema table of ringshear's NetCDF files is ``simcore.ncio.FILE_KINDS`` (one
:class:`~simcore.ncio.FileKind` per stage, rows :class:`~simcore.ncio.Var`: name, dims, dtype,
units, long_name). simcore registers the engine's kinds (packing, shear); this module registers
every analysis kind on import: ``fields``, ``bands``, ``scaling``, ``ensemble`` and ``accuracy``, so that
whatever a process imported, every kind is checked the same (``analysis.files`` imports this module, and
so does every writer). A change of any kind's rows reruns the analysis stages (their code hash holds this
module): the price of one table that cannot be half-registered.

``annotate(ds, stage)`` sets ``units`` and ``long_name`` of every variable of ``ds`` from its kind's
table and raises for a name without a row; ``write_dataset_atomic`` does it again at write time.

To add a file kind (say ``ensemble``): in the module that writes it, build its rows and call
``register(FileKind("ensemble", title, path, writer, rows))`` at import (``with_se`` adds the
``_se`` rows), write with ``write_dataset_atomic(ds, path, provenance_attrs("ensemble", ...))``,
add the module to ``docs/make_outputs.py``'s ``MODULES`` and regenerate docs/outputs.md.
"""
from __future__ import annotations

from simcore.ncio import FileKind, Var, annotate, register, standard_error_of


__all__ = ["annotate", "with_se", "FIELDS", "BANDS", "SCALING", "BAND_PARAMS", "STRAIN_RATE_DEFINITION",
           "MASK_ATTRS", "MASK_FEW_PARTICLES", "MASK_P_NONPOSITIVE", "MASK_ZERO_STRAIN_RATE",
           "MASK_P_FULL_NONPOSITIVE"]

#: the cylindrical components of a symmetric tensor (stresses, fabric) and of a general one (the full stress
#: moment), in the order the fields store them (analysis.cg's conversions write them so)
SYM6_NAMES = ("rr", "phiphi", "zz", "rphi", "rz", "zphi")
TENS9_NAMES = ("rr", "rphi", "rz", "phir", "phiphi", "phiz", "zr", "zphi", "zz")

STRAIN_RATE_DEFINITION = ("tensor norm, eq. (3): gamma_dot = 0.5*sqrt((dv_phi/dr - v_phi/r)^2 + (dv_phi/dz)^2) "
                          "= (r/2)|grad omega|; the engineering shear rate is 2*gamma_dot")


def with_se(*rows: Var) -> list[Var]:
    """Each row followed by the row of its standard error ``<name>_se``."""
    return [r for row in rows for r in (row, standard_error_of(row))]


# ----------------------------------------------------------------------------- fields

RZ = ("r", "z")


def _field(name, units, long_name, needs="", dims=RZ) -> Var:
    return Var(name, dims, "f8", units, long_name, needs)


_FIELD_ROWS = [
    ("n_particles", "1", "mean number of mobile particles per cell and snapshot (sum of kernel weights)"),
    ("rho", "kg m-3", "mass density of mobile particles"),
    ("nu", "1", "volume fraction nu = sum_p w_p V_p / V, w_p the kernel weight (bins: see global attribute "
                "weighting)"),
    ("C", "1", "coordination number, contacts with other particles (mobile or glued) per mobile particle"),
    ("C_walls", "1", "coordination number including contacts with the smooth walls"),
    ("trF", "1", "trace of the fabric tensor F = (1/V) sum_p V_p sum_c n (x) n"),
    ("g2", "1", "g2 = trF / (nu C), C from particle contacts only"),
    ("g2_walls", "1", "g2 = trF / (nu C_walls), C including wall contacts"),
    ("v_r", "m s-1", "mass-weighted mean radial velocity"),
    ("v_phi", "m s-1", "mass-weighted mean azimuthal velocity"),
    ("v_z", "m s-1", "mass-weighted mean vertical velocity"),
    ("omega", "rad s-1", "angular velocity, mass-weighted mean of v_phi/r over particles"),
    ("spin_r", "rad s-1", "number-weighted mean particle spin, radial component", "rotation"),
    ("spin_phi", "rad s-1", "number-weighted mean particle spin, azimuthal component", "rotation"),
    ("spin_z", "rad s-1", "number-weighted mean particle spin, vertical component", "rotation"),
    ("gamma_dot", "s-1", "strain rate, " + STRAIN_RATE_DEFINITION),
    ("d1", "s-1", "d1 = 0.5 (dv_phi/dr - v_phi/r) = (r/2) domega/dr"),
    ("d2", "s-1", "d2 = 0.5 dv_phi/dz = (r/2) domega/dz"),
    ("theta", "rad", "shear-plane normal angle theta = arccos(d1/gamma_dot), normal (cos theta, 0, sin theta)"),
    ("p", "Pa", "pressure tr(sigma)/3 from normal contact forces (paper), compressive positive"),
    ("tau", "Pa", "shear stress |tau| = sqrt(sigma_rphi^2 + sigma_zphi^2), eq. (5), normal forces"),
    ("tau_over_p", "1", "shear stress intensity |tau|/p, normal forces"),
    ("I", "1", "inertial number I = gamma_dot d0 sqrt(rho_s/p), eq. (6), normal forces"),
    ("viscosity", "Pa s", "shear 'viscosity' |tau|/gamma_dot, normal forces"),
    ("p_full", "Pa", "pressure tr(sigma)/3 from normal + tangential forces", "friction"),
    ("tau_full", "Pa", "shear stress |tau| from the symmetric part of the full stress", "friction"),
    ("tau_over_p_full", "1", "shear stress intensity |tau|/p, full stress", "friction"),
    ("I_full", "1", "inertial number with the full-stress pressure", "friction"),
    ("viscosity_full", "Pa s", "shear 'viscosity' |tau|/gamma_dot, full stress", "friction"),
]
_field_vars = [_field(*row) for row in _FIELD_ROWS]
_field_vars += [_field(f"F_{c}", "1", f"fabric tensor, cylindrical component {c}") for c in SYM6_NAMES]
_field_vars += [_field(f"sigma_{c}", "Pa", f"contact stress from normal forces (eq. 4, paper), component {c}, "
                       "compressive positive; point or line (branch-vector) integration, see global attribute "
                       "stress_integration") for c in SYM6_NAMES]
_field_vars += [_field(f"sigma_kin_{c}", "Pa", f"kinetic stress sum m v'v' / V, component {c}") for c in SYM6_NAMES]
_field_vars += [_field(f"sigma_full_{c}", "Pa", f"contact stress from normal + tangential forces, f_a l_b "
                       f"component {c}, compressive positive; always the point approximation (tangential "
                       "springs are not in the positions)", "friction") for c in TENS9_NAMES]
_field_vars += [
    _field("surface_height", "m", "free-surface height: where nu falls to half its bulk value (see attrs)",
           dims=("r",)),
    _field("v_phi_surface", "m s-1", "v_phi in the top-most cell with nu >= half the bulk value", dims=("r",)),
    _field("omega_surface", "rad s-1", "omega in the top-most cell with nu >= half the bulk value", dims=("r",)),
]

#: the time-resolved surface (analysis.fields, analysis.convergence): per sub-window of the averaging window and
#: of the same length before it
_WINDOW = ("window",)


def _sub_window_profile(name: str, units: str, what: str) -> list[Var]:
    """The row of a per-sub-window surface profile (window, r) and of its delete-one jackknife SE."""
    long_name = f"per sub-window: {what} in the top-most cell with nu >= half the bulk value of the sub-window"
    return [Var(name, _WINDOW + ("r",), "f8", units, long_name),
            Var(name + "_se", _WINDOW + ("r",), "f8", units, "standard error (delete-one jackknife over the "
                "snapshots of the sub-window) of " + long_name)]


_SUB_WINDOW_ROWS = [
    Var("window_t0", _WINDOW, "f8", "s", "start of the sub-window (shear time); the averaging window split into "
        "equal sub-windows, tiled back towards t = 0 (see attribute sub_window_definition)"),
    Var("window_t1", _WINDOW, "f8", "s", "end of the sub-window (shear time)"),
    Var("window_time", _WINDOW, "f8", "s", "mean time of the snapshots of the sub-window"),
    Var("window_snapshots", _WINDOW, "i4", "1", "number of snapshots in the sub-window"),
    Var("window_in_average", _WINDOW, "i1", "1", "1 if the sub-window lies inside the averaging window "
        "[t_start, t_end], 0 if before it"),
    *_sub_window_profile("v_phi_surface_t", "m s-1", "v_phi"),
    *_sub_window_profile("omega_surface_t", "rad s-1", "omega"),
]

FIELDS = register(FileKind(
    "fields", "coarse-grained continuum fields on the (r, z) grid, averaged over the window; each field "
    "with its block-jackknife standard error", "results/{scene}/fields.nc", "analysis.fields.compute_fields",
    (Var("r", ("r",), "f8", "m", "radial distance from the cell axis (cell centre)"),
     Var("z", ("z",), "f8", "m", "height above the bottom (cell centre)"),
     _field("volume", "m3", "volume of the toroidal cell inside the wedge, Theta (r_hi^2 - r_lo^2)/2 dz"),
     *with_se(*_field_vars),
     Var("mask", RZ, "i1", "1", "bit flags of undefined values (see flag_masks / flag_meanings)"),
     *_SUB_WINDOW_ROWS)))

MASK_FEW_PARTICLES, MASK_P_NONPOSITIVE, MASK_ZERO_STRAIN_RATE, MASK_P_FULL_NONPOSITIVE = 1, 2, 4, 8
MASK_ATTRS = {
    "flag_masks": [MASK_FEW_PARTICLES, MASK_P_NONPOSITIVE, MASK_ZERO_STRAIN_RATE, MASK_P_FULL_NONPOSITIVE],
    "flag_meanings": "few_particles_all_but_n_rho_nu_NaN p_nonpositive_tau_over_p_I_NaN "
                     "zero_strain_rate_theta_viscosity_NaN p_full_nonpositive_full_ratios_NaN",
}

# ----------------------------------------------------------------------------- bands

BAND_PARAMS = ("A", "B", "R_c", "W")
_BAND_ROWS = [   # name, dtype, units, long_name; per height (dim z) and once at the free surface (surface_)
    ("A", "f8", "1", "offset A of v_phi/(r Omega_o) = A + B erf((r - R_c)/W), eq. (2)"),
    ("B", "f8", "1", "amplitude B of eq. (2)"),
    ("R_c", "f8", "m", "shear-band centre R_c of eq. (2)"),
    ("W", "f8", "m", "shear-band width W of eq. (2)"),
    ("chi2_red", "f8", "1", "reduced chi-square of the weighted fit"),
    ("n_points", "i4", "1", "number of finite radial points used in the fit"),
    ("converged", "i1", "1", "1 if the least-squares fit converged with a finite covariance"),
    ("usable", "i1", "1", "1 if converged and not rejected (band inside the cell, not flat, not at a bound)"),
    ("reason", "U", "1", "why the fit failed or was rejected; empty if usable"),
]
SURFACE_PHRASE = "at the free surface: "


def _band_vars(prefix: str, dims: tuple) -> list[Var]:
    phrase = SURFACE_PHRASE if prefix else ""
    rows = [Var(prefix + n, dims, "i8" if (prefix and t == "i4") else t, u, phrase + long)
            for n, t, u, long in _BAND_ROWS]
    params = {prefix + p for p in BAND_PARAMS}
    return [r for r in rows if r.name in params] + [standard_error_of(r) for r in rows if r.name in params] + \
        [r for r in rows if r.name not in params]


#: the surface fit per sub-window (dim window, analysis.convergence) and the stationarity test over them
_BAND_WINDOW_ROWS = [
    *(Var(f"surface_{p}_t{se}", _WINDOW, "f8", units, SURFACE_PHRASE + "per sub-window, "
          + ("fit standard error of the " if se else "") + long)
      for p, units, long in (("A", "1", "offset A of eq. (2)"), ("B", "1", "amplitude B of eq. (2)"),
                             ("R_c", "m", "shear-band centre R_c of eq. (2)"),
                             ("W", "m", "shear-band width W of eq. (2)"))
      for se in ("", "_se")),
    Var("surface_usable_t", _WINDOW, "i1", "1", SURFACE_PHRASE + "per sub-window, 1 if the erf fit converged and "
        "was not rejected"),
    Var("surface_reason_t", _WINDOW, "U", "1", SURFACE_PHRASE + "per sub-window, why the erf fit failed or was "
        "rejected; empty if usable"),
    *(row for row in _SUB_WINDOW_ROWS if row.name.startswith("window_")),
    Var("surface_R_c_drift", (), "f8", "m", SURFACE_PHRASE + "drift of R_c over the averaging window: slope of R_c "
        "on time over the usable sub-windows inside it x (t_end - t_start) (see attribute stationarity_definition)"),
    Var("surface_R_c_drift_se", (), "f8", "m", "standard error of surface_R_c_drift: the slope's from the weighted "
        "fit, times the Birge ratio sqrt(chi2_red) where chi2_red > 1"),
    Var("surface_W_drift", (), "f8", "m", SURFACE_PHRASE + "drift of W over the averaging window, as "
        "surface_R_c_drift"),
    Var("surface_W_drift_se", (), "f8", "m", "standard error of surface_W_drift, as surface_R_c_drift_se"),
    Var("stationary", (), "i1", "1", SURFACE_PHRASE + "1 if |drift| <= t SE (Student t, n - 2 dof, 95 %) for "
        "both R_c and W, 0 if not, -1 if "
        "untested (fewer than 3 usable sub-windows inside the averaging window)"),
    Var("stationarity_reason", (), "U", "1", "why the band is not stationary or untested; empty if stationary"),
]

BANDS = register(FileKind(
    "bands", "erf fits of eq. (2) to v_phi/(r Omega_o) per height z and at the free surface",
    "results/{scene}/bands.nc", "analysis.bands.compute_bands",
    (Var("z", ("z",), "f8", "m", "height above the bottom (field cell centre)"),
     *_band_vars("", ("z",)), *_band_vars("surface_", ()),
     Var("surface_height_median", (), "f8", "m", SURFACE_PHRASE + "median over r of the free-surface height of "
         "the fields"),
     *_BAND_WINDOW_ROWS)))

# ----------------------------------------------------------------------------- scaling


def _h(name, units, long_name, dtype="f8") -> Var:
    return Var(name, ("H",), dtype, units, long_name)


def _s(name, units, long_name, dtype="f8") -> Var:
    return Var(name, (), dtype, units, long_name)


SCALING = register(FileKind(
    "scaling", "surface R_c(H) and W(H) of one mu across fill heights, and the power-law fits",
    "results/scaling/{group}.nc", "analysis.scaling.compute_scaling",
    (_h("H", "m", "measured fill height, mean over seeds of the median free-surface height"),
     _h("R_c", "m", "surface shear-band centre, mean over seeds"),
     _h("R_c_se", "m", "across-seed SE sd/sqrt(n) of the surface R_c (within-run SE where one seed); the fits use "
        "R_c_err"),
     _h("W", "m", "surface shear-band width, mean over seeds"),
     _h("W_se", "m", "across-seed SE sd/sqrt(n) of the surface W (within-run SE where one seed); the fits use "
        "W_err"),
     _h("shift", "1", "(R_s - R_c)/R_s"),
     _h("shift_law", "1", "experimental law (H/R_s)^(5/2)"),
     _h("relative_deviation", "1", "((R_s - R_c) - R_s (H/R_s)^(5/2)) / (R_s (H/R_s)^(5/2))"),
     _h("H_over_R_s", "1", "fill height over split radius"),
     _h("surface_usable", "1", "1 if the surface erf fit of this height was usable", "i1"),
     _h("used", "1", "1 if the height enters the fits", "i1"),
     _h("reason", "1", "why the height was excluded; empty if used", "U"),
     *with_se(_s("beta", "1", "exponent beta of (R_s - R_c)/R_s = (H/R_s)^beta with the prefactor fixed at 1; "
                 "experiment 5/2")),
     _s("beta_ci_low", "1", "lower end of the 95 % confidence interval of beta (± 1.96 SE)"),
     _s("beta_ci_high", "1", "upper end of the 95 % confidence interval of beta"),
     *with_se(_s("beta_free", "1", "exponent of a x^beta with a free prefactor a: beta of (R_s - R_c)/R_s = "
                 "a (H/R_s)^beta (n >= 3)")),
     _s("beta_free_ci_low", "1", "lower end of the 95 % confidence interval of the exponent of a x^beta with a free "
        "prefactor a (± 1.96 SE)"),
     _s("beta_free_ci_high", "1", "upper end of the 95 % confidence interval of the exponent of a x^beta with a "
        "free prefactor a"),
     *with_se(_s("prefactor_free", "1", "prefactor a of a x^beta with a free exponent beta, x = H/R_s, fitted to "
                 "(R_s - R_c)/R_s (n >= 3)")),
     *with_se(_s("alpha", "1", "exponent alpha of W = c H^alpha")),
     _s("alpha_ci_low", "1", "lower end of the 95 % confidence interval of alpha (± 1.96 SE)"),
     _s("alpha_ci_high", "1", "upper end of the 95 % confidence interval of alpha"),
     _s("W_prefactor", "m", "W at H = 1 m of the power law W = c H^alpha"),
     _s("agreement", "1", "1 - mean |relative_deviation| over the used heights whose expected shift exceeds 2 "
        "R_c_err (see attrs)"),
     _s("n_used", "1", "number of heights used in the fits", "i4"),
     _s("fit_ok", "1", "1 if at least 2 heights were usable and the fits were done", "i1"),
     _s("fit_reason", "1", "why the fits were not done or are incomplete; empty if complete", "U"),
     # from the seed ensembles (analysis.scaling): H is the measured fill height
     _h("H_se", "m", "error of the measured H: across-seed SE (within-run SE where one seed)"),
     _h("H_nominal", "m", "configured fill height filling.fill_height (the fits use the measured H)"),
     _h("n_seeds", "1", "seeds with a usable surface fit at this height", "i4"),
     _h("errors_across_seeds", "1", "1 if this height's errors are across-seed SEs (n >= 2), 0 if within-run", "i1"),
     _h("R_c_sd", "m", "standard deviation over seeds of the surface R_c"),
     _h("R_c_run_se", "m", "mean over seeds of the within-run SE of the surface R_c"),
     _h("W_sd", "m", "standard deviation over seeds of the surface W"),
     _h("shift_se", "1", "error of (R_s - R_c)/R_s used by the fits and the agreements, R_c_err/R_s"),
     _h("agreement_resolved", "1", "1 if the expected shift R_s (H/R_s)^(5/2) exceeds 2 R_c_err: in the agreement",
        "i1"),
     _s("beta_chi2_red", "1", "reduced chi-square of the fit of beta (effective variance)"),
     *with_se(_s("prefactor", "1", "prefactor a of (R_s - R_c)/R_s = a (H/R_s)^(5/2), exponent fixed; a = 1 is "
                 "the law")),
     _s("prefactor_ci_low", "1", "lower end of the 95 % confidence interval of the prefactor a"),
     _s("prefactor_ci_high", "1", "upper end of the 95 % confidence interval of the prefactor a"),
     _s("prefactor_chi2_red", "1", "reduced chi-square of the prefactor fit (effective variance)"),
     _s("alpha_chi2_red", "1", "reduced chi-square of the fit of alpha (effective variance)"),
     _s("n_agreement", "1", "heights in the agreement (expected shift > 2 R_c_err)", "i4"),
     _s("agreement_all_heights", "1", "1 - mean over every used height of |relative_deviation| (unrestricted)"),
     # the error model (attribute error_model): error = max(across-seed SE, mean within-run SE) per height
     _h("R_c_err", "m", "error of the surface R_c used by every fit: max(across-seed SE, mean within-run SE); "
        "within-run SE where one seed"),
     _h("W_err", "m", "error of the surface W used by every fit: max(across-seed SE, mean within-run SE); "
        "within-run SE where one seed"),
     _h("error_floor_used", "1", "1 if the mean within-run SE of R_c exceeds its across-seed SE, so that R_c_err is "
        "the within-run SE (0 where one seed)", "i1"),
     # leverage: each height's share of a fit's information
     _h("prefactor_weight", "1", "share of the prefactor fit's information, w_i u_i^2 / sum over used heights, "
        "u = (H/R_s)^(5/2), w = 1/effective variance; 0 where unused"),
     _h("beta_weight", "1", "share of the information of the fit of beta (prefactor 1), w_i g_i^2 / sum over used "
        "heights, g = x^beta ln x, x = H/R_s; 0 where unused"),
     _s("prefactor_weight_max", "1", "largest prefactor_weight over the used heights"),
     _s("beta_weight_max", "1", "largest beta_weight over the used heights"),
     # the law with a free offset: (R_s - R_c)/R_s = delta + a (H/R_s)^(5/2)
     *with_se(_s("prefactor_offset_fit", "1", "prefactor a of (R_s - R_c)/R_s = delta + a (H/R_s)^(5/2), free "
                 "offset delta, exponent fixed (n >= 3)")),
     _s("prefactor_offset_fit_ci_low", "1", "lower end of the 95 % confidence interval of prefactor_offset_fit "
        "(± 1.96 SE)"),
     _s("prefactor_offset_fit_ci_high", "1", "upper end of the 95 % confidence interval of prefactor_offset_fit"),
     *with_se(_s("offset", "1", "offset delta of (R_s - R_c)/R_s = delta + a (H/R_s)^(5/2): the shift of the band "
                 "at H -> 0 over R_s")),
     _s("offset_chi2_red", "1", "reduced chi-square of the free-offset fit (effective variance)"),
     # agreement (b) per height and above the radial resolution of the fields
     _h("agreement_term", "1", "the paper's term |(R_s - R_c) - R_s (H/R_s)^(5/2)| / (R_s (H/R_s)^(5/2))"),
     _h("above_bin", "1", "1 if the expected shift R_s (H/R_s)^(5/2) exceeds one radial bin of the fields (attribute "
        "bin_width)", "i1"),
     *with_se(_s("agreement_above_bin", "1", "1 - mean agreement_term over the used heights above one radial bin "
                 "(SE by the delta method, see attrs)")),
     _s("n_agreement_above_bin", "1", "used heights whose expected shift exceeds one radial bin", "i4"))))


# ----------------------------------------------------------------------------- ensemble

#: per-seed quantities: name -> (units, long_name)
ENSEMBLE_SCALARS: dict[str, tuple[str, str]] = {
    "surface_R_c": ("m", "surface shear-band centre R_c of eq. (2)"),
    "surface_W": ("m", "surface shear-band width W of eq. (2)"),
    "surface_A": ("1", "surface offset A of eq. (2)"),
    "surface_B": ("1", "surface amplitude B of eq. (2)"),
    "A_median_z": ("1", "median over the usable heights of A of eq. (2)"),
    "B_median_z": ("1", "median over the usable heights of B of eq. (2)"),
    "H_measured": ("m", "measured fill height, median over r of the free-surface height"),
    "nu_min": ("1", "lowest volume fraction nu of the cells of the paper's window (Fig. 2)"),
    "nu_max": ("1", "highest volume fraction nu of the cells of the paper's window"),
    "C_min": ("1", "lowest coordination number C of the cells of the paper's window"),
    "C_max": ("1", "highest coordination number C of the cells of the paper's window"),
    "g2": ("1", "g2 of trF = g2 nu C, least squares through the origin over the window cells"),
    "window_cells": ("1", "cells of the paper's window with finite nu, C and trF"),
    "tau_over_p": ("1", "mean |tau|/p over the band cells (interior cells with gamma_dot > 0.02 s-1 x f_o/0.01 "
                        "s-1)"),
    "psi_deg": ("degree", "Mohr-Coulomb angle arcsin(|tau|/p) of the band"),
    "mu_eff": ("1", "mu_eff of |tau| = mu_eff p, least squares through the origin over the band cells (Fig. 4)"),
    "band_cells": ("1", "band cells (interior, gamma_dot above the threshold, p > 0)"),
    "gamma_dot_c": ("s-1", "onset gamma_dot_c of the |tau|/p plateau, in the run's units"),
    "gamma_dot_c_paper": ("s-1", "onset of the |tau|/p plateau divided by f_o/0.01 s-1 (the paper's units)"),
    "ln_gamma_dot_c_paper": ("1", "natural logarithm of gamma_dot_c_paper in s-1"),
    "gamma_dot_c_bound": ("1", "1 if gamma_dot_c is an upper bound (the plateau reaches the slowest class)"),
    "plateau_tau_over_p": ("1", "plateau |tau|/p, median over the cells with gamma_dot >= 0.08 s-1 (scaled)"),
    "viscosity_exponent": ("1", "slope of ln(|tau|/gamma_dot) against ln I alone over the band cells (Fig. 6)"),
    "viscosity_p_exponent": ("1", "slope of ln(|tau|/gamma_dot) against ln p alone over the band cells"),
    "viscosity_I_exponent_joint": ("1", "exponent of I at fixed p: joint fit of ln(|tau|/gamma_dot) on ln I and "
                                        "ln p over the band cells"),
    "viscosity_p_exponent_joint": ("1", "exponent of p at fixed I of the same joint fit"),
    "viscosity_corr_logI_logp": ("1", "correlation of ln I and ln p over the band cells"),
    "viscosity_cells": ("1", "band cells of the joint viscosity fit"),
    "n_mobile": ("1", "mobile particles of the run"),
    "packing_settled": ("1", "1 if the run's packing met its settling criterion (kinetic energy below "
                             "preparation.ke_ratio x elastic energy) before preparation.max_time, 0 if not"),
    # the paper's further claims, per run (definitions: analysis.claim_measures.MEASURE_DEFINITIONS)
    "tau_over_p_unmasked": ("1", "mean |tau|/p over every cell with gamma_dot above the band threshold, surface "
                                 "layer and wall cells included (the band without the interior mask)"),
    "band_cells_unmasked": ("1", "cells of tau_over_p_unmasked (gamma_dot above the threshold, p > 0)"),
    "gamma_dot_c_paper_dev10": ("s-1", "onset of the |tau|/p plateau, criterion 10 %, in the paper's units"),
    "gamma_dot_c_paper_dev20": ("s-1", "onset of the |tau|/p plateau, criterion 20 %, in the paper's units"),
    "gamma_dot_c_paper_dev30": ("s-1", "onset of the |tau|/p plateau, criterion 30 %, in the paper's units"),
    "viscosity_column_slope": ("1", "median over r columns of the slope of ln(|tau|/gamma_dot) against ln I over "
                                    "each column's band cells (Fig. 6 lines)"),
    "viscosity_columns": ("1", "r columns with a slope in viscosity_column_slope"),
    "tilt_band_deg": ("degree", "median over the band cells of the shear-plane normal angle theta"),
    "tilt_centre_deg": ("degree", "median over the interior usable heights of theta at the band centre r = R_c(z)"),
    "tilt_from_Rc_deg": ("degree", "median over the same heights of the normal angle of the line r = R_c(z), "
                                   "arctan(-dR_c/dz) in theta's convention"),
    "tilt_centre_minus_Rc_deg": ("degree", "median over the same heights of theta at R_c(z) minus the angle from "
                                           "dR_c/dz"),
    "spin_gamma_angle_deg": ("degree", "median over the band cells of the angle between the lines of the spin "
                                       "(spin_r, spin_z) and of the shear-plane normal (cos theta, sin theta)"),
    "spin_gamma_angle_rel_deg": ("degree", "the same with the rigid rotation removed, spin (spin_r, spin_z - omega)"),
    "nu_dz_slope": ("m-1", "least-squares slope of nu against z over the window cells"),
    "C_dz_slope": ("m-1", "least-squares slope of C against z over the window cells"),
    "trF_dz_slope": ("m-1", "least-squares slope of trF against z over the window cells"),
    "nu_band_contrast": ("1", "mean nu over the window cells in the band minus that over the others"),
    "C_band_contrast": ("1", "mean C over the window cells in the band minus that over the others"),
    "trF_band_contrast": ("1", "mean trF over the window cells in the band minus that over the others"),
    "nu_window_mean": ("1", "mean nu over the window cells"),
    "C_window_mean": ("1", "mean C over the window cells"),
    "trF_window_mean": ("1", "mean trF over the window cells"),
    "stress_strain_angle_deg": ("degree", "median over the band cells of the angle between the lines of "
                                          "(sigma_rphi, sigma_zphi) and (d1, d2)"),
    "stress_strain_angle_rate_spearman": ("1", "Spearman rank correlation over the band cells of that angle with "
                                               "gamma_dot"),
    "p_trF_spearman": ("1", "Spearman rank correlation of p with trF over the window cells"),
    "p_dz_slope": ("Pa m-1", "least-squares slope of p against z over the window cells"),
    "tau_over_p_p_spearman": ("1", "Spearman rank correlation of |tau|/p with p over the band cells"),
    "tau_over_p_I_spearman": ("1", "Spearman rank correlation of |tau|/p with I over the band cells"),
    "tau_over_p_peak_p": ("Pa", "centre of the log-spaced p bin of the band cells with the largest median |tau|/p"),
    "tau_over_p_p_variation": ("1", "(max - min)/mean of the median |tau|/p of the band's p bins"),
    "shift_fraction_half_height": ("1", "(R_s - R_c(H/2)) / (R_s - R_c at the surface): the part of the band's "
                                        "inward shift reached at half the fill height"),
    "surface_dip": ("m", "mean free-surface height within W of the surface R_c minus that over the other r away "
                         "from the walls"),
    "surface_R_c_drift": ("m", "drift of the surface R_c over the averaging window (from the bands file)"),
    "surface_W_drift": ("m", "drift of the surface W over the averaging window (from the bands file)"),
    "stationary": ("1", "1 if the bands file flags the run as stationary, 0 if not, -1 if it could not be tested"),
}
#: per-height profiles of the erf fits, dim z
ENSEMBLE_PROFILES: dict[str, tuple[str, str]] = {
    "R_c_z": ("m", "shear-band centre R_c(z) of eq. (2) at height z"),
    "W_z": ("m", "shear-band width W(z) of eq. (2) at height z"),
    "A_z": ("1", "offset A(z) of eq. (2) at height z"),
    "B_z": ("1", "amplitude B(z) of eq. (2) at height z"),
}
#: fields averaged cell by cell over the seeds (those Figs. 2-6 and the bands view read)
ENSEMBLE_FIELDS = ("n_particles", "nu", "C", "trF", "g2", "v_phi", "omega", "gamma_dot", "p", "tau", "tau_over_p",
                   "I", "viscosity", "surface_height", "v_phi_surface", "d1", "d2", "theta", "spin_r", "spin_z",
                   "sigma_rphi", "sigma_zphi")
#: suffix -> (units of the row: '{}' the quantity's, long_name template)
STAT_SUFFIXES = {
    "_per_seed": ("{}", "per seed: {}"),
    "_per_seed_se": ("{}", "within-run standard error per seed of {}"),
    "_mean": ("{}", "mean over the seeds with a valid value of {}"),
    "_sd": ("{}", "standard deviation over seeds (n - 1 dof) of {}"),
    "_se": ("{}", "standard error across seeds, sd/sqrt(n), NaN for n < 2, of {}"),
    "_n": ("1", "number of seeds with a valid value of {}"),
    "_run_se": ("{}", "mean over the seeds of the within-run standard error of {}"),
}


def _ensemble_rows() -> list[Var]:
    rows = [Var("seed", ("seed",), "i4", "1", "packing seed filling.seed of the run"),
            Var("z", ("z",), "f8", "m", "height above the bottom (field cell centre)"),
            Var("r", ("r",), "f8", "m", "radial distance from the cell axis (cell centre)"),
            Var("n_seeds", (), "i4", "1", "number of seeds in the ensemble"),
            Var("surface_usable_per_seed", ("seed",), "i1", "1", "per seed: 1 if the surface erf fit was usable"),
            Var("usable_z_per_seed", ("seed", "z"), "i1", "1", "per seed: 1 if the erf fit at height z was usable"),
            Var("gamma_dot_c_bound_any", (), "i1", "1", "1 if gamma_dot_c of any seed is an upper bound"),
            # the surface band per sub-window of every seed (analysis.convergence.convergence_arrays)
            Var("window_t0", ("window",), "f8", "s", "start of the sub-window (shear time)"),
            Var("window_t1", ("window",), "f8", "s", "end of the sub-window (shear time)"),
            Var("window_time", ("window",), "f8", "s", "mean time of the snapshots of the sub-window"),
            Var("window_snapshots", ("window",), "i4", "1", "number of snapshots in the sub-window"),
            Var("window_in_average", ("window",), "i1", "1", "1 if the sub-window lies inside the averaging window"),
            Var("surface_R_c_t_per_seed", ("seed", "window"), "f8", "m",
                "per seed: surface R_c of eq. (2) per sub-window"),
            Var("surface_R_c_t_per_seed_se", ("seed", "window"), "f8", "m",
                "per seed: standard error of the surface R_c of eq. (2) per sub-window"),
            Var("surface_W_t_per_seed", ("seed", "window"), "f8", "m", "per seed: surface W of eq. (2) per sub-window"),
            Var("surface_W_t_per_seed_se", ("seed", "window"), "f8", "m",
                "per seed: standard error of the surface W of eq. (2) per sub-window"),
            Var("surface_usable_t_per_seed", ("seed", "window"), "i1", "1",
                "per seed: 1 if the sub-window's surface fit was usable")]
    for table, dims in ((ENSEMBLE_SCALARS, ()), (ENSEMBLE_PROFILES, ("z",))):
        for q, (units, long_name) in table.items():
            for suffix, (u, text) in STAT_SUFFIXES.items():
                seed = ("seed",) if suffix.startswith("_per_seed") else ()
                rows.append(Var(q + suffix, seed + dims, "i4" if suffix == "_n" else "f8", u.format(units),
                                text.format(long_name)))
    for f in ENSEMBLE_FIELDS:
        row = FIELDS.var(f)
        for suffix in ("_mean", "_se", "_n", "_run_se"):
            u, text = STAT_SUFFIXES[suffix]
            rows.append(Var(f"field_{f}{suffix}", row.dims, "i4" if suffix == "_n" else "f8", u.format(row.units),
                            text.format(row.long_name)))
    return rows


ENSEMBLE = register(FileKind(
    "ensemble", "the seeds of one (H, mu): per-seed values, mean, sd, across-seed SE, n and mean within-run SE of "
    "every quantity the scaling, figures and report use; fields averaged cell by cell over the seeds",
    "results/ensemble/{ensemble}.nc", "analysis.ensemble.compute_ensemble", tuple(_ensemble_rows())))


# ----------------------------------------------------------------------------- accuracy (the accuracy-cost study)
# per point the seeds, cost, numerics, and per compared quantity its values per seed, mean, across-seed SE,
# seed-paired deviation with its SE, noise and tolerance flags. Long names with ``{key}`` are filled at write
# time from the settings the study ran with (the file's ``settings`` attribute, analysis.study.compare.DEFAULTS
# merged with the config's accuracy_cost.compare).

#: the quantities the accuracy-cost study compares: name -> (units, long_name); the study's tolerances and
#: symbols of each are in analysis.study.measure.QUANTITIES
ACCURACY_QUANTITIES: dict[str, tuple[str, str]] = {
    "R_c": ("m", "surface shear-band centre R_c (erf fit, eq. 2)"),
    "W": ("m", "surface shear-band width W (erf fit, eq. 2)"),
    "mu_eff": ("1", "band mu_eff of |tau| = mu_eff p (Fig. 4; cells with gamma_dot > 0.02 s-1 x f_o / 0.01 s-1)"),
    "nu": ("1", "bulk volume fraction: mean over interior cells"),
    "C": ("1", "bulk coordination number: mean over interior cells"),
    "g2": ("1", "g2 of trF = g2 nu C over the paper's window (Fig. 2)"),
    "I_band": ("1", "median inertial number I over the band cells"),
}

_P = ("point",)
_PP = ("point", "pair")


def _row(name, units, long_name, dtype="f8", dims=_P) -> Var:
    return Var(name, dims, dtype, units, long_name)


def _quantity_rows(q: str) -> list[Var]:
    units, long = ACCURACY_QUANTITIES[q]
    return [_row(q + "_per_seed", units, "per pair index (seed): " + long, dims=_PP),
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
        _row("energy_error", "1", "energy-balance residual |W - D - dE| / max(|W|, |D|, |dE|) over the run "
                                  "(simcore.energy), max over seeds"),
        *(row for q in ACCURACY_QUANTITIES for row in _quantity_rows(q)),
        _row("score", "1", "max over quantities with a tolerance of |deviation| / tolerance"),
        _row("max_sigmas", "1", "max over quantities of |deviation| / its paired standard error"),
        _row("within_noise", "1", "1 if every deviation is within {noise_sigmas} paired standard errors", "i1"),
        _row("within_tolerance", "1", "1 if score <= 1", "i1"),
        _row("pareto", "1", "1 if on the Pareto front of (cpu_time, score)", "i1"))))
