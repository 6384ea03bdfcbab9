"""FRFSet: frequency response functions on labelled response and reference DOFs.

Data are complex, shaped ``(n_out, n_in, n_f)`` with the frequency axis last,
in SI units: receptance m/N, mobility (m/s)/N, accelerance (m/s^2)/N (and the
rotational equivalents).  Kinds convert by powers of ``j*omega``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from . import _validate as v
from .dofs import Dofs
from .errors import DimensionError, ParameterError

__all__ = ["FRF_KINDS", "FRFSet"]

FRFKind = Literal["receptance", "mobility", "accelerance"]
#: power of (j omega) that turns receptance into the kind
FRF_KINDS: dict[str, int] = {"receptance": 0, "mobility": 1, "accelerance": 2}


@dataclass(frozen=True, eq=False)
class FRFSet:
    """Measured or synthesised FRFs.

    Parameters
    ----------
    frequency_hz : (n_f,) strictly increasing frequency axis in Hz (may be uneven).
    data : (n_out, n_in, n_f) complex FRFs in SI units.
    responses : the n_out response DOFs.
    references : the n_in reference (input) DOFs.
    kind : "receptance", "mobility" or "accelerance".
    coherence : optional (n_out, n_in, n_f) real array in [0, 1].
    name : free text (file name, test name).
    """

    frequency_hz: np.ndarray
    data: np.ndarray
    responses: Dofs
    references: Dofs
    kind: FRFKind = "accelerance"
    coherence: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        f = v.increasing_axis("FRFSet.frequency_hz", self.frequency_hz)
        if f.size and f[0] < 0:
            raise ParameterError(f"FRFSet.frequency_hz: expected >= 0 Hz, found {f[0]:g}")
        d = np.asarray(self.data)
        if d.ndim == 1:
            d = d[None, None, :]
        elif d.ndim == 2:
            d = d[:, None, :]
        d = d.astype(complex, copy=False)
        v.shape("FRFSet.data", d, (len(self.responses), len(self.references), len(f)))
        v.finite("FRFSet.data", d)
        if self.kind not in FRF_KINDS:
            raise ParameterError(f"FRFSet.kind: expected one of {sorted(FRF_KINDS)}, found {self.kind!r}")
        coh = None
        if self.coherence is not None:
            coh = np.asarray(self.coherence, dtype=float)
            if coh.ndim == 2:
                coh = coh[:, None, :]
            v.shape("FRFSet.coherence", coh, d.shape)
            v.finite("FRFSet.coherence", coh)
            coh = v.frozen(coh)
        object.__setattr__(self, "frequency_hz", v.frozen(f))
        object.__setattr__(self, "data", v.frozen(d))
        object.__setattr__(self, "coherence", coh)

    # -- shape --------------------------------------------------------
    @property
    def n_lines(self) -> int:
        return len(self.frequency_hz)

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.data.shape  # type: ignore[return-value]

    @property
    def omega_rad_s(self) -> np.ndarray:
        return 2 * np.pi * self.frequency_hz

    @property
    def is_even(self) -> bool:
        """True when the frequency axis is evenly spaced (to 1e-9 relative)."""
        f = self.frequency_hz
        if f.size < 3:
            return True
        d = np.diff(f)
        return bool(np.allclose(d, d[0], rtol=1e-9, atol=0))

    def __repr__(self) -> str:
        f = self.frequency_hz
        rng = f"{f[0]:g}-{f[-1]:g} Hz" if f.size else "empty"
        return f"FRFSet({self.kind}, {self.shape[0]} x {self.shape[1]} x {self.shape[2]} lines, {rng})"

    # -- new objects --------------------------------------------------
    def band_lines(self, f_lo_hz: float, f_hi_hz: float) -> slice:
        """The lines with ``f_lo_hz <= f <= f_hi_hz`` as a slice of the (increasing) axis: one run of
        lines, so ``data[..., band_lines(...)]`` is a view."""
        if not f_hi_hz > f_lo_hz:
            raise ParameterError(f"band: expected f_hi_hz > f_lo_hz, found {f_lo_hz:g}..{f_hi_hz:g} Hz")
        f = self.frequency_hz
        a, b = int(np.searchsorted(f, f_lo_hz, side="left")), int(np.searchsorted(f, f_hi_hz, side="right"))
        if b <= a:
            raise ParameterError(
                f"band {f_lo_hz:g}..{f_hi_hz:g} Hz: no line of {self.name or 'the FRF set'} lies in it "
                f"(data cover {f[0]:g}..{f[-1]:g} Hz)"
            )
        return slice(a, b)

    def band(self, f_lo_hz: float, f_hi_hz: float) -> FRFSet:
        """The lines with ``f_lo_hz <= f <= f_hi_hz``."""
        # a slice (a C-ordered copy follows, where a boolean mask on the last axis can leave the
        # copy in another memory order)
        keep = self.band_lines(f_lo_hz, f_hi_hz)
        return replace(
            self,
            frequency_hz=self.frequency_hz[keep],
            data=self.data[..., keep],
            coherence=None if self.coherence is None else self.coherence[..., keep],
        )

    def to_kind(self, kind: FRFKind, *, at_zero_hz: Literal["raise", "drop"] = "raise") -> FRFSet:
        """Convert to another kind by powers of ``j omega``.

        Dividing by ``j omega`` is undefined at 0 Hz: by default that raises;
        ``at_zero_hz="drop"`` removes the 0 Hz line first.
        """
        if kind not in FRF_KINDS:
            raise ParameterError(f"to_kind: expected one of {sorted(FRF_KINDS)}, found {kind!r}")
        p = FRF_KINDS[kind] - FRF_KINDS[self.kind]
        if p == 0:
            return self
        src = self
        if p < 0 and np.any(self.frequency_hz == 0):
            if at_zero_hz == "drop":
                src = self.band(np.nextafter(0.0, 1.0), np.inf)
            else:
                raise ParameterError(
                    f"to_kind({kind!r}) from {self.kind}: the 0 Hz line cannot be divided by j*omega; "
                    f"pass at_zero_hz='drop' or take a band above 0 Hz first"
                )
        jw = 1j * src.omega_rad_s
        return replace(src, data=src.data * jw**p, kind=kind)

    def select(self, *, responses: Dofs | None = None, references: Dofs | None = None) -> FRFSet:
        """The sub-matrix for the given response and/or reference DOFs (sign-corrected)."""
        d = self.data
        coh = self.coherence
        out_r, out_i = self.responses, self.references
        if responses is not None:
            ir = self.responses.index_of(responses)
            s = (self.responses.sign[ir] * responses.sign)[:, None, None]
            d = d[ir] * s
            coh = None if coh is None else coh[ir]
            out_r = responses
        if references is not None:
            ii = self.references.index_of(references)
            s = (self.references.sign[ii] * references.sign)[None, :, None]
            d = d[:, ii] * s
            coh = None if coh is None else coh[:, ii]
            out_i = references
        return replace(self, data=d, coherence=coh, responses=out_r, references=out_i)

    def flat(self) -> np.ndarray:
        """(n_out * n_in, n_f) view of the data, response-major."""
        return self.data.reshape(-1, self.n_lines)

    def pairs(self) -> list[tuple[str, str]]:
        """(response, reference) label pairs in the order of :meth:`flat`."""
        r, i = self.responses.labels(), self.references.labels()
        return [(a, b) for a in r for b in i]

    @staticmethod
    def concat_responses(parts: list[FRFSet]) -> FRFSet:
        """Join FRF sets that share the axis and references along the response axis."""
        if not parts:
            raise DimensionError("concat_responses: no FRF sets given")
        first = parts[0]
        for p in parts[1:]:
            if p.kind != first.kind or not np.array_equal(p.frequency_hz, first.frequency_hz):
                raise DimensionError("concat_responses: sets differ in kind or frequency axis")
            if p.references != first.references:
                raise DimensionError("concat_responses: sets differ in references")
        coh = None
        if all(p.coherence is not None for p in parts):
            coh = np.concatenate([p.coherence for p in parts], axis=0)
        return replace(
            first,
            data=np.concatenate([p.data for p in parts], axis=0),
            responses=Dofs.concat([p.responses for p in parts]),
            coherence=coh,
        )
