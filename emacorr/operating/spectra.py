"""Averaged amplitude spectra of operating records, and the waterfall against speed.

Conventions are the simulator's (:mod:`emacorr.sim.spectra`): one-sided, 0-pk amplitude
``A[k] = 2 |X[k]| / sum(w)`` (``|X[0]| / sum(w)`` at DC), RMS = 0-pk / sqrt(2), each labelled in
:class:`~emacorr.sim.spectra.AmplitudeSpectrum` (``window``, ``unit``).  Dividing by the
window's sum is the coherent-gain correction: a tone on a line gets its exact amplitude with
any window.  A measured tone is rarely on a line: the default window is the flat-top
(:func:`scipy.signal.get_window` ``"flattop"``, periodic), whose peak reads a tone anywhere
between two lines within 0.12 % (its scalloping loss, measured on 4096-point segments), against
-15 % for Hann and -36 % for the rectangular window (Harris 1978, Table 1).  Segments of ``segment_s`` with 50 % overlap
are averaged in power (RMS averaging: a steady tone keeps its amplitude, noise its RMS).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..sim.spectra import AmplitudeSpectrum
from .run import OperatingRecord, OperatingRun

__all__ = ["WINDOWS", "Waterfall", "averaged_spectrum", "waterfall"]

WINDOWS = ("flattop", "hann", "rectangular")


def _window(name: str, n: int) -> np.ndarray:
    if name == "rectangular":
        return np.ones(n)
    if name == "hann":
        return 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)  # periodic, as emacorr.sim.spectra
    if name == "flattop":
        from scipy.signal import get_window

        return get_window("flattop", n, fftbins=True)
    raise ParameterError(f"window: expected one of {WINDOWS}, found {name!r}")


def averaged_spectrum(x, sample_rate_hz: float, *, segment_s: float | None = None, window: str = "flattop",
                      overlap: float = 0.5, unit: str = "") -> AmplitudeSpectrum:
    """Power-averaged amplitude spectrum along the last axis (module docstring).

    ``segment_s``: segment length (default: the whole record, one segment); its inverse is the
    line spacing.  ``overlap``: fraction of a segment, 0 <= overlap < 1."""
    x = np.asarray(x, float)
    fs = float(sample_rate_hz)
    if not (np.isfinite(fs) and fs > 0):
        raise ParameterError(f"sample_rate_hz: expected > 0, found {sample_rate_hz}")
    n_all = x.shape[-1]
    n = n_all if segment_s is None else int(round(float(segment_s) * fs))
    if n < 8 or n > n_all:
        raise ParameterError(f"segment_s: expected 8 samples to the record's {n_all / fs:g} s, found {segment_s} "
                             f"({n} samples)")
    if not 0 <= overlap < 1:
        raise ParameterError(f"overlap: expected 0 <= overlap < 1, found {overlap}")
    step = max(int(round(n * (1 - overlap))), 1)
    starts = np.arange(0, n_all - n + 1, step)
    w = _window(window, n)
    p = np.zeros(x.shape[:-1] + (n // 2 + 1,))
    for s in starts:
        X = np.fft.rfft(x[..., s:s + n] * w, axis=-1)
        p += np.abs(X) ** 2
    a = 2.0 * np.sqrt(p / len(starts)) / np.sum(w)
    a[..., 0] *= 0.5
    if n % 2 == 0:
        a[..., -1] *= 0.5
    return AmplitudeSpectrum(np.fft.rfftfreq(n, 1.0 / fs), a, window, unit)


def record_spectrum(rec: OperatingRecord, **kw) -> AmplitudeSpectrum:
    """:func:`averaged_spectrum` of a record's channels (unit: the first channel's)."""
    return averaged_spectrum(rec.time.data, rec.time.sample_rate_hz, unit=rec.time.units[0] if rec.time.units else "",
                             **kw)


class Waterfall:
    """Spectra of a run against speed: ``amplitude_0pk[i, s, f]`` at ``speeds_rpm[i]``."""

    def __init__(self, speeds_rpm, frequency_hz, amplitude_0pk, channels, window: str, unit: str) -> None:
        self.speeds_rpm = np.asarray(speeds_rpm, float)
        self.frequency_hz = np.asarray(frequency_hz, float)
        self.amplitude_0pk = np.asarray(amplitude_0pk, float)
        self.channels = tuple(channels)
        self.window = window
        self.unit = unit

    @property
    def rms(self) -> np.ndarray:
        r = self.amplitude_0pk / np.sqrt(2.0)
        r[..., 0] = self.amplitude_0pk[..., 0]
        return r


def waterfall(run: OperatingRun, *, segment_s: float | None = None, window: str = "flattop") -> Waterfall:
    """One averaged spectrum per record, on one frequency axis (one sample rate and segment length;
    default segment: the shortest record)."""
    fs = {r.time.sample_rate_hz for r in run.records}
    if len(fs) != 1:
        raise ParameterError(f"waterfall: the records have different sample rates {sorted(fs)}; resample them first")
    fs0 = fs.pop()
    if segment_s is None:
        segment_s = min(r.time.n_samples for r in run.records) / fs0
    specs = [record_spectrum(r, segment_s=segment_s, window=window) for r in run.records]
    return Waterfall(run.speeds_rpm, specs[0].frequency_hz, np.stack([s.amplitude_0pk for s in specs]), run.channels,
                     window, specs[0].unit)
