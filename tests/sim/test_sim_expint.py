"""The exponential integrator (emacorr.sim.expint, ETDRK4) against references it does not share.

* phi-functions: their defining series at 0 and the closed forms ``(e^z - 1)/z`` etc.;
* the scheme: exact for a linear oscillator under constant load (Cox & Matthews 2002: ETD
  schemes integrate the linear part exactly), checked against the closed-form step response;
* the whole integrator: classical RK4 (emacorr.sim.integrate) at a quarter of its own stable step,
  on a tooth-mesh model with friction, contact and residual flexibility;
* the stability plan: its step is stable by the amplification matrix, a coarser one is refused.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from simrigs import two_shaft

from emacorr.errors import ParameterError
from emacorr.sim.expint import _modal_parts, amplification_radius, etdrk4_coefficients, phi_functions, plan_exponential
from emacorr.sim.model import assemble, reduce
from emacorr.sim.simulate import RunOptions, run_batch


def test_phi_functions_match_their_series_and_closed_forms():
    p1, p2, p3 = phi_functions(np.array([0.0]))
    assert (p1[0], p2[0], p3[0]) == pytest.approx((1.0, 0.5, 1.0 / 6.0), rel=1e-15)
    # on both sides of the series radius, against the closed forms in extended precision
    for z in (0.999 + 0.0j, 1.001 + 0.0j, -0.3 + 0.94j, -0.31 + 0.96j, -4.0 + 50.0j, -1e-6 + 0.0j):
        zl = np.clongdouble(z)
        ez = np.exp(zl)
        ref = ((ez - 1) / zl, (ez - 1 - zl) / zl**2, (ez - 1 - zl - zl**2 / 2) / zl**3) if abs(z) > 0.1 else (
            sum(zl**j / math.factorial(j + 1) for j in range(12)),
            sum(zl**j / math.factorial(j + 2) for j in range(12)),
            sum(zl**j / math.factorial(j + 3) for j in range(12)))
        got = phi_functions(np.array([z]))
        for g, r in zip(got, ref):
            assert abs(g[0] - complex(r)) <= 1e-12 * abs(complex(r)), (z, g[0], r)


def test_etdrk4_step_is_exact_for_a_damped_oscillator_under_constant_load():
    """x'' + 2 zeta w x' + w^2 x = f from rest: x(t) = f/w^2 (1 - e^{-zeta w t}(cos wd t + zeta w / wd sin wd t)).
    With a constant remainder N = f every ETDRK4 stage is exact, whatever the step (100 steps of
    omega h = 0.9, far beyond what accuracy would need)."""
    w, zeta, f = 2 * np.pi * 50.0, 0.02, 3.0
    lam, Vw, Vinv = _modal_parts(np.array([[w * w]]), np.array([[2 * zeta * w]]))
    assert len(lam) == 1 and lam[0].imag > 0            # one of the conjugate pair kept
    h = 0.9 / w
    E, E2, Q, f1, f2, f3 = etdrk4_coefficients(lam, h)
    Nz = Vinv[:, 1] * f                                  # the load acts on the velocity row
    z = np.zeros(1, complex)
    for _ in range(100):
        a = E2 * z + Q * Nz
        E2 * z + Q * Nz
        E2 * a + Q * (2 * Nz - Nz)
        z = E * z + f1 * Nz + 2 * f2 * (Nz + Nz) + f3 * Nz
    t = 100 * h
    wd = w * math.sqrt(1 - zeta**2)
    x = f / w**2 * (1 - math.exp(-zeta * w * t) * (math.cos(wd * t) + zeta * w / wd * math.sin(wd * t)))
    v = f / w**2 * math.exp(-zeta * w * t) * (w**2 / wd) * math.sin(wd * t)
    y = (Vw @ z).real
    assert y[0] == pytest.approx(x, rel=1e-12)
    assert y[1] == pytest.approx(v, rel=1e-10)


def test_modal_parts_halving_reconstructs_the_state():
    rng = np.random.default_rng(5)
    K = np.diag(rng.uniform(1e4, 1e8, 6))
    C = 0.01 * np.sqrt(K) + 1e-3 * rng.standard_normal((6, 6))
    lam, Vw, Vinv = _modal_parts(K, C)
    lam_f, _V, _ = _modal_parts(K, C, halve=False)
    assert len(lam) == 6 and len(lam_f) == 12
    y = rng.standard_normal(12)
    np.testing.assert_allclose((Vw @ (Vinv @ y)).real, y, atol=1e-9 * np.abs(y).max())


@pytest.fixture(scope="module")
def tooth_model():
    return reduce(assemble(two_shaft(mesh="tooth", n_nodes=5, friction=0.05)), 8000.0)


def test_etdrk4_agrees_with_converged_rk4_on_a_tooth_mesh_model(tooth_model):
    """Oracle: classical RK4 at stability safety 0.2 (its step a fifth of the plan's limit, about
    4x finer than ETDRK4's), the same model, mesh law and records.  ETDRK4 at its own plan: the
    1x and mesh-order lines 1-3 of the sensor accelerations, the mesh force and the compression
    within 1 % of the largest line of their record."""
    speeds = [1200.0, 4700.0]
    base = dict(record_revolutions=1, max_runin_revolutions=12, min_runin_revolutions=8)
    e = run_batch(tooth_model, speeds, RunOptions(integrator="etdrk4", **base))
    r = run_batch(tooth_model, speeds, RunOptions(integrator="rk4", stability_safety=0.2, **base))
    assert r.steps_per_rev > 3 * e.steps_per_rev
    bins = [1, 28, 56, 84]   # shaft order 1 and mesh orders 1-3 of the 28-tooth pair, one revolution
    for name, x, y in (("acc", e.sensor_acc_m_s2, r.sensor_acc_m_s2), ("W", e.mesh_force_n, r.mesh_force_n),
                       ("delta", e.mesh_delta_m, r.mesh_delta_m)):
        X = np.fft.rfft(x, axis=-1)[..., bins] / x.shape[-1]
        Y = np.fft.rfft(y, axis=-1)[..., bins] / y.shape[-1]
        err = np.max(np.abs(X - Y), axis=-1) / np.max(np.abs(Y), axis=-1)
        assert np.all(err < 0.01), (name, err)


def test_plan_is_stable_and_a_coarse_or_unstable_step_refused(tooth_model):
    p = plan_exponential(tooth_model, [300.0], min_steps_per_mesh_cycle=4)
    assert amplification_radius(tooth_model, 300.0, p.steps_per_rev) <= 1 + 1e-9
    # a user step longer than the highest retained mode's period: refused with the count needed
    # (the exact linear part would integrate it stably, and silently wrong: the outside review
    # found 160x too large mesh lines at 200 steps per revolution on the default rig)
    with pytest.raises(ParameterError, match=r"steps_per_rev: 200 steps per revolution is too coarse for ETDRK4 at "
                                             r"300 rpm.*expected >= \d+"):
        plan_exponential(tooth_model, [300.0], steps_per_rev=200)
    with pytest.raises(ParameterError, match=r"steps_per_rev: expected an integer >= 1, found 1120\.5"):
        RunOptions(steps_per_rev=1120.5)


def test_default_rig_plan_and_an_unstable_user_step(nasa_model):
    """The default rig at 500 rpm: ETDRK4's plan (2016 steps per revolution, where RK4 needs 3528) is
    stable by the amplification matrix; 1680, above the coarseness floor, amplifies by ~1.02 per step
    at contact loss and is refused."""
    p = plan_exponential(nasa_model, [500.0, 750.0])
    assert p.steps_per_rev < 2400
    assert amplification_radius(nasa_model, 500.0, p.steps_per_rev) <= 1 + 1e-9
    assert amplification_radius(nasa_model, 500.0, 1680) > 1 + 1e-6
    with pytest.raises(ParameterError, match=r"steps_per_rev: 1680 steps per revolution makes the ETDRK4 step "
                                             r"unstable at 500 rpm.*expected >= \d+"):
        plan_exponential(nasa_model, [500.0], steps_per_rev=1680)


@pytest.fixture(scope="module")
def nasa_model():
    from emacorr.sim.config import build_rig, load_rig

    spec = load_rig()
    return reduce(assemble(build_rig(spec)), spec.rotor_mode_cutoff_hz)


def test_integrator_option_checked_and_etdrk4_needs_residual_flexibility():
    with pytest.raises(ParameterError, match="integrator: expected one of"):
        RunOptions(integrator="rk45")
    plain = reduce(assemble(two_shaft(mesh="tooth", n_nodes=5)), 8000.0, rotor_residual=False)
    with pytest.raises(ParameterError, match="integrator: 'etdrk4' needs residual flexibility"):
        run_batch(plain, [1000.0], RunOptions(integrator="etdrk4", record_revolutions=1))
    # 'auto' falls back to RK4 there
    r = run_batch(plain, [1000.0], RunOptions(record_revolutions=1, max_runin_revolutions=2))
    assert np.all(np.isfinite(r.sensor_acc_m_s2))
