"""Casing-mode dominance and truncation error (issue #13 item 2, emacorr.sim.dominance).

Small two-shaft rig with the tooth-contact mesh (friction 0.05) in a synthetic 5-mode casing: the
predicted mesh-order lines of a casing subset (linear coupled model under the reference's mesh
excitation) are checked against an independent oracle, the nonlinear transient sweep of the rig
with that subset as its casing.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from simrigs import two_shaft

from emacorr.errors import ParameterError
from emacorr.sim.dominance import config_contributions, dominance, explain, set_report, smallest_set
from emacorr.sim.model import assemble, reduce
from emacorr.sim.orders import order_amplitudes
from emacorr.sim.simulate import RunOptions
from emacorr.sim.sweep import sweep

SPEEDS = np.array([1400.0, 2000.0, 2700.0])
OPTS = RunOptions(record_revolutions=1, max_runin_revolutions=12)


@pytest.fixture(scope="module")
def rig():
    cfg = two_shaft(mesh="tooth", friction=0.05, casing_freqs=(700.0, 1300.0, 1900.0, 2600.0, 3500.0), imbalance=0,
                    bow=0, n_nodes=5)
    return cfg, config_contributions(cfg, SPEEDS, OPTS, workers=1, rotor_mode_cutoff_hz=None)


def test_reference_splits_exactly_into_modal_contributions(rig):
    """The recorded sensor phasors equal the sum of phi_sr x (recorded modal acceleration) -- two
    separate records of the same sweep -- and the mesh excitation E = Z U has no casing rows (no
    external force acts on the casing) but what the reduced model differs by from the physical one
    (1e-4 of its rotor rows here)."""
    _, c = rig
    assert not c.residual
    np.testing.assert_allclose(c.contributions().sum(axis=-1), c.total, atol=1e-9 * np.abs(c.total).max())
    assert c.linear.casing_residue < 1e-3
    # the full set reproduces the reference (E = Z U carries its casing residue along)
    np.testing.assert_allclose(c.predict_phasor(np.ones(c.n_modes, bool)), c.total, rtol=1e-8,
                               atol=1e-10 * np.abs(c.total).max())


def test_predicted_subset_lines_match_the_transient_sweep_of_that_subset(rig):
    """Casing modes 1 and 3 only: predicted 0-pk lines (orders 1, 2, all sensors and speeds) within
    2 % of the transient run with that 2-mode casing (measured 0.6 %), and the truncation errors in
    dB within 0.2 dB; with the bearing forces held fixed instead (the ranking estimate) the lines are
    off by up to a factor 2 here -- the casing's feedback on the rotor matters."""
    cfg, c = rig
    keep = np.array([0, 2])
    res = sweep(reduce(assemble(replace(cfg, casing=cfg.casing.select(keep))), None), SPEEDS, OPTS, workers=1)
    sim = order_amplitudes(res, (1, 2))
    pred = c.predict(keep)
    np.testing.assert_allclose(pred.amplitude_m_s2, sim.amplitude_m_s2, rtol=0.02)
    a = np.array(set_report(c, keep, "p").error_db)
    b = np.array(set_report(c, keep, "s", amplitudes=sim).error_db)
    np.testing.assert_allclose(a, b, atol=0.2)
    assert a.max() > 6.0  # the subset is far from the reference: the comparison means something
    fixed = np.abs(c.forces_phasor(keep))
    assert np.max(np.abs(fixed / sim.amplitude_m_s2 - 1)) > 0.2


def test_smallest_set_meets_the_bound_and_no_kept_mode_can_go(rig):
    """The chosen set's predicted error is within X dB; dropping any kept mode breaks X (backward
    elimination); every reference mode gets a reason; the empty set and a bad X are handled."""
    _, c = rig
    x = 3.0
    idx, hist = smallest_set(c, x)
    assert 0 < len(idx) < c.n_modes
    rep = set_report(c, idx, "chosen")
    assert rep.max_error_db <= x and hist[-1] <= x
    for r in idx:
        assert set_report(c, np.setdiff1d(idx, [r]), "less").max_error_db > x
    dom = dominance(c)
    why = explain(c, idx, dom=dom)
    assert sorted(why) == list(range(c.n_modes))
    assert all(why[r].startswith("kept") for r in idx)
    assert all(why[r].startswith("left out") for r in set(range(c.n_modes)) - set(idx.tolist()))
    assert set_report(c, np.arange(c.n_modes), "all").max_error_db < 0.01
    with pytest.raises(ParameterError, match="max_error_db"):
        smallest_set(c, 0.0)
    with pytest.raises(ParameterError, match="not modes of the reference"):
        c.index_of([9])
