"""The single-reference root finder (emacorr.ema.roots) against independent answers.

Oracles: numpy.polyval of p and p' (the Newton ratios; evaluated away from the roots, where
polyval is accurate), LAPACK's companion-matrix eigenvalues (numpy dgeev) for the roots, and a
plain pairwise distance matrix for the distinct-roots test.
"""

from __future__ import annotations

import numpy as np
import pytest

from emacorr.ema import roots as R


def _match(a, b):
    """Largest relative distance from each of ``b`` to its nearest in ``a`` (a one-to-one match required)."""
    d = np.abs(a[:, None] - b[None, :])
    j = np.argmin(d, axis=0)
    assert len(np.unique(j)) == len(b), "two roots matched to one"
    return float(np.max(d[j, np.arange(len(b))] / np.maximum(np.abs(b), 1.0)))


@pytest.mark.parametrize("n", [3, 15, 16, 17, 100, 200])
def test_newton_ratios_equal_polyval(n):
    """The blocked-Horner p(z)/p'(z) (direct powers for the points marked inside, the reversed
    polynomial for the others) equals numpy.polyval of p and of its derivative, to 1e-12
    relative, for points inside and outside the unit circle, mixed and all inside, with the
    split at the unit circle, at direct_radius and everything reversed."""
    rng = np.random.default_rng(n)
    c_full = np.concatenate([0.3 * rng.standard_normal(n), [1.0]])
    z = np.exp(1j * rng.uniform(0, 2 * np.pi, 60)) * (1 + 0.05 * rng.standard_normal(60))
    W = R.ratio_weights(c_full)
    r_in = R.direct_radius(c_full)
    assert r_in > 1.05  # modest coefficients: direct powers well outside the unit circle
    for pts in (z, z[np.abs(z) <= 1], z[:1]):
        ref = np.polyval(c_full[::-1], pts) / np.polyval(np.polyder(c_full[::-1]), pts)
        for inside in (np.abs(pts) <= 1, np.abs(pts) <= r_in, np.zeros(len(pts), bool)):
            got = R.newton_ratios(W, pts, n, inside)
            assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-12


def test_direct_radius_keeps_the_powers_finite():
    """Within direct_radius the direct sums of p and p' stay finite, for small and huge coefficients
    (the radius is never below 1: inside the unit circle the powers do not grow)."""
    for scale in (1.0, 1e30, 1e200):
        c_full = np.concatenate([scale * np.ones(200), [1.0]])
        r = R.direct_radius(c_full)
        assert r >= 1.0
        W = R.ratio_weights(c_full)
        zs = r * np.exp(1j * np.linspace(0.1, 3.0, 5))
        with np.errstate(over="raise", invalid="raise"):
            if r > 1.0:
                assert np.all(np.isfinite(R.newton_ratios(W, zs, 200, np.ones(5, bool))))


@pytest.mark.parametrize("k", [1, 2, 5, 16, 17, 33])
def test_powers_by_doubling(k):
    """_powers gives b^0 .. b^(k-1) (against b ** arange, to 1e-14 relative)."""
    b = np.exp(1j * np.linspace(0.1, 3.0, 7)) * np.linspace(0.5, 1.0, 7)
    ref = b[None, :] ** np.arange(k)[:, None]
    np.testing.assert_allclose(R._powers(b, k), ref, rtol=1e-14, atol=0)


