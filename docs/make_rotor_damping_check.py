"""Does the rotor modal damping (2 %, on absolute velocity) carry the mesh-order lines? (issue #13 item 6)

The default NASA rig at the paper's two peak speeds (1500, 5500 rpm), mesh orders 1 and 2 at the
three sensors, with [run] rotor_damping_ratio = 0.02 (default), 0.01 and 0 (no rotor modal damping
at all; bearing, mesh and casing damping stay).  The absolute-versus-relative question concerns the
part of that damping force that comes from the casing's motion under the rotor; if removing the
whole damping moves the mesh lines little, that part cannot carry them either.

Run: .venv/bin/python docs/make_rotor_damping_check.py   (writes docs/data/rotor_damping.md)
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from emacorr.sim.config import build_rig, load_rig  # noqa: E402
from emacorr.sim.model import assemble, reduce  # noqa: E402
from emacorr.sim.sweep import sweep  # noqa: E402

SPEEDS = [1500.0, 5500.0]


def lines(zeta: float):
    spec = load_rig()
    raw = dict(spec.raw)
    raw["run"] = dict(raw.get("run", {}), rotor_damping_ratio=zeta)
    spec = replace(spec, raw=raw)
    cfg = replace(build_rig(spec, speeds_rpm=SPEEDS), rotor_damping_ratio=zeta)
    res = sweep(reduce(assemble(cfg), spec.rotor_mode_cutoff_hz), SPEEDS, replace(spec.run, record_revolutions=2),
                workers=2)
    return res.sensor_names, {k: res.mesh_amplitude(k) for k in (1, 2)}


def main() -> int:
    names, ref = lines(0.02)
    rows = ["# Rotor modal damping and the mesh-order lines (docs/make_rotor_damping_check.py)", "",
            "Default NASA rig, 2 recorded revolutions; 0-pk m/s^2 and the change against the default 2 %.", "",
            "| rotor damping | speed (rpm) | order | " + " | ".join(names) + " |",
            "|---|---|---|" + "---|" * len(names)]
    worst = 0.0
    for zeta in (0.02, 0.01, 0.0):
        _, a = (names, ref) if zeta == 0.02 else lines(zeta)
        for k in (1, 2):
            for i, r in enumerate(SPEEDS):
                cells = []
                for s in range(len(names)):
                    x, x0 = a[k][i, s], ref[k][i, s]
                    ch = (x / x0 - 1) * 100
                    if zeta != 0.02:
                        worst = max(worst, abs(ch))
                    cells.append(f"{x:.4g}" + ("" if zeta == 0.02 else f" ({ch:+.1f} %)"))
                rows.append(f"| {zeta:g} | {r:g} | {k} | " + " | ".join(cells) + " |")
    rows += ["", f"Largest change: {worst:.1f} %.", ""]
    (HERE / "data" / "rotor_damping.md").write_text("\n".join(rows))
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
