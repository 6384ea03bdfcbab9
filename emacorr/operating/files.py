"""Operating runs written: the HDF5 run layout and UFF 58 with the speed per record.

HDF5 (read back by :func:`emacorr.operating.read_run` and by :func:`emacorr.read`, one group at a
time): one group per record, named ``rpm_01500`` (``rpm_01500_2`` for a second record at that
speed), holding ``data`` (n_channels, n_samples) in SI, ``sample_rate`` (Hz), ``channel_names``,
``units``, ``dofs`` (DOF labels, ``""`` for none) and, when the speed of the record is given, an
attribute ``speed_rpm``; the root carries the ``attrs=`` given (provenance).  UFF: the records of
:func:`emacorr.io.write` (58, function type 1), the speed in ID line 2 (``"1500 rpm"``).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from .._atomic import atomic_open, atomic_path
from ..errors import ParameterError
from ..timedata import TimeSet

__all__ = ["write_run_hdf5", "write_run_uff"]


def _items(records):
    out = []
    for r in records:
        ts, sp, extra = (r.time, r.speed_rpm, {}) if hasattr(r, "time") else (tuple(r) + ({},))[:3]
        if not isinstance(ts, TimeSet):
            raise ParameterError(f"records: expected (TimeSet, speed_rpm[, attrs]) or OperatingRecords, found {type(ts)}")
        out.append((ts, None if sp is None else float(sp), dict(extra)))
    if not out:
        raise ParameterError("records: nothing to write")
    return out


def write_run_hdf5(path, records: Sequence, *, attrs: Mapping | None = None, dtype=np.float64,
                   compression: str | None = None) -> Path:
    """Write ``records`` ((TimeSet, speed_rpm or None[, group attributes]) or OperatingRecords) in
    the HDF5 run layout (module docstring), atomically.  ``dtype=np.float32`` halves the size (7 digits)."""
    import h5py

    items = _items(records)
    names: dict[str, int] = {}
    with atomic_path(Path(path)) as tmp, h5py.File(tmp, "w") as fh:
        for k, v in dict(attrs or {}).items():
            fh.attrs[k] = v if isinstance(v, (int, float, str, np.ndarray)) else json.dumps(v)
        for ts, sp, extra in items:
            base = f"rpm_{round(sp):05d}" if sp is not None else f"record_{len(names) + 1:03d}"
            names[base] = names.get(base, 0) + 1
            g = fh.create_group(base if names[base] == 1 else f"{base}_{names[base]}")
            # no time stamps in the object headers: the same records give the same bytes
            g.create_dataset("data", data=np.asarray(ts.data, dtype), compression=compression, track_times=False)
            g.create_dataset("sample_rate", data=ts.sample_rate_hz, track_times=False)
            g.create_dataset("channel_names", data=np.array(ts.channels, dtype="S"), track_times=False)
            g.create_dataset("units", data=np.array(ts.units, dtype="S"), track_times=False)
            labels = ts.dofs.labels() if ts.dofs is not None else [""] * ts.n_channels
            if ts.dofs is not None:
                g.create_dataset("dofs", data=np.array(labels, dtype="S"), track_times=False)
            if sp is not None:
                g.attrs["speed_rpm"] = sp
            for k, v in extra.items():
                g.attrs[k] = v
    return Path(path)


def write_run_uff(path, records: Sequence, *, binary: bool = True) -> Path:
    """Write ``records`` as UFF 58 time records (binary 58b by default), each record's speed in its
    ID line 2, atomically."""
    from ..io.uff_write import uff_records

    parts = []
    for ts, sp, _ in _items(records):
        if sp is None:
            raise ParameterError("write_run_uff: every record needs its speed (the ID line carries it)")
        parts.append(uff_records(time=replace(ts, name=f"{sp:.10g} rpm"), binary=binary))
    with atomic_open(Path(path), "wb") as fh:
        fh.write(b"".join(parts))
    return Path(path)
