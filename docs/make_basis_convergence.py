"""Worst mesh-line error of a reduced basis against the converged reference (docs/sim.md, "Basis
convergence"): the table there and its "other measured combinations" come from this script.

    .venv/bin/python docs/make_basis_convergence.py                          # the defaults of rig_nasa.toml
    .venv/bin/python docs/make_basis_convergence.py --margin 1.25 --rotor-hz 8000
    .venv/bin/python docs/make_basis_convergence.py --margin 1.5 --speeds 3500,4000,5000

Reads tests/data/sim_reference/nasa_converged.json (make_reference.py beside it) and runs the same
sweep (4 recorded revolutions) with casing ``band_margin`` (or ``--casing-hz``: a fixed band) and the
rotor cutoff given; prints, per sensor and mesh order 1-2, the worst ``(a - a_ref) / max(a_ref, floor)``
(floor: 1 % of the largest reference line of that sensor and order over the sweep, as
tests/sim/test_sim_convergence.py) and the largest relative DTE peak-to-peak difference.  A subset of
speeds is integrated in its own groups, whose time step follows their own slowest speed: its lines
can differ by a few % from the whole sweep's (RK4: 4250 rpm, side sensor, order 2: +4.3 % alone,
+6.5 % in the sweep; ETDRK4, the default, runs every group above 1000 rpm at the mesh-period
minimum, so there +5.3 % both), so the docs' table is of the whole sweep.  ``--integrator rk4``
gives the RK4 figures docs/sim.md quotes beside the table (the reference is an RK4 run).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
REF = ROOT / "tests" / "data" / "sim_reference" / "nasa_converged.json"


def main(argv=None) -> int:
    from emacorr.sim.config import build_rig, load_rig
    from emacorr.sim.model import assemble, reduce
    from emacorr.sim.sweep import sweep

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--margin", type=float, default=None, help="casing band_margin (default: the rig file's)")
    ap.add_argument("--casing-hz", type=float, default=None, help="a fixed casing band f_hi_hz instead of 'auto'")
    ap.add_argument("--rotor-hz", type=float, default=None, help="rotor mode cutoff (default: the rig file's)")
    ap.add_argument("--speeds", default=None, help="a subset of the reference speeds, e.g. 3500,4000")
    ap.add_argument("--integrator", default=None, choices=("auto", "etdrk4", "rk4"),
                    help="[run] integrator (default: the rig file's, 'auto': ETDRK4 for this model)")
    a = ap.parse_args(argv)
    ref = json.loads(REF.read_text())
    spec = load_rig()
    raw = dict(spec.raw)
    casing = dict(raw["casing"])
    if a.margin is not None:
        casing["band_margin"] = a.margin
    if a.casing_hz is not None:
        casing["f_hi_hz"] = a.casing_hz
    raw["casing"] = casing
    spec = replace(spec, raw=raw)
    cfg = build_rig(spec)
    cutoff = spec.rotor_mode_cutoff_hz if a.rotor_hz is None else a.rotor_hz
    all_rpm = np.asarray(ref["speeds_rpm"])
    keep = (np.arange(len(all_rpm)) if a.speeds is None else
            np.flatnonzero(np.isin(all_rpm, [float(x) for x in a.speeds.split(",")])))
    opts = replace(spec.run, record_revolutions=4)
    if a.integrator is not None:
        opts = replace(opts, integrator=a.integrator)
    res = sweep(reduce(assemble(cfg), cutoff), all_rpm[keep], opts, workers=2)
    print(f"casing modes {cfg.casing.n_modes}, rotor cutoff {cutoff:g} Hz, {len(keep)} speeds, integrator "
          f"{opts.integrator}, steps per revolution {[g.steps_per_rev for g in res.groups]}")
    for i, s in enumerate(res.sensor_names):
        for k in (1, 2):
            r_all = np.asarray(ref["order_amplitude"][s][str(k)])
            r = r_all[keep]
            err = (res.mesh_amplitude(k)[:, i] - r) / np.maximum(r, 0.01 * r_all.max())
            j = int(np.argmax(np.abs(err)))
            print(f"{s} order {k}: worst {100 * err[j]:+.1f} % at {all_rpm[keep][j]:g} rpm")
    d, dr = res.dte_peak_to_peak_m()[:, 0], np.asarray(ref["dte_peak_to_peak_m"])[keep]
    print(f"DTE peak-to-peak: largest difference {100 * np.max(np.abs(d / dr - 1)):.1f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
