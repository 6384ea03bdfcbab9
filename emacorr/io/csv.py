"""CSV files (FRFs, time data, modes, geometry) and plain one-complex-per-line text.

Layout written by :func:`write_csv` and read by :func:`read_csv`.  A file holds
one or more *sections*; each starts with a comment line ``# emacorr <what>``
(``frf``, ``time``, ``modes``, ``geometry``), optional ``# key: value`` comment
lines, then one header row and the data rows.  Numbers are written with 17
significant digits, so a round trip is exact.  SI units throughout.

FRF section::

    # emacorr frf
    # kind: accelerance
    frequency_hz,1:+X/22:+X re,1:+X/22:+X im,1:+Y/22:+X re,1:+Y/22:+X im
    0.0,1.5e-3,-2.0e-4,...

  Columns after the axis are ``<response>/<reference> re`` and ``... im``
  (response-major order), optionally ``<response>/<reference> coh`` for
  coherence.  A column without a suffix is a real FRF.  ``kind`` is
  receptance, mobility or accelerance (without it: accelerance, with a warning).
  A file without the ``# emacorr`` line is read the same way when its first
  column is ``frequency_hz`` / ``frequency`` / ``freq`` / ``f`` (Hz).

Time section::

    # emacorr time
    # sample_rate_hz: 25600
    # units: N,m/s^2
    time_s,force,acc
    0.0,0.12,3.4

  The first column is time in seconds (``time_s``/``time``/``t``); each other
  column a channel named by its header (a DOF label such as ``5:+Z`` becomes the
  channel's DOF).  Without ``sample_rate_hz`` the rate follows from the time column.

Modes section: ``mode,frequency_hz,damping_ratio,<dof> re[,<dof> im],...`` one row
per mode, ``# scaling: unit_modal_mass|arbitrary``.

Geometry section: ``node,x_m,y_m,z_m`` one row per node (global frame).

Plain text (:func:`read_complex_text`): one complex number per line, Python
notation ``(a+bj)`` or ``a+bj`` or ``a,b``; the file has no frequency axis, so
``frequency_hz=`` (n values) or ``df_hz=`` (with optional ``f0_hz=``) is required.
"""

from __future__ import annotations

import io
import re
import warnings
from pathlib import Path

import numpy as np

from .._atomic import atomic_write_text
from ..contents import FileContents
from ..dofs import Dofs, parse_dof
from ..errors import EmacorrFileError, EmacorrWarning, FileFormatError, ParameterError
from ..frf import FRF_KINDS, FRFSet
from ..geometry import Geometry
from ..modes import ModeSet
from ..timedata import TimeSet

__all__ = ["csv_text", "read_complex_text", "read_csv", "write_csv"]

_FREQ_COLS = ("frequency_hz", "frequency", "freq", "f", "freq_hz", "f_hz")
_TIME_COLS = ("time_s", "time", "t", "t_s")


def _fmt(a) -> str:
    return f"{a:.17g}"


def _table(rows: np.ndarray) -> str:
    if rows.size == 0:
        return ""
    buf = io.StringIO()
    np.savetxt(buf, rows, delimiter=",", fmt="%.17g")
    return buf.getvalue()


# ------------------------------------------------------------------------------------------ write
def _frf_section(frf: FRFSet) -> str:
    cols = ["frequency_hz"]
    blocks = [frf.frequency_hz[:, None]]
    flat = frf.flat()
    coh = None if frf.coherence is None else frf.coherence.reshape(-1, frf.n_lines)
    for k, (r, q) in enumerate(frf.pairs()):
        cols += [f"{r}/{q} re", f"{r}/{q} im"]
        blocks += [flat[k].real[:, None], flat[k].imag[:, None]]
        if coh is not None:
            cols.append(f"{r}/{q} coh")
            blocks.append(coh[k][:, None])
    head = f"# emacorr frf\n# kind: {frf.kind}\n" + (f"# name: {frf.name}\n" if frf.name else "")
    return head + ",".join(cols) + "\n" + _table(np.hstack(blocks))


def _time_section(ts: TimeSet) -> str:
    names = list(ts.channels)
    for n in names:
        if "," in n or "\n" in n:
            raise ParameterError(f"write csv: channel name {n!r} contains a comma or newline")
    head = (
        "# emacorr time\n"
        f"# sample_rate_hz: {_fmt(ts.sample_rate_hz)}\n"
        f"# t0_s: {_fmt(ts.t0_s)}\n"
        f"# units: {','.join(ts.units)}\n"
    )
    if ts.dofs is not None:
        head += f"# dofs: {','.join(ts.dofs.labels())}\n"
    return head + ",".join(["time_s"] + names) + "\n" + _table(np.column_stack([ts.time_s, ts.data.T]))


