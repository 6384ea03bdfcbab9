"""Stage ``select``: the reduced casing mode set for the simulator (``emacorr select``).

Library call: :func:`emacorr.select.choose_modes` on the FE modes of the ``fe`` entry and the
pairs of the ``correlate`` entry (no second FE solve, no second correlation) -- or, when the
optional ``update`` stage ran, on the updated model's modes and pairs from its entry.
Entry: ``reduced.npz``, ``reduced_modes.uff`` (UFF 55 + FE nodes, exported), ``selection.csv``.
"""

from __future__ import annotations

from ..schema import Option, StudyError
from ..stage import Stage
from ._common import study_error

SELECT = (
    Option("rule", "str", "paired", "", "which FE modes to keep: \"paired\" = paired within freq_tol_pct at "
           "MAC >= min_mac (the paper's rule)", choices=("paired",)),
    Option("freq_tol_pct", "float", 5.0, "%", "keep pairs within this frequency difference", lo=0.0),
    Option("min_mac", "float", None, "", "minimum MAC of a kept pair (default: correlate.min_mac)", lo=0.0, hi=1.0),
    Option("bearing_dofs", "strs", None, "", "FE DOF labels at the bearings, e.g. [\"101:+Y\", \"101:+Z\"]"),
    Option("min_flex_fraction", "float", None, "", "also keep modes with at least this share of the static "
           "flexibility at a bearing DOF (needs bearing_dofs)", lo=0.0, hi=1.0),
)


def _bearing(study):
    from ...dofs import Dofs

    labels = study.options["select"]["bearing_dofs"]
    if not labels:
        return None
    with study_error(study.where("select", "bearing_dofs")):
        return Dofs.from_labels(labels)


def check(study) -> None:
    o = study.options["select"]
    b = _bearing(study)
    if o["min_flex_fraction"] is not None and b is None:
        raise StudyError(f"{study.where('select', 'min_flex_fraction')}: needs select.bearing_dofs")


def run(ctx) -> dict:
    from ...io import write
    from ...select import choose_modes
    from ..store import load_arrays, pack_modes, save_arrays, unpack_geometry, unpack_modes
    from .correlate import load_pairing

    study = ctx.study
    o = ctx.options("select")
    min_mac = study.options["correlate"]["min_mac"] if o["min_mac"] is None else o["min_mac"]
    # with an [update] section the reduced set comes from the updated model (its modes and pairs)
    src = ctx.upstream.get("update")
    a = load_arrays((src or ctx.entry("fe")).path("fe.npz"))
    fe, fgeom = unpack_modes(a), unpack_geometry(a)
    pairing = load_pairing(src or ctx.entry("correlate"))
    with study_error(study.where("select", "bearing_dofs")):
        sel = choose_modes(fe, pairing, freq_tol_pct=o["freq_tol_pct"], min_mac=min_mac, bearing_dofs=_bearing(study),
                           min_flex_fraction=o["min_flex_fraction"])
    if len(sel) == 0:
        raise StudyError(f"{study.where('select', 'freq_tol_pct')}: no FE mode is paired within "
                         f"{o['freq_tol_pct']:g} % at MAC >= {min_mac:g} ({len(pairing)} pairs found)")
    save_arrays(ctx.out / "reduced.npz", pack_modes(sel.modes))
    write(ctx.out / "reduced_modes.uff", modes=sel.modes, geometry=fgeom)
    sel.table().to_csv(ctx.out / "selection.csv", index=False, lineterminator="\n")
    d = sel.to_dict()
    d["n_fe_modes"] = len(fe)
    d["rule"] = o["rule"]
    return d


def report(entry, study, entries) -> list:
    import pandas as pd

    from ...report.html import Section, Table

    s = entry.summary
    o = study.options["select"]
    df = pd.read_csv(entry.path("selection.csv"))
    if "Test mode" in df:
        df["Test mode"] = df["Test mode"].astype("Int64")
    paras = (f"{s['n_selected']} of the {s['n_fe_modes']} FE modes are kept for the simulation: the FE modes "
             f"paired with a test mode within {s['freq_tol_pct']:g} % at MAC >= {s['min_mac']:g}"
             + (", and those carrying a large share of the static flexibility at the bearings"
                if o["bearing_dofs"] else "") + ". The Reason column says why each one is kept.",)
    return [Section("selection", "Reduced casing mode set", paragraphs=paras,
                    tables=(Table("Kept FE modes", df, id="selection"),))]


STAGE = Stage(name="select", title="Reduced mode set", sections={"select": SELECT}, depends=("fe", "correlate"),
              run=run, check=check, report=report, exports={"reduced_modes.uff": "reduced_modes.uff"},
              optional_depends=("update",))
