"""One call from two mode sets to a correlation: map, MAC, pair, Table 2.

:func:`correlate` maps the FE shapes onto the test DOFs
(:func:`~emacorr.correlate.mapping.map_dofs`), computes the MAC matrix and the
optimal pairing, and returns a frozen :class:`Correlation` from which Table 2,
CoMAC and the JSON summary follow.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..errors import DimensionError, EmacorrWarning, ParameterError
from ..geometry import Geometry
from ..modes import ModeSet
from .mac import as_shape_matrix, comac, mac, modal_scale_factor
from .mapping import DofMap, RigidTransform, map_dofs
from .pairing import DEFAULT_AMBIGUITY_MARGIN, DEFAULT_FREQ_WEIGHT, DEFAULT_MIN_MAC, Pairing, pair_modes
from .table2 import difference_pct_rounded, table2

__all__ = ["INVISIBLE_RATIO", "SHAPES", "Correlation", "check_modes", "correlate", "invisible_modes"]

#: what :func:`correlate` takes the MAC of: ``"real"`` (the default, for the API and the command
#: line alike) turns complex test shapes into their real normal-mode approximation first, as
#: ``emacorr fit --out`` writes them to UFF 55; ``"complex"`` takes complex shapes as they are
SHAPES = ("real", "complex")


#: an FE mode whose RMS at the mapped test DOFs is below this fraction of its RMS over its own
#: translational DOFs does not move the test DOFs: what is left there is round-off
INVISIBLE_RATIO = 1e-6


def invisible_modes(fe: ModeSet, phi_at_test: np.ndarray) -> np.ndarray:
    """Indices of the FE modes that do not move the test DOFs (see INVISIBLE_RATIO).

    ``phi_at_test`` are the FE shapes projected onto the test DOFs (n_test_dofs, n_modes). The
    reference is the RMS over the FE set's translational DOFs (all DOFs if it has none).
    """
    own = np.asarray(fe.shapes)
    trans = np.isin(np.asarray(fe.dofs.direction), (1, 2, 3))
    if trans.any():
        own = own[trans]
    ref = np.sqrt(np.mean(np.abs(own) ** 2, axis=0))
    at = np.sqrt(np.mean(np.abs(np.asarray(phi_at_test)) ** 2, axis=0)) if len(phi_at_test) else np.zeros(len(fe))
    return np.flatnonzero(~(at > INVISIBLE_RATIO * ref))


def check_modes(name: str, modes: ModeSet) -> ModeSet:
    """Refuse what a correlation cannot use: not a ModeSet, no modes, no DOFs, NaN values."""
    if not isinstance(modes, ModeSet):
        raise ParameterError(f"{name}: expected a ModeSet, found {type(modes).__name__}")
    if len(modes) == 0:
        raise ParameterError(f"{name}: the mode set holds no modes")
    if len(modes.dofs) == 0:
        raise DimensionError(f"{name}: the mode set has no DOFs")
    as_shape_matrix(f"{name} shapes", modes.shapes)  # NaN/inf check (also for hand-made objects)
    if not np.all(np.isfinite(modes.frequency_hz)):
        raise ParameterError(f"{name}: natural frequencies hold NaN or inf")
    return modes


@dataclass(frozen=True, eq=False)
class Correlation:
    """Result of :func:`correlate`.

    ``test`` is the test mode set restricted to the mapped DOFs, ``fe_at_test``
    the FE modes projected onto the same DOFs, ``fe`` the FE modes as given,
    ``mac`` the (n_test, n_fe) matrix, ``pairing`` the optimal pairs, ``shapes`` which shapes
    the MAC is of: ``"real"`` or ``"complex"`` (complex test shapes taken as they are).
    """

    test: ModeSet
    fe: ModeSet
    fe_at_test: ModeSet
    dofmap: DofMap
    mac: np.ndarray
    pairing: Pairing
    shapes: str = "real"

    @property
    def mac_label(self) -> str:
        """The Table 2 header of the MAC column: ``MAC (real shapes)`` or ``MAC (complex shapes)``."""
        return f"MAC ({self.shapes} shapes)"

    def table2(self) -> pd.DataFrame:
        """The paper's Table 2 form for the pairs (1-based mode numbers); the MAC column's header
        says which shapes it is of (:attr:`mac_label`)."""
        return table2(self.pairing).rename(columns={"MAC": self.mac_label})

    def comac(self) -> np.ndarray:
        """CoMAC per mapped test DOF over the pairs (FE shapes scaled onto the test ones)."""
        if len(self.pairing) == 0:
            raise ParameterError("Correlation.comac: no pairs")
        a = np.asarray(self.test.shapes)[:, self.pairing.test_index]
        b = np.asarray(self.fe_at_test.shapes)[:, self.pairing.fe_index]
        return comac(a, b * modal_scale_factor(a, b))

    def to_dict(self) -> dict:
        """The JSON form: pairs (1-based mode numbers), unpaired lists, mapping summary."""
        p = self.pairing
        diff = difference_pct_rounded(p.test_hz, p.fe_hz) if len(p) else np.zeros(0)
        pairs = [
            {
                "test_mode": int(i) + 1,
                "fe_mode": int(j) + 1,
                "test_hz": float(th),
                "fe_hz": float(fh),
                "diff_pct": float(d),
                "mac": float(m),
            }
            for i, j, th, fh, d, m in zip(p.test_index, p.fe_index, p.test_hz, p.fe_hz, diff, p.mac)
        ]
        amb = [
            {
                "test_mode": a.test_index + 1,
                "fe_mode": a.fe_index + 1,
                "mac": a.mac,
                "score": a.score,
                "other_test_mode": a.other_test + 1 if a.other_test >= 0 else None,
                "other_fe_mode": a.other_fe + 1 if a.other_fe >= 0 else None,
                "other_mac": a.other_mac,
                "other_score": a.other_score,
            }
            for a in p.ambiguous
        ]
        return {
            "pairs": pairs,
            "mac_of": f"{self.shapes} shapes",
            "unpaired_test": [int(i) + 1 for i in p.unpaired_test],
            "unpaired_fe": [int(j) + 1 for j in p.unpaired_fe],
            "pairing_score": f"MAC - {p.freq_weight:g} x |f_fe - f_test| / f_test",
            "ambiguous": amb,
        }


def correlate(
    test: ModeSet,
    fe: ModeSet,
    *,
    test_geometry: Geometry | None = None,
    fe_geometry: Geometry | None = None,
    min_mac: float = DEFAULT_MIN_MAC,
    freq_window_pct: float | None = None,
    alignment: RigidTransform | None = None,
    freq_weight: float = DEFAULT_FREQ_WEIGHT,
    ambiguity_margin: float = DEFAULT_AMBIGUITY_MARGIN,
    shapes: str = "real",
    **map_options,
) -> Correlation:
    """Correlate a test mode set with an FE mode set.

    ``shapes="real"`` (the default): complex test shapes (``FitResult.modes``) are turned into their
    real normal-mode approximation (:meth:`ModeSet.real_shapes`, each shape rotated to its best real
    approximation) before the MAC, so that the API gives the MAC of the command line, which reads
    the real shapes ``emacorr fit --out`` writes; ``shapes="complex"`` takes complex shapes as they
    are (the MAC of complex vectors, lower where a shape is not mono-phase).  Real shapes give the
    same MAC either way.

    Test and FE modes on different node numberings are mapped through the two
    geometries; without geometry, same-labelled DOFs are matched directly.
    ``map_options`` go to :func:`~emacorr.correlate.mapping.map_dofs`
    (``node_tol_m``, ``tol_m``, ``interpolate``, ``check_scale``); ``freq_weight`` and
    ``ambiguity_margin`` to :func:`~emacorr.correlate.pairing.pair_modes` (the pairing score
    ``MAC - freq_weight |df| / f``; ambiguous pairs are warned about).
    """
    pair_options = {"freq_weight": freq_weight, "ambiguity_margin": ambiguity_margin}
    check_modes("test modes", test)
    check_modes("FE modes", fe)
    if shapes not in SHAPES:
        raise ParameterError(f"shapes: expected one of {SHAPES}, found {shapes!r}")
    if shapes == "real":
        if test.is_complex:
            test = replace(test, shapes=test.real_shapes(), scaling="arbitrary")
        if fe.is_complex:
            fe = replace(fe, shapes=fe.real_shapes(), scaling="arbitrary")
    used = "complex" if (test.is_complex or fe.is_complex) else "real"
    dm = map_dofs(
        test.dofs, fe.dofs, test_geometry=test_geometry, fe_geometry=fe_geometry, alignment=alignment, **map_options
    )
    keep = np.flatnonzero(dm.matched)
    unmatched = dm.unmatched_report()
    if unmatched:
        warnings.warn(
            EmacorrWarning(
                f"correlate: {len(unmatched)} of {len(test.dofs)} test DOFs found no FE partner and are left out "
                f"(first: {unmatched[0]}); see Correlation.dofmap.unmatched_report()"
            ),
            stacklevel=2,
        )
    t = replace(test, shapes=np.asarray(test.shapes)[keep], dofs=test.dofs[keep],
                participation=test.participation)
    phi = dm.project(fe.shapes)
    f_at = ModeSet(fe.frequency_hz, fe.damping_ratio, phi, t.dofs, scaling="arbitrary", source=f"{fe.source} at test DOFs")
    zero = invisible_modes(fe, phi)
    if zero.size:
        # an FE mode invisible at every test DOF (motion only where nobody measured, e.g. a clamped
        # base plate's own modes): its sampled shape is round-off, whose MAC with anything is
        # arbitrary and changes with the summation order of the CPU's BLAS; MAC 0 with all
        listed = ", ".join(f"{j + 1} ({fe.frequency_hz[j]:.1f} Hz)" for j in zero[:8]) + (" ..." if zero.size > 8 else "")
        warnings.warn(
            EmacorrWarning(
                f"correlate: {zero.size} FE mode(s) do not move the test DOFs (RMS there below "
                f"{INVISIBLE_RATIO:g} of the mode's own): {listed}; MAC undefined, left out of the pairing"
            ),
            stacklevel=2,
        )
        m = np.zeros((len(t), len(fe)))
        vis = np.setdiff1d(np.arange(len(fe)), zero)
        if vis.size:
            m[:, vis] = mac(t.shapes, phi[:, vis])
    else:
        m = mac(t.shapes, phi)
    pairing = pair_modes(m, t.frequency_hz, fe.frequency_hz, min_mac=min_mac, freq_window_pct=freq_window_pct,
                         **pair_options)
    if pairing.ambiguous:
        listed = "; ".join(a.describe(t.frequency_hz, fe.frequency_hz) for a in pairing.ambiguous)
        warnings.warn(
            EmacorrWarning(
                f"correlate: {len(pairing.ambiguous)} ambiguous pair(s), another candidate within MAC "
                f"{pairing.ambiguity_margin:g} (pairing score = MAC - {pairing.freq_weight:g} x |df|/f): {listed}"
            ),
            stacklevel=2,
        )
    return Correlation(t, fe, f_at, dm, m, pairing, shapes=used)
