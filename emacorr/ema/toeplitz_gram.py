"""pLSCF's reduced normal matrices by 2-D FFT convolution (the Toeplitz structure, no per-output work).

With ``S_o[r, (s, i)] = c[o, i, p - r + s]`` (the lag sums, see :mod:`.plscf`) and ``K_n = R_n^-1``
(the inverse of the order-``n`` basis matrix), every entry of the order-``n`` Gram matrix is a
quadratic form in the output-summed outer products of the lag sums::

    G_n[(s, i), (s', j)] = sum_o S_o^T R_n^-1 S_o
                         = sum_{a, b <= n} K_n[a, b] C_ij[p + s - a, p + s' - b],
    C_ij[u, v] = sum_o c[o, i, u] c[o, j, v]

a 2-D linear convolution of the (2p+1)-square ``C_ij`` with ``K_n``, read at ``(p + s, p + s')``.
The sum over outputs is done once (``C`` is one symmetric rank-``n_o`` product); what is left per
order is one inverse 2-D FFT of size ``N >= 2n + 1`` (the read-out indices never wrap around, so
the circular convolution of that size is the linear one).  ``K_n = sum_{r <= n} l_r^T l_r`` with
``l_r`` the rows of ``L^-1`` (``R = L L^T``; the leading block of ``L^-1`` is the inverse of the
leading block of ``L``), so its 2-D transform is a running sum of rank-one products of the rows'
1-D transforms, updated from order to order.  The orders are grouped into classes that share one
transform size (the window of ``C`` around lag 0 that the class's highest order needs).

This replaces ``n_o`` triangular solves and rank-``n_o`` updates of ``(p+1) n_i`` columns
(about ``2 n_o n_i^2 p^3`` flops) by about ``n_orders`` FFTs of ``n_i^2 N^2`` points.  It is
as accurate as the direct route only while ``R`` is well conditioned: the convolution adds
``K_n``'s entries before the data cancel them, so its rounding errors grow with ``cond(R)``
(bands that start well above 0 Hz, where the basis is nearly rank-deficient at high orders, see
:func:`.plscf._cholesky_jittered`).
:func:`well_conditioned` decides; the caller falls back to the direct route otherwise.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as _fft
import scipy.linalg as sla

__all__ = ["MAX_CONDITION", "fft_grams", "inverse_factor", "well_conditioned"]

#: largest ``R[0, 0] trace(R^-1)`` (within a factor p + 1 of cond(R) either way: R's diagonal is
#: constant) for which the FFT route is taken.  Measured relative difference of G from the direct
#: route on the benchmark's FRFs: 1e-15 at 2e2 (full arc), 4e-13 at 4e5, 5e-11 at 2e7, 6e-6 at
#: 2e12 (about 1e-18 times it once it exceeds 1e3); at this limit about 1e-14.
MAX_CONDITION = 1e4

#: a class of orders shares one transform size; a new class starts when the next order exceeds
#: this factor times the class's first order (and at least _CLASS_MIN_SPAN orders above it)
_CLASS_GROWTH = 1.3
_CLASS_MIN_SPAN = 12


def inverse_factor(L: np.ndarray) -> np.ndarray:
    """``L^-1`` of the lower-triangular Cholesky factor ``L`` (one triangular solve)."""
    return sla.solve_triangular(L, np.eye(len(L)), lower=True, check_finite=False)


def well_conditioned(L: np.ndarray, Linv: np.ndarray) -> bool:
    """Whether the FFT route keeps the direct route's accuracy for the basis matrix ``R = L L^T``
    (``R[0, 0] trace(R^-1) <= MAX_CONDITION``; ``R[0, 0] = L[0, 0]^2`` and ``trace(R^-1)`` is the
    squared Frobenius norm of ``L^-1``)."""
    kappa = float(L[0, 0]) ** 2 * float(np.einsum("ij,ij->", Linv, Linv))
    return bool(np.isfinite(kappa) and kappa <= MAX_CONDITION)


def _classes(want: list[int]) -> list[list[int]]:
    """Split the ascending orders into runs that share one transform size."""
    out: list[list[int]] = []
    for n in want:
        if out and n <= max(_CLASS_GROWTH * out[-1][0], out[-1][0] + _CLASS_MIN_SPAN):
            out[-1].append(n)
        else:
            out.append([n])
    return out


def fft_grams(c: np.ndarray, Linv: np.ndarray, want: list[int]):
    """Yield (n, G_n) for the ascending orders ``want``: the full symmetric ((n+1) n_i)-square
    ``sum_o S_o^T R_n^-1 S_o`` (see the module doc), ``c`` the (n_o, n_i, 2p+1) lag sums -Re s,
    ``Linv`` the inverse Cholesky factor of the highest-order ``R``."""
    n_o, n_i, nl = c.shape
    p = (nl - 1) // 2
    flat = c.reshape(n_o, n_i * nl)
    # C[i, j, u, v] = sum_o c[o, i, u] c[o, j, v]: one symmetric product over the outputs
    C = (flat.T @ flat).reshape(n_i, nl, n_i, nl).transpose(0, 2, 1, 3)
    for cls in _classes(want):
        m = cls[-1]
        N = _fft.next_fast_len(2 * m + 1, real=True)
        Ch = _fft.rfft2(C[:, :, p - m : p + m + 1, p - m : p + m + 1], s=(N, N))
        lh = _fft.fft(Linv[: m + 1, : m + 1], n=N, axis=1)  # row r: transform of l_r (full axis)
        lh_half = lh[:, : N // 2 + 1]
        Kh = np.zeros((N, N // 2 + 1), complex)  # 2-D transform of K_n on the half spectrum
        start = 0
        for n in cls:
            Kh += lh[start : n + 1].T @ lh_half[start : n + 1]
            start = n + 1
            # the inverse transform of the rows and columns that are read only (m..m+n)
            Z = _fft.ifft(Ch * Kh, axis=-2)[:, :, m : m + n + 1]
            Y = _fft.irfft(Z, n=N, axis=-1)[..., m : m + n + 1]
            g = Y.transpose(2, 0, 3, 1).reshape((n + 1) * n_i, (n + 1) * n_i)
            yield n, 0.5 * (g + g.T)
