"""``emacorr compare``: measured operating vibration against the simulator's prediction."""

from __future__ import annotations

import logging

log = logging.getLogger("emacorr")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "compare",
        help="measured operating vibration against a simulation: order amplitudes, ratios, peak speeds",
        description="Track orders in measured run data (UFF 58 / HDF5 / CSV time histories; speed per record, per "
                    "file or from a tachometer) and compare them, sensor by sensor, with the prediction of "
                    "'emacorr simulate --out DIR --time-histories' (docs/operating.md).",
    )
    p.add_argument("--measured", nargs="+", required=True, metavar="RUN_FILE", help="measured run files")
    p.add_argument("--predicted", required=True, metavar="SIM_DIR",
                   help="output folder of 'emacorr simulate --out SIM_DIR --time-histories'")
    p.add_argument("--orders", help="orders to compare, cycles per shaft revolution (default: mesh orders 1-3 x z, "
                                    "e.g. 28,56,84)")
    p.add_argument("--tacho", metavar="CHANNEL", help="tachometer channel (default: one named tacho/tach/tachometer/"
                                                       "keyphasor, if any)")
    p.add_argument("--pulses-per-rev", type=int, default=1, help="tachometer pulses per revolution (default 1)")
    p.add_argument("--speed-rpm", help="speed of files that carry none: one value, or one per file (comma list)")
    p.add_argument("--bin-rpm", type=float, help="cut tachometer run-ups / coast-downs into speed bins of this width")
    p.add_argument("--speed-tol-pct", type=float, default=2.0,
                   help="a predicted speed is compared with the nearest measured record within this %% (default 2)")
    p.add_argument("--overlay-speeds", help="rpm list: spectrum overlays at these speeds (default: the measured peak "
                                            "speeds of the first order)")
    p.add_argument("--out", help="folder for comparison.csv/.md and the pictures")
    p.add_argument("--json", action="store_true", help="print ONE JSON object with the comparison")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..errors import ParameterError
    from ..operating import order_track, parse_orders, read_run
    from ..operating.compare import compare_orders
    from ..operating.predicted import predicted_orders, read_predicted
    from ._common import emit_json, ensure_out_dir, parse_float_list, report_written, warn

    if args.pulses_per_rev < 1:
        raise ParameterError(f"--pulses-per-rev: expected an integer >= 1, found {args.pulses_per_rev}")
    if args.bin_rpm is not None and not args.bin_rpm > 0:
        raise ParameterError(f"--bin-rpm: expected > 0, found {args.bin_rpm}")
    speeds = None
    if args.speed_rpm:
        speeds = parse_float_list(args.speed_rpm, name="--speed-rpm")
        if len(speeds) not in (1, len(args.measured)) or any(not s > 0 for s in speeds):
            raise ParameterError(f"--speed-rpm: expected one speed > 0 or one per file ({len(args.measured)}), found "
                                 f"{args.speed_rpm!r}")
        speeds = speeds[0] if len(speeds) == 1 else speeds
    overlay = parse_float_list(args.overlay_speeds, name="--overlay-speeds") if args.overlay_speeds else None
    orders = parse_orders(args.orders, name="--orders") if args.orders else None
    out = ensure_out_dir(args.out, option="--out") if args.out else None
    pred = read_predicted(args.predicted)
    if orders is not None:
        pass
    elif len(pred.mesh_orders):
        orders = tuple(float(k * pred.mesh_orders[0]) for k in (1, 2, 3))
    else:
        raise ParameterError(f"--orders: {pred.source} does not say its mesh orders; give --orders")
    run_ = read_run(args.measured, speed_rpm=speeds, tacho=args.tacho, pulses_per_rev=args.pulses_per_rev,
                    bin_rpm=args.bin_rpm)
    log.info("%d measured records, %.0f-%.0f rpm; %d predicted speeds", len(run_), run_.speeds_rpm.min(),
             run_.speeds_rpm.max(), len(pred.speeds_rpm))
    mtr = order_track(run_, orders)
    ptr = predicted_orders(pred, orders)
    meas_name = ", ".join(args.measured)
    try:  # the noise floor: half an order above each order holds no periodic content of the shafts
        floor = order_track(run_, tuple(k + 0.5 for k in orders))
    except ParameterError as exc:
        log.info("no noise-floor estimate: %s", exc)
        floor = None
    cmp = compare_orders(mtr, ptr, speed_tol_pct=args.speed_tol_pct, measured_name=meas_name,
                         predicted_name=pred.source, floor=floor)
    if cmp.unused_measured_rpm:
        u = cmp.unused_measured_rpm
        warn(f"{len(u)} of {len(run_)} measured records are outside the predicted speeds and not compared "
             f"({', '.join(f'{r:.0f}' for r in u[:8])}{' ...' if len(u) > 8 else ''} rpm); peaks are those of the "
             f"compared speeds {cmp.speeds_rpm.min():.0f}-{cmp.speeds_rpm.max():.0f} rpm")
    low = cmp.near_floor()
    if low.any():
        bad = sorted({f"{k:g}" for o, k in enumerate(cmp.orders) if low[o].any()}, key=float)
        warn(f"{int(low.sum())} of {low.size} measured order amplitudes (orders {', '.join(bad)}) are within 10 dB of "
             "the noise floor (the measured level half an order away): their ratios say nothing about the prediction")
    if cmp.dropped_rpm:
        warn(f"--speed-tol-pct {args.speed_tol_pct:g}: no measured record near {len(cmp.dropped_rpm)} of the "
             f"{len(pred.speeds_rpm)} predicted speeds ({', '.join(f'{r:g}' for r in cmp.dropped_rpm[:8])}"
             f"{' ...' if len(cmp.dropped_rpm) > 8 else ''} rpm); they are left out")
    left_m = [c for c in run_.channels if c not in cmp.measured_channels]
    left_p = [s for s in pred.sensors if s not in cmp.sensors]
    if left_m or left_p:
        warn(f"sensors not compared: measured {left_m or 'none'}, predicted {left_p or 'none'} (no match by DOF label "
             "or name)")
    for s, sg, c in zip(cmp.sensors, cmp.sign, cmp.measured_channels):
        if sg < 0:
            log.info("measured %s points against predicted %s: its sign is turned", c, s)
    files = []
    if out is not None:
        files = _write(out, cmp, run_, pred, overlay)
    written = report_written(args, files)
    if args.json:
        obj = cmp.to_json()
        obj["written"] = written
        emit_json(obj)
    else:
        for line in cmp.peak_lines():
            print(line)
        print(f"{'sensor':>10} {'order':>5} {'rpm':>6} {'measured':>10} {'predicted':>10} {'ratio':>7} {'dB':>6}")
        for r in cmp.rows():
            print(f"{r['sensor']:>10} {r['order']:>5} {r['speed_rpm']:6.0f} {r['measured_0pk']:10.4g} "
                  f"{r['predicted_0pk']:10.4g} {r['ratio']:7.3f} {r['db']:6.2f}"
                  + (f"  peak: {r['peak'].strip()}" if r["peak"] else ""))
    return 0


