"""Known answer on the model itself: the "test" is the housing with four parameters changed by
5-20 %, sampled at the 116 test nodes of the virtual test (measurements/make_virtual_test.py:
pick_test_nodes / modes_at_test, node coordinates rounded to 0.5 mm, local sensor frames) with 1 %
Gaussian noise on the shapes (relative to each shape's RMS).  Updating from the nominal start
must return the changed parameters within 0.5 % (issue #12).  Frequencies carry no noise: the
point is that the estimator and its Jacobian find the minimum, not the noise's effect (that is
the posterior std, checked to cover the error).

Coarse 25 mm mesh for speed: the same mesh for "test" and model, so there is no discretisation gap.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from emacorr.fe import build_housing, load_config, solve_band
from emacorr.update import apply, make_parameter, update

from ._virtual import virtual_test_module

H = 0.025
KEYS = ("thickness.top_m", "thickness.side_m", "thickness.end_m", "material.density_kg_m3")
FACTORS = np.array([0.90, 1.12, 1.06, 0.95])  # -10 %, +12 %, +6 %, -5 %


@pytest.fixture(scope="module")
def case():
    mvt = virtual_test_module()
    cfg = load_config(element_size_m=H)
    params = [make_parameter(cfg, k) for k in KEYS]
    truth = np.array([p.start for p in params]) * FACTORS
    true_cfg = apply(cfg, params, truth)
    model = build_housing(true_cfg)
    modes = solve_band(model, 0.0, 2600.0)
    ids, _, geom = mvt.pick_test_nodes(model, true_cfg)
    test = mvt.modes_at_test(modes, ids, geom)
    rng = np.random.default_rng(20260706)
    sh = np.asarray(test.shapes)
    sh = sh + 0.01 * np.sqrt(np.mean(sh**2, axis=0))[None, :] * rng.standard_normal(sh.shape)
    test = replace(test, shapes=sh)
    res = update(cfg, params, test, test_geometry=geom)
    return params, truth, res


def test_parameters_come_back_within_half_a_percent(case):
    _params, truth, res = case
    assert res.converged
    err = res.values / truth - 1.0
    assert np.max(np.abs(err)) < 0.005, dict(zip(KEYS, err))
    # and the start was really off: 5-20 %
    assert np.all(np.abs(res.start / truth - 1.0) >= 0.045)


def test_frequencies_match_after_and_macs_do_not_drop(case):
    _, _, res = case
    assert len(res.after) == len(res.before) >= 12
    assert np.max(np.abs(res.before.freq_error)) > 0.04
    assert np.max(np.abs(res.after.freq_error)) < 1e-3
    assert np.min(res.after.mac) >= np.min(res.before.mac)


def test_report_is_consistent(case):
    _, _truth, res = case
    n = len(KEYS)
    assert res.correlation.shape == (n, n)
    assert np.allclose(np.diag(res.correlation), 1.0)
    assert np.all(res.std > 0) and np.all(res.std < 0.02 * np.abs(res.values))
    assert len(res.singular_values) == n and np.all(np.diff(res.singular_values) <= 0)
    objectives = [h["objective"] for h in res.history]
    assert all(b <= a for a, b in itertools.pairwise(objectives))
    assert res.fe_solves >= res.iterations + 1
    d = res.to_dict()
    assert [x["key"] for x in d["parameters"]] == list(KEYS)
    assert set(d["pairs_after"][0]) == {"test_mode", "fe_mode", "test_hz", "fe_hz", "diff_pct", "mac"}


def test_frequencies_only_on_the_fe_dofs_themselves():
    """--no-mac path and the label mapping (no geometry): the 'test' is the changed model's own modes on
    all its DOFs; top -8 %, side +7 %, frequencies only, back within 0.5 %."""
    from emacorr.update import ResponseWeights

    cfg = load_config(element_size_m=0.04)
    params = [make_parameter(cfg, "thickness.top_m"), make_parameter(cfg, "thickness.side_m")]
    truth = np.array([p.start for p in params]) * np.array([0.92, 1.07])
    test = solve_band(build_housing(apply(cfg, params, truth)), 0.0, 2200.0)
    res = update(cfg, params, test, weights=ResponseWeights(use_mac=False))
    assert res.converged
    assert np.max(np.abs(res.values / truth - 1.0)) < 0.005


def test_comac_weighting_discounts_bad_sensors():
    """CoMAC-weighted shape rows: 12 of the test's 183 DOFs read noise (broken sensors: random values
    of the shapes' RMS size).  Their CoMAC over the starting pairs is low, so the weighted MAC of
    the residual discounts them; the parameters still come back within 0.5 %.  (CoMAC sums
    |a_i b_i|, so a sign error -- a sensor mounted the other way round -- is NOT seen by it.)"""
    from emacorr.modes import ModeSet
    from emacorr.update import ResponseWeights

    cfg = load_config(element_size_m=0.04)
    params = [make_parameter(cfg, "thickness.top_m"), make_parameter(cfg, "thickness.end_m")]
    truth = np.array([p.start for p in params]) * np.array([0.93, 1.08])
    own = solve_band(build_housing(apply(cfg, params, truth)), 0.0, 2200.0)
    rows = np.flatnonzero(np.isin(np.asarray(own.dofs.direction), (1, 2, 3)))[::7]  # a sparse "sensor" set
    sh = np.asarray(own.shapes)[rows].copy()
    bad = np.random.default_rng(5).choice(len(rows), 12, replace=False)
    sh[bad] = np.random.default_rng(6).standard_normal((12, sh.shape[1])) * np.sqrt(np.mean(sh**2, axis=0))
    test = ModeSet(own.frequency_hz, own.damping_ratio, sh, own.dofs[rows], scaling="arbitrary")
    res = update(cfg, params, test, weights=ResponseWeights(comac_weighted=True))
    assert res.converged
    assert np.max(np.abs(res.values / truth - 1.0)) < 0.005
    w = res.dof_weights
    assert np.median(w[bad]) < 0.5 * np.median(np.delete(w, bad))
    plain = res.after.correlation.pairing.mac[np.isin(res.after.correlation.pairing.test_index, res.after.test_index)]
    assert np.all(res.after.mac >= plain - 1e-12)  # the weighted MAC sees less of the broken sensors
