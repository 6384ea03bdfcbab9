"""Stage ``correlate``: test modes against the FE modes -> MAC, pairs, Table 2 (``emacorr correlate``).

Library calls: :func:`emacorr.correlate.correlate` through the CLI's ``run_correlation`` (mapping,
rigid alignment) and ``write_outputs`` (Table 2 in four formats, MAC and frequency plots, shape
pictures of the pairs).  Entry: ``pairing.npz``, ``table2.{csv,md,tex,html}``, ``mac.png``,
``frequencies.png``, ``pair_XX_testI_feJ.png``.
"""

from __future__ import annotations

from ..schema import Option, StudyError
from ..stage import Stage
from ._common import figures_of, study_error

CORRELATE = (
    Option("min_mac", "float", 0.6, "", "minimum MAC of a pair", lo=0.0, hi=1.0),
    Option("freq_window_pct", "float", None, "%", "pairs must also lie within this frequency difference", lo=0.0),
    Option("freq_weight", "float", 1.0, "", "pairing score MAC - freq_weight x abs(f_fe - f_test) / f_test (0: MAC only; "
           "docs/correlate.md)", lo=0.0),
    Option("ambiguity_margin", "float", 0.02, "", "warn about pairs with another candidate within this MAC "
           "margin", lo=0.0, hi=1.0),
    Option("tol_m", "float", None, "m", "how far a test point may lie from the FE surface (default: half the FE "
           "mesh size)", lo=0.0),
    Option("check_scale", "bool", True, "", "check that test and FE geometries have the same size (units)"),
    Option("align_nodes", "strs", None, "", "rigid best fit of the test frame onto the FE frame from >= 3 "
           "\"TEST:FE\" node id pairs"),
    Option("shape_pictures", "int", 8, "", "test/FE shape pictures for at most this many pairs", lo=0),
)


def check(study) -> None:
    o = study.options["correlate"]
    if o["align_nodes"] is not None:
        from ...cli._correlate import parse_node_pairs

        with study_error(study.where("correlate", "align_nodes")):
            parse_node_pairs(",".join(o["align_nodes"]))


def run(ctx) -> dict:
    import warnings
    from types import SimpleNamespace

    import numpy as np

    from ...cli._correlate import run_correlation, write_outputs
    from ...correlate.mac import modal_scale_factor
    from ..store import load_arrays, load_modes, save_arrays, unpack_geometry, unpack_modes

    o = ctx.options("correlate")
    test = load_modes(ctx.entry("fit").path("modes.npz"))
    a = load_arrays(ctx.entry("frf").path("frf.npz"))
    tgeom = unpack_geometry(a) if "geometry.node_ids" in a else None
    b = load_arrays(ctx.entry("fe").path("fe.npz"))
    fe, fgeom = unpack_modes(b), unpack_geometry(b)
    args = SimpleNamespace(tol_m=o["tol_m"], no_scale_check=not o["check_scale"], min_mac=o["min_mac"],
                           freq_window_pct=o["freq_window_pct"], freq_weight=o["freq_weight"],
                           ambiguity_margin=o["ambiguity_margin"],
                           align_nodes=",".join(o["align_nodes"]) if o["align_nodes"] else None)
    with warnings.catch_warnings(record=True) as caught, study_error(ctx.study.where("correlate", "tol_m")):
        warnings.simplefilter("always")
        c = run_correlation(args, test, tgeom, fe, fgeom)
    notes = [str(w.message) for w in caught]
    p = c.pairing
    if len(p) == 0:
        raise StudyError(f"{ctx.study.where('correlate', 'min_mac')}: no test mode pairs with an FE mode at MAC >= "
                         f"{o['min_mac']:g}; the reduced set would be empty")
    write_outputs(ctx.out, c, tgeom, fgeom, max_pictures=o["shape_pictures"],
                  max_pictures_option=f"{ctx.study.where('correlate', 'shape_pictures')} =")
    sa = np.asarray(c.test.shapes)[:, p.test_index]
    sb = np.asarray(c.fe_at_test.shapes)[:, p.fe_index]
    save_arrays(ctx.out / "pairing.npz", {
        "test_index": p.test_index, "fe_index": p.fe_index, "mac": p.mac, "test_hz": p.test_hz, "fe_hz": p.fe_hz,
        "unpaired_test": p.unpaired_test, "unpaired_fe": p.unpaired_fe, "min_mac": np.array(p.min_mac),
        "freq_window_pct": np.array(np.nan if p.freq_window_pct is None else p.freq_window_pct),
        "mac_matrix": c.mac, "msf": np.real(modal_scale_factor(sa, sb)) if len(p) else np.zeros(0)})
    summary = c.to_dict()
    summary["notes"] = notes
    summary["matched_dofs"] = int(len(c.test.dofs))
    return summary


def load_pairing(entry):
    """The :class:`emacorr.correlate.Pairing` stored in a correlate entry."""
    import numpy as np

    from ...correlate.pairing import Pairing
    from ..store import load_arrays

    a = load_arrays(entry.path("pairing.npz"))
    w = float(a["freq_window_pct"])
    return Pairing(a["test_index"], a["fe_index"], a["mac"], a["test_hz"], a["fe_hz"], a["unpaired_test"],
                   a["unpaired_fe"], min_mac=float(a["min_mac"]), freq_window_pct=None if np.isnan(w) else w)


def report(entry, study, entries) -> list:
    import pandas as pd

    from ...report.html import Section, Table

    s = entry.summary
    o = study.options["correlate"]
    t2 = pd.read_csv(entry.path("table2.csv"))
    facts = [("pairs", f"{len(s['pairs'])} at MAC >= {o['min_mac']:g}"
                       + (f", within {o['freq_window_pct']:g} %" if o["freq_window_pct"] is not None else "")),
             ("test DOFs used", str(s.get("matched_dofs", ""))),
             ("unpaired test modes", ", ".join(map(str, s["unpaired_test"])) or "none"),
             ("unpaired FE modes", ", ".join(map(str, s["unpaired_fe"])) or "none")]
    paras = tuple(s.get("notes", ()))
    caps = {"mac.png": "MAC matrix (pairs marked)", "frequencies.png": "FE against test frequency, ±5 % band"}
    figs = figures_of(entry, ["mac.png"], captions=caps, group="mac")
    figs += figures_of(entry, ["frequencies.png"], captions=caps, group="frequencies")
    pairs = sorted(n for n in entry.files() if n.startswith("pair_") and n.endswith(".png"))
    shapes = figures_of(entry, pairs, captions={n: n[:-4].replace("_", " ") for n in pairs}, group="shapes")
    sub = (Section("shapes", "Test and FE shapes of the pairs", figures=tuple(shapes)),) if shapes else ()
    return [Section("correlation", "Correlation", paragraphs=paras, facts=tuple(facts),
                    tables=(Table("Table 2: natural frequencies, test against FE", t2, id="table2",
                                  caption="Difference = (FE - test) / test; MAC of the paired shapes (the real normal-mode "
                                          "approximation of the test shapes). The same "
                                          "table is in table2.csv, table2.md and table2.tex beside this report."),),
                    figures=tuple(figs), subsections=sub)]


STAGE = Stage(name="correlate", title="Test-FE correlation", sections={"correlate": CORRELATE},
              depends=("frf", "fit", "fe"), run=run, check=check, report=report)
