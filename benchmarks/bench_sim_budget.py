"""Benchmark: the default sweep's cost now against the code before issue #13 (its time budget).

Issue #13 asks that "the sweep benchmark stays within 2x of today's time for the default study";
"today" is the code before its work began, commit ``606d2d2`` (60 modal DOF: 0-3 kHz casing,
rotor to 8 kHz, no residual flexibility, RK4).  This script checks that commit out into
``benchmarks/.cache/baseline-<rev>`` (a detached ``git worktree``; once), and in ONE run times the
default 23-speed sweep of each checkout's own default NASA rig: each of the sweep's two groups
(``split_speeds`` of that checkout) integrated alone in a subprocess with one BLAS thread, CPU
time (the figure a loaded machine disturbs least) and wall time.  The checkouts alternate and the
best of ``--repeat`` runs is kept.  The current code is also timed with ``integrator = "rk4"``
(the integrator the #13 defaults ran with before the exponential integrator).

Run: ``.venv/bin/python benchmarks/bench_sim_budget.py [--repeat 2] [--baseline 606d2d2]``.
Writes ``benchmarks/results/sim_budget.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CACHE = HERE / ".cache"

CHILD = r'''
import json, sys, time
from dataclasses import replace
from emacorr._blas import blas_threads
from emacorr.sim.config import build_rig, load_rig
from emacorr.sim.model import assemble, reduce
from emacorr.sim.simulate import run_batch
from emacorr.sim.sweep import split_speeds
spec = load_rig(); cfg = build_rig(spec)
try:
    msys = reduce(assemble(cfg), spec.rotor_mode_cutoff_hz)
except AttributeError:        # the baseline's reduce() takes its default cutoff
    msys = reduce(assemble(cfg))
opts = spec.run
if sys.argv[1] != "default":
    opts = replace(opts, integrator=sys.argv[1])
out = {"n_modal": msys.n, "groups": []}
for g, plan in split_speeds(msys, spec.speeds_rpm, 2, opts):
    with blas_threads(1):
        c0, t0 = time.process_time(), time.perf_counter()
        r = run_batch(msys, g, opts, plan=plan)
        out["groups"].append({"speeds": [float(g[0]), float(g[-1])], "steps_per_rev": int(plan.steps_per_rev),
                              "steps": int(r.steps_total), "cpu_s": time.process_time() - c0,
                              "wall_s": time.perf_counter() - t0})
print("RESULT " + json.dumps(out))
'''


def baseline_checkout(rev: str) -> Path:
    path = CACHE / f"baseline-{rev}"
    if not (path / "emacorr").is_dir():
        CACHE.mkdir(parents=True, exist_ok=True)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-f", str(path), rev], check=True,
                       capture_output=True)
    return path


def run_child(checkout: Path, integrator: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(checkout), OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, "-c", CHILD, integrator], cwd=str(checkout), env=env, capture_output=True,
                       text=True, check=True)
    line = next(ln for ln in p.stdout.splitlines() if ln.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--baseline", default="606d2d2")
    a = ap.parse_args()
    base = baseline_checkout(a.baseline)
    cases = [("baseline", base, "default"), ("now", ROOT, "default"), ("now, RK4", ROOT, "rk4")]
    best: dict[str, dict] = {}
    load0 = os.getloadavg()[0]
    for _ in range(a.repeat):
        for label, path, integ in cases:
            r = run_child(path, integ)
            slow_cpu = max(g["cpu_s"] for g in r["groups"])
            if label not in best or slow_cpu < max(g["cpu_s"] for g in best[label]["groups"]):
                best[label] = r
            print(label, json.dumps(r), file=sys.stderr, flush=True)
    load1 = os.getloadavg()[0]
    ref = max(g["cpu_s"] for g in best["baseline"]["groups"])
    lines = ["## Simulator time budget (issue #13): the default sweep now against the code before #13", "",
             f"Command: `.venv/bin/python benchmarks/bench_sim_budget.py --repeat {a.repeat} --baseline {a.baseline}`", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; load average "
             f"{load0:.1f} at the start, {load1:.1f} at the end (shared machine: CPU time is the steadier figure). "
             f"Each checkout's own default NASA rig and 23-speed sweep (500-6000 rpm, 20 recorded revolutions + "
             f"run-in), each of its two sweep groups integrated alone with one BLAS thread, best of {a.repeat} "
             "alternated runs.", "",
             "| code | modal DOF | group (rpm) | steps/rev | steps | CPU s | wall s | slower group CPU / baseline |",
             "|---|---|---|---|---|---|---|---|"]
    names = {"baseline": f"before #13 (`{a.baseline}`: 0-3 kHz casing, rotor 8 kHz, RK4)",
             "now": "now (8.4 kHz casing, rotor 12 kHz, residual flexibility, ETDRK4)",
             "now, RK4": "now with `integrator = \"rk4\"`"}
    for label, r in best.items():
        slow = max(g["cpu_s"] for g in r["groups"])
        for i, g in enumerate(r["groups"]):
            ratio = f"**{slow / ref:.2f}x**" if i == 0 else ""
            lines.append(f"| {names[label] if i == 0 else ''} | {r['n_modal'] if i == 0 else ''} | "
                         f"{g['speeds'][0]:.0f}-{g['speeds'][1]:.0f} | {g['steps_per_rev']} | {g['steps']} | "
                         f"{g['cpu_s']:.1f} | {g['wall_s']:.1f} | {ratio} |")
    lines += ["", "Issue #13's budget: within 2x of the code before it."]
    out = HERE / "results" / "sim_budget.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, out)
    print(out.read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
