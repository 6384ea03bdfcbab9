"""What an estimate means, said by the update (outside review 2026-12-22): E and density together
(frequencies fix only E / rho: f ~ sqrt(E / rho)) and one parameter that cannot explain the test."""

from __future__ import annotations

import warnings

import numpy as np

from emacorr.errors import EmacorrWarning
from emacorr.fe import build_housing, load_config, solve_band
from emacorr.modes import ModeSet
from emacorr.update import make_parameter, update

H = 0.04  # coarse mesh: the statements are about the estimator, not the housing


def _messages(fn):
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        res = fn()
    return res, [str(w.message) for w in rec if issubclass(w.category, EmacorrWarning)]


def test_e_and_density_together_are_said_to_be_correlated():
    cfg = load_config(element_size_m=H)  # bearing masses on: the scaling is not exact, the sv test may not fire
    ref = solve_band(build_housing(cfg), 0.0, 2000.0)
    test = ModeSet(np.asarray(ref.frequency_hz) * 1.03, ref.damping_ratio, ref.shapes, ref.dofs, scaling="arbitrary")
    params = [make_parameter(cfg, "material.youngs_modulus_pa"), make_parameter(cfg, "material.density_kg_m3")]
    res, msgs = _messages(lambda: update(cfg, params, test, max_iterations=6))
    assert abs(res.correlation[0, 1]) > 0.95
    assert any("are correlated" in m and "E / density" in m and "material.youngs_modulus_pa" in m for m in msgs), msgs


def test_one_parameter_that_cannot_explain_the_test_is_said_to_misfit():
    cfg = load_config(element_size_m=H)
    ref = solve_band(build_housing(cfg), 0.0, 2000.0)
    # frequencies scattered by +-4 % at random: no single thickness explains that (seeded)
    scatter = 1.0 + 0.04 * np.random.default_rng(7).uniform(-1, 1, len(ref))
    test = ModeSet(np.asarray(ref.frequency_hz) * scatter, ref.damping_ratio, ref.shapes, ref.dofs, scaling="arbitrary")
    _res, msgs = _messages(lambda: update(cfg, [make_parameter(cfg, "thickness.top_m")], test, max_iterations=6))
    assert any("still misfits the test" in m and "standard deviations are too small" in m for m in msgs), msgs


def test_a_self_consistent_update_gives_neither_warning():
    cfg = load_config(element_size_m=H)
    truth = cfg.with_(t_top_m=cfg.t_top_m * 1.08)
    test = solve_band(build_housing(truth), 0.0, 2000.0)
    res, msgs = _messages(lambda: update(cfg, [make_parameter(cfg, "thickness.top_m")], test, max_iterations=8))
    assert abs(res.values[0] / truth.t_top_m - 1) < 5e-3
    assert not [m for m in msgs if "misfits" in m or "are correlated" in m], msgs
