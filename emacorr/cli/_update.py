"""``emacorr update``: sensitivity-based updating of the housing FE model against test modes.

    emacorr update --test MODES --fe housing [--config TOML] --parameter KEY[:LO:HI] ...
                   [--out updated.toml] [--json]

``--out updated.toml`` writes the updated housing TOML and, beside it, ``updated_table2.{csv,md,
tex,html}`` (Table 2 before and after), ``updated_parameters.{csv,md,tex,html}`` and
``updated_frequencies.png`` (frequency differences before and after).  ``--json`` prints ONE
object::

    {"parameters": [{"key", "before", "after", "std"}], "pairs_before": [{"test_mode", "fe_mode",
     "test_hz", "fe_hz", "diff_pct", "mac"}], "pairs_after": [...], "iterations", "fe_solves",
     "converged", "stop_reason", "elapsed_s", "singular_values", "correlation", "history",
     "warnings", "written"}

Method and limits: docs/update.md.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

from ._correlate import add_input_options

log = logging.getLogger("emacorr")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "update",
        help="update housing FE parameters (thicknesses, material, masses, ...) so its modes match the test",
        description="Sensitivity-based FE model updating of the built-in housing (--fe housing): Bayesian-"
        "regularised Gauss-Newton / Levenberg-Marquardt on the paired frequencies and 1 - MAC, the pairs "
        "re-established by MAC at every iteration, bounds honoured. The FE band reaches at least 1.3 x the "
        "highest test frequency. See docs/update.md.",
    )
    add_input_options(p)
    p.add_argument("--config", metavar="TOML", default=None,
                   help="housing TOML to start from (default: the bundled NASA-rig defaults; same as --fe housing:TOML)")
    p.add_argument("--parameter", action="append", required=True, metavar="KEY[:LO:HI]",
                   help="a TOML key path to update, with optional bounds in SI units, e.g. thickness.top_m:0.005:0.008 "
                   "(repeat for more; keys: thickness.top_m/bottom_m/side_m/end_m, bores.boss_thickness_m, "
                   "material.youngs_modulus_pa/density_kg_m3/poisson_ratio, bores.bearing_mass_kg, masses.NAME.mass_kg, "
                   "mounting.spring_stiffness_n_m2[i], flanges.width_m/thickness_m, ribs[i].width_m/height_m)")
    p.add_argument("--min-mac", type=float, default=0.6, metavar="M", help="minimum MAC of a pair (default 0.6)")
    p.add_argument("--freq-std-pct", type=float, default=0.5, metavar="P",
                   help="test confidence: standard deviation of a test frequency in %% (default 0.5)")
    p.add_argument("--mac-std", type=float, default=0.05, metavar="S",
                   help="test confidence: standard deviation of 1 - MAC (default 0.05)")
    p.add_argument("--no-mac", action="store_true", help="frequencies only (no 1 - MAC rows)")
    p.add_argument("--comac-weights", action="store_true",
                   help="weight the test DOFs of the 1 - MAC rows by their CoMAC over the starting pairs")
    p.add_argument("--prior-std-pct", type=float, default=30.0, metavar="P",
                   help="parameter confidence: prior standard deviation in %% of the start value (default 30)")
    p.add_argument("--max-iterations", type=int, default=20, metavar="N", help="at most N iterations (default 20)")
    p.add_argument("--out", metavar="FILE.toml", default=None,
                   help="write the updated housing TOML here, with Table 2, the parameter table and the "
                   "frequency-difference plot beside it")
    p.add_argument("--json", action="store_true", help="print ONE JSON object on stdout and nothing else")
    p.set_defaults(func=run)


def _check(args) -> None:
    from ..errors import ParameterError

    if not 0.0 <= args.min_mac <= 1.0:
        raise ParameterError(f"--min-mac: expected a value in [0, 1], found {args.min_mac}")
    for opt, val in (("--freq-std-pct", args.freq_std_pct), ("--mac-std", args.mac_std),
                     ("--prior-std-pct", args.prior_std_pct), ("--fe-max-hz", args.fe_max_hz)):
        if not (math.isfinite(val) and val > 0):
            raise ParameterError(f"{opt}: expected a finite value > 0, found {val}")
    if args.max_iterations < 1:
        raise ParameterError(f"--max-iterations: expected >= 1, found {args.max_iterations}")
    if args.tol_m is not None and not (math.isfinite(args.tol_m) and args.tol_m >= 0):
        raise ParameterError(f"--tol-m: expected a finite distance >= 0 m, found {args.tol_m}")


def _config_source(args):
    """(HousingConfig, TOML text, path shown in messages) from --fe housing[:TOML] and --config."""
    from ..errors import ParameterError
    from ..fe import default_config_path, load_config

    spec = args.fe
    if not (spec == "housing" or spec.startswith("housing:")):
        raise ParameterError(f"--fe {spec!r}: update works on the built-in housing model; expected 'housing' or "
                             "'housing:CONFIG.toml' (a mode file cannot be updated)")
    from_fe = spec.split(":", 1)[1] if ":" in spec else None
    if from_fe and args.config:
        raise ParameterError(f"--config {args.config} and --fe {spec}: give the housing TOML once")
    path = Path(args.config or from_fe) if (args.config or from_fe) else default_config_path()
    cfg = load_config(path)
    return cfg, path.read_text(encoding="utf-8"), path


def _tables(res):
    """(Table 2 before/after, parameter table with numbers, parameter table as display strings)."""
    import numpy as np
    import pandas as pd

    from ..correlate import table2

    def t2(r):
        df = table2(r.correlation.pairing)
        return df[df["Test mode"].isin((r.test_index + 1).tolist())]

    b, a = t2(res.before), t2(res.after)
    tbl = b.merge(a.drop(columns=[a.columns[1]]), on="Test mode", how="outer", suffixes=(" before", " after"))
    for c in tbl.columns:
        if c.startswith("FE mode"):
            tbl[c] = tbl[c].astype("Int64")
    start = np.asarray(res.start, float)
    change = np.full(len(start), np.nan)
    nz = start != 0
    change[nz] = (np.asarray(res.values)[nz] / start[nz] - 1.0) * 100.0
    params = pd.DataFrame({"Parameter": [p.key for p in res.parameters], "Before": start, "After": res.values,
                           "Change (%)": change, "Posterior std": res.std})
    return tbl, params, shown_parameters(params)


def shown_parameters(params):
    """The parameter table as display strings (5 significant digits; the CSV keeps full precision)."""
    import numpy as np
    import pandas as pd

    return pd.DataFrame({"Parameter": params["Parameter"],
                         "Before": [f"{x:.5g}" for x in params["Before"]],
                         "After": [f"{x:.5g}" for x in params["After"]],
                         "Change (%)": ["" if not np.isfinite(x) else f"{x:+.2f}" for x in params["Change (%)"]],
                         "Posterior std": [f"{x:.3g}" for x in params["Posterior std"]]})


def run(args) -> int:
    from ..errors import ParameterError
    from ..update import ResponseWeights, parse_parameter, update
    from ..update.configfile import updated_toml
    from ._common import check_out_file, emit_json, report_written
    from ._correlate import _read_geometry, _read_modes

    _check(args)
    # --out writes the TOML with its tables and picture beside it: a missing folder is made (after
    # the update has run), as the folder outputs of the other commands are
    new_folder = None
    suffixes = {".toml": "updated housing TOML"}
    if args.out is not None and not Path(args.out).resolve().parent.exists():
        from ..study.config import check_out_dir

        new_folder = check_out_dir(Path(args.out).resolve().parent, option="--out").resolve()
        if Path(args.out).suffix.lower() != ".toml":
            raise ParameterError(f"--out {args.out}: expected a file name ending in .toml (updated housing TOML); "
                                 f"found {Path(args.out).suffix or 'no extension'!r}")
        out = Path(args.out)
    else:
        out = check_out_file(args.out, option="--out", suffixes=suffixes)
    cfg, text, src = _config_source(args)
    params = [parse_parameter(cfg, s) for s in args.parameter]
    test, tgeom = _read_modes(args.test, "test")
    if args.test_geometry:
        tgeom = _read_geometry(args.test_geometry, "test")
    if args.fe_geometry:
        raise ParameterError("--fe-geometry: the housing model brings its own geometry; leave it out")
    opts = {}
    if tgeom is not None:
        opts = {"tol_m": args.tol_m, "check_scale": not args.no_scale_check}
    if args.align_nodes:
        if tgeom is None:
            raise ParameterError("--align-nodes needs a test geometry (in the mode file or --test-geometry)")
        from ..correlate import rigid_fit
        from ..fe import build_housing
        from ._correlate import parse_node_pairs

        t_ids, f_ids = parse_node_pairs(args.align_nodes)
        fgeom = build_housing(cfg).geometry  # the mesh does not change while updating
        opts["alignment"] = rigid_fit(tgeom.coordinates_of(t_ids), fgeom.coordinates_of(f_ids))
    if getattr(args, "complex_shapes", False):
        opts["shapes"] = "complex"  # as emacorr correlate --complex-shapes (default: real approximation)
    band = max(args.fe_max_hz, 1.3 * float(max(test.frequency_hz)))
    if args.comac_weights and args.no_mac:
        raise ParameterError("--comac-weights weights the 1 - MAC rows, which --no-mac leaves out; give one of them")
    w = ResponseWeights(freq_std=args.freq_std_pct / 100.0, mac_std=args.mac_std, use_mac=not args.no_mac,
                        comac_weighted=args.comac_weights)
    res = update(cfg, params, test, test_geometry=tgeom, fe_max_hz=band, min_mac=args.min_mac, weights=w,
                 prior_std=args.prior_std_pct / 100.0, max_iterations=args.max_iterations, **opts)
    files = []
    tbl, ptbl, pshown = _tables(res)
    if out is not None:
        from .._atomic import atomic_write_text

        if new_folder is not None:
            new_folder.mkdir(parents=True, exist_ok=True)
        from ..report.correlation_plots import plot_update_differences, save_figure
        from ..report.tables import to_csv, write_tables

        toml = updated_toml(text, cfg, list(res.parameters), res.values, res.std, source=str(src))
        header = (f"# Housing updated by `emacorr update` against {args.test} ({res.iterations} iterations, "
                  f"{res.fe_solves} FE solves, {'converged' if res.converged else 'NOT converged'}: {res.stop_reason}); "
                  f"started from {src}\n")
        atomic_write_text(out, header + toml)
        files.append(out)
        stem = out.with_suffix("")
        files += write_tables(tbl, out.parent, f"{stem.name}_table2",
                              title="Natural frequencies: test against FE, before and after updating").values()
        files += write_tables(pshown, out.parent, f"{stem.name}_parameters", title="Updated parameters",
                              formats=("md", "tex", "html")).values()
        atomic_write_text(out.parent / f"{stem.name}_parameters.csv", to_csv(ptbl))  # full precision
        files.append(out.parent / f"{stem.name}_parameters.csv")
        ax = plot_update_differences([str(int(i)) for i in tbl["Test mode"]], tbl["Difference (%) before"],
                                     tbl["Difference (%) after"].fillna(0.0))
        files.append(save_figure(ax, out.parent / f"{stem.name}_frequencies.png"))
    written = report_written(args, files)
    if args.json:
        emit_json({**res.to_dict(), "written": written})
    else:
        from ..report.tables import to_markdown

        print(to_markdown(pshown), end="")
        print()
        print(to_markdown(tbl), end="")
        print(f"{res.iterations} iterations, {res.fe_solves} FE solves, {res.elapsed_s:.1f} s, "
              f"{'converged' if res.converged else 'not converged'} ({res.stop_reason})")
    return 0
