"""Transient solution: linear limit, modal truncation, step stability, the batched contact law."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from simrigs import ramp_at_constant_speed, two_shaft

from emacorr.errors import ParameterError
from emacorr.sim.harmonic import harmonic_solution, static_solution
from emacorr.sim.integrate import Integrator, _mesh_table, _tab_forces, plan_steps, rk4_stability_factor
from emacorr.sim.model import assemble, reduce
from emacorr.sim.simulate import RunOptions, run_batch


def _harmonic_records(sysx, rpm, t):
    orb = np.zeros((4, len(t)))
    acc = np.zeros((len(sysx.sensor_names), len(t)))
    for w, U in harmonic_solution(sysx, rpm):
        e = np.exp(1j * w * t)
        orb += np.real(np.outer(sysx.meshes[0].orbit_rows @ U, e))
        acc += np.real(np.outer(sysx.sensor_rows @ U, -w * w * e))
    return orb, acc


@pytest.mark.parametrize("cutoff,n_nodes", [(8000.0, 7), (None, 5)])
def test_linear_limit_equals_harmonic_solution(cutoff, n_nodes):
    """Oracle: the frequency-domain harmonic solution of the same linear model (constant mesh
    stiffness, no friction): u = u_s + Re[Z(w)^-1 (P_c - j P_s) e^{jwt}] for imbalance and bow
    at 1x.  The transient run starts at rest in the static deflection, runs in until periodic
    and must then match within 1 % (orbit at the driver gear and casing accelerations).  With
    all modes kept the reference is the PHYSICAL model's harmonic solution; with the 8 kHz basis
    (plain truncation, ``rotor_residual=False``) the truncated model's own."""
    cfg = two_shaft(n_nodes=n_nodes)
    ps = assemble(cfg)
    ms = reduce(ps, cutoff, rotor_residual=False)
    rpm = 2400.0
    # the truncated model runs in from rest (static deflection); the all-mode model, whose
    # local modes make steps expensive, starts at the harmonic state and must stay on it
    # harmonic_split off: the 1x response must come out of the time integration itself
    r = run_batch(ms, [rpm], RunOptions(record_revolutions=1, initial="static" if cutoff else "harmonic",
                                        periodic_tolerance=1e-5, max_runin_revolutions=60,
                                        stability_safety=0.9 if cutoff else 0.3, harmonic_split=False))
    assert r.periodic[0]
    N = r.steps_per_rev
    t = (r.runin_revolutions * N + np.arange(N)) * 60 / rpm / N
    orb, acc = _harmonic_records(ms if cutoff is not None else ps, rpm, t)
    o = r.orbits_m[0, 0] - r.orbits_m[0, 0].mean(axis=1, keepdims=True)
    assert np.abs(o - orb).max() / np.abs(orb).max() < 0.01
    assert np.abs(r.sensor_acc_m_s2[0] - acc).max() / np.abs(acc).max() < 0.01
    # the static mesh force carries the load torque exactly: W = T / r_b2
    rb2 = ms.meshes[0].law.base_radius_driven_m
    assert r.static_mesh_force_n[0] == pytest.approx(71.77 / rb2, rel=1e-9)


