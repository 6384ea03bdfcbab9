"""FRFs of a random M, C, K system with known poles (the outside reviewer's generator, issue review-ema:
/tmp/rev/syn/mk.py), seeded: 8 modes, the highest at 0.8 ``fmax``, about 1.5 % damping, additive noise
``noise`` times each FRF's RMS."""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from emacorr import Dofs, FRFSet


def make(seed, n=8, n_out=5, n_ref=2, noise=0.02, fmax=1000.0, df=1.0, kind="accelerance", dscale=0.45):
    """(FRFSet, natural frequencies Hz, damping ratios) of the seeded random system."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    M = A @ A.T / n + np.eye(n) * 0.5
    B = rng.normal(size=(n, n))
    K = B @ B.T / n + np.eye(n) * 0.05
    w2 = sla.eigh(K, M, eigvals_only=True)
    K *= (2 * np.pi * 0.8 * fmax) ** 2 / w2[-1]
    w2 = sla.eigh(K, M, eigvals_only=True)
    Cr = rng.normal(size=(n, n))
    Cr = Cr @ Cr.T / n
    wmean = np.sqrt(np.median(w2))
    C = 0.015 * 2 * (0.5 * M * wmean + 0.5 * K / wmean)
    C = (C + Cr * np.trace(C) / np.trace(Cr) * 0.5) * dscale
    Minv = np.linalg.inv(M)
    Asys = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    lam = np.linalg.eigvals(Asys)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    fn = np.abs(lam) / 2 / np.pi
    zeta = -lam.real / np.abs(lam)
    f = np.arange(0, fmax + df / 2, df)
    w = 2 * np.pi * f
    outs = np.arange(n_out)
    refs = np.arange(n_ref) * 3 % n
    H = np.empty((n_out, n_ref, len(f)), complex)
    for k, wk in enumerate(w):
        G = np.linalg.inv(K - wk ** 2 * M + 1j * wk * C)
        Hk = G[np.ix_(outs, refs)]
        if kind == "accelerance":
            Hk = -wk ** 2 * Hk
        elif kind == "mobility":
            Hk = 1j * wk * Hk
        H[:, :, k] = Hk
    for o in range(n_out):
        for i in range(n_ref):
            rms = np.sqrt(np.mean(np.abs(H[o, i]) ** 2))
            H[o, i] += noise * rms * (rng.normal(size=len(f)) + 1j * rng.normal(size=len(f))) / np.sqrt(2)
    resp = Dofs(node=outs + 1, direction=np.full(n_out, 3), sign=np.ones(n_out, int))
    ref = Dofs(node=refs + 1, direction=np.full(n_ref, 3), sign=np.ones(n_ref, int))
    frf = FRFSet(frequency_hz=f, data=H, responses=resp, references=ref, kind=kind, name=f"syn{seed}")
    return frf, fn, zeta


def match(found_hz, truth_hz, band, tol=0.001):
    """(spurious, missing): found frequencies farther than ``tol`` from every true one in ``band``, true
    ones farther than ``tol`` from every found one."""
    truth = np.asarray([x for x in truth_hz if band[0] <= x <= band[1]])
    found = np.asarray(found_hz, dtype=float)
    spur = [float(x) for x in found if truth.size == 0 or np.min(np.abs(truth - x) / truth) > tol]
    miss = [float(x) for x in truth if found.size == 0 or np.min(np.abs(found - x) / x) > tol]
    return spur, miss
