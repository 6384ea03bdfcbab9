"""``emacorr fit FRF_FILE [--geometry FILE] --band F_LO F_HI [--max-order N] [--modes F1,F2,...] [--out modes.uff] [--plot DIR] [--json]``.

pLSCF over orders 2..N (N from the data unless given), stabilization, automatic pole selection (or the poles
nearest to ``--modes``), LSFD shapes with residuals, quality indicators.
``--out`` writes the real (normal-mode) approximation as UFF 55 (unit modal
mass when a driving point exists), with the geometry when ``--geometry`` is
given; with ``--complex-shapes`` the complex shapes instead (UFF 55 complex), for
``emacorr correlate --complex-shapes``.  ``--plot DIR`` writes ``stabilization.png``, ``cmif.png``,
``frf_overlay.png`` (and ``coherence.png`` when the FRFs carry coherence).
``--json`` prints ONE object::

    {"modes": [{"frequency_hz", "damping_ratio", "mpc", "mcf", "mpd_deg", "refined", "frequency_shift",
                "confidence", "n_orders", "onset_order", "share"}, ...],
     "reconstruction_error", "elapsed_s", "order_range": {"min_order", "max_order", "step",
     "n_modes_estimate", "source", "raised", "reason"}, "band_hz", "fit_band_hz",
     "refinement": {"n_refined", "n_poles", "misfit_before", "misfit_after", "n_evaluations", "note"},
     "rejected_columns": [{"frequency_hz", "damping_ratio", "n_orders", "onset_order", "share",
     "reason", "detail"}, ...], "warnings": [...], "written": [paths]}

Without ``--max-order`` the orders are chosen from the data (one stderr line says which and why).
The selected poles of a set of at most 64 FRFs are then refined on the FRF lines around each mode
(``emacorr.ema.refine``; ``--refine`` for any set, ``--no-refine`` keeps the stabilization
diagram's poles; ``--modes`` never refines).

Every file written is listed on stderr (``emacorr: wrote PATH (SIZE)``) and in ``"written"``.
"""

from __future__ import annotations

import contextlib
import logging
import sys

__all__ = ["add_parser", "run"]

log = logging.getLogger("emacorr")

#: what ``--out`` of ``fit`` (and ``select``) takes: mode shapes as UFF 55 or CSV
MODE_FILE_SUFFIXES = {".uff": "universal file, UFF 55", ".unv": "universal file, UFF 55", ".csv": "CSV table"}


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "fit",
        help="identify modes (pLSCF + stabilization + LSFD) from an FRF file",
        description="Poly-reference LSCF poles over a range of model orders, automatic or manual pole "
        "selection, LSFD mode shapes and residuals, MPC/MPD/MCF and FRF reconstruction error.",
    )
    p.add_argument("frf_file", metavar="FRF_FILE", help="file holding the FRFs (UFF 58/58b, CSV ...)")
    p.add_argument("--geometry", default=None, metavar="FILE", help="geometry file (merged; written with --out)")
    p.add_argument("--band", nargs=2, type=float, required=True, metavar=("F_LO", "F_HI"), help="band in Hz")
    from ._common import add_text_options

    add_text_options(p, "a plain one-complex-per-line text FRF_FILE")
    p.add_argument("--max-order", type=int, default=None,
                   help="highest model order (default: chosen from the data, see docs/ema.md); a mode's column "
                        "must be stable at 20 %% of the orders clustered (above 6000 stable poles every k-th "
                        "order, the criteria counted over those)")
    p.add_argument("--min-order", type=int, default=2, help="lowest model order (default 2)")
    p.add_argument("--modes", default=None, metavar="F1,F2,...", help="pick the poles nearest these frequencies (Hz)")
    p.add_argument("--freq-tol", type=float, default=0.01, help="stability tolerance in frequency (default 0.01)")
    p.add_argument("--damp-tol", type=float, default=0.05, help="stability tolerance in damping (default 0.05)")
    p.add_argument("--vec-tol", type=float, default=0.02, help="stability tolerance 1-MAC of participation (0.02)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--refine", action="store_true",
                   help="refine each pole on the FRF lines around its mode whatever the number of FRFs (default: "
                        "only for sets of at most 64 FRFs, docs/ema.md)")
    g.add_argument("--no-refine", action="store_true", help="keep the poles of the stabilization diagram")
    p.add_argument("--weight-outputs", action="store_true",
                   help="estimate the poles with each response divided by its RMS over the band (PolyMAX output "
                        "weighting: the poles do not depend on each response's units or scale; residues fitted "
                        "to the data as given; docs/ema.md)")
    p.add_argument("--out", default=None, metavar="FILE", help="write modes as UFF 55 (.uff/.unv) or CSV")
    p.add_argument("--complex-shapes", action="store_true",
                   help="--out writes the complex shapes (UFF 55 complex) instead of their real normal-mode approximation")
    p.add_argument("--plot", default=None, metavar="DIR", help="write the stabilization, CMIF and FRF overlay PNGs")
    p.add_argument("--json", action="store_true", help="print ONE JSON object on stdout")
    p.set_defaults(func=run)


