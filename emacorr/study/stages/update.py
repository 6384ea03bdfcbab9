"""Stage ``update`` (optional): FE model updating between correlate and select (``emacorr update``).

Runs only when the study file sets ``[update] parameters``, and only with ``fe.source =
"housing"``.  Library call: :func:`emacorr.update.update` on the identified test modes (``fit``
entry, test geometry from ``frf``) and the study's housing configuration, with the correlate
section's mapping options; then the updated housing is solved in ``fe.band_hz`` and correlated
again exactly as the correlate stage does, so that ``select`` takes its reduced set from the
updated model.  Entry: ``fe.npz`` (updated modes + geometry), ``pairing.npz`` (as correlate's),
``updated_housing.toml`` (exported), ``update_table2.{csv,md,tex,html}``,
``update_parameters.{csv,md,tex,html}``, ``update_frequencies.png``.
"""

from __future__ import annotations

from ..schema import Option, StudyError
from ..stage import Stage
from ._common import figures_of, study_error

UPDATE = (
    Option("parameters", "strs", None, "", "housing TOML key paths to update, each \"KEY\" or \"KEY:LO:HI\" (SI "
           "units, docs/update.md); the stage runs only when this is set"),
    Option("freq_std_pct", "float", 0.5, "%", "test confidence: standard deviation of a test frequency", lo=0.0,
           lo_open=True),
    Option("mac_std", "float", 0.05, "", "test confidence: standard deviation of 1 - MAC", lo=0.0, lo_open=True),
    Option("use_mac", "bool", True, "", "include the 1 - MAC rows in the residual"),
    Option("comac_weighted", "bool", False, "", "weight the test DOFs of the 1 - MAC rows by their CoMAC over the "
           "starting pairs"),
    Option("prior_std_pct", "float", 30.0, "%", "parameter confidence: prior standard deviation in % of the start "
           "value", lo=0.0, lo_open=True),
    Option("max_iterations", "int", 20, "", "at most this many iterations", lo=1),
)


def applies(study) -> bool:
    return study.options["update"]["parameters"] is not None


def _params(study):
    from ...update import parse_parameter
    from .fe import housing_config

    cfg = housing_config(study)
    where = study.where("update", "parameters")
    if cfg is None:
        raise StudyError(f"{where}: updating needs fe.source = \"housing\" (a mode file cannot be updated)")
    if not study.options["update"]["parameters"]:
        raise StudyError(f"{where}: expected at least one key path, found an empty list")
    with study_error(where):
        return cfg, [parse_parameter(cfg, s, option="parameter") for s in study.options["update"]["parameters"]]


def check(study) -> None:
    if applies(study):
        _params(study)
    elif study.raw.get("update"):
        raise StudyError(f"{study.where('update', 'parameters')}: required when the [update] section is given")


def _map_options(ctx, tgeom, fgeom):
    o = ctx.options("correlate")
    opts = {}
    if tgeom is not None:
        opts = {"tol_m": o["tol_m"], "check_scale": o["check_scale"]}
        if o["align_nodes"]:
            from ...cli._correlate import parse_node_pairs
            from ...correlate import rigid_fit

            t_ids, f_ids = parse_node_pairs(",".join(o["align_nodes"]))
            opts["alignment"] = rigid_fit(tgeom.coordinates_of(t_ids), fgeom.coordinates_of(f_ids))
    return opts


