"""``emacorr simulate``: gear-rotor-casing speed sweep -> spectra, waterfall, orbits, dynamic factor."""

from __future__ import annotations

import logging
import time

log = logging.getLogger("emacorr")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="transient gear-rotor-casing simulation over a speed sweep",
        description="Simulate the gearbox (rotor FE + bearings + casing modes + tooth-pair mesh) at constant "
                    "speeds; default configuration: the NASA rig in the default FE housing.",
    )
    p.add_argument("--config", help="simulator TOML (default: emacorr/data/rig_nasa.toml)")
    p.add_argument("--casing-modes", help="file with a reduced casing mode set (unit modal mass), e.g. UFF 55")
    p.add_argument("--speeds", help="rpm: start:stop:step (stop included) or a comma list (default from the config)")
    p.add_argument("--revolutions", type=int, help="recorded revolutions per speed (default from the config)")
    p.add_argument("--workers", type=int, help="parallel processes (default from the config)")
    p.add_argument("--dask", metavar="ADDRESS", help="run the speed groups on a dask.distributed scheduler")
    p.add_argument("--out", help="folder for summary.csv, mesh_orders.csv, spectra.npz (compressed), speed-frequency "
                   "maps, mesh-order, orbit and dynamic-factor PNGs")
    p.add_argument("--json", action="store_true", help="print ONE JSON object with the results")
    p.add_argument("--time-histories", action="store_true",
                   help="also write OUT/time_histories.h5: the recorded sensor accelerations per speed (HDF5 run "
                        "layout, docs/operating.md), the predicted side of 'emacorr compare'; needs --out")
    p.add_argument("--refine-peaks", action="store_true",
                   help="refine the speed of every resonance peak of the mesh-order lines (JSON 'peaks' converged to "
                        "2 rpm; costs a few extra batched runs); default: the grid's own maxima")
    p.set_defaults(func=run)


def rig_run(args):
    """``(spec, speeds_rpm, RunOptions, workers)`` of the rig TOML ``--config`` with the
    ``--speeds``, ``--revolutions`` and ``--workers`` overrides (simulate and select's reference sweep)."""
    from dataclasses import replace

    from ..errors import ParameterError
    from ..sim.config import load_rig, parse_speeds

    spec = load_rig(args.config)
    speeds = parse_speeds(args.speeds, name="--speeds") if args.speeds else spec.speeds_rpm
    opts = spec.run
    if args.revolutions is not None:
        if args.revolutions < 1:
            raise ParameterError(f"--revolutions: expected >= 1, found {args.revolutions}")
        opts = replace(opts, record_revolutions=args.revolutions)
    workers = spec.workers if args.workers is None else args.workers
    if workers < 1:
        raise ParameterError(f"--workers: expected >= 1, found {workers}")
    return spec, speeds, opts, workers


def run(args) -> int:
    from ..errors import DimensionError, ParameterError
    from ..sim.config import build_rig, casing_band_hz
    from ..sim.model import assemble, reduce
    from ..sim.sweep import sweep
    from ._common import emit_json, ensure_out_dir, report_written

    t0 = time.perf_counter()
    spec, speeds, opts, workers = rig_run(args)
    if getattr(args, "time_histories", False) and not args.out:
        raise ParameterError("--time-histories: needs --out (the folder the time histories are written to)")
    modes = geometry = None
    if args.casing_modes:
        from .. import read

        contents = read(args.casing_modes)
        modes, geometry = contents.modes, contents.geometry
        if modes is None:
            raise ParameterError(f"--casing-modes {args.casing_modes}: the file holds no mode set")
    log.info("building the model (%s)", spec.source)
    try:
        cfg = build_rig(spec, casing_modes=modes, speeds_rpm=speeds, casing_geometry=geometry)
    except (ParameterError, DimensionError) as exc:
        if modes is not None and str(exc).startswith("casing modes"):  # the file does not fit the housing
            raise type(exc)(f"--casing-modes {args.casing_modes}: {exc}") from None
        raise
    msys = reduce(assemble(cfg), spec.rotor_mode_cutoff_hz)
    log.info("%d modal DOFs (%d rotor, %d casing); sweeping %d speeds", msys.n, msys.n_rotor, msys.n - msys.n_rotor,
             len(speeds))
    res = sweep(msys, speeds, opts, workers=workers, dask_address=args.dask)
    rpm = res.speeds_rpm
    amp = res.mesh_amplitude(1)
    df = res.dynamic_factor()  # one warning when undefined (zero load)
    files = _write_outputs(ensure_out_dir(args.out), res, msys, df) if args.out else []
    if getattr(args, "time_histories", False):
        from ..operating.predicted import TIME_FILE, write_sweep_time

        files.append(write_sweep_time(ensure_out_dir(args.out) / TIME_FILE, res, cfg.casing.sensor_dofs,
                                      attrs={"config": str(spec.source)}))
    written = report_written(args, files)
    if args.json:
        from ..sim.peaks import coarse_peaks, refine_peaks

        if not getattr(args, "refine_peaks", False) or len(rpm) < 3:
            peaks = coarse_peaks(res)
        else:
            log.info("refining the resonance peaks")
            peaks = refine_peaks(msys, res, opts, workers=workers)
        out = sweep_summary(res, msys, time.perf_counter() - t0, dynamic_factor=df, peaks=[p.to_dict() for p in peaks])
        if modes is None and spec.raw.get("casing", {}).get("source", "fe") == "fe":
            out["casing_band_hz"] = [0.0, casing_band_hz(spec, speeds)]
        out["written"] = written
        emit_json(out)
    else:
        print(f"{'rpm':>7} {'mesh Hz':>8} " + " ".join(f"{s:>10}" for s in res.sensor_names) + "   DF")
        for i, r in enumerate(rpm):
            d = f"{df[i, 0]:.3f}" if df.shape[1] and df[i, 0] == df[i, 0] else "-"
            print(f"{r:7.0f} {r / 60 * res.mesh_orders[0]:8.1f} " + " ".join(f"{a:10.4g}" for a in amp[i]) + f"  {d}")
    return 0


def sweep_summary(res, msys, elapsed_s: float, *, dynamic_factor=None, peaks=None) -> dict:
    """The ``--json`` object of ``emacorr simulate`` (also the study's simulate stage summary):
    :func:`emacorr.sim.summary.sweep_summary` plus the speed and the wall time."""
    from ..sim.summary import sweep_summary as summary

    if peaks is None:
        from ..sim.peaks import coarse_peaks

        peaks = [p.to_dict() for p in coarse_peaks(res)]
    out = summary(res, msys, dynamic_factor=dynamic_factor, peaks=peaks)
    out["steps_per_second"] = res.steps_per_second
    out["integration"] = [{"speeds_rpm": [float(g.speeds_rpm[0]), float(g.speeds_rpm[-1])],
                           "integrator": g.integrator, "steps_per_rev": int(g.steps_per_rev),
                           "runin_revolutions": int(g.runin_revolutions),
                           "record_revolutions": int(g.record_revolutions)} for g in res.groups]
    out["elapsed_s"] = elapsed_s
    return out


def _write_outputs(out, res, msys, df=None) -> list:
    """The files of ``--out`` (:func:`emacorr.cli._sim_outputs.write_outputs`)."""
    from ._sim_outputs import write_outputs

    return write_outputs(out, res, msys, df)
