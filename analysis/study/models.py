"""Error models per knob: a quantity's deviation from the reference as a function of the knob's variable x.

Contract: ``fit_model(form, x, dev, dev_se, x_ref)`` fits one form of :data:`FORMS` to seed-paired mean
deviations ``dev`` (with standard errors ``dev_se``, the units of the quantity: m for R_c and W, 1 for
mu_eff, nu, C) measured at knob values ``x`` and returns a frozen :class:`ErrorModel`;
``choose_form(x, dev, dev_se, x_ref, forms)`` fits several bias forms and keeps the best. The knob and
quantity are plain strings here; nothing in this module knows the study's names.

Bias forms (the deviation is exactly 0 at the reference ``x_ref`` by construction):

* ``power``         dev = A (x^p - x_ref^p), x > 0, p bounded to [0.5, 4] (e.g. x = dt/t_c)
* ``linear``        dev = b (x - x_ref)
* ``inverse``       dev = A (1/x - 1/x_ref), x > 0 (e.g. x = k_n: the softness 1/k_n)
* ``quadratic``     dev = A (x^2 - x_ref^2) (e.g. x = the coarse-graining cell size)

Noise form (NOT a bias): ``inverse_sqrt``, sd(x) = s sqrt(x_ref / x), the standard deviation across
seeds as a function of a number of samples or particles x > 0; fitted by :func:`fit_noise` from the
measured sds (the reference's sd included, as a point at x_ref). Its model answers
``predict_sd``; ``predict_bias`` refuses it, and a bias model refuses ``predict_sd``.

Fitting: weighted least squares with weights 1/se^2. Points with a non-finite x, dev or se, se <= 0,
or x outside the form's domain are dropped; for bias forms points at x == x_ref are dropped too (their
deviation is 0 by construction and carries no information on the parameters). The forms linear in
their amplitude are solved in closed form; ``power`` with scipy.optimize.least_squares within the
bounds, started from p = 1 and from p = 2, the smaller cost kept; with only one non-reference point p
is fixed at 1 and only A is fitted (said in the model's ``note``). Parameter covariance
(J^T W J)^-1, multiplied by chi2/dof when dof > 0 and chi2/dof > 1 (the scatter exceeds the stated
errors: the SEs are inflated to match it, never deflated). No usable point: amplitude 0 (``s`` NaN for
noise), NaN SEs and a note.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np
from scipy.optimize import least_squares

P_BOUNDS = (0.5, 4.0)  # allowed exponent range of the "power" form


class Form(NamedTuple):
    """A form: its description and its basis g, with model = amplitude * g(x, x_ref[, p])."""
    description: str
    basis: Callable


def _power(x, x_ref, p):
    return np.power(x, p) - x_ref ** p


FORMS: dict[str, Form] = {
    "power": Form("dev = A (x^p - x_ref^p), x > 0, p in [0.5, 4]", _power),
    "linear": Form("dev = b (x - x_ref)", lambda x, x_ref: x - x_ref),
    "inverse": Form("dev = A (1/x - 1/x_ref), x > 0", lambda x, x_ref: 1.0 / x - 1.0 / x_ref),
    "quadratic": Form("dev = A (x^2 - x_ref^2)", lambda x, x_ref: x * x - x_ref * x_ref),
    "inverse_sqrt": Form("NOISE: sd = s sqrt(x_ref / x), x > 0", lambda x, x_ref: np.sqrt(x_ref / x)),
}
NOISE_FORMS = frozenset({"inverse_sqrt"})
_PARAMS = {"power": ("A", "p"), "linear": ("b",), "inverse": ("A",), "quadratic": ("A",), "inverse_sqrt": ("s",)}
_POSITIVE_X = frozenset({"power", "inverse", "inverse_sqrt"})


def _nan_to_none(v):
    return None if isinstance(v, float) and math.isnan(v) else v


def _none_to_nan(v):
    return math.nan if v is None else float(v)


@dataclass(frozen=True)
class ErrorModel:
    """One fitted model: ``predict(x)`` the deviation (for a noise model the sd) at x, ``predict_se(x)`` its SE.

    ``params`` / ``params_se`` by name (:data:`_PARAMS` order), ``covariance`` the parameters'
    covariance in that order (delta method for ``predict_se``), ``chi2`` the weighted residual sum,
    ``chi2_per_dof`` NaN when dof <= 0 (or for an unweighted noise fit), ``n_points`` the points used.
    """
    knob: str
    quantity: str
    form: str
    x_ref: float
    params: dict
    params_se: dict
    n_points: int
    chi2_per_dof: float
    note: str = ""
    chi2: float = math.nan
    covariance: tuple = ()

    @property
    def is_noise(self) -> bool:
        """True for a noise model (its prediction is a standard deviation, not a signed bias)."""
        return self.form in NOISE_FORMS

    def _values(self, x):
        x = np.asarray(x, float)
        g = self._basis(x)
        with np.errstate(invalid="ignore"):
            return self._amplitude() * g

    def _amplitude(self) -> float:
        return self.params[_PARAMS[self.form][0]]

    def _basis(self, x):
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.form == "power":
                g = _power(x, self.x_ref, self.params["p"])
            else:
                g = FORMS[self.form].basis(x, self.x_ref)
            if self.form in _POSITIVE_X:
                g = np.where(x > 0, g, np.nan)
        if not self.is_noise:
            g = np.where(x == self.x_ref, 0.0, g)  # exact 0 at the reference, whatever the rounding of pow
        return g

    def _gradient(self, x):
        """d(model)/d(params) at x, shape (n_params, *x.shape)."""
        g = self._basis(x)
        if self.form != "power":
            return g[None]
        A, p, xr = self.params["A"], self.params["p"], self.x_ref
        with np.errstate(divide="ignore", invalid="ignore"):
            dg = np.where(x > 0, np.power(x, p) * np.log(x), np.nan) - xr ** p * math.log(xr)
        return np.stack([g, np.where(x == xr, 0.0, A * dg)])

    def predict(self, x):
        """The model at x (scalar -> float, array -> array): the bias, or for a noise model the sd (units of
        the quantity); NaN outside the form's domain."""
        out = self._values(x)
        return float(out) if np.ndim(out) == 0 else out

    def predict_se(self, x):
        """The prediction's SE from the parameter covariance (delta method); 0 at x_ref for a bias model."""
        x = np.asarray(x, float)
        grad = self._gradient(x)
        cov = np.asarray(self.covariance, float).reshape(grad.shape[0], grad.shape[0])
        with np.errstate(invalid="ignore"):
            var = np.einsum("i...,ij,j...->...", grad, cov, grad)
            out = np.sqrt(np.maximum(var, 0.0))
        if not self.is_noise:
            out = np.where(x == self.x_ref, 0.0, out)
        return float(out) if np.ndim(out) == 0 else out

    def predict_difference_se(self, x1, x2) -> float:
        """The SE of predict(x1) − predict(x2): both share the fitted parameters, so the delta method is applied
        to the difference (0 where x1 == x2)."""
        g = self._gradient(np.asarray(float(x1))) - self._gradient(np.asarray(float(x2)))
        cov = np.asarray(self.covariance, float).reshape(g.shape[0], g.shape[0])
        with np.errstate(invalid="ignore"):
            var = float(np.einsum("i,ij,j->", g.ravel(), cov, g.ravel()))
        return 0.0 if float(x1) == float(x2) else math.sqrt(max(var, 0.0))

    def predict_bias(self, x):
        """The signed deviation from the reference at x; TypeError for a noise model."""
        if self.is_noise:
            raise TypeError(f"form = {self.form!r} is a noise model (an sd, not a bias); use predict_sd")
        return self.predict(x)

    def predict_sd(self, x):
        """The standard deviation across seeds at x; TypeError for a bias model."""
        if not self.is_noise:
            raise TypeError(f"form = {self.form!r} is a bias model; allowed for predict_sd: {sorted(NOISE_FORMS)}")
        return self.predict(x)

    def to_dict(self) -> dict:
        """A strict-JSON dict (NaN written as None); ``from_dict`` reads it back exactly."""
        return {"knob": self.knob, "quantity": self.quantity, "form": self.form, "x_ref": self.x_ref,
                "params": {k: _nan_to_none(v) for k, v in self.params.items()},
                "params_se": {k: _nan_to_none(v) for k, v in self.params_se.items()},
                "n_points": self.n_points, "chi2": _nan_to_none(self.chi2),
                "chi2_per_dof": _nan_to_none(self.chi2_per_dof), "note": self.note,
                "covariance": [[_nan_to_none(v) for v in row] for row in self.covariance]}

    @classmethod
    def from_dict(cls, d: dict) -> "ErrorModel":
        if d.get("form") not in FORMS:
            raise ValueError(f"form = {d.get('form')!r}; allowed: {sorted(FORMS)}")
        return cls(knob=d["knob"], quantity=d["quantity"], form=d["form"], x_ref=float(d["x_ref"]),
                   params={k: _none_to_nan(v) for k, v in d["params"].items()},
                   params_se={k: _none_to_nan(v) for k, v in d["params_se"].items()},
                   n_points=int(d["n_points"]), chi2_per_dof=_none_to_nan(d["chi2_per_dof"]), note=d["note"],
                   chi2=_none_to_nan(d["chi2"]),
                   covariance=tuple(tuple(_none_to_nan(v) for v in row) for row in d["covariance"]))