def run(ctx) -> dict:
    import warnings
    from types import SimpleNamespace

    import numpy as np

    from ...cli._correlate import run_correlation
    from ...cli._update import _tables
    from ...fe import build_housing, default_config_path, solve_band
    from ...report.correlation_plots import plot_update_differences
    from ...report.tables import to_csv, write_tables
    from ...update import ResponseWeights, update
    from ...update.configfile import updated_toml
    from ..store import load_arrays, load_modes, pack_geometry, pack_modes, save_arrays, unpack_geometry
    from ._common import save_png

    study = ctx.study
    o = ctx.options("update")
    oc = ctx.options("correlate")
    cfg, params = _params(study)
    test = load_modes(ctx.entry("fit").path("modes.npz"))
    a = load_arrays(ctx.entry("frf").path("frf.npz"))
    tgeom = unpack_geometry(a) if "geometry.node_ids" in a else None
    fgeom = unpack_geometry(load_arrays(ctx.entry("fe").path("fe.npz")))
    w = ResponseWeights(freq_std=o["freq_std_pct"] / 100.0, mac_std=o["mac_std"], use_mac=o["use_mac"],
                        comac_weighted=o["comac_weighted"] and o["use_mac"])
    lo, hi = study.options["fe"]["band_hz"]
    with warnings.catch_warnings(record=True) as caught, study_error(study.where("update", "parameters")):
        warnings.simplefilter("always")
        res = update(cfg, params, test, test_geometry=tgeom, fe_max_hz=max(hi, 1.3 * float(max(test.frequency_hz))),
                     min_mac=oc["min_mac"], weights=w, prior_std=o["prior_std_pct"] / 100.0,
                     max_iterations=o["max_iterations"], **_map_options(ctx, tgeom, fgeom))
        model = build_housing(res.config)
        modes = solve_band(model, lo, hi)
        args = SimpleNamespace(tol_m=oc["tol_m"], no_scale_check=not oc["check_scale"], min_mac=oc["min_mac"],
                               freq_window_pct=oc["freq_window_pct"],
                               align_nodes=",".join(oc["align_nodes"]) if oc["align_nodes"] else None)
        c = run_correlation(args, test, tgeom, modes, model.geometry)
    p = c.pairing
    save_arrays(ctx.out / "fe.npz", {**pack_modes(modes), **pack_geometry(model.geometry)})
    save_arrays(ctx.out / "pairing.npz", {
        "test_index": p.test_index, "fe_index": p.fe_index, "mac": p.mac, "test_hz": p.test_hz, "fe_hz": p.fe_hz,
        "unpaired_test": p.unpaired_test, "unpaired_fe": p.unpaired_fe, "min_mac": np.array(p.min_mac),
        "freq_window_pct": np.array(np.nan if p.freq_window_pct is None else p.freq_window_pct),
        "mac_matrix": c.mac})
    src = study.options["fe"]["housing"] or default_config_path()
    h = study.options["fe"]["element_size_m"]
    toml = updated_toml(src.read_text(encoding="utf-8"), cfg, list(res.parameters), res.values, res.std,
                        source=str(src), extra=None if h is None else {"mesh.element_size_m": float(h)})
    (ctx.out / "updated_housing.toml").write_text(f"# Housing updated by the study {study.path.name}, stage update\n"
                                                  + toml, encoding="utf-8")
    tbl, ptbl, pshown = _tables(res)
    write_tables(tbl, ctx.out, "update_table2", title="Natural frequencies before and after updating")
    write_tables(pshown, ctx.out, "update_parameters", title="Updated parameters", formats=("md", "tex", "html"))
    (ctx.out / "update_parameters.csv").write_text(to_csv(ptbl), encoding="utf-8")
    ax = plot_update_differences([str(int(i)) for i in tbl["Test mode"]], tbl["Difference (%) before"],
                                 tbl["Difference (%) after"].fillna(0.0))
    save_png(ax, ctx.out / "update_frequencies.png")
    summary = res.to_dict()
    summary["notes"] = [str(x.message) for x in caught]
    summary["pairs_updated_band"] = c.to_dict()["pairs"]
    return summary


def report(entry, study, entries) -> list:
    import pandas as pd

    from ...report.html import Section, Table

    s = entry.summary
    facts = [("parameters", ", ".join(p["key"] for p in s["parameters"])),
             ("iterations / FE solves", f"{s['iterations']} / {s['fe_solves']}"),
             ("converged", f"{s['converged']} ({s['stop_reason']})")]
    from ...cli._update import shown_parameters

    ptbl = shown_parameters(pd.read_csv(entry.path("update_parameters.csv")))
    t2 = pd.read_csv(entry.path("update_table2.csv"))
    figs = figures_of(entry, ["update_frequencies.png"],
                      captions={"update_frequencies.png": "Frequency differences before and after updating"},
                      group="frequencies")
    paras = ("The FE parameters below were updated against the identified modes (docs/update.md); the reduced "
             "mode set is taken from the updated model.", *s.get("notes", ()))
    return [Section("update", "FE model updating", paragraphs=paras, facts=tuple(facts),
                    tables=(Table("Updated parameters (posterior standard deviation)", ptbl, id="update-parameters"),
                            Table("Natural frequencies before and after updating", t2, id="update-table2")),
                    figures=tuple(figs))]


STAGE = Stage(name="update", title="FE model updating", sections={"update": UPDATE},
              depends=("frf", "fit", "fe", "correlate"), run=run, check=check, applies=applies, report=report,
              exports={"updated_housing.toml": "updated_housing.toml"})
