"""The paper's numbers, and how they carry over to a run of another size or rate.

Contract: the constants below are what S. Luding, "The effect of friction on wide shear bands"
(Particulate Science and Technology 26, 33 (2008)) states: its cell, rate, duration, particle number,
the Fig. 2 window and the strain-rate thresholds, and per mu the values of ``PAPER`` (text and captions
of Figs. 1, 2, 4 and the section on shear deformation). They are read by the measures, the report and
the figures and written nowhere else.

Scale conventions for runs that are smaller or faster than the paper's (R_o = 0.110 m, f_o = 0.01 s-1):
the paper's analysis window is scaled by R_o/0.110 (``paper_scale``), the strain-rate thresholds (0.02
s-1 for the band, 0.08 s-1 for Fig. 2) by Omega_o/(2 pi 0.01 s-1) (``rate_scale``), so that they keep
their meaning relative to the driving. ``band_threshold(ds)`` is the one band threshold of a run.
"""
from __future__ import annotations

import math

BETA_EXPERIMENT = 2.5      # exponent of the experimental law (R_s - R_c)/R_s = (H/R_s)^(5/2)
PAPER_R_O = 0.110          # m, outer radius of the paper's cell
PAPER_F_O = 0.01           # s-1, rotation rate of the paper's outer cylinder
PAPER_WINDOW_R = (0.03, 0.10)    # m, Fig. 2 window in r
PAPER_WINDOW_Z = (0.005, 0.030)  # m, Fig. 2 window in z
GAMMA_DOT_BAND = 0.02      # s-1, threshold of the constant |tau|/p (text before Fig. 4)
GAMMA_DOT_FIG2 = 0.08      # s-1, filled symbols of Fig. 2 (right)
PAPER_MU = (0.0, 0.4)
PAPER_N_MOBILE = 34518
PAPER_DURATION = 50.0      # s, "more than 50 s"

#: the paper's numbers, per mu (text, captions of Figs. 1, 2, 4 and section 3)
PAPER = {
    0.0: {"nu": (0.64, 0.68), "C": (6.3, 7.1), "g2": 1.1, "tau_over_p": 0.14, "psi_deg": 8.0, "A": (0.51, 0.01),
          "B": (0.51, 0.01), "beta": BETA_EXPERIMENT, "alpha": 1.0, "agreement": 0.80, "H": 0.037,
          "viscosity_exponent": -1.0, "viscosity_p_exponent": 1.0},
    0.4: {"nu": (0.58, 0.66), "C": (5.2, 6.0), "g2": 1.1, "tau_over_p": 0.33, "psi_deg": 19.0, "A": (0.51, 0.01),
          "B": (0.51, 0.01), "beta": BETA_EXPERIMENT, "alpha": 1.0, "agreement": 0.90, "H": 0.039,
          "viscosity_exponent": -1.0, "viscosity_p_exponent": 1.0},
}


for _mu, _prefactor in ((0.0, 0.80), (0.4, 0.90)):
    # "the agreement is 80 %, i.e., the simulations without friction lead to a somewhat slower shift of the
    # shearband inwards" (and about 90 % with friction): the shift is that fraction of the experimental law's
    PAPER[_mu]["prefactor"] = _prefactor
#: "an increase up to p = 200 Nm-2 and a weak decrease for higher p" (text of Fig. 5), Pa
TAU_OVER_P_PEAK_P = 200.0
#: "the eigen-system of the stress is tilted by a few degrees from the eigen-system of the strain": 1-10 degrees
STRESS_STRAIN_ANGLE_DEG = (1.0, 10.0)


def paper_scale(ds) -> float:
    """Geometric scale of the run, R_o / 0.110 m (1 for the paper's cell)."""
    return float(ds.attrs.get("R_o", PAPER_R_O)) / PAPER_R_O


def rate_scale(ds) -> float:
    """Driving scale of the run, Omega_o / (2 pi 0.01 s-1) (1 for the paper's f_o)."""
    omega_o = float(ds.attrs.get("Omega_o", 2 * math.pi * PAPER_F_O))
    return omega_o / (2 * math.pi * PAPER_F_O) if omega_o > 0 else 1.0


def band_threshold(ds) -> float:
    """The band's strain-rate threshold of a run, s-1: the paper's 0.02 s-1 times ``rate_scale(ds)``.

    Every measure over "the band" (the cells with gamma_dot above it: |tau|/p, mu_eff, the viscosity
    exponents, the band's inertial number) uses it, so that they all select the same cells.
    """
    return GAMMA_DOT_BAND * rate_scale(ds)


def fig2_threshold(ds) -> float:
    """The strain rate of Fig. 2's filled symbols for a run, s-1: the paper's 0.08 s-1 times ``rate_scale(ds)``."""
    return GAMMA_DOT_FIG2 * rate_scale(ds)


#: depth below the free surface of the top of the paper's window: 0.037 m (its H at mu = 0) - 0.030 m
PAPER_WINDOW_DEPTH = 0.007
#: distance of the paper's window from its outer wall, 0.110 m - 0.10 m; kept from the inner wall too
PAPER_WALL_GAP = 0.010
