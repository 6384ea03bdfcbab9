"""Indicators and figures.

Oracles: CMIF of a rank-1 FRF matrix has one non-zero singular value equal to the Frobenius
norm per line (linear algebra); CMIF of the two-reference synthetic set peaks at the true
modes; MPC = 1, MCF = 0, MPD = 0 for a real vector rotated by any phase, MPC = 0 and MPD = 45 deg
for (1, j) (Pappa's definition); MAC of a vector with itself is 1.
"""

from __future__ import annotations

import numpy as np
import pytest

from emacorr import Dofs, FRFSet
from emacorr.ema import auto_mac, cmif, mac, mcf, mif, mpc, mpd


def test_cmif_rank_one_and_peaks(mck):
    f = np.linspace(1, 100, 50)
    u = np.array([1.0, 2.0, -1.0])
    v = np.array([1.0, 0.5])
    d = u[:, None, None] * v[None, :, None] * (1.0 / (1 + 1j * f))[None, None, :]
    frf = FRFSet(f, d, Dofs.grid([1, 2, 3], ["X"]), Dofs.grid([1, 2], ["X"]))
    c = cmif(frf)
    assert c.shape == (2, 50)
    np.testing.assert_allclose(c[0], np.linalg.norm(d, axis=(0, 1)), rtol=1e-10)
    assert np.max(c[1]) < 1e-6 * np.max(c[0])
    # synthetic system: the first CMIF curve peaks (+-1 line) at every well-separated true mode;
    # at the close pair both curves peak inside the pair (the CMIF signature of close modes)
    band = mck["frf"].band(90, 1000)
    cm = cmif(band)
    ff = band.frequency_hz
    df = ff[1] - ff[0]
    peaks = [ff[1:-1][(c[1:-1] > c[:-2]) & (c[1:-1] > c[2:])] for c in cm]
    t = mck["truth"].frequency_hz
    close = np.flatnonzero(np.diff(t) / t[:-1] < 0.006)
    assert close.size == 1
    a, b = t[close[0]], t[close[0] + 1]
    for s in range(2):
        assert np.any((peaks[s] >= a - 1.01 * df) & (peaks[s] <= b + 1.01 * df))
    for k, fn in enumerate(t):
        if k in (close[0], close[0] + 1):
            continue
        assert np.min(np.abs(peaks[0] - fn)) <= 1.01 * df
    m = mif(band)
    assert m.shape == (2, band.n_lines) and m.min() >= 0 and m.max() <= 1


def test_complexity_indicators():
    x = np.array([1.0, -2.0, 0.5, 3.0])
    z = x * np.exp(0.7j)
    assert mpc(z)[0] == pytest.approx(1.0)
    assert mcf(z)[0] == pytest.approx(0.0, abs=1e-12)
    assert mpd(z)[0] == pytest.approx(0.0, abs=1e-9)
    w = np.array([1.0, 1j])
    assert mpc(w)[0] == pytest.approx(0.0, abs=1e-12)
    assert mpd(w)[0] == pytest.approx(45.0)
    assert mcf(w)[0] == pytest.approx(1.0)
    am = auto_mac(np.column_stack([x, z, [1, 0, 0, 0]]))
    np.testing.assert_allclose(np.diag(am), 1.0)
    assert am[0, 1] == pytest.approx(1.0)
    assert mac(x, np.array([0, 0, 0, 1.0]))[0, 0] == pytest.approx(9 / 14.25)


def test_plots_return_their_axes(mck):
    """Each plot takes data and an ax, draws on it and returns it (no show)."""
    from matplotlib.figure import Figure

    from emacorr.ema import fit
    from emacorr.report.ema_plots import plot_cmif, plot_coherence, plot_frf_overlay, plot_mif, plot_stabilization

    frf = mck["frf"].select(responses=mck["frf"].responses[:20]).band(90, 500)
    r = fit(frf, band_hz=(90, 500), max_order=20)
    fig = Figure()
    axs = fig.subplots(2, 2)
    assert plot_stabilization(r.stabilization, frequency_hz=r.band_frf.frequency_hz, curve=r.cmif[0],
                              selected_hz=r.modes.frequency_hz, ax=axs[0, 0]) is axs[0, 0]
    assert plot_cmif(r.band_frf.frequency_hz, r.cmif, ax=axs[0, 1]) is axs[0, 1]
    assert plot_frf_overlay(r.band_frf, r.synthesised, ax=axs[1, 0]) is axs[1, 0]
    assert plot_mif(r.band_frf.frequency_hz, mif(r.band_frf), ax=axs[1, 1]) is axs[1, 1]
    assert len(axs[1, 0].lines) == 8  # 4 measured + 4 synthesised
    # issue #10: selected modes solid red, rejected columns dashed grey from their onset order up
    from emacorr.ema.selection import RejectedColumn

    rej = RejectedColumn(300.0, 0.01, 6, 12, 0.9, "short", "test")
    ax = plot_stabilization(r.stabilization, selected_hz=r.modes.frequency_hz, rejected=[rej], band_hz=(100, 480))
    sel_lines = [ln for ln in ax.lines if ln.get_color() == "tab:red"]
    rej_lines = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
    assert len(sel_lines) == len(r.modes) and all(ln.get_linestyle() == "-" for ln in sel_lines)
    assert len(rej_lines) == 1 and list(rej_lines[0].get_xdata()) == [300.0, 300.0]
    assert rej_lines[0].get_ydata()[0] == 12
    from emacorr import ParameterError

    with pytest.raises(ParameterError, match="no coherence"):
        plot_coherence(frf)
