"""Run-ups with a real angular acceleration (issue #6, Deliver 1: the angular-acceleration terms).

The existing run-up test (test_sim_dynamics) runs at zero acceleration, where these terms vanish."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from simrigs import two_shaft

from emacorr.sim.harmonic import static_solution
from emacorr.sim.model import assemble, reduce
from emacorr.sim.runup import run_up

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
