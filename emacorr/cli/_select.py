"""``emacorr select``: the reduced FE mode set for the simulator, written as UFF 55.

    emacorr select --test TEST_MODES --fe FE_MODES --out SELECTED.uff [--test-geometry FILE]
                   [--fe-geometry FILE] [--freq-tol-pct 5] [--min-mac 0.6]
                   [--bearing-dofs 101:+Y,101:+Z --min-flex-fraction 0.2]
                   [--rule paired|dominant|modes] [--modes 1,2,9] [--truncation] [--max-error-db 1]
                   [--floor-db -20] [--compare-modes 1,2,9,12] [--config RIG.toml] [--speeds 500:6000:500]
                   [--revolutions 4] [--workers 2] [--json]

Correlates the two sets (as ``emacorr correlate``) and keeps the FE modes paired
within ``--freq-tol-pct`` at MAC >= ``--min-mac``, plus (optionally) those that carry
a large share of the static flexibility at the bearing DOFs (``--rule paired``, the default).
``--rule dominant`` keeps the smallest set found whose predicted mesh-order lines at the
sensors stay within ``--max-error-db`` of the converged reference over the sweep; ``--rule
modes`` the FE modes listed in ``--modes``.  Those two, and ``--truncation``, sweep the rig
(``--config``, default the NASA rig) once with its housing's modes to the automatic casing band
(the reference; FE mode numbers are that housing's, so ``--fe`` must be its modes -- checked by
frequency) and report the truncation error per sensor and order of the kept set, of
``--compare-modes`` and of the dominance-chosen set (emacorr.sim.dominance, docs/sim.md).
Every FE mode left out gets a reason.  The output holds the chosen FE modes on all FE DOFs
(unit modal mass as given) and the FE geometry.
"""

from __future__ import annotations

import argparse
import logging

log = logging.getLogger("emacorr")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "select",
        help="choose the reduced FE mode set (paired, dominant or listed modes; truncation error) and write it as UFF 55",
        description="Keep the FE modes that the test confirms (paired, within a frequency tolerance), the dominant "
        "ones (smallest set within X dB of the converged reference) or a listed set; report the truncation error "
        "and why each FE mode is out; write the set as UFF 55 for the simulator.",
    )
    from ._correlate import add_input_options

    add_input_options(p)
    p.add_argument("--out", required=True, metavar="SELECTED.uff", help="output mode file (UFF 55 + geometry)")
    p.add_argument("--freq-tol-pct", type=float, default=5.0, metavar="P",
                   help="keep pairs within P %% in frequency (default 5, as in the paper)")
    p.add_argument("--min-mac", type=float, default=0.6, metavar="M", help="minimum MAC (default 0.6)")
    p.add_argument("--bearing-dofs", metavar="LABELS", help="comma-separated FE DOF labels at the bearings, e.g. 101:+Y,101:+Z")
    p.add_argument("--min-flex-fraction", type=float, default=None, metavar="F",
                   help="also keep modes with at least this share (0..1) of the flexibility at a bearing DOF")
    p.add_argument("--rule", choices=("paired", "dominant", "modes"), default="paired",
                   help="paired (default, the paper's rule), dominant (within --max-error-db of the reference) or "
                        "modes (the FE modes of --modes)")
    p.add_argument("--modes", metavar="N,N,...", help="FE mode numbers (1-based) for --rule modes")
    p.add_argument("--truncation", action="store_true", help="report the truncation error (one reference sweep)")
    p.add_argument("--max-error-db", type=float, default=1.0, metavar="DB",
                   help="bound of --rule dominant and of the dominance-chosen set reported (default 1 dB)")
    p.add_argument("--floor-db", type=float, default=-20.0, metavar="DB",
                   help="lines further below the largest of their sensor and order are left out (default -20)")
    p.add_argument("--compare-modes", metavar="N,N,...", help="another set of FE mode numbers to report")
    p.add_argument("--config", help="simulator TOML of the reference sweep (default: emacorr/data/rig_nasa.toml)")
    p.add_argument("--speeds", help="rpm of the reference sweep: start:stop:step or a comma list (default the config's)")
    p.add_argument("--revolutions", type=int, help="recorded revolutions per speed (default the config's)")
    p.add_argument("--workers", type=int, help="parallel processes (default the config's)")
    p.add_argument("--freq-window-pct", type=float, default=None, help=argparse.SUPPRESS)
    p.add_argument("--json", action="store_true", help="print ONE JSON object describing the selection")
    p.set_defaults(func=run)


