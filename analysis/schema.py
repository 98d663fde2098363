"""Schema tables of the analysis outputs: name -> (units, long_name), UDUNITS strings.

Contract: every data variable that ``analysis`` writes is a row of one of these
tables; ``annotate`` sets ``units`` and ``long_name`` from the table at write
time (standard errors ``<name>_se`` inherit the units of ``<name>``).
"""
from __future__ import annotations

from .cg import SYM6_NAMES, TENS9_NAMES

STRAIN_RATE_DEFINITION = ("tensor norm, eq. (3): gamma_dot = 0.5*sqrt((dv_phi/dr - v_phi/r)^2 + (dv_phi/dz)^2) "
                          "= (r/2)|grad omega|; the engineering shear rate is 2*gamma_dot")

FIELD_VARS: dict[str, tuple[str, str]] = {
    "volume": ("m3", "volume of the toroidal cell inside the wedge, Theta (r_hi^2 - r_lo^2)/2 dz"),
    "n_particles": ("1", "mean number of mobile particles per cell and snapshot (sum of kernel weights)"),
    "rho": ("kg m-3", "mass density of mobile particles"),
    "nu": ("1", "volume fraction nu = sum_p w_p V_p / V, w_p the kernel weight (bins: see global attribute "
                "weighting)"),
    "C": ("1", "coordination number, contacts with other particles (mobile or glued) per mobile particle"),
    "C_walls": ("1", "coordination number including contacts with the smooth walls"),
    "trF": ("1", "trace of the fabric tensor F = (1/V) sum_p V_p sum_c n (x) n"),
    "g2": ("1", "g2 = trF / (nu C), C from particle contacts only"),
    "g2_walls": ("1", "g2 = trF / (nu C_walls), C including wall contacts"),
    "v_r": ("m s-1", "mass-weighted mean radial velocity"),
    "v_phi": ("m s-1", "mass-weighted mean azimuthal velocity"),
    "v_z": ("m s-1", "mass-weighted mean vertical velocity"),
    "omega": ("rad s-1", "angular velocity, mass-weighted mean of v_phi/r over particles"),
    "spin_r": ("rad s-1", "number-weighted mean particle spin, radial component"),
    "spin_phi": ("rad s-1", "number-weighted mean particle spin, azimuthal component"),
    "spin_z": ("rad s-1", "number-weighted mean particle spin, vertical component"),
    "gamma_dot": ("s-1", "strain rate, " + STRAIN_RATE_DEFINITION),
    "d1": ("s-1", "d1 = 0.5 (dv_phi/dr - v_phi/r) = (r/2) domega/dr"),
    "d2": ("s-1", "d2 = 0.5 dv_phi/dz = (r/2) domega/dz"),
    "theta": ("rad", "shear-plane normal angle theta = arccos(d1/gamma_dot), normal (cos theta, 0, sin theta)"),
    "p": ("Pa", "pressure tr(sigma)/3 from normal contact forces (paper), compressive positive"),
    "tau": ("Pa", "shear stress |tau| = sqrt(sigma_rphi^2 + sigma_zphi^2), eq. (5), normal forces"),
    "tau_over_p": ("1", "shear stress intensity |tau|/p, normal forces"),
    "I": ("1", "inertial number I = gamma_dot d0 sqrt(rho_s/p), eq. (6), normal forces"),
    "viscosity": ("Pa s", "shear 'viscosity' |tau|/gamma_dot, normal forces"),
    "p_full": ("Pa", "pressure tr(sigma)/3 from normal + tangential forces"),
    "tau_full": ("Pa", "shear stress |tau| from the symmetric part of the full stress"),
    "tau_over_p_full": ("1", "shear stress intensity |tau|/p, full stress"),
    "I_full": ("1", "inertial number with the full-stress pressure"),
    "viscosity_full": ("Pa s", "shear 'viscosity' |tau|/gamma_dot, full stress"),
    "surface_height": ("m", "free-surface height: where nu falls to half its bulk value (see attrs)"),
    "v_phi_surface": ("m s-1", "v_phi in the top-most cell with nu >= half the bulk value"),
    "omega_surface": ("rad s-1", "omega in the top-most cell with nu >= half the bulk value"),
    "mask": ("1", "bit flags of undefined values (see flag_masks / flag_meanings)"),
}
for _c in SYM6_NAMES:
    FIELD_VARS[f"F_{_c}"] = ("1", f"fabric tensor, cylindrical component {_c}")
    FIELD_VARS[f"sigma_{_c}"] = ("Pa", f"contact stress from normal forces (eq. 4, paper), component {_c}, "
                                       "compressive positive; point or line (branch-vector) integration, see "
                                       "global attribute stress_integration")
    FIELD_VARS[f"sigma_kin_{_c}"] = ("Pa", f"kinetic stress sum m v'v' / V, component {_c}")
