"""Model order from the data: a mode count from the FRFs, and the pLSCF order range it needs.

With ``n_i`` references a pLSCF model of order ``n`` has ``n n_i`` poles, ``n n_i / 2``
complex pairs, shared by the physical modes of the band, the modes just outside it (their
tails), and noise.  On the bundled data the physical columns settle at about two to three
times the minimum order ``2 N / n_i`` for ``N`` modes; the plan therefore asks for

    max_order = clip(ceil(factor * 2 N / n_i) + 10,  40,  min(cap, n_f - 1))

with ``factor`` 2.5, ``cap`` 240 and ``n_f`` the lines of the fitted band (pLSCF needs
``n_f >= order + 1``).  ``N`` is the larger of

* the numerical rank of the FRF matrix (:func:`count_rank`: singular values above 5x their
  median; one per real mode, two per complex one; not used with fewer than 4 FRFs), and
* the number of peaks of the CMIF curves (the singular values of H at each line,
  :func:`emacorr.ema.indicators.cmif`) with a prominence of at least 3 dB
  (``scipy.signal.find_peaks``) and, in FRF units, of at least ``NOISE_PROMINENCE`` (5) times the
  curve's noise level (:func:`noise_level`: each FRF's noise from its second differences, which
  a resonance spanning several lines barely has), a peak of a lower curve counting only where no
  higher curve peaks within two lines, and only at lines whose mean coherence (when known) is >= 0.6.
  Without the noise criterion the ripple of the noise in the valleys (antiresonances) and on the
  lower curves counted as modes: 17-39 peaks for the 8 modes of the outside reviewer's random
  5-FRF systems with 2 % noise, 5-10 with it (tests/ema/test_order_plan.py).

:func:`emacorr.ema.fit` raises the ceiling (1.6x, at most twice, never past the cap) when a
confident mode's column only starts in the top 40 % of the orders, and warns when it cannot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..frf import FRFSet
from .indicators import cmif

__all__ = ["OrderPlan", "count_cmif_peaks", "count_rank", "noise_level", "plan_orders"]

#: highest order the automatic plan asks for (the cost grows with the square of the order)
ORDER_CAP = 240
#: the first automatic ceiling never goes below this
ORDER_FLOOR = 40
#: the FRF-matrix rank counts modes only with at least this many FRFs (and lines)
RANK_MIN_FRFS = 4
#: a CMIF peak counts only with a prominence of at least this many times the curve's noise level
NOISE_PROMINENCE = 5.0


@dataclass(frozen=True)
class OrderPlan:
    """The order range of a fit and where it came from.

    ``min_order``, ``max_order`` (inclusive), ``step``; ``n_modes_estimate`` the CMIF peak count
    (None when the user gave the order); ``source`` "auto" or "user"; ``raised`` how many times
    the automatic ceiling was raised; ``reason`` one sentence for people.
    """

    min_order: int
    max_order: int
    step: int
    n_modes_estimate: int | None
    source: str
    reason: str
    raised: int = 0
    cap: int = ORDER_CAP

    @property
    def orders(self) -> range:
        return range(self.min_order, self.max_order + 1, self.step)

    def as_dict(self) -> dict:
        return {"min_order": self.min_order, "max_order": self.max_order, "step": self.step,
                "n_modes_estimate": self.n_modes_estimate, "source": self.source, "raised": self.raised,
                "reason": self.reason}


def _peaks(y: np.ndarray, prominence: float) -> np.ndarray:
    """Indices of local maxima of ``y`` whose prominence (``scipy.signal.find_peaks``: the height
    above the higher of the two lowest points on either side, searched up to the next higher
    peak) is at least ``prominence``."""
    from scipy.signal import find_peaks

    idx, _ = find_peaks(y, prominence=prominence)
    return idx


def noise_level(frf: FRFSet) -> float:
    """The noise level of the CMIF curves of ``frf`` (FRF units): ``sqrt(sum sigma_oi^2 / n_i)``, with
    ``sigma_oi`` the noise RMS of FRF (o, i) estimated from its second differences over the lines
    (``median |H[k+1] - 2 H[k] + H[k-1]| / sqrt(6 ln 2)``: for complex Gaussian noise the second
    difference has 6 times its variance, and the median of a Rayleigh variable is sqrt(ln 2) times its
    RMS; a resonance a few lines wide touches few lines, so the median is the noise).  0 with fewer
    than 3 lines."""
    d = np.asarray(frf.data)
    if d.shape[-1] < 3:
        return 0.0
    d2 = d[..., 2:] - 2 * d[..., 1:-1] + d[..., :-2]
    sigma = np.median(np.abs(d2), axis=-1) / np.sqrt(6 * np.log(2))
    return float(np.sqrt(np.sum(sigma**2) / d.shape[1]))


def count_cmif_peaks(frf: FRFSet, *, prominence_db: float = 3.0, min_coherence: float = 0.6,
                     noise_prominence: float = NOISE_PROMINENCE) -> tuple[int, np.ndarray]:
    """(number of modes, their line indices) estimated from the CMIF peaks of ``frf`` (see module doc).

    Where the FRFs carry coherence, peaks at lines whose mean coherence is below
    ``min_coherence`` are noise and are not counted; a peak whose prominence in FRF units is below
    ``noise_prominence`` times :func:`noise_level` is the noise's, not a mode's.
    """
    from scipy.signal import find_peaks

    cm = cmif(frf)
    floor = noise_prominence * noise_level(frf)
    ok = np.ones(frf.n_lines, bool)
    if frf.coherence is not None:
        ok = np.mean(frf.coherence, axis=(0, 1)) >= min_coherence
    tiny = np.finfo(float).tiny
    found: list[int] = []
    for row in cm:
        if not np.any(row > 0):
            continue
        y = 20 * np.log10(np.maximum(row, tiny))
        loud = set(find_peaks(row, prominence=floor)[0].tolist()) if floor > 0 else None
        for k in _peaks(y, prominence_db):
            if ok[k] and (loud is None or k in loud) and not any(abs(k - j) <= 2 for j in found):
                found.append(int(k))
    found.sort()
    return len(found), np.asarray(found, dtype=int)


def count_rank(frf: FRFSet, *, ratio: float = 5.0, max_rows: int = 128, seed: int = 0) -> int:
    """Numerical rank of the FRF matrix (rows: the n_o n_i FRFs, columns: the lines): the number of
    its singular values above ``ratio`` times their median (the noise level).  Each mode adds one
    (real shape) or two (complex shape) to the rank.  0 with fewer than 4 FRFs (a single FRF has
    rank 1 whatever it holds).  More than ``max_rows`` FRFs are first compressed by a seeded
    Gaussian sketch (the rank below ``max_rows`` is kept)."""
    n_o, n_i, n_f = frf.shape
    h = np.asarray(frf.data).reshape(n_o * n_i, n_f)
    if h.shape[0] < RANK_MIN_FRFS or n_f < RANK_MIN_FRFS:
        return 0
    if h.shape[0] > max_rows:
        rng = np.random.default_rng(seed)
        h = rng.standard_normal((max_rows, h.shape[0])) @ h
    s = np.linalg.svd(h, compute_uv=False)
    keep = min(len(s), n_f)
    s = s[:keep]
    return int(np.count_nonzero(s > ratio * np.median(s)))


def plan_orders(
    frf: FRFSet,
    *,
    factor: float = 2.5,
    min_order: int = 2,
    step: int = 1,
    cap: int = ORDER_CAP,
) -> OrderPlan:
    """The automatic order range for the band of ``frf`` (the lines that will be fitted)."""
    _n_o, n_i, n_f = frf.shape
    n_peaks, _ = count_cmif_peaks(frf)
    n_rank = count_rank(frf)
    n_modes = max(n_peaks, n_rank)
    top = int(np.ceil(factor * 2 * max(n_modes, 1) / n_i)) + 10
    top = int(min(max(top, ORDER_FLOOR), cap, n_f - 1))
    top = max(top, min_order)
    n_frf = frf.shape[0] * n_i
    rank = (f"FRF matrix rank {n_rank}" if n_frf >= RANK_MIN_FRFS and n_f >= RANK_MIN_FRFS
            else f"FRF matrix rank not used ({n_frf} FRF{'s' if n_frf != 1 else ''}, needs {RANK_MIN_FRFS})")
    reason = (f"{n_peaks} CMIF peaks, {rank} in {frf.frequency_hz[0]:g}..{frf.frequency_hz[-1]:g} Hz, "
              f"{n_i} reference(s), {n_f} lines: orders {min_order}..{top}")
    return OrderPlan(min_order=int(min_order), max_order=top, step=int(step), n_modes_estimate=int(n_modes),
                     source="auto", reason=reason, cap=int(min(cap, n_f - 1)))
