"""Pole refinement: the poles that minimise the LSFD misfit of the measured FRFs around each mode.

pLSCF solves a *linearised* equation error ``N - H D``; its poles carry the bias of that
linearisation and of the model order they were taken from, and so move with the band a user
picks (one noisy FRF of a real plate: 0.1-0.3 % for its 2.8-3.2 % damped modes).  Here the poles
are refined so that the modal model with residual terms -- the model LSFD fits -- matches the
measured FRFs best in the least-squares sense (output error)::

    F(l) = || W (B - A(l) X(l)) ||^2,   X(l) = argmin_X || W (B - A(l) X) ||

(``A`` the LSFD basis of :mod:`.lsfd` with upper and lower residuals, ``B`` the FRFs as columns,
``W`` the per-line weights: the square root of the mean coherence where the FRFs carry it).  The
linear unknowns (residues, residuals) are eliminated (variable projection: Golub & Pereyra,
"Separable nonlinear least squares: the variable projection method and its applications",
Inverse Problems 19 (2003) R1-R26) with Kaufman's Jacobian ``J_j = -(I - P_A) (dA/dtheta_j) X``
(L. Kaufman, BIT 15 (1975) 49-57), minimised by Levenberg-Marquardt (MINPACK through
``scipy.optimize.least_squares``).  Free poles after a pLSCF stabilisation diagram is what the
maximum-likelihood / "MLMM" refinements of commercial EMA tools do (El-kafafy, Guillaume,
Peeters, "Modal parameter estimation by combining stochastic and deterministic frequency-domain
approaches", MSSP 35 (2013) 52-68); here with coherence weights instead of noise variances.

**Local windows.** Each pole is refined on the lines within ``window`` (2.5) half-power
bandwidths ``2 zeta f`` of it, so that its estimate rests on the lines around the mode, not on
the band the user picked.  In a window the refined poles, the other poles whose windows reach it
(poles fixed, residues free) and the window's own upper and lower residuals form the model; the
contribution of the remaining (far) modes is subtracted, from one LSFD of the whole band with the
poles given in the first pass and from their own window fits after that.  The windows are placed
on the current poles and the passes repeated (at most ``passes``, 4) until no pole moves by more
than 1e-7: the result is then a fixed point that no longer depends on the starting poles (the
same modes get the same windows whatever band found them).  With few FRF columns (at most 4
after compression) every pole whose window overlaps another's is refined jointly with it; with
more, only poles within each other's half-power bands (close modes), the others one at a time (a
dense spectrum would otherwise make one large joint window that costs more than the rest of the
fit, and many FRFs leave pLSCF little to correct).

**Compression.** With more FRFs than model terms the FRFs are replaced by the combinations the
modal model spans (``B V``, ``V`` the right singular vectors of the first LSFD coefficients): the
rest of ``B`` is what no choice of poles explains.  Each window compresses once more to its own
terms.

**Safeguards.** Each pole must stay within ``max_shift`` (1) half-power bandwidths in frequency
and within a factor ``damping_factor`` (3) in damping of where it started, and apart from the
other poles; a pole that leaves those bounds keeps its start (refinement sharpens the poles the
stabilisation diagram found, it does not move a pole onto another mode), as does a window whose
misfit does not drop.  A window that already fits to 0.01 % RMS (``EXACT_COST``, noise-free data)
is left as it is; a window reaching past the fitted band is cut at its edge, and one that then
holds too few lines is not refined.
The result says which poles moved and why the others did not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .._blas import blas_threads
from .._validate import integer_at_least
from ..errors import ParameterError
from ..frf import FRF_KINDS, FRFSet

__all__ = ["RefinedPoles", "refine_poles"]

#: a pole not refined in a window keeps free residues there when its own window (times NEAR) meets it;
#: the contribution of the others comes from the LSFD of the whole band
NEAR = 1.0
#: a window whose relative misfit is at most this (0.01 % RMS) is left as it is: the poles already fit
EXACT_COST = 1e-8
#: with more (compressed) FRF columns than FEW_COLUMNS, only poles whose half-power bands (times JOINT)
#: overlap are refined together; with fewer, all poles whose windows overlap
FEW_COLUMNS = 4
JOINT = 1.0
#: the passes stop when no pole moved by more than this (relative)
PASS_TOL = 1e-7
#: at most this many entries in the Jacobian (doubles); the compression keeps fewer columns above it
MAX_JACOBIAN = 20_000_000


@dataclass(frozen=True, eq=False)
class RefinedPoles:
    """Result of :func:`refine_poles`.

    ``poles`` the refined poles (rad/s, upper half plane, in the order given), ``initial`` the
    poles given, ``refined`` per pole whether it moved (False: kept, see ``note``), ``cost0`` and
    ``cost`` the weighted misfit ``||W(B - A X)||^2 / ||W B||^2`` (of the compressed data) before
    and after, ``n_evaluations`` of the cost, ``note`` what was kept and why ('' if nothing).
    """

    poles: np.ndarray
    initial: np.ndarray
    refined: np.ndarray
    cost0: float
    cost: float
    n_evaluations: int
    note: str = ""
    accepted: bool = True           # set by fit: the refined poles fit the whole band better
    misfit_before: float = float("nan")  # fit: weighted misfit of the whole fitted band, before / after
    misfit_after: float = float("nan")

    @property
    def frequency_shift(self) -> np.ndarray:
        """Relative change of each undamped natural frequency."""
        return np.abs(self.poles) / np.abs(self.initial) - 1.0


def _columns(w: np.ndarray, lam: np.ndarray, k: int, residuals: bool):
    """Complex basis columns (n_f, 2 n_m [+2]) and the per-mode derivative pieces g^2, gc^2 times (jw)^k."""
    jw = 1j * w
    wk = jw**k
    g = 1.0 / (jw[:, None] - lam[None, :])
    gc = 1.0 / (jw[:, None] - np.conj(lam)[None, :])
    cols = [(g + gc) * wk[:, None], 1j * (g - gc) * wk[:, None]]
    if residuals:
        cols += [wk[:, None], (wk / jw**2)[:, None]]
    return np.hstack(cols), (g * g) * wk[:, None], (gc * gc) * wk[:, None]


def _window_fit(w, h, wt, k, residuals, p_ref, p_start, p_fixed, max_shift, damping_factor, max_evaluations):
    """Variable-projection refinement of poles started at ``p_start`` on the lines ``w`` (FRFs ``h``
    (n_f, n_frf) complex, weights ``wt``, residual terms if ``residuals``), bounded around ``p_ref``.
    Returns (poles, moved, cost at the start, cost, nfev)."""
    n_m = p_ref.size
    n_all = n_m + p_fixed.size
    hw = h * wt[:, None]
    w0 = np.abs(p_ref)
    zeta0 = -p_ref.real / w0

    def lam_of(theta):
        return (theta[:n_m] + 1j * theta[n_m:]) * w0

    def solve(lam, Bc):
        C, _, _ = _columns(w, np.concatenate([lam, p_fixed]), k, residuals)
        Cw = C * wt[:, None]
        A = np.vstack([Cw.real, Cw.imag])
        cs = np.linalg.norm(A, axis=0)
        cs = np.where(cs > 0, cs, 1.0)
        Q, Rr = np.linalg.qr(A / cs, mode="reduced")
        return Q, Rr, cs, Q.T @ Bc

    B = np.vstack([hw.real, hw.imag])
    n_unk = 2 * n_all + (2 if residuals else 0)
    _, Rr, cs, QtB = solve(p_start, B)
    if B.shape[1] > n_unk:  # compression: the FRF combinations the modal model spans
        _, s, Vt = np.linalg.svd(np.linalg.solve(Rr, QtB), full_matrices=False)
        keep = max(1, int(np.sum(s > 1e-12 * s[0])))
        keep = min(keep, max(1, MAX_JACOBIAN // (B.shape[0] * 2 * n_m)))
        Bc = B @ Vt[:keep].T
    else:
        Bc = B
    norm_b = float(np.sum(Bc**2)) or 1.0

    def fun(theta):
        Q, _, _, QtB = solve(lam_of(theta), Bc)
        return (Bc - Q @ QtB).ravel() / np.sqrt(norm_b)

    def jac(theta):
        lam = lam_of(theta)
        Q, Rr, cs, QtB = solve(lam, Bc)
        X = np.linalg.solve(Rr, QtB) / cs[:, None]  # coefficients of the unscaled basis
        _, g2, gc2 = _columns(w, lam, k, False)
        s_p, s_m = (g2 + gc2) * wt[:, None], (g2 - gc2) * wt[:, None]
        J = np.empty((Bc.size, 2 * n_m))
        for m in range(n_m):
            xr, xi = X[m], X[n_all + m]
            # d(c1)/d(alpha) = s_p, d(c2)/d(alpha) = j s_m; d(c1)/d(beta) = j s_m, d(c2)/d(beta) = -s_p
            for j, (a1, a2) in enumerate(((s_p[:, m], 1j * s_m[:, m]), (1j * s_m[:, m], -s_p[:, m]))):
                d = np.outer(a1, xr) + np.outer(a2, xi)
                D = np.vstack([d.real, d.imag]) * w0[m]
                J[:, j * n_m + m] = -(D - Q @ (Q.T @ D)).ravel()
        return J / np.sqrt(norm_b)

    theta0 = np.concatenate([p_start.real / w0, p_start.imag / w0])
    bw = np.maximum(zeta0, 1e-5)  # half-power half-bandwidth over f
    lb = np.concatenate([-zeta0 * damping_factor, p_ref.imag / w0 - 2 * max_shift * bw])
    ub = np.concatenate([-zeta0 / damping_factor, p_ref.imag / w0 + 2 * max_shift * bw])
    theta0 = np.clip(theta0, lb, ub)
    r0 = fun(theta0)
    cost0 = float(r0 @ r0)
    if cost0 <= EXACT_COST:  # the model already fits to 0.01 % RMS: nothing to refine (noise-free data)
        Xs = np.linalg.lstsq(Rr, QtB, rcond=None)[0] / cs[:, None]  # QtB: of the uncompressed B
        return p_start.copy(), np.zeros(n_m, bool), cost0, cost0, 0, Xs[:n_m], Xs[n_all:n_all + n_m]
    # Levenberg-Marquardt (MINPACK, QR of the Jacobian); a pole that leaves its bounds keeps its start
    sol = least_squares(fun, theta0, jac=jac, method="lm", x_scale="jac", ftol=1e-12, xtol=1e-10, gtol=1e-12,
                        max_nfev=max_evaluations)
    theta = sol.x
    out_of = (theta < lb) | (theta > ub) | ~np.isfinite(theta)
    moved = ~(out_of[:n_m] | out_of[n_m:])
    lam = lam_of(theta)
    allp = np.concatenate([lam, p_fixed])
    gap = np.abs(allp[:n_m, None] - allp[None, :]) / w0[:, None]
    gap[np.arange(n_m), np.arange(n_m)] = np.inf
    moved &= gap.min(axis=1) > 1e-6
    lam = np.where(moved, lam, p_start)
    r = fun(np.concatenate([lam.real / w0, lam.imag / w0]))
    cost = float(r @ r)
    if not cost < cost0:
        lam, moved, cost = p_start.copy(), np.zeros(n_m, bool), cost0
    _, Rr, cs, QtB = solve(lam, B)  # the refined modes' coefficients for every FRF (uncompressed)
    X = np.linalg.lstsq(Rr, QtB, rcond=None)[0] / cs[:, None]
    return lam, moved, cost0, cost, int(sol.nfev), X[:n_m], X[n_all:n_all + n_m]


def _clusters(f: np.ndarray, half: np.ndarray) -> list[np.ndarray]:
    """Groups of poles (indices, ascending frequency) whose windows ``f +- half`` overlap."""
    order = np.argsort(f)
    groups, cur, end = [], [], -np.inf
    for i in order:
        if cur and f[i] - half[i] > end:
            groups.append(np.array(cur))
            cur, end = [], -np.inf
        cur.append(int(i))
        end = max(end, f[i] + half[i])
    if cur:
        groups.append(np.array(cur))
    return groups


def refine_poles(
    frf: FRFSet,
    poles,
    *,
    f_lo_hz: float | None = None,
    f_hi_hz: float | None = None,
    refine=None,
    residuals: bool = True,
    coherence_weights: bool = True,
    window: float = 2.5,
    max_shift: float = 1.0,
    damping_factor: float = 3.0,
    max_evaluations: int = 60,
    passes: int = 4,
    start=None,
) -> RefinedPoles:
    """Refine ``poles`` (rad/s) on the FRFs of ``frf`` in ``f_lo_hz..f_hi_hz`` (see the module doc).

    Each pole is refined on the lines within ``window`` half-power bandwidths (``2 zeta f``) of it,
    together with the poles whose windows overlap its own (refined jointly); every other pole of
    ``poles`` stays in the model as it is, with the upper and lower residuals of the window.  The
    estimate of a mode then rests on the lines around it, whatever band it was found in.
    ``refine`` (boolean mask, default all) selects the poles to refine; the others are kept fixed.
    ``start`` an :class:`~emacorr.ema.lsfd.LSFDResult` of the same FRFs, band, poles and weights
    (its residues and residuals save the first LSFD).
    """
    p0 = np.asarray(poles, dtype=complex).reshape(-1)
    if p0.size == 0:
        raise ParameterError("refine_poles: expected at least one pole, found none")
    if not np.all(np.isfinite(p0)) or np.any(p0.real >= 0):
        raise ParameterError("refine_poles poles: expected finite poles with negative real parts")
    p0 = np.where(p0.imag < 0, np.conj(p0), p0)
    if not (max_shift > 0 and damping_factor > 1 and window > 0):
        raise ParameterError(f"refine_poles: expected window > 0, max_shift > 0 and damping_factor > 1, found "
                             f"{window:g}, {max_shift:g} and {damping_factor:g}")
    free_all = np.ones(p0.size, bool) if refine is None else np.asarray(refine, bool).reshape(-1)
    if free_all.shape != p0.shape:
        raise ParameterError(f"refine_poles refine: expected {p0.size} flags, found {free_all.size}")
    lo = float(frf.frequency_hz[0]) if f_lo_hz is None else float(f_lo_hz)
    hi = float(frf.frequency_hz[-1]) if f_hi_hz is None else float(f_hi_hz)
    band = frf.band(max(lo, np.nextafter(0.0, 1.0)), hi)
    k = FRF_KINDS[band.kind]
    f_all = band.frequency_hz
    n_o, n_i, n_f = band.shape
    h_all = np.asarray(band.data).reshape(n_o * n_i, n_f).T
    wt_all = np.ones(n_f)
    if coherence_weights and band.coherence is not None:
        wt_all = np.sqrt(np.clip(np.mean(band.coherence, axis=(0, 1)), 0.0, 1.0))
    integer_at_least("refine_poles passes", passes, 1)
    out = p0.copy()
    moved = np.zeros(p0.size, bool)
    cost0 = cost = 0.0
    nfev = 0
    idx_free = np.flatnonzero(free_all)
    n_m = p0.size
    exact = np.zeros(n_m, bool)  # already fitting their window to EXACT_COST
    with blas_threads(1):
        # every mode's contribution from one LSFD of the whole band with the poles given (from the second
        # pass on each mode's own window fit gives it: it then rests on the lines around it); with more
        # FRFs than model terms the FRFs are compressed to the combinations that model spans (module doc)
        C, _, _ = _columns(2 * np.pi * f_all, p0, k, residuals)
        Cw = C * wt_all[:, None]
        A = np.vstack([Cw.real, Cw.imag])
        cs = np.linalg.norm(A, axis=0)
        cs = np.where(cs > 0, cs, 1.0)
        if start is not None and start.residues.shape == (n_o, n_i, n_m) and np.allclose(start.modes.poles, p0):
            R = start.residues.reshape(n_o * n_i, n_m).T
            rows = [R.real, R.imag] + ([start.upper.reshape(1, -1), start.lower.reshape(1, -1)] if residuals else [])
            X = np.vstack(rows) * cs[:, None]  # coefficients of the column-scaled basis
        else:
            hw = h_all * wt_all[:, None]
            X = np.linalg.lstsq(A / cs, np.vstack([hw.real, hw.imag]), rcond=None)[0]
        if h_all.shape[1] > X.shape[0]:
            _, sv, Vt = np.linalg.svd(X, full_matrices=False)
            V = Vt[: max(1, int(np.sum(sv > 1e-12 * sv[0])))].T
            h_all, X = h_all @ V, X @ V
        X = (X / cs[:, None])[:2 * n_m]
        for it in range(passes):
            before = out.copy()
            cost_it = 0.0
            skipped = []
            # windows from the current poles: after the first pass they no longer depend on the estimates
            # the band gave (the same modes get the same windows whatever band found them)
            fr = np.abs(out) / (2 * np.pi)
            half = window * 2 * np.maximum(-out.real / np.abs(out), 1e-4) * fr
            C, _, _ = _columns(2 * np.pi * f_all, out, k, residuals)
            # poles refined together: with few FRF columns (cheap) every pole whose window overlaps another's;
            # with many, those within each other's half-power bands (close modes), the others one by one in
            # their own windows with their neighbours' residues free (a large joint window costs more than
            # the rest of the fit there, and many FRFs leave pLSCF little to correct)
            reach = half if h_all.shape[1] <= FEW_COLUMNS else JOINT * half / (2 * window)
            for grp in _clusters(fr[idx_free], reach[idx_free]):
                g = idx_free[grp]
                # (a window reaching past the fitted band is cut at its edge: the data end there)
                a, b = max(lo, float(np.min(fr[g] - half[g]))), min(hi, float(np.max(fr[g] + half[g])))
                sel = (f_all >= a) & (f_all <= b)
                others = np.setdiff1d(np.arange(n_m), g)
                near = others[(fr[others] + NEAR * half[others] >= a) & (fr[others] - NEAR * half[others] <= b)]
                # real equations (2 per line) at least the linear unknowns plus twice the free parameters
                n_need = 2 * (len(g) + len(near)) + (2 if residuals else 0) + 2 * 2 * len(g)
                if 2 * int(sel.sum()) < n_need or not np.all((fr[g] >= a) & (fr[g] <= b)):
                    skipped.extend(g.tolist())
                    continue
                far = np.setdiff1d(others, near)
                h_win = h_all[sel] - C[sel][:, far] @ X[far] - C[sel][:, n_m + far] @ X[n_m + far]
                lam, mv, c0, c1, n, xr, xi = _window_fit(2 * np.pi * f_all[sel], h_win, wt_all[sel], k, residuals,
                                                         p0[g], out[g], out[near], max_shift, damping_factor,
                                                         max_evaluations)
                out[g], moved[g] = np.where(mv, lam, out[g]), moved[g] | mv
                if c0 <= EXACT_COST:
                    exact[g] = True
                X[g], X[n_m + g] = xr, xi
                if it == 0:
                    cost0 += c0
                cost_it, nfev = cost_it + c1, nfev + n
            cost = cost_it
            if np.all(np.abs(out - before) <= PASS_TOL * np.abs(before)):
                break
    notes = []
    kept = np.flatnonzero(free_all & ~moved & ~exact & ~np.isin(np.arange(p0.size), skipped))
    if kept.size:
        notes.append(f"{kept.size} pole(s) kept as estimated (the refinement ran to its bound, onto another pole "
                     f"or did not lower the misfit): " + ", ".join(f"{x:.2f} Hz" for x in fr[kept]))
    if skipped:
        notes.append(f"{len(skipped)} pole(s) not refined (their window of {window:g} half-power bandwidths, cut at "
                     f"the fitted band, holds too few lines or not the pole itself): "
                     + ", ".join(f"{x:.2f} Hz" for x in fr[skipped]))
    return RefinedPoles(out, p0.copy(), moved, cost0, cost, nfev, "; ".join(notes))
