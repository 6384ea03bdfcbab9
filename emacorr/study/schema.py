"""Study-file options: one :class:`Option` per key, with its type, unit, default and checks.

Each stage module declares the sections it reads as ``SECTIONS = {"fit": (Option(...), ...)}``;
:func:`check_section` turns a TOML table into resolved values (defaults filled, paths made
absolute against the study file's folder) or raises :class:`StudyError` naming the study file,
the key path (``fit.band_hz``), what was expected and what was found.  docs/study.md's key
tables are generated from the same declarations (:func:`markdown_table`), so they cannot drift.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ParameterError

__all__ = ["REQUIRED", "Option", "StudyError", "check_section", "markdown_table"]


class _Required:
    def __repr__(self) -> str:
        return "required"


#: the default of an option that must be given
REQUIRED: Any = _Required()


class StudyError(ParameterError):
    """A study file that cannot run: names the file and the key path."""


@dataclass(frozen=True)
class Option:
    """One key of a study-file section.

    ``kind``: ``float``, ``int``, ``str``, ``bool``, ``path`` (an existing file), ``paths``
    (one file or a list of files), ``band`` (two numbers ``[lo, hi]``, ``0 <= lo < hi``),
    ``floats`` (a list of numbers), ``ints`` (a list of integers), ``strs`` (a list of strings), ``speeds`` (``"a:b:step"``,
    ``"a,b,c"`` or a list of numbers), ``str_or_strs`` (one string or a list).  ``lo``/``hi``
    bound numbers (inclusive; ``lo_open`` makes the lower bound exclusive); ``choices`` limits
    strings; ``default`` None means "not set" (the library's own default applies).
    """

    key: str
    kind: str
    default: Any = None
    unit: str = ""
    doc: str = ""
    choices: tuple = ()
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False

    def describe_default(self) -> str:
        if self.default is REQUIRED:
            return "required"
        if self.default is None:
            return "not set"
        if isinstance(self.default, bool):
            return "true" if self.default else "false"
        if isinstance(self.default, str):
            return f'"{self.default}"'
        return str(self.default).replace("'", '"')


def _type_name(v: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "a list",
            dict: "a table"}.get(type(v), type(v).__name__)


def _show(v: Any) -> str:
    return f"{_type_name(v)} ({v!r})" if not isinstance(v, (dict, list)) else f"{_type_name(v)} {v!r}"


def _number(v: Any, where: str, opt: Option, *, integer: bool = False) -> float | int:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
        raise StudyError(f"{where}: expected {'an integer' if integer else 'a number'}"
                         f"{' in ' + opt.unit if opt.unit else ''}, found {_show(v)}")
    if not math.isfinite(v):
        raise StudyError(f"{where}: expected a finite number, found {v!r}")
    if opt.lo is not None and (v <= opt.lo if opt.lo_open else v < opt.lo):
        raise StudyError(f"{where}: expected a value {'>' if opt.lo_open else '>='} {opt.lo:g}"
                         f"{' ' + opt.unit if opt.unit else ''}, found {v!r}")
    if opt.hi is not None and v > opt.hi:
        raise StudyError(f"{where}: expected a value <= {opt.hi:g}{' ' + opt.unit if opt.unit else ''}, found {v!r}")
    return int(v) if integer else float(v)


def _path(v: Any, where: str, base: Path) -> Path:
    if not isinstance(v, str) or not v.strip():
        raise StudyError(f"{where}: expected a file name (a string), found {_show(v)}")
    p = Path(v).expanduser()
    p = p if p.is_absolute() else base / p
    if not p.exists():
        raise StudyError(f"{where}: file {p} not found")
    if not p.is_file():
        raise StudyError(f"{where}: {p} is not a file")
    return p.resolve()


def check_value(opt: Option, v: Any, where: str, base: Path) -> Any:
    """The resolved value of ``v`` for ``opt``; raises :class:`StudyError` naming ``where``."""
    k = opt.kind
    if k == "float":
        return _number(v, where, opt)
    if k == "int":
        return _number(v, where, opt, integer=True)
    if k == "bool":
        if not isinstance(v, bool):
            raise StudyError(f"{where}: expected true or false, found {_show(v)}")
        return v
    if k == "str":
        if not isinstance(v, str):
            raise StudyError(f"{where}: expected a string, found {_show(v)}")
        if opt.choices and v not in opt.choices:
            raise StudyError(f"{where}: expected one of {list(opt.choices)}, found {v!r}")
        return v
    if k == "path":
        return _path(v, where, base)
    if k == "paths":
        items = v if isinstance(v, list) else [v]
        if not items:
            raise StudyError(f"{where}: expected a file name or a list of file names, found an empty list")
        return [_path(x, f"{where}[{i}]" if isinstance(v, list) else where, base) for i, x in enumerate(items)]
    if k == "band":
        if not (isinstance(v, list) and len(v) == 2):
            raise StudyError(f"{where}: expected two numbers [low, high] in {opt.unit or 'the unit given'}, found {_show(v)}")
        lo, hi = (_number(x, where, Option(opt.key, "float", unit=opt.unit)) for x in v)
        if lo < 0 or hi <= lo:
            raise StudyError(f"{where}: expected 0 <= low < high {opt.unit}, found [{lo:g}, {hi:g}]")
        return (lo, hi)
    if k == "floats":
        if not isinstance(v, list):
            raise StudyError(f"{where}: expected a list of numbers in {opt.unit or 'the unit given'}, found {_show(v)}")
        return [_number(x, f"{where}[{i}]", opt) for i, x in enumerate(v)]
    if k == "ints":
        if not isinstance(v, list) or not v:
            raise StudyError(f"{where}: expected a non-empty list of integers, found {_show(v)}")
        return [_number(x, f"{where}[{i}]", opt, integer=True) for i, x in enumerate(v)]
    if k in ("strs", "str_or_strs"):
        items = [v] if (k == "str_or_strs" and isinstance(v, str)) else v
        if not isinstance(items, list) or not all(isinstance(x, str) for x in items):
            raise StudyError(f"{where}: expected a list of strings, found {_show(v)}")
        bad = [x for x in items if opt.choices and x not in opt.choices]
        if bad:
            raise StudyError(f"{where}: unknown value(s) {bad}; expected some of {list(opt.choices)}")
        return list(items)
    if k == "speeds":
        from ..sim.config import parse_speeds

        if not isinstance(v, (str, list)) or (isinstance(v, list) and not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
            raise StudyError(f"{where}: expected 'start:stop:step', 'a,b,c' or a list of numbers in rpm, found {_show(v)}")
        try:
            return [float(x) for x in parse_speeds(v, name=where)]
        except ParameterError as exc:
            raise StudyError(str(exc)) from None
    raise AssertionError(f"unknown option kind {k!r}")  # pragma: no cover - a declaration bug


def check_section(file: Path, section: str, raw: Any, options: tuple[Option, ...], base: Path) -> dict[str, Any]:
    """Resolve one TOML table against its declared options (unknown keys and wrong types refused)."""
    if not isinstance(raw, dict):
        raise StudyError(f"{file}: {section}: expected a table [{section}], found {_show(raw)}")
    known = {o.key: o for o in options}
    unknown = [k for k in raw if k not in known]
    if unknown:
        raise StudyError(f"{file}: {section}.{unknown[0]}: unknown key; expected one of {sorted(known)}")
    out: dict[str, Any] = {}
    for o in options:
        where = f"{file}: {section}.{o.key}"
        if o.key in raw:
            out[o.key] = check_value(o, raw[o.key], where, base)
        elif o.default is REQUIRED:
            raise StudyError(f"{where}: missing (required{', in ' + o.unit if o.unit else ''}: {o.doc})")
        else:
            out[o.key] = o.default
    return out


def markdown_table(options: tuple[Option, ...]) -> str:
    """The docs table of one section: key, type, unit, default, meaning."""
    rows = ["| key | type | unit | default | meaning |", "|---|---|---|---|---|"]
    for o in options:
        kind = o.kind + (f" ({', '.join(map(str, o.choices))})" if o.choices else "")
        rows.append(f"| `{o.key}` | {kind} | {o.unit or '-'} | {o.describe_default()} | {o.doc} |")
    return "\n".join(rows) + "\n"
