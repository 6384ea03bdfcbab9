"""Real data: the swept-sine plate test of ladisk/mssp-image-tutorial (tests/data, MIT licence).

Oracle: the mode frequencies named in tests/data/PROVENANCE.md ("An H1 estimate gives
peaks near 128, 212, 269, 350 and 456 Hz"), which come from the data's publishers'
tutorial, not from this team.  Those are peak positions read off a plot; a natural
frequency of a mode with 1.3-3.7 % damping sits within a few per cent of the peak of
the accelerance, so the tolerance is 3 %.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import emacorr
from emacorr.ema import fit
from emacorr.ema.estimate import estimate_frf

DATA = Path(__file__).resolve().parents[1] / "data" / "mssp-image-tutorial" / "view_0.hdf5"
NOMINAL_HZ = [128, 212, 269, 350, 456]


@pytest.fixture(scope="module")
def plate_frf():
    time = emacorr.read(DATA).time
    return estimate_frf(time, inputs=["force"], outputs=["acc"], n_fft=12800, overlap=0.5, estimator="H1")


def test_h1_and_coherence(plate_frf):
    """H1 at 2 Hz resolution; accelerance from the m/s^2 unit; the coherence of the sweep band is
    high (median > 0.95, > 0.9 on 90 % of the lines in 80..500 Hz) and H2 agrees with H1 to 3 %
    wherever the coherence exceeds 0.98 (H1 = H2 exactly when the coherence is 1)."""
    assert plate_frf.kind == "accelerance"
    f = plate_frf.frequency_hz
    assert f[1] - f[0] == pytest.approx(2.0)
    band = (f >= 80) & (f <= 500)
    coh = plate_frf.coherence[0, 0]
    assert np.median(coh[band]) > 0.95
    assert np.mean(coh[band] > 0.9) > 0.9
    time = emacorr.read(DATA).time
    h2 = estimate_frf(time, inputs=["force"], outputs=["acc"], n_fft=12800, estimator="H2")
    m = band & (coh > 0.98)
    rel = np.abs(h2.data[0, 0, m] - plate_frf.data[0, 0, m]) / np.abs(plate_frf.data[0, 0, m])
    assert rel.max() < 0.03


def test_fit_finds_the_five_modes(plate_frf):
    """pLSCF (orders 2..40) + clustering finds one mode within 3 % of each published peak and no
    other mode in 80..500 Hz; the five-mode model with residuals reconstructs the FRF to 15 %."""
    r = fit(plate_frf, band_hz=(80, 500), max_order=40)
    f = r.modes.frequency_hz
    assert len(f) == len(NOMINAL_HZ), f"found {np.round(f, 1)}"
    for nominal, found in zip(NOMINAL_HZ, f):
        assert abs(found - nominal) / nominal < 0.03
    assert np.all((r.modes.damping_ratio > 0.005) & (r.modes.damping_ratio < 0.06))
    assert r.reconstruction.overall < 0.15
    # one response: the shapes are scalars, trivially real
    np.testing.assert_allclose(r.mpc, 1.0)


@pytest.mark.parametrize("max_order", [30, 60])
def test_selection_is_robust_to_the_maximum_order(plate_frf, max_order):
    """The five modes (within 3 % of the published peaks) at maximum orders 30 and 60: the
    clustering's thresholds scale with the number of orders and split clusters of one mode are
    joined.  Since issue #10 every column stable over a good share of the orders is kept: at order
    60 the single FRF also shows weaker stable columns (e.g. 286 and 378 Hz) that the published
    list does not name, so at 60 the five are required among the modes, at 30 exactly."""
    r = fit(plate_frf, band_hz=(80, 500), max_order=max_order)
    f = r.modes.frequency_hz
    if max_order == 30:
        assert len(f) == len(NOMINAL_HZ), f"found {np.round(f, 1)}"
    near = [f[np.argmin(np.abs(f - x))] for x in NOMINAL_HZ]
    np.testing.assert_allclose(near, NOMINAL_HZ, rtol=0.03)
