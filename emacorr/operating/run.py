"""Operating records: a time history at one running speed, with its shaft angle.

An :class:`OperatingRecord` is one stretch of sensor signals (a :class:`~emacorr.timedata.TimeSet`
in SI units) run at one speed: the mean shaft speed over the record, where that speed came from
(``"record"``, ``"file"``, ``"option"``, ``"tachometer"``), the file (and record or group) it
came from, and -- when a tachometer gave it -- the shaft angle at every sample (radians, 0 at
a tachometer pulse, increasing).  Without a tachometer the angle is that of a constant speed,
``2 pi rpm / 60 (t - t0)``.

An :class:`OperatingRun` is the records of one test, sorted by speed, on one set of channels.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import DimensionError, ParameterError
from ..timedata import TimeSet

__all__ = ["OperatingRecord", "OperatingRun"]

SPEED_SOURCES = ("record", "file", "option", "tachometer")


@dataclass(frozen=True, eq=False)
class OperatingRecord:
    """One record at one speed (module docstring).  ``shaft_angle_rad``: (n_samples,) or None."""

    time: TimeSet
    speed_rpm: float
    speed_source: str
    source: str
    shaft_angle_rad: np.ndarray | None = None

    def __post_init__(self) -> None:
        r = float(self.speed_rpm)
        if not (np.isfinite(r) and r > 0):
            raise ParameterError(f"{self.source}: speed: expected a shaft speed > 0 rpm, found {self.speed_rpm}")
        if self.speed_source not in SPEED_SOURCES:
            raise ParameterError(f"{self.source}: speed_source: expected one of {SPEED_SOURCES}, "
                                 f"found {self.speed_source!r}")
        object.__setattr__(self, "speed_rpm", r)
        if self.shaft_angle_rad is not None:
            a = np.asarray(self.shaft_angle_rad, float).reshape(-1)
            if len(a) != self.time.n_samples:
                raise DimensionError(f"{self.source}: shaft angle has {len(a)} samples, the signals "
                                     f"{self.time.n_samples}")
            if not np.all(np.isfinite(a)) or np.any(np.diff(a) <= 0):
                raise ParameterError(f"{self.source}: shaft angle: expected finite, increasing values")
            a = a.copy()
            a.flags.writeable = False
            object.__setattr__(self, "shaft_angle_rad", a)

    @property
    def channels(self) -> tuple[str, ...]:
        return self.time.channels

    @property
    def duration_s(self) -> float:
        return self.time.n_samples / self.time.sample_rate_hz

    def angle_rad(self) -> np.ndarray:
        """(n_samples,) shaft angle: the tachometer's, or that of the constant speed from t0."""
        if self.shaft_angle_rad is not None:
            return self.shaft_angle_rad
        return 2 * np.pi * self.speed_rpm / 60.0 * (self.time.time_s - self.time.t0_s)

    def __repr__(self) -> str:
        return (f"OperatingRecord({self.speed_rpm:.1f} rpm from {self.speed_source}, {self.time.n_channels} channels x "
                f"{self.duration_s:.3g} s at {self.time.sample_rate_hz:g} Hz, {self.source})")


@dataclass(frozen=True, eq=False)
class OperatingRun:
    """Records of one test on the same channels, sorted by speed."""

    records: tuple[OperatingRecord, ...]

    def __post_init__(self) -> None:
        recs = tuple(self.records)
        if not recs:
            raise ParameterError("operating run: no records")
        first = recs[0]
        for r in recs[1:]:
            if [c.lower() for c in r.channels] != [c.lower() for c in first.channels]:
                raise DimensionError(
                    f"{r.source}: channels {list(r.channels)} differ from those of {first.source} "
                    f"{list(first.channels)}; every record of a run must hold the same sensors")
        object.__setattr__(self, "records", tuple(sorted(recs, key=lambda r: r.speed_rpm)))

    @classmethod
    def of(cls, records: Sequence[OperatingRecord]) -> OperatingRun:
        return cls(tuple(records))

    @property
    def speeds_rpm(self) -> np.ndarray:
        return np.array([r.speed_rpm for r in self.records])

    @property
    def channels(self) -> tuple[str, ...]:
        return self.records[0].channels

    @property
    def dofs(self):
        return self.records[0].time.dofs

    @property
    def units(self) -> tuple[str, ...]:
        return self.records[0].time.units

    def __len__(self) -> int:
        return len(self.records)

    def __repr__(self) -> str:
        s = self.speeds_rpm
        return f"OperatingRun({len(self)} records, {s.min():.0f}-{s.max():.0f} rpm, channels {list(self.channels)})"
