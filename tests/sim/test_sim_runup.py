"""Run-ups with a real angular acceleration (issue #6, Deliver 1: the angular-acceleration terms),
with residual flexibility and in batches (issue #13, item 6).

The zero-acceleration run-up test of the plain truncation is in test_sim_dynamics."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from simrigs import idler_train, ramp_at_constant_speed, two_shaft

from emacorr.errors import ParameterError
from emacorr.sim.harmonic import static_solution
from emacorr.sim.model import assemble, reduce
from emacorr.sim.runup import run_up, run_ups
from emacorr.sim.simulate import RunOptions, run_batch

# 1/4 of run_up's own (stability-limited) step of 5.4e-5 s for this rig: the 5 ms ramp excites the fast
# modes, and at the default step RK4's truncation error alone is 9 % of the (1.5 nm) response range;
# with the old sign of the tangential imbalance term the error was 140 %
DT = 1.3e-5


def _imbalance_force_by_kinematics(ms, phi_of_t, t, h=1e-6):
    """Oracle for the imbalance load: the force an imbalance mass exerts on its shaft is minus its
    mass times its acceleration (Newton).  The mass position, scaled by m e r^2, is
    cos(theta) P_c + sin(theta) P_s with theta = r phi(t), so F = -(1/r^2) d^2/dt^2 [cos P_c + sin P_s];
    the second derivative is taken numerically (central difference), not from a formula."""
    f = np.zeros(ms.n)
    for k, r in enumerate(np.asarray(ms.harmonic_ratio, float)):
        if r == 0:
            continue

        def pos(tt):
            th = r * phi_of_t(tt)
            return np.cos(th) * ms.P_imb_c[k] + np.sin(th) * ms.P_imb_s[k]

        f -= (pos(t + h) - 2 * pos(t) + pos(t - h)) / (h * h) / (r * r)
    return f


def _nominal_rotation(ms):
    """Nominal rigid rotation per unit input angle in the physical model: every torsional DOF turns
    with its shaft's signed ratio (taken from the shaft order of ``harmonic_ratio``)."""
    ps = ms.physical
    ratio = dict(zip([s.name for s in ps.config.shafts], np.asarray(ps.harmonic_ratio, float)))
    return np.array([ratio[lab.split(":")[0]] if lab.endswith(":theta_t") else 0.0 for lab in ps.rotor_labels]
                    + [0.0] * (ps.n - len(ps.rotor_labels)))


def _drive_train_inertia_by_kinematics(ms, phi_of_t, t, h=1e-6):
    """Oracle for the drive train's inertia load: the coordinates are measured from the nominal
    rotation phi(t) rho, so the inertias feel minus their mass times its acceleration (d'Alembert),
    the second derivative taken numerically."""
    rho = _nominal_rotation(ms)
    acc = (phi_of_t(t + h) - 2 * phi_of_t(t) + phi_of_t(t - h)) / (h * h) * rho
    return -(ms.physical.M @ acc) @ ms.T


def test_run_up_imbalance_load_is_minus_mass_times_acceleration():
    """Oracle: scipy solve_ivp (DOP853, rtol 1e-9) on the same modal equations, with the imbalance
    load from the kinematics of the imbalance mass (above) instead of the closed form: a steep ramp
    300 -> 600 rpm in 5 ms (alpha = 6.3e3 rad/s^2, 1.6-6.4 x Omega^2, so the tangential
    part m e alpha matters), linear mesh, rigid casing, no bow.  The recorded mesh compression must
    agree within 1 % of its dynamic range (RK4 at DT, above)."""
    ms = reduce(assemble(two_shaft(n_nodes=5, casing_freqs=None, bow=0.0, imbalance=2e-4)), 8000.0, rotor_residual=False)
    r0, r1, T = 300.0, 600.0, 0.005
    w0, w1 = 2 * np.pi * r0 / 60, 2 * np.pi * r1 / 60
    alpha = (w1 - w0) / T
    ru = run_up(ms, r0, r1, T, dt_s=DT)
    mc = ms.meshes[0]
    K, C, G = ms.K, ms.C, ms.G

    def phi(t):
        return w0 * t + 0.5 * alpha * t * t

    def rhs(t, y):
        q, v = y[: ms.n], y[ms.n:]
        om = w0 + alpha * t
        a = (ms.f_static - K @ q - C @ v - om * (G @ v) - alpha * (G @ q) + _imbalance_force_by_kinematics(ms, phi, t)
             + _drive_train_inertia_by_kinematics(ms, phi, t))
        s = np.array([(mc.order * phi(t) / (2 * np.pi)) % 1.0])
        W, ff, md, mn = mc.law.forces(s, np.array([mc.h @ q + mc.delta0]), np.array([mc.h @ v]))
        a = a - mc.h * W[0] + mc.p_friction * ff[0] + mc.g_driver * md[0] + mc.g_driven * mn[0]
        return np.concatenate([v, a])

    y0 = np.concatenate([static_solution(ms), np.zeros(ms.n)])
    sol = solve_ivp(rhs, (0.0, ru.time_s[-1]), y0, method="DOP853", rtol=1e-9, atol=1e-14, t_eval=ru.time_s)
    assert sol.success
    d_ref = mc.h @ sol.y[: ms.n] + mc.delta0
    d = ru.mesh_delta_m[0]
    rng = np.ptp(d_ref)
    assert rng > 5e-10  # the imbalance really moves the mesh (not a vacuous comparison)
    err = np.abs(d - d_ref).max() / rng
    assert err < 0.01, err