def _write(out, cmp, run_, pred, overlay) -> list:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from .._atomic import atomic_open, atomic_path, atomic_write_text
    from ..operating import waterfall
    from ..operating.plots import plot_colour_map, plot_order_comparison, plot_spectrum_overlay
    from ..operating.spectra import record_spectrum
    from ..sim.spectra import amplitude_spectrum
    from ._common import warn

    files = []
    rows = cmp.rows()
    with atomic_open(out / "comparison.csv", "w", newline="") as fh:
        fh.write("# measured (order tracking) vs predicted (simulator) order amplitudes, 0-pk m/s^2; "
                 "ratio = predicted / measured\n")
        keys = list(rows[0])
        fh.write(",".join(keys) + "\n")
        for r in rows:
            fh.write(",".join(f"{r[k]:.8g}" if isinstance(r[k], float) else str(r[k]) for k in keys) + "\n")
    files.append(out / "comparison.csv")
    md = ["# Measured vs predicted order amplitudes", "",
          f"measured: {', '.join(sorted({r.source.split(' [')[0] for r in run_.records}))}; predicted: {pred.source}",
          "", *[f"- {x}" for x in cmp.peak_lines()], "",
          "| sensor | order | rpm | measured 0-pk (m/s^2) | predicted 0-pk (m/s^2) | ratio | dB | |",
          "|---|---|---|---|---|---|---|---|"]
    md += [f"| {r['sensor']} | {r['order']} | {r['speed_rpm']:.0f} | {r['measured_0pk']:.4g} | {r['predicted_0pk']:.4g} "
           f"| {r['ratio']:.3f} | {r['db']:.2f} | {r['sentence']} |" for r in rows]
    atomic_write_text(out / "comparison.md", "\n".join(md) + "\n")
    files.append(out / "comparison.md")
    n_o = len(cmp.orders)
    for s, name in enumerate(cmp.sensors):
        fig, axes = plt.subplots(n_o, 1, figsize=(7.0, 2.6 * n_o), layout="constrained", squeeze=False)
        for o in range(n_o):
            plot_order_comparison(cmp, s, o, ax=axes[o, 0])
        with atomic_path(out / f"orders_{name}.png") as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
        files.append(out / f"orders_{name}.png")
    if overlay is None:
        overlay = sorted({float(x) for x in cmp.peak_rpm("measured")[0]})
    ms = run_.speeds_rpm
    mi = [list(run_.channels).index(c) for c in cmp.measured_channels]
    for rpm in overlay:
        i = int(np.argmin(np.abs(ms - rpm)))
        j = int(np.argmin(np.abs(pred.speeds_rpm - rpm)))
        if abs(ms[i] - rpm) > 0.05 * rpm or abs(pred.speeds_rpm[j] - rpm) > 0.05 * rpm:
            warn(f"--overlay-speeds {rpm:g}: no measured and predicted record within 5 %; no overlay")
            continue
        rec, pts = run_.records[i], pred.records[j]
        sm = record_spectrum(rec, segment_s=min(rec.duration_s, 1.0))
        sp = amplitude_spectrum(pts.data, pts.sample_rate_hz)
        fig, axes = plt.subplots(len(cmp.sensors), 1, figsize=(7.0, 2.6 * len(cmp.sensors)), layout="constrained",
                                 squeeze=False)
        fmax = min(1.2 * max(cmp.orders) * rpm / 60, sm.frequency_hz[-1])
        for s, name in enumerate(cmp.sensors):
            jp = list(pred.sensors).index(name)
            plot_spectrum_overlay(sm.frequency_hz, sm.amplitude_0pk[mi[s]], sp.frequency_hz, sp.amplitude_0pk[jp],
                                  title=f"{name}: measured {ms[i]:.0f} rpm, predicted {pred.speeds_rpm[j]:.0f} rpm",
                                  f_max_hz=fmax, marks_hz=[k * rpm / 60 for k in cmp.orders], ax=axes[s, 0])
        p = out / f"overlay_{rpm:.0f}rpm.png"
        with atomic_path(p) as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
        files.append(p)
    if len({r.time.sample_rate_hz for r in run_.records}) == 1 and len(run_) > 1:
        seg = min(min(r.duration_s for r in run_.records), 1.0)
        wf = waterfall(run_, segment_s=seg)
        fmax = min(1.2 * max(cmp.orders) * ms.max() / 60, wf.frequency_hz[-1])
        for s, name in enumerate(cmp.sensors):
            ax = plot_colour_map(wf, mi[s], orders=cmp.orders, f_max_hz=fmax)
            p = out / f"colourmap_{name}.png"
            with atomic_path(p) as tmp:
                ax.figure.savefig(tmp, dpi=110)
            plt.close(ax.figure)
            files.append(p)
    elif len(run_) > 1:
        warn("no colour map: the measured records differ in sample rate (one frequency axis is needed)")
    return files
