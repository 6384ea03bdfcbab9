"""Stage ``fe``: the FE modes and nodes, solved ONCE for the whole study (``emacorr fe housing``).

``source = "housing"``: the parametric housing (:func:`emacorr.fe.build_housing`, bundled
NASA-rig TOML or ``housing``) solved in ``band_hz`` (:func:`emacorr.fe.solve_band`); the FE
elements are kept, so the correlation interpolates test points on the FE surface.  Any other
``source`` is a file of FE modes and nodes that :func:`emacorr.read` reads (UFF 55/2414 with
15/2411 nodes, Nastran OP2 where pyNastran is installed ...).
Entry: ``fe.npz`` (modes + geometry), ``fe_mesh.png``.
"""

from __future__ import annotations

from pathlib import Path

from ..schema import Option, StudyError
from ..stage import Stage
from ._common import figures_of, study_error

FE = (
    Option("source", "str", "housing", "", "\"housing\" (the parametric housing model) or a file of FE modes "
           "and nodes (UFF 55/2414 + 15/2411, OP2 ...)"),
    Option("housing", "path", None, "", "housing TOML (default: the bundled NASA-rig housing); source = \"housing\""),
    Option("element_size_m", "float", None, "m", "override the housing's [mesh] element_size_m", lo=0.0, lo_open=True),
    Option("band_hz", "band", [0.0, 3000.0], "Hz", "FE modes kept: all in [low, high]"),
)


def _file(study) -> Path | None:
    src = study.options["fe"]["source"]
    if src == "housing":
        return None
    p = Path(src).expanduser()
    return (p if p.is_absolute() else study.folder.resolve() / p).resolve()


def _config(study):
    from ...fe import load_config

    o = study.options["fe"]
    over = {} if o["element_size_m"] is None else {"element_size_m": float(o["element_size_m"])}
    where = study.where("fe", "element_size_m" if o["element_size_m"] is not None or not o["housing"] else "housing")
    with study_error(where):
        return load_config(o["housing"], **over)


def housing_config(study):
    """The study's housing configuration (None when the FE modes come from a file)."""
    return None if _file(study) is not None else _config(study)


def check(study) -> None:
    o = study.options["fe"]
    lo, hi = o["band_hz"]
    study.probe["fe_band_hz"] = (lo, hi)
    f = _file(study)
    if f is None:
        _config(study)
        return
    where = study.where("fe", "source")
    for k in ("housing", "element_size_m"):
        if o[k] is not None:
            raise StudyError(f"{study.where('fe', k)}: applies only with fe.source = \"housing\", found source "
                             f"{o['source']!r}")
    if not f.is_file():
        raise StudyError(f"{where}: expected \"housing\" or an FE mode file; file {f} not found")
    from ...io import read

    with study_error(where):
        c = read(f)
    if c.modes is None:
        raise StudyError(f"{where}: {f} holds no mode shapes (expected UFF 55/2414 or OP2 eigenvectors)")
    if c.geometry is None or c.geometry.n_nodes == 0:
        raise StudyError(f"{where}: {f} holds no nodes (expected UFF 15/2411 or OP2 GRID records with the modes)")
    if len(c.modes.band(lo, hi)) == 0:
        raise StudyError(f"{study.where('fe', 'band_hz')}: no FE mode of {f} in [{lo:g}, {hi:g}] Hz "
                         f"(the file has {c.modes.frequency_hz.min():g}-{c.modes.frequency_hz.max():g} Hz)")


def run(ctx) -> dict:
    from ..store import pack_geometry, pack_modes, save_arrays

    study = ctx.study
    lo, hi = ctx.options("fe")["band_hz"]
    f = _file(study)
    if f is None:
        from ...cli._fe import fe_summary
        from ...fe import build_housing, solve_band

        with study_error(study.where("fe", "housing")):
            model = build_housing(_config(study))
            modes = solve_band(model, lo, hi)
        geometry = model.geometry
        summary = {"source": "housing", **fe_summary(model, modes, lo, hi)}
    else:
        from ...io import read

        c = read(f)
        modes, geometry = c.modes.band(lo, hi), c.geometry
        summary = {"source": str(f), "n_nodes": int(geometry.n_nodes), "n_dof": len(modes.dofs),
                   "n_elements": int(sum(len(b) for b in geometry.elements)),
                   "modes": [{"frequency_hz": float(x)} for x in modes.frequency_hz]}
    save_arrays(ctx.out / "fe.npz", {**pack_modes(modes), **pack_geometry(geometry)})
    from ...report.shapes3d import write_geometry_png

    write_geometry_png(ctx.out / "fe_mesh.png", geometry, title=f"FE model: {geometry.n_nodes} nodes")
    return summary


def report(entry, study, entries) -> list:
    import numpy as np
    import pandas as pd

    from ...report.html import Section, Table

    s = entry.summary
    lo, hi = study.options["fe"]["band_hz"]
    f = np.array([m["frequency_hz"] for m in s["modes"]])
    facts = [("model", "parametric housing (emacorr.fe)" if s["source"] == "housing" else f"file {s['source']}"),
             ("size", f"{s['n_nodes']} nodes, {s['n_dof']} DOFs, {s['n_elements']} elements"),
             ("band", f"{lo:g}-{hi:g} Hz: {len(f)} modes")]
    if "rigid_body_modes" in s:
        facts.append(("rigid-body modes", str(s["rigid_body_modes"])))
    df = pd.DataFrame({"FE mode": np.arange(1, len(f) + 1), "Frequency (Hz)": f})
    figs = figures_of(entry, ["fe_mesh.png"], captions={"fe_mesh.png": "FE mesh"}, group="fe_mesh")
    return [Section("fe", "The FE model", facts=tuple(facts), tables=(Table("FE modes", df, id="fe-modes"),),
                    figures=tuple(figs))]


def _inputs(study) -> list[Path]:
    from ...fe import default_config_path

    f = _file(study)
    if f is not None:
        return [f]
    return [] if study.options["fe"]["housing"] else [default_config_path()]


STAGE = Stage(name="fe", title="FE modes", sections={"fe": FE}, depends=(), run=run, check=check, inputs=_inputs,
              report=report)
