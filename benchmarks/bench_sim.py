"""Benchmark: emacorr's gear-rotor-casing simulator against ROSS 2.3 time response.

Measured in ONE run on this machine:

* ROSS 2.3.0 (its own venv under benchmarks/.cache/ross-venv, a subprocess): a geared
  two-shaft rotor of the same size (2 x 8 Timoshenko elements, 30 mm shafts, 28/28
  GearElementTVMS pair, 2e8 N/m bearings, 108 DOF), ``MultiRotor.run_time_response`` at
  1500 rpm, step = mesh period / 50, Newmark (``method="newmark"``: ROSS's default
  ``scipy.signal.lsim`` path is linear time-invariant and ignores the time-varying mesh),
  with the time-varying mesh stiffness (``update_mesh_stiffness=True``) and a constant one.  The cost per step is the
  MARGINAL cost: (t(n2) - t(n1)) / (n2 - n1), which removes ROSS's set-up time.
* emacorr: the default NASA rig (rotor FE + tooth-pair mesh with relief and friction +
  the FE housing's modes up to the automatic band, 8.4 kHz, and the rotor modes to 12 kHz, with the
  static residual flexibility of both bases, issue #13), cost per step for one speed and per speed-step in a
  batch of 23 speeds, and the whole 23-speed sweep 500-6000 rpm with 20 recorded
  revolutions per speed (plus the run-in) on 2 worker processes.

Run: ``.venv/bin/python benchmarks/bench_sim.py`` (``--skip-ross`` to time emacorr only).
Writes ``benchmarks/results/sim.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CACHE = HERE / ".cache"
VENV = CACHE / "ross-venv"
sys.path.insert(0, str(HERE.parent))

PEER = r'''
import json, sys, time
import numpy as np
import ross as rs
from ross.materials import steel

rpm = float(sys.argv[1]); counts = [int(x) for x in sys.argv[2].split(",")]

def rotor():
    L = [0.04, 0.035, 0.0625, 0.0625, 0.0625, 0.0625, 0.035, 0.04]
    shaft = [rs.ShaftElement(L=l, idl=0.0, odl=0.030, material=steel, shear_effects=True, rotary_inertia=True,
                             gyroscopic=True) for l in L]
    gear = rs.GearElementTVMS(n=4, material=steel, width=0.00635, bore_diameter=0.030, module=0.003175,
                              n_teeth=28, pr_angle=np.radians(20.0))
    return rs.Rotor(shaft, [gear], [rs.BearingElement(n=2, kxx=2e8, kyy=2e8, cxx=200.0),
                                    rs.BearingElement(n=6, kxx=2e8, kyy=2e8, cxx=200.0)])

out = {}
for update in (True, False):
    mr = rs.MultiRotor(rotor(), rotor(), coupled_nodes=(4, 4), update_mesh_stiffness=update, orientation_angle=0.0)
    w = rpm * np.pi / 30
    dt = 1.0 / (28 * rpm / 60) / 50
    times = []
    for n in [20] + counts:  # the first (warm-up) run pays ROSS's one-off set-up (TVMS tables, caches)
        t = np.arange(n) * dt
        F = np.zeros((n, mr.ndof))
        F[:, mr.number_dof * 4 + 0] = np.cos(w * t)
        F[:, mr.number_dof * 4 + 1] = np.sin(w * t)
        t0 = time.perf_counter()
        mr.run_time_response(w, F, t, method="newmark")
        times.append(time.perf_counter() - t0)
    out["tvms" if update else "constant"] = {"ndof": int(mr.ndof), "counts": counts, "elapsed_s": times[1:],
                                             "warmup_s": times[0]}
print("RESULT " + json.dumps(out))
'''


def ensure_ross() -> Path:
    py = VENV / "bin" / "python"
    if not py.exists():
        CACHE.mkdir(parents=True, exist_ok=True)
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "ross-rotordynamics==2.3.0", "plotly<6"], check=True)
    return py


def run_ross(rpm: float, counts=(100, 600)) -> dict:
    py = ensure_ross()
    script = CACHE / "ross_sim_peer.py"
    script.write_text(PEER)
    r = subprocess.run([str(py), str(script), str(rpm), ",".join(map(str, counts))], capture_output=True, text=True,
                       cwd=CACHE, timeout=3600)
    line = [l for l in r.stdout.splitlines() if l.startswith("RESULT ")]
    if not line:
        raise RuntimeError(f"ROSS run failed:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    res = json.loads(line[0][7:])
    ver = subprocess.run([str(py), "-c", "import ross; print(ross.__version__)"], capture_output=True, text=True,
                         cwd=CACHE).stdout.strip().splitlines()[-1]
    for v in res.values():
        n1, n2 = v["counts"]
        t1, t2 = v["elapsed_s"]
        v["ms_per_step"] = 1e3 * (t2 - t1) / (n2 - n1)
    res["version"] = ver
    return res


def run_emacorr() -> dict:
    from emacorr._blas import blas_threads
    from emacorr.sim.config import build_rig, load_rig
    from emacorr.sim.integrate import Integrator
    from emacorr.sim.model import assemble, reduce
    from emacorr.sim.sweep import sweep

    out = {}
    t0 = time.perf_counter()
    spec = load_rig()
    cfg = build_rig(spec)
    out["casing_build_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    msys = reduce(assemble(cfg), spec.rotor_mode_cutoff_hz)
    out["model_s"] = time.perf_counter() - t0
    out["n_modal"] = msys.n
    out["n_rotor_modes"] = msys.n_rotor
    out["n_casing_modes"] = msys.n - msys.n_rotor
    out["n_static"] = 0 if msys.residual is None else int(msys.residual.n_static)
    from emacorr.sim.config import casing_band_hz

    out["casing_f_hi_hz"] = casing_band_hz(spec)
    out["rotor_cutoff_hz"] = spec.rotor_mode_cutoff_hz
    out["n_physical_rotor_dof"] = len(msys.rotor_labels)
    # per-step cost, one speed (1500 rpm) and a batch of 23 speeds, with both integrators
    from dataclasses import replace

    from emacorr.sim.expint import ExponentialIntegrator
    from emacorr.sim.simulate import make_plan

    classes = {"etdrk4": ExponentialIntegrator, "rk4": Integrator}
    # per-step cost: both integrators built first, then timed alternately, best of 3 (the load moves)
    for label, speeds in (("single", np.array([1500.0])), ("batch23", spec.speeds_rpm)):
        its = {}
        for integ, cls in classes.items():
            plan = make_plan(msys, speeds, replace(spec.run, integrator=integ))
            it = cls(msys, speeds, plan, harmonic_split=True)
            it.set_state(np.zeros(msys.n), np.zeros(msys.n))
            its[integ] = (it, plan)
        n = 2000
        best = {}
        with blas_threads(1):
            for it, _ in its.values():
                it.run(200)
            for _ in range(3):
                for integ, (it, _) in its.items():
                    t0 = time.perf_counter()
                    it.run(n)
                    best[integ] = min(best.get(integ, np.inf), time.perf_counter() - t0)
        for integ, (_, plan) in its.items():
            el = best[integ]
            out[f"{label}_{integ}"] = {"speeds": len(speeds), "us_per_batched_step": 1e6 * el / n,
                                       "us_per_speed_step": 1e6 * el / n / len(speeds),
                                       "steps_per_rev": plan.steps_per_rev}
    for integ in classes:
        opts = replace(spec.run, integrator=integ)
        t0 = time.perf_counter()
        res = sweep(msys, spec.speeds_rpm, opts, workers=2)
        out[f"sweep_s_{integ}"] = time.perf_counter() - t0
        out[f"sweep_groups_{integ}"] = [
            {"speeds": [float(g.speeds_rpm[0]), float(g.speeds_rpm[-1])], "n": len(g.speeds_rpm),
             "steps_per_rev": g.steps_per_rev, "runin_revs": g.runin_revolutions, "record_revs": g.record_revolutions,
             "steps": g.steps_total, "elapsed_s": g.elapsed_s, "periodic": bool(np.all(g.periodic))} for g in res.groups]
        amp = res.mesh_amplitude(1)
        out[f"mesh_amp_{integ}"] = amp
        out[f"mesh_amp_peak_rpm_{integ}"] = {s: float(res.speeds_rpm[np.argmax(amp[:, i])])
                                             for i, s in enumerate(res.sensor_names)}
    a, b = out.pop("mesh_amp_etdrk4"), out.pop("mesh_amp_rk4")
    big = b > 0.01 * np.max(b, axis=0, keepdims=True)
    out["mesh_line_max_rel_diff"] = float(np.max(np.abs(a / np.where(big, b, 1.0) - 1)[big]))
    return out


def write_md(em: dict, ross: dict | None, path: Path, cmd: str) -> None:
    load = os.getloadavg()
    lines = ["## Simulator (`emacorr simulate`) vs ROSS 2.3 time response", "",
             f"Command: `{cmd}`", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
             f"load average at the end {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} "
             "(other jobs shared the 2 cores; both tools ran under the same load).", "",
             f"emacorr model: NASA rig, {em['n_physical_rotor_dof']} rotor FE DOF reduced to {em['n_rotor_modes']} rotor "
             f"modes (<= {em['rotor_cutoff_hz'] / 1e3:g} kHz) + {em['n_casing_modes']} FE casing modes (0-{em['casing_f_hi_hz'] / 1e3:.1f} kHz) = "
             f"{em['n_modal']} modal DOF, plus {em['n_static']} static residual-flexibility coordinates condensed; "
             "tooth-pair mesh (ISO 6336 stiffness along the path, 23/25 um tip relief, contact loss, mu = 0.05); "
             "casing build (FE housing + band eigen-solution) "
             f"{em['casing_build_s']:.1f} s, model assembly + reduction {em['model_s']:.2f} s (not in the sweep time).", ""]
    lines += ["| quantity | emacorr ETDRK4 (default) | emacorr RK4 | ROSS 2.3 | ratio ROSS / ETDRK4 |", "|---|---|---|---|---|"]
    single = em["single_etdrk4"]["us_per_batched_step"] / 1e3
    single4 = em["single_rk4"]["us_per_batched_step"] / 1e3
    batch = em["batch23_etdrk4"]["us_per_speed_step"] / 1e3
    batch4 = em["batch23_rk4"]["us_per_speed_step"] / 1e3
    if ross:
        rt = ross["tvms"]["ms_per_step"]
        _n1, n2 = ross["tvms"]["counts"]
        tot = 1e3 * ross["tvms"]["elapsed_s"][1] / n2
        lines.append(f"| cost per step, one speed, time-varying mesh, marginal (ms) | {single:.3f} | {single4:.3f} | {rt:.2f} | {rt / single:.1f}x lower |")
        lines.append(f"| same, ROSS total time / steps incl. its set-up, {n2} steps (ms) | {single:.3f} | {single4:.3f} | {tot:.2f} | {tot / single:.1f}x lower |")
        lines.append(f"| cost per speed-step in a 23-speed batch (ms) | {batch:.4f} | {batch4:.4f} | {rt:.2f} (marginal) | {rt / batch:.0f}x lower |")
        lines.append(f"| ROSS Newmark with constant mesh stiffness, marginal (ms/step) | - | - | "
                     f"{ross['constant']['ms_per_step']:.2f} | |")
    else:
        lines.append(f"| cost per step, one speed (ms) | {single:.3f} | {single4:.3f} | not run | |")
        lines.append(f"| cost per speed-step, 23-speed batch (ms) | {batch:.4f} | {batch4:.4f} | not run | |")
    lines.append(f"| steps per revolution at 1500 rpm alone | {em['single_etdrk4']['steps_per_rev']} | "
                 f"{em['single_rk4']['steps_per_rev']} | | |")
    lines.append(f"| 23-speed sweep 500-6000 rpm, 20 recorded revolutions each + run-in, 2 processes (s) | "
                 f"{em['sweep_s_etdrk4']:.1f} | {em['sweep_s_rk4']:.1f} | | target <= 30 s |")
    lines += ["", f"Mesh-frequency lines of the two sweeps (all sensors and speeds, lines above 1 % of the sensor's "
              f"largest): largest relative difference ETDRK4 / RK4 {em['mesh_line_max_rel_diff']:.2%}.", ""]
    for integ in ("etdrk4", "rk4"):
        lines += [f"Sweep groups, {integ.upper()} (one batched integration each, one process each):", "",
                  "| speeds (rpm) | n | steps/rev | run-in revs | recorded revs | steps | time (s) | periodic |",
                  "|---|---|---|---|---|---|---|---|"]
        for g in em[f"sweep_groups_{integ}"]:
            lines.append(f"| {g['speeds'][0]:.0f}-{g['speeds'][1]:.0f} | {g['n']} | {g['steps_per_rev']} | {g['runin_revs']} | "
                         f"{g['record_revs']} | {g['steps']} | {g['elapsed_s']:.1f} | {g['periodic']} |")
        lines.append("")
    lines += [f"Speed of the mesh-frequency response peak per sensor (ETDRK4): {em['mesh_amp_peak_rpm_etdrk4']}.", "",
              "ROSS model: two 8-element 30 mm steel shafts (Timoshenko, gyroscopic), 28/28 GearElementTVMS "
              "(module 3.175 mm, face 6.35 mm, 20 deg), bearings 2e8 N/m, 108 DOF, no casing; "
              "`MultiRotor.run_time_response(..., method='newmark')` at 1500 rpm, dt = mesh period / 50; marginal cost from runs of "
              f"{ross['tvms']['counts'] if ross else '-'} steps after a 20-step warm-up "
              f"(raw times TVMS {ross['tvms']['elapsed_s'] if ross else '-'} s, warm-up {ross['tvms']['warmup_s'] if ross else '-'} s; "
              f"version {ross['version'] if ross else '-'}).",
              "FACTS.md quotes 1.74 ms/step for ROSS with time-varying mesh stiffness on an idle machine of this kind.", ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, path)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--skip-ross", action="store_true")
    a = ap.parse_args()
    cmd = ".venv/bin/python benchmarks/bench_sim.py" + (" --skip-ross" if a.skip_ross else "")
    ross = None if a.skip_ross else run_ross(1500.0)
    em = run_emacorr()
    print(json.dumps({"emacorr": em, "ross": ross}, indent=1))
    write_md(em, ross, HERE / "results" / "sim.md", cmd)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