def test_run_up_and_run_down_mesh_force_carries_the_driven_inertia_torque():
    """Closed form: a slow ramp (speed change 600 rpm over 50 ms, 35 periods of the lowest torsional
    mode) on a linear mesh with no excitation but the load: the mesh must also accelerate the
    driven side, so its mean force is (T + J_2 alpha_2) / r_b2 -- J_2 the driven shaft's polar
    inertia (shaft + gear, computed here from the geometry), alpha_2 = alpha for the 28/28 pair.
    Run-up raises, run-down (rpm_end < rpm_start) lowers the force by the same amount.  All rotor
    modes (measured: equal to 1e-8; the 8 kHz plain truncation reads 1.6 % low, the static
    compliance of the modes it drops)."""
    from emacorr.sim.harmonic import static_solution as stat

    cfg = two_shaft(n_nodes=5, casing_freqs=None, bow=0.0, imbalance=0.0)
    ms = reduce(assemble(cfg), None, rotor_residual=False)
    sh = cfg.shaft("driven")
    le = np.diff(np.asarray(sh.node_z_m, float))
    do = np.broadcast_to(np.asarray(sh.outer_diameter_m, float), le.shape)
    di = np.broadcast_to(np.asarray(getattr(sh, "inner_diameter_m", 0.0), float), le.shape)
    j2 = float(np.sum(sh.density_kg_m3 * np.pi * (do**4 - di**4) / 32 * le)) + sum(d.polar_inertia_kg_m2 for d in sh.disks)
    rb = ms.meshes[0].law.base_radius_driven_m
    w_static = ms.meshes[0].h @ stat(ms) + ms.meshes[0].delta0
    k = ms.meshes[0].law.k_mean_n_per_m
    for r0, r1 in ((1000.0, 1600.0), (1600.0, 1000.0)):
        T = 0.05
        alpha = 2 * np.pi * (r1 - r0) / 60 / T
        ru = run_up(ms, r0, r1, T)
        half = ru.time_s >= T / 2
        shift = ru.mesh_force_n[0, half].mean() - k * w_static
        expect = j2 * alpha / rb
        assert abs(expect) > 5.0  # newtons: well above the residual oscillation
        assert shift == pytest.approx(expect, rel=1e-4), (r0, r1, shift, expect)


# --- residual flexibility (the default reduced model) and batched ramps (issue #13, item 6) ---------------------------