def _modes_section(m: ModeSet) -> str:
    labels = m.dofs.labels()
    cols = ["mode", "frequency_hz", "damping_ratio"]
    phi = np.asarray(m.shapes)
    if m.is_complex:
        data = np.empty((len(m), 2 * len(labels)))
        data[:, 0::2] = phi.T.real
        data[:, 1::2] = phi.T.imag
        for lab in labels:
            cols += [f"{lab} re", f"{lab} im"]
    else:
        data = phi.T
        cols += labels
    rows = np.column_stack([np.arange(1, len(m) + 1), m.frequency_hz, m.damping_ratio, data])
    head = f"# emacorr modes\n# scaling: {m.scaling}\n" + (f"# source: {m.source}\n" if m.source else "")
    return head + ",".join(cols) + "\n" + _table(rows)


def _geometry_section(g: Geometry) -> str:
    if g.coordinate_systems or np.any(g.node_cs):
        warnings.warn(
            "write csv: the geometry's local coordinate systems are not written to CSV (coordinates are global); "
            "use UFF to keep them",
            EmacorrWarning,
            stacklevel=4,
        )
    lost = [f"{n} {what}" for n, what in ((sum(len(b) for b in g.elements), "elements"),
                                           (len(g.trace_lines), "trace lines")) if n]
    if lost:
        warnings.warn(
            f"write csv: the geometry's {' and '.join(lost)} are not written to CSV (it holds node coordinates only); "
            "use UFF (2412 elements, 82 trace lines) to keep them",
            EmacorrWarning,
            stacklevel=4,
        )
    head = "# emacorr geometry\n"
    return head + "node,x_m,y_m,z_m\n" + _table(np.column_stack([g.node_ids, g.xyz_m]))


def csv_text(*, frf=None, modes=None, geometry=None, time=None) -> str:
    """The CSV text (sections in the order geometry, modes, frf, time)."""
    parts = []
    if geometry is not None:
        parts.append(_geometry_section(geometry))
    if modes is not None:
        parts.append(_modes_section(modes))
    if frf is not None:
        parts.append(_frf_section(frf))
    if time is not None:
        parts.append(_time_section(time))
    return "".join(parts)


def write_csv(path, *, frf=None, modes=None, geometry=None, time=None) -> Path:
    """Write the CSV layout of this module atomically."""
    atomic_write_text(path, csv_text(frf=frf, modes=modes, geometry=geometry, time=time))
    return Path(path)


# ------------------------------------------------------------------------------------------ read
def _sections(text: str, path: str) -> list[tuple[str, dict, list[str], list[str], int]]:
    """Split into (what, meta, header, data lines, line number of the header row)."""
    out = []
    cur = None
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line[1:].strip()
            m = re.match(r"emacorr\s+(\w+)", body)
            if m:
                cur = [m.group(1).lower(), {}, None, [], lineno]
                out.append(cur)
                continue
            if cur is None:
                cur = ["", {}, None, [], lineno]
                out.append(cur)
            kv = re.match(r"([A-Za-z_][\w ]*?)\s*:\s*(.*)$", body)
            if kv and cur[2] is None:
                cur[1][kv.group(1).strip().lower()] = kv.group(2).strip()
            continue
        if cur is None:
            cur = ["", {}, None, [], lineno]
            out.append(cur)
        if cur[2] is None:
            cur[2] = [c.strip() for c in line.split(",")]
            cur[4] = lineno
        else:
            cur[3].append(line)
    return [tuple(s) for s in out if s[2] is not None]  # type: ignore[misc]


def _numbers(path: str, header: list[str], lines: list[str], first: int) -> np.ndarray:
    try:
        arr = np.loadtxt(io.StringIO("\n".join(lines)), delimiter=",", ndmin=2, dtype=float)
    except ValueError as exc:
        raise FileFormatError(f"{path}: section at line {first}: expected {len(header)} numeric columns per row ({exc})") from None
    if arr.shape[1] != len(header):
        raise FileFormatError(
            f"{path}: section at line {first}: header has {len(header)} columns, rows have {arr.shape[1]}"
        )
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise FileFormatError(
            f"{path}: data row {bad[0] + 1} column {header[bad[1]]!r}: expected a finite number, found {arr[tuple(bad)]}"
        )
    return arr


