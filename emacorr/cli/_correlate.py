"""``emacorr correlate``: test modes against FE modes -> pairs, Table 2, MAC and shape pictures.

    emacorr correlate --test TEST_MODES --fe FE_MODES [--test-geometry FILE] [--fe-geometry FILE]
                      [--min-mac M] [--freq-window-pct P] [--out DIR] [--json] [--gif]

``--fe housing`` (or ``housing:CONFIG.toml``) solves the built-in housing FE
model (emacorr.fe) in 0..``--fe-max-hz`` instead of reading a file.  Mode
files are anything :func:`emacorr.read` reads (UFF 55/2414 with 15/2411/82/2412
geometry, ...); a geometry in the mode file itself is used unless a separate
geometry file is given.  With both geometries the DOFs are mapped by position,
otherwise by node id.
"""

from __future__ import annotations

import logging
from pathlib import Path

log = logging.getLogger("emacorr")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "correlate",
        help="correlate test modes with FE modes (MAC, pairing, Table 2, pictures)",
        description="Map FE modes onto the test DOFs, compute the MAC matrix, pair the modes optimally and report "
        "the paper's Table 2 (test mode, experimental Hz, FE mode, analytical Hz, difference %, MAC).",
    )
    add_input_options(p)
    p.add_argument("--min-mac", type=float, default=0.6, metavar="M", help="minimum MAC of a pair (default 0.6)")
    p.add_argument("--freq-window-pct", type=float, default=None, metavar="P",
                   help="pairs must also lie within P %% in frequency (default: no window)")
    p.add_argument("--out", metavar="DIR", help="write table2.{csv,md,tex,html}, mac.png, frequencies.png and "
                   "pair_XX.png shape pictures here")
    p.add_argument("--gif", action="store_true", help="with --out: also an animated GIF per pair")
    p.add_argument("--max-pictures", type=int, default=12, metavar="N", help="shape pictures for at most N pairs (default 12)")
    p.add_argument("--json", action="store_true", help="print ONE JSON object with the pairs on stdout")
    p.set_defaults(func=run)


def add_input_options(p) -> None:
    """The test and FE inputs and how they are mapped and paired (shared with ``emacorr select``)."""
    p.add_argument("--freq-weight", type=float, default=1.0, metavar="W",
                   help="pairing score MAC - W x |df|/f (default 1: 0.01 MAC per %% frequency difference; 0 = MAC only)")
    p.add_argument("--ambiguity-margin", type=float, default=0.02, metavar="D",
                   help="warn about pairs with another candidate within D of the pair's MAC (default 0.02)")
    p.add_argument("--test", required=True, metavar="TEST_MODES", help="test (EMA) mode file")
    p.add_argument("--fe", required=True, metavar="FE_MODES",
                   help="FE mode file, or 'housing[:CONFIG]' to solve the built-in housing model")
    p.add_argument("--test-geometry", metavar="FILE", help="geometry file of the test nodes")
    p.add_argument("--fe-geometry", metavar="FILE", help="geometry file of the FE nodes")
    p.add_argument("--tol-m", type=float, default=None, metavar="METRES",
                   help="how far a test point may lie from the FE surface (default: half the FE mesh size)")
    p.add_argument("--no-scale-check", action="store_true", help="skip the test/FE geometry size (units) check")
    p.add_argument("--align-nodes", metavar="T:F,...",
                   help="rigid best fit of the test frame onto the FE frame from >= 3 node pairs "
                   "(test node id : FE node id, comma-separated), when the two frames differ")
    p.add_argument("--fe-max-hz", type=float, default=3000.0, help="band top for --fe housing (default 3000 Hz)")
    p.add_argument("--complex-shapes", action="store_true",
                   help="MAC of complex test shapes as they are (from 'emacorr fit --complex-shapes --out'); "
                   "default: the real normal-mode approximation of complex shapes, as for the API")


