"""Closed forms: signals of known tones and orders (tests/operating/synth.py) through the spectra,
the tachometer and the computed order tracking of emacorr.operating.

Truth is the signal's own definition: a tone a cos(2 pi f t + phi) has 0-pk amplitude a and RMS
a / sqrt(2); an order k of amplitude a is a cos(k theta + phi) with theta the shaft angle; the
speed is d theta / dt.  Tolerances are those of issue #14 (tones 0.5 %, run-up orders 1 %,
tachometer speed 0.1 %)."""

import numpy as np
import pytest
from synth import FS, constant_speed, linear_runup

from emacorr.operating import OperatingRecord, averaged_spectrum, order_track, record_from_tacho, split_speed_bins
from emacorr.operating.tacho import pulse_times

ORDERS = {1: (0.3, 0.1, 0.2), 28: (2.0, 1.2, -0.5), 56: (0.7, 0.4, 1.1)}
TONES = {1234.567: 0.5, 3321.1: 0.25}  # not orders, not on a line


def _peak(sp, f_hz, ch):
    i = int(np.argmin(np.abs(sp.frequency_hz - f_hz)))
    sl = slice(max(i - 3, 0), i + 4)
    return sp.amplitude_0pk[ch, sl].max(), sp.rms[ch, sl].max()


def test_constant_speed_tones_0pk_and_rms():
    """Flat-top, 0.5 s segments averaged with 50 % overlap: every tone and order line within 0.5 %
    in 0-pk and in RMS, although none sits on a line (2 Hz spacing; 1234.567 Hz is 0.28 line off)."""
    ts, _ = constant_speed(1510.0, 2.0, ORDERS, TONES, noise=0.01)
    sp = averaged_spectrum(ts.data, ts.sample_rate_hz, segment_s=0.5, unit="m/s^2")
    assert sp.window == "flattop" and sp.unit == "m/s^2"
    for f, a in TONES.items():
        for ch in (0, 1):
            pk, rms = _peak(sp, f, ch)
            assert pk == pytest.approx(a, rel=5e-3)
            assert rms == pytest.approx(a / np.sqrt(2), rel=5e-3)
    for k, amps in ORDERS.items():
        for ch in (0, 1):
            pk, rms = _peak(sp, k * 1510.0 / 60, ch)
            assert pk == pytest.approx(amps[ch], rel=5e-3)
            assert rms == pytest.approx(amps[ch] / np.sqrt(2), rel=5e-3)


def test_hann_and_rectangular_exact_on_lines():
    """The simulator's convention: with Hann (coherent gain 0.5) and rectangular windows a tone on a line
    reads its amplitude (to round-off)."""
    n = 4096
    t = np.arange(n) / FS
    f = 100 * FS / n
    x = 1.7 * np.cos(2 * np.pi * f * t + 0.3)
    for w in ("hann", "rectangular", "flattop"):
        sp = averaged_spectrum(x, FS, window=w)
        assert sp.at(f) == pytest.approx(1.7, rel=1e-9)


def test_constant_speed_orders_and_tacho_speed():
    """Constant 1510 rpm (25.17 Hz shaft): tracked orders 1, 28, 56 within 0.5 % (amplitude) and 5 mrad
    (phase against the tachometer pulse); the tachometer's speed within 0.1 % (in fact 1e-6)."""
    ts, _ = constant_speed(1510.0, 2.0, ORDERS, TONES, noise=0.01, tacho=True)
    rec = record_from_tacho(ts, "tacho", 1, source="synthetic")
    assert rec.speed_rpm == pytest.approx(1510.0, rel=1e-3)
    assert rec.speed_rpm == pytest.approx(1510.0, rel=1e-6)
    tr = order_track([rec], list(ORDERS))
    for o, (_k, (a0, a1, ph)) in enumerate(ORDERS.items()):
        np.testing.assert_allclose(np.abs(tr.amplitude[o, 0]), [a0, a1], rtol=5e-3)
        np.testing.assert_allclose(np.angle(tr.amplitude[o, 0] * np.exp(-1j * ph)), 0.0, atol=5e-3)
    # speed per file instead of a tachometer: the same amplitudes
    sig = ts.select([0, 1])
    tr2 = order_track([OperatingRecord(sig, 1510.0, "option", "synthetic")], list(ORDERS))
    np.testing.assert_allclose(tr2.amplitude_0pk, tr.amplitude_0pk, rtol=5e-3)


