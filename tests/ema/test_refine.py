"""Pole refinement (emacorr.ema.refine) against systems with known poles.

Oracles: the exact complex modes of synthetic M, C, K systems (state-space eigenproblem of
emacorr.ema.synthetic.mck_modes) while their FRFs come from a direct solve of the dynamic
stiffness; nothing of the refinement (variable projection over the LSFD basis) is shared with
either.
"""

from __future__ import annotations

import numpy as np
import pytest

from emacorr.ema.refine import refine_poles
from emacorr.ema.synthetic import add_complex_noise, mck_frf, mck_modes, mck_system
from emacorr.errors import ParameterError


def _system(n_ref=1, responses=None, seed=11):
    """6 modes in 100..600 Hz, about 1.5 % damping (non-proportional dashpots), FRFs 0..800 Hz at 0.5 Hz."""
    system = mck_system([110, 190, 260, 330, 450, 560], n_dof=24, damping_ratio=0.015, dashpots=2,
                        dashpot_ratio=0.005, seed=seed)
    truth = mck_modes(system).band(0.0, 800.0)
    ref = np.argsort(np.abs(np.asarray(truth.shapes)).min(axis=1))[-n_ref:]
    f = np.arange(0.0, 800.25, 0.5)
    frf = mck_frf(system, f, np.sort(ref), response_index=responses, kind="accelerance")
    return frf, truth


def _perturbed(truth, df=0.004, dz=1.4):
    """The true poles moved by +0.4 % in frequency and damping times 1.4 (a poor start)."""
    wn = 2 * np.pi * truth.frequency_hz * (1 + df)
    z = truth.damping_ratio * dz
    return -z * wn + 1j * wn * np.sqrt(1 - z**2)


def test_noise_free_poles_are_recovered_from_a_poor_start():
    """Exact FRFs (all 24 responses, 1 reference): from poles 0.4 % off in frequency and 40 % off in
    damping, the refined poles are the system's own to 5e-6 (frequency) and 1e-3 (damping) relative
    (the windows stop once they fit to 0.01 % RMS, EXACT_COST); from the exact poles nothing moves."""
    frf, truth = _system()
    r = refine_poles(frf, _perturbed(truth), f_lo_hz=20.0, f_hi_hz=780.0)
    assert r.refined.all(), r.note
    f = np.abs(r.poles) / (2 * np.pi)
    z = -r.poles.real / np.abs(r.poles)
    np.testing.assert_allclose(f, truth.frequency_hz, rtol=5e-6)
    np.testing.assert_allclose(z, truth.damping_ratio, rtol=1e-3)
    assert r.cost < 1e-6 * r.cost0
    exact = refine_poles(frf, truth.poles, f_lo_hz=20.0, f_hi_hz=780.0)
    np.testing.assert_array_equal(exact.poles, np.asarray(truth.poles))
    assert exact.note == "" and exact.n_evaluations == 0


def test_single_frf_the_result_does_not_depend_on_the_start():
    """One FRF with 2 % complex noise: starts 0.4 % above and 0.3 % below the truth reach the same
    poles (within 1e-5), and those are nearer the truth than either start."""
    frf, truth = _system(responses=[5])
    frf = add_complex_noise(frf, 0.02, seed=4)
    a = refine_poles(frf, _perturbed(truth, 0.004, 1.4), f_lo_hz=20.0, f_hi_hz=780.0)
    b = refine_poles(frf, _perturbed(truth, -0.003, 0.7), f_lo_hz=20.0, f_hi_hz=780.0)
    assert a.refined.all() and b.refined.all(), (a.note, b.note)
    np.testing.assert_allclose(np.abs(a.poles), np.abs(b.poles), rtol=1e-5)
    err = np.abs(np.abs(a.poles) / (2 * np.pi) / truth.frequency_hz - 1)
    assert np.all(err < 0.003), err


def test_a_spurious_pole_stays_within_its_bounds():
    """A pole where no mode is (between the 3rd and 4th modes, 2 % damped) ends within one
    half-power bandwidth of where it started (the bound), and the true poles are still found
    (exact FRFs: 1e-3)."""
    frf, truth = _system()
    f_x = 0.5 * (truth.frequency_hz[2] + truth.frequency_hz[3])
    wn = 2 * np.pi * f_x
    extra = -0.02 * wn + 1j * wn * np.sqrt(1 - 0.02**2)
    r = refine_poles(frf, np.append(_perturbed(truth, 0.002, 1.2), extra), f_lo_hz=20.0, f_hi_hz=780.0)
    assert abs(np.abs(r.poles[-1]) / wn - 1) <= 2 * 0.02 + 1e-9
    np.testing.assert_allclose(np.abs(r.poles[:-1]) / (2 * np.pi), truth.frequency_hz, rtol=1e-3)


@pytest.mark.parametrize("poles, msg", [([], "at least one pole"), ([1 + 10j], "negative real parts"),
                                        ([np.nan + 1j], "negative real parts")])
def test_bad_poles_are_refused(poles, msg):
    frf, _ = _system()
    with pytest.raises(ParameterError, match=msg):
        refine_poles(frf, poles)
