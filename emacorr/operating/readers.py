"""Operating run data in: UFF 58 time records, HDF5 and CSV -> :class:`~emacorr.operating.run.OperatingRun`.

Signals are read by :mod:`emacorr.io` (SI units at the file boundary).  The running speed
of each record comes from, in this order:

1. a **tachometer channel** (``tacho=`` names it; by default a channel named ``tacho``,
   ``tach``, ``tachometer`` or ``keyphasor``): speed and shaft angle from its pulse train with
   ``pulses_per_rev`` pulses per revolution (:mod:`emacorr.operating.tacho`); a run-up or
   coast-down is cut into speed bins with ``bin_rpm=``;
2. a speed **per record**: UFF 58 -- an ID line (records 1-5) holding ``NNNN rpm`` (for
   example ``speed 1500 rpm``); records of one speed form one record set, so one file may
   hold a whole series of speeds (their DOFs as the records give them: a geometry's local
   coordinate systems are applied only to files without speeds in the ID lines).  HDF5 -- a group holding ``data`` with an attribute
   ``speed_rpm``; every such group is one record;
3. a speed **per file**: HDF5 root attribute ``speed_rpm``; CSV comment line
   ``# speed_rpm: 1500``; or ``speed_rpm=`` given by the caller (``--speed-rpm``).

A file with none of these is refused, naming the file and what is missing.  Channel DOFs:
those of the UFF records, of a CSV header of DOF labels (``5:+Z``), of an HDF5 ``dofs``
dataset (one label per channel) or of channel names that are DOF labels.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..dofs import Dofs
from ..errors import EmacorrError, FileFormatError, ParameterError
from ..timedata import TimeSet
from .run import OperatingRecord, OperatingRun
from .tacho import record_from_tacho, split_speed_bins

__all__ = ["TACHO_NAMES", "read_run"]

TACHO_NAMES = ("tacho", "tach", "tachometer", "keyphasor")
_RPM = re.compile(r"([-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*rpm\b", re.IGNORECASE)

NO_SPEED = ("no speed information: expected a tachometer channel (named {tachos} or given by --tacho), a speed per "
            "record (UFF 58 ID line 'NNNN rpm', HDF5 group attribute 'speed_rpm') or per file (HDF5 root attribute "
            "'speed_rpm', CSV line '# speed_rpm: N', --speed-rpm); found none")


def read_run(paths: str | os.PathLike | Sequence[str | os.PathLike], *, speed_rpm: float | Sequence[float] | None = None,
             tacho: str | None = None, pulses_per_rev: int = 1, bin_rpm: float | None = None) -> OperatingRun:
    """Read operating records from one or more files (module docstring).

    ``speed_rpm``: one speed for every file, or one per file (for files that carry none).
    ``bin_rpm``: cut tachometer records (a run-up) into speed bins of this width.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    paths = [Path(p) for p in paths]
    if not paths:
        raise ParameterError("read_run: expected at least one file, found none")
    if speed_rpm is None or np.ndim(speed_rpm) == 0:
        speeds = [speed_rpm] * len(paths)
    else:
        speeds = list(speed_rpm)
        if len(speeds) != len(paths):
            raise ParameterError(f"speed_rpm: {len(speeds)} speeds for {len(paths)} files")
    recs: list[OperatingRecord] = []
    for p, s in zip(paths, speeds):
        recs += read_file(p, speed_rpm=s, tacho=tacho, pulses_per_rev=pulses_per_rev, bin_rpm=bin_rpm)
    return OperatingRun(tuple(recs))


def read_file(path: Path, *, speed_rpm=None, tacho=None, pulses_per_rev: int = 1,
              bin_rpm: float | None = None) -> list[OperatingRecord]:
    """The :class:`OperatingRecord` s of one file (module docstring; ``bin_rpm`` cuts tachometer records)."""
    from ..io import sniff_format

    p = Path(path)
    fmt = sniff_format(p)
    if fmt == "uff":
        parts = _uff_parts(p)
    elif fmt == "hdf5":
        parts = _hdf5_parts(p)
    elif fmt == "csv":
        parts = _csv_parts(p)
    else:
        raise FileFormatError(f"{p}: a {fmt} file holds no time histories; expected UFF 58 time records, HDF5 or CSV")
    out: list[OperatingRecord] = []
    for ts, sp, src, name in parts:
        k = _tacho_channel(ts, tacho, name)
        if k is not None:
            rec = record_from_tacho(ts, k, pulses_per_rev, source=name)
            out += split_speed_bins(rec, bin_rpm=bin_rpm) if bin_rpm else [rec]
            continue
        if sp is None and speed_rpm is not None:
            sp, src = float(speed_rpm), "option"
        if sp is None:
            raise ParameterError(f"{name}: " + NO_SPEED.format(tachos="/".join(TACHO_NAMES)))
        out.append(OperatingRecord(ts, sp, src, name))
    return out


