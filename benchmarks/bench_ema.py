"""EMA benchmark: emacorr pLSCF pole estimation against sdypy-EMA's LSCF, side by side.

Data (built in memory, seeded): 348 FRFs (116 nodes x 3 directions, one
reference, as the reference study's housing test) x 4001 lines, 0-2000 Hz,
accelerance of 14 known modes in 100-1900 Hz (1-2 % damping, one pair 0.5 %
apart) plus 0.5 % complex noise.

Orders: sdypy-EMA's ``Model(pol_order_high=100).get_poles('lscf')`` solves the
common-denominator LSCF for denominator degrees 2, 4, ..., 200 (100 model
orders).  emacorr is asked for exactly the same degrees
(``plscf(frf, orders=range(2, 201, 2))``).  Both pole sets go through the same
stabilization (1 % / 5 % / 2 %) and automatic clustering, and the selected modes
are compared with the truth.

sdypy-EMA is never a dependency: it is installed from PyPI into its own venv
``benchmarks/.cache/sdypy-venv`` and timed in a subprocess (same machine, same
run, same data passed as .npy).  Peak memory of emacorr's pole estimation for
1 000 FRFs x 8 192 lines (same degrees) is measured in a subprocess as
``ru_maxrss``.  Writes ``benchmarks/results/ema.md``.

    python benchmarks/bench_ema.py [--repeat 3] [--skip-peer]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

CACHE = HERE / ".cache"
RESULTS = HERE / "results"
PEER_VENV = CACHE / "sdypy-venv"
DEGREES = list(range(2, 201, 2))

TRUE_HZ = np.array([130.0, 245.0, 380.0, 520.0, 522.6, 690.0, 820.0, 975.0, 1110.0, 1260.0, 1400.0, 1530.0,
                    1680.0, 1820.0])
TRUE_ZETA = np.array([0.012, 0.010, 0.015, 0.010, 0.011, 0.013, 0.010, 0.018, 0.012, 0.014, 0.010, 0.016,
                      0.012, 0.011])


def make_frf(n_out: int = 348, n_f: int = 4001, f_max: float = 2000.0, noise: float = 0.005, seed: int = 7):
    """Accelerance of known modes (modal superposition of the exact poles) plus complex noise."""
    from emacorr import Dofs, FRFSet

    rng = np.random.default_rng(seed)
    f = np.linspace(0.0, f_max, n_f)
    w = 2 * np.pi * f
    wn = 2 * np.pi * TRUE_HZ
    lam = -TRUE_ZETA * wn + 1j * wn * np.sqrt(1 - TRUE_ZETA**2)
    phi = rng.standard_normal((n_out, len(lam)))
    phi[0] = np.sign(phi[0]) * (0.5 + np.abs(phi[0]))  # the driving point excites every mode
    ref = phi[0]
    jw = 1j * w
    # proportional damping, unit modal mass: R_pq = phi_p phi_q / (2 j w_d)
    res = (phi * ref[None, :] / (2j * lam.imag)[None, :])[:, None, :]  # (n_out, 1, n_m)
    g = 1 / (jw[None, :] - lam[:, None])
    gc = 1 / (jw[None, :] - np.conj(lam)[:, None])
    h = (np.einsum("oim,mf->oif", res, g) + np.einsum("oim,mf->oif", np.conj(res), gc)) * (jw**2)[None, None, :]
    rms = np.sqrt(np.mean(np.abs(h) ** 2, axis=2, keepdims=True))
    h = h + noise * rms * (rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape)) / np.sqrt(2)
    nodes = np.arange(1, n_out // 3 + 1) if n_out % 3 == 0 else np.arange(1, n_out + 1)
    rsp = Dofs.grid(nodes, ["X", "Y", "Z"]) if n_out % 3 == 0 else Dofs.grid(nodes, ["Z"])
    return FRFSet(f, h, rsp, rsp[[0]], kind="accelerance", name="bench synthetic")


def select_from_poles(orders, poles_per_order, participation_per_order, lo, hi):
    """Same stabilization + clustering for both tools' poles."""
    from emacorr.ema import select_poles, stabilize
    from emacorr.ema.plscf import PoleEstimates

    pe = PoleEstimates(np.asarray(orders), tuple(poles_per_order), tuple(participation_per_order), lo, hi, 1, 0.0)
    st = stabilize(pe)
    sel = select_poles(st)
    return sel.frequency_hz, sel.damping_ratio, st.n_stable


