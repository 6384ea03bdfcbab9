"""Stage ``fit``: modes of the test FRFs (pLSCF + stabilization + selection + LSFD), as ``emacorr fit``.

Library call: :func:`emacorr.ema.fit`; pictures from ``emacorr fit --plot``.
Entry: ``modes.npz`` (the real normal modes the correlation uses), ``test_modes.uff`` (UFF 55 +
geometry, exported), ``modes.csv``, ``stabilization.png``, ``cmif.png``, ``frf_overlay.png``.
"""

from __future__ import annotations

from ..schema import REQUIRED, Option, StudyError
from ..stage import Stage
from ._common import figures_of, study_error

FIT = (
    Option("band_hz", "band", REQUIRED, "Hz", "frequency band of the fit [low, high]"),
    Option("max_order", "int", None, "", "highest pLSCF model order (default: chosen from the data)", lo=1),
    Option("min_order", "int", 2, "", "lowest model order", lo=1),
    Option("order_step", "int", 1, "", "model order step", lo=1),
    Option("modes_hz", "floats", None, "Hz", "pick the stable poles nearest these frequencies (default: automatic)",
           lo=0.0, lo_open=True),
    Option("freq_tol", "float", 0.01, "", "stability tolerance in frequency (relative)", lo=0.0, lo_open=True),
    Option("damp_tol", "float", 0.05, "", "stability tolerance in damping (relative)", lo=0.0, lo_open=True),
    Option("vec_tol", "float", 0.02, "", "stability tolerance 1 - MAC of the participation vectors", lo=0.0, lo_open=True),
    Option("refine", "str", "auto", "", "refine the selected poles on the FRF lines around each mode: auto (sets of "
           "at most 64 FRFs), on, off", choices=("auto", "on", "off")),
)

#: the fit's advice names emacorr fit's options; in a study they are the [fit] keys
_OPTION_WORDS = (("--max-order", "fit.max_order"), ("--modes", "fit.modes_hz"),
                 ("(fit --plot)", "(stabilization.png of the fit entry)"))


def _in_study_words(text: str) -> str:
    for a, b in _OPTION_WORDS:
        text = text.replace(a, b)
    return text


def check(study) -> None:
    o = study.options["fit"]
    lo, hi = o["band_hz"]
    if o["max_order"] is not None and o["min_order"] > o["max_order"]:
        raise StudyError(f"{study.where('fit', 'min_order')}: expected <= fit.max_order ({o['max_order']}), "
                         f"found {o['min_order']}")
    have = study.probe.get("frf_band_hz")
    if have is not None:
        a, b = have
        if lo < a - 1e-9 * max(1.0, b) or hi > b + 1e-9 * max(1.0, b):
            raise StudyError(f"{study.where('fit', 'band_hz')}: expected a band inside the test data's "
                             f"{a:g}-{b:g} Hz, found [{lo:g}, {hi:g}]")
    for f in o["modes_hz"] or ():
        if not lo <= f <= hi:
            raise StudyError(f"{study.where('fit', 'modes_hz')}: {f:g} Hz lies outside fit.band_hz [{lo:g}, {hi:g}]")


