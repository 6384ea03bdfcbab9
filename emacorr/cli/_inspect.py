"""``emacorr inspect PATH... [--json]``: what measurement, geometry and mode files hold.

Several paths are merged (a data file with its geometry file).  ``--json``
prints ONE object on stdout::

    {"frf": {"count", "n_lines", "f_min_hz", "f_max_hz", "kind", "responses", "references"},
     "geometry": {"n_nodes", "n_trace_lines", "n_coordinate_systems"},
     "modes": {"count", "frequency_hz"},
     "time": {"n_channels", "n_samples", "sample_rate_hz"},
     "outputs": [{"path", "kind", "data_file": false, "what", ...}, ...]}

with null for what is absent.  emacorr's own outputs that are not data files (the ``.vtu`` and
``.inp`` exports, the ``summary.csv``/``spectra.csv``/``table2.csv`` tables, ``spectra.npz``,
pictures and reports) are recognised and described in ``"outputs"`` (a key present only then; see
:mod:`emacorr.cli._inspect_outputs`); the data files among the paths are read as usual.  Without ``--json`` a readable summary goes to stdout, followed for
universal files by every record (index, dataset, byte offset and what it holds).
"""

from __future__ import annotations

import logging
import sys
import warnings

__all__ = ["add_parser", "run", "summary"]

log = logging.getLogger("emacorr")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "inspect",
        help="summarise what files hold (FRFs, geometry, modes, time data)",
        description="Summarise universal files (UFF/UNV 58/58b, 55, 2414, 15, 2411, 18, 82 ...), CSV and HDF5 "
        "files. Several paths are merged, as a data file and its geometry file.",
    )
    p.add_argument("paths", nargs="+", metavar="PATH", help="files to read")
    p.add_argument("--json", action="store_true", help="print ONE JSON object on stdout and nothing else")
    from ._common import add_text_options

    add_text_options(p)
    p.set_defaults(func=run)


def summary(contents) -> dict:
    """The JSON summary of a :class:`~emacorr.contents.FileContents`."""
    out: dict = {"frf": None, "geometry": None, "modes": None, "time": None}
    f = contents.frf
    if f is not None:
        out["frf"] = {
            "count": int(f.shape[0] * f.shape[1]),
            "n_lines": int(f.n_lines),
            "f_min_hz": float(f.frequency_hz[0]),
            "f_max_hz": float(f.frequency_hz[-1]),
            "kind": f.kind,
            "responses": f.responses.labels(),
            "references": f.references.labels(),
        }
    g = contents.geometry
    if g is not None:
        out["geometry"] = {
            "n_nodes": int(g.n_nodes),
            "n_trace_lines": len(g.trace_lines),
            "n_coordinate_systems": len(g.coordinate_systems),
        }
    m = contents.modes
    if m is not None:
        out["modes"] = {"count": int(m.n_modes), "frequency_hz": [float(x) for x in m.frequency_hz]}
    t = contents.time
    if t is not None:
        out["time"] = {"n_channels": int(t.n_channels), "n_samples": int(t.n_samples),
                       "sample_rate_hz": float(t.sample_rate_hz)}
    return out


def _text(contents, s: dict) -> str:
    lines = [f"files: {', '.join(contents.sources)}"]
    f = s["frf"]
    if f:
        lines.append(
            f"FRFs: {f['count']} ({len(f['responses'])} responses x {len(f['references'])} references), {f['kind']}, "
            f"{f['n_lines']} lines {f['f_min_hz']:g}-{f['f_max_hz']:g} Hz"
            + (", with coherence" if contents.frf.coherence is not None else "")
        )
        lines.append(f"  responses:  {_short(f['responses'])}")
        lines.append(f"  references: {_short(f['references'])}")
    else:
        lines.append("FRFs: none")
    g = s["geometry"]
    if g:
        n_el = sum(len(b) for b in contents.geometry.elements)
        lines.append(f"geometry: {g['n_nodes']} nodes, {g['n_coordinate_systems']} coordinate systems, "
                     f"{g['n_trace_lines']} trace lines, {n_el} elements")
    else:
        lines.append("geometry: none")
    m = s["modes"]
    if m:
        fs = ", ".join(f"{x:.4g}" for x in m["frequency_hz"][:12]) + (" ..." if m["count"] > 12 else "")
        kind = "complex" if contents.modes.is_complex else "real"
        lines.append(f"modes: {m['count']} {kind} on {len(contents.modes.dofs)} DOFs: {fs} Hz")
    else:
        lines.append("modes: none")
    t = s["time"]
    if t:
        ch = ", ".join(f"{c} [{u}]" if u else c for c, u in zip(contents.time.channels, contents.time.units))
        lines.append(f"time: {t['n_channels']} channels x {t['n_samples']} samples at {t['sample_rate_hz']:g} Hz ({ch})")
    else:
        lines.append("time: none")
    sp = contents.spectra
    if sp is not None:
        lines.append(f"spectra: {sp.data.shape[0]} {sp.kind} on {sp.n_lines} lines "
                     f"{sp.frequency_hz[0]:g}-{sp.frequency_hz[-1]:g} Hz" + (f" [{sp.unit}]" if sp.unit else ""))
    if contents.skipped:
        lines.append("skipped records: " + ", ".join(f"#{i} (dataset {t})" for i, t in contents.skipped))
    return "\n".join(lines)


def _record_lines(paths) -> list[str]:
    """Every record of each universal file, one line each (index, dataset, byte offset, what it holds)."""
    from ..io import sniff_format
    from ..io.uff import list_records

    out = []
    for p in paths:
        if sniff_format(p) != "uff":
            continue
        with warnings.catch_warnings():  # the read has shown them already
            warnings.simplefilter("ignore")
            recs = list_records(p)
        out.append(f"records of {p}: {len(recs)}")
        out += [f"  #{r['index']:<4d} {r['dataset']:>6s}  byte {r['offset']:<10d} {r['what']}" for r in recs]
    return out


def _short(labels: list[str], n: int = 10) -> str:
    return ", ".join(labels[:n]) + (f" ... ({len(labels)} in all)" if len(labels) > n else "")


def run(args) -> int:
    from ..io import read_many
    from ._common import emit_json, text_read_options
    from ._inspect_outputs import describe, text_line

    outputs = [d for d in (describe(p) for p in args.paths) if d is not None]
    taken = {d["path"] for d in outputs}
    data = [p for p in args.paths if str(p) not in taken]
    opts = text_read_options(data, args)
    log.info("reading %d file(s)", len(args.paths))
    if data:
        contents = read_many(data, **opts)
        s = summary(contents)
    else:
        contents, s = None, {"frf": None, "geometry": None, "modes": None, "time": None}
    if outputs:
        s["outputs"] = outputs
    if args.json:
        emit_json(s)
    else:
        lines = [_text(contents, s), *_record_lines(data)] if contents is not None else []
        if outputs:
            lines.append("not data files (emacorr outputs):" if contents is not None else "emacorr outputs, not data files:")
            lines += [f"  {text_line(d)}" for d in outputs]
        sys.stdout.write("\n".join(lines) + "\n")
    return 0
