"""Helpers shared by the sub-commands: one JSON object on stdout, output paths, stderr lines.

Every sub-command that writes files ends with::

    written = report_written(args, paths)      # 'emacorr: wrote PATH (SIZE)' per file on stderr
    if args.json:
        emit_json({..., "written": written})   # the same paths, as strings

and says every cap or default that changes what the user asked for in ONE line::

    warn("--max-pictures 12: shape pictures for 12 of 14 pairs; the others are in table2.csv")

``check_out_file(path, option=..., suffixes=...)`` refuses, before any work, an output whose
folder is missing or whose extension does not fit the option.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import EmacorrError, EmacorrFileError, ParameterError

__all__ = ["add_text_options", "check_geometry", "check_out_file", "check_text_inputs", "cli_wording", "emit_json",
           "ensure_out_dir", "format_size", "holds", "parse_float_list", "read_geometry", "report_written", "text_read_options", "to_jsonable", "warn"]


def to_jsonable(obj: Any) -> Any:
    """numpy scalars/arrays, tuples and Paths -> plain JSON types; NaN/inf refused."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        if not math.isfinite(x):
            raise EmacorrError(f"result holds a non-finite number ({x}); refusing to print invalid JSON")
        return x
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def emit_json(obj: dict) -> None:
    """Print ONE JSON object on stdout and nothing else."""
    text = json.dumps(to_jsonable(obj), allow_nan=False)
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def ensure_out_dir(path: str | Path, *, option: str = "output folder") -> Path:
    """Create the output folder (and parents); an error names the option and the folder."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise EmacorrFileError(f"{option} {p}: cannot create the folder ({exc.strerror or exc})") from exc
    return p


def parse_float_list(text: str, *, name: str) -> list[float]:
    """'658,1049, 1710' -> [658.0, 1049.0, 1710.0] with an error naming the option."""
    try:
        return [float(x) for x in str(text).split(",") if x.strip()]
    except ValueError as exc:
        raise ParameterError(f"{name}: expected comma-separated numbers, found {text!r}") from exc


def format_size(n_bytes: int) -> str:
    """1234 -> '1.2 kB', 47_100_000 -> '47.1 MB' (decimal units, as file managers show them)."""
    for unit, div in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n_bytes >= div:
            return f"{n_bytes / div:.1f} {unit}"
    return f"{n_bytes} B"


def report_written(args: Any, paths) -> list[str]:
    """List the files a command wrote, one ``emacorr: wrote PATH (SIZE)`` line each on stderr.

    Silent with ``--quiet``.  Returns the paths as strings, in order and without repeats, for
    the JSON ``"written"`` key.
    """
    out = [str(p) for p in dict.fromkeys(Path(p) for p in paths)]
    if not getattr(args, "quiet", False):
        for p in out:
            try:
                size = f" ({format_size(Path(p).stat().st_size)})"
            except OSError:
                size = ""
            print(f"emacorr: wrote {p}{size}", file=sys.stderr)
    return out


def warn(message: str) -> None:
    """ONE line ``emacorr: warning: ...`` on stderr (also with ``--quiet``)."""
    text = " ".join(str(message).split())
    print(f"emacorr: warning: {text}", file=sys.stderr)


def check_out_file(path: str | Path | None, *, option: str, suffixes: dict[str, str] | None = None) -> Path | None:
    """Refuse an output file up front: its folder must exist and its extension fit ``option``.

    ``suffixes`` maps the accepted extensions to what they write, e.g. ``{".inp": "CalculiX/Abaqus
    deck"}``; the error names the option, the extensions it takes and, when another option writes
    that extension, says which.  None passes through.
    """
    if path is None:
        return None
    p = Path(path)
    folder = p.resolve().parent
    if not folder.is_dir():
        raise EmacorrFileError(f"{option} {p}: folder {folder} does not exist")
    if p.is_dir():
        raise ParameterError(f"{option} {p}: is a folder; expected a file name")
    if suffixes:
        ext = p.suffix.lower()
        if ext not in suffixes:
            takes = ", ".join(f"{k} ({v})" for k, v in suffixes.items())
            found = f"'{p.suffix}'" if p.suffix else "no extension"
            raise ParameterError(f"{option} {p}: expected a file name ending in {takes}; found {found}")
    return p


def holds(contents) -> str:
    """What a :class:`~emacorr.contents.FileContents` holds, in words ('time data (3 channels)')."""
    parts = []
    if contents.frf is not None:
        parts.append(f"{contents.frf.shape[0] * contents.frf.shape[1]} FRFs")
    if contents.modes is not None:
        parts.append(f"{len(contents.modes)} modes")
    if contents.geometry is not None and contents.geometry.n_nodes:
        parts.append(f"{contents.geometry.n_nodes} nodes")
    if contents.time is not None:
        parts.append(f"time data ({contents.time.n_channels} channels)")
    return ", ".join(parts) or "nothing emacorr reads as data"


def check_geometry(geometry, nodes, *, option: str, path, what: str):
    """Refuse a geometry that lacks nodes the data name; the error says how many are missing.

    ``nodes`` are the node ids the FRFs/modes name (``what``: 'FRFs', 'test modes'); returns
    ``geometry``.
    """
    need = np.unique(np.asarray(nodes, dtype=np.int64))
    have = np.asarray(geometry.node_ids if geometry is not None else [], dtype=np.int64)
    missing = np.setdiff1d(need, have)
    if len(missing):
        shown = ", ".join(str(int(n)) for n in missing[:8]) + (" ..." if len(missing) > 8 else "")
        raise ParameterError(
            f"{option} {path}: {len(missing)} of the {len(need)} nodes the {what} name are missing "
            f"(the geometry has {len(have)} nodes; missing: {shown})"
        )
    return geometry


def read_geometry(path, *, option: str, nodes=None, what: str = "FRFs"):
    """Read ``path`` given with ``option`` and return its FileContents; it must hold geometry.

    With ``nodes`` (the node ids of the data it goes with), every one must be in it
    (:func:`check_geometry`).
    """
    from ..io import read

    c = read(path)
    if c.geometry is None or c.geometry.n_nodes == 0:
        raise ParameterError(
            f"{option} {path}: holds no geometry (UFF 15/2411 nodes, or the nodes of an FE result); "
            f"found {holds(c)}"
        )
    if nodes is not None:
        check_geometry(c.geometry, nodes, option=option, path=path, what=what)
    return c


def cli_wording(message: str, parser) -> str:
    """An error of the library in the words of the command line.

    A Python keyword of the library (``df_hz=``, ``n_fft: ...``, ``expected df_hz <= 3200``) that is
    a command-line option of ``parser`` (same ``dest``) is written as that option (``--df-hz``,
    ``--n-fft: ...``); a dest without an underscore (``kind``) only as ``kind=`` or ``kind: ...``.
    """
    import re

    if parser is None:
        return message
    for action in parser._actions:
        longs = [o for o in action.option_strings if o.startswith("--")]
        if not longs or not action.dest or action.dest == "help":
            continue
        name, opt = re.escape(action.dest), longs[0]
        message = re.sub(rf"(?<![\w\-.]){name}=", opt, message)
        if "_" in action.dest:  # df_hz, n_fft: not English words, whole-word anywhere
            message = re.sub(rf"(?<![\w\-.]){name}(?![\w\-])", opt, message)
        else:  # band, kind: only at the start of a clause, as 'band: ...'
            message = re.sub(rf"(^|; |\()({name}):", rf"\g<1>{opt}:", message)
    return message


FRF_KIND_CHOICES = ("receptance", "mobility", "accelerance")


def add_text_options(p, what: str = "plain one-complex-per-line text files") -> None:
    """``--df-hz`` and ``--kind``: the two facts a plain one-complex-per-line text file cannot hold."""
    p.add_argument("--df-hz", type=float, default=None, help=f"line spacing of {what}")
    p.add_argument("--kind", choices=FRF_KIND_CHOICES, default=None,
                   help=f"what the values of {what} are (default: accelerance, with a warning)")


def text_read_options(paths, args) -> dict:
    """The read options of ``--df-hz``/``--kind`` (see :func:`add_text_options`), after
    :func:`check_text_inputs`; ``--kind`` counts only with ``--df-hz`` (a text file needs both)."""
    check_text_inputs(paths, args.df_hz)
    if args.df_hz is None:
        return {}
    opts = {"df_hz": args.df_hz}
    if getattr(args, "kind", None):
        opts["kind"] = args.kind
    return opts


def check_text_inputs(paths, df_hz) -> None:
    """Refuse, before reading, a one-complex-per-line text file given without ``--df-hz``."""
    from ..io import sniff_format

    if df_hz is not None:
        if not (math.isfinite(df_hz) and df_hz > 0):
            raise ParameterError(f"--df-hz: expected a line spacing > 0 Hz, found {df_hz:g}")
        return
    for p in paths:
        if Path(p).is_file() and sniff_format(p) == "text":
            n = sum(1 for ln in Path(p).read_text(encoding="utf-8", errors="replace").splitlines() if ln.strip())
            raise ParameterError(
                f"{p}: a text file of {n} complex values (one per line) has no frequency axis; give its line "
                f"spacing with --df-hz (e.g. --df-hz 1: lines at 0, 1, 2 ... Hz)"
            )
