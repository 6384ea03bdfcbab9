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
    p.add_argument("--out", help="folder for spectra CSV, waterfall/orbits/dynamic-factor PNG")
    p.add_argument("--json", action="store_true", help="print ONE JSON object with the results")
    p.add_argument("--time-histories", action="store_true",
                   help="also write OUT/time_histories.h5: the recorded sensor accelerations per speed (HDF5 run "
                        "layout, docs/operating.md), the predicted side of 'emacorr compare'; needs --out")
    p.add_argument("--refine-peaks", action="store_true",
                   help="refine the speed of every resonance peak of the mesh-order lines (JSON 'peaks' converged to "
                        "2 rpm; costs a few extra batched runs); default: the grid's own maxima")
    p.set_defaults(func=run)


def run(args) -> int:
    from dataclasses import replace

    from ..errors import DimensionError, ParameterError
    from ..sim.config import build_rig, casing_band_hz, load_rig, parse_speeds
    from ..sim.model import assemble, reduce
    from ..sim.sweep import sweep
    from ._common import emit_json, ensure_out_dir, report_written

    t0 = time.perf_counter()
    spec = load_rig(args.config)
    speeds = parse_speeds(args.speeds, name="--speeds") if args.speeds else spec.speeds_rpm
    opts = spec.run
    if args.revolutions is not None:
        if args.revolutions < 1:
            raise ParameterError(f"--revolutions: expected >= 1, found {args.revolutions}")
        opts = replace(opts, record_revolutions=args.revolutions)
    if getattr(args, "time_histories", False) and not args.out:
        raise ParameterError("--time-histories: needs --out (the folder to write time_histories.h5 in)")
    workers = spec.workers if args.workers is None else args.workers
    if workers < 1:
        raise ParameterError(f"--workers: expected >= 1, found {workers}")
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
    out["elapsed_s"] = elapsed_s
    return out


def _write_outputs(out, res, msys, df=None) -> list:
    if df is None:
        df = res.dynamic_factor()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from .._atomic import atomic_open, atomic_path
    from ..report.sim_plots import plot_dynamic_factor, plot_orbits, plot_waterfall

    spectra = res.spectra()
    rpm = res.speeds_rpm
    with atomic_open(out / "spectra.csv", "w", newline="") as fh:
        fh.write("# casing acceleration spectra, rectangular window over an integer number of revolutions; "
                 "amplitude 0-pk and RMS in m/s^2\n")
        fh.write("speed_rpm,sensor,frequency_hz,amplitude_0pk_m_s2,rms_m_s2\n")
        for r, (f, a) in zip(rpm, spectra):
            for i, s in enumerate(res.sensor_names):
                rms = a[i] / np.sqrt(2.0)
                rms[0] = a[i][0]
                for fk, ak, rk in zip(f, a[i], rms):
                    fh.write(f"{r:.6g},{s},{fk:.10g},{ak:.10g},{rk:.10g}\n")
    with atomic_open(out / "summary.csv", "w", newline="") as fh:
        amp = res.mesh_amplitude(1)
        dte = res.dte_peak_to_peak_m()

        def num(x):  # undefined (NaN: dynamic factor at zero load) -> blank
            return f"{x:.8g}" if x == x else ""

        fh.write("speed_rpm,mesh_frequency_hz," + ",".join(f"{s}_mesh_0pk_m_s2" for s in res.sensor_names)
                 + "," + ",".join(f"dynamic_factor_{j + 1}" for j in range(df.shape[1]))
                 + "," + ",".join(f"dte_pp_m_{j + 1}" for j in range(df.shape[1])) + "\n")
        for i, r in enumerate(rpm):
            fh.write(f"{r:.6g},{r / 60 * res.mesh_orders[0]:.8g}," + ",".join(f"{x:.8g}" for x in amp[i]) + ","
                     + ",".join(num(x) for x in df[i]) + "," + ",".join(f"{x:.8g}" for x in dte[i]) + "\n")
    fmax = min(float(spectra[0][0][-1]), 3.2 * float(np.max(res.mesh_orders)) * rpm.max() / 60)
    for i, s in enumerate(res.sensor_names):
        ax = plot_waterfall(rpm, spectra, res.mesh_orders, sensor=i, f_max_hz=fmax, title=f"casing acceleration, {s}")
        with atomic_path(out / f"waterfall_{s}.png") as tmp:
            ax.figure.savefig(tmp, dpi=110)
        plt.close(ax.figure)
    # one recorded revolution about the mean, 360 points per revolution (groups differ in step)
    parts = []
    for g in res.groups:
        o = g.orbits_m[:, 0]
        n = g.steps_per_rev
        idx = np.linspace(o.shape[-1] - n, o.shape[-1] - 1, 360).round().astype(int)
        parts.append(o[..., idx] - o.mean(axis=-1, keepdims=True))
    orb = np.concatenate(parts, axis=0)
    sel = np.unique(np.linspace(0, len(rpm) - 1, min(6, len(rpm))).round().astype(int))
    ax = plot_orbits(orb[sel], rpm[sel], title="gear-centre orbits (one revolution, about the mean)")
    fig = np.atleast_1d(ax)[0].figure
    with atomic_path(out / "orbits.png") as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    ax = plot_dynamic_factor(rpm, df, res.dte_peak_to_peak_m())
    with atomic_path(out / "dynamic_factor.png") as tmp:
        ax.figure.savefig(tmp, dpi=110)
    plt.close(ax.figure)
    return [out / "spectra.csv", out / "summary.csv", *(out / f"waterfall_{s}.png" for s in res.sensor_names),
            out / "orbits.png", out / "dynamic_factor.png"]