def run(ctx) -> dict:
    import numpy as np
    import pandas as pd

    from ...cli._fit import _plots
    from ...ema import fit
    from ...io import write
    from ..store import load_arrays, pack_modes, save_arrays, unpack_frf, unpack_geometry

    o = ctx.options("fit")
    a = load_arrays(ctx.entry("frf").path("frf.npz"))
    frf = unpack_frf(a)
    geometry = unpack_geometry(a) if "geometry.node_ids" in a else None
    import warnings

    from ...errors import EmacorrWarning

    with study_error(ctx.study.where("fit", "band_hz")), warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", EmacorrWarning)
        r = fit(frf, band_hz=o["band_hz"], max_order=o["max_order"], min_order=o["min_order"],
                order_step=o["order_step"], modes_hz=o["modes_hz"], freq_tol=o["freq_tol"], damp_tol=o["damp_tol"],
                vec_tol=o["vec_tol"], refine={"auto": "auto", "on": True, "off": False}[o["refine"]])
    for w in caught:  # re-issued outside the block, with the study's option names
        msg = _in_study_words(str(w.message)) if issubclass(w.category, EmacorrWarning) else w.message
        warnings.warn(msg, w.category, stacklevel=2)
    if len(r.modes) == 0:
        raise StudyError(f"{ctx.study.where('fit', 'band_hz')}: the fit found no stable mode in "
                         f"{o['band_hz'][0]:g}-{o['band_hz'][1]:g} Hz")
    save_arrays(ctx.out / "modes.npz", {**pack_modes(r.normal_modes), "mpd_deg": np.asarray(r.mpd_deg)})
    write(ctx.out / "test_modes.uff", modes=r.normal_modes, geometry=geometry)
    summary = r.summary()
    summary["warnings"] = [_in_study_words(t) for t in summary["warnings"]]
    rows = pd.DataFrame(summary["modes"])
    rows.insert(0, "mode", np.arange(1, len(rows) + 1))
    rows.to_csv(ctx.out / "modes.csv", index=False, lineterminator="\n")
    _plots(r, ctx.out)
    return summary


def report(entry, study, entries) -> list:
    import pandas as pd

    from ...report.html import Section, Table

    s = entry.summary
    o = study.options["fit"]
    df = pd.read_csv(entry.path("modes.csv"))
    fmt = {"frequency_hz": ("Frequency (Hz)", "{:.2f}", 1.0), "damping_ratio": ("Damping (%)", "{:.3f}", 100.0),
           "mpc": ("MPC", "{:.3f}", 1.0), "mcf": ("MCF", "{:.3f}", 1.0)}
    table = pd.DataFrame({"Mode": df["mode"]})
    for col in df.columns[1:]:
        name, f, k = fmt.get(col, (col, "{:.4g}", 1.0))
        table[name] = [f.format(x * k) if pd.notna(x) and not isinstance(x, str) else str(x) for x in df[col]]
    extra = {k: v for k, v in s.items() if k not in ("modes", "elapsed_s", "reconstruction_error")}
    orng = s.get("order_range") or {"min_order": o["min_order"], "max_order": o["max_order"], "source": "user"}
    facts = [("band", f"{o['band_hz'][0]:g}-{o['band_hz'][1]:g} Hz"),
             ("model orders", f"{orng['min_order']}..{orng['max_order']} (step {o['order_step']}, "
                              f"{'chosen from the data' if orng['source'] == 'auto' else 'as given'})"),
             ("selection", "nearest to " + ", ".join(f"{f:g}" for f in o["modes_hz"]) + " Hz" if o["modes_hz"]
              else "automatic"),
             ("modes", str(len(table))),
             ("FRF reconstruction error", f"{s['reconstruction_error']:.2%} (relative, over the band)")]
    facts += [(k, str(v)) for k, v in extra.items() if not isinstance(v, (list, dict))]
    caps = {"stabilization.png": "Stabilization chart", "cmif.png": "CMIF", "frf_overlay.png":
            "Reconstruction: measured and synthesised FRFs", "coherence.png": "Coherence in the band"}
    figs = figures_of(entry, ["stabilization.png"], captions=caps, group="stabilization")
    figs += figures_of(entry, ["cmif.png"], captions=caps, group="stabilization")
    figs += figures_of(entry, ["frf_overlay.png"], captions=caps, group="reconstruction")
    return [Section("fit", "Identification", facts=tuple(facts),
                    tables=(Table("Identified modes", table, id="modes",
                                  caption="Damping as % of critical; MPC modal phase collinearity, MCF modal "
                                          "complexity factor."),),
                    figures=tuple(figs))]


STAGE = Stage(name="fit", title="Modal identification", sections={"fit": FIT}, depends=("frf",), run=run,
              check=check, report=report, exports={"test_modes.uff": "test_modes.uff"})
