"""Output weighting of the pole estimation: each response (FRF row) divided by its RMS over the fitted band.

pLSCF minimises one sum of squared equation errors over all FRFs, so an output whose FRFs are ten
times larger (a driving point, a record in g among records in m/s^2, another sensor sensitivity)
weighs a hundred times more, and the noise and model errors of that one output decide the
denominator: the other outputs' modes come out as spurious or missed columns.  The standard remedy
of pLSCF / PolyMAX practice is to weight each output by the inverse of its RMS (or noise level) in
the band (Peeters, Van der Auweraer, Guillaume & Leuridan, "The PolyMAX frequency-domain method: a
new standard for modal parameter estimation?", Shock and Vibration 11 (2004) 395-409, section 2;
Guillaume, Verboven, Vanlanduit, Van der Auweraer & Peeters, "A poly-reference implementation of the
least-squares complex frequency-domain estimator", IMAC XXI, 2003): the output-dependent numerator
absorbs the weight exactly, so the poles of exact data are unchanged and the estimate no longer
depends on the units or the scale of each output.  ``fit(..., output_weights=True)`` (``emacorr fit
--weight-outputs``) estimates the poles (and plans the orders, selects, refines and tests the shapes'
MPC) on the weighted FRFs and fits the reported residues by LSFD on the original data.  It is off by
default: on the virtual housing test (output RMS spread 600x, noise 1 % of each output's RMS) the equal
weighting lifts the noise of the weakly responding outputs and changes which of the close columns at
2704-2915 Hz become modes (tests/ema/test_band_invariance.py pins the unweighted result).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..frf import FRFSet

__all__ = ["output_rms", "weight_outputs"]


def output_rms(frf: FRFSet, f_lo_hz: float, f_hi_hz: float) -> np.ndarray:
    """(n_o,) RMS of each output's FRFs (all references) over the lines in ``f_lo_hz..f_hi_hz``;
    an output that is zero there gets 1 (left as it is)."""
    d = np.asarray(frf.band(f_lo_hz, f_hi_hz).data)
    rms = np.sqrt(np.mean(np.abs(d) ** 2, axis=(1, 2)))
    return np.where((rms > 0) & np.isfinite(rms), rms, 1.0)


def weight_outputs(frf: FRFSet, f_lo_hz: float, f_hi_hz: float) -> FRFSet:
    """``frf`` with each output divided by its RMS over ``f_lo_hz..f_hi_hz`` (:func:`output_rms`)
    relative to their geometric mean (so that the set keeps its overall magnitude)."""
    rms = output_rms(frf, f_lo_hz, f_hi_hz)
    w = np.exp(np.mean(np.log(rms))) / rms
    return replace(frf, data=np.asarray(frf.data) * w[:, None, None])