def _numbers(text: str, option: str) -> list[int]:
    from ..errors import ParameterError

    try:
        vals = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        vals = []
    if not vals or min(vals) < 1:
        raise ParameterError(f"{option}: expected comma-separated FE mode numbers >= 1, e.g. 1,2,9, found {text!r}")
    return vals


def _reference(args, fe):
    """The reference sweep split by casing mode, checked to number its modes as ``fe`` does."""

    import numpy as np

    from ..errors import ParameterError
    from ..fe import build_housing, load_config, solve_band
    from ..sim.config import casing_band_hz
    from ..sim.dominance import modal_contributions
    from ._simulate import rig_run

    spec, speeds, opts, workers = rig_run(args)
    band = casing_band_hz(spec, speeds)
    hcfg = load_config(spec.raw.get("casing", {}).get("housing") or None)
    log.info("reference: the housing solved to %g Hz, %d speeds", band, len(speeds))
    modes = solve_band(build_housing(hcfg), 0.0, band)
    n = len(fe)
    if len(modes) < n or not np.allclose(modes.frequency_hz[:n], fe.frequency_hz, rtol=1e-6):
        raise ParameterError(f"--fe: the truncation error needs the FE modes of the rig's housing (the reference "
                             f"numbers its modes from 1); the first {n} reference modes "
                             f"({modes.frequency_hz[:3].round(1).tolist()} ... Hz) are not the --fe file's "
                             f"({fe.frequency_hz[:3].round(1).tolist()} ... Hz)")
    # mode numbers checked before the (long) reference sweep
    for opt, text in (("--modes", getattr(args, "modes", None)), ("--compare-modes", getattr(args, "compare_modes", None))):
        bad = [m for m in (_numbers(text, opt) if text else []) if m > len(modes)]
        if bad:
            raise ParameterError(f"{opt}: {bad} are not modes of the reference casing (FE modes 1-{len(modes)}, "
                                 f"0-{band:.0f} Hz)")
    return modal_contributions(spec, modes=modes, housing=hcfg, speeds_rpm=speeds, orders=(1, 2), options=opts,
                               workers=workers)


