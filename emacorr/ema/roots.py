"""Roots of the single-reference pLSCF denominator: Aberth iteration seeded by the previous order.

With one reference the poles of order ``n`` are the roots of a real monic polynomial of degree
``n``.  :func:`scalar_roots` finds them by simultaneous (Jacobi-style) Aberth steps started from
the roots of the previous solved order plus new points on a circle (O(n^2) per step instead of
the O(n^3) companion eigenproblem); it falls back to the companion-matrix eigenvalues
(:func:`companion_roots`, LAPACK) whenever the iteration does not converge or two estimates
collapse onto one root.

The Newton ratios ``p / p'`` are blocked Horner sums (:func:`newton_ratios`): inside the unit
circle in powers of ``z``, outside in powers of ``w = 1 / z`` with the reversed polynomial (no
overflow), for all points in one matrix product.
"""

from __future__ import annotations

import numpy as np

__all__ = ["companion_roots", "direct_radius", "newton_ratios", "ratio_weights", "scalar_roots"]

#: block length of the blocked Horner evaluation in :func:`newton_ratios`
HORNER_BLOCK = 16
#: below this degree the companion eigenvalues are cheaper than the Aberth steps (measured: LAPACK
#: 0.1 ms at degree 20, 0.5 ms at 50, 4 ms at 100; Aberth about 0.5 ms up to 50, 0.9 ms at 100)
EIG_BELOW = 48


def companion_roots(c: np.ndarray) -> np.ndarray:
    """Roots of z^n + c[n-1] z^(n-1) + ... + c[0] as companion-matrix eigenvalues (LAPACK dgeev)."""
    n = len(c)
    C = np.zeros((n, n))
    if n > 1:
        C[:-1, 1:] = np.eye(n - 1)
    C[-1, :] = -c
    return np.linalg.eigvals(C)