for _c in TENS9_NAMES:
    FIELD_VARS[f"sigma_full_{_c}"] = ("Pa", f"contact stress from normal + tangential forces, f_a l_b "
                                            f"component {_c}, compressive positive; always the point "
                                            "approximation (tangential springs are not in the positions)")

MASK_FEW_PARTICLES, MASK_P_NONPOSITIVE, MASK_ZERO_STRAIN_RATE, MASK_P_FULL_NONPOSITIVE = 1, 2, 4, 8
MASK_ATTRS = {
    "flag_masks": [MASK_FEW_PARTICLES, MASK_P_NONPOSITIVE, MASK_ZERO_STRAIN_RATE, MASK_P_FULL_NONPOSITIVE],
    "flag_meanings": "few_particles_all_but_n_rho_nu_NaN p_nonpositive_tau_over_p_I_NaN "
                     "zero_strain_rate_theta_viscosity_NaN p_full_nonpositive_full_ratios_NaN",
}

BAND_PARAMS = ("A", "B", "R_c", "W")
BAND_VARS: dict[str, tuple[str, str]] = {
    "A": ("1", "offset A of v_phi/(r Omega_o) = A + B erf((r - R_c)/W), eq. (2)"),
    "B": ("1", "amplitude B of eq. (2)"),
    "R_c": ("m", "shear-band centre R_c of eq. (2)"),
    "W": ("m", "shear-band width W of eq. (2)"),
    "chi2_red": ("1", "reduced chi-square of the weighted fit"),
    "n_points": ("1", "number of finite radial points used in the fit"),
    "converged": ("1", "1 if the least-squares fit converged with a finite covariance"),
    "usable": ("1", "1 if converged and not rejected (band inside the cell, not flat, not at a bound)"),
    "reason": ("1", "why the fit failed or was rejected; empty if usable"),
}

SCALING_VARS: dict[str, tuple[str, str]] = {
    "R_c": ("m", "surface shear-band centre"),
    "W": ("m", "surface shear-band width"),
    "shift": ("1", "(R_s - R_c)/R_s"),
    "shift_law": ("1", "experimental law (H/R_s)^(5/2)"),
    "relative_deviation": ("1", "((R_s - R_c) - R_s (H/R_s)^(5/2)) / (R_s (H/R_s)^(5/2))"),
    "H_over_R_s": ("1", "fill height over split radius"),
    "surface_usable": ("1", "1 if the surface erf fit of this height was usable"),
    "used": ("1", "1 if the height enters the fits"),
    "reason": ("1", "why the height was excluded; empty if used"),
    "beta": ("1", "exponent beta of (R_s - R_c)/R_s = (H/R_s)^beta (prefactor 1); experiment 5/2"),
    "beta_ci_low": ("1", "lower end of the 95 % confidence interval of beta (Student t, n-1 dof)"),
    "beta_ci_high": ("1", "upper end of the 95 % confidence interval of beta"),
    "beta_free": ("1", "exponent of (R_s - R_c)/R_s = a (H/R_s)^beta with a free prefactor a"),
    "prefactor_free": ("1", "prefactor a of the free-prefactor fit"),
    "alpha": ("1", "exponent alpha of W = c H^alpha"),
    "alpha_ci_low": ("1", "lower end of the 95 % confidence interval of alpha (Student t, n-2 dof)"),
    "alpha_ci_high": ("1", "upper end of the 95 % confidence interval of alpha"),
    "W_prefactor": ("m", "W at H = 1 m of the power law W = c H^alpha"),
    "agreement": ("1", "1 - mean over used heights of |relative_deviation| (see attrs)"),
    "n_used": ("1", "number of heights used in the fits"),
    "fit_ok": ("1", "1 if at least 2 heights were usable and the fits were done"),
    "fit_reason": ("1", "why the fits were not done or are incomplete; empty if complete"),
}


def annotate(ds, table: dict[str, tuple[str, str]], prefixes: dict[str, str] | None = None):
    """Set units/long_name of every data variable and coordinate of ``ds`` from ``table`` (in place).

    ``<name>_se`` inherits the row of ``<name>``; ``prefixes`` maps a name prefix (e.g. 'surface_')
    to a phrase put before the long_name of the row of the rest of the name.
    """
    prefixes = prefixes or {}
    for name in list(ds.data_vars) + list(ds.coords):
        base, se, phrase = name, False, ""
        if base.endswith("_se") and base not in table:
            base, se = base[:-3], True
        for pre, text in prefixes.items():
            if base.startswith(pre) and base not in table and base[len(pre):] in table:
                base, phrase = base[len(pre):], text
        if base in table:
            units, long_name = table[base]
            long_name = phrase + long_name
            ds[name].attrs["units"] = units
            ds[name].attrs["long_name"] = ("standard error of " + long_name) if se else long_name
    missing = [n for n in ds.data_vars if "units" not in ds[n].attrs]
    if missing:
        raise KeyError(f"variables without a schema row (units/long_name): {missing}")
    return ds
