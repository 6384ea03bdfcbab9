"""The converged reference of the default NASA rig sweep (issue #13, "Must show"): casing modes to
3x the highest excited frequency (2 x 28 x 6000 / 60 = 5.6 kHz -> 16.8 kHz, with the static residual
above), rotor modes to 40 kHz (residual above), the default sweep 500:6000:250 rpm, every other
setting as in emacorr/data/rig_nasa.toml except the record length (4 revolutions: the records are
periodic over whole revolutions, so mesh-order lines are exact with any whole number).

Run (165 s on the shared 2-core machine, 2 worker processes; 240 casing + rotor modes = 322 modal DOF):
    .venv/bin/python tests/data/sim_reference/make_reference.py
Writes nasa_converged.json beside this file (read by tests/sim/test_sim_convergence.py).
"""

from __future__ import annotations

import json
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[2]))

from emacorr.sim.config import build_rig, load_rig  # noqa: E402
from emacorr.sim.model import assemble, reduce  # noqa: E402
from emacorr.sim.sweep import sweep  # noqa: E402


def main() -> int:
    t0 = time.perf_counter()
    spec = load_rig()
    f_exc = 2 * 28 * float(np.max(spec.speeds_rpm)) / 60.0
    raw = dict(spec.raw)
    raw["casing"] = dict(raw["casing"], f_hi_hz=3.0 * f_exc, residual="static")
    spec = replace(spec, raw=raw)
    cfg = build_rig(spec)
    msys = reduce(assemble(cfg), 40000.0)
    opts = replace(spec.run, record_revolutions=4)
    res = sweep(msys, spec.speeds_rpm, opts, workers=2)
    out = {
        "what": "NASA rig, default sweep; casing modes to 3 x 5.6 kHz + static residual; rotor modes to 40 kHz + residual",
        "casing_f_hi_hz": 3.0 * f_exc, "n_casing_modes": int(cfg.casing.n_modes), "rotor_cutoff_hz": 40000.0,
        "n_modal": int(msys.n), "record_revolutions": 4, "speeds_rpm": res.speeds_rpm.tolist(),
        "sensors": list(res.sensor_names),
        "order_amplitude": {s: {str(k): res.mesh_amplitude(k)[:, i].tolist() for k in (1, 2, 3)}
                            for i, s in enumerate(res.sensor_names)},
        "dte_peak_to_peak_m": res.dte_peak_to_peak_m()[:, 0].tolist(),
        "dynamic_factor": res.dynamic_factor()[:, 0].tolist(),
        "periodic": [bool(x) for g in res.groups for x in g.periodic],
        "steps_per_rev": [g.steps_per_rev for g in res.groups],
        "elapsed_s": time.perf_counter() - t0, "python": platform.python_version(),
    }
    (HERE / "nasa_converged.json").write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps({k: out[k] for k in ("n_casing_modes", "n_modal", "steps_per_rev", "elapsed_s")}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
