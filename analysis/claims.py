"""The paper's claims: the sentence each report row tests, and how a claim's readings make one verdict.

Contract: ``CLAIMS`` maps a claim key to a :class:`Claim`: the sentence of S. Luding, "The effect of friction
on wide shear bands" that states it (quoted verbatim from the paper's text), where it stands, and whether it
is one of the paper's claims (``counted``; the experimental law it compares with is shown, not counted).
``scope`` says what a claim compares: 'mu' one row group per friction coefficient, 'friction' μ = 0.4
against μ = 0, 'frictional' μ = 0.4 only. A claim is tested by one or more *readings* (the report's rows);
the first reading of a claim is its primary one, fixed here and not chosen by the result.
``claim_verdict(verdicts)`` turns the readings' verdicts into the claim's: the primary reading's, unless
another reading reaches the opposite definite verdict ("depends on the reading"). ``NOT_TESTED`` lists the
paper's statements that no row tests, with the reason.
"""
from __future__ import annotations

from typing import NamedTuple


class Claim(NamedTuple):
    quote: str            # the paper's sentence(s), verbatim
    where: str            # section or figure of the paper
    scope: str = "mu"     # 'mu', 'friction' (0.4 against 0) or 'frictional' (0.4 only)
    counted: bool = True  # a claim of the paper (False: a comparison shown beside them)


_RANGES = ("Without friction, density and coordination numbers are found in the ranges 0.64 ≤ ν ≤ 0.68 and "
           "6.3 ≤ C ≤ 7.1, while with friction the ranges are 0.58 ≤ ν ≤ 0.66 and 5.2 ≤ C ≤ 6.0.")
_DECREASE = ("From the simulations, one observes that the density, the coordination number and the isotropic "
             "fabric decrease with height and are systematically lower in the shear band due to dilatancy.")
_BAND_MOVES = ("The shear band with friction moves inwards slightly more rapidly and is also somewhat narrower.")
_TAU = ("Remarkably, the shear stress intensity |τ|/p ≈ μ is almost constant for practically all averaging "
        "volumina with strain rates larger than some threshold value, i.e., γ̇ > γ̇_c, with γ̇_c ≈ 0.02 s⁻¹.")

