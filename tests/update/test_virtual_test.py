"""The bundled virtual test: updating the nominal housing against the as-built modes (issue #12).

Oracle: the documented as-built housing (measurements/README.md, make_virtual_test.py): top plate
6.10 mm (nominal 6.35), side walls 9.70 mm (nominal 9.50), a 0.15 kg oil-filler cap at
(0.06, -0.08, 0.22) m and a 0.02 kg accelerometer at (-0.05, 0.07, 0.22) m, on an 11 mm mesh
(nominal 12.5 mm).  The "test" is the as-built model's own modes at the 116 test nodes
(``housing_asbuilt_modes.uff``, the known truth), so what remains after updating is what the
three parameters cannot represent: the 12.5 mm mesh is stiffer than the 11 mm one, the second
(0.02 kg) mass sits elsewhere, and the cap's position snaps to the nearest node of another mesh.

Parameters: top and side thickness and one lumped mass at the cap's position (start 0 kg).
Without the mass, the thicknesses alone cannot bring the frequencies within 1 % (the top plate
then absorbs the mass and ends 6 % thin): see docs/update.md and benchmarks/results/update.md.
Runs on the default 12.5 mm mesh (the discretisation gap is part of what is shown), so it is slow.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import emacorr.io
from emacorr.fe import LumpedMass, load_config
from emacorr.update import make_parameter, update

TRUTH = Path(__file__).resolve().parents[2] / "measurements" / "data" / "housing_asbuilt_modes.uff"
AS_BUILT_TOP_M, AS_BUILT_SIDE_M = 0.00610, 0.00970


@pytest.fixture(scope="module")
def result():
    c = emacorr.io.read(TRUTH)
    cfg = load_config().with_(masses=(LumpedMass("oil_filler_cap", (0.06, -0.08, 0.22), 0.0),))
    params = [make_parameter(cfg, "thickness.top_m"), make_parameter(cfg, "thickness.side_m"),
              make_parameter(cfg, "masses.oil_filler_cap.mass_kg", 0.0, 0.5)]
    return update(cfg, params, c.modes, test_geometry=c.geometry)


@pytest.mark.slow
def test_every_pair_within_one_percent_from_up_to_fourteen(result):
    res = result
    assert res.converged
    assert len(res.after) == len(res.before) >= 20
    assert np.max(np.abs(res.before.freq_error)) > 0.065  # 14 % before (6.5 % on the first ten)
    assert np.max(np.abs(res.after.freq_error)) < 0.01
    assert np.array_equal(res.before.test_index, res.after.test_index)


@pytest.mark.slow
def test_mac_not_lower(result):
    res = result
    # same test modes in the same order (asserted above); MAC per pair not lower
    assert np.all(res.after.mac >= res.before.mac - 1e-3)
    assert np.mean(res.after.mac) > np.mean(res.before.mac)


@pytest.mark.slow
def test_thicknesses_within_three_percent_of_as_built(result):
    top, side, mass = result.values
    assert abs(top / AS_BUILT_TOP_M - 1) < 0.03
    assert abs(side / AS_BUILT_SIDE_M - 1) < 0.03
    # one lumped mass stands for both fittings (0.15 + 0.02 kg)
    assert 0.12 < mass < 0.20
