"""Splitting a universal file into its records, and the repairs pyuff needs (private).

pyuff 2.5.8 is the parser of record for the ASCII datasets; this module cuts the file into
records itself and fixes the input before handing it over:

* **Record boundaries.**  pyuff finds records by searching the whole file for ``"    -1"`` +
  newline, which breaks on binary 58b payloads that contain those bytes and on exports with an
  extra CR/LF between the payload and the closing ``-1`` (pyuff issue #61).  Here an ASCII record
  ends at the next line that is exactly ``    -1``; a binary 58b record's payload is cut by its
  size (below), then any CR/LF/blanks before the closing ``-1`` are skipped.  Between two records
  only blank lines may stand: anything else is an error, never a record silently passed over.  A
  ``-1`` line followed at once by another (an empty record: pyuff's ``write_sets(mode=
  'overwrite')`` leaves one where it truncated the first binary record) is reported in a warning.
* **Binary 58b payloads.**  The size and layout follow from the record's own description:
  record 7 (ordinate data type, number of points, abscissa spacing) and the record-12 case table
  of the dataset definition, in the byte order of the 58b line.  For uneven double-precision data
  (cases 6 and 8) the definition's FORTRAN writes the abscissa as REAL (4 bytes) beside the
  DOUBLE PRECISION ordinate; pyuff, UFFFiles.jl and emacorr write the abscissa as a double.  Of
  these layouts, the one followed by the closing ``-1`` is read.  The byte-count field of the 58b
  line is checked against it: pyuff 2.5 writes half the payload there for complex and uneven
  data; such a disagreement is repaired with a warning naming the record and both sizes, and a
  payload that no layout of the description explains is an error.  No array is made before the
  size is known to fit in the file.
* **Text encoding.**  pyuff decodes with UTF-8 and replaces invalid bytes with U+FFFD (issue #17):
  Latin-1 headers ("m/s\u00b2" written as byte 0xB2) lose their characters.  Here a record that is
  not valid UTF-8 is decoded as Latin-1.
* **Fortran D exponents** (``1.0D+00``, issue #64) are rewritten to ``E`` on numeric lines before
  pyuff sees them (pyuff handles them only in 2411/164/2420).
"""

from __future__ import annotations

import itertools
import re
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import EmacorrWarning, UFFFormatError

__all__ = ["Block", "Layout58b", "fix_text", "layouts58b", "split_blocks"]

_LINE_END = re.compile(rb"\r\n|\n|\r")
_D_NUMBER = re.compile(r"(\d*\.\d*)[dD]([+-]?\d)")
_BLANK = b" \t\r\n"
_NONBLANK = re.compile(rb"[^ \t\r\n]")
_PADDING = re.compile(rb"[ \t\r\n\x00\x1a]*")


@dataclass(frozen=True)
class Layout58b:
    """How the points of a binary 58b record are stored: ``npts`` points, each the abscissa (when
    uneven: ``x_bytes`` 4 or 8) then the ordinate (``y_bytes`` 4 or 8; real, or real and imaginary)."""

    npts: int
    complex: bool
    x_bytes: int  # 0 when the abscissa is even (not stored)
    y_bytes: int
    order: str  # "<" little endian, ">" big endian

    @property
    def point_bytes(self) -> int:
        return self.x_bytes + (2 if self.complex else 1) * self.y_bytes

    @property
    def nbytes(self) -> int:
        return self.npts * self.point_bytes

    def describe(self) -> str:
        prec = {4: "single", 8: "double"}
        y = f"{'complex' if self.complex else 'real'} {prec[self.y_bytes]} ordinate"
        if not self.x_bytes:
            return f"{self.npts} points of {y}"
        return f"{self.npts} points of {prec[self.x_bytes]} abscissa + {y}"

    def decode(self, payload) -> tuple[np.ndarray | None, np.ndarray]:
        """(abscissa or None, ordinate) as float64 / complex128 arrays."""
        w = self.y_bytes
        if self.x_bytes in (0, w):  # one value width: a flat view, no record dtype
            per = self.point_bytes // w
            flat = np.frombuffer(payload, dtype=f"{self.order}f{w}", count=self.npts * per).reshape(self.npts, per)
            x = flat[:, 0].astype(np.float64) if self.x_bytes else None
            k = 1 if self.x_bytes else 0
            if not self.complex:
                return x, flat[:, k].astype(np.float64)
            if per == 2 and w == 8 and flat.dtype.isnative:
                return x, flat.view(np.complex128).reshape(-1)
            return x, _complex(flat[:, k], flat[:, k + 1])
        fields = [("x", f"{self.order}f{self.x_bytes}")] if self.x_bytes else []
        fields.append(("re", f"{self.order}f{self.y_bytes}"))
        if self.complex:
            fields.append(("im", f"{self.order}f{self.y_bytes}"))
        rec = np.frombuffer(payload, dtype=np.dtype(fields), count=self.npts)
        x = rec["x"].astype(np.float64) if self.x_bytes else None
        y = rec["re"].astype(np.float64)
        if self.complex:
            y = _complex(y, rec["im"])
        return x, y


