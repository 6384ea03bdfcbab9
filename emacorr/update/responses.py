"""Responses and residual of model updating: paired frequencies and 1 - MAC.

At every evaluation the FE modes are correlated with the test afresh
(:func:`emacorr.correlate.correlate`: DOF mapping, MAC, optimal pairing), so a pair follows its
test mode when FE modes swap order while the parameters move.  The residual rows are, for the
*tracked* test modes (those paired at the start) that are paired now:

* ``(f_fe - f_test) / f_test / freq_std`` -- relative frequency error over the test frequency's
  relative standard deviation (the test confidence);
* ``(1 - MAC) / mac_std`` when ``use_mac``; with ``comac_weighted`` the MAC of these rows weights
  each test DOF by its CoMAC over the starting pairs (fixed for the run), so DOFs that correlate
  poorly (a wrong sensor direction, a node on a weld seam) count less.  Pairing itself always
  uses the plain MAC.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..correlate import Correlation, correlate
from ..errors import EmacorrWarning, ParameterError

__all__ = ["ResponseWeights", "Responses", "evaluate", "weighted_mac"]


@dataclass(frozen=True)
class ResponseWeights:
    """Test confidence: ``freq_std`` relative std of a test frequency (0.005 = 0.5 %), ``mac_std``
    std of a pair's 1 - MAC; ``use_mac`` adds the shape rows; ``comac_weighted`` weights the test
    DOFs of those rows by their CoMAC at the start."""

    freq_std: float = 0.005
    mac_std: float = 0.05
    use_mac: bool = True
    comac_weighted: bool = False

    def __post_init__(self) -> None:
        for name in ("freq_std", "mac_std"):
            val = float(getattr(self, name))
            if not (np.isfinite(val) and val > 0):
                raise ParameterError(f"ResponseWeights.{name}: expected > 0, found {val!r}")


@dataclass(frozen=True, eq=False)
class Responses:
    """One evaluation: the correlation, the tracked pairs (positions into the test and FE sets),
    their relative frequency errors and MACs."""

    correlation: Correlation
    test_index: np.ndarray
    fe_index: np.ndarray
    freq_error: np.ndarray
    mac: np.ndarray
    lost: tuple[int, ...] = ()

    def __len__(self) -> int:
        return len(self.test_index)

    def residual(self, w: ResponseWeights) -> np.ndarray:
        r = self.freq_error / w.freq_std
        if w.use_mac:
            r = np.r_[r, (1.0 - self.mac) / w.mac_std]
        return r

    def residual_on(self, test_modes, w: ResponseWeights) -> np.ndarray:
        """The weighted residual restricted to ``test_modes`` (positions), for comparisons between steps."""
        sel = np.isin(self.test_index, np.asarray(test_modes, np.int64))
        r = self.freq_error[sel] / w.freq_std
        if w.use_mac:
            r = np.r_[r, (1.0 - self.mac[sel]) / w.mac_std]
        return r


def weighted_mac(a: np.ndarray, b: np.ndarray, dof_weights: np.ndarray) -> np.ndarray:
    """MAC of paired columns ``a[:, k]``, ``b[:, k]`` with DOF weights ``w``: |a^H W b|^2 / (a^H W a)(b^H W b)."""
    sw = np.sqrt(np.asarray(dof_weights, float))[:, None]
    A, B = a * sw, b * sw
    num = np.abs(np.einsum("ij,ij->j", A.conj(), B)) ** 2
    return num / (np.einsum("ij,ij->j", A.conj(), A).real * np.einsum("ij,ij->j", B.conj(), B).real)


def evaluate(test, fe, *, tracked=None, test_geometry=None, fe_geometry=None, min_mac: float = 0.6,
             freq_window_pct: float | None = None, quiet: bool = True, dof_weights=None,
             **map_options) -> Responses:
    """Correlate ``fe`` with ``test`` and keep the pairs of the ``tracked`` test modes (None: all paired).

    ``dof_weights`` (one per mapped test DOF): the MAC of the residual rows is the weighted one."""
    with warnings.catch_warnings():
        if quiet:
            warnings.simplefilter("ignore", EmacorrWarning)
        c = correlate(test, fe, test_geometry=test_geometry, fe_geometry=fe_geometry, min_mac=min_mac,
                      freq_window_pct=freq_window_pct, **map_options)
    p = c.pairing
    if tracked is None:
        sel = np.ones(len(p), bool)
        lost: tuple[int, ...] = ()
    else:
        tr = np.asarray(tracked, np.int64)
        sel = np.isin(p.test_index, tr)
        lost = tuple(int(i) for i in np.setdiff1d(tr, p.test_index))
    ti, fi = p.test_index[sel], p.fe_index[sel]
    th, fh = p.test_hz[sel], p.fe_hz[sel]
    if np.any(th <= 0):
        raise ParameterError("model updating: paired test frequencies must be > 0 Hz (rigid-body modes are not "
                             "updating targets)")
    m = np.asarray(p.mac)[sel]
    if dof_weights is not None and len(ti):
        m = weighted_mac(np.asarray(c.test.shapes)[:, ti], np.asarray(c.fe_at_test.shapes)[:, fi], dof_weights)
    return Responses(c, ti, fi, (fh - th) / th, m, lost)
