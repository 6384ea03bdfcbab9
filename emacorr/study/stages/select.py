"""Stage ``select``: the reduced casing mode set for the simulator (``emacorr select``).

Library calls: :func:`emacorr.select.choose_modes` on the FE modes of the ``fe`` entry and the
pairs of the ``correlate`` entry (rule "paired", no second FE solve, no second correlation) -- or,
when the optional ``update`` stage ran, on the updated model's modes and pairs from its entry;
with ``truncation`` (or rule "dominant" / "modes") one reference sweep split by casing mode,
:func:`emacorr.sim.dominance.modal_contributions` (the study's -- or the updated -- housing solved
to the rig's automatic casing band, the ``[simulate]`` rig, speeds and revolutions), then
:func:`~emacorr.sim.dominance.smallest_set` / :func:`~emacorr.sim.dominance.set_report`.
Entry: ``reduced.npz``, ``reduced_modes.uff`` (UFF 55 + FE nodes, exported), ``selection.csv``,
``left_out.csv``; with truncation also ``truncation.csv``.
"""

from __future__ import annotations

from ..schema import Option, StudyError
from ..stage import Stage
from ._common import study_error

SELECT = (
    Option("rule", "str", "paired", "", "which FE modes to keep: \"paired\" = paired within freq_tol_pct at "
           "MAC >= min_mac (the paper's rule); \"dominant\" = the smallest set found whose mesh-order lines stay "
           "within max_error_db of the converged reference; \"modes\" = the FE modes listed in modes",
           choices=("paired", "dominant", "modes")),
    Option("freq_tol_pct", "float", 5.0, "%", "keep pairs within this frequency difference", lo=0.0),
    Option("min_mac", "float", None, "", "minimum MAC of a kept pair (default: correlate.min_mac)", lo=0.0, hi=1.0),
    Option("bearing_dofs", "strs", None, "", "FE DOF labels at the bearings, e.g. [\"101:+Y\", \"101:+Z\"]"),
    Option("min_flex_fraction", "float", None, "", "also keep modes with at least this share of the static "
           "flexibility at a bearing DOF (needs bearing_dofs)", lo=0.0, hi=1.0),
    Option("modes", "ints", None, "", "FE mode numbers (1-based) kept by rule = \"modes\"", lo=1),
    Option("truncation", "bool", False, "", "sweep the converged reference once and report the truncation error "
           "of the kept set (and of compare_modes and the dominance-chosen set); implied by rules "
           "\"dominant\" and \"modes\""),
    Option("max_error_db", "float", 1.0, "dB", "bound of rule \"dominant\" (and of the dominance-chosen set "
           "reported beside another rule)", lo=0.0, lo_open=True),
    Option("floor_db", "float", -20.0, "dB", "lines further below the largest line of their sensor and order "
           "are left out of the truncation error", hi=0.0),
    Option("compare_modes", "ints", None, "", "another set of FE mode numbers to report the truncation error "
           "of (e.g. the paper's 8)", lo=1),
    Option("compare_label", "str", "compared set", "", "its name in the report"),
)

ORDERS = (1, 2)


def _bearing(study):
    from ...dofs import Dofs

    labels = study.options["select"]["bearing_dofs"]
    if not labels:
        return None
    with study_error(study.where("select", "bearing_dofs")):
        return Dofs.from_labels(labels)


def _truncation(study) -> bool:
    o = study.options["select"]
    return bool(o["truncation"]) or o["rule"] != "paired"


def check(study) -> None:
    o = study.options["select"]
    b = _bearing(study)
    if o["min_flex_fraction"] is not None and b is None:
        raise StudyError(f"{study.where('select', 'min_flex_fraction')}: needs select.bearing_dofs")
    if o["rule"] == "modes" and not o["modes"]:
        raise StudyError(f"{study.where('select', 'modes')}: rule = \"modes\" needs a list of FE mode numbers")
    if not _truncation(study):
        for k in ("compare_modes", "max_error_db"):
            if study.given("select", k):
                raise StudyError(f"{study.where('select', k)}: has an effect only with select.truncation = true (or "
                                 f"rule = \"dominant\"/\"modes\"); set truncation = true or leave the key out")
    if o["compare_modes"] and any(int(m) < 1 for m in o["compare_modes"]):
        raise StudyError(f"{study.where('select', 'compare_modes')}: expected FE mode numbers >= 1, found "
                         f"{list(o['compare_modes'])}")
    if _truncation(study) and study.options["fe"]["source"] != "housing":
        key = "truncation" if o["rule"] == "paired" else "rule"
        raise StudyError(f"{study.where('select', key)}: the truncation error needs the FE housing model (fe.source = "
                         f"\"housing\"), found fe.source = {study.options['fe']['source']!r}")