def _random_chain(degrees, seed):
    """Monic real polynomials of the given degrees whose roots drift like a pLSCF order sweep:
    a fixed set of lightly damped 'physical' pairs near the unit circle plus random others."""
    rng = np.random.default_rng(seed)
    ang = np.array([0.3, 0.8, 0.805, 1.4, 2.2, 2.9])
    phys = 0.995 * np.exp(1j * ang)
    out = []
    for n in degrees:
        ph = phys[: n // 2]
        k = n // 2 - len(ph)
        # spread round the upper half circle like a fit's computational poles (clustered random roots
        # would make the roots ill-conditioned for any method)
        ang_k = (np.arange(k) + rng.uniform(0.2, 0.8, k)) * (np.pi / max(k, 1))
        noise = rng.uniform(0.8, 1.05, k) * np.exp(1j * ang_k)
        r = np.concatenate([ph, noise])
        r = np.concatenate([r, np.conj(r), rng.uniform(-0.9, 0.9, n % 2)])
        out.append(np.real(np.poly(r))[::-1][:-1])  # z^n + c[n-1] z^(n-1) + ... + c[0]
    return out


@pytest.mark.parametrize("eig_below", [8, R.EIG_BELOW])
def test_scalar_roots_chain_equals_companion_eigenvalues(eig_below, monkeypatch):
    """Aberth iteration seeded by the previous degree's roots gives every degree's roots equal to the
    companion-matrix eigenvalues of numpy.roots (balanced companion, LAPACK) to 1e-9 relative, or, for
    the worse conditioned ones, as close as the unbalanced companion eigenvalues (numpy.linalg.eigvals)
    are to them (within a factor 10); with and without the loose stopping rule (which freezes a root
    whose predicted next correction is below the tolerance)."""
    monkeypatch.setattr(R, "EIG_BELOW", eig_below)  # 8: Aberth from degree 8 up
    degrees = list(range(2, 81, 2))
    polys = _random_chain(degrees, seed=4)
    for loose in (1e-9, 1e-14):
        prev = None
        for c in polys:
            z = R.scalar_roots(c, prev, loose=loose)
            assert len(z) == len(c)
            ref = np.roots(np.concatenate([[1.0], c[::-1]]))
            C = np.zeros((len(c), len(c)))
            C[:-1, 1:] = np.eye(len(c) - 1)
            C[-1] = -c
            other = np.linalg.eigvals(C)
            assert _match(z, ref) < max(1e-9, 10 * _match(other, ref))
            prev = z


def test_scalar_roots_falls_back_on_a_double_root():
    """A polynomial with a double root: Aberth converges slowly there or collapses two estimates; the
    result is still the companion eigenvalues (within their own accuracy for a double root)."""
    r = np.array([0.5 + 0.5j, 0.5 - 0.5j, 0.5 + 0.5j, 0.5 - 0.5j, -0.7, 0.2, 0.9j, -0.9j, 0.3 + 0.8j, 0.3 - 0.8j])
    c = np.real(np.poly(r))[::-1][:-1]
    prev = np.array([0.49 + 0.5j, 0.49 - 0.5j, -0.7, 0.2, 0.9j, -0.9j, 0.3 + 0.8j, 0.3 - 0.8j])
    z = R.scalar_roots(c, prev)
    assert _match(z, R.companion_roots(c)) < 1e-6


@pytest.mark.parametrize("seed", range(6))
def test_distinct_equals_pairwise_distances(seed):
    """_distinct (sorted by real part, runs checked pair by pair) equals the plain test on all pairs,
    for point sets with conjugate pairs, near-duplicates and runs of equal real parts."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(-1, 1, 40) + 1j * rng.uniform(0.1, 1, 40)
    z = np.concatenate([z, np.conj(z)])
    z[5] = 0.25 + 0.3j  # a run of equal real parts, far apart in imaginary part
    z[6] = 0.25 - 0.9j
    z[7] = 0.25 + 0.95j
    if seed % 2:
        z[10] = z[3] + (1e-12 if seed % 3 else 1e-12j)  # a near-duplicate
    gap = 1e-10
    d = np.abs(z[:, None] - z[None, :])
    np.fill_diagonal(d, np.inf)
    assert R._distinct(z, gap) == bool(d.min() >= gap)


def test_aberth_sums_against_double_precision():
    """The single-precision Aberth sums equal the double-precision sums to 1e-6 of the terms'
    magnitudes (what the correction needs); two estimates closer than single precision resolves
    switch to double."""
    rng = np.random.default_rng(3)
    z = np.exp(1j * rng.uniform(0, 2 * np.pi, 50)) * rng.uniform(0.8, 1.1, 50)
    idx = np.array([0, 3, 7, 20, 49])

    def ref(z):
        d = z[idx][:, None] - z[None, :]
        d[np.arange(len(idx)), idx] = np.inf
        return np.sum(1.0 / d, axis=1), np.sum(1.0 / np.abs(d), axis=1)

    got = R._aberth_sums(z, idx, np.arange(len(idx)))
    s, scale = ref(z)  # relative to the sum of the terms' magnitudes (the sum itself may cancel)
    assert np.max(np.abs(got - s) / scale) < 1e-6
    z[20] = z[7] * (1 + 1e-9)  # equal in single precision
    with np.errstate(divide="ignore", invalid="ignore"):  # as inside scalar_roots
        got = R._aberth_sums(z, idx, np.arange(len(idx)))
    assert np.all(np.isfinite(got))
    np.testing.assert_allclose(got, ref(z)[0], rtol=1e-12)