def _check_x_ref(form: str, x_ref) -> float:
    if form not in FORMS:
        raise ValueError(f"form = {form!r}; allowed: {sorted(FORMS)}")
    x_ref = float(x_ref)
    if not math.isfinite(x_ref) or (form in _POSITIVE_X and x_ref <= 0):
        allowed = "finite and > 0" if form in _POSITIVE_X else "finite"
        raise ValueError(f"x_ref = {x_ref!r} for form {form!r}; allowed: {allowed}")
    return x_ref


def _usable(form, x, y, se, x_ref, weighted=True):
    """The points kept (see the module docstring) and a note on the dropped ones."""
    x, y = np.broadcast_arrays(np.asarray(x, float).ravel(), np.asarray(y, float).ravel())
    se = np.broadcast_to(np.asarray(1.0 if se is None else se, float).ravel(), x.shape)
    ok = np.isfinite(x) & np.isfinite(y)
    if weighted:
        ok &= np.isfinite(se) & (se > 0)
    if form in _POSITIVE_X:
        ok &= x > 0
    if form not in NOISE_FORMS:
        ok &= x != x_ref
    dropped = int(x.size - ok.sum())
    return x[ok], y[ok], se[ok], (f"{dropped} point(s) dropped (non-finite, se <= 0, outside x's domain"
                                  f"{'' if form in NOISE_FORMS else ' or at x_ref'}). " if dropped else "")