def _order_amplitudes(ru, revolutions, orders):
    """Order tracking of a run-up record: least squares on cos/sin of EVERY integer order 0..90 of the
    input angle over the last ``revolutions`` revolutions (a constant-speed steady state is periodic in
    the angle, so its lines are exact; the mesh lines' sidebands then cannot leak into them).
    Returns the 0-pk amplitudes (len(orders), n_s) and the mean speed of the window."""
    t = ru.time_s
    w0 = 2 * np.pi * ru.speed_rpm[0] / 60
    alpha = 2 * np.pi * (ru.speed_rpm[-1] - ru.speed_rpm[0]) / 60 / (t[-1] - t[0])
    phi = w0 * t + 0.5 * alpha * t * t
    sel = phi >= phi[-1] - 2 * np.pi * revolutions
    ks = np.arange(91)
    A = np.concatenate([np.cos(np.outer(phi[sel], ks)), np.sin(np.outer(phi[sel], ks[1:]))], axis=1)
    x, *_ = np.linalg.lstsq(A, ru.sensor_acc_m_s2[:, sel].T, rcond=None)
    return np.array([np.hypot(x[k], x[len(ks) + k - 1]) for k in orders]), float(ru.speed_rpm[sel].mean())


@pytest.mark.parametrize("rig", ["two_shaft", "idler_train"])
def test_run_up_with_residual_at_zero_acceleration_equals_constant_speed_path(rig):
    """Oracle: the constant-speed integrator on the same residual-flexibility model (8 kHz rotor basis,
    the modes above it condensed; tooth meshes with friction, imbalance, bow; one mesh, and two meshes
    in a row for the residual's cross terms): with rpm_start = rpm_end the ramp terms vanish and the
    compressions (with their residual part) and the mesh forces must agree to round-off (measured
    1.4e-11 and 1.0e-11 of their range).  The idler train's start transient compresses the meshes past
    their 25 um tip relief, where the tooth-pair table is not continuous at the cycle start: the
    ramp's positions there must fall on the same side as the constant-speed integrator's."""
    cfg = two_shaft(mesh="tooth", n_nodes=5, friction=0.05) if rig == "two_shaft" else idler_train()
    ms = reduce(assemble(cfg), 8000.0)
    assert ms.residual is not None
    n = 300
    ru, dl, W = ramp_at_constant_speed(ms, 1800.0, n)
    m = ru.mesh_delta_m.shape[1]
    assert m >= n - 1
    assert np.abs(ru.mesh_delta_m - dl[:m, 0].T).max() < 1e-9 * np.ptp(dl)
    assert np.abs(ru.mesh_force_n - W[:m, 0].T).max() < 1e-9 * np.ptp(W)


def test_slow_ramps_with_residual_follow_the_constant_speed_sweep():
    """Oracle: the constant-speed integrator (run_batch, run in until periodic, harmonic split off as in
    a ramp) at the mean speed of the analysis window.  A run-up and a run-down of 20 rpm in 70 ms
    around 1805 rpm (alpha = 30 rad/s^2) on the residual model with a synthetic casing, integrated in
    one batch, the last revolution order-tracked: the 1st mesh harmonic (order 28) at every sensor
    within 1 % (measured <= 0.5 %), the 2nd (order 56; its sensor acceleration is mostly the static
    coordinates' part, differentiated by finite differences in the ramp and spectrally in the sweep)
    within 2 % (measured <= 0.4 %) where it is not at an anti-resonance (sensor 'y': 1.7 -> 0.2 m/s^2
    between 1800 and 1815 rpm, up to 3 % off)."""
    ms = reduce(assemble(two_shaft(mesh="tooth", n_nodes=5, friction=0.05)), 8000.0)
    ups = run_ups(ms, [(1795.0, 1815.0, 0.07), (1815.0, 1795.0, 0.07)])
    opts = RunOptions(record_revolutions=2, max_runin_revolutions=20, periodic_tolerance=1e-4, harmonic_split=False)
    windows = [_order_amplitudes(ru, 1, (28, 56)) for ru in ups]
    ref = run_batch(ms, [w[1] for w in windows], opts)
    assert np.all(ref.periodic)
    for b, (amp, rpm) in enumerate(windows):
        assert abs(rpm - 1805.0) > 2.0  # the windows lie at the ends of the ramps, not at their centre
        np.testing.assert_allclose(amp[0], ref.mesh_amplitude(1)[b], rtol=0.01)
        np.testing.assert_allclose(amp[1][[0, 2]], ref.mesh_amplitude(2)[b][[0, 2]], rtol=0.02)