def test_modal_solution_with_all_modes_equals_direct_integration():
    """Oracle: direct integration of the PHYSICAL model (rotor FE DOFs + casing modes) with
    scipy solve_ivp (DOP853, rtol 1e-10), the tooth-pair mesh law evaluated by
    emacorr.sim.gear.mesh_forces itself (tip relief, contact, friction mu = 0.05).  With all
    rotor modes kept, the batched modal RK4 must agree within 1 % of the peak dynamic response."""
    from emacorr.sim.gear import mesh_forces

    cfg = two_shaft(mesh="tooth", n_nodes=5, friction=0.05, casing_freqs=(900.0, 2100.0))
    ps = assemble(cfg)
    ms = reduce(ps, None)
    rpm = 3000.0
    om = 2 * np.pi * rpm / 60
    # with ALL modes kept the local (axial, shear) modes reach ~10^6 rad/s and are part of the
    # mesh compliance; RK4 is only *stable* at omega dt = 2.5, *accurate* for those modes at
    # omega dt <= 0.5 (safety 0.18 of the 2.78 limit)
    plan = plan_steps(ms, [rpm], safety=0.18)
    N = plan.steps_per_rev
    n_steps = N // 8  # an eighth of a revolution: 3.5 mesh cycles
    it = Integrator(ms, [rpm], plan)
    it.set_state(np.zeros(ms.n), np.zeros(ms.n))
    _, _, dl, _W = it.run(n_steps)
    t = np.arange(n_steps) * plan.dt_s[0]

    m = ps.meshes[0]
    table = m.law.table
    Minv = np.linalg.inv(ps.M)
    Ceff = ps.C + om * ps.G
    n = ps.n
    ratio = ps.harmonic_ratio

    def rhs(tt, y):
        u, v = y[:n], y[n:]
        phi = om * tt
        f = ps.f_static.copy()
        for k, r in enumerate(ratio):
            c, s = np.cos(r * phi), np.sin(r * phi)
            f += c * (om**2 * ps.P_imb_c[k] + ps.P_bow_c[k]) + s * (om**2 * ps.P_imb_s[k] + ps.P_bow_s[k])
        sm = np.array([(m.order * phi / (2 * np.pi)) % 1.0])
        mf = mesh_forces(table, sm, np.array([m.h @ u]), np.array([m.h @ v]),
                         damping_n_s_per_m=m.law.damping_n_s_per_m)
        f -= m.h * mf.normal_n[0]
        f += m.p_friction * mf.friction_n[0] + m.g_driver * mf.friction_moment_driver_nm[0] \
            + m.g_driven * mf.friction_moment_driven_nm[0]
        a = Minv @ (f - ps.K @ u - Ceff @ v)
        return np.concatenate([v, a])

    u0 = static_solution(ps)
    sol = solve_ivp(rhs, (0, t[-1]), np.concatenate([u0, np.zeros(n)]), method="DOP853", t_eval=t,
                    rtol=1e-10, atol=1e-16, max_step=plan.dt_s[0] * 4)
    assert sol.success
    d_ref = m.h @ sol.y[:n]
    d_mod = dl[:, 0, 0]
    dyn = d_ref - d_ref[0]
    assert np.abs(dyn).max() > 1e-7  # there is a real dynamic response (mesh excitation)
    err = np.abs(d_mod - d_ref).max() / np.abs(dyn).max()
    print("modal vs direct: max error", err)
    assert err < 0.01