def run(args) -> int:
    import numpy as np

    from ..errors import ParameterError
    from ..io import merge_contents, read
    from ._common import (
        check_geometry,
        check_out_file,
        emit_json,
        parse_float_list,
        read_geometry,
        report_written,
        text_read_options,
    )

    # every input and output checked before the (long) fit
    check_out_file(args.out, option="--out", suffixes=MODE_FILE_SUFFIXES)
    opts = text_read_options([args.frf_file], args)
    c = read(args.frf_file, **opts)
    if c.frf is None:
        hint = " (time data: run 'emacorr frf' first)" if c.time is not None else ""
        raise ParameterError(f"FRF_FILE {args.frf_file}: holds no FRFs{hint}")
    if args.geometry:
        nodes = np.concatenate([c.frf.responses.unique_nodes(), c.frf.references.unique_nodes()])
        g = read_geometry(args.geometry, option="--geometry")
        own = c.geometry.merge(g.geometry) if c.geometry is not None and c.geometry.n_nodes else g.geometry
        check_geometry(own, nodes, option="--geometry", path=args.geometry, what="FRFs")
        c = merge_contents([c, g])
    f_lo, f_hi = float(c.frf.frequency_hz[0]), float(c.frf.frequency_hz[-1])
    # (a band wholly outside the data is an error of the fit, not a warning)
    if (args.band[0] < f_lo or args.band[1] > f_hi) and args.band[0] < f_hi and args.band[1] > f_lo:
        from ._common import warn

        warn(f"--band {args.band[0]:g} {args.band[1]:g}: the FRFs of {args.frf_file} hold {f_lo:g}-{f_hi:g} Hz; "
             f"fitting {max(args.band[0], f_lo):g}-{min(args.band[1], f_hi):g} Hz")
    from ..ema import fit

    modes_hz = parse_float_list(args.modes, name="--modes") if args.modes else None
    plot_dir = created = None
    if args.plot:
        from pathlib import Path

        from ._common import ensure_out_dir

        # before any work or output: a bad --plot folder must not leave a --out file behind
        created = not Path(args.plot).exists()
        plot_dir = ensure_out_dir(args.plot, option="--plot")
    lo, hi = args.band
    try:
        r = fit(
            c.frf,
            band_hz=(lo, hi),
            max_order=args.max_order,
            min_order=args.min_order,
            modes_hz=modes_hz,
            freq_tol=args.freq_tol,
            damp_tol=args.damp_tol,
            vec_tol=args.vec_tol,
            refine=True if getattr(args, "refine", False) else False if getattr(args, "no_refine", False) else "auto",
            output_weights=bool(getattr(args, "weight_outputs", False)),
        )
    except BaseException:
        if created:  # a failed fit leaves no empty --plot folder of its own making
            with contextlib.suppress(OSError):
                plot_dir.rmdir()
        raise
    op = r.order_plan  # fit's warnings (order ceiling) reached stderr through the EmacorrWarning hook
    if not getattr(args, "quiet", False):
        print(f"emacorr: model orders {op.min_order}..{op.max_order} ({op.source}: {op.reason})", file=sys.stderr)
    files = []
    if plot_dir is not None:
        files += _plots(r, plot_dir)
    if args.out:
        from ..io import write

        modes = r.modes if args.complex_shapes else r.normal_modes
        write(args.out, modes=modes, geometry=c.geometry)
        log.info("%s: %d %s modes, %s", args.out, len(modes), "complex" if modes.is_complex else "real", modes.scaling)
        files.append(args.out)
    summary = r.summary()
    summary["written"] = report_written(args, files)
    if args.json:
        emit_json(summary)
    else:
        print(f"{len(r.modes)} modes in {lo:g}..{hi:g} Hz (scaling {r.modes.scaling}), "
              f"reconstruction error {r.reconstruction.overall:.3%}, {r.elapsed_s:.2f} s")
        for k, m in enumerate(summary["modes"], 1):
            print(f"  {k:3d}  {m['frequency_hz']:10.3f} Hz  zeta {m['damping_ratio']:.4%}  "
                  f"MPC {m['mpc']:.3f}  MCF {m['mcf']:.3f}")
    return 0


def _plots(r, folder) -> list:
    from .._atomic import atomic_path
    from ..report.ema_plots import frf_unit, plot_cmif, plot_coherence, plot_frf_overlay, plot_stabilization
    from ._common import ensure_out_dir

    out = ensure_out_dir(folder)
    band = r.band_frf
    figs = {
        "stabilization.png": plot_stabilization(r.stabilization, frequency_hz=band.frequency_hz, curve=r.cmif[0],
                                                selected_hz=r.modes.frequency_hz, rejected=r.rejected,
                                                band_hz=(band.frequency_hz[0], band.frequency_hz[-1]),
                                                unit=frf_unit(band.kind)),
        "cmif.png": plot_cmif(band.frequency_hz, r.cmif, selected_hz=r.modes.frequency_hz, unit=frf_unit(band.kind)),
        "frf_overlay.png": plot_frf_overlay(band, r.synthesised),
    }
    if band.coherence is not None:
        figs["coherence.png"] = plot_coherence(band)
    for name, ax in figs.items():
        with atomic_path(out / name) as tmp:
            ax.figure.savefig(tmp, dpi=110)
    return [out / n for n in figs]
