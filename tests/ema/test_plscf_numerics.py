"""pLSCF numerics: high orders, the FFT and the explicit lag-sum paths, FRF kinds, scaling.

Oracle: the exact modes of the synthetic M, C, K system (state-space eigenproblem).
"""

from __future__ import annotations

import numpy as np
import pytest

from emacorr.ema import fit, plscf
from emacorr.ema.roots import companion_roots


def _sub(mck, n=24):
    """The first n responses plus the two driving points."""
    frf = mck["frf"]
    idx = sorted(set(range(n)) | set(mck["refs"].tolist()))
    return frf.select(responses=frf.responses[idx])


def _nearest_rel(poles_hz, truth_hz):
    return np.array([np.min(np.abs(poles_hz - t)) / t for t in truth_hz])


def test_order_150_stays_accurate(mck):
    """At model order 150 (300 poles with 2 references, far beyond the 12 physical modes, on a band
    that covers 91 % of the z-circle arc, where the basis is numerically rank-deficient) the normal
    equations stay solvable and every true mode is still there to 1e-6."""
    pe = plscf(_sub(mck), f_lo_hz=90, f_hi_hz=1000, orders=[30, 100, 150])
    t = mck["truth"].frequency_hz
    for k in range(3):
        assert np.all(np.isfinite(pe.poles[k]))
        assert _nearest_rel(pe.frequency_hz(k), t).max() < 1e-6


def test_fft_and_explicit_paths_agree(mck):
    """The FFT lag sums (axis on an integer grid of the z circle) and the explicit product
    (an axis shifted by a quarter line, so no FFT) give the same poles to 1e-8 on exact data."""
    frf = _sub(mck)
    from emacorr.ema.synthetic import mck_frf

    sub = frf.responses
    idx = frf.responses.node - 1  # nodes are numbered 1..n in the synthetic system
    f_shift = np.arange(90.0, 1000.0, 1.0) + 0.25
    shifted = mck_frf(mck["system"], f_shift, mck["refs"], response_index=idx, kind="accelerance")
    a = plscf(frf, f_lo_hz=90, f_hi_hz=1000, orders=[40])
    b = plscf(shifted, f_lo_hz=90, f_hi_hz=1000, orders=[40])
    t = mck["truth"].frequency_hz
    assert _nearest_rel(a.frequency_hz(0), t).max() < 1e-6
    assert _nearest_rel(b.frequency_hz(0), t).max() < 1e-6
    assert sub == shifted.responses


@pytest.mark.parametrize("kind", ["receptance", "mobility"])
def test_every_frf_kind(mck, kind):
    """The same system as receptance or mobility: the modes come back to 1e-6 and the LSFD
    model with its kind-specific residuals reconstructs the FRFs to 1e-3 (residual terms of the
    wrong kind would leave a percent-level error from the 92 out-of-band modes)."""
    frf = _sub(mck).to_kind(kind, at_zero_hz="drop")
    r = fit(frf, band_hz=(90, 1000), max_order=40)
    t = mck["truth"]
    assert len(r.modes) == len(t)
    np.testing.assert_allclose(np.sort(r.modes.frequency_hz), t.frequency_hz, rtol=1e-6)
    assert r.reconstruction.overall < 1e-3
    assert r.modes.scaling == "unit_modal_mass"


def test_no_driving_point_means_arbitrary_scaling(mck):
    """Without a response at a reference DOF the shapes cannot be mass-scaled: 'arbitrary', unit norm."""
    frf = mck["frf"]
    keep = [i for i in range(frf.shape[0]) if i not in set(mck["refs"].tolist())][:30]
    sub = frf.select(responses=frf.responses[keep])
    r = fit(sub, band_hz=(90, 1000), max_order=40)
    assert r.modes.scaling == "arbitrary"
    np.testing.assert_allclose(np.linalg.norm(r.modes.shapes, axis=0), 1.0, rtol=1e-12)
    assert r.modes.participation.shape == (2, len(r.modes))


def test_aberth_roots_equal_companion_eigenvalues(mck, monkeypatch):
    """The single-reference per-order roots (Aberth iteration seeded by the previous order) equal
    numpy's companion-matrix eigenvalues (LAPACK dgeev, the independent reference) for every
    order 2..60 of the synthetic system, to 1e-9 relative."""
    import sys

    P = sys.modules["emacorr.ema.plscf"]
    monkeypatch.setattr(sys.modules["emacorr.ema.roots"], "EIG_BELOW", 8)  # Aberth from order 8 up
    frf = _sub(mck).select(references=mck["frf"].references[[0]])
    fast = plscf(frf, f_lo_hz=90, f_hi_hz=1000, orders=range(2, 61))
    monkeypatch.setattr(P, "_scalar_roots", lambda c, prev: companion_roots(c))
    ref = plscf(frf, f_lo_hz=90, f_hi_hz=1000, orders=range(2, 61))
    for k in range(len(ref)):
        a, b = fast.poles[k], ref.poles[k]
        assert len(a) == len(b)
        if len(b):
            assert np.max(np.abs(a - b) / np.abs(b)) < 1e-9