@dataclass(frozen=True)
class Block:
    """One record: its index in the file, dataset type, binary flag and raw bytes.

    For a binary 58b record ``header`` holds the 13 ASCII lines (including the opening ``-1``
    line), ``payload`` the binary data and ``layout`` how to decode it; for ASCII records
    ``header`` holds the whole record text and ``payload`` is empty.
    """

    index: int
    type: int
    binary: bool
    header: bytes
    payload: bytes | memoryview = b""
    offset: int = 0
    layout: Layout58b | None = None


def _find_delim(data: bytes, pos: int) -> tuple[int, int] | None:
    """(start, end) of the next line that is exactly '    -1' (trailing blanks allowed) at or after pos."""
    n = len(data)
    while True:
        i = data.find(b"    -1", pos)
        if i < 0:
            return None
        j = i + 6
        if i == 0 or data[i - 1] in (10, 13):
            while j < n and data[j] in (32, 9):
                j += 1
            if j == n or data[j] in (10, 13):
                return i, j
        pos = i + 1


def _line_ends(data: bytes, start: int, n: int) -> int:
    """Position just after the n-th line terminator at or after ``start``."""
    pos = start
    for _ in range(n):
        m = _LINE_END.search(data, pos)
        if m is None:
            return -1
        pos = m.end()
    return pos


def _line_at(data: bytes, pos: int) -> bytes:
    m = _LINE_END.search(data, pos)
    return data[pos : m.start() if m else len(data)]


def _is_delim_line(line: bytes) -> bool:
    return line.strip(b" \t") == b"-1"


def _fields(line: str, cuts: tuple[int, ...]) -> list[str] | None:
    """Integer fields by fixed columns (FORTRAN I fields), or None when a column is not an integer."""
    out = [line[a:b].strip() for a, b in itertools.pairwise(cuts)]
    if all(f.lstrip("+-").isdigit() for f in out):
        return out
    return None


def record7(line: str) -> tuple[int, int, int]:
    """(ordinate data type, number of points, abscissa spacing) of a 58 record 7 (3I10 first; blank-separated
    when the columns are off)."""
    p7 = _fields(line, (0, 10, 20, 30)) or line.split()
    return int(p7[0]), int(p7[1]), int(p7[2])


def layouts58b(record1: str, record7: str) -> tuple[list[Layout58b], int | None, str]:
    """The layouts a 58b record's description allows, the byte-count field, and the byte order.

    ``record1`` is the ``58b`` line: ``Format(I6,1A1,I6,I6,I12,I12,I6,I6,I12,I12)``: 58, 'b', byte
    ordering (1 little, 2 big endian), floating-point format (2 IEEE 754), number of ASCII lines
    (11), number of bytes.  ``record7``: ordinate data type (2 real single, 4 real double, 5 complex
    single, 6 complex double), number of points, abscissa spacing (0 uneven, 1 even).  Raises
    ValueError naming the field that is out of range.
    """
    f1 = _fields(record1, (7, 13, 19, 31, 43)) or record1[7:].split()
    if len(f1) < 2:
        raise ValueError(f"the 58b line must give byte ordering and floating-point format; found {record1.strip()!r}")
    bo, fp = int(f1[0]), int(f1[1])
    if bo not in (1, 2):
        raise ValueError(f"byte ordering {bo} in the 58b line (expected 1 little endian or 2 big endian)")
    if fp not in (0, 2):
        raise ValueError(f"floating-point format {fp} in the 58b line (only 2, IEEE 754, is read; 1 DEC VMS and "
                         f"3 IBM 370 are not)")
    declared = int(f1[3]) if len(f1) >= 4 else None
    p7 = _fields(record7, (0, 10, 20, 30)) or record7.split()
    if len(p7) < 3:
        raise ValueError(f"record 7 must give ordinate data type, number of points, abscissa spacing; found "
                         f"{record7.strip()!r}")
    odt, npts, spacing = int(p7[0]), int(p7[1]), int(p7[2])
    if odt not in (2, 4, 5, 6):
        raise ValueError(f"ordinate data type {odt} in record 7 (expected 2, 4, 5 or 6)")
    if spacing not in (0, 1):
        raise ValueError(f"abscissa spacing {spacing} in record 7 (expected 0 uneven or 1 even)")
    if npts <= 0:
        raise ValueError(f"number of points {npts} in record 7 (expected a positive count)")
    order = "<" if bo == 1 else ">"
    cplx = odt in (5, 6)
    width = 4 if odt in (2, 5) else 8
    if spacing == 1:
        return [Layout58b(npts, cplx, 0, width, order)], declared, order
    if width == 4:
        return [Layout58b(npts, cplx, 4, 4, order)], declared, order
    # uneven double precision (cases 6 and 8): the definition's REAL abscissa, or a double one
    return [Layout58b(npts, cplx, 4, 8, order), Layout58b(npts, cplx, 8, 8, order)], declared, order


