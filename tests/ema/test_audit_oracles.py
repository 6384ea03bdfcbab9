"""Oracles the issue #3 audit found missing: stabilization marks against hand-made poles,
MIF against its closed form for one mode, participation factors against the true mode shapes.
"""

from __future__ import annotations

import numpy as np
import pytest

from emacorr import Dofs, FRFSet
from emacorr.ema import mif, stabilize
from emacorr.ema.plscf import PoleEstimates


def _pole(f_hz, zeta):
    w = 2 * np.pi * f_hz
    return -zeta * w + 1j * w * np.sqrt(1 - zeta**2)  # |pole| = w: frequency_hz gives f back


def _estimates(order_poles):
    """PoleEstimates from {order: [(f_hz, zeta, participation), ...]} (sorted by frequency)."""
    orders, poles, parts = [], [], []
    for o, rows in order_poles.items():
        rows = sorted(rows)
        orders.append(o)
        poles.append(np.array([_pole(f, z) for f, z, _ in rows]))
        l = np.array([np.asarray(p, complex) / np.linalg.norm(p) for _, _, p in rows]).T  # (n_i, n_p)
        parts.append(l)
    return PoleEstimates(np.array(orders), tuple(poles), tuple(parts), 50.0, 200.0, 2, 1 / 400)


def test_stabilization_marks_against_hand_made_poles():
    """Oracle: the criteria of docs/ema.md worked by hand against the one order-2 pole
    (100 Hz, zeta 1 %, participation (1, 0)), defaults 1 % / 5 % / 2 %:

    * 100.5 Hz (0.5 %), zeta 1.04 % (4 %), l = (1, 0.05): 1 - MAC = 0.0025      -> "s"
    * 101.5 Hz (1.5 % > 1 %)                                                  -> "o"
    * 99.2 Hz (0.8 %), zeta 1.10 % (10 % > 5 %), l = (1, 0)                   -> "v"
    * 100.8 Hz (0.8 %), zeta 0.98 % (2 %), l = (1, 0.3): 1 - MAC = 0.083      -> "d"
    * 99.5 Hz (0.5 %), zeta 2 % (100 %), l = (0, 1): 1 - MAC = 1               -> "f"
    The order-2 poles have no previous order: "o".
    """
    est = _estimates({
        2: [(100.0, 0.01, (1, 0))],
        4: [(100.5, 0.0104, (1, 0.05)), (101.5, 0.01, (1, 0)), (99.2, 0.011, (1, 0)),
            (100.8, 0.0098, (1, 0.3)), (99.5, 0.02, (0, 1))],
    })
    st = stabilize(est)
    got = dict(zip(np.round(st.frequency_hz, 6), st.status))
    assert got == {100.0: "o", 99.2: "v", 99.5: "f", 100.5: "s", 100.8: "d", 101.5: "o"}
    assert st.n_stable == 1 and st.counts() == {"o": 2, "f": 1, "d": 1, "v": 1, "s": 1}
    np.testing.assert_allclose(st.damping_ratio[st.order == 2], [0.01], rtol=1e-12)
    # wider frequency tolerance: the 1.5 % pole (same damping and vector) becomes stable
    st2 = stabilize(est, freq_tol=0.02)
    assert dict(zip(np.round(st2.frequency_hz, 6), st2.status))[101.5] == "s"


@pytest.mark.parametrize("kind, factor", [("receptance", lambda w: 1.0), ("mobility", lambda w: 1j * w),
                                          ("accelerance", lambda w: -(w**2))])
def test_mif_of_one_real_mode_is_its_closed_form(kind, factor):
    """One real mode, receptance phi phi^T / (wn^2 - w^2 + 2 j zeta wn w): the real-mode indicator
    sum(Re H^2) / sum(|H|^2) (Im for mobility) is (wn^2 - w^2)^2 / ((wn^2 - w^2)^2 + (2 zeta wn w)^2)
    for every kind, 0 at wn (analytic)."""
    f = np.linspace(50, 350, 601)  # contains 200 Hz
    w = 2 * np.pi * f
    wn, zeta = 2 * np.pi * 200.0, 0.02
    phi = np.array([1.0, -0.5, 2.0])
    h = phi[:, None, None] * phi[None, :2, None] * (factor(w) / (wn**2 - w**2 + 2j * zeta * wn * w))[None, None, :]
    frf = FRFSet(f, h, Dofs.grid([1, 2, 3], ["Z"]), Dofs.grid([1, 2], ["Z"]), kind=kind)
    m = mif(frf)
    expect = (wn**2 - w**2) ** 2 / ((wn**2 - w**2) ** 2 + (2 * zeta * wn * w) ** 2)
    assert m.shape == (2, f.size)
    np.testing.assert_allclose(m, np.broadcast_to(expect, m.shape), atol=1e-12)
    assert m[0, np.argmin(np.abs(f - 200))] < 1e-20