def _extra_key(study) -> dict:
    return {"simulate": study.options["simulate"]} if _truncation(study) else {}


def _reference(ctx, fe):
    """The reference sweep split by casing mode (the study's housing, the [simulate] rig and speeds)."""
    from dataclasses import replace

    import numpy as np

    from ...fe import build_housing, solve_band
    from ...sim.config import casing_band_hz
    from ...sim.dominance import modal_contributions
    from .fe import housing_config
    from .simulate import _spec, _speeds

    study = ctx.study
    s = ctx.options("simulate")
    spec = _spec(study)
    speeds = _speeds(study, spec)
    opts = spec.run if s["revolutions"] is None else replace(spec.run, record_revolutions=s["revolutions"])
    src = ctx.upstream.get("update")
    if src is not None:
        from ...fe import load_config

        hcfg = load_config(src.path("updated_housing.toml"))
    else:
        hcfg = housing_config(study)
    where = study.where("select", "truncation" if study.options["select"]["rule"] == "paired" else "rule")
    with study_error(where):
        modes = solve_band(build_housing(hcfg), 0.0, casing_band_hz(spec, speeds))
        n = len(fe)
        if len(modes) < n or not np.allclose(modes.frequency_hz[:n], fe.frequency_hz, rtol=1e-6):
            raise StudyError(f"{where}: the reference solve of the housing to {casing_band_hz(spec, speeds):g} Hz "
                             f"does not reproduce the fe entry's {n} modes (FE mode numbers would not match)")
        return modal_contributions(spec, modes=modes, housing=hcfg, speeds_rpm=speeds, orders=ORDERS, options=opts,
                                   workers=spec.workers if s["workers"] is None else s["workers"])


def run(ctx) -> dict:
    import numpy as np
    import pandas as pd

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
        band = tuple(float(x) for x in study.options["fit"]["band_hz"])
        sel = choose_modes(fe, pairing, freq_tol_pct=o["freq_tol_pct"], min_mac=min_mac, bearing_dofs=_bearing(study),
                           min_flex_fraction=o["min_flex_fraction"], test_band_hz=band)
    _warn_outside(sel, fe, f"the tested band (fit.band_hz {band[0]:g}-{band[1]:g} Hz)")
    if o["rule"] == "paired" and len(sel) == 0:
        raise StudyError(f"{study.where('select', 'freq_tol_pct')}: no FE mode is paired within "
                         f"{o['freq_tol_pct']:g} % at MAC >= {min_mac:g} ({len(pairing)} pairs found)")
    d = {"n_fe_modes": len(fe), "rule": o["rule"], "freq_tol_pct": sel.freq_tol_pct, "min_mac": sel.min_mac}
    paired_reason = dict(zip(sel.fe_index.tolist(), sel.reason))
    out_reason = {j: r for j, _, r in sel.left_out}
    kept_table = sel.table()
    if not _truncation(study):
        kept_modes = sel.modes
        left = sel.left_out_table()
        d.update(sel.to_dict())
    else:
        from ...sim.dominance import dominance, explain, set_report, smallest_set

        c = _reference(ctx, fe)
        dom = dominance(c, floor_db=o["floor_db"])
        dominant, _ = smallest_set(c, o["max_error_db"], floor_db=o["floor_db"])
        if o["rule"] == "paired":
            idx = sel.fe_index
        elif o["rule"] == "dominant":
            idx = dominant
        else:
            with study_error(study.where("select", "modes")):
                idx = c.index_of(o["modes"], what="select.modes")
        idx = np.sort(np.asarray(idx, dtype=np.int64))
        why = explain(c, idx, floor_db=o["floor_db"], dom=dom)
        f = c.frequency_hz

        def reason(r: int) -> str:
            base = (paired_reason.get(r) if r in set(idx.tolist()) else out_reason.get(r)) if r < len(fe) else (
                f"above the study's FE band (fe.band_hz up to {fe.frequency_hz.max():.0f} Hz)")
            return "; ".join(x for x in (base, why[r]) if x)

        kept_modes = c.modes.select(idx)
        kept_table = pd.DataFrame({"FE mode": idx + 1, "FE (Hz)": f[idx], "Reason": [reason(int(r)) for r in idx]})
        if o["rule"] == "paired":
            kept_table = sel.table().assign(Reason=[reason(int(r)) for r in idx])
        rest = np.setdiff1d(np.arange(c.n_modes), idx)
        left = pd.DataFrame({"FE mode": rest + 1, "FE (Hz)": f[rest], "Reason": [reason(int(r)) for r in rest]})
        sets = [("kept", idx)]
        if o["compare_modes"]:
            with study_error(study.where("select", "compare_modes")):
                sets.append((o["compare_label"], c.index_of(o["compare_modes"], what="FE mode numbers")))
        if o["rule"] != "dominant":
            sets.append((f"dominant within {o['max_error_db']:g} dB", dominant))
        reps = [set_report(c, s, label, floor_db=o["floor_db"]) for label, s in sets]
        pd.DataFrame([row for r in reps for row in r.rows()]).to_csv(ctx.out / "truncation.csv", index=False,
                                                                    lineterminator="\n")
        d.update({"selected": [{"fe_mode": int(r) + 1, "fe_hz": float(f[r]), "reason": reason(int(r))} for r in idx],
                  "n_selected": len(idx),
                  "left_out": [{"fe_mode": int(r) + 1, "fe_hz": float(f[r]), "reason": reason(int(r))} for r in rest],
                  "n_reference_modes": c.n_modes, "reference": c.source, "orders": list(ORDERS),
                  "max_error_db": o["max_error_db"], "floor_db": o["floor_db"],
                  "truncation": [r.to_dict() for r in reps],
                  "casing_residue": c.linear.casing_residue})
    save_arrays(ctx.out / "reduced.npz", pack_modes(kept_modes))
    write(ctx.out / "reduced_modes.uff", modes=kept_modes, geometry=fgeom)
    kept_table.to_csv(ctx.out / "selection.csv", index=False, lineterminator="\n")
    left.to_csv(ctx.out / "left_out.csv", index=False, lineterminator="\n")
    return d


