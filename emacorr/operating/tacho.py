"""Speed and shaft angle from a tachometer pulse train, and a run-up split into speed bins.

Pulses: rising crossings of the mid level ``(min + max) / 2`` of the channel, with hysteresis
(the signal must fall below ``min + 0.25 (max - min)`` before the next pulse counts), each
timed to a fraction of a sample by linear interpolation between the two samples around the
crossing.  With ``pulses_per_rev`` pulses per revolution, pulse ``i`` is at shaft angle
``2 pi i / pulses_per_rev``; the angle between pulses is a cubic spline through the pulses
(not-a-knot: exact for a speed that changes linearly or quadratically in time, so for a
linear run-up).  Outside the first and last pulse the angle is not known: those samples are
dropped.  The angle is 0 at the first pulse, so order phases are relative to the tachometer.

:func:`split_speed_bins` cuts a run-up or coast-down into records of whole revolutions whose
mean speeds fall into bins of the given width (each becomes an
:class:`~emacorr.operating.run.OperatingRecord` with its own angle).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ParameterError
from ..timedata import TimeSet
from .run import OperatingRecord

__all__ = ["pulse_times", "record_from_tacho", "shaft_angle", "split_speed_bins"]


def pulse_times(signal, sample_rate_hz: float, *, t0_s: float = 0.0, where: str = "tachometer") -> np.ndarray:
    """Times (s) of the rising pulse edges of a tachometer signal (module docstring).

    Raises :class:`ParameterError` naming ``where`` when the channel holds fewer than 2 pulses.
    """
    x = np.asarray(signal, float).reshape(-1)
    lo_v, hi_v = (float(np.min(x)), float(np.max(x))) if len(x) else (0.0, 0.0)
    span = hi_v - lo_v
    if not span > 0 or len(x) < 3:
        raise ParameterError(f"{where}: found no pulses (the signal is constant at {lo_v:g}); expected a pulse "
                             "train, one or more pulses per revolution")
    mid = lo_v + 0.5 * span
    arm = lo_v + 0.25 * span
    up = np.flatnonzero((x[:-1] < mid) & (x[1:] >= mid))
    below = np.flatnonzero(x < arm)
    keep = []
    last = -1
    for i in up:
        # count this crossing only if the signal was below the arming level since the last pulse
        k = np.searchsorted(below, last + 1)
        if last < 0 or (k < len(below) and below[k] <= i):
            keep.append(i)
            last = i
    if len(keep) < 2:
        raise ParameterError(f"{where}: found {len(keep)} pulse(s) (signal {lo_v:g} to {hi_v:g}); expected at "
                             "least 2 rising edges to give a speed")
    i = np.asarray(keep)
    frac = (mid - x[i]) / (x[i + 1] - x[i])
    return float(t0_s) + (i + frac) / float(sample_rate_hz)


def shaft_angle(pulses_s: np.ndarray, pulses_per_rev: int, time_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shaft angle (rad) at ``time_s`` from the pulse times, and the mask of the samples between
    the first and the last pulse (where the angle is known)."""
    from scipy.interpolate import CubicSpline

    p = np.asarray(pulses_s, float)
    theta = 2 * np.pi * np.arange(len(p)) / int(pulses_per_rev)
    t = np.asarray(time_s, float)
    inside = (t >= p[0]) & (t <= p[-1])
    if len(p) >= 4:
        ang = CubicSpline(p, theta)(t[inside])
    else:
        ang = np.interp(t[inside], p, theta)
    return ang, inside


def record_from_tacho(ts: TimeSet, tacho: str | int, pulses_per_rev: int, *, source: str) -> OperatingRecord:
    """An :class:`OperatingRecord` of the other channels of ``ts`` with the speed and angle of
    the tachometer channel ``tacho`` (the samples outside the first and last pulse dropped)."""
    if isinstance(pulses_per_rev, bool) or not isinstance(pulses_per_rev, (int, np.integer)) or pulses_per_rev < 1:
        raise ParameterError(f"pulses_per_rev: expected an integer >= 1, found {pulses_per_rev!r}")
    k = ts.channel_index(tacho)
    where = f"{source}: tachometer channel {ts.channels[k]!r}"
    pulses = pulse_times(ts.data[k], ts.sample_rate_hz, t0_s=ts.t0_s, where=where)
    ang, inside = shaft_angle(pulses, pulses_per_rev, ts.time_s)
    rest = [i for i in range(ts.n_channels) if i != k]
    if not rest:
        raise ParameterError(f"{source}: holds only the tachometer channel {ts.channels[k]!r}; no sensor to analyse")
    sig = ts.select(rest)
    first = int(np.argmax(inside))
    sig = replace(sig, data=sig.data[:, inside], t0_s=float(ts.time_s[first]))
    revs = (len(pulses) - 1) / pulses_per_rev
    rpm = 60.0 * revs / (pulses[-1] - pulses[0])
    return OperatingRecord(sig, rpm, "tachometer", source, shaft_angle_rad=ang)


def split_speed_bins(rec: OperatingRecord, *, bin_rpm: float, min_revolutions: int = 4) -> list[OperatingRecord]:
    """Cut a run-up / coast-down record into records of whole revolutions, one per speed bin.

    Bins are ``[k bin_rpm - bin_rpm / 2, k bin_rpm + bin_rpm / 2)`` (centred on multiples of
    ``bin_rpm``); each revolution goes to the bin of its mean speed; a bin's consecutive whole
    revolutions form a record (its mean speed from its angle and duration).  Bins with fewer
    than ``min_revolutions`` revolutions are left out.
    """
    if not (np.isfinite(bin_rpm) and bin_rpm > 0):
        raise ParameterError(f"bin_rpm: expected > 0, found {bin_rpm}")
    ang = rec.angle_rad()
    t = rec.time.time_s
    n0 = int(np.ceil(ang[0] / (2 * np.pi) - 1e-12))
    n1 = int(np.floor(ang[-1] / (2 * np.pi) + 1e-12))
    if n1 - n0 < 1:
        raise ParameterError(f"{rec.source}: fewer than one whole revolution; cannot split into speed bins")
    rev_t = np.interp(2 * np.pi * np.arange(n0, n1 + 1), ang, t)  # time at each whole revolution
    rpm = 60.0 / np.diff(rev_t)
    b = np.round(rpm / bin_rpm).astype(int)
    out = []
    start = 0
    for j in range(1, len(b) + 1):
        if j == len(b) or b[j] != b[start]:
            n_rev = j - start
            if n_rev >= min_revolutions:
                ta, tb = rev_t[start], rev_t[j]
                # one sample either side, so that the record's angle spans its whole revolutions
                i0 = max(int(np.searchsorted(t, ta)) - 1, 0)
                i1 = min(int(np.searchsorted(t, tb, side="right")) + 1, len(t))
                m = slice(i0, i1)
                sub = replace(rec.time, data=rec.time.data[:, m], t0_s=float(t[i0]))
                out.append(OperatingRecord(sub, 60.0 * n_rev / (tb - ta), rec.speed_source,
                                           f"{rec.source} [{b[start] * bin_rpm:g} rpm bin]",
                                           shaft_angle_rad=ang[m]))
            start = j
    if not out:
        raise ParameterError(f"{rec.source}: no speed bin of {bin_rpm:g} rpm holds {min_revolutions} whole revolutions")
    return out
