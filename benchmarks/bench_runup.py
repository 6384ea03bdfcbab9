"""Benchmark: batched run-ups (``emacorr.sim.runup.run_ups``) against the single-ramp loop.

The default NASA rig as ``emacorr simulate`` builds it (rotor FE + tooth-pair mesh with relief and
friction + the FE housing's modes, with the static residual flexibility of both bases).  B ramps
(B = 1, 4, 8; run-ups 1000 -> 2000 rpm and run-downs 2000 -> 1000 rpm alternately, 40 ms each,
the same automatic step) integrated

* in ONE batched time loop, ``run_ups(msys, ramps)``, and
* one ramp after the other, ``run_up`` per ramp (the single-ramp loop),

in the same run, best of ``--repeat`` (default 2).  Cost per ramp-step = wall time / (B x steps).
The per-ramp results of the batch are checked against the single-ramp ones (max difference
relative to each record's largest value).  No assertion on the times.

Run: ``.venv/bin/python benchmarks/bench_runup.py``.  Writes ``benchmarks/results/runup.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from emacorr._atomic import atomic_write_text  # noqa: E402

KEYS = ("sensor_acc_m_s2", "mesh_delta_m", "mesh_force_n")


def ramps_of(B: int, duration_s: float):
    return [(1000.0, 2000.0, duration_s) if b % 2 == 0 else (2000.0, 1000.0, duration_s) for b in range(B)]


def run(repeat: int, duration_s: float) -> dict:
    from emacorr.sim.config import build_rig, load_rig
    from emacorr.sim.model import assemble, reduce
    from emacorr.sim.runup import run_up, run_ups

    spec = load_rig()
    msys = reduce(assemble(build_rig(spec)), spec.rotor_mode_cutoff_hz)
    out = {"n_modal": msys.n, "n_static": 0 if msys.residual is None else int(msys.residual.n_static),
           "cutoff_hz": spec.rotor_mode_cutoff_hz, "rows": []}
    run_up(msys, 1000.0, 2000.0, 0.002)  # warm-up (imports, caches)
    for B in (1, 4, 8):
        ramps = ramps_of(B, duration_s)
        t_batch, t_loop = np.inf, np.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            batch = run_ups(msys, ramps)
            t_batch = min(t_batch, time.perf_counter() - t0)
            t0 = time.perf_counter()
            single = [run_up(msys, *r) for r in ramps]
            t_loop = min(t_loop, time.perf_counter() - t0)
        steps = sum(ru.n_steps for ru in batch)
        diff = max(float(np.abs(getattr(a, k) - getattr(b, k)).max() / np.abs(getattr(b, k)).max())
                   for a, b in zip(batch, single) for k in KEYS)
        out["rows"].append({"B": B, "steps_per_ramp": batch[0].n_steps, "dt_s": batch[0].dt_s,
                            "batch_ms_per_ramp_step": 1e3 * t_batch / steps, "loop_ms_per_ramp_step": 1e3 * t_loop / steps,
                            "batch_s": t_batch, "loop_s": t_loop, "max_rel_diff": diff})
    return out


def write_md(res: dict, path: Path, cmd: str, repeat: int, duration_s: float) -> None:
    load = os.getloadavg()
    lines = ["## Run-ups (`emacorr.sim.runup`): batched ramps vs the single-ramp loop", "",
             f"Command: `{cmd}`", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy "
             f"{np.__version__}, one BLAS thread; load average at the end {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} "
             "(other jobs shared the cores; both ways ran under the same load, interleaved).", "",
             f"Model: the default NASA rig, {res['n_modal']} modal DOF (rotor modes <= {res['cutoff_hz']:g} Hz + FE casing "
             f"modes) plus {res['n_static']} static residual-flexibility coordinates condensed; tooth-pair mesh with "
             f"relief and friction.  B ramps of {duration_s * 1e3:g} ms, run-ups 1000 -> 2000 rpm and run-downs "
             f"2000 -> 1000 rpm alternately, each at its automatic step; best of {repeat}.  Peer in the same run: "
             "`run_up` once per ramp.", "",
             "| ramps B | steps per ramp | dt (us) | batched `run_ups` (ms per ramp-step) | same, per batched step (ms) "
             "| single-ramp loop (ms per ramp-step) | speed-up | max rel. difference batch vs single |",
             "|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        lines.append(f"| {r['B']} | {r['steps_per_ramp']} | {r['dt_s'] * 1e6:.1f} | {r['batch_ms_per_ramp_step']:.3f} | "
                     f"{r['batch_ms_per_ramp_step'] * r['B']:.3f} | {r['loop_ms_per_ramp_step']:.3f} | "
                     f"{r['loop_s'] / r['batch_s']:.1f}x | {r['max_rel_diff']:.1e} |")
    lines += ["", "A ramp-step is one RK4 step of one ramp (four evaluations of the equations, the tooth-pair states "
              "looked up at that ramp's mesh positions at each).  Times are wall times of whole calls (step choice "
              "and set-up included) and move with the machine's load: compare the columns of one row, which ran "
              "interleaved.", ""]
    atomic_write_text(path, "\n".join(lines) + "\n")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--duration", type=float, default=0.04, help="ramp duration (s)")
    a = ap.parse_args()
    cmd = ".venv/bin/python benchmarks/bench_runup.py" + (f" --repeat {a.repeat}" if a.repeat != 2 else "") + (
        f" --duration {a.duration:g}" if a.duration != 0.04 else "")
    from emacorr._blas import blas_threads

    with blas_threads(1):
        res = run(a.repeat, a.duration)
    print(json.dumps(res, indent=1))
    write_md(res, HERE / "results" / "runup.md", cmd, a.repeat, a.duration)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