def run(args) -> int:
    import numpy as np

    from ..dofs import Dofs
    from ..errors import ParameterError
    from ..io import write
    from ..select import choose_modes
    from ._common import check_out_file, emit_json, report_written
    from ._correlate import load_inputs, run_correlation
    from ._fit import MODE_FILE_SUFFIXES

    if not 0.0 <= args.min_mac <= 1.0:
        raise ParameterError(f"--min-mac: expected a value in [0, 1], found {args.min_mac}")
    if args.freq_tol_pct < 0:
        raise ParameterError(f"--freq-tol-pct: expected >= 0, found {args.freq_tol_pct}")
    if not args.max_error_db > 0:
        raise ParameterError(f"--max-error-db: expected > 0 dB, found {args.max_error_db}")
    if not args.floor_db <= 0:
        raise ParameterError(f"--floor-db: expected <= 0 dB, found {args.floor_db}")
    if args.rule == "modes" and not args.modes:
        raise ParameterError("--rule modes needs --modes N,N,...")
    listed = _numbers(args.modes, "--modes") if args.modes else None
    compare = _numbers(args.compare_modes, "--compare-modes") if args.compare_modes else None
    bearing = None
    if args.bearing_dofs:
        try:
            bearing = Dofs.from_labels([s for s in args.bearing_dofs.split(",") if s.strip()])
        except ParameterError as exc:
            raise ParameterError(f"--bearing-dofs: {exc}") from exc
    if args.min_flex_fraction is not None and bearing is None:
        raise ParameterError("--min-flex-fraction needs --bearing-dofs")
    check_out_file(args.out, option="--out", suffixes=MODE_FILE_SUFFIXES)
    test, tgeom, fe, fgeom = load_inputs(args)
    c = run_correlation(args, test, tgeom, fe, fgeom)
    tb = (float(min(test.frequency_hz)), float(max(test.frequency_hz))) if len(test) else None
    sel = choose_modes(fe, c.pairing, freq_tol_pct=args.freq_tol_pct, min_mac=args.min_mac,
                       bearing_dofs=bearing, min_flex_fraction=args.min_flex_fraction, test_band_hz=tb)
    if args.rule == "paired" and len(sel) == 0:
        raise ParameterError(
            f"select: no FE mode is paired within {args.freq_tol_pct:g} % at MAC >= {args.min_mac:g} "
            f"({len(c.pairing)} pairs found); nothing written to {args.out}"
        )
    d = {"rule": args.rule, "n_fe_modes": len(fe)}
    truncation = args.truncation or args.rule != "paired"
    if not truncation:
        modes, kept, left = sel.modes, sel.table(), sel.left_out_table()
        d.update(sel.to_dict())
        reps = []
    else:
        import pandas as pd

        from ..sim.dominance import dominance, explain, set_report, smallest_set

        ref = _reference(args, fe)
        dom = dominance(ref, floor_db=args.floor_db)
        dominant, _ = smallest_set(ref, args.max_error_db, floor_db=args.floor_db)
        idx = {"paired": sel.fe_index, "dominant": dominant}.get(args.rule)
        if idx is None:
            idx = ref.index_of(listed, what="--modes")
        idx = np.sort(np.asarray(idx, dtype=np.int64))
        why = explain(ref, idx, floor_db=args.floor_db, dom=dom)
        paired = dict(zip(sel.fe_index.tolist(), sel.reason))
        out = {j: r for j, _, r in sel.left_out}

        def reason(r: int) -> str:
            base = (paired.get(r) if r in set(idx.tolist()) else out.get(r)) if r < len(fe) else (
                f"above the FE modes given to the correlation (--fe {args.fe}: up to {fe.frequency_hz.max():.0f} Hz)")
            return "; ".join(x for x in (base, why[r]) if x)

        f = ref.frequency_hz
        rest = np.setdiff1d(np.arange(ref.n_modes), idx)
        modes = ref.modes.select(idx)
        kept = pd.DataFrame({"FE mode": idx + 1, "FE (Hz)": f[idx], "Reason": [reason(int(r)) for r in idx]})
        left = pd.DataFrame({"FE mode": rest + 1, "FE (Hz)": f[rest], "Reason": [reason(int(r)) for r in rest]})
        sets = [("kept", idx)]
        if compare:
            sets.append(("compared", ref.index_of(compare, what="--compare-modes")))
        if args.rule != "dominant":
            sets.append((f"dominant within {args.max_error_db:g} dB", dominant))
        reps = [set_report(ref, s, label, floor_db=args.floor_db) for label, s in sets]
        d.update({"selected": kept.rename(columns={"FE mode": "fe_mode", "FE (Hz)": "fe_hz", "Reason": "reason"})
                  .to_dict("records"), "n_selected": len(idx),
                  "left_out": left.rename(columns={"FE mode": "fe_mode", "FE (Hz)": "fe_hz", "Reason": "reason"})
                  .to_dict("records"), "n_reference_modes": ref.n_modes, "reference": ref.source,
                  "max_error_db": args.max_error_db, "floor_db": args.floor_db,
                  "truncation": [r.to_dict() for r in reps]})
    write(args.out, modes=modes, geometry=fgeom)
    log.info("%d FE modes in %s", len(modes), args.out)
    written = report_written(args, [args.out])
    if args.json:
        d["out"] = str(args.out)
        d["written"] = written
        emit_json(d)
    else:
        from ..report.tables import to_markdown

        print(to_markdown(kept.drop(columns=["Reason"]) if "Test mode" in kept else kept), end="")
        if len(left):
            print("left out:")
            print(to_markdown(left), end="")
        for r in reps:
            import pandas as pd

            print(f"truncation error, {r.label} ({len(r.fe_modes)} modes): at most {r.max_error_db:.2f} dB")
            print(to_markdown(pd.DataFrame(r.rows()).drop(columns=["Set", "Modes"])), end="")
        print(f"{len(modes)} of {d.get('n_reference_modes', len(fe))} FE modes written to {args.out}")
    return 0