def _scaled(cov, chi2, dof, always=False):
    """The covariance, multiplied by chi2/dof when dof > 0 and (always or chi2/dof > 1); chi2/dof or NaN."""
    red = chi2 / dof if dof > 0 else math.nan
    if dof > 0 and (always or red > 1):
        cov = cov * red
    return cov, red


def _empty(form, x_ref, knob, quantity, note):
    names = _PARAMS[form]
    params = {n: 0.0 for n in names}
    if form == "power":
        params["p"] = 1.0
    if form in NOISE_FORMS:
        params = {"s": math.nan}
    nan = tuple(tuple(math.nan for _ in names) for _ in names)
    return ErrorModel(knob, quantity, form, x_ref, params, {n: math.nan for n in names}, 0, math.nan,
                      note + "no usable point: amplitude 0 (noise: NaN) with NaN SEs.", math.nan, nan)


def _linear(g, y, w):
    """Closed-form weighted least squares of y = a g: (a, var(a) = 1 / sum w g^2, chi2)."""
    sgg = float(np.sum(w * g * g))
    a = float(np.sum(w * g * y)) / sgg
    return a, 1.0 / sgg, float(np.sum(w * (y - a * g) ** 2))


def _fit_power(x, y, se, x_ref):
    """least_squares within P_BOUNDS from p = 1 and p = 2; the better result (A, p), covariance, chi2, note."""
    def resid(theta):
        return (theta[0] * _power(x, x_ref, theta[1]) - y) / se

    def jac(theta):
        A, p = theta
        dg = np.power(x, p) * np.log(x) - x_ref ** p * math.log(x_ref)
        return np.column_stack([_power(x, x_ref, p) / se, A * dg / se])

    best = None
    for p0 in (1.0, 2.0):
        a0 = _linear(_power(x, x_ref, p0), y, 1.0 / se ** 2)[0]
        r = least_squares(resid, [a0, p0], jac=jac, bounds=([-np.inf, P_BOUNDS[0]], [np.inf, P_BOUNDS[1]]),
                          x_scale="jac", ftol=1e-12, xtol=1e-12, gtol=1e-12)
        if best is None or r.cost < best.cost:
            best = r
    J = jac(best.x)
    try:
        cov = np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        cov = np.full((2, 2), math.nan)
    note = f"p at its bound {best.x[1]:g}; the SEs are conditional on it. " if best.active_mask[1] else ""
    return best.x, cov, float(np.sum(resid(best.x) ** 2)), note