def parse_node_pairs(text: str) -> tuple[list[int], list[int]]:
    """'101:5,102:17' -> ([101, 102], [5, 17]) with an error naming --align-nodes."""
    from ..errors import ParameterError

    t, f = [], []
    for item in [x for x in str(text).split(",") if x.strip()]:
        a, sep, b = item.partition(":")
        try:
            if not sep:
                raise ValueError
            t.append(int(a))
            f.append(int(b))
        except ValueError:
            raise ParameterError(
                f"--align-nodes: expected comma-separated TEST:FE node id pairs (e.g. 101:5,102:17,103:33), "
                f"found {item.strip()!r}"
            ) from None
    if len(t) < 3:
        raise ParameterError(f"--align-nodes: needs at least 3 node pairs, found {len(t)}")
    return t, f


def _read_modes(path: str, what: str):
    from .. import read
    from ..errors import FileFormatError

    c = read(path)
    if c.modes is None:
        raise FileFormatError(f"{path}: expected {what} mode shapes (UFF 55 or 2414), found none in the file")
    return c.modes, c.geometry


def _read_geometry(path: str, what: str, option: str, modes):
    from ._common import read_geometry

    return read_geometry(path, option=option, nodes=modes.dofs.unique_nodes(), what=f"{what} modes").geometry


def load_fe(spec: str, max_hz: float):
    """FE modes and geometry from a file, or from the built-in housing model ('housing[:CONFIG]')."""
    if spec == "housing" or (spec.startswith("housing:") and not Path(spec).exists()):
        from ..fe import housing_modes, load_config

        cfg_path = spec.split(":", 1)[1] if ":" in spec else None
        log.info("solving the housing FE model, 0..%g Hz", max_hz)
        return housing_modes(load_config(cfg_path), f_lo_hz=0.0, f_hi_hz=max_hz)
    return _read_modes(spec, "FE")


def load_inputs(args):
    """(test modes, test geometry, FE modes, FE geometry) from the common options."""
    test, tgeom = _read_modes(args.test, "test")
    fe, fgeom = load_fe(args.fe, args.fe_max_hz)
    if args.test_geometry:
        tgeom = _read_geometry(args.test_geometry, "test", "--test-geometry", test)
    if args.fe_geometry:
        fgeom = _read_geometry(args.fe_geometry, "FE", "--fe-geometry", fe)
    return test, tgeom, fe, fgeom


def run_correlation(args, test, tgeom, fe, fgeom):
    from ..correlate import correlate
    from ..errors import ParameterError

    spatial = tgeom is not None and fgeom is not None
    opts = {}
    if spatial:
        opts = {"tol_m": args.tol_m, "check_scale": not args.no_scale_check}
    if getattr(args, "align_nodes", None):
        if not spatial:
            raise ParameterError("--align-nodes needs both a test and an FE geometry")
        from ..correlate import rigid_fit

        t_ids, f_ids = parse_node_pairs(args.align_nodes)
        tr = rigid_fit(tgeom.coordinates_of(t_ids), fgeom.coordinates_of(f_ids))
        log.info("rigid alignment from %d node pairs: rms residual %.3g m", len(t_ids), tr.rms_residual_m)
        opts["alignment"] = tr
    import math

    fw = getattr(args, "freq_weight", 1.0)
    am = getattr(args, "ambiguity_margin", 0.02)
    if not (math.isfinite(fw) and fw >= 0):
        raise ParameterError(f"--freq-weight: expected a finite value >= 0, found {fw}")
    if not (math.isfinite(am) and am >= 0):
        raise ParameterError(f"--ambiguity-margin: expected a finite value >= 0, found {am}")
    shapes = "complex" if getattr(args, "complex_shapes", False) else "real"
    if shapes == "complex" and not test.is_complex:
        from ._common import warn

        warn(f"--complex-shapes: {args.test} holds real shapes (write complex ones with 'emacorr fit "
             f"--complex-shapes --out'); the MAC is of real shapes")
    return correlate(test, fe, test_geometry=tgeom if spatial else None, fe_geometry=fgeom if spatial else None,
                     min_mac=args.min_mac, freq_window_pct=args.freq_window_pct, shapes=shapes, freq_weight=fw,
                     ambiguity_margin=am, **opts)


