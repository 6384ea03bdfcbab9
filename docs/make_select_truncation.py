"""Truncation error of casing mode sets on the bundled study (issue #13 item 2).

The bundled study's rig and sweep (emacorr/data/rig_nasa.toml in its default housing, 500-6000 rpm
in 500 rpm steps, 4 recorded revolutions): one reference sweep with the FE housing modes to the
automatic band (8.4 kHz) plus their residual flexibility, split by casing mode
(:mod:`emacorr.sim.dominance`); then, for

* the paper's 8-mode set: the FE mode nearest in frequency to each of the paper's 8 analytical
  frequencies (FACTS.md Table 2: 658 ... 3012 Hz) -- our housing is not the paper's, so this is a
  frequency proxy;
* the bundled study's paired set (rule "paired": 13 modes);
* the dominance-chosen set (rule "dominant", within 1 dB, candidates the 0-3 kHz FE modes and
  all reference modes),

the predicted truncation error (fixed bearing forces) and the error of a real coupled sweep of the
set (its modes + the residual flexibility of all others), per sensor and mesh order.

Run: .venv/bin/python docs/make_select_truncation.py   (writes docs/data/select_truncation.md, .json)
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from emacorr.sim.config import load_rig, parse_speeds  # noqa: E402
from emacorr.sim.dominance import dominance_db, modal_contributions, set_report, smallest_set  # noqa: E402
from emacorr.sim.orders import casing_order_amplitudes  # noqa: E402

PAPER_FE_HZ = [658.0, 1006.0, 1762.0, 2051.0, 2336.0, 2536.0, 2752.0, 3012.0]  # FACTS.md Table 2, FE column
PAIRED = [1, 2, 3, 4, 5, 9, 11, 12, 14, 15, 16, 17, 21]  # the bundled study's reduced set (docs/data/study_numbers.json)
MAX_DB = 1.0
FLOOR_DB = -20.0


def main() -> int:
    t0 = time.perf_counter()
    spec = load_rig()
    speeds = parse_speeds("500:6000:500")
    opts = replace(spec.run, record_revolutions=4)
    c = modal_contributions(spec, speeds_rpm=speeds, options=opts, orders=(1, 2))
    t_ref = time.perf_counter() - t0
    f = c.frequency_hz
    band3 = np.flatnonzero(f <= 3000.0)
    paper = sorted({int(np.argmin(np.abs(f[band3] - x))) for x in PAPER_FE_HZ})
    sets = {
        "paper's 8 (nearest FE mode to each Table 2 FE frequency)": np.array(paper),
        "paired (the bundled study's rule)": c.index_of(PAIRED),
        f"dominant within {MAX_DB:g} dB, 0-3 kHz modes": smallest_set(c, MAX_DB, floor_db=FLOOR_DB, candidates=band3)[0],
        f"dominant within {MAX_DB:g} dB, all {c.n_modes} reference modes": smallest_set(c, MAX_DB, floor_db=FLOOR_DB)[0],
        "none (residual flexibility only)": np.zeros(0, int),
    }
    out = {"reference": c.source, "speeds_rpm": c.speeds_rpm.tolist(), "floor_db": FLOOR_DB,
           "reference_sweep_s": round(t_ref, 1), "dominance_db": dict(zip(map(int, c.fe_mode), map(float, dominance_db(c)))),
           "sets": []}
    rows = []
    for label, idx in sets.items():
        pred = set_report(c, idx, label, floor_db=FLOOR_DB)
        t1 = time.perf_counter()
        modes = c.modes.select(np.sort(idx)) if len(idx) else None
        if modes is None:
            sim = None
        else:
            amp = casing_order_amplitudes(modes, config=spec, speeds_rpm=speeds, orders=(1, 2), options=opts)
            sim = set_report(c, idx, label, floor_db=FLOOR_DB, amplitudes=amp)
        out["sets"].append({"predicted": pred.to_dict(), "simulated": None if sim is None else sim.to_dict(),
                            "sweep_s": round(time.perf_counter() - t1, 1)})
        for o, k in enumerate(pred.orders):
            for i, s in enumerate(pred.sensor_names):
                rows.append(f"| {label} | {len(idx)} | {s} | {k} | {pred.error_db[o][i]:.2f} "
                            f"| {'' if sim is None else f'{sim.error_db[o][i]:.2f} (at {sim.worst_rpm[o][i]:g})'} |")
        print(label, [int(c.fe_mode[i]) for i in np.sort(idx)], pred.max_error_db, None if sim is None else sim.max_error_db,
              flush=True)
    (HERE / "data" / "select_truncation.json").write_text(json.dumps(out, indent=1) + "\n")
    md = ["# Truncation error of casing mode sets on the bundled study (docs/make_select_truncation.py)", "",
          f"Reference: {c.source} (FE modes to the automatic band), {len(speeds)} speeds "
          f"{speeds.min():g}-{speeds.max():g} rpm, 4 recorded revolutions; lines below {FLOOR_DB:g} dB of the "
          "largest line of their sensor and order are left out. Error = max over speeds of "
          "|20 log10(a / a_ref)|.", "",
          "Sets (FE mode numbers):", ""]
    for d in out["sets"]:
        md.append(f"* {d['predicted']['label']}: {d['predicted']['fe_modes']}")
    md += ["", "| set | modes | sensor | order | predicted (dB) | coupled sweep (dB, at rpm) |", "|---|---|---|---|---|---|"]
    md += rows
    md += ["", f"Reference sweep {t_ref:.0f} s; machine shared, timings are upper bounds.", ""]
    (HERE / "data" / "select_truncation.md").write_text("\n".join(md))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