def fit_noise(x, sd, x_ref, sd_se=None, *, knob: str = "", quantity: str = "") -> ErrorModel:
    """The noise model sd(x) = s sqrt(x_ref / x) from measured sds (include the reference's sd at x_ref).

    Weighted by 1/sd_se^2 when ``sd_se`` is given; else unweighted, with s's SE from the residual scatter
    (dof = n - 1) and chi2, chi2_per_dof NaN (not a chi2 without errors). Its ``predict_sd(x)`` is the
    predicted sd at x; ``predict_bias`` refuses it.
    """
    form = "inverse_sqrt"
    x_ref = _check_x_ref(form, x_ref)
    weighted = sd_se is not None
    x, y, se, note = _usable(form, x, sd, sd_se, x_ref, weighted)
    if x.size == 0:
        return _empty(form, x_ref, knob, quantity, note)
    g = FORMS[form].basis(x, x_ref)
    s, var, chi2 = _linear(g, y, 1.0 / se ** 2 if weighted else np.ones_like(g))
    dof = x.size - 1
    cov, red = _scaled(np.array([[var]]), chi2, dof, always=not weighted)
    if not weighted:
        note += "unweighted fit: SE of s from the scatter. "
        if dof <= 0:
            cov = np.array([[math.nan]])
        chi2 = red = math.nan
    return ErrorModel(knob, quantity, form, x_ref, {"s": s}, {"s": float(math.sqrt(cov[0, 0]))}, int(x.size),
                      red, note.strip(), chi2, ((float(cov[0, 0]),),))


def fit_model(form: str, x, dev, dev_se, x_ref, *, knob: str = "", quantity: str = "") -> ErrorModel:
    """Weighted least-squares fit of one form of :data:`FORMS` (see the module docstring for the rules).

    ``x``, ``dev``, ``dev_se`` broadcast together (dev and dev_se in the quantity's units); ``x_ref`` the
    reference's knob value. ``form = "inverse_sqrt"`` is a noise fit (``dev`` are then sds; see
    :func:`fit_noise`). SEs: covariance (J^T W J)^-1 scaled by chi2/dof when dof > 0 and chi2/dof > 1.
    """
    x_ref = _check_x_ref(form, x_ref)
    if form in NOISE_FORMS:
        return fit_noise(x, dev, x_ref, dev_se, knob=knob, quantity=quantity)
    if dev_se is None:
        raise ValueError(f"dev_se = None for the bias form {form!r}; allowed: standard errors > 0")
    x, y, se, note = _usable(form, x, dev, dev_se, x_ref)
    if x.size == 0:
        return _empty(form, x_ref, knob, quantity, note)
    names, w = _PARAMS[form], 1.0 / se ** 2
    if form == "power" and x.size == 1:
        a, var, chi2 = _linear(_power(x, x_ref, 1.0), y, w)
        params, cov, k = {"A": a, "p": 1.0}, np.array([[var, 0.0], [0.0, 0.0]]), 1
        note += "one non-reference point: p fixed at 1, only A fitted (predict_se counts A's error only). "
    elif form == "power":
        theta, cov, chi2, extra = _fit_power(x, y, se, x_ref)
        params, k, note = {"A": float(theta[0]), "p": float(theta[1])}, 2, note + extra
    else:
        a, var, chi2 = _linear(FORMS[form].basis(x, x_ref), y, w)
        params, cov, k = {names[0]: a}, np.array([[var]]), 1
    cov, red = _scaled(cov, chi2, x.size - k)
    se_p = {n: float(math.sqrt(cov[i, i])) for i, n in enumerate(names)}
    if form == "power" and k == 1:
        se_p["p"] = math.nan
    return ErrorModel(knob, quantity, form, x_ref, params, se_p, int(x.size), red, note.strip(), chi2,
                      tuple(tuple(float(v) for v in row) for row in cov))


def n_fitted(model: ErrorModel) -> int:
    """The number of parameters the fit varied (a single-point power fit fixes p)."""
    return 1 if model.form == "power" and model.n_points <= 1 else len(_PARAMS[model.form])


def choose_form(x, dev, dev_se, x_ref, forms=("linear", "quadratic", "power"), *,
                knob: str = "", quantity: str = "") -> ErrorModel:
    """Fit each bias form in ``forms`` and keep the smallest chi2 + 2 x (number of fitted parameters).

    The penalty keeps "power" (two parameters) from winning on noise alone; ties go to the earlier form
    in ``forms``; a form whose chi2 is NaN (no usable point) loses to any finite one. Noise forms are
    refused (ValueError): choosing between a bias and a noise model makes no sense.
    """
    forms = tuple(forms)
    if not forms:
        raise ValueError("forms = (); allowed: one or more of " + str(sorted(set(FORMS) - NOISE_FORMS)))
    best, best_score = None, math.inf
    for form in forms:
        if form in NOISE_FORMS:
            raise ValueError(f"forms contains the noise form {form!r}; allowed: {sorted(set(FORMS) - NOISE_FORMS)}")
        m = fit_model(form, x, dev, dev_se, x_ref, knob=knob, quantity=quantity)
        score = m.chi2 + 2 * n_fitted(m)
        if best is None or score < best_score:
            best, best_score = m, (score if math.isfinite(score) else math.inf)
    return best
