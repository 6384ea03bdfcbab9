"""What ``emacorr inspect`` says about the files emacorr writes that are not measurement data.

The data files (UFF, CSV sections, HDF5, CalculiX ``.frd``, text) are read by :mod:`emacorr.io`.
The other outputs are recognised here and summarised: the VTK mesh of ``fe housing
--export-vtu`` (points, cells, mode-shape arrays), the CalculiX/Abaqus deck of ``--export-inp``
(nodes, elements, the frequency step), the tables of ``simulate --out`` (``summary.csv``,
``spectra.csv``, ``mesh_orders.csv``), of ``correlate --out`` and the study (``table2.csv``,
``modes.csv``, ``selection.csv``), the simulator's compressed spectra (``spectra.npz``) and the
pictures and reports (PNG, GIF, HTML, Markdown, LaTeX).  Each is described by :func:`describe` as
a dict (``path``, ``kind``, ``data_file`` false, ``what``, counts), and in one readable line.
"""

from __future__ import annotations

import contextlib
import csv
import re
from pathlib import Path

__all__ = ["describe", "is_output_file"]

_PICTURES = {".png": "PNG picture", ".gif": "animated GIF", ".jpg": "JPEG picture", ".svg": "SVG picture",
             ".html": "HTML report", ".htm": "HTML report", ".md": "Markdown table", ".tex": "LaTeX table",
             ".pdf": "PDF document"}

#: header -> (kind, what) of the CSV tables emacorr writes that are not data sections
_TABLES = (
    (("speed_rpm", "mesh_frequency_hz"), "sim-summary",
     "simulation summary: mesh-frequency amplitude, dynamic factor and DTE per speed (emacorr simulate --out)"),
    (("speed_rpm", "sensor", "mesh", "harmonic"), "sim-mesh-orders",
     "simulated casing acceleration at the mesh orders per speed and sensor (emacorr simulate --out)"),
    (("speed_rpm", "sensor", "frequency_hz"), "sim-spectra",
     "simulated casing acceleration spectra per speed and sensor (emacorr simulate --out)"),
    (("sensor", "order", "speed_rpm"), "operating-comparison",
     "measured against predicted order amplitudes per sensor, order and speed (emacorr compare --out)"),
    (("Test mode",), "table2", "Table 2, test against FE natural frequencies and MAC (emacorr correlate --out)"),
)


def is_output_file(path) -> bool:
    """Whether ``path`` is one of emacorr's non-data outputs (recognised by :func:`describe`)."""
    return describe(path) is not None


def describe(path) -> dict | None:
    """A summary of an emacorr output that is not a data file, or None for anything else."""
    p = Path(path)
    if not p.is_file():
        return None
    ext = p.suffix.lower()
    with open(p, "rb") as fh:
        head = fh.read(4096)
    if ext == ".vtu" or (head.lstrip().startswith(b"<?xml") and b"<VTKFile" in head):
        return _vtu(p)
    if ext == ".inp" or head.startswith(b"** emacorr") or head.lstrip().upper().startswith((b"*HEADING", b"*NODE")):
        return _inp(p)
    if ext == ".npz":
        return _npz(p)
    if ext == ".csv":
        return _csv(p, head)
    if ext in _PICTURES:
        return _entry(p, "picture" if ext in (".png", ".gif", ".jpg", ".svg") else "report",
                      f"{_PICTURES[ext]}; a picture or report, not a data file")
    return None


def text_line(d: dict) -> str:
    """One readable line of a :func:`describe` dict."""
    return f"{d['path']}: {d['what']}"


def _entry(p: Path, kind: str, what: str, **counts) -> dict:
    return {"path": str(p), "kind": kind, "data_file": False, "what": what, **counts}


def _vtu(p: Path) -> dict:
    try:
        import pyvista as pv

        grid = pv.read(str(p))
    except Exception as exc:  # noqa: BLE001 - any reader failure: say what the file is not
        return _entry(p, "vtk", f"a VTK file pyvista cannot read ({exc}); not a data file emacorr reads")
    modes = [n for n in grid.point_data.keys() if n.startswith("mode_")]
    freqs = [float(m.group(1)) for n in modes if (m := re.search(r"_([0-9.]+)Hz$", n))]
    fs = ", ".join(f"{f:g}" for f in freqs[:8]) + (" ..." if len(freqs) > 8 else "")
    what = (f"VTK unstructured grid (emacorr fe housing --export-vtu): {grid.n_points} points, {grid.n_cells} cells, "
            f"{len(modes)} mode shapes as point arrays" + (f" ({fs} Hz)" if fs else "")
            + "; for ParaView, not a data file emacorr reads (the modes and nodes are in the --out UFF)")
    return _entry(p, "vtk", what, n_points=int(grid.n_points), n_cells=int(grid.n_cells), n_modes=len(modes),
                  frequency_hz=freqs)


def _inp(p: Path) -> dict:
    n_nodes = n_el = 0
    n_modes = None
    block = None
    with open(p, encoding="latin-1") as fh:
        for line in fh:
            s = line.strip()
            if not s or s.startswith("**"):
                continue
            if s.startswith("*"):
                key = s.split(",")[0].upper()
                block = key if key in ("*NODE", "*ELEMENT", "*FREQUENCY") else None
                continue
            if block == "*NODE":
                n_nodes += 1
            elif block == "*ELEMENT":
                n_el += 1
            elif block == "*FREQUENCY" and n_modes is None:
                with contextlib.suppress(ValueError):
                    n_modes = int(s.split(",")[0])
                block = None
    step = f", a *FREQUENCY step for {n_modes} modes" if n_modes else ""
    what = (f"CalculiX/Abaqus input deck (emacorr fe housing --export-inp): {n_nodes} nodes, {n_el} elements{step}; "
            f"an input for ccx, not a data file: run 'ccx' and inspect its .frd results")
    return _entry(p, "inp", what, n_nodes=n_nodes, n_elements=n_el, n_modes=n_modes)


def _npz(p: Path) -> dict | None:
    import numpy as np

    try:
        with np.load(p, allow_pickle=False) as z:
            names = list(z.files)
            shapes = {k: list(z[k].shape) for k in names}
    except Exception:  # noqa: BLE001 - not an npz emacorr wrote
        return None
    if {"speeds_rpm", "df_hz", "amplitude_db"} <= set(names):
        n_rpm, n_sensors, n_lines = shapes["amplitude_db"]
        what = (f"compressed simulated spectra (emacorr simulate --out): {n_rpm} speeds x {n_sensors} sensors x "
                f"{n_lines} lines at most, levels in dB re 1 µm/s^2 0-pk (float16); read it with "
                f"emacorr.cli._sim_outputs.load_spectra; a result file, not a data file")
        return _entry(p, "sim-spectra-npz", what, arrays=shapes)
    return _entry(p, "npz", f"numpy arrays {', '.join(names[:8])}; a cache or result file, not a data file "
                  f"emacorr reads", arrays=shapes)


def _csv(p: Path, head: bytes) -> dict | None:
    text = head.decode("utf-8", errors="replace")
    rows = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    if not rows:
        return None
    header = next(csv.reader([rows[0]]))
    for cols, kind, what in _TABLES:
        if tuple(header[:len(cols)]) == cols:
            with open(p, encoding="utf-8", errors="replace") as fh:
                n = sum(1 for ln in fh if ln.strip() and not ln.startswith("#")) - 1
            return _entry(p, kind, f"{what}: {n} rows, columns {', '.join(header[:8])}"
                          + (" ..." if len(header) > 8 else "") + "; a result table, not a data file",
                          n_rows=n, columns=header)
    return None