def _tacho_channel(ts: TimeSet, tacho: str | None, name: str) -> int | None:
    if tacho is not None:
        try:
            return ts.channel_index(tacho)
        except ParameterError:
            raise ParameterError(f"{name}: tachometer channel {tacho!r} (--tacho) not found; channels are "
                                 f"{list(ts.channels)}") from None
    names = [c.strip().lower() for c in ts.channels]
    for n in TACHO_NAMES:
        if n in names:
            return names.index(n)
    return None


def _with_dofs(ts: TimeSet, labels=None) -> TimeSet:
    if ts.dofs is not None:
        return ts
    try:
        d = Dofs.from_labels(labels if labels is not None else ts.channels)
    except ParameterError:
        return ts
    return replace(ts, dofs=d) if len(d) == ts.n_channels else ts


# ---------------------------------------------------------------------------------------- UFF
def _uff_speed(d: dict) -> float | None:
    text = " ".join(str(d.get(f"id{i}", "") or "") for i in range(1, 6))
    m = _RPM.search(text)
    return float(m.group(1)) if m else None


def _uff_parts(p: Path):
    from .. import read
    from ..io._uff58 import build_time, read58
    from ..io._uffblocks import split_blocks
    from ..io._uffcommon import Ctx
    from ..io.uff import _read_units

    ctx = Ctx(str(p))
    blocks = split_blocks(p.read_bytes(), str(p))
    for b in blocks:
        if b.type == 164:
            _read_units(ctx, b)
    groups: dict[float | None, list] = {}
    for b in blocks:
        if b.type != 58:
            continue
        d = read58(ctx, b)
        ft = int(d.get("func_type", 0) or 0)
        if ft == 1 or (ft == 0 and int(d.get("abscissa_spec_data_type", 0) or 0) == 17):
            groups.setdefault(_uff_speed(d), []).append((b, d))
    if not groups:
        raise FileFormatError(f"{p}: expected UFF 58 time records (function type 1), found none")
    if list(groups) == [None]:  # no speed in any record: the whole file (DOFs globalised by emacorr.read)
        return [(_with_dofs(read(p).time), None, "file", str(p))]
    if None in groups:
        b = groups[None][0][0]
        raise ParameterError(f"{p}: record {b.index} (dataset 58) has no speed in its ID lines while other records "
                             "do; expected 'NNNN rpm' in every time record or in none")
    out = []
    for sp, recs in sorted(groups.items()):
        try:
            ts = build_time(ctx, recs)
        except EmacorrError as exc:
            raise type(exc)(f"{p}: the {sp:g} rpm records: {exc}") from exc
        out.append((_with_dofs(replace(ts, name=f"{p.name} {sp:g} rpm")), sp, "record", f"{p} [{sp:g} rpm]"))
    return out


# ---------------------------------------------------------------------------------------- HDF5
def _hdf5_parts(p: Path):
    import h5py

    from ..io.hdf5 import read_hdf5

    with h5py.File(p, "r") as fh:
        groups = []

        def visit(name, obj):
            if isinstance(obj, h5py.Group) and isinstance(obj.get("data"), h5py.Dataset):
                groups.append(name)

        if isinstance(fh.get("data"), h5py.Dataset):
            groups.append("/")
        fh.visititems(visit)
        file_speed = float(fh.attrs["speed_rpm"]) if "speed_rpm" in fh.attrs else None
        meta = {}
        for g in groups:
            obj = fh[g]
            sp = float(obj.attrs["speed_rpm"]) if "speed_rpm" in obj.attrs and g != "/" else None
            labels = [x.decode() if isinstance(x, bytes) else str(x) for x in obj["dofs"][()]] if "dofs" in obj else None
            meta[g] = (sp, labels)
    if not groups:
        raise FileFormatError(f"{p}: expected a group with a 'data' dataset and 'sample_rate'; found none")
    out = []
    for g in sorted(groups, key=lambda g: (meta[g][0] or 0.0, g)):
        ts = read_hdf5(p, group=g).time
        sp, labels = meta[g]
        name = str(p) if len(groups) == 1 else f"{p} [{g}]"
        ts = _with_dofs(ts, labels)
        if sp is not None:
            out.append((ts, sp, "record", name))
        else:
            out.append((ts, file_speed, "file", name))
    return out


# ---------------------------------------------------------------------------------------- CSV
def _csv_parts(p: Path):
    from .. import read

    c = read(p)
    if c.time is None:
        raise FileFormatError(f"{p}: expected a time section (first column time_s), found none")
    sp = None
    with open(p, encoding="utf-8-sig", errors="replace") as fh:
        for line in fh:
            s = line.strip()
            if s and not s.startswith("#"):
                break
            m = re.match(r"#\s*speed_rpm\s*:\s*(\S+)", s, re.IGNORECASE)
            if m:
                try:
                    sp = float(m.group(1))
                except ValueError:
                    raise FileFormatError(f"{p}: '# speed_rpm:' expected a number, found {m.group(1)!r}") from None
    return [(_with_dofs(c.time), sp, "file", str(p))]