def run_emacorr_fit(frf, repeat: int, **options):
    """The whole ``fit`` (poles, stabilization, selection, LSFD, quality; refinement as ``options`` say)
    at the same degrees; ``options`` passed to ``fit`` (``refine=True``: with the pole refinement, which
    the default ``"auto"`` leaves out for these 348 FRFs)."""
    from emacorr.ema import fit

    lo, hi = float(frf.frequency_hz[1]), float(frf.frequency_hz[-1])
    times, cpus = [], []
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        r = fit(frf, band_hz=(lo, hi), max_order=DEGREES[-1], min_order=DEGREES[0], order_step=2, **options)
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return min(times), min(cpus), r


def run_emacorr(frf, repeat: int):
    from emacorr.ema import plscf

    times, cpus = [], []
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        pe = plscf(frf, f_lo_hz=frf.frequency_hz[1], f_hi_hz=frf.frequency_hz[-1], orders=DEGREES)
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return min(times), min(cpus), pe


PEER_SCRIPT = textwrap.dedent(
    """
    import json, sys, time, warnings
    import numpy as np
    warnings.simplefilter("ignore")
    from sdypy import EMA
    d = np.load(sys.argv[1])
    frf, freq = d["frf"], d["freq"]
    repeat = int(sys.argv[3])
    times, cpus = [], []
    for _ in range(repeat):
        m = EMA.Model(frf=frf, freq=freq, lower=float(freq[1]), upper=float(freq[-1]), pol_order_high=100,
                      frf_form="accelerance")
        c0, t0 = time.process_time(), time.perf_counter()
        m.get_poles(method="lscf", show_progress=False)
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    poles = m.all_poles
    np.savez(sys.argv[2], **{f"p{k}": np.asarray(p) for k, p in enumerate(poles)})
    import importlib.metadata as md
    print(json.dumps({"best_s": min(times), "best_cpu_s": min(cpus), "n_orders": len(poles), "version": md.version("sdypy-EMA")}))
    """
)


def ensure_peer() -> Path:
    py = PEER_VENV / "bin" / "python"
    if not py.exists():
        subprocess.check_call([sys.executable, "-m", "venv", str(PEER_VENV)])
        subprocess.check_call([str(py), "-m", "pip", "install", "-q", "sdypy-EMA"])
    return py


def run_peer(frf, repeat: int, threads: int | None):
    py = ensure_peer()
    CACHE.mkdir(parents=True, exist_ok=True)
    data = CACHE / "ema_bench_frf.npz"
    out = CACHE / "ema_bench_peer_poles.npz"
    script = CACHE / "ema_bench_peer.py"
    script.write_text(PEER_SCRIPT)
    np.savez(data, frf=np.asarray(frf.flat()), freq=np.asarray(frf.frequency_hz))
    env = dict(os.environ)
    if threads is not None:
        env["OPENBLAS_NUM_THREADS"] = str(threads)
    res = subprocess.run([str(py), str(script), str(data), str(out), str(repeat)], capture_output=True, text=True,
                         check=True, env=env)
    info = json.loads(res.stdout.strip().splitlines()[-1])
    z = np.load(out)
    poles = [z[f"p{k}"] for k in range(info["n_orders"])]
    return info, poles