def test_run_up_and_run_down_with_residual_carry_the_driven_inertia_torque():
    """Closed form of test_run_up_and_run_down_mesh_force_carries_the_driven_inertia_torque, now on the
    residual-flexibility model (8 kHz rotor basis, the modes above it condensed), both ramps in one
    batch: mean mesh force (T + J_2 alpha) / r_b2 within 1e-6 (measured 4e-8; the plain 8 kHz
    truncation reads 1.6 % low).  The static coordinates must feel the inertia load too
    (ResidualMaps.load_delta): without it 0.4 % low.  The rig's bearings carry a cross-coupling term
    k_xy (a stiffness that is not symmetric): the condensation keeps it, forces and outputs condensed
    apart (condense.py; measured 3.4e-8, where the former symmetrised condensation read 3.3e-4 low)."""
    from dataclasses import replace

    cfg = two_shaft(n_nodes=5, casing_freqs=None, bow=0.0, imbalance=0.0)
    ms = reduce(assemble(cfg), 8000.0)
    assert ms.residual is not None and ms.residual.n_rotor_static > 0
    sh = cfg.shaft("driven")
    le = np.diff(np.asarray(sh.node_z_m, float))
    do = np.broadcast_to(np.asarray(sh.outer_diameter_m, float), le.shape)
    j2 = float(np.sum(sh.density_kg_m3 * np.pi * do**4 / 32 * le)) + sum(d.polar_inertia_kg_m2 for d in sh.disks)
    mc = ms.meshes[0]
    rb = mc.law.base_radius_driven_m
    w_static = mc.law.forces(np.zeros(1), np.array([mc.delta0]), np.zeros(1))[0][0]
    T = 0.05
    ramps = [(1000.0, 1600.0, T), (1600.0, 1000.0, T)]
    no_load = replace(ms, residual=replace(ms.residual, load_delta=np.zeros_like(ms.residual.load_delta)))
    for ru, ru0, (r0, r1, _) in zip(run_ups(ms, ramps), run_ups(no_load, ramps), ramps):
        half = ru.time_s >= T / 2
        expect = j2 * 2 * np.pi * (r1 - r0) / 60 / T / rb
        assert abs(expect) > 5.0
        assert ru.mesh_force_n[0, half].mean() - w_static == pytest.approx(expect, rel=1e-6), (r0, r1)
        assert abs((ru0.mesh_force_n[0, half].mean() - w_static) / expect - 1) > 2e-3


@pytest.mark.slow
def test_quasi_static_dte_of_a_slow_ramp_equals_the_static_transmission_error():
    """Oracle: emacorr.sim.gear.static_transmission_error, as in the sweep's test
    (test_sim_outputs.test_quasi_static_dte_equals_the_static_transmission_error): a ramp 115 -> 125
    rpm in 0.1 s (mesh frequency 54-58 Hz, far below every mode of the rig with a rigid casing) on the
    DEFAULT basis with the rotor residual flexibility: DTE peak-to-peak over the last 3 mesh cycles
    within 2 % of the STE (measured 0.1 %), mean compression within 0.5 % of the STE's, mean force
    within 0.1 % of T / r_b and a ripple below 0.5 % of it (measured 5.8 N of 1718 N).  Without the
    residual the DTE reads 36 % low (the sweep's figure too)."""
    from emacorr.sim.gear import static_transmission_error
    from emacorr.sim.simulate import nominal_mesh_forces

    cfg = two_shaft(mesh="tooth", n_nodes=5, casing_freqs=None, imbalance=0.0, bow=0.0)
    ps = assemble(cfg)
    ste = static_transmission_error(cfg.meshes[0].gear, cfg.drive.load_torque_nm)
    ms = reduce(ps, 8000.0)
    ru = run_up(ms, 115.0, 125.0, 0.1)
    W = nominal_mesh_forces(ms)[0]
    tail = ru.time_s >= ru.time_s[-1] - 3 / (28 * 125 / 60)
    assert np.ptp(ru.mesh_delta_m[0, tail]) == pytest.approx(ste.peak_to_peak_m, rel=0.02)
    assert ru.mesh_delta_m[0, tail].mean() == pytest.approx(ste.delta_m.mean(), rel=0.005)
    assert ru.mesh_force_n[0, tail].mean() == pytest.approx(W, rel=1e-3)
    assert np.ptp(ru.mesh_force_n[0, tail]) < 5e-3 * W
    plain = run_up(reduce(ps, 8000.0, rotor_residual=False), 115.0, 125.0, 0.1)
    assert np.ptp(plain.mesh_delta_m[0, tail[:plain.mesh_delta_m.shape[1]]]) < 0.8 * ste.peak_to_peak_m


