"""Issue #13 "Must show": the default reduced basis (casing band 1.5 x the highest excited mesh
harmonic, 12 kHz rotor basis, residual flexibility of both) against a converged reference.

The reference (tests/data/sim_reference/nasa_converged.json, made by make_reference.py beside it,
about 3 minutes) runs the same rig and sweep with casing modes to 3 x the highest excited frequency
(16.8 kHz, 240 modes) and rotor modes to 40 kHz.  Both record whole revolutions (4), so the
mesh-order lines are exact DFT lines of periodic records, independent of the record length.

Measured with the defaults (94 casing modes to 8.4 kHz, rotor 12 kHz, ETDRK4): worst line 5.3 %
(acc_side, order 2, 4250 rpm; RK4: 6.5 %); the former defaults (margin 1.25 = 72 modes to 7 kHz,
rotor 8 kHz) failed at 21 % (acc_top, order 2, 5000 rpm).  docs/sim.md "Basis convergence" has the table.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from emacorr.sim.config import build_rig, load_rig
from emacorr.sim.model import assemble, reduce
from emacorr.sim.sweep import sweep

REF = Path(__file__).resolve().parents[1] / "data" / "sim_reference" / "nasa_converged.json"


@pytest.mark.slow
def test_default_basis_mesh_lines_within_10_percent_of_the_converged_reference():
    """Orders 1 and 2, all sensors, the default sweep: |a - a_ref| <= 10 % of a_ref for every line
    that reaches 1 % (-40 dB) of the largest line of its sensor and order over the sweep (lines
    below that are anti-resonance residue: a relative error says nothing about them; they are
    checked against 10 % of that 1 % floor instead)."""
    if not REF.is_file():
        pytest.skip(f"{REF.name} not made yet: run tests/data/sim_reference/make_reference.py (about 3 minutes)")
    ref = json.loads(REF.read_text())
    spec = load_rig()
    cfg = build_rig(spec)
    msys = reduce(assemble(cfg), spec.rotor_mode_cutoff_hz)
    res = sweep(msys, np.asarray(ref["speeds_rpm"]), replace(spec.run, record_revolutions=4), workers=2)
    worst = {}
    for i, s in enumerate(res.sensor_names):
        for k in (1, 2):
            a = res.mesh_amplitude(k)[:, i]
            r = np.asarray(ref["order_amplitude"][s][str(k)])
            floor = 0.01 * r.max()
            err = np.abs(a - r) / np.maximum(r, floor)
            worst[s, k] = (float(err.max()), float(ref["speeds_rpm"][int(np.argmax(err))]))
    assert all(e <= 0.10 for e, _ in worst.values()), worst
