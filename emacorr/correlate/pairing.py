"""Optimal test-FE mode pairing: maximise the total pairing score (Hungarian algorithm).

:func:`pair_modes` solves the linear assignment problem (``scipy.optimize.linear_sum_assignment``)
on the score

    s_ij = MAC_ij - freq_weight * |f_fe,j - f_test,i| / f_test,i

(``freq_weight`` default 1: one unit of MAC per 100 % frequency difference, so 5 % costs 0.05;
0 gives the plain total-MAC assignment).  MAC alone cannot tell two FE modes of nearly the same
shape apart -- a local panel mode and its neighbour, say -- while the frequency can: test 1484 Hz
against FE 1515 Hz (2.1 %, MAC 0.8748) and FE 1590 Hz (7.1 %, MAC 0.8815) scores 0.8538 against
0.8105 and pairs with 1515 Hz, where MAC alone takes 1590 Hz on a 0.007 difference.  Whether a pair
is allowed is still decided on MAC (``>= min_mac``) and the optional frequency window alone, and
entries that cannot be pairs are excluded *before* the assignment, so a forbidden pair never
steals a mode from an allowed one.  Both sides' unpaired modes are listed.

**Ambiguous pairs**: a pair for which another allowed candidate (another FE mode for that test
mode, or another test mode for that FE mode) has a MAC within ``ambiguity_margin`` (default 0.02)
of the pair's is listed in ``Pairing.ambiguous`` with both candidates (the correlation warns).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from .. import _validate as v
from ..errors import DimensionError, ParameterError
from .mac import frequency_error_pct

__all__ = ["DEFAULT_AMBIGUITY_MARGIN", "DEFAULT_FREQ_WEIGHT", "DEFAULT_MIN_MAC", "AmbiguousPair", "Pairing", "pair_modes"]

DEFAULT_MIN_MAC = 0.6
DEFAULT_FREQ_WEIGHT = 1.0
DEFAULT_AMBIGUITY_MARGIN = 0.02


@dataclass(frozen=True)
class AmbiguousPair:
    """A pair (``test_index``, ``fe_index``, 0-based) and a competing candidate within the MAC margin:
    ``other_fe`` (another FE mode for the same test mode) or ``other_test`` (another test mode for
    the same FE mode), the other -1.  ``mac``/``other_mac`` and the pairing scores of both."""

    test_index: int
    fe_index: int
    other_test: int
    other_fe: int
    mac: float
    other_mac: float
    score: float
    other_score: float

    def describe(self, test_hz, fe_hz) -> str:
        def side(t, f, m):
            d = (fe_hz[f] - test_hz[t]) / test_hz[t] * 100 if test_hz[t] > 0 else float("nan")
            return f"test {t + 1} ({test_hz[t]:.1f} Hz) - FE {f + 1} ({fe_hz[f]:.1f} Hz): MAC {m:.4f}, {d:+.1f} %"

        ot = self.test_index if self.other_test < 0 else self.other_test
        of = self.fe_index if self.other_fe < 0 else self.other_fe
        return (f"{side(self.test_index, self.fe_index, self.mac)} (paired, score {self.score:.4f}) over "
                f"{side(ot, of, self.other_mac)} (score {self.other_score:.4f})")


@dataclass(frozen=True, eq=False)
class Pairing:
    """Paired modes (indices into the test and FE mode sets), sorted by test frequency.

    ``test_index``/``fe_index`` are 0-based positions; ``mac`` the MAC of
    each pair; ``test_hz``/``fe_hz`` the frequencies; ``unpaired_test`` and
    ``unpaired_fe`` the positions left without a partner.
    """

    test_index: np.ndarray
    fe_index: np.ndarray
    mac: np.ndarray
    test_hz: np.ndarray
    fe_hz: np.ndarray
    unpaired_test: np.ndarray
    unpaired_fe: np.ndarray
    min_mac: float = DEFAULT_MIN_MAC
    freq_window_pct: float | None = None
    freq_weight: float = 0.0
    ambiguous: tuple[AmbiguousPair, ...] = ()
    ambiguity_margin: float = DEFAULT_AMBIGUITY_MARGIN

    def __post_init__(self) -> None:
        for name in ("test_index", "fe_index", "unpaired_test", "unpaired_fe"):
            object.__setattr__(self, name, v.frozen(np.asarray(getattr(self, name), dtype=np.int64).reshape(-1)))
        for name in ("mac", "test_hz", "fe_hz"):
            object.__setattr__(self, name, v.frozen(np.asarray(getattr(self, name), dtype=float).reshape(-1)))
        n = len(self.test_index)
        if not all(len(getattr(self, k)) == n for k in ("fe_index", "mac", "test_hz", "fe_hz")):
            raise DimensionError("Pairing: index, MAC and frequency arrays must have one length")

    def __len__(self) -> int:
        return len(self.test_index)

    @property
    def diff_pct(self) -> np.ndarray:
        """(f_fe - f_test)/f_test in % per pair (unrounded)."""
        return frequency_error_pct(self.test_hz, self.fe_hz) if len(self) else np.zeros(0)

    def as_set(self) -> set[tuple[int, int]]:
        return set(zip(self.test_index.tolist(), self.fe_index.tolist()))


def pair_modes(
    mac_matrix,
    test_hz=None,
    fe_hz=None,
    *,
    min_mac: float = DEFAULT_MIN_MAC,
    freq_window_pct: float | None = None,
    freq_weight: float = DEFAULT_FREQ_WEIGHT,
    ambiguity_margin: float = DEFAULT_AMBIGUITY_MARGIN,
) -> Pairing:
    """Pair test modes (rows of ``mac_matrix``) with FE modes (columns).

    Parameters
    ----------
    mac_matrix : (n_test, n_fe) MAC values in [0, 1] (:func:`emacorr.correlate.mac.mac`).
    test_hz, fe_hz : natural frequencies; needed for ``freq_window_pct`` and
        recorded in the result (NaN-free).  ``None`` gives zeros.
    min_mac : pairs need ``MAC >= min_mac`` (default 0.6).
    freq_window_pct : if given, pairs also need ``|f_fe - f_test| / f_test * 100 <= freq_window_pct``.
    freq_weight : weight of the relative frequency difference in the pairing score (module text);
        needs both frequency lists when > 0 (without them the score is the MAC).
    ambiguity_margin : MAC margin of the ambiguous-pair list.
    """
    M = np.asarray(mac_matrix, dtype=float)
    if M.ndim != 2:
        raise DimensionError(f"pair_modes: mac_matrix must be 2-D (n_test, n_fe), found shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ParameterError("pair_modes: mac_matrix holds NaN or inf")
    if not (0.0 <= min_mac <= 1.0):
        raise ParameterError(f"pair_modes: min_mac must be in [0, 1], found {min_mac}")
    nt, nf = M.shape
    th = np.zeros(nt) if test_hz is None else np.asarray(test_hz, dtype=float).reshape(-1)
    fh = np.zeros(nf) if fe_hz is None else np.asarray(fe_hz, dtype=float).reshape(-1)
    if len(th) != nt or len(fh) != nf:
        raise DimensionError(
            f"pair_modes: mac_matrix is {M.shape} but {len(th)} test and {len(fh)} FE frequencies were given"
        )
    if not (np.isfinite(freq_weight) and freq_weight >= 0):
        raise ParameterError(f"pair_modes: freq_weight must be a finite value >= 0, found {freq_weight}")
    if not (np.isfinite(ambiguity_margin) and ambiguity_margin >= 0):
        raise ParameterError(f"pair_modes: ambiguity_margin must be a finite value >= 0, found {ambiguity_margin}")
    allowed = min_mac <= M
    if freq_window_pct is not None:
        if test_hz is None or fe_hz is None:
            raise ParameterError("pair_modes: freq_window_pct needs test_hz and fe_hz")
        if freq_window_pct < 0:
            raise ParameterError(f"pair_modes: freq_window_pct must be >= 0, found {freq_window_pct}")
        if np.any(th <= 0):
            raise ParameterError("pair_modes: test frequencies must be > 0 Hz for a frequency window")
        err = np.abs(fh[None, :] - th[:, None]) / th[:, None] * 100.0
        allowed &= err <= freq_window_pct
    if nt and nf:
        # maximise the total score of accepted pairs: a forbidden entry scores 0 and is dropped after;
        # allowed scores are lifted above 0 only if a large frequency difference made one negative
        score = _score(M, th, fh, freq_weight if (test_hz is not None and fe_hz is not None) else 0.0)
        low = float(score[allowed].min()) if allowed.any() else 1.0
        shift = 1e-6 - low if low <= 0 else 0.0
        rows, cols = linear_sum_assignment(np.where(allowed, score + shift, 0.0), maximize=True)
        ok = allowed[rows, cols]
        rows, cols = rows[ok], cols[ok]
    else:
        score = np.zeros_like(M)
        rows = cols = np.zeros(0, dtype=np.int64)
    amb = []
    for i, j in zip(rows, cols):
        for jj in np.flatnonzero(allowed[i]):
            if jj != j and M[i, jj] >= M[i, j] - ambiguity_margin:
                amb.append(AmbiguousPair(int(i), int(j), -1, int(jj), float(M[i, j]), float(M[i, jj]),
                                         float(score[i, j]), float(score[i, jj])))
        for ii in np.flatnonzero(allowed[:, j]):
            if ii != i and M[ii, j] >= M[i, j] - ambiguity_margin:
                amb.append(AmbiguousPair(int(i), int(j), int(ii), -1, float(M[i, j]), float(M[ii, j]),
                                         float(score[i, j]), float(score[ii, j])))
    order = np.lexsort((rows, th[rows]))
    rows, cols = rows[order], cols[order]
    return Pairing(
        test_index=rows,
        fe_index=cols,
        mac=M[rows, cols],
        test_hz=th[rows],
        fe_hz=fh[cols],
        unpaired_test=np.setdiff1d(np.arange(nt), rows),
        unpaired_fe=np.setdiff1d(np.arange(nf), cols),
        min_mac=float(min_mac),
        freq_window_pct=None if freq_window_pct is None else float(freq_window_pct),
        freq_weight=float(freq_weight if (test_hz is not None and fe_hz is not None) else 0.0),
        ambiguous=tuple(sorted(amb, key=lambda a: (th[a.test_index], a.fe_index))),
        ambiguity_margin=float(ambiguity_margin),
    )


def _score(M: np.ndarray, th: np.ndarray, fh: np.ndarray, weight: float) -> np.ndarray:
    """The pairing score ``MAC - weight |f_fe - f_test| / f_test`` (module text)."""
    if weight == 0:
        return M.copy()
    if np.any(th <= 0):
        raise ParameterError("pair_modes: test frequencies must be > 0 Hz for the frequency-weighted score "
                             "(or set freq_weight = 0)")
    return M - weight * np.abs(fh[None, :] - th[:, None]) / th[:, None]