@pytest.mark.parametrize("rig, residual", [("two_shaft", True), ("two_shaft", False), ("idler_train", True)])
def test_batched_ramps_equal_single_ramps(rig, residual):
    """Oracle: run_up one ramp at a time.  A run-up, a shorter run-down and a ramp in a higher range (its
    own, shorter step; three step counts, so rows leave the batch at different steps), tooth
    meshes with friction, imbalance and bow, every 3rd step recorded: each ramp of the batch equals its
    single-ramp run to 1e-10 of its range (measured 3e-15); the same with one common dt_s.  Two meshes:
    the rows that stay in the batch keep their last mesh forces (the Gauss-Seidel pass starts from them)."""
    cfg = two_shaft(mesh="tooth", n_nodes=5, friction=0.05) if rig == "two_shaft" else idler_train()
    ms = reduce(assemble(cfg), 8000.0, rotor_residual=residual)
    assert (ms.residual is not None) == residual
    ramps = [(1000.0, 1600.0, 0.005), (1600.0, 1000.0, 0.003), (2000.0, 3200.0, 0.004)]
    batch = run_ups(ms, ramps, record_every=3)
    assert len({ru.dt_s for ru in batch}) == 2 and len({ru.n_steps for ru in batch}) == 3
    common = run_ups(ms, ramps, dt_s=batch[0].dt_s)
    for ru, ruc, r in zip(batch, common, ramps):
        one = run_up(ms, *r, record_every=3)
        onec = run_up(ms, *r, dt_s=batch[0].dt_s)
        assert ru.batch_size == 3 and one.batch_size == 1 and ru.n_steps == one.n_steps
        for a, b in ((ru, one), (ruc, onec)):
            np.testing.assert_array_equal(a.time_s, b.time_s)
            for k in ("sensor_acc_m_s2", "mesh_delta_m", "mesh_force_n"):
                x, y = getattr(a, k), getattr(b, k)
                assert x.shape == y.shape
                assert np.abs(x - y).max() <= 1e-10 * np.abs(y).max(), k
    with pytest.raises(ParameterError, match="dt_s"):
        run_ups(ms, ramps, dt_s=[1e-5, 1e-5])
    with pytest.raises(ParameterError, match="ramps"):
        run_ups(ms, [])


def test_static_load_map_of_the_residual_reproduces_its_1x_load_maps():
    """Consistency of condense.py: the static coordinates' compression per unit physical load
    (ResidualMaps.load_delta, used for the run-up's inertia load) applied to the physical 1x loads
    gives the compressions ResidualMaps.forcing holds for them (computed from the modal loads)."""
    ms = reduce(assemble(two_shaft(mesh="tooth", n_nodes=5, friction=0.05)), 8000.0)
    R, ps = ms.residual, ms.physical
    for fam, P in enumerate((ps.P_bow_c, ps.P_bow_s, ps.P_imb_c, ps.P_imb_s)):
        np.testing.assert_allclose(R.load_delta @ P.T, R.forcing["delta"][fam], rtol=1e-9,
                                   atol=1e-12 * np.abs(R.forcing["delta"]).max())


@pytest.mark.parametrize("kw, msg", [({"safety": 5.0}, "safety: expected a fraction"),
                                     ({"safety": -1.0}, "safety: expected a fraction"),
                                     ({"min_steps_per_mesh_cycle": 0}, "min_steps_per_mesh_cycle: expected an integer"),
                                     ({"duration_s": 1e-7}, "shorter than two time steps")])
def test_run_up_step_options_are_checked(kw, msg):
    """Outside review: safety=5 took five times the stable RK4 step and returned 1e55 m/s^2 without
    a word; safety=-1 and min_steps_per_mesh_cycle=0 raised numpy/zero-division errors; a ramp shorter
    than a step returned one sample."""
    ms = reduce(assemble(two_shaft(n_nodes=5)), 8000.0)
    args = {"duration_s": 0.01, **kw}
    T = args.pop("duration_s")
    with pytest.raises(ParameterError, match=msg):
        run_up(ms, 1400.0, 1600.0, T, **args)