def ratio_weights(c_full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real coefficients of p, p', q and q' for :func:`newton_ratios`, q(w) = w^n p(1/w).

    ``(Wf, Wb, Wp)``: ``Wf`` (4, n + 1), row k the coefficients of the powers 0..n of p (k = 0),
    p' (1), q (2) and q' (3); ``Wb`` the same blocked, (4 nb, B) with B = ``HORNER_BLOCK`` and
    nb = ceil((n + 1) / B): row 4 j + k holds the coefficients of the powers jB .. jB+B-1, zero
    padded; ``Wp`` the rows of p and p' of ``Wb`` only (2 nb, B).
    """
    n = len(c_full) - 1
    B = HORNER_BLOCK
    nb = -(-(n + 1) // B)
    k = np.arange(1, n + 1)
    W = np.zeros((4, nb * B))
    rev = c_full[::-1]
    W[0, : n + 1] = c_full
    W[1, :n] = k * c_full[1:]
    W[2, : n + 1] = rev
    W[3, :n] = k * rev[1:]
    blocked = W.reshape(4, nb, B).transpose(1, 0, 2)
    return (np.ascontiguousarray(W[:, : n + 1]), np.ascontiguousarray(blocked.reshape(nb * 4, B)),
            np.ascontiguousarray(blocked[:, :2].reshape(nb * 2, B)))


def _powers(b: np.ndarray, k: int) -> np.ndarray:
    """(k, m) array of b^0 .. b^(k-1) (by doubling: about log2 k array products)."""
    out = np.empty((k, len(b)), dtype=complex)
    out[0] = 1.0
    if k > 1:
        out[1] = b
    h, bp = 2, b
    while h < k:
        bp = bp * bp  # b^h
        e = min(2 * h, k)
        np.multiply(out[: e - h], bp, out=out[h:e])
        h = e
    return out


def _real_times(W: np.ndarray, P: np.ndarray) -> np.ndarray:
    """W @ P for real W (a, b) and complex C-contiguous P (b, m), as one real product."""
    m = P.shape[1]
    return (W @ P.view(float)).view(complex).reshape(W.shape[0], m)


#: at most this many points times (degree + 1): plain powers (one cumulative product) instead of
#: the blocked sums, whose fixed cost dominates for the few points of the last iterations
_DIRECT = 1600


def newton_ratios(W: tuple[np.ndarray, np.ndarray, np.ndarray], z: np.ndarray, n: int,
                  inside: np.ndarray | None = None) -> np.ndarray:
    """p(z) / p'(z) for the degree-``n`` polynomial whose :func:`ratio_weights` are ``W``.

    For the points ``inside`` (default ``|z| <= 1``; any radius within which the powers cannot
    overflow, see :func:`direct_radius`) powers of z are used directly; for the others those of
    w = 1/z: with q(w) = w^n p(1/w), p / p' = z q / (n q - w q') (the same accuracy: the
    evaluation's condition number is that of p).  The sums are blocked Horner sums: one matrix
    product with the powers b^0 .. b^(B-1) gives every block's partial sums of (p, p') [and
    (q, q')], which are then summed with the powers of b^B; for few points all powers b^0 .. b^n
    and one product.
    """
    Wf, Wb, Wp = W
    m = len(z)
    if inside is None:
        inside = np.abs(z) <= 1.0
    all_in = bool(inside.all())
    b = z if all_in else np.where(inside, z, 1.0 / z)
    if m * (n + 1) <= _DIRECT:
        P = np.empty((n + 1, m), dtype=complex)
        P[0] = 1.0
        P[1:] = b
        np.cumprod(P, axis=0, out=P)
        vd = _real_times(Wf[:2] if all_in else Wf, P)
    else:
        Wk = Wp if all_in else Wb
        B = Wk.shape[1]
        k = 2 if all_in else 4
        nb = Wk.shape[0] // k
        pb = _powers(b, B)
        Y = _real_times(Wk, pb).reshape(nb, k, m)  # block partial sums
        vd = np.einsum("jkm,jm->km", Y, _powers(pb[-1] * b, nb)) if nb > 1 else Y[0]
    if all_in:
        return vd[0] / vd[1]
    return np.where(inside, vd[0] / vd[1], z * vd[2] / (n * vd[2] - b * vd[3]))


def direct_radius(c_full: np.ndarray) -> float:
    """A radius (at least 1) within which p(z) = sum c_full[k] z^k and p'(z) are summed in powers of
    z without overflow: (n + 1) n max|c| r^n <= 1e250."""
    n = len(c_full) - 1
    big = float(np.max(np.abs(c_full))) * (n + 1) * max(n, 1)
    if not np.isfinite(big) or big <= 0:
        return 1.0
    return max(1.0, 10.0 ** ((250.0 - np.log10(big)) / max(n, 1)))


def _distinct(z: np.ndarray, gap: float) -> bool:
    """True when no two of the points ``z`` are closer than ``gap``.

    Sorted by real part, a close pair lies in a run of consecutive points whose real parts differ
    by less than ``gap``; runs of two (conjugate pairs) are checked directly, longer runs pair by pair.
    """
    srt = np.sort_complex(z)
    near = np.diff(srt.real) < gap
    if not near.any():
        return True
    i = np.flatnonzero(near)
    if not np.any(np.diff(i) == 1):  # every run is a single pair
        return bool(np.all(np.abs(srt[i + 1] - srt[i]) >= gap))
    for a, b in _runs(i):
        pts = srt[a : b + 2]
        d = np.abs(pts[:, None] - pts[None, :])
        np.fill_diagonal(d, np.inf)
        if d.min() < gap:
            return False
    return True


def _runs(i: np.ndarray):
    """(first, last) of each run of consecutive integers in the sorted array ``i``."""
    cut = np.flatnonzero(np.diff(i) != 1)
    starts = np.concatenate([[0], cut + 1])
    ends = np.concatenate([cut, [len(i) - 1]])
    return [(int(i[s]), int(i[e])) for s, e in zip(starts, ends)]


def _aberth_sums(z: np.ndarray, idx: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """sum_{j != k} 1 / (z_k - z_j) for k in ``idx`` (``rows`` = arange(len(idx))).

    The terms in single precision, summed in double: the Aberth correction p/p' / (1 - (p/p') S)
    needs S only to a relative 1e-7 (near a root p/p' is small and S enters as (p/p')^2 S), and the
    half-size arithmetic is measurably cheaper; in double where single precision cannot tell two
    estimates apart.  Called inside ``np.errstate(all="ignore")`` (1 / 0 marks that case).
    """
    z32 = z.astype(np.complex64)
    inv = np.subtract.outer(z32[idx], z32)
    inv[rows, idx] = np.inf  # 1 / inf = 0: drops j == k from the sum
    np.reciprocal(inv, out=inv)
    s = inv.sum(axis=1, dtype=complex)
    if np.isfinite(s).all():
        return s
    inv = np.subtract.outer(z[idx], z)
    inv[rows, idx] = np.inf
    np.reciprocal(inv, out=inv)
    return inv.sum(axis=1)


def scalar_roots(c: np.ndarray, prev: np.ndarray | None, *, tol: float = 1e-14, loose: float = 1e-9,
                 maxit: int = 60) -> np.ndarray:
    """Roots of z^n + c[n-1] z^(n-1) + ... + c[0] by Aberth iteration (eigenvalue fallback).

    Simultaneous (Jacobi-style) Aberth steps from ``prev`` (the previous order's roots) and new
    points on a circle; below degree ``EIG_BELOW`` (or without ``prev``) the companion
    eigenvalues.  A root is frozen when its last correction ``a`` is below ``tol`` relative (to
    max(1, |z|)), or below ``loose`` relative with the next correction predicted below ``tol``
    from the observed rate (``a (a / a_prev)^2``, a quadratic rate: Aberth's is cubic); the other
    roots keep iterating against all current estimates.
    """
    n = len(c)
    if prev is None or n < EIG_BELOW or len(prev) >= n:
        return companion_roots(c)
    k_new = n - len(prev)
    r0 = float(np.mean(np.abs(prev))) or 1.0
    z = np.concatenate([prev, r0 * np.exp(1j * (np.pi * (np.arange(k_new) + 0.5) / k_new + 0.3))])
    c_full = np.concatenate([c, [1.0]])
    W = ratio_weights(c_full)
    r_in = direct_radius(c_full)  # powers of z up to this radius, of 1/z beyond
    idx = np.arange(n)
    rows = np.arange(n)
    absz = np.abs(z)
    last = np.full(n, np.inf)
    with np.errstate(all="ignore"):
        for _ in range(maxit):
            zi = z[idx]
            m = len(idx)
            ratio = newton_ratios(W, zi, n, absz[idx] <= r_in)
            corr = ratio / (1 - ratio * _aberth_sums(z, idx, rows[:m]))
            zi -= corr
            a = np.abs(corr)
            if not a.max() < np.inf:  # inf or nan
                return companion_roots(c)
            z[idx] = zi
            s = np.abs(zi)
            absz[idx] = s
            s = np.maximum(s, 1.0)
            rho = a / last[idx]
            go = (a > tol * s) & ((a > loose * s) | (a * rho * rho > tol * s))
            last[idx] = a
            idx = idx[go]
            if not idx.size:
                break
        else:
            return companion_roots(c)
    # distinct roots only: two estimates that collapsed onto one root mean a failed iteration
    if not _distinct(z, 1e-10 * max(1.0, float(np.max(absz)))):
        return companion_roots(c)
    return z