def _frf_from(path: str, meta: dict, header: list[str], arr: np.ndarray, first: int, kind_opt) -> FRFSet:
    kind = kind_opt or meta.get("kind")
    if kind is None:
        warnings.warn(f"{path}: no '# kind:' line; taking the FRFs as accelerance (the documented default)",
                      EmacorrWarning, stacklevel=4)
        kind = "accelerance"
    if kind not in FRF_KINDS:
        raise FileFormatError(f"{path}: kind: expected one of {sorted(FRF_KINDS)}, found {kind!r}")
    pairs: dict[tuple[str, str], dict[str, np.ndarray]] = {}
    order: list[tuple[str, str]] = []
    for c, name in enumerate(header[1:], start=1):
        m = re.fullmatch(r"\s*([^/]+?)\s*/\s*([^\s/]+)\s*(re|im|coh|real|imag)?\s*", name, re.IGNORECASE)
        if m is None:
            raise FileFormatError(
                f"{path}: line {first}: column {c + 1} {name!r}: expected '<response>/<reference> re|im|coh' "
                f"(for example '1:+X/22:+X re')"
            )
        key = (m.group(1), m.group(2))
        part = (m.group(3) or "re").lower()[:2] if (m.group(3) or "re").lower() != "coh" else "coh"
        if key not in pairs:
            pairs[key] = {}
            order.append(key)
        pairs[key][part] = arr[:, c]
    resp_labels, ref_labels = [], []
    for r, q in order:
        if r not in resp_labels:
            resp_labels.append(r)
        if q not in ref_labels:
            ref_labels.append(q)
    try:
        resp, ref = Dofs.from_labels(resp_labels), Dofs.from_labels(ref_labels)
    except ParameterError as exc:
        raise FileFormatError(f"{path}: line {first}: {exc}") from None
    n_f = arr.shape[0]
    data = np.zeros((len(resp), len(ref), n_f), complex)
    coh = np.zeros((len(resp), len(ref), n_f))
    have = np.zeros((len(resp), len(ref)), bool)
    has_coh = np.zeros((len(resp), len(ref)), bool)
    for (r, q), parts in pairs.items():
        i, j = resp_labels.index(r), ref_labels.index(q)
        data[i, j] = parts.get("re", 0.0) + 1j * parts.get("im", 0.0)
        have[i, j] = "re" in parts or "im" in parts
        if "coh" in parts:
            coh[i, j] = parts["coh"]
            has_coh[i, j] = True
    if not have.all():
        i, j = np.argwhere(~have)[0]
        raise FileFormatError(
            f"{path}: line {first}: no column for the pair {resp_labels[i]}/{ref_labels[j]}; "
            f"expected every response x reference pair"
        )
    return FRFSet(arr[:, 0], data, resp, ref, kind=kind, coherence=coh if has_coh.all() else None,
                  name=meta.get("name", Path(path).name))


def _time_from(path: str, meta: dict, header: list[str], arr: np.ndarray, first: int) -> TimeSet:
    t = arr[:, 0]
    fs = meta.get("sample_rate_hz")
    if fs is not None:
        fs = float(fs)
    elif len(t) > 1:
        dt = np.diff(t)
        if not np.allclose(dt, dt[0], rtol=1e-6):
            raise FileFormatError(f"{path}: line {first}: time column is not evenly sampled ({dt.min():g}..{dt.max():g} s)")
        fs = 1.0 / float(np.mean(dt))
    else:
        raise FileFormatError(f"{path}: line {first}: one sample and no '# sample_rate_hz:' line")
    names = tuple(header[1:])
    units = tuple(u.strip() for u in meta["units"].split(",")) if meta.get("units") else ("",) * len(names)
    if len(units) != len(names):
        raise FileFormatError(f"{path}: '# units:' lists {len(units)} units for {len(names)} channels")
    dofs = None
    if meta.get("dofs"):
        dofs = Dofs.from_labels([s.strip() for s in meta["dofs"].split(",")])
    else:
        try:
            dofs = Dofs.from_labels(names)
        except ParameterError:
            dofs = None
    t0 = float(meta.get("t0_s", t[0] if len(t) else 0.0))
    return TimeSet(arr[:, 1:].T, fs, names, units, dofs=dofs, t0_s=t0, name=Path(path).name)


def _modes_from(path: str, meta: dict, header: list[str], arr: np.ndarray, first: int) -> ModeSet:
    if [h.lower() for h in header[:3]] != ["mode", "frequency_hz", "damping_ratio"]:
        raise FileFormatError(f"{path}: line {first}: modes section must start 'mode,frequency_hz,damping_ratio'")
    cols = header[3:]
    cplx = any(c.endswith(" im") for c in cols)
    if cplx:
        labels = [c[:-3].strip() for c in cols[0::2]]
        shapes = (arr[:, 3::2] + 1j * arr[:, 4::2]).T
    else:
        labels = cols
        shapes = arr[:, 3:].T
    return ModeSet(arr[:, 1], arr[:, 2], shapes, Dofs.from_labels(labels), scaling=meta.get("scaling", "arbitrary"),
                   source=meta.get("source", Path(path).name))


