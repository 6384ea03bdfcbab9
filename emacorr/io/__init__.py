"""emacorr.io: reading and writing measurement, geometry and mode files.

One entry point, :func:`read`, returns a :class:`~emacorr.contents.FileContents`
with whatever the file holds (``None`` where absent).  The format is sniffed
from the content, not the extension:

* universal files (UFF/UNV, ASCII and binary 58b; any extension: .uff .unv .ufb .frf ...)
* HDF5 time data (.h5 / .hdf5; the group layout of ``view_0.hdf5``)
* CSV FRFs / time data in the layout of :mod:`emacorr.io.csv`, and plain text with
  one complex number per line (needs ``frequency_hz=`` or ``df_hz=``)
* Nastran OP2 (``.op2``) through :mod:`emacorr.io.nastran` when that module exists
* CalculiX results (``.frd``: nodes, elements, mode shapes) through :mod:`emacorr.io.calculix`

:func:`write` writes FRFs, modes, geometry and time data as UFF (ASCII or
binary 58b) or CSV, atomically.
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Sequence
from pathlib import Path

from ..contents import FileContents
from ..errors import EmacorrError, EmacorrFileError, FileFormatError, MissingDependencyError, ParameterError

__all__ = ["READ_FORMATS", "WRITE_FORMATS", "merge_contents", "read", "read_many", "sniff_format", "write"]

READ_FORMATS = ("uff", "hdf5", "csv", "text", "op2", "frd")
WRITE_FORMATS = ("uff", "uff-binary", "csv")

_HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


def sniff_format(path: str | os.PathLike, head: bytes | None = None) -> str:
    """The format of a file from its first bytes (extension only as a tie-breaker)."""
    p = Path(path)
    if head is None:
        try:
            with open(p, "rb") as fh:
                head = fh.read(4096)
        except FileNotFoundError:
            raise EmacorrFileError(f"{p}: no such file") from None
        except OSError as exc:
            raise EmacorrFileError(f"{p}: cannot open ({exc.strerror or exc})") from exc
    if head.startswith(_HDF5_MAGIC):
        return "hdf5"
    if p.suffix.lower() == ".op2":
        return "op2"
    from .calculix import is_frd

    if is_frd(head):
        return "frd"
    stripped = head.lstrip(b" \t\r\n")
    first = head.splitlines()[0] if head.strip() else b""
    if first.strip() == b"-1" or stripped.startswith(b"-1"):
        return "uff"
    text = head.decode("latin-1")
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    pair = re.compile(r"^\(?\s*[-+0-9.eE]+\s*,\s*[-+0-9.eE]+\s*\)?$")
    if lines and all(pair.match(ln) or _one_complex(ln) for ln in lines[:5]):
        return "text"
    if lines and ("," in lines[0] or lines[0].startswith("#")):
        return "csv"
    raise FileFormatError(
        f"{p}: expected a universal file (first line '    -1'), HDF5, CSV, a CalculiX .frd (first line "
        f"'    1C') or text of one complex number per line; found {head[:40]!r}"
    )


def _one_complex(line: str) -> bool:
    """Whether a text line is ONE complex number: (0.1-0.2j), 0.1-0.2i, 3.5 (not '1 2.0 3.0')."""
    s = line.strip().strip("()").strip()
    if not s or re.search(r"[0-9.]\s+[0-9.]", s):
        return False
    try:
        complex(s.replace(" ", "").replace("i", "j"))
    except ValueError:
        return False
    return True


def read(path: str | os.PathLike, *, format: str | None = None, lenient: bool = False, **options) -> FileContents:
    """Read one file into :class:`FileContents`.

    Parameters
    ----------
    path : the file.
    format : force a format ("uff", "hdf5", "csv", "text", "op2", "frd"); default: sniff the content.
    lenient : universal files: a record that cannot be read is collected in
        ``FileContents.unread`` (with a warning) instead of raising; the default raises, so that a
        read returns every record the file holds or fails.  Other formats hold one table and are
        read whole or not at all.
    options : format options, for example ``frequency_hz=`` / ``df_hz=`` and ``kind=`` for the
        plain-text one-complex-per-line files, ``response=``/``reference=`` DOF labels for them.
    """
    p = Path(path)
    if not p.exists():
        raise EmacorrFileError(f"{p}: no such file")
    if p.is_dir():
        raise EmacorrFileError(f"{p}: is a folder, expected a file")
    fmt = (format or sniff_format(p)).lower()
    if fmt in ("uff", "unv", "uff-binary"):
        from .uff import read_uff

        _no_options(p, fmt, options)
        return read_uff(p, lenient=lenient)
    if fmt in ("hdf5", "h5"):
        from .hdf5 import read_hdf5

        with _naming(p):
            return read_hdf5(p, **options)
    if fmt == "csv":
        from .csv import read_csv

        with _naming(p):
            return read_csv(p, **options)
    if fmt == "text":
        from .csv import read_complex_text

        with _naming(p):
            return read_complex_text(p, **options)
    if fmt == "frd":
        from .calculix import read_frd

        _no_options(p, fmt, options)
        return read_frd(p)
    if fmt == "op2":
        try:
            from .nastran import read_op2  # owned by the FE area
        except ModuleNotFoundError as exc:
            if exc.name and exc.name.endswith("nastran"):
                raise MissingDependencyError(
                    f"{p}: reading Nastran OP2 needs emacorr.io.nastran (not available in this install)"
                ) from None
            raise MissingDependencyError(f"{p}: reading Nastran OP2 needs pyNastran: pip install 'emacorr[nastran]'") from exc
        return read_op2(p, **options)
    raise ParameterError(f"format: expected one of {READ_FORMATS}, found {format!r}")


@contextlib.contextmanager
def _naming(p: Path):
    """Errors while reading ``p`` name the file: a value type's refusal (a decreasing axis, a
    negative sample rate) keeps its class with the path in front; a bare ValueError/TypeError
    from the parsers (text where numbers belong) becomes a FileFormatError naming the file."""
    try:
        yield
    except EmacorrError as exc:
        if str(p) in str(exc):
            raise
        raise type(exc)(f"{p}: {exc}") from exc
    except (ValueError, TypeError, ZeroDivisionError, OverflowError) as exc:
        raise FileFormatError(f"{p}: cannot read the content ({type(exc).__name__}: {exc})") from exc


def _no_options(p: Path, fmt: str, options: dict) -> None:
    if options:
        raise ParameterError(f"{p}: format {fmt!r} takes no options; found {sorted(options)}")


def read_many(paths: Sequence[str | os.PathLike], **options) -> FileContents:
    """Read several files and merge them (a data file with its geometry file, or FRF parts).

    Geometry is merged node by node; FRFs of several files are joined along the
    response axis; DOFs are globalised with the merged geometry.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    if not paths:
        raise ParameterError("read_many: expected at least one path, found none")
    text_only = {k: options[k] for k in _TEXT_OPTIONS if k in options}
    if not text_only or "format" in options:
        return merge_contents([read(p, **options) for p in paths])
    # the options of the one-complex-per-line text files go to those files only, so that a text
    # file's line spacing can be given beside its geometry file (a universal file takes no options)
    rest = {k: v for k, v in options.items() if k not in text_only}
    parts = []
    for p in paths:
        is_text = Path(p).is_file() and sniff_format(p) == "text"
        parts.append(read(p, **rest, **(text_only if is_text else {})))
    return merge_contents(parts)


