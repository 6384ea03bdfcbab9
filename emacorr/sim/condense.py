"""Static condensation of the quasi-static coordinates of a modal system (residual flexibility).

The reduced basis holds *dynamic* coordinates ``q_d`` (rotor modes up to the cut-off, casing
modes) and *static* ones ``q_s``: the rotor basis modes above the cut-off and the casing's
residual-flexibility coordinates (:mod:`emacorr.sim.casing_residual`).  Static coordinates keep
their stiffness and lose their inertia, damping and gyroscopic coupling -- the mode-acceleration
/ static-correction treatment of truncated modes (Craig & Kurdila, "Fundamentals of Structural
Dynamics", 2nd ed., 2006, sec. 11.3 and ch. 18; MacNeal 1971; the same static "constraint"
shapes as the Craig-Bampton constraint modes, Craig & Bampton, AIAA J. 6(7), 1968).

With the mean mesh stiffness included, ``K' = K + sum_m k_m h_m h_m^T``, the static rows give
(for a symmetric ``K``; with cross-coupled bearings ``K`` is not symmetric and the force rows --
loads, the mesh's ``Map`` rows -- condense with ``K'_ss^-T K'_ds^T`` where the output rows --
compression, sensors, orbits -- condense with ``X = K'_ss^-1 K'_sd``; ``MeshCoupling.h_force``
then holds the normal force's row beside the compression's ``h``)

    q_s = K'_ss^-1 (f_s - K'_sd q_d + sum_m Map_m,s^T G4_m),

``G4_m = [-W_m + k_m (D_m - delta_s,m) + c_m delta_1x,m', F_f, M_d, M_n]`` (the mesh remainder
along the generalised-force rows ``Map_m = [h, p, g_driver, g_driven]``).  Eliminating them:

* the dynamic system ``K'' = K'_dd - K'_ds X`` (``X = K'_ss^-1 K'_sd``) less ``k_m h'_m h'_m^T``,
  with every row and force vector ``v' = v_d - v_s X`` (``h'``, friction rows, sensor and orbit
  rows, imbalance and bow loads);
* the compression ``D_m = delta_0 + delta_c + h'_m q_d + sum_m' rho[m, m'] . G4_m'`` with
  ``rho[m, m'] = Map_m',s K'_ss^-1 h_m,s``: the residual compliance in series with the teeth, so the
  contact law becomes an implicit (piecewise-linear, exactly solved) equation for D at each stage
  (:mod:`emacorr.sim.integrate`);
* sensor and orbit displacements gain ``S_s K'_ss^-1 Map_s^T G4`` (the sensor ACCELERATION of that
  part is its second time derivative over the periodic record, taken spectrally);
* a further static load ``f`` on the physical model (the run-up's inertia load, constant along
  a linear ramp) adds ``h_s K'_ss^-1 T_s^T f`` to the compressions (``ResidualMaps.load_delta``).

Nothing of this approximates the static equilibrium: a static load gives exactly the static
solution of the full model.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.linalg as sla

from ..errors import ParameterError
from .system import LinearSystem, ResidualMaps

__all__ = ["condense"]

SYMMETRY_TOL = 1e-12   # relative asymmetry of the stiffness below which it is taken as symmetric


def _map_rows(c) -> np.ndarray:
    return np.stack([c.hf, c.p_friction, c.g_driver, c.g_driven])


def condense(msys: LinearSystem, static: np.ndarray, n_rotor_static: int) -> LinearSystem:
    """Eliminate the coordinates ``static`` (bool, over ``msys``'s coordinates) of a projected system
    (module docstring).  ``msys`` has identity mass on the other coordinates."""
    s = np.flatnonzero(static)
    d = np.flatnonzero(~static)
    if len(s) == 0:
        return msys
    meshes = msys.meshes
    km = np.array([m.law.k_mean_n_per_m for m in meshes])
    Kp = msys.K.copy()
    for k, m in zip(km, meshes):
        Kp += k * np.outer(m.hf, m.h)
    Kss = Kp[np.ix_(s, s)]
    # symmetric up to the round-off of the projection (the rotor FE's bearings without cross-coupling)
    symmetric = bool(np.max(np.abs(Kp - Kp.T)) <= SYMMETRY_TOL * np.max(np.abs(Kp)))
    singular = ParameterError("residual flexibility: the static coordinates are not held (singular stiffness); keep "
                              "the rotor modes below the mesh mode (raise rotor_mode_cutoff_hz)")
    if symmetric:
        try:
            L = np.linalg.cholesky(Kss)
        except np.linalg.LinAlgError:
            raise singular from None

        def solve(B):
            return np.linalg.solve(L.T, np.linalg.solve(L, B))

        def solve_t(B):
            return solve(B)
    else:
        # cross-coupled bearings: K is not symmetric; outputs condense with K_ss^-1 K_sd, forces with
        # K_ss^-T K_ds^T (they coincide for a symmetric K)
        lu = sla.lu_factor(Kss, check_finite=False)
        if not np.all(np.isfinite(lu[0])) or np.min(np.abs(np.diag(lu[0]))) <= 1e-14 * np.max(np.abs(np.diag(lu[0]))):
            raise singular

        def solve(B):
            return sla.lu_solve(lu, B, check_finite=False)

        def solve_t(B):
            return sla.lu_solve(lu, B, trans=1, check_finite=False)

    X = solve(Kp[np.ix_(s, d)])                                  # outputs: v_d - v_s X
    Wf = X if symmetric else solve_t(Kp[np.ix_(d, s)].T)         # forces:  g_d - g_s Wf

    def cond(v):
        v = np.asarray(v)
        return v[..., d] - v[..., s] @ X

    def cond_f(v):
        v = np.asarray(v)
        return v[..., d] - v[..., s] @ Wf

    K2 = Kp[np.ix_(d, d)] - Kp[np.ix_(d, s)] @ X
    for k, m in zip(km, meshes):
        K2 = K2 - k * np.outer(cond_f(m.hf), cond(m.h))
    Keff = 0.5 * (K2 + K2.T) if symmetric else K2
    f = np.asarray(msys.f_static)
    qs0 = solve(f[s])
    n_m, n_s = len(meshes), msys.sensor_rows.shape[0]
    Y = [solve(_map_rows(m)[:, s].T) for m in meshes]         # (n_static, 4) per mesh
    delta = np.zeros((n_m, n_m, 4))
    sensor = np.zeros((n_s, n_m, 4))
    orbit = np.zeros((n_m, 4, n_m, 4))
    for j, m in enumerate(meshes):
        for jj in range(n_m):
            delta[j, jj] = m.h[s] @ Y[jj]
            orbit[j, :, jj] = m.orbit_rows[:, s] @ Y[jj]
    for jj in range(n_m):
        sensor[:, jj] = msys.sensor_rows[:, s] @ Y[jj]
    for j in range(n_m):
        a0 = 1.0 - delta[j, j, 0] * km[j]
        if not a0 > 1e-6:
            raise ParameterError(f"residual flexibility: mesh {meshes[j].name!r} is not held by the retained modes "
                                 f"(1 - gamma k = {a0:.3g}); raise rotor_mode_cutoff_hz above the mesh mode")
    delta_c = np.array([m.h[s] @ qs0 for m in meshes])
    new_meshes = tuple(replace(m, h=cond(m.h), h_force=None if symmetric else cond_f(m.hf),
                               p_friction=cond_f(m.p_friction), g_driver=cond_f(m.g_driver),
                               g_driven=cond_f(m.g_driven), orbit_rows=cond(m.orbit_rows),
                               orbit0=m.orbit0 + m.orbit_rows[:, s] @ qs0) for m in meshes)
    # static response to the 1x loads (bow, imbalance) on the static coordinates
    fams = [msys.P_bow_c, msys.P_bow_s, msys.P_imb_c, msys.P_imb_s]
    YP = [solve(np.asarray(P)[:, s].T) for P in fams]             # (n_static, n_shafts)
    H_s = np.stack([m.h[s] for m in meshes]) if n_m else np.zeros((0, len(s)))
    O_s = np.concatenate([m.orbit_rows[:, s] for m in meshes]) if n_m else np.zeros((0, len(s)))
    forcing = {"delta": np.stack([H_s @ y for y in YP]), "sensor": np.stack([msys.sensor_rows[:, s] @ y for y in YP]),
               "orbit": np.stack([O_s @ y for y in YP])}
    # any other static physical load f (the run-up's inertia load): its static coordinates' compression
    load_delta = H_s @ solve(msys.T[:, s].T) if msys.T is not None else None   # (n_m, n_physical)
    res = ResidualMaps(delta, sensor, orbit, delta_c, km, len(s), n_rotor_static, forcing, load_delta)
    # T projects physical loads (f @ T, the run-up's inertia load): a force map
    T = msys.T[:, d] - msys.T[:, s] @ Wf if msys.T is not None else None
    return replace(msys, M=msys.M[np.ix_(d, d)], K=Keff, C=msys.C[np.ix_(d, d)], G=msys.G[np.ix_(d, d)],
                   f_static=cond_f(f), P_imb_c=cond_f(msys.P_imb_c), P_imb_s=cond_f(msys.P_imb_s),
                   P_bow_c=cond_f(msys.P_bow_c), P_bow_s=cond_f(msys.P_bow_s), meshes=new_meshes,
                   sensor_rows=cond(msys.sensor_rows), T=T, residual=res)