def test_participation_factors_are_the_shapes_at_the_references(mck):
    """Unit modal A scaling (the ModeSet says unit_modal_mass): H = sum psi psi^T / (jw - lambda) + c.c.,
    so the participation factor of reference q is psi at q.  Oracle: the system's exact complex
    modes (state-space eigenvectors) at the two reference DOFs, to 1e-3 as the shapes in
    test_synthetic_fit (out-of-band modes enter only through the residuals)."""
    from emacorr.ema import fit

    r = fit(mck["frf"], band_hz=(90, 1000), max_order=50)
    m, t = r.modes, mck["truth"]
    assert m.scaling == "unit_modal_mass" and m.participation.shape == (2, len(t))
    j = np.argmin(np.abs(m.frequency_hz[None, :] - t.frequency_hz[:, None]), axis=1)
    s = np.sign(np.real(np.sum(np.conj(m.shapes[:, j]) * t.shapes, axis=0)))
    true_l = np.asarray(t.shapes)[mck["refs"]]
    err = np.abs(m.participation[:, j] * s - true_l).max() / np.abs(true_l).max()
    assert err < 1e-3


@pytest.mark.parametrize("band, n_true", [((150.0, 700.0), 8), ((0.0, 400.0), 5)])
def test_noisy_fit_keeps_every_pole_inside_the_band(mck, band, n_true):
    """Issue #3: "never a pole at 0 Hz or outside the band".  With 2 % complex noise (seeded) and
    bands whose edges cut between true modes (150..700 Hz: 8 of the 12 modes, the close pair among
    them; 0..400 Hz, from 0 Hz: 5 modes; truth from the state-space eigenproblem), every estimated
    pole of every order lies inside the band and above 0 Hz, and the selection gives exactly the
    true modes (no spurious pole at the band edges or at 0 Hz)."""
    from emacorr.ema import fit
    from emacorr.ema.synthetic import add_complex_noise

    lo, hi = band
    r = fit(add_complex_noise(mck["frf"], 0.02, seed=5), band_hz=band, max_order=40)
    st = r.stabilization
    assert st.frequency_hz.size > 0
    # the poles are those of the fitted band (the reported band widened by the guard, issue #10)
    flo, fhi = r.fit_band_hz
    assert flo <= lo and fhi >= hi
    assert st.frequency_hz.min() > max(flo, 1.0) and st.frequency_hz.max() <= fhi
    assert r.modes.frequency_hz.min() >= max(lo, 1.0) and r.modes.frequency_hz.max() <= hi
    t = mck["truth_all"].band(lo, hi)
    assert len(t) == n_true and len(r.modes) == n_true, np.round(r.modes.frequency_hz, 2)
    np.testing.assert_allclose(np.sort(r.modes.frequency_hz), t.frequency_hz, rtol=1e-3)


def test_reconstruction_error_per_frf_and_overall():
    """Analytic: synthesised = measured * (1 + e_k) per FRF gives per-FRF error |e_k| exactly, and the
    overall error sqrt(sum |e_k|^2 ||H_k||^2 / sum ||H_k||^2); a zero FRF synthesised as zero has 0."""
    from emacorr.ema import reconstruction_error

    f = np.linspace(1, 100, 64)
    rng = np.random.default_rng(4)
    h = rng.normal(size=(3, 2, 64)) + 1j * rng.normal(size=(3, 2, 64))
    h[2, 1] = 0
    frf = FRFSet(f, h, Dofs.grid([1, 2, 3], ["Z"]), Dofs.grid([7, 8], ["Z"]))
    e = np.array([[0.01, 0.2j], [-0.05, 0.0], [0.3, 0.0]])
    r = reconstruction_error(frf, h * (1 + e[:, :, None]))
    np.testing.assert_allclose(r.per_frf, np.abs(e), rtol=1e-12, atol=1e-15)
    n2 = np.sum(np.abs(h) ** 2, axis=2)
    assert r.overall == pytest.approx(np.sqrt(np.sum(np.abs(e) ** 2 * n2) / np.sum(n2)), rel=1e-12)


def test_mcf_of_real_shapes_is_never_negative():
    """MCF = 1 - |psi^T psi|^2 / (psi^H psi)^2 lies in [0, 1] (Cauchy-Schwarz); real and phase-rotated
    real shapes give exactly 0, not a round-off -1e-16 that the CLI printed as "MCF -0.000"."""
    from emacorr.ema import mcf

    rng = np.random.default_rng(9)
    x = rng.normal(size=(50, 20)) * np.exp(1j * rng.uniform(0, np.pi, 20))[None, :]
    m = mcf(x)
    assert np.all(m >= 0) and np.all(m <= 1)
    np.testing.assert_allclose(m, 0.0, atol=1e-12)
