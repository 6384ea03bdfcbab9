"""Run-ups and run-downs: a linear speed ramp through the speed range, RK4 at a fixed step.

``Omega(t) = Omega_0 + alpha t``, input angle ``phi = Omega_0 t + alpha t^2 / 2``.  The
equations gain the angular-acceleration term of Eq. 1, ``alpha G q`` (G per unit input
speed, as in the gyroscopic term ``Omega(t) G q'``), and the imbalance its tangential part
``-m e theta_s'' (-sin, cos)`` (the mass's inertia resists the acceleration), and the
drive train its inertia torque: the coordinates are measured from the nominal rotation
``theta_s = r_s phi`` of every shaft (and of the motor and dynamometer inertias), whose angular
acceleration ``alpha r_s`` enters as the d'Alembert load ``-alpha M rho`` (``rho`` the nominal
rotation per unit input angle, :func:`inertia_load`): ``J alpha`` per inertia, carried by the
input coupling and, on the load side, by the mesh.  The mesh positions now differ from step to step in a way that
is not periodic, so the mesh law is evaluated by ``gear.mesh_forces`` itself at every stage
(the general, slower path; constant speeds use the batched tabulated path of
:mod:`emacorr.sim.integrate`).  The step is the stable one of the highest speed (stability
check with the maximum mesh stiffness) and at least ``min_steps_per_mesh_cycle`` per mesh
cycle at the top speed.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .._blas import blas_threads
from ..errors import ParameterError, SolverError
from .harmonic import static_solution
from .integrate import RK4_LIMIT, _check, speed_eigenvalues
from .system import LinearSystem

__all__ = ["RunUpResult", "inertia_load", "run_up"]


def inertia_load(msys: LinearSystem) -> np.ndarray:
    """(n,) generalised load per unit input angular acceleration: ``-T^T M rho`` with ``rho`` the
    nominal rigid rotation per unit input angle (each shaft's torsional DOFs its signed speed
    ratio, the motor and dynamometer inertias those of the input and load shafts) in the physical
    model behind ``msys``."""
    from .model import shaft_speed_ratios

    ps = msys.physical if msys.physical is not None else msys
    cfg = ps.config
    if cfg is None:
        raise ParameterError("run_up: the system has no configuration (build it with model.assemble)")
    ratios = shaft_speed_ratios(cfg)
    aux = {"motor": ratios[cfg.drive.input_shaft], "dyno": ratios[cfg.drive.load_shaft]}
    rho = np.zeros(ps.n)
    for i, lab in enumerate(ps.rotor_labels):
        parts = lab.split(":")
        if parts[-1] != "theta_t":
            continue
        rho[i] = ratios[parts[0]] if len(parts) == 3 else aux[parts[0]]
    f = -(ps.M @ rho)
    return f @ msys.T if msys.T is not None else f


@dataclass(frozen=True, eq=False)
class RunUpResult:
    time_s: np.ndarray
    speed_rpm: np.ndarray
    sensor_names: tuple[str, ...]
    sensor_acc_m_s2: np.ndarray   # (n_s, n)
    mesh_delta_m: np.ndarray      # (n_m, n)
    mesh_force_n: np.ndarray      # (n_m, n)
    dt_s: float
    elapsed_s: float


def run_up(msys: LinearSystem, rpm_start: float, rpm_end: float, duration_s: float, *,
           min_steps_per_mesh_cycle: int = 40, safety: float = 0.9, dt_s: float | None = None,
           record_every: int = 1) -> RunUpResult:
    """Integrate a linear speed ramp from ``rpm_start`` to ``rpm_end`` over ``duration_s`` (a run-down
    when ``rpm_end < rpm_start``)."""
    for name, x in (("rpm_start", rpm_start), ("rpm_end", rpm_end)):
        if not (np.isfinite(x) and x > 0):
            raise ParameterError(f"{name}: expected a speed > 0 rpm, found {x}")
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise ParameterError(f"duration_s: expected > 0 s, found {duration_s}")
    if not np.allclose(msys.M, np.eye(msys.n), atol=1e-8):
        raise ParameterError("run_up: expected a modal system with identity mass (use model.reduce)")
    if msys.residual is not None:
        raise ParameterError("run_up: the ramp integrator does not carry residual flexibility yet; reduce with "
                             "rotor_residual=False and a casing without residual (docs/sim.md, run-ups)")
    with blas_threads(1):
        return _run_up(msys, float(rpm_start), float(rpm_end), float(duration_s), min_steps_per_mesh_cycle, safety,
                       dt_s, record_every)


def _run_up(msys, r0, r1, T, nmin, safety, dt_user, every):
    t_start = time.perf_counter()
    w0, w1 = 2 * np.pi * r0 / 60, 2 * np.pi * r1 / 60
    alpha = (w1 - w0) / T
    rmax = max(r0, r1)
    lams = speed_eigenvalues(msys, [rmax, min(r0, r1)])
    wmax = max(float(np.max(np.abs(l))) for l in lams)
    order = float(np.max(msys.mesh_orders)) if len(msys.meshes) else 1.0
    dt_mesh = 60.0 / (rmax * order * nmin)
    dt_stab = RK4_LIMIT * safety / wmax
    if dt_user is None:
        dt = min(dt_mesh, dt_stab)
    else:
        dt = float(dt_user)
        ok, worst = _check(lams, np.array([dt, dt]))
        if not ok:
            raise ParameterError(f"dt_s: {dt:g} s gives omega_max*dt = {worst:.3g} > 2.78 (omega_max = {wmax:.4g} "
                                 f"rad/s): unstable RK4 step; expected dt_s <= {RK4_LIMIT / wmax:.3g} s")
    n_steps = int(math.ceil(T / dt))
    n = msys.n
    K, C, G = msys.K, msys.C, msys.G
    ratio = np.asarray(msys.harmonic_ratio, float)
    meshes = msys.meshes
    f_alpha = alpha * inertia_load(msys)

    def acc(t, q, v, want=False):
        om = w0 + alpha * t
        phi = w0 * t + 0.5 * alpha * t * t
        a = msys.f_static + f_alpha - K @ q - C @ v - om * (G @ v) - alpha * (G @ q)
        for k, r in enumerate(ratio):
            c, s = math.cos(r * phi), math.sin(r * phi)
            a = a + c * (om * om * msys.P_imb_c[k] + msys.P_bow_c[k]) + s * (om * om * msys.P_imb_s[k] + msys.P_bow_s[k])
            if r != 0:
                # tangential part: minus the imbalance mass times its tangential acceleration,
                # -m e theta_s'' (-sin, cos) = (alpha / r) (sin P_c - cos P_s)
                a = a + (alpha / r) * (s * msys.P_imb_c[k] - c * msys.P_imb_s[k])
        ws = []
        for m in meshes:
            sm = np.array([(m.order * phi / (2 * np.pi)) % 1.0])
            W, ff, md, mn = m.law.forces(sm, np.array([m.h @ q + m.delta0]), np.array([m.h @ v]))
            a = a - m.h * W[0] + m.p_friction * ff[0] + m.g_driver * md[0] + m.g_driven * mn[0]
            ws.append(W[0])
        return (a, ws) if want else a

    q = static_solution(msys)
    v = np.zeros(n)
    nrec = n_steps // every
    acc_rec = np.empty((len(msys.sensor_names), nrec))
    d_rec = np.empty((len(meshes), nrec))
    w_rec = np.empty((len(meshes), nrec))
    t_rec = np.empty(nrec)
    ri = 0
    for i in range(n_steps):
        t = i * dt
        a1, ws = acc(t, q, v, True)
        if i % every == 0 and ri < nrec:
            acc_rec[:, ri] = msys.sensor_rows @ a1
            d_rec[:, ri] = [m.h @ q + m.delta0 for m in meshes]
            w_rec[:, ri] = ws
            t_rec[ri] = t
            ri += 1
        v2 = v + 0.5 * dt * a1
        a2 = acc(t + 0.5 * dt, q + 0.5 * dt * v, v2)
        v3 = v + 0.5 * dt * a2
        a3 = acc(t + 0.5 * dt, q + 0.5 * dt * v2, v3)
        v4 = v + dt * a3
        a4 = acc(t + dt, q + dt * v3, v4)
        q = q + dt / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        raise SolverError("run_up: the integration diverged (NaN/inf)")
    rpm = (w0 + alpha * t_rec) * 60 / (2 * np.pi)
    return RunUpResult(t_rec, rpm, msys.sensor_names, acc_rec, d_rec, w_rec, dt, time.perf_counter() - t_start)
