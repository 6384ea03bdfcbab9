"""Computed order tracking: resample to the shaft angle, then a DFT over whole revolutions.

For each record the signals are resampled at ``samples_per_rev`` equal steps of shaft angle
over the whole revolutions the record spans (angle from the tachometer, or that of the
constant speed).  The resampling upsamples 4 x (polyphase FIR, :func:`scipy.signal.resample_poly` with a
257-tap Kaiser (beta 8) low-pass) and interpolates that with a cubic spline: the two together
reproduce a tone to 3e-5 of its amplitude up to a fifth of the sample rate and 2e-4 up to a
third (measured on 25.6 kHz records); where the angle steps fall on the samples
themselves (a constant speed whose samples per revolution are an integer, as the simulator
writes) the samples are taken as they are.

Over ``R`` whole revolutions an order ``k`` (cycles per revolution) is DFT line ``k R`` of the
angle record: its 0-pk amplitude is ``2 |sum_m x_m exp(-2j pi k m / spr)| / (R spr)``, exact
(no leakage, no window) for every order whose ``k R`` is an integer -- the convention of the
simulator's spectra (:mod:`emacorr.sim.spectra`).  The complex value ``A`` is such that the
order's signal is ``Re(A exp(j k theta))``, with theta = 0 at a tachometer pulse.  RMS = 0-pk /
sqrt(2).  Over a run-up bin the amplitude is the mean over the bin's revolutions.

Refused, naming the file: a sample rate not above twice the highest order frequency (the
highest order at the highest instantaneous speed of the record).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..dofs import Dofs
from ..errors import ParameterError
from .run import OperatingRecord, OperatingRun

__all__ = ["OrderTrack", "check_sample_rate", "order_track", "parse_orders", "resample_to_angle"]

UPSAMPLE = 4
_HALF = 32  # filter half length in original samples


@dataclass(frozen=True, eq=False)
class OrderTrack:
    """Order amplitudes against speed: ``amplitude[o, i, s]`` complex 0-pk (SI, e.g. m/s^2) of
    order ``orders[o]`` in record ``i`` (mean speed ``speeds_rpm[i]``) at channel ``channels[s]``."""

    speeds_rpm: np.ndarray
    orders: tuple[float, ...]
    channels: tuple[str, ...]
    amplitude: np.ndarray
    revolutions: np.ndarray
    dofs: Dofs | None = None
    units: tuple[str, ...] = ()
    sources: tuple[str, ...] = ()

    @property
    def amplitude_0pk(self) -> np.ndarray:
        return np.abs(self.amplitude)

    @property
    def rms(self) -> np.ndarray:
        return np.abs(self.amplitude) / np.sqrt(2.0)

    def of(self, order: float) -> np.ndarray:
        """(n_speeds, n_channels) 0-pk amplitude of one order."""
        for o, k in enumerate(self.orders):
            if abs(k - float(order)) < 1e-9:
                return np.abs(self.amplitude[o])
        raise ParameterError(f"order {order:g}: not among the tracked orders {[float(k) for k in self.orders]}")


def parse_orders(text, *, name: str = "--orders") -> tuple[float, ...]:
    """'28,56,84' -> (28.0, 56.0, 84.0); an error names the option."""
    try:
        vals = tuple(float(x) for x in str(text).split(",") if x.strip())
    except ValueError as exc:
        raise ParameterError(f"{name}: expected comma-separated orders (cycles per revolution), found {text!r}") from exc
    if not vals or any(not (np.isfinite(k) and k > 0) for k in vals):
        raise ParameterError(f"{name}: expected orders > 0, found {text!r}")
    return tuple(dict.fromkeys(vals))  # an order given twice is compared once


def _inst_rpm(rec: OperatingRecord) -> np.ndarray:
    if rec.shaft_angle_rad is None:
        return np.array([rec.speed_rpm])
    a, t = rec.shaft_angle_rad, rec.time.time_s
    return np.gradient(a, t) * 60.0 / (2 * np.pi) if len(a) > 1 else np.array([rec.speed_rpm])


def check_sample_rate(rec: OperatingRecord, orders: Sequence[float]) -> None:
    """Refuse a record whose sample rate is not above twice its highest order frequency."""
    fs = rec.time.sample_rate_hz
    k = float(max(orders))
    rpm = float(np.max(_inst_rpm(rec)))
    f = k * rpm / 60.0
    if not fs > 2 * f:
        raise ParameterError(
            f"{rec.source}: sample rate {fs:g} Hz is not above twice the highest order frequency: order {k:g} at "
            f"{rpm:.0f} rpm is {f:.6g} Hz (needs a sample rate above {2 * f:.6g} Hz, or lower orders)")


def _whole_revs(orders: Sequence[float], n_revs: int, source: str) -> int:
    for r in range(n_revs, 0, -1):
        if all(abs(k * r - round(k * r)) < 1e-9 for k in orders):
            return r
    raise ParameterError(f"{source}: the record spans {n_revs} whole revolution(s); orders {list(orders)} need more "
                         "for every order to fall on a line (order x revolutions an integer)")


def resample_to_angle(rec: OperatingRecord, *, samples_per_rev: int | None = None, orders: Sequence[float] = ()):
    """The record's signals at equal steps of shaft angle over its whole revolutions:
    ``(x (n_channels, R * spr), R, spr)``; with ``orders``, R is cut so that every order falls
    on a DFT line.  Default ``spr``: at least the sample rate over the lowest speed (no content
    of the record folds over) and above twice the highest order."""
    ang = rec.angle_rad()
    ts = rec.time
    fs = ts.sample_rate_hz
    if samples_per_rev is None:
        rpm_min = float(np.min(_inst_rpm(rec)))
        raw = fs * 60.0 / rpm_min
        if rec.shaft_angle_rad is None and abs(raw - round(raw)) < 1e-6 * raw:
            samples_per_rev = int(round(raw))
        else:
            samples_per_rev = int(2 * np.ceil(raw / 2))
        if len(orders):
            samples_per_rev = max(samples_per_rev, int(2 * np.ceil(max(orders) + 1)))
    spr = int(samples_per_rev)
    if spr < 4:
        raise ParameterError(f"samples_per_rev: expected >= 4, found {samples_per_rev}")
    # n samples span n sample steps: the last angle step of a record of whole revolutions ends on
    # the next revolution; the angle grid's last point (one step before it) must lie inside the record
    n0 = int(np.ceil(ang[0] / (2 * np.pi) - 1e-9))
    step = ang[-1] - ang[-2] if len(ang) > 1 else 0.0
    n1 = int(np.floor((ang[-1] + step) / (2 * np.pi) + 1e-9))
    if 2 * np.pi * (n1 - 1.0 / spr) > ang[-1] + 1e-9 * max(abs(ang[-1]), 1.0):
        n1 -= 1
    if n1 - n0 < 1:
        raise ParameterError(f"{rec.source}: spans less than one whole revolution ({(ang[-1] - ang[0]) / (2 * np.pi):.3g}); "
                             "order tracking needs whole revolutions")
    R = _whole_revs(orders, n1 - n0, rec.source) if len(orders) else n1 - n0
    exact = None
    theta = 2 * np.pi * (n0 + np.arange(R * spr) / spr)
    t = ts.time_s
    tg = np.interp(theta, ang, t)
    pos = (tg - ts.t0_s) * fs
    idx = np.round(pos).astype(np.int64)
    if rec.shaft_angle_rad is None and np.max(np.abs(pos - idx)) < 1e-6 and idx[-1] < ts.n_samples:
        exact = ts.data[:, idx]
    if exact is not None:
        return exact, R, spr
    from scipy.interpolate import CubicSpline
    from scipy.signal import firwin, resample_poly

    lo = max(int(np.floor(pos[0])) - _HALF, 0)
    hi = min(int(np.ceil(pos[-1])) + _HALF + 1, ts.n_samples)
    h = firwin(2 * _HALF * UPSAMPLE + 1, 1.0 / UPSAMPLE, window=("kaiser", 8.0))
    xu = resample_poly(ts.data[:, lo:hi], UPSAMPLE, 1, axis=-1, window=h, padtype="line")
    tu = t[lo] + np.arange(xu.shape[-1]) / (UPSAMPLE * fs)
    xg = CubicSpline(tu, xu, axis=-1)(tg)
    return xg, R, spr


def order_track(run: OperatingRun | Sequence[OperatingRecord], orders: Sequence[float], *,
                samples_per_rev: int | None = None) -> OrderTrack:
    """Track ``orders`` in every record of ``run`` (module docstring)."""
    recs = run.records if isinstance(run, OperatingRun) else tuple(run)
    orders = tuple(float(k) for k in orders)
    if not orders or any(not (np.isfinite(k) and k > 0) for k in orders):
        raise ParameterError(f"orders: expected orders > 0, found {list(orders)}")
    amp = np.zeros((len(orders), len(recs), recs[0].time.n_channels), complex)
    revs = np.zeros(len(recs), int)
    speeds = np.zeros(len(recs))
    for i, rec in enumerate(recs):
        check_sample_rate(rec, orders)
        x, R, spr = resample_to_angle(rec, samples_per_rev=samples_per_rev, orders=orders)
        M = R * spr
        m = np.arange(M)
        for o, k in enumerate(orders):
            kk = int(round(k * R))
            if not kk < M // 2:
                raise ParameterError(f"{rec.source}: order {k:g} is above half of {spr} samples per revolution")
            amp[o, i] = 2.0 * (x @ np.exp(-2j * np.pi * kk * m / M)) / M
        revs[i] = R
        ang = rec.angle_rad()
        t = rec.time.time_s
        n0 = np.ceil(ang[0] / (2 * np.pi) - 1e-9)
        ta, tb = np.interp(2 * np.pi * np.array([n0, n0 + R]), ang, t)
        if len(ang) > 1 and 2 * np.pi * (n0 + R) > ang[-1]:  # the last revolution ends within the last sample step
            tb = t[-1] + (2 * np.pi * (n0 + R) - ang[-1]) / (ang[-1] - ang[-2]) * (t[-1] - t[-2])
        speeds[i] = 60.0 * R / (tb - ta) if rec.shaft_angle_rad is not None else rec.speed_rpm
    r0 = recs[0]
    return OrderTrack(speeds, orders, r0.channels, amp, revs, r0.time.dofs, r0.time.units,
                      tuple(r.source for r in recs))