def test_batched_contact_law_equals_gear_mesh_forces():
    """Oracle: emacorr.sim.gear.mesh_forces (the gear engineer's contact law) at the same mesh
    positions: the integrator's tabulated law must give the same normal force, friction force
    and friction moments (relief, contact loss, damping only in contact)."""
    from emacorr.sim.gear import mesh_forces

    cfg = two_shaft(mesh="tooth", n_nodes=5, friction=0.07)
    ms = reduce(assemble(cfg), 8000.0)
    m = ms.meshes[0]
    s = np.linspace(0, 1, 97, endpoint=False)
    tab = _mesh_table(m, s)
    rng = np.random.default_rng(1)
    for h in range(0, 97, 7):
        d = rng.uniform(-5e-6, 4e-5, 16)
        dd = rng.uniform(-1e-3, 1e-3, 16)
        W, G4 = _tab_forces(tab, h, d, dd)
        ref = mesh_forces(m.law.table, np.full(16, s[h]), d, dd, damping_n_s_per_m=m.law.damping_n_s_per_m)
        np.testing.assert_allclose(W, ref.normal_n, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(G4[:, 1], ref.friction_n, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(G4[:, 2], ref.friction_moment_driver_nm, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(G4[:, 3], ref.friction_moment_driven_nm, rtol=1e-12, atol=1e-12)


def test_rk4_stability_limit_and_unstable_step_refused():
    """Oracle: RK4's stability interval on the imaginary axis is |z| <= 2 sqrt(2) = 2.83
    (FACTS.md uses 2.78); a step beyond it is refused naming steps_per_rev."""
    assert rk4_stability_factor(2.78j) <= 1.0
    assert rk4_stability_factor(2.0 * np.sqrt(2.0) * 1j + 1e-9) == pytest.approx(1.0, abs=1e-6)
    assert rk4_stability_factor(2.9j) > 1.0
    ms = reduce(assemble(two_shaft()), 8000.0)
    plan = plan_steps(ms, [1000.0, 3000.0])
    assert plan.max_omega_dt <= 2.78
    with pytest.raises(ParameterError, match="steps_per_rev"):
        plan_steps(ms, [1000.0], steps_per_rev=plan.steps_per_rev // 3)


@pytest.mark.parametrize("bad", [0.0, -100.0, float("nan")])
def test_bad_speed_refused(bad):
    ms = reduce(assemble(two_shaft()), 8000.0)
    with pytest.raises(ParameterError, match="speeds_rpm"):
        plan_steps(ms, [1000.0, bad])


def test_run_up_at_zero_acceleration_equals_constant_speed_path():
    """Oracle: the batched constant-speed integrator (tabulated mesh states) -- an independent code
    path from the run-up integrator (gear.mesh_forces at every stage): with rpm_start = rpm_end the
    two must agree to round-off (the ramp terms alpha G q and the tangential imbalance vanish);
    an unstable step and a zero speed are refused naming the parameter."""
    from emacorr.sim.runup import run_up

    ms = reduce(assemble(two_shaft(mesh="tooth", n_nodes=5, friction=0.05)), 8000.0, rotor_residual=False)
    rpm = 1800.0
    n = 400
    ru, dl, _W = ramp_at_constant_speed(ms, rpm, n)
    m = min(n, ru.mesh_delta_m.shape[1])
    np.testing.assert_allclose(ru.mesh_delta_m[0, :m], dl[:m, 0, 0], rtol=1e-9, atol=1e-15)
    with pytest.raises(ParameterError, match="dt_s"):
        run_up(ms, 1000.0, 2000.0, 0.01, dt_s=10 * ru.dt_s)
    with pytest.raises(ParameterError, match="rpm_start"):
        run_up(ms, 0.0, 2000.0, 0.01)


def test_harmonic_split_keeps_1x_lines_of_the_full_model_in_a_truncated_basis():
    """Oracle: the same rig with ALL rotor modes (no truncation).  A truncated basis (8 kHz) alone
    misrepresents the quasi-static 1x response to the bow (a self-equilibrated load): measured
    ~200x too large at the casing.  With the harmonic split (1x carried by the physical harmonic
    solution, the mesh-law remainder integrated modally) the truncated model's 1x casing lines
    agree with the full model within 2 % and its mesh lines within 10 %."""
    from emacorr.sim.spectra import order_amplitude

    ps = assemble(two_shaft(mesh="tooth", n_nodes=5, friction=0.05))
    rpm = 2400.0
    full = run_batch(reduce(ps, None), [rpm], RunOptions(record_revolutions=1, harmonic_split=False,
                                                         stability_safety=0.3, max_runin_revolutions=10))
    ms = reduce(ps, 8000.0, rotor_residual=False)  # the split's own claim, on the plain truncated basis
    split = run_batch(ms, [rpm], RunOptions(record_revolutions=1, max_runin_revolutions=10))
    plain = run_batch(ms, [rpm], RunOptions(record_revolutions=1, harmonic_split=False, max_runin_revolutions=10))
    a_full = order_amplitude(full.sensor_acc_m_s2[0], 1, 1)
    a_split = order_amplitude(split.sensor_acc_m_s2[0], 1, 1)
    a_plain = order_amplitude(plain.sensor_acc_m_s2[0], 1, 1)
    np.testing.assert_allclose(a_split, a_full, rtol=0.02)
    assert np.all(a_plain > 10 * a_full)  # what the split repairs
    np.testing.assert_allclose(split.mesh_amplitude(1)[0], full.mesh_amplitude(1)[0], rtol=0.10)


def test_rotor_residual_flexibility_brings_the_truncated_1x_response_to_the_full_model():
    """The 8 kHz basis with the rotor modes above it as static coordinates (condense.py) against the
    PHYSICAL model's harmonic solution (split off, so the 1x response comes from the integration):
    the gear orbit within 1 % (plain truncation: 2.3 %) and the casing accelerations within 10 % (plain
    truncation: 36x too large -- the bow's self-equilibrated load leaves only small bearing reactions).
    What remains is the damping and gyroscopic coupling the static coordinates drop (the same harmonic
    solution without C and G differs by 50 %)."""
    cfg = two_shaft(n_nodes=7)
    ps = assemble(cfg)
    rpm = 2400.0
    errs = {}
    for rr in (True, False):
        ms = reduce(ps, 8000.0, rotor_residual=rr)
        r = run_batch(ms, [rpm], RunOptions(record_revolutions=1, initial="static", periodic_tolerance=1e-5,
                                            max_runin_revolutions=60, harmonic_split=False))
        N = r.steps_per_rev
        t = (r.runin_revolutions * N + np.arange(N)) * 60 / rpm / N
        orb, acc = _harmonic_records(ps, rpm, t)
        o = r.orbits_m[0, 0] - r.orbits_m[0, 0].mean(axis=1, keepdims=True)
        errs[rr] = (np.abs(o - orb).max() / np.abs(orb).max(), np.abs(r.sensor_acc_m_s2[0] - acc).max() / np.abs(acc).max())
    assert errs[True][0] < 0.01 and errs[True][1] < 0.10, errs
    assert errs[False][1] > 10 * errs[True][1], errs


def test_residual_static_response_to_the_1x_loads_reaches_the_dynamic_coordinates():
    """Oracle: the all-mode model (no truncation, no static coordinates; safety 0.3), tooth mesh with
    friction, imbalance and 0.05 mm bow, 2400 rpm, harmonic split off (as in a run-up, which has no
    split).  The static coordinates' response to the 1x loads (ResidualMaps.forcing) is in the mesh
    compression and must also reach the dynamic coordinates through the mean mesh stiffness they were
    condensed with (residual_mesh_forces' Ls): driver-gear 1x orbit within 2e-5 (measured 3.2e-6),
    1st mesh harmonic within 2 % (1.3 %: the static coordinates' lost inertia and damping; the same
    with the cross-coupling removed from the bearings), DTE within 25 % (19 %).  Before that term was
    passed (issue #13 item 6): orbit 0.8 %, mesh harmonic 2.5 %, DTE 7x.  The rig's bearings are
    cross-coupled (k_xy, a stiffness that is not symmetric): the former symmetrised condensation gave
    the orbit 2.1e-4 off (and, by a cancellation, the mesh lines 0.4 %).  (With the split on, the
    default, the 1x loads do not enter the integration and nothing changed.)"""
    from emacorr.sim.spectra import order_amplitude

    ps = assemble(two_shaft(mesh="tooth", n_nodes=5, friction=0.05))
    rpm = 2400.0
    full = run_batch(reduce(ps, None), [rpm], RunOptions(record_revolutions=1, harmonic_split=False,
                                                         stability_safety=0.3, max_runin_revolutions=10))
    ms = reduce(ps, 8000.0)
    assert ms.residual is not None and ms.residual.forcing is not None
    res = run_batch(ms, [rpm], RunOptions(record_revolutions=1, harmonic_split=False, max_runin_revolutions=10))
    o_full = order_amplitude(full.orbits_m[:, 0], 1, 1)[0, :2]
    o_res = order_amplitude(res.orbits_m[:, 0], 1, 1)[0, :2]
    np.testing.assert_allclose(o_res, o_full, rtol=2e-5)
    np.testing.assert_allclose(res.mesh_amplitude(1)[0], full.mesh_amplitude(1)[0], rtol=0.02)
    assert res.dte_peak_to_peak_m()[0, 0] == pytest.approx(full.dte_peak_to_peak_m()[0, 0], rel=0.25)