CLAIMS: dict[str, Claim] = {
    "nu_range": Claim(_RANGES, "Density, coordination number and fabric"),
    "C_range": Claim(_RANGES, "Density, coordination number and fabric"),
    "g2": Claim("The dashed line indicates identity while the solid line is multiplied with a factor g2 = 1.1.",
                "Fig. 2"),
    "decrease_with_height": Claim(_DECREASE, "Density, coordination number and fabric"),
    "lower_in_band": Claim(_DECREASE, "Density, coordination number and fabric"),
    "pressure_trF": Claim("The pressure increases with depth inside the material and with trF. [Conclusion:] The "
                          "stress is correlated with the contact number density, trF, i.e., higher stress leads to "
                          "larger contact number densities.", "Density, coordination number and fabric; Conclusion"),
    "shift_deep": Claim("However the shape of the shear band inside the bulk does not coincide with the shearband on "
                        "the free-surface: The inwards shift of the shear band takes place deep in the bulk – closer "
                        "to the surface its position does not change much more.", "Shear deformation results"),
    "A_B": Claim("where A and B are dimensionless amplitudes A ≈ B ≈ 0.51 ± 0.01, (somewhat smaller for the "
                 "frictional case)", "eq. (2)"),
    "experimental_law": Claim("The fits to the simulations confirm the experimental findings in so far that the "
                              "center of the shear band, as observed on top of the material, moves inwards with a "
                              "R_c ∝ H^{5/2} behavior", "Shear deformation results"),
    "experiment_prefactor": Claim("the experimental law (R_s − R_c)/R_s = (H/R_s)^{5/2} (Fenistein and van Hecke), "
                                  "prefactor 1: the comparison the paper's agreement is measured against, not one "
                                  "of its claims", "experiment", counted=False),
    "prefactor": Claim("Quantitatively speaking, the agreement is 80%, i.e., the simulations without friction lead "
                       "to a somewhat slower shift of the shearband inwards. [...] The simulation with friction "
                       "leads to even better agreement of about 90%", "Shear deformation results; Conclusion"),
    "width_linear": Claim("and that the width of the shear band increases almost linearly with H",
                          "Shear deformation results"),
    "surface_dip": Claim("Furthermore, the filling height varies in radial direction: it is smaller where the "
                         "velocity gradient is largest.", "Shear deformation results"),
    "tilt_centre": Claim("The shear planes are in fact described by a normal unit vector γ̂ = (cos θ, 0, sin θ), "
                         "with θ = θ(r, z) = arccos(d1/γ̇), as predicted [...]. The center of the shear band "
                         "indicates the direction of the unitvector γ̂.", "eq. (3)"),
    "tilt_horizontal": Claim("From the simulations, we learn that the shear-planes are tilted from the horizontal "
                             "as proposed in Ref. (Depken, van Saarloos, and van Hecke 2006).", "Conclusion"),
    "spin": Claim("In the system with friction, we observe that the average particles spin is also normal to the "
                  "shear-plane, i.e., parallel to γ̂, within the rather strong fluctuations (data not shown).",
                  "eq. (3)", scope="frictional"),
    "stress_colinear": Claim("the eigen-system of the stress is tilted by a few degrees from the eigen-system of the "
                             "strain [...]. The co-linearity is stronger for larger shear-rate, however, involving "
                             "also strong fluctuations of the data (not shown).", "eq. (5)"),
    "tau_over_p": Claim(_TAU + " [Fig. 4:] μ = 0.14 (Left) and μ = 0.33 (Right). [Conclusion:] effective friction "
                        "angles of ψ ≈ 8° and ψ ≈ 19°", "Figs. 4, 5; Conclusion"),
    "gamma_dot_c": Claim(_TAU, "Fig. 4"),
    "tau_over_p_variation": Claim("there is a weak systematic variation of |τ|/p with pressure: an increase up to "
                                  "p = 200 Nm⁻² and a weak decrease for higher p. No clear variation of the shear "
                                  "stress intensity with the strain rate γ̇ can be evidenced, when the latter is "
                                  "non-dimensionalized [...] I = γ̇ d0 √(ρ/p)", "Fig. 5, eq. (6)"),
    "viscosity_I": Claim("(i) the higher the strain rate, the smaller the \"viscosity\", i.e., |τ|/γ̇ ∝ I^−α, with "
                         "α ≈ 1", "Fig. 6"),
    "viscosity_p": Claim("(ii) the lower the pressure, the smaller the \"viscosity\", i.e., |τ|/γ̇ ∝ p", "Fig. 6"),
    "g2_friction": Claim("notably this scaling is not at all affected by the presence of friction, even though all "
                         "the quantities (density, coordination number and fabric-trace) are considerably smaller "
                         "in the presence of friction.", "Conclusion; Fig. 2", scope="friction"),
    "smaller_with_friction": Claim("Density ν, coordination number C and trF are all considerably smaller when "
                                   "friction is active.", "Density, coordination number and fabric",
                                   scope="friction"),
    "narrower": Claim(_BAND_MOVES + " [Fig. 1:] with friction the shear band is narrower than without.",
                      "Fig. 3; Fig. 1", scope="friction"),
    "inward": Claim(_BAND_MOVES, "Fig. 3", scope="friction"),
    "taller_with_friction": Claim("The packing is considerably less dense in the presence of friction, which leads "
                                  "to a larger net filling height given the same number of particles.",
                                  "Shear deformation results; Fig. 1", scope="friction"),
    "A_B_friction": Claim("A ≈ B ≈ 0.51 ± 0.01, (somewhat smaller for the frictional case)", "eq. (2)",
                          scope="friction"),
}

#: statements of the paper that no row tests, and why
NOT_TESTED = {
    "Slower shearing than with f_o = 0.01 s-1 does not affect the center position, but reduces slightly the width":
        "needs runs at several rates at one height; the campaign runs one rate",
    "For filling heights larger than H ≈ 0.05 m, deviations from this behavior are observed, because the inner "
    "cylinder is reached":
        "the campaign's heights end below 0.05 m",
    "also the isotropic bulk modulus is linearly proportional to the trace of the fabric":
        "the bulk modulus is not measured",
    "The factor g2 was found to be a function of the first three moments of the size distribution":
        "needs other size distributions",
    "Whether the threshold has a physical meaning or is only an artefact due to the statistical fluctuations":
        "the paper leaves it open; the γ̇_c row gives the threshold's sensitivity to its criterion",
}

#: the verdict of a claim whose readings reach opposite definite verdicts
DEPENDS = "depends on the reading"
DEFINITE = ("agrees", "disagrees")


def claim_verdict(verdicts: list[str]) -> str:
    """The verdict of one claim from its readings' verdicts, primary first: the primary's, or ``DEPENDS`` where
    another reading reaches the opposite definite verdict (agrees against disagrees)."""
    if not verdicts:
        return "not measured"
    definite = {v for v in verdicts if v in DEFINITE}
    return DEPENDS if len(definite) == 2 else verdicts[0]


__all__ = ["CLAIMS", "Claim", "DEPENDS", "NOT_TESTED", "claim_verdict"]