def _closes_at(data: bytes, pos: int) -> int:
    """Position of the closing '    -1' when it follows ``pos`` after blanks/CR/LF only, else -1."""
    n = len(data)
    k = pos
    while k < n and data[k] in _BLANK and data[k : k + 6] != b"    -1":
        k += 1
    if data[k : k + 6] != b"    -1":
        return -1
    j = k + 6
    while j < n and data[j] in (32, 9):
        j += 1
    return k if (j == n or data[j] in (10, 13)) else -1


def _next_delim_after(data: bytes, pos: int) -> int:
    """Offset (from pos) of the next '    -1' that ends a line, directly after binary bytes or at a line start."""
    n = len(data)
    i = pos
    while True:
        i = data.find(b"    -1", i)
        if i < 0:
            return -1
        j = i + 6
        while j < n and data[j] in (32, 9):
            j += 1
        if j == n or data[j] in (10, 13):
            return i - pos
        i += 1


def _cut58b(data: bytes, path: str, index: int, start: int, repaired: list) -> tuple[Block, int]:
    """One binary 58b record starting at ``start``: the block and the position after its closing '-1'."""
    n = len(data)
    hdr_end = _line_ends(data, start, 13)
    if hdr_end < 0:
        raise UFFFormatError(f"{path}: record {index} (dataset 58b): header shorter than 13 lines")
    header = data[start:hdr_end]
    lines = header.decode("latin-1").splitlines()
    try:
        cands, declared, _order = layouts58b(lines[1], lines[8])
    except (ValueError, IndexError) as exc:
        raise UFFFormatError(f"{path}: record {index} (dataset 58b): {exc}") from None
    avail = n - hdr_end
    fits = [(L, k) for L in cands if L.nbytes <= avail and (k := _closes_at(data, hdr_end + L.nbytes)) >= 0]
    if len(fits) > 1:
        fits = [f for f in fits if f[0].nbytes == declared] or fits
    if len(fits) != 1:
        main = cands[0]
        sizes = " or ".join(f"{L.nbytes} ({L.describe()})" for L in cands)
        alt = "".join(f" or after {L.nbytes} ({L.describe()})" for L in cands[1:])
        if len(fits) > 1:
            raise UFFFormatError(f"{path}: record {index} (dataset 58b): the payload fits more than one layout "
                                 f"({sizes}) and the byte count {declared} picks none")
        if all(L.nbytes > avail for L in cands):
            if len(cands) == 1 and not main.x_bytes:
                what = f"{main.npts * (2 if main.complex else 1)} values of {main.y_bytes} bytes"
            else:
                what = main.describe()
            raise UFFFormatError(f"{path}: record {index} (dataset 58b): expected {main.nbytes} bytes of binary data "
                                 f"({what}), found {avail} before the end of the file")
        gap = _next_delim_after(data, hdr_end)
        found = data[hdr_end + main.nbytes : hdr_end + main.nbytes + 12] if main.nbytes <= avail else b""
        raise UFFFormatError(
            f"{path}: record {index} (dataset 58b): expected the closing '    -1' after {main.nbytes} bytes of binary "
            f"data ({main.describe()}){alt}, found {found!r}; the byte count of the 58b line says {declared}"
            + (f", the next '-1' line is {gap} bytes after the header" if gap >= 0 else ", and no '-1' line follows")
        )
    lay, k = fits[0]
    if declared is not None and declared != lay.nbytes:
        repaired.append((index, declared, lay))
    payload = memoryview(data)[hdr_end : hdr_end + lay.nbytes]  # a view: no copy of large payloads
    return Block(index, 58, True, header, payload, start, lay), k + 6


def _resync(data: bytes, pos: int) -> int:
    """Start of the next '-1' line that opens a record (one followed by a dataset number) at or after pos."""
    n = len(data)
    while True:
        m = _find_delim(data, pos)
        if m is None:
            return n
        after = _line_ends(data, m[0], 1)
        if after < 0 or after >= n:
            return n
        nxt = _line_at(data, after)
        if not _is_delim_line(nxt) and nxt[:6].strip().lstrip(b"-").isdigit():
            return m[0]
        pos = m[1]


