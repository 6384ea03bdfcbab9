"""``emacorr select``: the reduced FE mode set for the simulator, written as UFF 55.

    emacorr select --test TEST_MODES --fe FE_MODES --out SELECTED.uff [--test-geometry FILE]
                   [--fe-geometry FILE] [--freq-tol-pct 5] [--min-mac 0.6]
                   [--bearing-dofs 101:+Y,101:+Z --min-flex-fraction 0.2] [--json]

Correlates the two sets (as ``emacorr correlate``) and keeps the FE modes paired
within ``--freq-tol-pct`` at MAC >= ``--min-mac``, plus (optionally) those that carry
a large share of the static flexibility at the bearing DOFs.  The output holds
the chosen FE modes on all FE DOFs (unit modal mass as given) and the FE geometry.
"""

from __future__ import annotations

import argparse
import logging

log = logging.getLogger("emacorr")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "select",
        help="choose the reduced FE mode set (correlated modes within a tolerance) and write it as UFF 55",
        description="Keep the FE modes that the test confirms (paired, within a frequency tolerance) and, "
        "optionally, those dominant at the bearing DOFs; write them as UFF 55 for the simulator.",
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
    p.add_argument("--freq-window-pct", type=float, default=None, help=argparse.SUPPRESS)
    p.add_argument("--json", action="store_true", help="print ONE JSON object describing the selection")
    p.set_defaults(func=run)


def run(args) -> int:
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
    sel = choose_modes(fe, c.pairing, freq_tol_pct=args.freq_tol_pct, min_mac=args.min_mac,
                       bearing_dofs=bearing, min_flex_fraction=args.min_flex_fraction)
    if len(sel) == 0:
        raise ParameterError(
            f"select: no FE mode is paired within {args.freq_tol_pct:g} % at MAC >= {args.min_mac:g} "
            f"({len(c.pairing)} pairs found); nothing written to {args.out}"
        )
    write(args.out, modes=sel.modes, geometry=fgeom)
    log.info("%d of %d FE modes in %s", len(sel), len(fe), args.out)
    written = report_written(args, [args.out])
    if args.json:
        d = sel.to_dict()
        d["out"] = str(args.out)
        d["written"] = written
        d["n_fe_modes"] = len(fe)
        emit_json(d)
    else:
        from ..report.tables import to_markdown

        print(to_markdown(sel.table().drop(columns=["Reason"])), end="")
        print(f"{len(sel)} of {len(fe)} FE modes written to {args.out}")
    return 0