def read_csv(path: str | Path, *, kind: str | None = None) -> FileContents:
    """Read the CSV layout of this module (see the module docstring)."""
    p = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        text = Path(path).read_text(encoding="latin-1")
    except OSError as exc:
        raise EmacorrFileError(f"{p}: cannot read ({exc.strerror or exc})") from exc
    found: dict[str, object] = {}
    for what, meta, header, lines, first in _sections(text, p):
        first_col = header[0].strip().lower()
        if not what:
            what = "frf" if first_col in _FREQ_COLS else "time" if first_col in _TIME_COLS else ""
        if what not in ("frf", "time", "modes", "geometry"):
            raise FileFormatError(
                f"{p}: line {first}: expected a '# emacorr frf|time|modes|geometry' section or a first column "
                f"named frequency_hz or time_s; found {header[0]!r}"
            )
        if what in found:
            raise FileFormatError(f"{p}: line {first}: a second {what} section; expected one of each")
        arr = _numbers(p, header, lines, first)
        if what == "frf":
            found[what] = _frf_from(p, meta, header, arr, first, kind)
        elif what == "time":
            found[what] = _time_from(p, meta, header, arr, first)
        elif what == "modes":
            found[what] = _modes_from(p, meta, header, arr, first)
        else:
            found[what] = Geometry(arr[:, 0].astype(np.int64), arr[:, 1:4])
    if not found:
        raise FileFormatError(f"{p}: expected a header row and data rows, found no table")
    return FileContents(frf=found.get("frf"), time=found.get("time"), modes=found.get("modes"),
                        geometry=found.get("geometry"), sources=(p,))


_CPLX = re.compile(r"^\(?\s*([^,()]+?)\s*\)?$")


def read_complex_text(
    path: str | Path,
    *,
    frequency_hz=None,
    df_hz: float | None = None,
    f0_hz: float = 0.0,
    kind: str | None = None,
    response: str = "1:S",
    reference: str = "0:S",
) -> FileContents:
    """One FRF from a text file with one complex number per line (``(a+bj)``, ``a+bj`` or ``a,b``).

    The file has no frequency axis: pass ``frequency_hz`` (one value per line)
    or ``df_hz`` (axis ``f0_hz + k * df_hz``).  ``kind`` (receptance, mobility, accelerance): the file
    cannot say; without it accelerance is taken, with a warning.  ``response`` and ``reference`` label
    the DOFs.
    """
    p = str(path)
    lines = [ln.strip() for ln in Path(path).read_text(encoding="utf-8", errors="replace").splitlines() if ln.strip()]
    vals = np.empty(len(lines), complex)
    for i, ln in enumerate(lines):
        try:
            if "," in ln:
                a, b = ln.strip("()").split(",")[:2]
                vals[i] = complex(float(a), float(b))
            else:
                vals[i] = complex(ln.replace(" ", "").replace("i", "j"))
        except ValueError:
            raise FileFormatError(f"{p}: line {i + 1}: expected a complex number such as (0.1-0.2j), found {ln[:40]!r}") from None
    if frequency_hz is None and df_hz is None:
        raise ParameterError(
            f"{p}: holds {len(vals)} complex values and no frequency axis; pass frequency_hz= "
            f"({len(vals)} values) or df_hz= (and f0_hz=)"
        )
    if frequency_hz is not None:
        f = np.asarray(frequency_hz, float).reshape(-1)
        if len(f) != len(vals):
            raise ParameterError(f"{p}: frequency_hz has {len(f)} values, the file holds {len(vals)}")
    else:
        if not (df_hz and df_hz > 0):
            raise ParameterError(f"{p}: df_hz: expected > 0, found {df_hz}")
        f = float(f0_hz) + np.arange(len(vals)) * float(df_hz)
    if not np.all(np.isfinite(vals)):
        raise FileFormatError(f"{p}: {int(np.count_nonzero(~np.isfinite(vals)))} NaN/inf values")
    parse_dof(response), parse_dof(reference)
    if kind is None:
        warnings.warn(f"{p}: a plain text file does not say what its values are; taking them as accelerance "
                      f"(pass kind= receptance, mobility or accelerance)", EmacorrWarning, stacklevel=3)
        kind = "accelerance"
    frf = FRFSet(f, vals[None, None, :], Dofs.from_labels([response]), Dofs.from_labels([reference]), kind=kind,
                 name=Path(p).name)
    return FileContents(frf=frf, sources=(p,))
