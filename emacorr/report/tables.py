"""Table 2 (and any small results table) as CSV, Markdown, LaTeX and HTML.

Markdown and LaTeX are generated here, without pandas' optional ``tabulate``
and ``jinja2`` dependencies; HTML uses ``DataFrame.to_html`` (no jinja2
needed).  Every writer goes through :mod:`emacorr._atomic`.

Number formats: frequencies with one decimal when any is fractional, else as
integers; the difference with one decimal; MAC with three decimals.
"""

from __future__ import annotations

import html as _html
from pathlib import Path

import numpy as np
import pandas as pd

from .._atomic import atomic_write_text
from ..errors import ParameterError

__all__ = ["TABLE_FORMATS", "format_table", "to_csv", "to_html", "to_latex", "to_markdown", "write_tables"]

TABLE_FORMATS = ("csv", "md", "tex", "html")


def _fmt_column(name: str, col: pd.Series) -> list[str]:
    na = col.isna().to_numpy()
    if col.dtype.kind in "iub":
        return ["" if m else str(int(x)) for x, m in zip(col.to_numpy(dtype=object), na)]
    vals = col.to_numpy()
    if col.dtype.kind == "f":
        lname = name.lower()
        if "mac" in lname:
            digits = 3
        elif "%" in lname or "diff" in lname:
            digits = 1
        elif np.all(np.isfinite(vals)) and np.allclose(vals, np.round(vals)):
            digits = 0
        else:
            digits = 1
        return ["" if not np.isfinite(x) else f"{x:.{digits}f}" for x in vals]
    return [str(x) for x in vals]


def format_table(df: pd.DataFrame) -> tuple[list[str], list[list[str]]]:
    """Header and string cells, formatted once for every text format."""
    if not isinstance(df, pd.DataFrame):
        raise ParameterError(f"format_table: expected a pandas DataFrame, found {type(df).__name__}")
    header = [str(c) for c in df.columns]
    cols = [_fmt_column(str(c), df[c]) for c in df.columns]
    rows = [list(r) for r in zip(*cols)] if cols else []
    return header, rows


def to_markdown(df: pd.DataFrame) -> str:
    """A GitHub-flavoured Markdown table (numbers right-aligned)."""
    header, rows = format_table(df)
    num = [df[c].dtype.kind in "iuf" for c in df.columns]
    lines = ["| " + " | ".join(h.replace("|", "\\|") for h in header) + " |"]
    lines.append("|" + "|".join("---:" if n else ":---" for n in num) + "|")
    lines += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


_TEX_ESCAPES = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
                "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}


def _tex(s: str) -> str:
    return "".join(_TEX_ESCAPES.get(ch, ch) for ch in s)


def to_latex(df: pd.DataFrame, *, caption: str | None = None, label: str | None = None) -> str:
    """A booktabs ``tabular`` (wrapped in ``table`` when a caption or label is given)."""
    header, rows = format_table(df)
    num = [df[c].dtype.kind in "iuf" for c in df.columns]
    spec = "".join("r" if n else "l" for n in num)
    body = [rf"\begin{{tabular}}{{{spec}}}", r"\toprule", " & ".join(_tex(h) for h in header) + r" \\", r"\midrule"]
    body += [" & ".join(_tex(c) for c in r) + r" \\" for r in rows]
    body += [r"\bottomrule", r"\end{tabular}"]
    if caption or label:
        wrap = [r"\begin{table}", r"\centering"]
        if caption:
            wrap.append(rf"\caption{{{_tex(caption)}}}")
        if label:
            wrap.append(rf"\label{{{label}}}")
        body = wrap + body + [r"\end{table}"]
    return "\n".join(body) + "\n"


def to_html(df: pd.DataFrame, *, title: str | None = None) -> str:
    """An HTML table (``DataFrame.to_html`` on the formatted cells), optionally a full page."""
    header, rows = format_table(df)
    table = pd.DataFrame(rows, columns=header).to_html(index=False, border=1, classes="emacorr-table")
    if title is None:
        return table + "\n"
    t = _html.escape(title)
    return (
        f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{t}</title></head>\n"
        f"<body>\n<h1>{t}</h1>\n{table}\n</body></html>\n"
    )


def to_csv(df: pd.DataFrame) -> str:
    """CSV with the full-precision numbers (machine-readable; no rounding)."""
    return df.to_csv(index=False, lineterminator="\n")


def write_tables(df: pd.DataFrame, out_dir: str | Path, stem: str = "table2", *, title: str | None = None,
                 formats=TABLE_FORMATS) -> dict[str, Path]:
    """Write ``<stem>.csv/.md/.tex/.html`` into ``out_dir`` (created when missing; each file atomically);
    returns format -> path."""
    out = Path(out_dir)
    makers = {
        "csv": lambda: to_csv(df),
        "md": lambda: to_markdown(df),
        "tex": lambda: to_latex(df, caption=title),
        "html": lambda: to_html(df, title=title),
    }
    bad = [f for f in formats if f not in makers]
    if bad:
        raise ParameterError(f"write_tables: unknown format(s) {bad}; expected some of {TABLE_FORMATS}")
    if out.exists() and not out.is_dir():
        raise ParameterError(f"write_tables: out_dir {out} is a file; expected a folder")
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    for fmt in formats:
        p = out / f"{stem}.{fmt}"
        atomic_write_text(p, makers[fmt]())
        paths[fmt] = p
    return paths
