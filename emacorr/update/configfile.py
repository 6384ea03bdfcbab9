"""The updated housing TOML: the source file's text with the updated values written in.

Comments, order and every other value of the source file (the ``--config`` TOML or the bundled
``emacorr/data/housing_nasa.toml``) are kept; each updated key gets its new value and a comment
``# updated: <before> -> <after> (std <std>)``.  A key the source file does not spell out (it
took the :class:`~emacorr.fe.HousingConfig` default) is added to its section.  The text is
parsed back and compared with the updated configuration before it is returned, so a file that
would not reproduce the update is never written.
"""

from __future__ import annotations

import re
import tomllib

from ..errors import EmacorrError
from ..fe.config import HousingConfig, config_from_dict
from .parameters import Parameter, apply, current_value

__all__ = ["updated_toml"]

_HEADER = re.compile(r"^\s*\[(\[)?\s*([A-Za-z0-9_]+)\s*\]?\]\s*(#.*)?$")


def _fmt(x: float) -> str:
    return repr(float(x))


def _sections(lines: list[str]) -> list[tuple[str, bool, int, int]]:
    """(name, is_array_entry, first body line, end line) of every table header in ``lines``."""
    heads = []
    for i, line in enumerate(lines):
        m = _HEADER.match(line)
        if m:
            heads.append((m.group(2), m.group(1) is not None, i))
    out = []
    for k, (name, arr, i) in enumerate(heads):
        end = heads[k + 1][2] if k + 1 < len(heads) else len(lines)
        out.append((name, arr, i + 1, end))
    return out


def _set_key(lines: list[str], start: int, end: int, key: str, value: str, note: str) -> bool:
    pat = re.compile(rf"^(\s*{re.escape(key)}\s*=\s*)(\[[^\]]*\]|[^#\n]*?)(\s*)(#.*)?$")
    for i in range(start, end):
        m = pat.match(lines[i])
        if m:
            lines[i] = f"{m.group(1)}{value}  # {note}"
            return True
    return False


def updated_toml(source_text: str, cfg: HousingConfig, params: list[Parameter], values, std=None, *,
                 source: str = "<source>", extra: dict[str, float] | None = None) -> str:
    """``source_text`` (a housing TOML that gives ``cfg``, up to the ``extra`` keys) with ``values``
    of ``params`` written in.

    ``extra``: plain ``"section.key": value`` settings that ``cfg`` has and the source text does not
    (e.g. a study's ``fe.element_size_m`` override), written in too, so that the file reproduces
    the model that was updated.
    """
    lines = source_text.splitlines()
    for skey, val in (extra or {}).items():
        sec, key = skey.split(".", 1)
        found = [x for x in _sections(lines) if x[0] == sec and not x[1]]
        note = "set by the run that updated this housing"
        if found:
            _, _, a, b = found[0]
            if not _set_key(lines, a, b, key, _fmt(val), note):
                lines.insert(a, f"{key} = {_fmt(val)}  # {note}")
        else:
            lines += ["", f"[{sec}]", f"{key} = {_fmt(val)}  # {note}"]
    std = [None] * len(params) if std is None else list(std)
    new_cfg = apply(cfg, params, values)
    for p, v, s in zip(params, values, std):
        t = p.target
        before = current_value(cfg, t)
        note = f"updated: {before:.6g} -> {float(v):.6g}" + (f" (std {float(s):.3g})" if s is not None else "")
        secs = _sections(lines)
        if t.field in ("masses", "ribs"):
            entries = [x for x in secs if x[0] == t.field and x[1]]
            if t.index >= len(entries):
                raise EmacorrError(f"{source}: cannot find [[{t.field}]] entry {t.index} to write {p.key}")
            _, _, a, b = entries[t.index]
            key = "mass_kg" if t.field == "masses" else t.sub
            if not _set_key(lines, a, b, key, _fmt(v), note):
                raise EmacorrError(f"{source}: [[{t.field}]] entry {t.index} has no {key} to update")
            continue
        sec, key = p.key.split(".", 1)
        if t.kind == "spring":
            key = "spring_stiffness_n_m2"
            value = "[" + ", ".join(_fmt(x) for x in new_cfg.spring_stiffness_n_m2) + "]"
        else:
            value = _fmt(v)
        found = [x for x in secs if x[0] == sec and not x[1]]
        if found:
            _, _, a, b = found[0]
            if not _set_key(lines, a, b, key, value, note):
                lines.insert(a, f"{key} = {value}  # {note}")
        else:
            lines += ["", f"[{sec}]", f"{key} = {value}  # {note}"]
    text = "\n".join(lines) + "\n"
    check = config_from_dict(tomllib.loads(text), source=source)
    if check != new_cfg:
        raise EmacorrError(f"{source}: the rewritten TOML does not reproduce the updated configuration "
                           "(a key spelled in an unexpected way?); not written")
    return text
