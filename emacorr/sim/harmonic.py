"""Frequency-domain solutions of the linear part: static deflection and the 1x harmonic response.

With a constant mesh stiffness the global model is linear and periodic excitation at each
shaft's 1x (imbalance ``m e Omega^2`` and bow ``K_s W_d``) has the closed-form steady state
``u = u_static + Re[U_s exp(j w_s t)]`` with
``U_s = (K + k_m h h^T - w_s^2 M + j w_s (C + Omega G + c_m h h^T))^{-1} (P_c - j sgn(r_s) P_s)``.
It is the oracle of the linear-limit check and the starting state of the transient run.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from .system import LinearSystem

__all__ = ["harmonic_parts", "harmonic_solution", "linear_mesh_matrices", "static_solution"]


def linear_mesh_matrices(sys: LinearSystem, *, stiffness: str = "mean"):
    """Sum over meshes of ``k h h^T`` and ``c h h^T`` (mean or max stiffness)."""
    n = sys.n
    Km = np.zeros((n, n))
    Cm = np.zeros((n, n))
    for m in sys.meshes:
        k = m.law.k_mean_n_per_m if stiffness == "mean" else m.law.k_max_n_per_m
        hh = np.outer(m.hf, m.h)
        Km += k * hh
        Cm += m.law.damping_n_s_per_m * hh
    return Km, Cm


def static_solution(sys: LinearSystem, *, s0: float = 0.0, iterations: int = 60, friction: bool = True) -> np.ndarray:
    """Static equilibrium under the load torque with the mesh law at mesh position ``s0``.

    ``friction=False`` leaves the tooth friction out: then every mesh carries exactly the
    torque balance ``W = T / r_b`` (the reference of the dynamic factor).

    Fixed-point iteration with the mean mesh stiffness as iteration matrix
    ``(K + k_mean h h^T) u_{i+1} = f - sum h (W(delta_0 + h.u_i) - k_mean h.u_i)``; for a linear
    mesh it is exact in one step.
    """
    Km, _ = linear_mesh_matrices(sys)
    A = sys.K + Km
    try:
        lu = np.linalg.inv(A)
    except np.linalg.LinAlgError as exc:
        raise SolverError("static solution: the stiffness matrix is singular (a free rigid-body motion?)") from exc
    u = lu @ sys.f_static
    s = np.full(1, float(s0))
    for _ in range(iterations):
        rhs = sys.f_static.copy()
        for m in sys.meshes:
            du = float(m.h @ u)
            w, ff, md, mn = m.law.forces(s, np.array([du + m.delta0]), np.zeros(1))
            rhs -= m.hf * (w[0] - m.law.k_mean_n_per_m * du)
            if friction:
                rhs += m.p_friction * ff[0] + m.g_driver * md[0] + m.g_driven * mn[0]
        un = lu @ rhs
        if np.max(np.abs(un - u)) <= 1e-12 * max(np.max(np.abs(un)), 1e-30):
            u = un
            break
        u = un
    if not np.all(np.isfinite(u)):
        raise SolverError("static solution: did not converge to finite values")
    return u


def harmonic_solution(sys: LinearSystem, speed_rpm: float):
    """Complex 1x amplitudes per shaft: list of ``(w_rad_s, U (n,))`` with ``u = Re[U e^{j w t}]``
    (constant mean mesh stiffness and mesh damping, no friction)."""
    return [(w, U) for _, _, w, U in harmonic_parts(sys, speed_rpm)]


def harmonic_parts(sys: LinearSystem, speed_rpm: float):
    """As :func:`harmonic_solution`, with the shaft: list of ``(shaft index, ratio, w, U)``."""
    Km, Cm = linear_mesh_matrices(sys)
    om = 2 * np.pi * float(speed_rpm) / 60.0
    out = []
    for k, r in enumerate(sys.harmonic_ratio):
        P = om**2 * (sys.P_imb_c[k] - 1j * np.sign(r) * sys.P_imb_s[k]) + (sys.P_bow_c[k] - 1j * np.sign(r) * sys.P_bow_s[k])
        if not np.any(P):
            continue
        w = abs(r) * om
        Z = sys.K + Km - w**2 * sys.M + 1j * w * (sys.C + om * sys.G + Cm)
        out.append((k, float(r), w, np.linalg.solve(Z, P)))
    return out
