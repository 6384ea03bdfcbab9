"""Benchmark of FE model updating (``emacorr.update``) on the default housing mesh (target <= 20 s).

    .venv/bin/python benchmarks/bench_update.py

1. **Timing**: 4 parameters (top, side and end-wall thickness, one lumped mass) against 15 pairs
   (the first 15 as-built modes of the virtual test, ``measurements/data/housing_asbuilt_modes.uff``,
   at the 116 test nodes), from the nominal model on the default 12.5 mm mesh.  Peer in the same
   run: ``scipy.optimize.least_squares`` (trust-region reflective, bounds) on the same objective
   (weighted frequency and 1 - MAC residuals plus the prior rows) with its own 2-point
   finite-difference Jacobian of full FE solves -- the way one updates without analytic
   sensitivities.  Time to convergence (wall and CPU) and FE solves.
2. **The virtual test** (all 22 pairs): top + side thickness, and top + side + one lumped mass,
   against the as-built values (measurements/README.md); docs/update.md quotes this table.

Writes ``benchmarks/results/update.md``.  The 2-core machine is shared: the load average is
recorded, and the CPU time beside the wall time is the figure less affected by the load.
"""

from __future__ import annotations

import os
import platform
import sys
import time
import warnings
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

import emacorr.io  # noqa: E402
from emacorr.errors import EmacorrWarning  # noqa: E402
from emacorr.fe import LumpedMass, build_housing, load_config, solve_band  # noqa: E402
from emacorr.update import ResponseWeights, apply, evaluate, make_parameter, update  # noqa: E402

TRUTH = ROOT / "measurements" / "data" / "housing_asbuilt_modes.uff"


def timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EmacorrWarning)
        out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def peer_least_squares(cfg, params, test, geom, band, prior_std=0.3):
    """scipy least_squares with a 2-point FD Jacobian of full FE solves, same objective as emacorr."""
    from scipy.optimize import least_squares

    w = ResponseWeights()
    scale = np.array([p.scale for p in params])
    x0 = np.array([p.start for p in params]) / scale
    lo = np.array([p.lower for p in params]) / scale
    hi = np.array([p.upper for p in params]) / scale
    n_solves = [0]
    tracked = [None]

    def resid(x):
        m = build_housing(apply(cfg, params, x * scale))
        modes = solve_band(m, 0.0, band)
        n_solves[0] += 1
        r = evaluate(test, modes, tracked=tracked[0], test_geometry=geom, fe_geometry=m.geometry)
        if tracked[0] is None:
            tracked[0] = r.test_index.copy()
        fe = np.full(len(tracked[0]), 1.0)  # a lost pair: a 100 % error
        mc = np.zeros(len(tracked[0]))
        pos = np.searchsorted(tracked[0], r.test_index)
        fe[pos], mc[pos] = r.freq_error, r.mac
        return np.r_[fe / w.freq_std, (1 - mc) / w.mac_std, (x - x0) / prior_std]

    sol = least_squares(resid, x0, bounds=(lo, hi), jac="2-point", diff_step=1e-4, xtol=1e-3, ftol=1e-4,
                        max_nfev=60)
    return sol.x * scale, n_solves[0], sol.status > 0


