"""Choose the reduced FE mode set that feeds the gear-rotor-casing simulator.

The paper keeps the FE modes that the test confirms: of 25 FE modes in
0-3 kHz, the 8 dominant housing modes whose frequencies agree with the
measured ones within a few percent (Table 2, largest difference 4.1 %).  So:

1. **correlated** -- an FE mode paired with a test mode (MAC >= ``min_mac``)
   whose frequency error is within ``freq_tol_pct`` (default 5 %);
2. optionally **bearing participation** -- an FE mode that carries at least
   ``min_flex_fraction`` of the static flexibility at one of the bearing DOFs
   (the points where the shafts load the casing), measured test partner or not.
   For unit-modal-mass modes the flexibility at DOF i is
   ``sum_r phi_ir^2 / omega_r^2``; mode r's share is its term over the sum;
3. optionally **effective mass** -- an FE mode whose modal effective mass
   ``(phi_r^T M d)^2`` for a rigid influence vector ``d`` (e.g. a unit motion of
   the bearing supports along one axis) is at least ``min_effective_mass_fraction``
   of the total ``d^T M d``.

The result keeps the FE shapes on all FE DOFs (so the simulator can couple at
the bearing nodes) in ascending frequency, with unit modal mass preserved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import _validate as v
from ..dofs import Dofs
from ..errors import DimensionError, ParameterError
from ..modes import ModeSet

__all__ = [
    "DEFAULT_FREQ_TOL_PCT",
    "Selection",
    "choose_modes",
    "effective_mass",
    "flexibility_fraction",
    "select_modes",
]

DEFAULT_FREQ_TOL_PCT = 5.0


def flexibility_fraction(modes: ModeSet, dofs: Dofs, *, rigid_below_hz: float = 1.0) -> np.ndarray:
    """(n_dofs, n_modes) share of each mode in the modal static flexibility at ``dofs``.

    Needs unit-modal-mass shapes; modes below ``rigid_below_hz`` (rigid-body
    modes) have infinite flexibility and get share 0 (they are not casing modes).
    Rows sum to 1 (a DOF that no elastic mode moves gives a zero row).
    """
    if modes.scaling != "unit_modal_mass":
        raise ParameterError(f"flexibility_fraction: needs unit-modal-mass FE modes, found scaling {modes.scaling!r}")
    phi = np.asarray(modes.at(dofs).real_shapes())
    w = modes.omega_rad_s
    elastic = modes.frequency_hz >= rigid_below_hz
    g = np.zeros_like(phi)
    g[:, elastic] = phi[:, elastic] ** 2 / w[elastic] ** 2
    tot = g.sum(axis=1, keepdims=True)
    return np.divide(g, tot, out=np.zeros_like(g), where=tot > 0)


def effective_mass(modes: ModeSet, mass, influence) -> tuple[np.ndarray, float]:
    """Modal effective masses ``(phi_r^T M d)^2`` (kg for a unit translation ``d``) and the total ``d^T M d``.

    ``mass`` is the FE mass matrix on ``modes.dofs`` (dense or sparse), ``influence``
    the (n_dof,) rigid displacement vector; the shapes must have unit modal mass.
    Summed over *all* modes of a model the effective masses equal the total.
    """
    if modes.scaling != "unit_modal_mass":
        raise ParameterError(f"effective_mass: needs unit-modal-mass FE modes, found scaling {modes.scaling!r}")
    d = np.asarray(influence, dtype=float).reshape(-1)
    n = len(modes.dofs)
    if d.shape != (n,):
        raise DimensionError(f"effective_mass: influence vector must have {n} entries, found {d.shape[0]}")
    if getattr(mass, "shape", None) != (n, n):
        raise DimensionError(f"effective_mass: mass matrix must be ({n}, {n}), found {getattr(mass, 'shape', None)}")
    Md = np.asarray(mass @ d).reshape(-1)
    gamma = np.asarray(modes.real_shapes()).T @ Md
    return gamma**2, float(d @ Md)


@dataclass(frozen=True, eq=False)
class Selection:
    """The chosen modes and why: ``fe_index`` into the FE set, ``reason`` per chosen mode."""

    modes: ModeSet
    fe_index: np.ndarray
    reason: tuple[str, ...]
    test_index: np.ndarray  # paired test mode per chosen mode, -1 if none
    test_hz: np.ndarray  # 0 where unpaired
    mac: np.ndarray  # 0 where unpaired
    freq_tol_pct: float
    min_mac: float
    left_out: tuple[tuple[int, float, str], ...] = ()  # (0-based FE index, Hz, why it is out) for every other FE mode

    def __post_init__(self) -> None:
        for k in ("fe_index", "test_index"):
            object.__setattr__(self, k, v.frozen(np.asarray(getattr(self, k), dtype=np.int64)))
        for k in ("test_hz", "mac"):
            object.__setattr__(self, k, v.frozen(np.asarray(getattr(self, k), dtype=float)))

    def __len__(self) -> int:
        return len(self.fe_index)

    def table(self) -> pd.DataFrame:
        """One row per chosen mode (1-based mode numbers; test columns empty where unpaired)."""
        paired = self.test_index >= 0
        diff = np.full(len(self), np.nan)
        diff[paired] = (self.modes.frequency_hz[paired] - self.test_hz[paired]) / self.test_hz[paired] * 100
        return pd.DataFrame({
            "FE mode": self.fe_index + 1,
            "FE (Hz)": self.modes.frequency_hz,
            "Test mode": pd.Series(self.test_index + 1, dtype="Int64").mask(~paired),
            "Test (Hz)": np.where(paired, self.test_hz, np.nan),
            "Difference (%)": np.round(diff, 1),
            "MAC": np.where(paired, self.mac, np.nan),
            "Reason": list(self.reason),
        })

    def to_dict(self) -> dict:
        rows = []
        for k in range(len(self)):
            paired = self.test_index[k] >= 0
            rows.append({
                "fe_mode": int(self.fe_index[k]) + 1,
                "fe_hz": float(self.modes.frequency_hz[k]),
                "test_mode": int(self.test_index[k]) + 1 if paired else None,
                "test_hz": float(self.test_hz[k]) if paired else None,
                "mac": float(self.mac[k]) if paired else None,
                "reason": self.reason[k],
            })
        out = [{"fe_mode": j + 1, "fe_hz": f, "reason": r} for j, f, r in self.left_out]
        return {"selected": rows, "n_selected": len(self), "freq_tol_pct": self.freq_tol_pct, "min_mac": self.min_mac,
                "left_out": out}

    def left_out_table(self) -> pd.DataFrame:
        """One row per FE mode left out: number, frequency, reason."""
        return pd.DataFrame({"FE mode": [j + 1 for j, _, _ in self.left_out],
                             "FE (Hz)": [f for _, f, _ in self.left_out],
                             "Reason": [r for _, _, r in self.left_out]})


def choose_modes(
    fe: ModeSet,
    pairing,
    *,
    freq_tol_pct: float = DEFAULT_FREQ_TOL_PCT,
    min_mac: float = 0.6,
    bearing_dofs: Dofs | None = None,
    min_flex_fraction: float | None = None,
    mass=None,
    influence=None,
    min_effective_mass_fraction: float | None = None,
    test_band_hz: tuple[float, float] | None = None,
) -> Selection:
    """Choose FE modes (see the module text).  ``pairing`` is a
    :class:`~emacorr.correlate.pairing.Pairing` or a :class:`~emacorr.correlate.core.Correlation`
    whose FE indices refer to ``fe``."""
    pairing = getattr(pairing, "pairing", pairing)
    if freq_tol_pct < 0:
        raise ParameterError(f"choose_modes: freq_tol_pct must be >= 0, found {freq_tol_pct}")
    if not 0 <= min_mac <= 1:
        raise ParameterError(f"choose_modes: min_mac must be in [0, 1], found {min_mac}")
    n = len(fe)
    if len(pairing) and pairing.fe_index.max() >= n:
        raise DimensionError(f"choose_modes: the pairing refers to FE mode {pairing.fe_index.max() + 1} "
                             f"but the FE set has {n} modes")
    reasons: list[list[str]] = [[] for _ in range(n)]
    test_of = np.full(n, -1, dtype=np.int64)
    test_hz = np.zeros(n)
    mac_of = np.zeros(n)
    if len(pairing):
        test_of[pairing.fe_index] = pairing.test_index
        test_hz[pairing.fe_index] = pairing.test_hz
        mac_of[pairing.fe_index] = pairing.mac
        err = np.abs(pairing.fe_hz - pairing.test_hz) / pairing.test_hz * 100
        ok = (pairing.mac >= min_mac) & (err <= freq_tol_pct + 1e-12)
        for j, e, m in zip(pairing.fe_index[ok], err[ok], pairing.mac[ok]):
            reasons[j].append(f"paired with test mode {test_of[j] + 1} (MAC {m:.2f}, {e:.1f} %)")
    if min_flex_fraction is not None:
        if bearing_dofs is None or len(bearing_dofs) == 0:
            raise ParameterError("choose_modes: min_flex_fraction needs bearing_dofs")
        if not 0 < min_flex_fraction <= 1:
            raise ParameterError(f"choose_modes: min_flex_fraction must be in (0, 1], found {min_flex_fraction}")
        g = flexibility_fraction(fe, bearing_dofs)
        best = g.max(axis=0)
        where = g.argmax(axis=0)
        labels = bearing_dofs.labels()
        for j in np.flatnonzero(best >= min_flex_fraction):
            reasons[j].append(f"{best[j] * 100:.0f} % of the flexibility at bearing DOF {labels[where[j]]}")
    if min_effective_mass_fraction is not None:
        if mass is None or influence is None:
            raise ParameterError("choose_modes: min_effective_mass_fraction needs mass and influence")
        meff, total = effective_mass(fe, mass, influence)
        if total <= 0:
            raise ParameterError("choose_modes: the influence vector carries no mass (d^T M d = 0)")
        frac = meff / total
        for j in np.flatnonzero(frac >= min_effective_mass_fraction):
            reasons[j].append(f"{frac[j] * 100:.0f} % effective mass")
    chosen = np.array([j for j in range(n) if reasons[j]], dtype=np.int64)
    out_reason = {}
    for j in range(n):
        if reasons[j]:
            continue
        f_j = float(fe.frequency_hz[j])
        if test_of[j] < 0 and test_band_hz is not None and not (
                test_band_hz[0] * (1 - freq_tol_pct / 100) <= f_j <= test_band_hz[1] * (1 + freq_tol_pct / 100)):
            out_reason[j] = (f"outside the tested band ({test_band_hz[0]:g}-{test_band_hz[1]:g} Hz): no test mode to "
                             "pair with")
        elif test_of[j] < 0:
            out_reason[j] = f"not paired (no test partner at MAC >= {pairing.min_mac:g})"
        else:
            e = abs(fe.frequency_hz[j] - test_hz[j]) / test_hz[j] * 100
            why = []
            if e > freq_tol_pct + 1e-12:
                why.append(f"{e:.1f} % > {freq_tol_pct:g} %")
            if mac_of[j] < min_mac:
                why.append(f"MAC {mac_of[j]:.2f} < {min_mac:g}")
            out_reason[j] = f"paired with test mode {test_of[j] + 1} (MAC {mac_of[j]:.2f}, {e:.1f} %) but " + \
                " and ".join(why)
        if min_flex_fraction is not None:
            out_reason[j] += f"; below {min_flex_fraction * 100:g} % of the flexibility at every bearing DOF"
    chosen = chosen[np.argsort(fe.frequency_hz[chosen], kind="stable")]
    sub = fe.select(chosen)
    from dataclasses import replace

    sub = replace(sub, source=f"{fe.source} reduced: {len(chosen)} of {n} modes".strip())
    return Selection(sub, chosen, tuple("; ".join(reasons[j]) for j in chosen), test_of[chosen], test_hz[chosen],
                     mac_of[chosen], float(freq_tol_pct), float(min_mac), tuple((j, float(fe.frequency_hz[j]), r) for j, r in sorted(out_reason.items())))


def select_modes(fe: ModeSet, pairing, **kw) -> ModeSet:
    """The reduced mode set of :func:`choose_modes` (the ModeSet only)."""
    sel = choose_modes(fe, pairing, **kw)
    if len(sel) == 0:
        raise ParameterError(
            "select_modes: no FE mode meets the criteria (paired within "
            f"{kw.get('freq_tol_pct', DEFAULT_FREQ_TOL_PCT)} % at MAC >= {kw.get('min_mac', 0.6)}); "
            "widen the tolerance or check the correlation"
        )
    return sel.modes
