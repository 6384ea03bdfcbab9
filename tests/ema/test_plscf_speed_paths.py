"""pLSCF fast paths against plain reference computations of the same quantities.

Oracles (none of them uses the fast code's tricks):

- the reduced normal matrices by their definition: the basis matrix X[k, r] = z_k^r written
  out densely, R = Re(X^H X), S_o = -Re(X^H diag(H_o) X) (Kronecker-expanded for several
  references), T = Re(X^H diag(sum_o |H_o|^2) X), and G_n = sum_o S_o,n^T R_n^-1 S_o,n with a
  Cholesky solve of each order's own R_n (no shared factor, no running sums, no threads);
  (both routes to G: the direct one, triangular solves and rank-k updates, and the 2-D FFT
  convolution of the output-summed lag-sum products, :mod:`emacorr.ema.toeplitz_gram`);
- the lag sums by the explicit sum of exp(j d theta_k) x_k (no FFT);
- the per-order poles (Aberth seeded by the previous order, overlapping the Gram worker
  threads) by LAPACK's companion-matrix eigenvalues of every order;
- (the root finder's own oracles are in test_roots.py).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest
import scipy.linalg as sla

from emacorr.ema import plscf
from emacorr.ema.roots import companion_roots

P = sys.modules["emacorr.ema.plscf"]
TG = sys.modules["emacorr.ema.toeplitz_gram"]


def _random_problem(n_o, n_i, n_f, seed, first_line=40):
    rng = np.random.default_rng(seed)
    h = rng.standard_normal((n_o, n_i, n_f)) + 1j * rng.standard_normal((n_o, n_i, n_f))
    f = np.arange(first_line, first_line + n_f) * 0.5  # on the df grid from 0 Hz: the FFT lag sums
    theta = 2 * np.pi * f * (1.0 / (2.0 * f[-1]))
    return h, theta


def _dense_reference(h, theta, p, orders):
    """T and G_n from the definitions (dense basis matrix; one Cholesky solve per order)."""
    n_o, n_i, _n_f = h.shape
    X = np.exp(1j * np.outer(theta, np.arange(p + 1)))  # (n_f, p+1)
    R = np.real(X.conj().T @ X)
    # S_o[r, (s, i)] = -Re sum_k conj(z^r) H_oi z^s ;  T[(r, i), (s, j)] = Re sum_k conj(z^r) conj(H_oi) H_oj z^s
    S = np.empty((n_o, p + 1, (p + 1) * n_i))
    for o in range(n_o):
        for i in range(n_i):
            S[o][:, i::n_i] = -np.real(X.conj().T @ (h[o, i][:, None] * X))
    T = np.empty(((p + 1) * n_i, (p + 1) * n_i))
    for i in range(n_i):
        for j in range(n_i):
            w = np.sum(np.conj(h[:, i]) * h[:, j], axis=0)
            T[i::n_i, j::n_i] = np.real(X.conj().T @ (w[:, None] * X))
    G = {}
    for n in orders:
        m = (n + 1) * n_i
        cf = sla.cho_factor(R[: n + 1, : n + 1], lower=True)
        G[n] = sum(S[o][: n + 1, :m].T @ sla.cho_solve(cf, S[o][: n + 1, :m]) for o in range(n_o))
    return T, G


def _force_route(monkeypatch, route):
    """Take the FFT route ("fft") or the direct one ("direct") whatever the conditioning."""
    monkeypatch.setattr(P, "well_conditioned", lambda L, Linv: route == "fft")


@pytest.mark.parametrize("route", ["direct", "fft"])
@pytest.mark.parametrize("n_i", [1, 2])
@pytest.mark.parametrize("workers", [1, 2])
def test_reduced_normal_matrices_equal_dense_definition(n_i, workers, route, monkeypatch):
    """T and every order's G_n = sum_o S_o^T R_n^-1 S_o from either fast route (direct: one
    Cholesky factor, in-place dtrsm, segment-wise dsyrk, two output halves on threads; FFT: one
    2-D convolution per order) equal the dense definition with a separate Cholesky solve per
    order, to 1e-11 relative (here cond(R) is about 7e2, below the FFT route's limit)."""
    monkeypatch.setattr(P, "_WORKERS", workers)
    _force_route(monkeypatch, route)
    h, theta = _random_problem(n_o=21, n_i=n_i, n_f=160, seed=3 + n_i)
    p = 24
    orders = [2, 3, 7, 12, 24]
    T, G = P._reduced_normal_matrices(h, theta, p, None, 0.0, 1.0, orders)
    T_ref, G_ref = _dense_reference(h, theta, p, orders)
    np.testing.assert_allclose(T, T_ref, rtol=0, atol=1e-11 * np.abs(T_ref).max())
    assert sorted(G) == orders
    for n in orders:
        assert G[n].shape == G_ref[n].shape
        np.testing.assert_allclose(G[n], G_ref[n], rtol=0, atol=1e-11 * np.abs(G_ref[n]).max())
        np.testing.assert_array_equal(G[n], G[n].T)


@pytest.mark.parametrize("n_i", [1, 2])
def test_fft_route_equals_dense_definition_across_transform_classes(n_i):
    """Orders 2..60 (several transform sizes, :func:`toeplitz_gram._classes`) on a nearly full arc
    (cond(R) about 1e2, so plscf takes the FFT route by itself): T and every G_n equal the dense
    definition to 1e-12 relative."""
    h, theta = _random_problem(n_o=9, n_i=n_i, n_f=300, seed=7, first_line=2)
    p = 60
    orders = list(range(2, 61, 2)) + [9, 31]
    assert len(TG._classes(sorted(orders))) >= 3
    T, G = P._reduced_normal_matrices(h, theta, p, None, 0.0, 1.0, orders)
    T_ref, G_ref = _dense_reference(h, theta, p, sorted(orders))
    np.testing.assert_allclose(T, T_ref, rtol=0, atol=1e-12 * np.abs(T_ref).max())
    for n in orders:
        np.testing.assert_allclose(G[n], G_ref[n], rtol=0, atol=1e-12 * np.abs(G_ref[n]).max())


def test_fft_route_only_while_the_basis_is_well_conditioned(monkeypatch):
    """The FFT route's rounding grows with cond(R): plscf takes it only up to MAX_CONDITION.  Just
    below the limit (cond about 5e3) its G_n equal the direct route's to 1e-12 relative; a band
    whose basis is ill conditioned (cond about 2e8) takes the direct route."""

    def route_and_grams(first_line, p, route=None):
        h, theta = _random_problem(n_o=9, n_i=1, n_f=300, seed=13, first_line=first_line)
        L = P._cholesky_jittered(P._lag_sums(np.ones(300, complex), theta, p)[
            np.arange(p + 1)[None, :] - np.arange(p + 1)[:, None] + p])
        fast = TG.well_conditioned(L, TG.inverse_factor(L))
        if route is not None:
            _force_route(monkeypatch, route)
        return fast, P._reduced_normal_matrices(h, theta, p, None, 0.0, 1.0, range(2, p + 1, 2))[1]

    assert route_and_grams(40, 60)[0] is False
    fast, G_fft = route_and_grams(40, 30, "fft")
    assert fast is True
    _fast, G_direct = route_and_grams(40, 30, "direct")
    for n in G_direct:
        np.testing.assert_allclose(G_fft[n], G_direct[n], rtol=0, atol=1e-12 * np.abs(G_direct[n]).max())


@pytest.mark.parametrize("arc", ["upper half circle", "beyond pi"])
def test_fft_lag_sums_equal_explicit_sums(arc):
    """The FFT lag sums (scipy.fft, unscaled inverse transform on the z-circle grid: a real one of
    the Hermitian extension when the lines lie on the upper half circle, plscf's case; a complex
    one otherwise) equal the real part of the explicit sum over lines of exp(j d theta_k) x_k for
    d = -p..p, to 1e-12 relative."""
    h, theta = _random_problem(n_o=7, n_i=2, n_f=300, seed=11)
    if arc == "beyond pi":
        theta = theta * 1.5
    p = 40
    fast = P._lag_sums(h, theta, p)
    ref = np.real(h @ np.exp(1j * np.outer(theta, np.arange(-p, p + 1))))
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


@pytest.fixture(scope="module")
def one_reference(request):
    from emacorr.ema.synthetic import mck_frf, mck_system

    system = mck_system([120, 180, 250, 251.5, 330, 410, 480, 560, 640, 720, 800, 870], n_dof=60,
                        damping_ratio=0.01, dashpots=3, dashpot_ratio=0.02, seed=1)
    f = np.arange(0.0, 1000.0 + 0.25, 0.5)
    frf = mck_frf(system, f, np.array([5]), kind="accelerance")
    rng = np.random.default_rng(5)
    d = np.asarray(frf.data)
    noisy = d + 0.01 * np.sqrt(np.mean(np.abs(d) ** 2)) * (rng.standard_normal(d.shape) + 1j * rng.standard_normal(d.shape))
    from emacorr import FRFSet

    return FRFSet(frf.frequency_hz, noisy, frf.responses, frf.references, kind=frf.kind, name="noisy")


def test_aberth_roots_equal_companion_eigenvalues_to_order_120(one_reference, monkeypatch):
    """With one reference and orders 2..120 (Aberth iterations seeded by the previous order,
    blocked-Horner Newton ratios, per-order work overlapping the threaded Gram workers), every
    order's poles equal LAPACK's companion-matrix eigenvalues (numpy dgeev) to 1e-9 relative."""
    monkeypatch.setattr(sys.modules["emacorr.ema.roots"], "EIG_BELOW", 8)  # Aberth from order 8 up
    orders = range(2, 121, 2)
    fast = plscf(one_reference, f_lo_hz=90, f_hi_hz=1000, orders=orders)
    monkeypatch.setattr(P, "_scalar_roots", lambda c, prev: companion_roots(c))
    eig = plscf(one_reference, f_lo_hz=90, f_hi_hz=1000, orders=orders)
    assert list(fast.orders) == list(eig.orders)
    for k in range(len(eig)):
        a, b = fast.poles[k], eig.poles[k]
        assert len(a) == len(b)
        if len(b):
            assert np.max(np.abs(a - b) / np.abs(b)) < 1e-9


@pytest.mark.parametrize("route", ["direct", "fft"])
def test_worker_failure_reaches_the_caller(route, monkeypatch):
    """An exception inside a Gram worker thread (either route) is raised by plscf (no hang, no
    partial result)."""
    from emacorr import Dofs, FRFSet

    h, _theta = _random_problem(n_o=12, n_i=1, n_f=200, seed=2)
    f = np.arange(40, 240) * 0.5
    rsp = Dofs.grid(np.arange(1, 13), ["Z"])
    frf = FRFSet(f, h, rsp, rsp[[0]], kind="accelerance", name="random")

    def boom(*args, **kwargs):
        raise FloatingPointError("injected")

    _force_route(monkeypatch, route)
    monkeypatch.setattr(P, "_trsm_block", boom)
    monkeypatch.setattr(TG, "_classes", boom)
    with pytest.raises(FloatingPointError, match="injected"):
        plscf(frf, orders=range(2, 21, 2))


def test_sum_of_squares_for_any_memory_order():
    """The data scale sum |h|^2 (a real dot product when the lines are contiguous, the parts
    otherwise) equals numpy's for a C-ordered band view and for data stored in another order."""
    h, _theta = _random_problem(n_o=5, n_i=2, n_f=60, seed=4)
    for x in (h[..., 3:50], np.asfortranarray(h), np.ascontiguousarray(np.transpose(h, (2, 0, 1))).transpose(1, 2, 0)):
        assert P._sum_sq(x) == pytest.approx(float(np.sum(np.abs(x) ** 2)), rel=1e-13)