def main() -> int:
    c = emacorr.io.read(TRUTH)
    test_all, geom = c.modes, c.geometry
    test15 = test_all.select(np.arange(15))
    base = load_config().with_(masses=(LumpedMass("oil_filler_cap", (0.06, -0.08, 0.22), 0.0),))
    keys4 = [("thickness.top_m", None, None), ("thickness.side_m", None, None), ("thickness.end_m", None, None),
             ("masses.oil_filler_cap.mass_kg", 0.0, 0.5)]
    params4 = [make_parameter(base, *k) for k in keys4]
    band15 = 1.3 * float(test15.frequency_hz.max())
    la0 = os.getloadavg()[0]
    res, wall, cpu = timed(lambda: update(base, params4, test15, test_geometry=geom))
    la1 = os.getloadavg()[0]
    (px, pn, pok), pwall, pcpu = timed(lambda: peer_least_squares(base, params4, test15, geom, band15))
    la2 = os.getloadavg()[0]
    m = build_housing(base)
    lines = [
        "## update: FE model updating (4 parameters, 15 pairs, default mesh)",
        "",
        "Command: `.venv/bin/python benchmarks/bench_update.py` "
        f"(machine: {platform.node()}, {os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}, numpy {np.__version__}, OPENBLAS_NUM_THREADS="
        f"{os.environ.get('OPENBLAS_NUM_THREADS')}). The machine is shared with other engineers' jobs: 1-minute "
        f"load average {la0:.1f} before, {la1:.1f} after emacorr, {la2:.1f} after the peer; on 2 cores a load "
        "above 2 stretches the wall time, the CPU time less so.",
        "",
        f"Problem: nominal housing ({m.n_dof} DOFs, {m.n_elements} elements, 12.5 mm mesh) against the first 15 "
        "modes of the virtual test's as-built truth at the 116 test nodes (348 DOFs, element interpolation); "
        "parameters top, side and end-wall thickness and one lumped mass at the oil-filler cap (start 0 kg); "
        f"FE band 0-{band15:.0f} Hz; residual: 15 frequencies (0.5 % std) + 15 x (1 - MAC) (0.05 std), prior 30 %. "
        "Target: <= 20 s.",
        "",
        "| implementation | wall time | CPU time | FE solves | iterations | converged | top / side / end mm, mass kg |",
        "|---|---:|---:|---:|---:|---|---|",
        f"| emacorr `update` (analytic sensitivities, Bayesian LM) | {wall:.1f} s | {cpu:.1f} s | {res.fe_solves} | "
        f"{res.iterations} | {res.converged} ({res.stop_reason}) | "
        f"{res.values[0] * 1e3:.3f} / {res.values[1] * 1e3:.3f} / {res.values[2] * 1e3:.3f}, {res.values[3]:.3f} |",
        f"| scipy `least_squares` (TRF, bounds), 2-point FD Jacobian of full FE solves, same objective | "
        f"{pwall:.1f} s | {pcpu:.1f} s | {pn} | - | {pok} | "
        f"{px[0] * 1e3:.3f} / {px[1] * 1e3:.3f} / {px[2] * 1e3:.3f}, {px[3]:.3f} |",
        "",
        f"emacorr: max |frequency difference| {np.max(np.abs(res.before.freq_error)) * 100:.2f} % before, "
        f"{np.max(np.abs(res.after.freq_error)) * 100:.2f} % after; "
        f"{pn / res.fe_solves:.1f}x fewer FE solves and {pcpu / cpu:.1f}x less CPU than the FD peer. "
        f"Target <= 20 s: {'met' if wall <= 20 else 'NOT met'} in wall time ({wall:.1f} s at load {la1:.1f} on "
        f"2 cores); the CPU time ({cpu:.1f} s, one BLAS thread) is what an unloaded core would need.",
        "",
        "### The virtual test: all pairs, from the nominal model (quoted by docs/update.md)",
        "",
        "As-built (measurements/README.md): top 6.10 mm, side 9.70 mm, masses 0.15 kg (cap) + 0.02 kg "
        "(accelerometer, elsewhere), 11 mm mesh; the model: 12.5 mm mesh.",
        "",
        "| parameters | pairs | max abs diff before | max abs diff after | min MAC before / after | top mm (as-built 6.10) | "
        "side mm (9.70) | mass kg (0.15 + 0.02) | iterations / FE solves | wall / CPU |",
        "|---|---:|---:|---:|---|---:|---:|---:|---|---:|",
    ]
    for keys in (keys4[:2], [keys4[0], keys4[1], keys4[3]]):
        ps = [make_parameter(base, *k) for k in keys]
        r, wt, ct = timed(lambda ps=ps: update(base, ps, test_all, test_geometry=geom))
        mass = f"{r.values[2]:.3f}" if len(ps) == 3 else "-"
        lines.append(
            f"| {', '.join(k[0] for k in keys)} | {len(r.after)} | {np.max(np.abs(r.before.freq_error)) * 100:.2f} % | "
            f"{np.max(np.abs(r.after.freq_error)) * 100:.2f} % | {r.before.mac.min():.3f} / {r.after.mac.min():.3f} | "
            f"{r.values[0] * 1e3:.3f} ({(r.values[0] / 0.0061 - 1) * 100:+.1f} %) | "
            f"{r.values[1] * 1e3:.3f} ({(r.values[1] / 0.0097 - 1) * 100:+.1f} %) | {mass} | "
            f"{r.iterations} / {r.fe_solves} | {wt:.0f} s / {ct:.0f} s |")
    lines.append("")
    out = HERE / "results" / "update.md"
    out.parent.mkdir(exist_ok=True)
    out.write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
