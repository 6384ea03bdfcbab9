"""Stage ``operating``: measured operating vibration against the study's simulation (``emacorr compare``).

Runs when the study file has an ``[operating]`` section.  Library calls as ``emacorr compare``:
:func:`emacorr.operating.read_run` on ``operating.measured``, :func:`emacorr.operating.order_track`,
:func:`emacorr.operating.predicted.predicted_orders` on the ``simulate`` entry's
``time_histories.h5``, :func:`emacorr.operating.compare.compare_orders`.  Entry: the outputs of
``emacorr compare --out`` (``comparison.csv``, ``comparison.md``, ``orders_<sensor>.png``,
``overlay_<rpm>rpm.png``, ``colourmap_<sensor>.png``).
"""

from __future__ import annotations

from ..schema import Option, StudyError
from ..stage import Stage
from ._common import figures_of, study_error

OPERATING = (
    Option("measured", "paths", None, "", "measured run files (UFF 58 / HDF5 / CSV time histories; docs/operating.md)"),
    Option("orders", "floats", None, "", "orders to compare, cycles per input revolution (default: mesh orders 1-3)"),
    Option("tacho", "str", None, "", "tachometer channel (default: one named tacho/tach/tachometer/keyphasor)"),
    Option("pulses_per_rev", "int", 1, "", "tachometer pulses per revolution", lo=1),
    Option("speed_rpm", "float", None, "rpm", "speed of files that carry none", lo=0.0, lo_open=True),
    Option("bin_rpm", "float", None, "rpm", "cut tachometer run-ups into speed bins of this width", lo=0.0,
           lo_open=True),
    Option("speed_tol_pct", "float", 2.0, "%", "compare a predicted speed with the nearest measured record within "
           "this", lo=0.0, lo_open=True),
    Option("overlay_speeds", "floats", None, "rpm", "spectrum overlays at these speeds (default: the measured peak "
           "speeds of the first order)"),
)


def applies(study) -> bool:
    return "operating" in study.raw


def check(study) -> None:
    if not applies(study):
        return
    o = study.options["operating"]
    if not o["measured"]:
        raise StudyError(f"{study.where('operating', 'measured')}: expected the measured run file(s), found none")
    if o["orders"] is not None and (not o["orders"] or any(not k > 0 for k in o["orders"])):
        raise StudyError(f"{study.where('operating', 'orders')}: expected orders > 0, found {o['orders']}")


def run(ctx) -> dict:
    from ...cli._compare import _write
    from ...operating import order_track, read_run
    from ...operating.compare import compare_orders
    from ...operating.predicted import TIME_FILE, predicted_orders, read_predicted

    study = ctx.study
    o = ctx.options("operating")
    pred = read_predicted(ctx.entry("simulate").path(TIME_FILE))
    orders = tuple(o["orders"]) if o["orders"] else tuple(float(k * pred.mesh_orders[0]) for k in (1, 2, 3))
    paths = o["measured"] if isinstance(o["measured"], list) else [o["measured"]]
    with study_error(study.where("operating", "measured")):
        run_ = read_run(paths, speed_rpm=o["speed_rpm"], tacho=o["tacho"], pulses_per_rev=o["pulses_per_rev"],
                        bin_rpm=o["bin_rpm"])
        mtr = order_track(run_, orders)
    with study_error(study.where("operating", "orders")):
        ptr = predicted_orders(pred, orders)
    with study_error(study.where("operating", "measured")):
        cmp = compare_orders(mtr, ptr, speed_tol_pct=o["speed_tol_pct"], measured_name=", ".join(map(str, paths)),
                             predicted_name="the simulate stage")
    _write(ctx.out, cmp, run_, pred, o["overlay_speeds"])
    summary = cmp.to_json()
    summary["caveats"] = _band_caveats(ctx, cmp)
    summary["peak_lines"] = cmp.peak_lines()
    summary["measured_rpm"] = cmp.measured_rpm.tolist()
    summary["dropped_rpm"] = list(cmp.dropped_rpm)
    summary["n_records"] = len(run_)
    return summary


def report(entry, study, entries) -> list:
    import numpy as np
    import pandas as pd

    from ...report.html import Section, Table

    s = entry.summary
    rows = []
    for name, by_order in s["sensors"].items():
        for k, d in by_order.items():
            m, p = np.asarray(d["measured"]), np.asarray(d["predicted"])
            im, ip = int(np.argmax(m)), int(np.argmax(p))
            rows.append({"Sensor": name, "Order": k, "Measured peak (rpm)": f"{d['measured_peak_rpm']:g}",
                         "Measured peak (m/s² 0-pk)": f"{m[im]:.4g}",
                         "Predicted peak (rpm)": f"{d['predicted_peak_rpm']:g}",
                         "Predicted peak (m/s² 0-pk)": f"{p[ip]:.4g}",
                         "Predicted / measured at the measured peak": f"{p[im] / m[im]:.3f}"})
    facts = (("measured records", f"{s['n_records']} in the file; {len(s['measured_rpm'])} compared "
                                  f"({min(s['measured_rpm']):.0f}-{max(s['measured_rpm']):.0f} rpm)"),
             ("compared speeds", ", ".join(f"{r:g}" for r in s["speeds_rpm"])),
             *(("caveat", c) for c in s.get("caveats", [])))
    figs = figures_of(entry, sorted(n for n in entry.files() if n.startswith("orders_")),
                      captions={n: f"Measured and predicted order amplitudes, {n[7:-4]}" for n in entry.files()},
                      group="operating")
    figs += figures_of(entry, sorted(n for n in entry.files() if n.startswith("overlay_")),
                       captions={n: f"Measured and predicted spectra, {n[8:-7]} rpm" for n in entry.files()},
                       group="operating")
    return [Section("operating", "Operating vibration: measured against predicted", facts=facts,
                    paragraphs=tuple(s["peak_lines"]),
                    tables=(Table("Peak speeds per sensor and order", pd.DataFrame(rows), id="operating",
                                  align="left"),), figures=tuple(figs))]


STAGE = Stage(name="operating", title="Operating vibration: measured against predicted",
              sections={"operating": OPERATING}, depends=("simulate",), run=run, check=check, applies=applies,
              report=report)


def _band_caveats(ctx, cmp) -> list[str]:
    """Orders whose frequency lies above the highest casing mode the simulation kept (the reduced
    set of the select stage): their prediction rests on the static residual of the modes left
    out, not on a resonance, and is said to be so (one warning each)."""
    import warnings

    from ...errors import EmacorrError, EmacorrWarning
    from ..store import load_modes

    try:
        f_top = float(max(load_modes(ctx.entry("select").path("reduced.npz")).frequency_hz))
    except (EmacorrError, OSError, KeyError, ValueError):  # no caveat when the reduced set cannot be read back
        return []
    out = []
    for k in cmp.orders:
        above = [float(r) for r in cmp.speeds_rpm if k * r / 60.0 > f_top]
        if above:
            out.append(f"order {k:g} lies above the reduced casing set's highest mode ({f_top:.0f} Hz) from "
                       f"{min(above):.0f} rpm on ({len(above)} of {len(cmp.speeds_rpm)} speeds): the prediction there "
                       "has no casing resonance, only the static residual of the modes left out (see the select "
                       "stage's truncation error)")
    for c in out:
        warnings.warn(EmacorrWarning(f"operating: {c}"), stacklevel=2)
    return out