def write_outputs(out_dir: Path, c, tgeom, fgeom, *, gif: bool = False, max_pictures: int = 12,
                  max_pictures_option: str = "--max-pictures") -> list[Path]:
    """Table 2 in four formats, the MAC and frequency plots, shape pictures per pair.

    A cap on the pictures is said in one warning naming ``max_pictures_option`` (the study
    passes its key)."""
    import numpy as np

    from ..correlate.mac import modal_scale_factor
    from ..report.correlation_plots import plot_frequencies, plot_mac, save_figure
    from ..report.tables import write_tables

    written = list(write_tables(c.table2(), out_dir, "table2",
                                title=f"Natural frequencies: test against FE; {c.mac_label}").values())
    p = c.pairing
    ax = plot_mac(c.mac, test_hz=c.test.frequency_hz, fe_hz=c.fe.frequency_hz,
                  pairs=list(zip(p.test_index.tolist(), p.fe_index.tolist())))
    written.append(save_figure(ax, out_dir / "mac.png"))
    if len(p):
        ax = plot_frequencies(p.test_hz, p.fe_hz, mac=p.mac,
                              labels=[f"{i + 1}/{j + 1}" for i, j in zip(p.test_index, p.fe_index)])
        written.append(save_figure(ax, out_dir / "frequencies.png"))
    else:
        log.warning("no pairs: frequencies.png and shape pictures are not written")
    if tgeom is None or fgeom is None:
        if len(p):
            log.warning("shape pictures need both geometries; none written")
        return written
    from ..report.shapes3d import write_pair_gif, write_pair_png

    a = np.asarray(c.test.shapes)[:, p.test_index]
    b = np.asarray(c.fe_at_test.shapes)[:, p.fe_index]
    signs = np.sign(np.real(modal_scale_factor(a, b))) if len(p) else np.zeros(0)
    if len(p) > max_pictures:
        from ._common import warn

        warn(f"{max_pictures_option} {max_pictures}: shape pictures for the first {max_pictures} of {len(p)} pairs; "
             f"all {len(p)} are in table2.csv")
    for k in range(min(len(p), max_pictures)):
        i, j = int(p.test_index[k]), int(p.fe_index[k])
        s = float(signs[k]) or 1.0
        name = f"pair_{k + 1:02d}_test{i + 1}_fe{j + 1}"
        written.append(write_pair_png(out_dir / f"{name}.png", c.test, tgeom, i, c.fe, fgeom, j, fe_sign=s,
                                      mac=float(p.mac[k])))
        if gif:
            written.append(write_pair_gif(out_dir / f"{name}.gif", c.test, tgeom, i, c.fe, fgeom, j, fe_sign=s))
    return written


def run(args) -> int:
    from ..errors import ParameterError
    from ._common import emit_json, ensure_out_dir, report_written

    if not 0.0 <= args.min_mac <= 1.0:
        raise ParameterError(f"--min-mac: expected a value in [0, 1], found {args.min_mac}")
    if args.max_pictures < 0:
        raise ParameterError(f"--max-pictures: expected >= 0, found {args.max_pictures}")
    import math

    if args.freq_window_pct is not None and not (math.isfinite(args.freq_window_pct) and args.freq_window_pct >= 0):
        raise ParameterError(f"--freq-window-pct: expected a finite value >= 0 %, found {args.freq_window_pct}")
    if args.tol_m is not None and not (math.isfinite(args.tol_m) and args.tol_m >= 0):
        raise ParameterError(f"--tol-m: expected a finite distance >= 0 m, found {args.tol_m}")
    if not (math.isfinite(args.fe_max_hz) and args.fe_max_hz > 0):
        raise ParameterError(f"--fe-max-hz: expected a finite frequency > 0 Hz, found {args.fe_max_hz}")
    test, tgeom, fe, fgeom = load_inputs(args)
    c = run_correlation(args, test, tgeom, fe, fgeom)  # warns (EmacorrWarning) about unmatched test DOFs
    if args.out:
        out = ensure_out_dir(args.out)
        files = write_outputs(out, c, tgeom, fgeom, gif=args.gif, max_pictures=args.max_pictures)
    written = report_written(args, files if args.out else [])
    if args.json:
        emit_json({**c.to_dict(), "written": written})
    else:
        from ..report.tables import to_markdown

        print(to_markdown(c.table2()), end="")
        if len(c.pairing.unpaired_test):
            print(f"unpaired test modes: {(c.pairing.unpaired_test + 1).tolist()}")
        if len(c.pairing.unpaired_fe):
            print(f"unpaired FE modes: {(c.pairing.unpaired_fe + 1).tolist()}")
    return 0