def report(entry, study, entries) -> list:
    import pandas as pd

    from ...report.html import Section, Table

    s = entry.summary
    o = study.options["select"]
    df = pd.read_csv(entry.path("selection.csv"))
    if "Test mode" in df:
        df["Test mode"] = df["Test mode"].astype("Int64")
    if s["rule"] == "paired":
        how = (f"the FE modes paired with a test mode within {s['freq_tol_pct']:g} % at MAC >= {s['min_mac']:g}"
               + (", and those carrying a large share of the static flexibility at the bearings"
                  if o["bearing_dofs"] else ""))
    elif s["rule"] == "dominant":
        how = (f"the smallest set found whose predicted mesh-order lines stay within {s['max_error_db']:g} dB of "
               "the converged reference")
    else:
        how = "the FE modes listed in select.modes"
    paras = [f"{s['n_selected']} of the {s.get('n_reference_modes', s['n_fe_modes'])} FE modes are kept for the "
             f"simulation: {how}. The Reason column says why each one is kept; the second table why each other "
             "one is left out."]
    tables = [Table("Kept FE modes", df, id="selection")]
    if entry.has("left_out.csv"):
        tables.append(Table("FE modes left out", pd.read_csv(entry.path("left_out.csv")), id="left-out"))
    if entry.has("truncation.csv"):
        t = pd.read_csv(entry.path("truncation.csv"))
        paras.append(f"Truncation error: the largest |20 log10(a / a_ref)| over the speeds of the mesh-order lines "
                     f"(orders {', '.join(map(str, s['orders']))}) at each sensor, against the reference "
                     f"({s['reference']}); lines more than {-s['floor_db']:g} dB below the largest of their sensor "
                     "and order are left out. Predicted from one reference sweep (the linear coupled model under "
                     "the reference's mesh excitation, docs/sim.md).")
        sets = "; ".join(f"{r['label']}: {r['n_modes']} modes, at most {r['max_error_db']:.1f} dB"
                         for r in s["truncation"])
        paras.append(sets + ".")
        tables.append(Table("Truncation error per sensor and mesh order", t, id="truncation"))
    return [Section("selection", "Reduced casing mode set", paragraphs=tuple(paras), tables=tuple(tables))]


STAGE = Stage(name="select", title="Reduced mode set", sections={"select": SELECT}, depends=("fe", "correlate"),
              run=run, check=check, report=report, exports={"reduced_modes.uff": "reduced_modes.uff"},
              optional_depends=("update",), extra_key=_extra_key)


def _warn_outside(sel, fe, what: str) -> None:
    """One warning when FE modes are left out only because they lie outside the tested band."""
    out = sorted(j for j, _, r in sel.left_out if r.startswith("outside the tested band"))
    if out:
        import warnings

        from ...errors import EmacorrWarning

        f = fe.frequency_hz
        warnings.warn(EmacorrWarning(
            f"{len(out)} FE mode(s) ({', '.join(f'{j + 1} ({f[j]:.0f} Hz)' for j in out[:6])}{' ...' if len(out) > 6 else ''}) "
            f"lie outside {what} and are left out of the reduced set for want of a test partner; widen the test band "
            "or narrow the FE band, or choose the set by the truncation error (rule = \"dominant\")"), stacklevel=2)
