"""Poly-reference least-squares complex frequency-domain estimator (pLSCF, "PolyMAX").

Model (right matrix fraction, one row per output ``o``)::

    H_o(w) = N_o(w) D(w)^-1,   N_o(w) = sum_r z^r b_or,   D(w) = sum_r z^r A_r,
    z = exp(j w dt),           dt = 1 / (2 f_hi)

with real coefficients (``b_or`` 1 x n_i, ``A_r`` n_i x n_i).  The linearised
equation error ``N_o - H_o D`` is minimised in the least-squares sense.  The
numerator coefficients are eliminated per output, which leaves the reduced
normal matrix of the denominator::

    M = sum_o (T_o - S_o^T R^-1 S_o)

Because the basis functions ``z^r`` have unit modulus, ``R``, ``S_o`` and
``T_o`` are (block) Toeplitz: every entry is a sum over frequency lines of
``z^(s-r)`` times ``1``, ``-H_o`` or ``H_o^H H_o``.  These sums are computed
once for the highest order as one matrix product ``E @ H`` (``E`` holds
``z^d`` for ``d = -p..p``; only their real parts enter, one real inverse FFT per
row).  Two routes give ``sum_o S_o^T R_n^-1 S_o`` for every order ``n``:

* while ``R`` is well conditioned (a band that reaches down towards 0 Hz, where the
  basis is nearly orthogonal), the Toeplitz structure: every entry is a 2-D
  convolution of the output-summed products of the lag sums with ``R_n^-1``, one
  inverse 2-D FFT per order and no per-output work (:mod:`.toeplitz_gram`);
* otherwise the Cholesky factor of the order-``n`` ``R``, the leading block of the
  highest-order factor: ``S_o^T R^-1 S_o`` for *every* lower order is a leading
  sub-block of a running sum of rank-``n_o`` updates ``Q_r^T Q_r`` with
  ``Q = L^-1 S``, one triangular solve and one symmetric rank-n_o update (BLAS syrk)
  per row for all outputs and all orders; two worker threads share the outputs.

Either way each order's Gram block is handed over as soon as it is done (from a
worker thread); a further thread solves the order's denominator and the calling
thread finds its poles, so the per-order work overlaps the Gram work.  With one reference the per-order roots
come from Aberth iteration seeded by the previous order (companion eigenvalues
as fallback; :mod:`.roots`).

The highest denominator coefficient is constrained to the identity; the
remaining ones come from a symmetric solve (never an explicit inverse).  The
poles are the eigenvalues of the block companion matrix of ``D^T``,
``s = ln(z) / dt``; the first block of each eigenvector is the participation
vector of the mode.

Reference: B. Peeters, H. Van der Auweraer, P. Guillaume, J. Leuridan, "The
PolyMAX frequency-domain method: a new standard for modal parameter
estimation?", Shock and Vibration 11 (2004) 395-409 (method only; the code is
written from the equations above).
"""

from __future__ import annotations

import queue
import threading
import warnings
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import scipy.fft as _fft
import scipy.linalg as sla
from scipy.linalg.blas import dgemm as gemm
from scipy.linalg.blas import dsyrk as syrk
from scipy.linalg.blas import dtrsm as trsm

from .._blas import blas_threads
from .._progress import progress
from ..errors import DimensionError, EmacorrWarning, ParameterError, SolverError
from ..frf import FRFSet
from .roots import scalar_roots as _scalar_roots
from .toeplitz_gram import fft_grams, inverse_factor, well_conditioned

__all__ = ["PoleEstimates", "check_frf_data", "plscf"]


