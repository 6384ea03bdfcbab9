"""``emacorr fe housing``: build the parametric housing, solve the band, export.

    emacorr fe housing [--config FILE] [--band F_LO F_HI] [--out fe_modes.uff]
                       [--export-inp model.inp] [--export-vtu modes.vtu] [--json]

``--json`` prints ONE object::

    {"n_nodes", "n_dof", "n_elements", "rigid_body_modes", "modes": [{"frequency_hz"}, ...], "elapsed_s",
     "written": [paths]}

Without ``--json`` a short table goes to stdout.  Logs go to stderr.
"""

from __future__ import annotations

import logging
import time

__all__ = ["add_parser", "run"]

log = logging.getLogger("emacorr")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("fe", help="FE model of the gearbox housing", description="Finite-element casing model.")
    sub = p.add_subparsers(dest="fe_command", metavar="FE_COMMAND")
    h = sub.add_parser(
        "housing",
        help="build the parametric housing and solve its modes in a band",
        description="Build the plate/beam housing model (NASA-rig defaults or --config TOML), solve all modes "
        "in the band by shift-invert Lanczos (Sturm-checked), write modes and exports.",
    )
    h.add_argument("--config", metavar="FILE", default=None, help="housing TOML (default: bundled NASA-rig defaults)")
    h.add_argument("--band", nargs=2, type=float, metavar=("F_LO", "F_HI"), default=(0.0, 3000.0),
                   help="frequency band in Hz (default 0 3000)")
    h.add_argument("--element-size", type=float, default=None, metavar="M", help="override [mesh] element_size_m (m)")
    h.add_argument("--out", metavar="FILE", default=None, help="write the modes and nodes as UFF (see --uff-dataset)")
    h.add_argument("--uff-dataset", type=int, choices=(55, 2414), default=55,
                   help="mode records of --out: 55 with 15 nodes (default) or 2414 with 2411 nodes")
    h.add_argument("--export-inp", metavar="FILE", default=None, help="write a CalculiX/Abaqus input deck")
    h.add_argument("--export-vtu", metavar="FILE", default=None, help="write mesh and mode shapes as VTK .vtu")
    h.add_argument("--json", action="store_true", help="print ONE JSON object on stdout and nothing else")
    h.set_defaults(func=run)
    p.set_defaults(func=_help(p))


def _help(parser):
    """`emacorr fe` without a sub-command: one error line (exit 2), like every other bad input."""

    def show(args) -> int:
        from ..errors import ParameterError

        raise ParameterError(f"fe: expected a sub-command (housing); see '{parser.prog} --help'")

    return show


def run(args) -> int:
    from ..fe import build_housing, load_config, solve_band
    from ..fe.export import write_inp, write_uff, write_vtu
    from ._common import check_out_file, emit_json, report_written

    t0 = time.perf_counter()
    # every output folder must exist before the (long) solve: a bad path fails at once and no
    # output is written before another one fails
    # output is written before another one fails; each extension must fit its option
    check_out_file(args.out, option="--out", suffixes={".uff": "universal file", ".unv": "universal file"})
    check_out_file(args.export_inp, option="--export-inp", suffixes={".inp": "CalculiX/Abaqus input deck"})
    check_out_file(args.export_vtu, option="--export-vtu", suffixes={".vtu": "VTK unstructured grid"})
    cfg = load_config(args.config)
    if args.element_size is not None:
        import math

        from ..errors import ParameterError

        if not (math.isfinite(args.element_size) and args.element_size > 0):
            raise ParameterError(f"--element-size: expected a mesh size > 0 m, found {args.element_size:g}")
        cfg = cfg.with_(element_size_m=float(args.element_size))
    f_lo, f_hi = args.band
    model = build_housing(cfg)
    log.info("built %r", model)
    modes = solve_band(model, f_lo, f_hi)
    summary = fe_summary(model, modes, f_lo, f_hi)
    n_rb = summary["rigid_body_modes"]
    files = []
    if args.out:
        write_uff(modes, model.geometry, args.out, modes_dataset=args.uff_dataset)
        files.append(args.out)
    if args.export_inp:
        write_inp(model, args.export_inp, n_modes=max(1, len(modes)), f_lo_hz=None, f_hi_hz=None)
        files.append(args.export_inp)
    if args.export_vtu:
        write_vtu(model, modes, args.export_vtu)
        files.append(args.export_vtu)
    written = report_written(args, files)
    elapsed = time.perf_counter() - t0
    if args.json:
        emit_json({**summary, "elapsed_s": elapsed, "written": written})
    else:
        print(f"{model!r}")
        print(f"{len(modes)} modes in {f_lo:g}-{f_hi:g} Hz ({n_rb} rigid-body), {elapsed:.1f} s")
        for k, f in enumerate(modes.frequency_hz, 1):
            print(f"{k:4d} {f:10.1f} Hz")
    return 0


def fe_summary(model, modes, f_lo: float, f_hi: float) -> dict:
    """The ``--json`` object of ``emacorr fe housing`` without ``elapsed_s`` (also the study's fe stage)."""
    from ..fe import rigid_body_count

    n_rb = rigid_body_count(modes.frequency_hz, max(1.0, 1e-3 * f_hi)) if f_lo <= 0 else 0
    return {
        "n_nodes": model.n_nodes,
        "n_dof": model.n_dof,
        "n_elements": model.n_elements,
        "rigid_body_modes": n_rb,
        "modes": [{"frequency_hz": float(f)} for f in modes.frequency_hz],
    }
