"""The estimator: Bayesian-regularised Gauss-Newton / Levenberg-Marquardt with bounds.

Parameters are estimated dimensionless, ``x = p / scale`` (scale = start value).  Each iteration
minimises the linearised objective

    || r + J dx ||^2  +  || (x + dx - x0) / prior_std ||^2  +  mu || dx ||^2

subject to ``lower <= x + dx <= upper`` (``scipy.optimize.lsq_linear``, so bounds are honoured
exactly, not by clipping).  ``r`` is the weighted residual of :mod:`emacorr.update.responses`
(residuals over their test standard deviations), ``J`` its Jacobian from
:mod:`emacorr.update.sensitivities`, ``x0`` the start (the prior mean) and ``prior_std`` the
relative parameter standard deviation (parameter confidence).  This is the Bayesian estimator of
the FEMtools family: the ratio of test to parameter confidence decides how far the parameters
may move.  ``mu`` is the Levenberg-Marquardt damping: 0 (a Gauss-Newton step) while the
objective decreases, raised tenfold when a step increases it.

Stopping rules (``stop_reason``): ``"step"`` -- the largest accepted relative parameter step is
below ``xtol`` (default 1e-3, i.e. 0.1 %); ``"objective"`` -- the objective fell by less than
``ftol`` (relative, default 1e-4); ``"predicted"`` -- the Gauss-Newton step from here would lower
the linearised objective by less than ``ftol`` (relative; checked before the trial solve, from
the second iteration on); ``"max_iterations"``; ``"no_decrease"`` -- ten raises of ``mu``
without a decrease.  The first three count as converged.

After the last step: posterior covariance ``(J^T J + P)^-1`` (P = diag(1 / prior_std^2)) at the
estimate, hence the standard deviations and the correlation matrix of the estimates; the
singular values of the weighted sensitivity matrix ``J``: a direction whose singular value is
below ``1 / prior_std`` is informed more by the prior than by the test, and a warning names the
parameters in it (not identifiable from the paired modes).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear

from .._blas import blas_threads
from .._progress import progress_bar
from ..errors import EmacorrWarning, ParameterError
from ..fe.config import HousingConfig
from ..fe.eigen import solve_band
from ..fe.model import build_housing
from ..modes import ModeSet
from .parameters import Parameter, apply
from .responses import Responses, ResponseWeights, evaluate
from .sensitivities import eigenvalue_derivatives, mac_derivative, matrix_derivatives, shape_derivatives

__all__ = ["UpdateResult", "update"]

TWO_PI = 2.0 * np.pi
#: default stopping rules: largest relative parameter step, relative objective decrease
XTOL = 1e-3
FTOL = 1e-4


@dataclass(frozen=True, eq=False)
class UpdateResult:
    """Outcome of :func:`update` (SI values; ``std`` posterior standard deviations)."""

    parameters: tuple[Parameter, ...]
    start: np.ndarray
    values: np.ndarray
    std: np.ndarray
    correlation: np.ndarray
    singular_values: np.ndarray
    history: tuple[dict, ...]
    iterations: int
    fe_solves: int
    converged: bool
    stop_reason: str
    before: Responses
    after: Responses
    config: HousingConfig
    fe_modes: ModeSet
    fe_geometry: object
    elapsed_s: float
    warnings: tuple[str, ...] = ()
    #: CoMAC weights of the mapped test DOFs (``ResponseWeights.comac_weighted``), else None
    dof_weights: np.ndarray | None = None

    def to_dict(self) -> dict:
        """The ``emacorr update --json`` object."""
        def pairs(r: Responses) -> list[dict]:
            d = r.correlation.to_dict()["pairs"]
            keep = set(r.test_index.tolist())
            return [x for x in d if x["test_mode"] - 1 in keep]

        return {
            "parameters": [{"key": p.key, "before": float(a), "after": float(b), "std": float(s)}
                           for p, a, b, s in zip(self.parameters, self.start, self.values, self.std)],
            "pairs_before": pairs(self.before),
            "pairs_after": pairs(self.after),
            "iterations": int(self.iterations),
            "fe_solves": int(self.fe_solves),
            "converged": bool(self.converged),
            "stop_reason": self.stop_reason,
            "elapsed_s": float(self.elapsed_s),
            "singular_values": [float(x) for x in self.singular_values],
            "correlation": [[float(x) for x in row] for row in self.correlation],
            "history": [dict(h) for h in self.history],
            "warnings": list(self.warnings),
        }


def _objective(r: np.ndarray, x: np.ndarray, x0: np.ndarray, sp: np.ndarray) -> float:
    return float(r @ r + np.sum(((x - x0) / sp) ** 2))


def _jacobian(model, modes: ModeSet, resp: Responses, params, scale, w: ResponseWeights, shape_method: str,
              cache: dict, dof_weights=None):
    f = model.free
    K, M = model.reduced()
    lam = (TWO_PI * np.asarray(modes.frequency_hz)) ** 2
    phi = np.asarray(modes.shapes)
    dKs, dMs = [], []
    for p in params:
        dK, dM = matrix_derivatives(model, p, cache=cache)
        dKs.append(dK[f][:, f].tocsr())
        dMs.append(dM[f][:, f].tocsr())
    dlam = np.array([eigenvalue_derivatives(lam, phi, a, b) for a, b in zip(dKs, dMs)])  # (npar, nmodes)
    fi, ti = resp.fe_index, resp.test_index
    th = np.asarray(resp.correlation.test.frequency_hz)[ti]
    fh = np.asarray(modes.frequency_hz)[fi]
    Jf = (fh / th)[:, None] * (dlam[:, fi].T / (2.0 * lam[fi])[:, None]) * scale[None, :] / w.freq_std
    if not w.use_mac:
        return Jf, dlam
    dphi = shape_derivatives(K, M, lam, phi, fi, dKs, dMs, dlam, method=shape_method)
    dm = resp.correlation.dofmap
    a = np.asarray(resp.correlation.test.shapes)[:, ti]
    b = np.asarray(resp.correlation.fe_at_test.shapes)[:, fi]
    sw = np.ones(len(a)) if dof_weights is None else np.sqrt(np.asarray(dof_weights, float))
    a, b = a * sw[:, None], b * sw[:, None]
    Jm = np.zeros((len(fi), len(params)))
    for c in range(len(fi)):
        db = dm.project(dphi[:, :, c].T) * sw[:, None]
        Jm[c] = -mac_derivative(a[:, c], b[:, c], db) * scale / w.mac_std
    return np.vstack([Jf, Jm]), dlam


def update(cfg: HousingConfig, params, test: ModeSet, *, test_geometry=None, fe_max_hz: float | None = None,
           min_mac: float = 0.6, weights: ResponseWeights | None = None, prior_std=0.3, max_iterations: int = 20,
           xtol: float = XTOL, ftol: float = FTOL, shape_method: str = "expansion", **map_options) -> UpdateResult:
    """Update the parameters ``params`` of the housing ``cfg`` so that its modes match ``test``.

    ``test``: test modes (with ``test_geometry`` for a spatial mapping onto the FE mesh, else
    matched by DOF label); ``fe_max_hz``: top of the FE band (default 1.3 x the highest test
    frequency); ``min_mac``: pairs need this MAC; ``prior_std``: relative parameter standard
    deviation (scalar or one per parameter); ``weights``: the test confidence
    (:class:`ResponseWeights`); ``max_iterations``, ``xtol``, ``ftol``: stopping rules;
    ``shape_method``: "expansion" (fast) or "nelson" (exact, one factorisation per paired mode)
    for the MAC rows of the Jacobian; ``map_options`` go to :func:`emacorr.correlate.map_dofs`.
    See the module docstring for the method.  Dense steps run on one BLAS thread.
    """
    with blas_threads(1), progress_bar(desc="model updating", total=max_iterations, unit="it") as bar:
        return _update(cfg, params, test, test_geometry=test_geometry, fe_max_hz=fe_max_hz, min_mac=min_mac,
                       weights=weights, prior_std=prior_std, max_iterations=max_iterations, xtol=xtol, ftol=ftol,
                       shape_method=shape_method, bar=bar, **map_options)


def _update(cfg, params, test, *, test_geometry, fe_max_hz, min_mac, weights, prior_std, max_iterations, xtol, ftol,
            shape_method, bar, **map_options) -> UpdateResult:
    t0 = time.perf_counter()
    w = weights or ResponseWeights()
    params = tuple(params)
    if not params:
        raise ParameterError("update: no parameters given")
    keys = [p.key for p in params]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise ParameterError(f"update: parameter(s) given twice: {dup}")
    scale = np.array([p.scale for p in params])
    x0 = np.array([p.start for p in params]) / scale
    lo = np.array([p.lower for p in params]) / scale
    hi = np.array([p.upper for p in params]) / scale
    sp = np.broadcast_to(np.asarray(prior_std, float), x0.shape).copy()
    if not np.all(np.isfinite(sp) & (sp > 0)):
        raise ParameterError(f"update: prior_std expected > 0 (relative), found {prior_std!r}")
    if max_iterations < 1:
        raise ParameterError(f"update: max_iterations expected >= 1, found {max_iterations}")
    band = float(fe_max_hz) if fe_max_hz is not None else 1.3 * float(np.max(test.frequency_hz))
    if shape_method == "expansion" and cfg.mounting == "free":
        shape_method = "nelson"
    notes: list[str] = []
    cache: dict = {}  # element-matrix splits of the thickness groups: same mesh all run

    def solve(x):
        c = apply(cfg, params, x * scale)
        model = build_housing(c)
        modes = solve_band(model, 0.0, band)
        return c, model, modes

    dof_w = None

    def respond(model, modes, tracked):
        return evaluate(test, modes, tracked=tracked, test_geometry=test_geometry,
                        fe_geometry=model.geometry if test_geometry is not None else None, min_mac=min_mac,
                        dof_weights=dof_w, **map_options)

    x = x0.copy()
    c_x, model, modes = solve(x)
    fe_solves = 1
    resp = respond(model, modes, None)
    before = resp
    tracked = resp.test_index.copy()
    if w.use_mac and w.comac_weighted and len(tracked):
        dof_w = np.maximum(resp.correlation.comac(), 1e-6)  # CoMAC over the starting pairs, fixed for the run
        resp = respond(model, modes, tracked)
        before = resp
    if len(tracked) < len(params):
        raise ParameterError(
            f"update: {len(tracked)} test-FE pairs (MAC >= {min_mac:g}) for {len(params)} parameters {keys}; "
            "needs at least as many pairs as parameters (more test modes, a lower --min-mac, or fewer parameters)")
    history = []
    mu = 0.0
    converged, stop = False, "max_iterations"
    J, _ = _jacobian(model, modes, resp, params, scale, w, shape_method, cache, dof_w)
    col = np.linalg.norm(J, axis=0)
    dead = [keys[k] for k in range(len(params)) if not col[k] > 1e-8 * max(col.max(), 1e-300)]
    if dead:
        raise ParameterError(f"update: the paired modes do not depend on parameter(s) {dead} (zero sensitivity); "
                             "leave them out")
    r = resp.residual(w)
    history.append({"iteration": 0, "objective": _objective(r, x, x0, sp), "fe_solves": fe_solves, "mu": 0.0,
                    "pairs": len(resp), "max_abs_diff_pct": float(np.max(np.abs(resp.freq_error)) * 100),
                    "mean_mac": float(np.mean(resp.mac)), "values": (x * scale).tolist()})
    it = 0
    predicted_stop = False
    for it in range(1, max_iterations + 1):
        r = resp.residual(w)
        npar = len(params)
        lb, ub = lo - x, hi - x
        # predicted decrease of the undamped (Gauss-Newton) step: at the minimum there is nothing to gain
        gn = np.clip(lsq_linear(np.vstack([J, np.diag(1.0 / sp)]), np.r_[-r, -(x - x0) / sp], bounds=(lb, ub),
                                method="bvls").x, lb, ub)
        f_here = _objective(r, x, x0, sp)
        f_pred = float(np.sum((r + J @ gn) ** 2) + np.sum(((x + gn - x0) / sp) ** 2))
        if it > 1 and f_here - f_pred <= ftol * max(f_here, 1e-300):
            predicted_stop = True
            it -= 1
            break
        accepted = False
        for _ in range(10):
            if mu == 0.0:
                dx = gn
            else:
                A = np.vstack([J, np.diag(1.0 / sp), np.sqrt(mu) * np.eye(npar)])
                b = np.r_[-r, -(x - x0) / sp, np.zeros(npar)]
                dx = np.clip(lsq_linear(A, b, bounds=(lb, ub), method="bvls").x, lb, ub)
            x_new = np.clip(x + dx, lo, hi)
            c_new, model_new, modes_new = solve(x_new)
            fe_solves += 1
            resp_new = respond(model_new, modes_new, tracked)
            common = np.intersect1d(resp.test_index, resp_new.test_index)
            f_old = _objective(resp.residual_on(common, w), x, x0, sp)
            f_new = _objective(resp_new.residual_on(common, w), x_new, x0, sp)
            if f_new <= f_old:
                accepted = True
                break
            jj = float(np.max(np.sum(J * J, axis=0)))
            mu = max(mu * 10.0, 1e-3 * jj)
        if not accepted:
            stop = "no_decrease"
            break
        mu = mu / 10.0 if mu > 1e-12 else 0.0
        step = float(np.max(np.abs(x_new - x)))
        x, c_x, model, modes, resp = x_new, c_new, model_new, modes_new, resp_new
        rr = resp.residual(w)
        history.append({"iteration": it, "objective": _objective(rr, x, x0, sp), "fe_solves": fe_solves, "mu": mu,
                        "pairs": len(resp), "max_abs_diff_pct": float(np.max(np.abs(resp.freq_error)) * 100),
                        "mean_mac": float(np.mean(resp.mac)), "values": (x * scale).tolist()})
        bar.update(1)
        bar.set_postfix_str(f"objective {history[-1]['objective']:.4g}, worst {history[-1]['max_abs_diff_pct']:.2f} %")
        J, _ = _jacobian(model, modes, resp, params, scale, w, shape_method, cache, dof_w)
        if step < xtol:
            converged, stop = True, "step"
            break
        if f_old - f_new <= ftol * max(f_old, 1e-300):
            converged, stop = True, "objective"
            break
    if predicted_stop:
        converged, stop = True, "predicted"
    if resp.lost:
        notes.append(f"test mode(s) {[i + 1 for i in resp.lost]} lost their FE partner (MAC < {min_mac:g}) during "
                     "the update and are left out of the final residual")
    info = J.T @ J + np.diag(1.0 / sp**2)
    cov = np.linalg.inv(info)
    sd = np.sqrt(np.diag(cov))
    corr = cov / np.outer(sd, sd)
    _, sv, vt = np.linalg.svd(J, full_matrices=False)
    for k, s in enumerate(sv):
        if s < 1.0 / np.max(sp):
            v = np.abs(vt[k])
            names = [keys[j] for j in np.argsort(-v) if v[j] > 0.3]
            notes.append(f"not identifiable from the paired modes: singular value {s:.3g} of the weighted sensitivity "
                         f"matrix is below the prior's 1/prior_std = {1 / np.max(sp):.3g}; direction dominated by "
                         f"{names} (the estimate there is the prior)")
    notes.extend(_fit_notes(resp, w, keys, corr, len(params)))
    at_bound = [keys[j] for j in range(len(x)) if np.isclose(x[j], lo[j], rtol=0, atol=1e-9)
                or np.isclose(x[j], hi[j], rtol=0, atol=1e-9)]
    if at_bound:
        notes.append(f"parameter(s) {at_bound} ended on a bound: the estimate is limited by the bounds, not the data")
    if not converged:
        notes.append(f"update did not converge ({stop}) after {it} iterations")
    for n in notes:
        warnings.warn(EmacorrWarning(f"update: {n}"), stacklevel=3)
    return UpdateResult(params, x0 * scale, x * scale, sd * scale, corr, sv, tuple(history), len(history) - 1,
                        fe_solves, converged, stop, before, resp, c_x, modes, model.geometry,
                        time.perf_counter() - t0, tuple(notes), dof_w)


#: |correlation| of two estimates above which they are said to be informed as a combination only
CORRELATION_WARN = 0.95
#: RMS of the frequency residuals over ``freq_std`` above which the model is said to misfit the test
MISFIT_WARN = 3.0


def _fit_notes(resp: Responses, w: ResponseWeights, keys, corr: np.ndarray, n_par: int) -> list[str]:
    """Warnings on what the estimate means: strongly correlated estimates (the pairs inform a
    combination, e.g. E / rho for frequencies) and a final misfit well above the test's stated
    confidence (the chosen parameters cannot explain the test; the standard deviations, which
    assume they can, are then too small)."""
    notes = []
    for i in range(len(keys)):
        for j in range(i + 1, len(keys)):
            if abs(corr[i, j]) > CORRELATION_WARN:
                notes.append(
                    f"the estimates of {keys[i]} and {keys[j]} are correlated (correlation {corr[i, j]:+.3f}): the "
                    "paired modes determine a combination of the two (frequencies depend on E and density only "
                    "through E / density), not each one; fix one of them or give it a tighter prior (--prior-std-pct)")
    fe = np.asarray(resp.freq_error, float)
    if fe.size:
        rms = float(np.sqrt(np.mean((fe / w.freq_std) ** 2)))
        if rms > MISFIT_WARN:
            worst = float(np.max(np.abs(fe)) * 100)
            notes.append(
                f"the updated model still misfits the test: RMS frequency difference {rms * w.freq_std * 100:.3g} % "
                f"(worst {worst:.3g} %) is {rms:.1f} x the stated test confidence ({w.freq_std * 100:g} %); the "
                f"{n_par} parameter(s) chosen cannot explain the test (a missing parameter, a lumped mass, mesh "
                "error), so the estimates may be biased and their standard deviations are too small")
    return notes
