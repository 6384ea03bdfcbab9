"""What drives the simulated spectra (issue #13 item 5): friction coefficient, tooth-stiffness
model and tip relief, on the default NASA rig (FE housing with the automatic band and residual
flexibility, default 12 kHz rotor basis + residual), at the paper's two peak speeds.

Run: .venv/bin/python docs/make_sim_sensitivity.py   (writes docs/data/sim_sensitivity.md and .json)
Each case: mesh-line 0-pk casing acceleration at 1500 and 5500 rpm (acc_top, acc_end), dynamic
factor, and the static TE mesh harmonic at the nominal torque (FACTS.md: ~0.3 um with the relief).
"""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from emacorr.sim.config import build_rig, load_rig  # noqa: E402
from emacorr.sim.gear import static_transmission_error  # noqa: E402
from emacorr.sim.model import assemble, reduce  # noqa: E402
from emacorr.sim.simulate import run_batch  # noqa: E402

CASES = [
    ("default: ISO 6336, linear relief 23/25 um, mu 0.05", {}),
    ("mu = 0", {"friction_coefficient": 0.0}),
    ("mu = 0.03", {"friction_coefficient": 0.03}),
    ("mu = 0.08", {"friction_coefficient": 0.08}),
    ("potential-energy stiffness", {"stiffness_model": "potential_energy"}),
    ("no tip relief", {"tip_relief_driver_m": 0.0, "tip_relief_driven_m": 0.0}),
]


def main() -> int:
    spec = load_rig()
    cfg0 = build_rig(spec)
    speeds = [1500.0, 5500.0]
    opts = replace(spec.run, record_revolutions=4)
    rows = []
    for label, change in CASES:
        m = cfg0.meshes[0]
        cfg = replace(cfg0, meshes=(replace(m, gear=replace(m.gear, **change)),))
        msys = reduce(assemble(cfg), spec.rotor_mode_cutoff_hz)
        r = run_batch(msys, speeds, opts)
        amp = r.mesh_amplitude(1)
        names = list(r.sensor_names)
        law = msys.meshes[0].law
        ste = static_transmission_error(law.table.spec, cfg.drive.load_torque_nm, table=law.table)
        rows.append({"case": label, "ste_h1_um": float(ste.harmonic_amplitudes_m[0] * 1e6),
                     "acc_top_1500": float(amp[0, names.index("acc_top")]),
                     "acc_end_5500": float(amp[1, names.index("acc_end")]),
                     "acc_top_5500": float(amp[1, names.index("acc_top")]),
                     "df_1500": float(r.dynamic_factor()[0, 0]), "df_5500": float(r.dynamic_factor()[1, 0])})
        print(rows[-1], flush=True)
    out = HERE / "data"
    out.mkdir(exist_ok=True)
    (out / "sim_sensitivity.json").write_text(json.dumps(rows, indent=1) + "\n")
    lines = ["| case | STE mesh harmonic (um) | acc_top @ 1500 rpm | acc_end @ 5500 rpm | acc_top @ 5500 rpm | DF 1500 | DF 5500 |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['ste_h1_um']:.3f} | {r['acc_top_1500']:.3g} | {r['acc_end_5500']:.3g} | "
                     f"{r['acc_top_5500']:.3g} | {r['df_1500']:.3f} | {r['df_5500']:.3f} |")
    (out / "sim_sensitivity.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main() if np else 1)