MEM_SCRIPT = textwrap.dedent(
    """
    import json, resource, sys, time
    sys.path.insert(0, sys.argv[1])
    from benchmarks.bench_ema import make_frf, DEGREES
    from emacorr.ema import plscf
    frf = make_frf(n_out=1000, n_f=8192, f_max=4000.0)
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    pe = plscf(frf, f_lo_hz=frf.frequency_hz[1], f_hi_hz=frf.frequency_hz[-1], orders=DEGREES)
    dt = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"peak_mib": peak / 1024, "data_mib": base / 1024, "time_s": dt}))
    """
)


def run_memory():
    script = CACHE / "ema_bench_mem.py"
    script.write_text(MEM_SCRIPT)
    res = subprocess.run([sys.executable, str(script), str(ROOT)], capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def _match(found, truth, tol=0.005):
    return sum(bool(np.any(np.abs(found - t) <= tol * t)) for t in truth)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-peer", action="store_true", help="do not run sdypy-EMA (no network)")
    ap.add_argument("--peer-default-threads", action="store_true",
                    help="also time sdypy-EMA with OpenBLAS' default thread count (slow on a loaded machine)")
    args = ap.parse_args()
    import scipy

    load0 = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    frf = make_frf()
    lo, hi = float(frf.frequency_hz[1]), float(frf.frequency_hz[-1])
    t_em, cpu_em, pe = run_emacorr(frf, args.repeat)
    em_f, em_z, em_stable = select_from_poles(pe.orders, pe.poles, pe.participation, lo, hi)
    rows = [("emacorr plscf", t_em, cpu_em, em_f, em_z, em_stable)]
    t_fit, cpu_fit, r_fit = run_emacorr_fit(frf, args.repeat)
    fit_row = ("emacorr full `fit`, default options (poles, stabilization, selection, LSFD; refine='auto': "
               "not for 348 FRFs)", t_fit, cpu_fit,
               r_fit.modes.frequency_hz, r_fit.modes.damping_ratio, r_fit.stabilization.n_stable)
    t_nr, cpu_nr, r_nr = run_emacorr_fit(frf, args.repeat, refine=True)
    fit_nr_row = ("emacorr `fit(refine=True)` (the same with the pole refinement forced)", t_nr, cpu_nr,
                  r_nr.modes.frequency_hz, r_nr.modes.damping_ratio, r_nr.stabilization.n_stable)
    peer_version = "not run"
    peer_settings = [] if args.skip_peer else [1] + ([None] if args.peer_default_threads else [])
    for threads in peer_settings:
        info, ppoles = run_peer(frf, args.repeat, threads)
        peer_version = info["version"]
        keep_p, keep_l = [], []
        for p in ppoles:
            p = np.asarray(p, dtype=complex)
            w = np.abs(p)
            m = (p.imag > 0) & (p.real < 0) & (w >= 2 * np.pi * lo) & (w <= 2 * np.pi * hi)
            p = p[m][np.argsort(w[m])]
            keep_p.append(p)
            keep_l.append(np.ones((1, len(p)), complex))
        pf, pz, pst = select_from_poles(DEGREES[: len(ppoles)], keep_p, keep_l, lo, hi)
        label = "1 BLAS thread" if threads == 1 else "default BLAS threads"
        rows.append((f"sdypy-EMA {peer_version} LSCF ({label})", info["best_s"], info.get("best_cpu_s", float("nan")), pf, pz,
                     pst))
    mem = run_memory()

    lines = [
        "## EMA: pLSCF pole estimation, emacorr vs sdypy-EMA LSCF",
        "",
        f"Command: `python benchmarks/bench_ema.py --repeat {args.repeat}`. Data: 348 FRFs (116 nodes x 3 "
        "directions, 1 reference) x 4001 lines, 0-2000 Hz, 14 known modes (one pair 0.5 % apart: 520.0 / 522.6 Hz), 0.5 % complex "
        "noise, seeded. Both tools solve denominator degrees 2, 4, ..., 200 (sdypy-EMA `pol_order_high=100`, "
        "100 model orders); wall time of the pole estimation only, best of the repeats. sdypy-EMA runs in its own "
        "venv (`benchmarks/.cache/sdypy-venv`, from PyPI) in a subprocess on the same data in the same run. Both "
        "pole sets go through the same emacorr stabilization (1 % / 5 % / 2 %) and automatic clustering; the "
        "'full fit' row is the whole `emacorr.ema.fit` with its default options (pLSCF, stabilization, selection, "
        "LSFD, quality; the pole refinement is automatic only up to 64 FRFs) at the same degrees, the next row "
        "the same with the refinement forced (`refine=True`); "
        "'modes found' counts selected modes within 0.5 % of a true frequency. On this band (it reaches 0 Hz, "
        "the z basis is well conditioned) emacorr's Gram work takes its FFT route: one 2-D FFT per order on one "
        "worker thread, no per-output work (`emacorr/ema/toeplitz_gram.py`; a band far from 0 Hz takes the "
        "direct route, two worker threads with one OpenBLAS thread each, see `emacorr/_blas.py`), while the "
        "calling thread finds the poles of the orders as their blocks arrive; 'CPU s' is the process CPU time of the same "
        "best-of call (on a loaded machine the more telling figure). sdypy-EMA is timed with "
        "`OPENBLAS_NUM_THREADS=1` (on a busy 2-core machine multi-threaded OpenBLAS spin-waits: one such run "
        "of sdypy-EMA took 184 s instead of seconds; `--peer-default-threads` adds that row).",
        "",
        f"Machine: {platform.node() or 'unknown'}, {platform.machine()}, {os.cpu_count()} CPUs, Python "
        f"{platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}; load average at the "
        f"start {load0:.1f} (other jobs share the machine: absolute times are noisy, the side-by-side ratio "
        f"less so).",
        "",
        "| tool | time s | CPU s | stable poles | modes selected | true modes found (of 14) | spurious |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, t, cpu, f, _z, nst in rows[:1] + [fit_row, fit_nr_row] + rows[1:]:
        found = _match(f, TRUE_HZ)
        spurious = int(sum(not np.any(np.abs(TRUE_HZ - x) <= 0.005 * x) for x in f))
        lines.append(f"| {name} | {t:.3f} | {cpu:.3f} | {nst} | {len(f)} | {found} | {spurious} |")
    if len(rows) >= 2:
        best_peer = min(r[1] for r in rows[1:])
        lines += ["", f"Speed-up emacorr / sdypy-EMA (its fastest setting): **{best_peer / rows[0][1]:.1f}x** "
                  f"wall time, {rows[1][2] / rows[0][2]:.1f}x CPU time (target >= 10x).",
                  f"Full emacorr `fit` against sdypy-EMA's pole estimation alone: **{best_peer / t_fit:.1f}x** wall "
                  f"time, {rows[1][2] / cpu_fit:.1f}x CPU time (issue #10 target >= 20x); with the pole "
                  f"refinement forced {best_peer / t_nr:.1f}x wall, {rows[1][2] / cpu_nr:.1f}x CPU."]
        fe, fp = rows[0][3], rows[1][3]
        common = [(a, fp[np.argmin(np.abs(fp - a))]) for a in fe if len(fp)]
        if common:
            dev = max(abs(a - b) / a for a, b in common)
            lines.append(f"Largest frequency difference between the two tools' selected modes: {dev:.2e} relative.")
    lines += [
        "",
        f"Peak memory, emacorr pole estimation for 1 000 FRFs x 8 192 lines (same 100 orders, subprocess "
        f"`ru_maxrss`): **{mem['peak_mib']:.0f} MiB** (of which {mem['data_mib']:.0f} MiB is the process with its "
        f"data before the call; target < 2048 MiB); time {mem['time_s']:.2f} s.",
        "",
    ]
    RESULTS.mkdir(parents=True, exist_ok=True)
    from emacorr._atomic import atomic_write_text

    atomic_write_text(RESULTS / "ema.md", "\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