#: the options that only the plain one-complex-per-line text reader takes
_TEXT_OPTIONS = ("df_hz", "frequency_hz", "response", "reference")


def merge_contents(parts: Sequence[FileContents]) -> FileContents:
    """Merge what several files hold, as :func:`read_many` does after reading them.

    Geometry is merged node by node, FRFs joined along the response axis, and the DOFs
    globalised with the merged geometry when there are several parts.
    """
    if not parts:
        raise ParameterError("merge_contents: expected at least one FileContents, found none")
    out: FileContents | None = None
    for c in parts:
        out = c if out is None else out.merge(c)
    assert out is not None
    if out.geometry is not None and out.geometry.n_nodes and len(parts) > 1:
        from dataclasses import replace

        from .uff import _globalize

        frf, modes, time = _globalize(out.geometry, out.frf, out.modes, out.time)
        out = replace(out, frf=frf, modes=modes, time=time)
    return out


def write(
    path: str | os.PathLike,
    *,
    frf=None,
    modes=None,
    geometry=None,
    time=None,
    format: str | None = None,
    **options,
) -> Path:
    """Write FRFs, modes, geometry and/or time data to one file, atomically.

    format: "uff" (ASCII; 58 for FRFs and time, 55 for modes, 18 + 15 + 2412 + 82
    for geometry, with a 164 SI units record), "uff-binary" (the same with binary
    58b for FRFs and time) or "csv"; default from the extension (.uff .unv
    -> uff, .ufb -> uff-binary, .csv -> csv).  Returns the path written.

    UFF options: ``geometry_dataset=15`` (default, E13.5 nodes) or ``2411``
    (double-precision nodes); ``modes_dataset=55`` (default) or ``2414``
    (analysis data at nodes, as FE programs write mode shapes).  The geometry's
    element blocks are written as one 2412 record after the nodes.
    """
    p = Path(path)
    fmt = (format or _format_from_extension(p)).lower()
    if fmt not in WRITE_FORMATS:
        raise ParameterError(f"format: expected one of {WRITE_FORMATS}, found {fmt!r} (for {p})")
    if all(x is None for x in (frf, modes, geometry, time)):
        raise ParameterError(f"write {p}: nothing to write (give frf=, modes=, geometry= or time=)")
    if fmt in ("uff", "uff-binary"):
        from .uff_write import write_uff

        write_uff(p, frf=frf, modes=modes, geometry=geometry, time=time, binary=fmt == "uff-binary", **options)
    else:
        from .csv import write_csv

        if options:
            raise ParameterError(f"write {p}: format 'csv' takes no options; found {sorted(options)} (UFF options)")
        write_csv(p, frf=frf, modes=modes, geometry=geometry, time=time)
    return p


def _format_from_extension(p: Path) -> str:
    ext = p.suffix.lower()
    if ext in (".uff", ".unv", ".uf"):
        return "uff"
    if ext in (".ufb", ".frf"):
        return "uff-binary"
    if ext in (".csv", ".txt"):
        return "csv"
    raise ParameterError(
        f"{p}: cannot tell the output format from the extension {ext or '(none)'}; "
        f"use .uff/.unv (UFF ASCII), .ufb (UFF binary 58b), .csv, or pass format="
    )