def test_linear_runup_orders_and_speed():
    """Linear run-up 600 -> 3000 rpm in 8 s, one pulse per revolution, noise 1 % of the order-28 line:
    in 100 rpm bins, the bin speed is the true mean speed over the bin's revolutions within 0.1 %,
    order 28 is 1 + rpm/3000 within 1 % and order 56 is 0.5 / 0.25 within 1 %."""
    ts, theta, _rpm, t = linear_runup(600.0, 3000.0, 8.0, noise=0.01)
    rec = record_from_tacho(ts, "tacho", 1, source="runup.h5")
    bins = split_speed_bins(rec, bin_rpm=100.0)
    assert len(bins) >= 20
    tr = order_track(bins, [28, 56])
    # true mean speed of each bin: whole revolutions from the exact angle theta(t) (pulse 0 at theta = 0)
    for i, b in enumerate(bins):
        a = b.angle_rad()
        n0 = np.ceil(a[0] / (2 * np.pi) - 1e-9)
        R = tr.revolutions[i]
        ta, tb = np.interp(2 * np.pi * np.array([n0, n0 + R]), theta, t)
        true_rpm = 60 * R / (tb - ta)
        assert tr.speeds_rpm[i] == pytest.approx(true_rpm, rel=1e-3)
    np.testing.assert_allclose(tr.of(28)[:, 0], 1 + tr.speeds_rpm / 3000, rtol=1e-2)
    np.testing.assert_allclose(tr.of(56)[:, 0], 0.5, rtol=1e-2)
    np.testing.assert_allclose(tr.of(56)[:, 1], 0.25, rtol=1e-2)
    np.testing.assert_allclose(np.angle(tr.amplitude[0, :, 0] * np.exp(-0.4j)), 0.0, atol=1e-2)


def test_pulse_times_sub_sample():
    """Rising edges timed to a small fraction of a sample (1 ppr at 1500 rpm, 25.6 kHz)."""
    ts, _theta = constant_speed(1500.0, 0.5, {}, {}, tacho=True)
    p = pulse_times(ts.data[2], FS)
    true = (2 * np.pi * np.arange(len(p)) + 1.0) / (2 * np.pi * 25.0)
    np.testing.assert_allclose(p, true, atol=0.01 / FS)


def test_waterfall_rows_are_the_records_spectra():
    """Two constant-speed records (1000 and 2000 rpm): one row per speed on one frequency axis, the order-28
    line of each row within 0.5 % of its amplitude (flat-top), RMS = 0-pk / sqrt(2)."""
    from emacorr.operating import OperatingRun, waterfall

    recs = []
    for rpm, a in ((2000.0, 1.5), (1000.0, 0.8)):
        ts, _ = constant_speed(rpm, 1.0, {28: (a, a / 2, 0.0)}, {}, noise=0.001)
        recs.append(OperatingRecord(ts, rpm, "option", f"{rpm:g}.csv"))
    wf = waterfall(OperatingRun.of(recs), segment_s=0.5)
    assert list(wf.speeds_rpm) == [1000.0, 2000.0] and wf.amplitude_0pk.shape[:2] == (2, 2)
    for i, (rpm, a) in enumerate(((1000.0, 0.8), (2000.0, 1.5))):
        k = int(np.argmin(np.abs(wf.frequency_hz - 28 * rpm / 60)))
        assert wf.amplitude_0pk[i, 0, k - 2:k + 3].max() == pytest.approx(a, rel=5e-3)
        assert wf.rms[i, 1, k - 2:k + 3].max() == pytest.approx(a / 2 / np.sqrt(2), rel=5e-3)