@dataclass(frozen=True, eq=False)
class PoleEstimates:
    """Poles of every model order of one pLSCF run.

    Attributes
    ----------
    orders : (n_orders,) model orders (polynomial degree of the denominator).
    poles : tuple, one (n_p,) complex array per order: physical poles in rad/s
        (upper half plane, stable, inside the band), sorted by frequency.
    participation : tuple, one (n_i, n_p) complex array per order: unit-norm
        participation vectors.
    f_lo_hz, f_hi_hz : the band that was fitted.
    n_references : number of reference DOFs.
    dt_s : sampling time of the z-domain model (1 / (2 f_hi)).
    """

    orders: np.ndarray
    poles: tuple
    participation: tuple
    f_lo_hz: float
    f_hi_hz: float
    n_references: int
    dt_s: float

    def __len__(self) -> int:
        return len(self.orders)

    def frequency_hz(self, k: int) -> np.ndarray:
        """Undamped natural frequencies of order index ``k``."""
        return np.abs(self.poles[k]) / (2 * np.pi)

    def damping_ratio(self, k: int) -> np.ndarray:
        p = self.poles[k]
        return -p.real / np.abs(p)

    def flat(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(order, pole, participation (n, n_i), index-within-order) of all poles, concatenated."""
        if not self.orders.size:
            return np.zeros(0, int), np.zeros(0, complex), np.zeros((0, self.n_references), complex), np.zeros(0, int)
        order = np.concatenate([np.full(len(p), o) for o, p in zip(self.orders, self.poles)])
        poles = np.concatenate(self.poles)
        part = np.concatenate([l.T for l in self.participation], axis=0)
        idx = np.concatenate([np.arange(len(p)) for p in self.poles])
        return order.astype(int), poles, part, idx


def check_frf_data(frf: FRFSet, *, what: str = "FRF set") -> None:
    """Refuse FRFs that cannot be fitted: NaN/inf, all-zero data, or single rows all zero."""
    _check_data(frf.data, frf.name or what, frf, stacklevel=4)


def _check_data(d: np.ndarray, name: str, frf: FRFSet, *, stacklevel: int = 3) -> None:
    """:func:`check_frf_data` of the (n_o, n_i, n_f) data ``d`` (for example a band of ``frf.data``,
    a view) with the DOF labels of ``frf``; the warning points ``stacklevel`` frames up."""
    if d.size == 0:
        raise DimensionError(f"{name}: holds no FRF lines")
    if not np.all(np.isfinite(d)):
        raise ParameterError(f"{name}: FRF data contain NaN or inf; expected finite values")
    nonzero = d != 0  # |d| > 0 for finite d, without the square roots
    if not np.any(nonzero):
        raise ParameterError(f"{name}: every FRF is zero in the band; nothing to fit")
    zero_rows = ~np.any(nonzero, axis=2)
    if np.any(zero_rows):
        o, i = np.nonzero(zero_rows)
        pairs = [f"{frf.responses.labels()[a]}/{frf.references.labels()[b]}" for a, b in zip(o[:5], i[:5])]
        warnings.warn(
            f"{name}: {int(zero_rows.sum())} FRF(s) are zero in the band ({', '.join(pairs)}"
            f"{' ...' if zero_rows.sum() > 5 else ''}); they carry no information",
            EmacorrWarning,
            stacklevel=stacklevel,
        )


def _lag_sums(x: np.ndarray, theta: np.ndarray, p: int) -> np.ndarray:
    """Re sum_k exp(j d theta_k) x[..., k] for d = -p..p, shape (..., 2p+1), real (the normal
    equations only use the real parts: the coefficients are real).

    When the lines sit on an integer grid of the z-domain circle (theta_k = 2 pi m_k / M,
    which holds for an evenly spaced axis that is a multiple of df from 0 Hz) this is one
    inverse FFT of length M per row: a real one (half the work) when every line lies on the upper
    half circle (m_k <= M / 2, always so for plscf's theta = pi f / f_hi), read as the Hermitian
    extension of x; otherwise an explicit n_f x (2p+1) product.
    """
    n_f = x.shape[-1]
    d = np.arange(-p, p + 1)
    if n_f > 2:
        dth = theta[1] - theta[0]
        M = 2 * np.pi / dth
        m = theta / dth
        Mi, mi = int(round(M)), np.rint(m).astype(np.int64)
        if (abs(M - Mi) < 1e-6 and np.allclose(m, mi, atol=1e-6, rtol=0) and Mi >= 2 * p + 1
                and mi.min() >= 0 and mi.max() < Mi):
            step = mi[0] + np.arange(n_f)
            at = slice(int(mi[0]), int(mi[0]) + n_f) if np.array_equal(mi, step) else mi
            if mi.max() <= Mi // 2:
                # irfft of the half spectrum X (norm="forward": unscaled) is
                # X_0 + 2 sum_{0 < m < M/2} Re(X_m w^qm) + X_{M/2} (-1)^q (real parts of both ends only)
                buf = np.zeros(x.shape[:-1] + (Mi // 2 + 1,), dtype=complex)
                buf[..., at] = x
                y = _fft.irfft(buf, n=Mi, axis=-1, norm="forward", workers=_WORKERS)[..., d % Mi]
                y += buf[..., :1].real
                if Mi % 2 == 0:
                    y += buf[..., -1:].real * np.where(d % 2 == 0, 1.0, -1.0)
                return 0.5 * y
            buf = np.zeros(x.shape[:-1] + (Mi,), dtype=complex)
            buf[..., at] = x
            # y[q] = sum_k x_k exp(+2 pi j q m_k / M): the unscaled inverse transform (norm="forward")
            y = _fft.ifft(buf, axis=-1, norm="forward", overwrite_x=True, workers=_WORKERS)
            return np.ascontiguousarray(y[..., d % Mi].real)
    e = np.exp(1j * np.outer(theta, d))
    return np.real(x @ e)


def _normal_blocks(h: np.ndarray, theta: np.ndarray, p: int, weights: np.ndarray | None, scale: float = 1.0):
    """Toeplitz generators for the highest order ``p``, of the data ``h / scale``.

    h: (n_o, n_i, n_f) complex, theta: (n_f,) = w dt.
    Returns the real parts r (2p+1,), s (n_o, n_i, 2p+1), t (n_i, n_i, 2p+1) of the lag sums,
    indexed on the last axis by d + p for d = -p..p (the lag s - r).
    """
    n_o, n_i, n_f = h.shape
    w2 = np.ones(len(theta)) if weights is None else weights**2
    r = _lag_sums(w2.astype(complex), theta, p)
    s = _lag_sums(h if weights is None else h * w2[None, None, :], theta, p)
    s /= scale
    # sum over outputs of conj(H_oi) H_oj w_k^2 per line, then the lag sums
    if n_i == 1:  # sum_o |H_o|^2: the real and imaginary parts dotted with themselves, no copy of h
        hv = np.ascontiguousarray(h).view(float).reshape(n_o, 2 * n_f)
        hh = np.einsum("ok,ok->k", hv, hv).reshape(n_f, 2).sum(axis=1).astype(complex)[None, None, :]
    else:
        hh = np.einsum("oik,ojk->ijk", np.conj(h), h)
    if weights is not None:
        hh *= w2
    t = _lag_sums(hh, theta, p)
    t /= scale * scale
    return r, s, t


def plscf(
    frf: FRFSet,
    *,
    f_lo_hz: float | None = None,
    f_hi_hz: float | None = None,
    orders: Iterable[int] | int = 40,
    weights: np.ndarray | None = None,
) -> PoleEstimates:
    """Estimate poles and participation vectors for a range of model orders.

    Parameters
    ----------
    frf : the FRFs (any kind; the kind only matters for the mode shapes).
    f_lo_hz, f_hi_hz : the band; default the whole axis.  Poles outside it are dropped.
    orders : the model orders (denominator degrees) to solve, or one int ``p``
        meaning ``1..p``.  The normal equations are built once for the largest.
    weights : optional (n_f_band,) real weights per line (for example the
        mean coherence); default unit weights.

    Raises
    ------
    ParameterError for a band outside the data, NaN/zero FRFs, a bad order
    list or too few lines for the highest order.
    """
    f_all = frf.frequency_hz
    lo = float(f_all[0]) if f_lo_hz is None else float(f_lo_hz)
    hi = float(f_all[-1]) if f_hi_hz is None else float(f_hi_hz)
    if not hi > lo:
        raise ParameterError(f"plscf band: expected f_hi_hz > f_lo_hz, found {lo:g}..{hi:g} Hz")
    if hi <= 0:
        raise ParameterError(f"plscf band: expected f_hi_hz > 0 Hz, found {hi:g}")
    if lo > f_all[-1] or hi < f_all[0]:
        raise ParameterError(
            f"plscf band {lo:g}..{hi:g} Hz lies outside the data of {frf.name or 'the FRF set'} "
            f"({f_all[0]:g}..{f_all[-1]:g} Hz)"
        )
    lines = frf.band_lines(lo, hi)
    h = np.asarray(frf.data)[..., lines]  # a view: the band is read, never copied as an FRFSet
    _check_data(h, frf.name or "FRF set", frf)
    if isinstance(orders, (int, np.integer)):
        orders = range(1, int(orders) + 1)
    ords = np.unique(np.asarray(list(orders), dtype=int))
    if ords.size == 0 or ords.min() < 1:
        raise ParameterError(f"plscf orders: expected positive integers, found {list(ords)}")
    p = int(ords.max())
    _n_o, n_i, n_f = h.shape
    # each output has (p+1) n_i real numerator unknowns and 2 n_f n_i real equations; asking
    # for n_f >= p + 1 keeps every output at least twice overdetermined
    if n_f < p + 1:
        raise ParameterError(
            f"plscf: {n_f} frequency lines in {lo:g}..{hi:g} Hz are too few for model order {p} "
            f"(need at least {p + 1}); lower --max-order or widen the band"
        )
    if weights is not None:
        weights = np.asarray(weights, dtype=float).reshape(-1)
        if weights.shape != (n_f,) or not np.all(np.isfinite(weights)) or np.any(weights < 0):
            raise ParameterError(f"plscf weights: expected {n_f} finite non-negative values, found shape {weights.shape}")
    dt = 1.0 / (2.0 * hi)
    theta = 2 * np.pi * frf.frequency_hz[lines] * dt
    # scale the data to unit RMS: the poles do not change, the normal matrix is better scaled
    scale = float(np.sqrt(_sum_sq(h) / h.size))

    with blas_threads(1):
        T, G = _reduced_normal_stream(h, theta, p, weights, ords, scale)
        by_order = _per_order([int(n) for n in ords], T, G, n_i, dt, 2 * np.pi * lo, 2 * np.pi * hi)
    kept = sorted(by_order)
    out_poles = [by_order[n][0] for n in kept]
    out_part = [by_order[n][1] for n in kept]
    return PoleEstimates(
        orders=np.asarray(kept, dtype=int),
        poles=tuple(out_poles),
        participation=tuple(out_part),
        f_lo_hz=lo,
        f_hi_hz=hi,
        n_references=n_i,
        dt_s=dt,
    )


def _sum_sq(h: np.ndarray) -> float:
    """sum |h|^2 of complex ``h``: its real and imaginary parts dotted with themselves when the last
    axis is contiguous (no temporary), otherwise from the parts."""
    if h.strides[-1] == h.itemsize:
        hv = h.view(h.real.dtype)
        return float(np.einsum("...k,...k->...", hv, hv).sum())
    return float(np.sum(h.real**2 + h.imag**2))


def _cholesky_jittered(R: np.ndarray) -> np.ndarray:
    """Cholesky factor of R, or of R + eps I with the smallest eps (1e-14 .. 1e-8 of its mean diagonal)
    that makes it positive definite.

    On a band narrower than the whole z-circle arc [0, pi], the basis z^0..z^p is numerically
    rank-deficient at high orders (about a fraction (1 - arc / pi) of its directions vanish).  Those
    directions only carry numerator coefficients that no line can see: S = X^H Y lies in the
    range of X^H, so S^T (R + eps I)^-1 S tends to S^T R^+ S and the denominator is unaffected.
    The regularised R keeps its leading blocks R_n + eps I, so every order sees the same eps.
    """
    try:
        return np.linalg.cholesky(R)
    except np.linalg.LinAlgError:
        pass
    scale = float(np.mean(np.diag(R)))
    for eps in 10.0 ** np.arange(-14, -7):
        try:
            return np.linalg.cholesky(R + eps * scale * np.eye(len(R)))
        except np.linalg.LinAlgError:
            continue
    raise SolverError("plscf: the basis matrix is not positive definite even with regularisation")


def _reduced_normal_matrices(h, theta, p, weights, lo, hi, ords):
    """T ((p+1) n_i square) and the running sums G[n] of S^T R^-1 S (see the module doc), as a dict."""
    T, stream = _reduced_normal_stream(h, theta, p, weights, ords)
    return T, dict(stream)


def _reduced_normal_stream(h, theta, p, weights, ords, scale=1.0):
    """T and an iterator of (n, G_n) in ascending order n, produced while it is consumed, of the
    data ``h / scale``.

    With a well-conditioned basis matrix (:func:`.toeplitz_gram.well_conditioned`) the FFT route
    on one worker thread (:func:`.toeplitz_gram.fft_grams`); otherwise two worker threads (the machine has two cores; BLAS itself runs one thread) each take half
    the outputs: build their S, solve and accumulate block by block and hand over each order's
    Gram block as soon as its rows are done, so the caller's per-order work (Python-heavy root
    finding) overlaps the workers' BLAS calls (which release the GIL).  The halves' blocks are
    summed in a fixed order: the numbers do not depend on the timing.
    """
    n_o, n_i, _ = h.shape
    r, s, t = _normal_blocks(h, theta, p, weights, scale)
    np1 = p + 1
    lag = np.arange(np1)[None, :] - np.arange(np1)[:, None] + p  # [r, s] -> index of s - r
    R = r[lag]  # (p+1, p+1), symmetric Toeplitz, positive definite
    L = np.asfortranarray(_cholesky_jittered(R))
    # S_o[r, (s, i)] = -Re s[o, i, s - r + p]: row r of every S_o is the window p-r .. 2p-r of the lags
    c = -s  # (n_o, n_i, 2p+1)
    K = np1 * n_i
    want = sorted({int(n) for n in ords})
    # T[(r, i), (s, j)] = Re t[s - r, i, j]
    T = np.moveaxis(t, 2, 0)[lag]  # (p+1, p+1, n_i, n_i)
    T = np.transpose(T, (0, 2, 1, 3)).reshape(K, K)
    Linv = inverse_factor(L)
    if well_conditioned(L, Linv):  # the sum over outputs once, one 2-D FFT per order
        grams = fft_grams(c, Linv, want)
        return T, (_threaded(grams) if _WORKERS >= 2 else grams)
    parts = [c[a:b] for a, b in _halves(n_o)]
    if len(parts) == 1:
        sources = [_running_gram(L, parts[0], K, want, n_i)]
    else:
        sources = [_threaded(_running_gram(L, part, K, want, n_i)) for part in parts]
    return T, _combine(sources, want)


_DONE = object()


def _threaded(gen):
    """Start generator ``gen`` on a daemon thread now; return an iterator over its items
    (re-raising its exception in the consumer)."""
    q: queue.Queue = queue.Queue()

    def work():
        try:
            for item in gen:
                q.put((True, item))
        except BaseException as exc:  # noqa: BLE001 - handed to the consumer
            q.put((False, exc))
            return
        q.put((True, _DONE))

    threading.Thread(target=work, daemon=True, name="plscf-gram").start()

    def items():
        while True:
            ok, item = q.get()
            if not ok:
                raise item
            if item is _DONE:
                return
            yield item

    return items()


def _combine(sources, want):
    """Sum the halves' upper-triangular blocks order by order and mirror them: (n, G_n)."""
    for n in want:
        g = None
        for src in sources:
            k, blk = next(src)
            if k != n:  # pragma: no cover - a programming error, not a data condition
                raise SolverError(f"plscf: internal order mismatch ({k} != {n})")
            g = blk if g is None else g + blk
        g += g.T.copy()  # upper triangle (zero below) mirrored
        g[np.diag_indices_from(g)] *= 0.5  # the diagonal was doubled exactly
        yield n, g


#: worker threads for the output halves of the Gram work and for the FFT lag sums (1 = serial)
_WORKERS = 2


def _halves(n: int) -> list[tuple[int, int]]:
    if n < 8 or _WORKERS < 2:
        return [(0, n)]
    h = n // 2
    return [(0, h), (h, n)]


def _build_s(c: np.ndarray) -> np.ndarray:
    """S[r, o, (s, i)] = c[o, i, p - r + s] as a C-contiguous (p+1, n_o * (p+1) n_i) array."""
    np1 = (c.shape[2] + 1) // 2
    win = np.lib.stride_tricks.sliding_window_view(c, np1, axis=2)  # (n_o, n_i, p+1 [start a], p+1 [s])
    # r = p - a
    return np.ascontiguousarray(win[:, :, ::-1, :].transpose(2, 0, 3, 1)).reshape(np1, -1)


#: row block of the blocked triangular solve (measured: 64..100 is about 25 % faster than one
#: dtrsm of all 201 rows; most of the work becomes dgemm)
_TRSM_BLOCK = 64


def _trsm_block(L: np.ndarray, X: np.ndarray, b0: int, b1: int) -> None:
    """Columns b0..b1-1 of X <- X L^-T, in place, given that the columns < b0 are done.

    X is Fortran-ordered (a column block is contiguous), L lower triangular:
    X_b <- (X_b - X_{<b} L_{b,<b}^T) L_bb^-T, one dgemm and one small dtrsm; the same arithmetic
    as one dtrsm up to the order of the sums.
    """
    Xb = X[:, b0:b1]
    if b0:
        Xb = gemm(-1.0, X[:, :b0], L[b0:b1, :b0], beta=1.0, c=Xb, trans_b=1, overwrite_c=1)
    Xb = trsm(1.0, L[b0:b1, b0:b1], Xb, side=1, lower=1, trans_a=1, diag=0, overwrite_b=1)
    if not np.shares_memory(Xb, X):  # pragma: no cover - a BLAS wrapper that copied
        X[:, b0:b1] = Xb


def _running_gram(L: np.ndarray, c: np.ndarray, K: int, want: list[int], n_i: int):
    """Yield (n, leading block of sum_{r <= n} Q_r^T Q_r) for the orders n in ``want`` (ascending),
    Q = L^-1 S.

    ``c`` is the (n_o_part, n_i, 2p+1) slice of the lag sums -Re s of some outputs; S is built
    from it (:func:`_build_s`, rows r, columns (o, s, i)) and Q_r is the (n_o_part, K) slice of
    row r of Q.  Yields the UPPER triangles only, zero below (the consumer mirrors them).

    Q = L^-1 S is a triangular solve from the right on S^T, which is S's own memory read in
    Fortran order (S^T L^-T = Q^T; no copy, solved in place), blocked by rows of Q
    (:func:`_trsm_block`).  The sum over outputs is a symmetric rank-k update (BLAS ``dsyrk``)
    of the upper triangle per run of rows between two requested orders (rows r0..r1 of Q are
    contiguous: one update with k = (r1 - r0 + 1) n_o), done as soon as those rows are solved.
    """
    S = _build_s(c)
    np1 = S.shape[0]
    n_op = c.shape[0]
    X = S.T  # (n_op K, p+1), Fortran order; becomes Q^T in place
    Q = X.T.reshape(np1, n_op, K)
    acc = np.zeros((K, K), order="F")
    start = 0
    pending = list(want)  # ascending; rows beyond the highest requested order are never needed
    for b0 in range(0, np1, _TRSM_BLOCK):
        if not pending:
            break
        b1 = min(np1, b0 + _TRSM_BLOCK)
        _trsm_block(L, X, b0, b1)
        while pending and pending[0] < b1:
            k = pending.pop(0)
            if k >= start:
                acc = syrk(1.0, Q[start : k + 1].reshape(-1, K).T, beta=1.0, c=acc, trans=0, lower=0, overwrite_c=1)
                start = k + 1
            m = (k + 1) * n_i
            yield k, acc[:m, :m].copy()  # upper triangle; syrk never writes the (zero) lower one


def _per_order(ords, T, G, n_i, dt, w_lo, w_hi) -> dict:
    """Solve every order (ascending) from the sub-blocks of T and G: {order: (poles, part)}.

    ``G`` is a dict {n: G_n} or an iterator of (n, G_n) in ascending order (consumed as it is
    produced, see :func:`_reduced_normal_stream`); an iterator's denominators are solved on a
    thread of their own (:func:`_denominators`, LAPACK releases the GIL), ahead of the roots.

    With one reference the poles are the roots of a scalar polynomial; they are found by Aberth
    iteration started from the previous order's roots (O(n^2) per step instead of the O(n^3)
    companion eigenproblem), falling back to the companion eigenvalues whenever it does not
    converge (:func:`.roots.scalar_roots`).  With several references the block companion
    eigenproblem gives the poles and the participation vectors.
    """
    ords = sorted(int(n) for n in ords)
    if isinstance(G, dict):
        denoms = _denominators(iter(sorted(G.items())), T, n_i)
    else:
        denoms = _threaded(_denominators(G, T, n_i))
    return _solve_chain(ords, denoms, n_i, dt, w_lo, w_hi)


def _denominators(stream, T, n_i):
    """(n, A_0..A_{n-1}) for each (n, G_n) of ``stream``: M = T_n - G_n symmetrised, then
    :func:`_solve_denominator`."""
    for n, g in stream:
        m = (n + 1) * n_i
        M = T[:m, :m] - g
        M = 0.5 * (M + M.T)
        yield n, _solve_denominator(M, n, n_i)


def _solve_chain(ords, denoms, n_i, dt, w_lo, w_hi) -> dict:
    """Orders ``ords`` (ascending) one after the other; the roots of one seed the next.

    ``denoms`` yields (n, denominator coefficients) for exactly these orders, ascending.
    """
    out = {}
    prev = None
    for n in progress(ords, desc="pLSCF orders", unit="order"):
        k, a_free = next(denoms)
        if k != n:  # pragma: no cover - a programming error, not a data condition
            raise SolverError(f"plscf: internal order mismatch ({k} != {n})")
        if n_i == 1:
            z = _scalar_roots(a_free[:, 0], prev)
            prev = z
            part = np.ones((1, len(z)), complex)
            with np.errstate(divide="ignore", invalid="ignore"):
                poles = np.log(z) / dt
            ok = np.isfinite(poles)
            poles, part = poles[ok], part[:, ok]
        else:
            poles, part = _companion_poles(a_free, n, n_i, dt)
        w = np.abs(poles)
        # oscillating (not real: overdamped roots carry no mode), stable, inside the band
        keep = (poles.imag > 1e-9 * w) & (poles.real < 0) & (w >= w_lo) & (w <= w_hi)
        poles, part = poles[keep], part[:, keep]
        order_idx = np.argsort(np.abs(poles), kind="stable")
        out[int(n)] = (poles[order_idx], part[:, order_idx])
    return out


def _solve_denominator(M: np.ndarray, n: int, n_i: int) -> np.ndarray:
    """Denominator coefficients A_0..A_{n-1} (stacked (n n_i, n_i)) with A_n = I."""
    k = n * n_i
    A = M[:k, :k]
    b = -M[:k, k:]
    # LU with pivoting (numpy raises only on exact singularity and never warns, which keeps this
    # safe in worker threads); noise-free data make M nearly singular at excess orders while the
    # physical poles stay right
    try:
        x = np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        x = None
    if x is None or not np.all(np.isfinite(x)):
        x = sla.lstsq(A, b, check_finite=False)[0]
    return x


def _companion_poles(a_free: np.ndarray, n: int, n_i: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (as s = ln z / dt) and participation vectors of the block companion of D^T."""
    k = n * n_i
    C = np.zeros((k, k))
    if n > 1:
        C[: k - n_i, n_i:] = np.eye(k - n_i)
    # last block row: -[A_0^T, A_1^T, ..., A_{n-1}^T]
    C[k - n_i :, :] = -a_free.reshape(n, n_i, n_i).transpose(0, 2, 1).transpose(1, 0, 2).reshape(n_i, k)
    if n_i == 1:  # the participation "vector" is the scalar 1: eigenvalues only
        z = np.linalg.eigvals(C)
        V = np.ones((1, len(z)), complex)
    else:
        z, V = np.linalg.eig(C)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(z) / dt
    ok = np.isfinite(s)
    s, V = s[ok], V[:, ok]
    part = V[:n_i, :]
    nrm = np.linalg.norm(part, axis=0)
    part = part / np.where(nrm > 0, nrm, 1.0)[None, :]
    return s, part
