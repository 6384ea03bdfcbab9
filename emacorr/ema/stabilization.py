"""Stabilization diagram: each pole compared with the nearest pole of the previous order.

A pole of order ``n`` is

* stable in frequency when ``|f - f_prev| / f_prev <= freq_tol`` (default 1 %),
* stable in damping when ``|zeta - zeta_prev| / zeta_prev <= damp_tol`` (5 %),
* stable in vector when ``1 - MAC(l, l_prev) <= vec_tol`` (2 %), ``l`` the
  participation vector (with one reference this is always true),

against the pole of the previous solved order nearest to it in frequency.
"Stable" means all three.  Status codes (as on commercial charts):
``"o"`` new, ``"f"`` frequency only, ``"d"`` frequency and damping,
``"v"`` frequency and vector, ``"s"`` stable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .plscf import PoleEstimates

__all__ = ["STATUS_CODES", "StabilizationResult", "stabilize"]

STATUS_CODES = ("o", "f", "d", "v", "s")


@dataclass(frozen=True, eq=False)
class StabilizationResult:
    """All poles of a pLSCF run with their stability against the previous order.

    Flat arrays of length ``n_poles`` (all orders concatenated):
    ``order``, ``pole`` (rad/s), ``frequency_hz``, ``damping_ratio``,
    ``participation`` (n_poles, n_i), ``status`` (codes "o f d v s"),
    ``stable_f``, ``stable_d``, ``stable_v`` (bool).
    """

    order: np.ndarray
    pole: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    participation: np.ndarray
    status: np.ndarray
    stable_f: np.ndarray
    stable_d: np.ndarray
    stable_v: np.ndarray
    freq_tol: float
    damp_tol: float
    vec_tol: float
    f_lo_hz: float
    f_hi_hz: float

    @property
    def stable(self) -> np.ndarray:
        """(n_poles,) bool: stable in frequency, damping and vector."""
        return self.stable_f & self.stable_d & self.stable_v

    @property
    def n_stable(self) -> int:
        return int(np.count_nonzero(self.stable))

    def counts(self) -> dict[str, int]:
        return {c: int(np.count_nonzero(self.status == c)) for c in STATUS_CODES}


def _vec_mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise MAC of complex vectors (n, k)."""
    num = np.abs(np.sum(np.conj(a) * b, axis=1)) ** 2
    den = np.sum(np.abs(a) ** 2, axis=1) * np.sum(np.abs(b) ** 2, axis=1)
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def stabilize(
    poles: PoleEstimates,
    *,
    freq_tol: float = 0.01,
    damp_tol: float = 0.05,
    vec_tol: float = 0.02,
) -> StabilizationResult:
    """Mark each pole stable or not against the previous solved order."""
    for name, val in (("freq_tol", freq_tol), ("damp_tol", damp_tol), ("vec_tol", vec_tol)):
        if not (np.isfinite(val) and val > 0):
            raise ParameterError(f"stabilize {name}: expected a positive fraction, found {val}")
    order, pole, part, _ = poles.flat()
    fr = np.abs(pole) / (2 * np.pi)
    zeta = -pole.real / np.where(np.abs(pole) > 0, np.abs(pole), 1.0)
    sf = np.zeros(len(pole), bool)
    sd = np.zeros(len(pole), bool)
    sv = np.zeros(len(pole), bool)
    starts = np.concatenate([[0], np.cumsum([len(p) for p in poles.poles])])
    # per pole with a previous solved order: the index (into the flat arrays) of the pole of that
    # order nearest in frequency; then the three tests for all those poles at once
    cur, near = [], []
    for k in range(1, len(poles.orders)):
        a0, a1 = starts[k - 1], starts[k]
        b0, b1 = starts[k], starts[k + 1]
        if a1 == a0 or b1 == b0:
            continue
        cur.append(np.arange(b0, b1))
        near.append(a0 + np.argmin(np.abs(fr[b0:b1, None] - fr[None, a0:a1]), axis=1))
    if cur:
        i, j = np.concatenate(cur), np.concatenate(near)
        sf[i] = np.abs(fr[i] - fr[j]) <= freq_tol * fr[j]
        sd[i] = np.abs(zeta[i] - zeta[j]) <= damp_tol * np.abs(zeta[j])
        sv[i] = (1 - _vec_mac(part[i], part[j])) <= vec_tol
    status = np.full(len(pole), "o", dtype="<U1")
    status[sf] = "f"
    status[sf & sd] = "d"
    status[sf & sv & ~sd] = "v"
    status[sf & sd & sv] = "s"
    return StabilizationResult(
        order=order,
        pole=pole,
        frequency_hz=fr,
        damping_ratio=zeta,
        participation=part,
        status=status,
        stable_f=sf,
        stable_d=sd & sf,
        stable_v=sv & sf,
        freq_tol=float(freq_tol),
        damp_tol=float(damp_tol),
        vec_tol=float(vec_tol),
        f_lo_hz=poles.f_lo_hz,
        f_hi_hz=poles.f_hi_hz,
    )