def split_blocks(data: bytes, path: str, *, lenient: bool = False, unread: list | None = None,
                 stacklevel: int = 3) -> list[Block]:
    """Cut a universal file's bytes into records.

    With ``lenient`` a record whose bounds cannot be found is not an error: its message goes to
    ``unread`` and the scan resumes at the next '-1' line.
    """
    blocks: list[Block] = []
    repaired: list = []
    pos = 0
    n = len(data)
    while True:
        while pos < n:  # blank lines between records
            if data[pos] in (10, 13):
                pos += 1
                continue
            rest = _line_at(data, pos)
            if rest.strip(b" \t"):
                break
            pos += len(rest)
        if pos >= n:
            break
        start = pos
        line = _line_at(data, start)
        try:
            if not _is_delim_line(line):
                if _PADDING.fullmatch(data, start):
                    break  # NUL / Ctrl-Z padding at the end of the file (DOS tools): no record
                raise UFFFormatError(
                    f"{path}: byte {start}: expected a '    -1' line opening record {len(blocks)}, found "
                    f"{line[:40]!r}" + (f" after record {len(blocks) - 1} (dataset {blocks[-1].type}{'b' if blocks[-1].binary else ''})"
                       if blocks else "")
                )
            after = _line_ends(data, start, 1)
            if after < 0 or after >= n or _NONBLANK.search(data, after) is None:
                break  # a lone '-1' at the end of the file: nothing follows
            type_line = _line_at(data, after)
            if _is_delim_line(type_line):
                warnings.warn(
                    f"{path}: byte {start}: a '-1' line followed by another '-1' line (an empty record; pyuff's "
                    f"write_sets(mode='overwrite') of binary 58 leaves one where it lost the file's first record); "
                    f"reading on from byte {after}",
                    EmacorrWarning,
                    stacklevel=stacklevel,
                )
                pos = after
                continue
            head = type_line[:6].strip()
            try:
                dtype = int(head)
            except ValueError:
                raise UFFFormatError(
                    f"{path}: record {len(blocks)} at byte {start}: expected a dataset type number after "
                    f"the '-1' delimiter, found {type_line[:20]!r}"
                ) from None
            binary = len(type_line) > 6 and type_line[6:7].lower() == b"b"
            if binary and dtype == 58:
                blk, pos = _cut58b(data, path, len(blocks), start, repaired)
                blocks.append(blk)
                continue
            m_end = _find_delim(data, after)
            if m_end is None:
                raise UFFFormatError(
                    f"{path}: record {len(blocks)} (dataset {dtype}): expected a closing '    -1' line, "
                    f"found the end of the file"
                )
            blocks.append(Block(len(blocks), dtype, binary, data[start : m_end[0]], b"", start))
            pos = m_end[1]
        except UFFFormatError as exc:
            if not lenient or unread is None:
                raise
            unread.append(str(exc))
            warnings.warn(f"{exc} (not read: lenient reading)", EmacorrWarning, stacklevel=stacklevel)
            pos = _resync(data, _line_ends(data, start, 1) if _line_ends(data, start, 1) > 0 else n)
    _warn_repaired(path, repaired, stacklevel)
    return blocks


def _warn_repaired(path: str, repaired: list, stacklevel: int) -> None:
    """One warning per distinct (byte count, size) disagreement, naming the records."""
    groups: dict[tuple[int, int, str], list[int]] = {}
    for index, declared, lay in repaired:
        groups.setdefault((declared, lay.nbytes, lay.describe()), []).append(index)
    for (declared, size, what), idx in groups.items():
        recs = ", ".join(str(i) for i in idx[:8]) + (f" ... ({len(idx)} records)" if len(idx) > 8 else "")
        warnings.warn(
            f"{path}: record{'s' if len(idx) > 1 else ''} {recs} (dataset 58b): the byte count of the 58b line says "
            f"{declared} bytes, the record's description says {size} ({what}) and the closing '-1' follows after "
            f"{size}; read {size} (pyuff 2.5 writes half the size for complex and uneven data)",
            EmacorrWarning,
            stacklevel=stacklevel,
        )


def fix_text(raw: bytes, *, fix_d: bool = True) -> tuple[str, bool]:
    """Decode a record (UTF-8, else Latin-1) and rewrite Fortran D exponents.

    A D exponent is rewritten only in a number with a decimal point
    (``1.5D+02``, ``-.25d-3``), so text such as "2D-3" in an ID line stays.
    Returns the text and whether it was Latin-1.
    """
    try:
        text = raw.decode("utf-8")
        latin = False
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
        latin = True
    if fix_d and ("D" in text or "d" in text):
        text = _D_NUMBER.sub(r"\1E\2", text)
    return text, latin


def _complex(re, im) -> np.ndarray:
    """complex128 from real and imaginary parts without arithmetic (``re + 1j * im`` turns an
    infinite part of a damaged record into NaN with a RuntimeWarning; the finiteness check names it)."""
    out = np.empty(len(re), np.complex128)
    out.real = re
    out.imag = im
    return out
