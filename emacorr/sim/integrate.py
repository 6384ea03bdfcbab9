"""Batched fixed-step RK4 in modal coordinates (Eqs. 18-19), many speeds at once.

The default model (residual flexibility at the meshes) runs with the exponential integrator of
:mod:`emacorr.sim.expint`, which reuses this class's tables; RK4 runs models without residual
flexibility, ``RunOptions(integrator="rk4")`` and the run-ups (:mod:`emacorr.sim.runup`).

State ``(q, v)`` shaped (B, n): one row per running speed.  Every row takes the same
number of steps per input-shaft revolution, ``N = steps_per_rev``, so its step is
``dt_b = T_rev,b / N``; revolutions, mesh cycles and records stay aligned across the
batch and one vectorised step advances every speed.

Step choice (documented in docs/sim.md): ``N`` is the smallest integer that

1. gives at least ``min_steps_per_mesh_cycle`` (default 40) steps per cycle of the
   fastest mesh (the mesh-period criterion) and is a multiple of the integer mesh orders
   (every mesh cycle starts on a step), and
2. keeps every eigenvalue ``lambda`` of the linearised first-order system (the highest
   retained mode, with the MAXIMUM mesh stiffness of the tooth-pair table and also with
   contact loss, k = 0) inside the RK4 stability region ``|R(lambda dt)| <= 1``,
   ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``, with ``omega_max dt <= 2.78 * safety``
   (safety 0.9) on the slowest speed of the batch, where dt is longest.

Stability is not accuracy: modes near omega dt = 2.5 are integrated stably but with strong
numerical damping and phase error.  The rotor cutoff (default 12 kHz) keeps only modes
above the band of interest there; ``safety`` smaller (e.g. 0.2) makes them accurate.

A user-given ``steps_per_rev`` that violates 2. is refused with a ParameterError.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, SolverError
from .mesh_tables import _mesh_table, _tab_forces, residual_law, residual_mesh_forces, residual_tables
from .system import LinearSystem

__all__ = ["Integrator", "StepPlan", "plan_steps", "rk4_stability_factor", "speed_eigenvalues", "system_eigenvalues"]

RK4_LIMIT = 2.78


def rk4_stability_factor(z: np.ndarray) -> np.ndarray:
    """|R(z)| of the classical RK4 method for ``z = lambda dt``."""
    z = np.asarray(z, complex)
    return np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)


def system_eigenvalues(sys: LinearSystem, speed_rad_s: float, *, mesh: str = "max") -> np.ndarray:
    """Eigenvalues of the linearised first-order system at one input speed."""
    from .harmonic import linear_mesh_matrices

    n = sys.n
    if mesh == "none":
        Km, Cm = np.zeros((n, n)), np.zeros((n, n))
    else:
        Km, Cm = linear_mesh_matrices(sys, stiffness=mesh)
    Minv = np.linalg.inv(sys.M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ (sys.K + Km)
    A[n:, n:] = -Minv @ (sys.C + speed_rad_s * sys.G + Cm)
    return np.linalg.eigvals(A)


@dataclass(frozen=True)
class StepPlan:
    steps_per_rev: int
    dt_s: np.ndarray            # (B,)
    omega_max_rad_s: float
    max_omega_dt: float
    steps_per_mesh_cycle: float  # of the fastest mesh


def _check(lams: list[np.ndarray], dts: np.ndarray) -> tuple[bool, float]:
    worst = 0.0
    ok = True
    for lam, dt in zip(lams, dts):
        w = float(np.max(np.abs(lam))) * dt
        worst = max(worst, w)
        if w > RK4_LIMIT or np.any(rk4_stability_factor(lam * dt) > 1 + 1e-9):
            ok = False
    return ok, worst


def speed_eigenvalues(sys: LinearSystem, speeds_rpm) -> list[np.ndarray]:
    """Per speed: eigenvalues with the maximum mesh stiffness and with contact loss (k = 0)."""
    from .._blas import blas_threads

    rpm = np.asarray(speeds_rpm, float).reshape(-1)
    _check_speeds(rpm)
    with blas_threads(1):
        return [np.concatenate([system_eigenvalues(sys, w, mesh="max"), system_eigenvalues(sys, w, mesh="none")])
                for w in 2 * np.pi * rpm / 60]


def plan_steps(sys: LinearSystem, speeds_rpm, *, steps_per_rev: int | None = None,
               min_steps_per_mesh_cycle: int = 40, safety: float = 0.9,
               eigenvalues: list[np.ndarray] | None = None) -> StepPlan:
    """The step plan of a batch (module docstring); ``eigenvalues`` from :func:`speed_eigenvalues`."""
    rpm = np.asarray(speeds_rpm, float).reshape(-1)
    _check_speeds(rpm)
    lams = speed_eigenvalues(sys, rpm) if eigenvalues is None else eigenvalues
    wmax = max(float(np.max(np.abs(l))) for l in lams)
    t_rev = 60.0 / rpm
    order = float(np.max(sys.mesh_orders)) if len(sys.meshes) else 1.0
    if steps_per_rev is None:
        mult = step_multiple(sys)
        n_mesh = int(math.ceil(min_steps_per_mesh_cycle * order))
        n_stab = int(math.ceil(np.max(t_rev) * wmax / (RK4_LIMIT * safety)))
        N = max(n_mesh, n_stab, 8)
        N = int(math.ceil(N / mult) * mult)
        for _ in range(200):
            ok, worst = _check(lams, t_rev / N)
            if ok and worst <= RK4_LIMIT * safety:
                break
            N = int(math.ceil(N * 1.05 / mult) * mult)
        else:  # pragma: no cover
            raise SolverError("plan_steps: no stable RK4 step found")
    else:
        N = int(steps_per_rev)
        if N < 1:
            raise ParameterError(f"steps_per_rev: expected >= 1, found {steps_per_rev}")
        ok, worst = _check(lams, t_rev / N)
        if not ok:
            need = int(math.ceil(np.max(t_rev) * wmax / RK4_LIMIT))
            raise ParameterError(
                f"steps_per_rev: {N} steps per revolution gives omega_max*dt = {worst:.3g} at "
                f"{rpm[np.argmax(t_rev)]:g} rpm (omega_max = {wmax:.4g} rad/s); RK4 is unstable above 2.78. "
                f"Expected >= {need} steps per revolution")
    dts = t_rev / N
    _, worst = _check(lams, dts)
    return StepPlan(N, dts, wmax, worst, N / order)


def step_multiple(sys: LinearSystem) -> int:
    """What an automatic steps-per-revolution count is a multiple of: the least common multiple of
    the integer mesh orders (every mesh cycle then starts on a step), 1 if that exceeds 4096."""
    orders = [int(round(o)) for o in sys.mesh_orders if abs(o - round(o)) < 1e-9 and round(o) > 0]
    mult = 1
    for o in orders:
        mult = mult * o // math.gcd(mult, o)
    return 1 if mult > 4096 else mult


def _check_speeds(rpm: np.ndarray) -> None:
    if rpm.size == 0:
        raise ParameterError("speeds_rpm: expected at least one speed, found none")
    if not np.all(np.isfinite(rpm)):
        raise ParameterError(f"speeds_rpm: expected finite speeds, found {rpm.tolist()}")
    if np.any(rpm <= 0):
        raise ParameterError(f"speeds_rpm: expected speeds > 0 rpm, found {rpm[rpm <= 0].tolist()}")


class Integrator:
    """Precomputed batched RK4 for one modal (identity-mass) system and a batch of constant speeds.

    Because every row takes ``N`` steps per input revolution, the input angle, the 1x
    excitation phases and the mesh positions at step ``k`` (and at its half step) are the
    SAME for every row: they are tabulated once per period.  The mesh state (tooth-pair
    stiffness, separation, friction sign and arms) comes from ``MeshTable.evaluate`` of
    :mod:`emacorr.sim.gear` at those positions, and the contact law
    ``F_i = k_i max(delta - e_i, 0)``, ``W = sum F_i + c delta_dot`` (damping only while a pair
    touches), ``f_i = mu sign_i F_i`` with the moments of ``gear.mesh_forces`` is applied to the
    batch with small matrix products (the equality with ``gear.mesh_forces`` is a test).
    All linear terms, the 1x forcing and the mesh compressions come from ONE batched matrix
    product per stage: ``[q, v, trig, 1] @ Big_b``.

    Not a value type: it owns preallocated work arrays.
    """

    def __init__(self, sys: LinearSystem, speeds_rpm, plan: StepPlan, *, period_revs: int = 1,
                 harmonic_split: bool = False):
        if not np.allclose(sys.M, np.eye(sys.n), atol=1e-8):
            raise ParameterError("Integrator: expected a modal system with identity mass (use model.reduce)")
        rpm = np.asarray(speeds_rpm, float).reshape(-1)
        _check_speeds(rpm)
        if len(plan.dt_s) != len(rpm):
            raise ParameterError(f"Integrator: the step plan holds {len(plan.dt_s)} speeds, expected {len(rpm)}")
        self.sys = sys
        self.rpm = rpm
        self.B = B = len(rpm)
        self.om = 2 * np.pi * rpm / 60
        self.dt = np.asarray(plan.dt_s, float)
        self.plan = plan
        N = self.N = plan.steps_per_rev
        n = self.n = sys.n
        nm = self.nm = len(sys.meshes)
        ratio = np.asarray(sys.harmonic_ratio, float)
        om2 = self.om[:, None, None] ** 2
        Pc = om2 * sys.P_imb_c[None] + sys.P_bow_c[None]
        Ps = om2 * sys.P_imb_s[None] + sys.P_bow_s[None]
        act = np.flatnonzero(np.any(Pc != 0, axis=(0, 2)) | np.any(Ps != 0, axis=(0, 2)))
        self.split = bool(harmonic_split and sys.physical is not None and len(act) > 0)
        split_parts = None
        if self.split:
            # 1x loads carried by the PHYSICAL harmonic solution (linear, mean mesh): only the
            # mesh-law remainder is integrated modally (docs/sim.md, "harmonic split")
            split_parts = [harmonic_solution_rows(sys, r) for r in rpm]
            act = np.zeros(0, int)
        na = len(act)
        # the excitation and mesh positions repeat after period_revs revolutions
        self.period = P = 2 * N * int(period_revs)           # half steps per period
        phi = 2 * np.pi * np.arange(P) / (2 * N)              # input angle at each half step
        ang = phi[:, None] * ratio[act][None, :]
        self.trig = np.ascontiguousarray(np.concatenate([np.cos(ang), np.sin(ang)], axis=1))  # (P, 2na)
        # one GEMM per stage: Y = [q, v, Omega v, trig, Omega^2 trig, 1] (B, w) @ Big (w, n + 2 nm)
        w = 3 * n + 4 * na + 1
        cols = n + 2 * nm
        Big = np.zeros((w, cols))
        Big[:n, :n] = -sys.K.T
        Big[n:2 * n, :n] = -sys.C.T
        Big[2 * n:3 * n, :n] = -sys.G.T
        o = 3 * n
        if na:
            Big[o:o + na, :n] = sys.P_bow_c[act]
            Big[o + na:o + 2 * na, :n] = sys.P_bow_s[act]
            Big[o + 2 * na:o + 3 * na, :n] = sys.P_imb_c[act]
            Big[o + 3 * na:o + 4 * na, :n] = sys.P_imb_s[act]
        Big[-1, :n] = sys.f_static
        if nm:
            H = np.stack([m.h for m in sys.meshes], axis=1)
            Big[:n, n:n + nm] = H
            Big[n:2 * n, n + nm:] = H
            Big[-1, n:n + nm] = [m.delta0 for m in sys.meshes]
            self.H = H
        else:
            self.H = np.zeros((n, 0))
        self.Big = np.ascontiguousarray(Big)
        self.Y = np.zeros((B, w))
        self.Y[:, -1] = 1.0
        self.iq = slice(0, n)
        self.iv = slice(n, 2 * n)
        self.iw = slice(2 * n, 3 * n)
        self.it = slice(o, o + 2 * na)
        self.it2 = slice(o + 2 * na, o + 4 * na)
        self.om_col = self.om[:, None].copy()
        # per half step and row: [trig, Omega^2 trig]  (P, B, 4 na)
        self.trig_rows = np.ascontiguousarray(np.concatenate(
            [np.broadcast_to(self.trig[:, None, :], (P, B, 2 * na)),
             self.trig[:, None, :] * (self.om**2)[None, :, None]], axis=2))
        self.it_all = slice(o, o + 4 * na)
        # mesh tables over the period (per half step)
        self.mesh_tabs = []
        for _j, m in enumerate(sys.meshes):
            s = np.mod(m.order * np.arange(P) / (2 * N), 1.0)
            self.mesh_tabs.append(_mesh_table(m, s))
        self.ST = np.ascontiguousarray(sys.sensor_rows.T)
        self.OT = (np.ascontiguousarray(np.concatenate([m.orbit_rows for m in sys.meshes], axis=0).T)
                   if nm else np.zeros((n, 0)))
        # harmonic-split tables per half step and row
        self.s_delta = self.s_ddot = self.s_force = self.s_acc = self.s_orb = None
        if self.split:
            hs = np.arange(P)
            phi_h = 2 * np.pi * hs / (2 * N)
            nsn = self.ST.shape[1]
            sd = np.zeros((P, B, nm))
            sdd = np.zeros((P, B, nm))
            sacc = np.zeros((P, B, nsn))
            sorb = np.zeros((P, B, 4 * nm))
            for b, parts in enumerate(split_parts):
                for r, w, dU, sU, oU in parts:
                    e = np.exp(1j * r * phi_h)                     # e^{j r phi}
                    sgn = 1.0 if r >= 0 else -1.0
                    # u = Re[U e^{j w t}] with w t = |r| phi; e^{j|r|phi} = e or conj(e)
                    ee = e if sgn > 0 else np.conj(e)
                    sd[:, b] += np.real(ee[:, None] * dU[None, :])
                    sdd[:, b] += np.real(1j * w * ee[:, None] * dU[None, :])
                    sacc[:, b] += np.real(-w * w * ee[:, None] * sU[None, :])
                    sorb[:, b] += np.real(ee[:, None] * oU[None, :])
            self.s_delta, self.s_ddot, self.s_acc, self.s_orb = sd, sdd, sacc, sorb
            # remainder forcing through each mesh: +h_q (k d1x + c d1x')
            self.s_force = np.stack([m.law.k_mean_n_per_m * sd[..., j] + m.law.damping_n_s_per_m * sdd[..., j]
                                     for j, m in enumerate(sys.meshes)], axis=2)  # (P, B, nm)
            self.HqT = np.ascontiguousarray(np.stack([m.hf for m in sys.meshes]))  # (nm, n): force rows
        self.delta0 = np.array([m.delta0 for m in sys.meshes])
        self.orbit0 = np.concatenate([m.orbit0 for m in sys.meshes]) if nm else np.zeros(0)
        # residual flexibility (condensed static coordinates, condense.py): the implicit contact law
        self.res = sys.residual if nm else None
        if self.res is not None:
            R = self.res
            self.Big[-1, n:n + nm] += R.delta_c
            self.rlaw = residual_law(R, sys.meshes)
            self.r_sens_T = np.ascontiguousarray(R.sensor.reshape(R.sensor.shape[0], 4 * nm).T)  # (4 nm, n_s)
            self.r_orb_T = np.ascontiguousarray(R.orbit.reshape(4 * nm, 4 * nm).T)
            self.G4s = np.zeros((B, nm, 4))   # stiffened generalised mesh forces of the last stage
            self.D = np.zeros((B, nm))        # compression incl. the residual part
            self.mesh_tabs = residual_tables(self.mesh_tabs, R, self.rlaw)
            self.rP_sens = self.rP_orb = self.Ls_tab = None
            if na and R.forcing is not None:
                # the 1x loads' static response: compression through Big, sensors/orbits per step
                Fd, Fs, Fo = (R.forcing[k][:, :, act] for k in ("delta", "sensor", "orbit"))  # (4, out, na)
                for fam in range(4):
                    self.Big[o + fam * na:o + (fam + 1) * na, n:n + nm] += Fd[fam].T
                self.rP_sens = np.ascontiguousarray(np.concatenate([Fs[f].T for f in range(4)], axis=0))  # (4na, n_s)
                self.rP_orb = np.ascontiguousarray(np.concatenate([Fo[f].T for f in range(4)], axis=0))
                # ... and that compression per half step, passed on to the dynamic coordinates (Ls)
                self.Ls_tab = self.trig_rows @ np.concatenate([Fd[f].T for f in range(4)], axis=0)  # (P, B, nm)
        self.q = np.zeros((B, n))
        self.v = np.zeros((B, n))
        self.step_index = 0
        self.W = np.zeros((B, nm))
        self.disp_rec = None

    def set_state(self, q, v) -> None:
        self.q = np.array(np.broadcast_to(q, (self.B, self.n)), float)
        self.v = np.array(np.broadcast_to(v, (self.B, self.n)), float)

    def _acc(self, hidx: int) -> np.ndarray:
        """Acceleration for the stage whose (q, v) are already in ``self.Y``; ``hidx`` = half-step index."""
        return self._acc_y(self.Y, hidx)

    def _acc_y(self, Y: np.ndarray, hidx: int, want_w: bool = False) -> np.ndarray:
        """Acceleration for the stage whose (q, v) are in the work array ``Y`` (B, w)."""
        Y[:, self.it_all] = self.trig_rows[hidx]
        np.multiply(self.om_col, Y[:, self.iv], out=Y[:, self.iw])
        Z = Y @ self.Big
        n, nm = self.n, self.nm
        a = Z[:, :n]
        if self.split:
            Z[:, n:n + nm] += self.s_delta[hidx]
            Z[:, n + nm:] += self.s_ddot[hidx]
        if self.res is not None:
            return self._acc_res(Z, a, hidx)
        if self.split:
            a += self.s_force[hidx] @ self.HqT
        for j, tab in enumerate(self.mesh_tabs):
            W, G = _tab_forces(tab, hidx, Z[:, n + j], Z[:, n + nm + j])
            if tab.linear:
                a -= W[:, None] * tab.h
            else:
                a += G @ tab.Map
            if want_w:
                self.W[:, j] = W
        return a

    def _acc_res(self, Z: np.ndarray, a: np.ndarray, hidx: int) -> np.ndarray:
        """Mesh forces with residual flexibility (:func:`~emacorr.sim.mesh_tables.residual_mesh_forces`)."""
        n, nm = self.n, self.nm
        sd, sf = (self.s_ddot[hidx], self.s_force[hidx]) if self.split else (None, None)
        Ls = self.Ls_tab[hidx] if self.Ls_tab is not None else None
        return residual_mesh_forces(self.rlaw, self.mesh_tabs, hidx, Z[:, n:n + nm], Z[:, n + nm:], a, self.G4s, self.D,
                                    self.W, sd, sf, Ls)

    def run(self, n_steps: int, *, record: bool = True):
        """Advance ``n_steps`` steps; records (taken at the start of each step):
        sensor acceleration (n, B, n_s), gear-centre orbits (n, B, 4 n_mesh),
        mesh compression delta (n, B, n_mesh), mesh normal force W (n, B, n_mesh)."""
        B, _n = self.B, self.n
        nrec = n_steps if record else 0
        acc_rec = np.empty((nrec, B, self.ST.shape[1]))
        res = self.res is not None
        self.disp_rec = np.empty((nrec, B, self.ST.shape[1])) if res else None
        orb_rec = np.empty((nrec, B, self.OT.shape[1]))
        del_rec = np.empty((nrec, B, self.nm))
        w_rec = np.empty((nrec, B, self.nm))
        q, v = self.q, self.v
        dt = self.dt[:, None]
        h2 = 0.5 * dt
        h6 = dt / 6.0
        Ys = self._work()
        (Y1, Y1q, Y1v), (Y2, Y2q, Y2v), (Y3, Y3q, Y3v), (Y4, Y4q, Y4v) = Ys
        P = self.period
        k = self.step_index
        acc_fn = self._acc_y
        ST, OT, H, d0, o0 = self.ST, self.OT, self.H, self.delta0, self.orbit0
        for i in range(n_steps):
            h0 = (2 * k) % P
            h1 = h0 + 1
            h2i = (h0 + 2) % P
            Y1q[...] = q
            Y1v[...] = v
            a1 = acc_fn(Y1, h0, record)
            if record:
                acc_rec[i] = a1 @ ST
                orb_rec[i] = q @ OT + o0
                del_rec[i] = q @ H + d0
                w_rec[i] = self.W
                self._record_extras(i, h0, acc_rec, orb_rec, del_rec)
            np.multiply(v, h2, out=Y2q)
            Y2q += q
            np.multiply(a1, h2, out=Y2v)
            Y2v += v
            a2 = acc_fn(Y2, h1)
            np.multiply(Y2v, h2, out=Y3q)
            Y3q += q
            np.multiply(a2, h2, out=Y3v)
            Y3v += v
            a3 = acc_fn(Y3, h1)
            np.multiply(Y3v, dt, out=Y4q)
            Y4q += q
            np.multiply(a3, dt, out=Y4v)
            Y4v += v
            a4 = acc_fn(Y4, h2i)
            # q += dt/6 (v + 2 v2 + 2 v3 + v4);  v += dt/6 (a1 + 2 a2 + 2 a3 + a4)
            s1 = Y2v + Y3v
            s1 *= 2.0
            s1 += v
            s1 += Y4v
            s1 *= h6
            q = q + s1
            a2 += a3
            a2 *= 2.0
            a2 += a1
            a2 += a4
            a2 *= h6
            v = v + a2
            k += 1
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise SolverError("RK4 integration diverged (NaN/inf in the state); the step or the model is unstable")
        self.q, self.v = q, v
        self.step_index = k
        return acc_rec, orb_rec, del_rec, w_rec

    def _record_extras(self, i: int, h0: int, acc_rec, orb_rec, del_rec) -> None:
        """What row ``i`` of the records (taken at half step ``h0``) gains beyond the modal state: the
        harmonic split's 1x response, and with residual flexibility the static coordinates'
        sensor displacements and orbits (from the stage's generalised mesh forces and the 1x loads)
        and the compression with its residual part."""
        if self.split:
            acc_rec[i] += self.s_acc[h0]
            orb_rec[i] += self.s_orb[h0]
            if self.res is None:          # with the residual, the compression is D (below)
                del_rec[i] += self.s_delta[h0]
        if self.res is not None:
            g4 = self.G4s.reshape(self.B, -1)
            self.disp_rec[i] = g4 @ self.r_sens_T
            orb_rec[i] += g4 @ self.r_orb_T
            del_rec[i] = self.D
            if self.rP_sens is not None:
                tr = self.trig_rows[h0]
                self.disp_rec[i] += tr @ self.rP_sens
                orb_rec[i] += tr @ self.rP_orb

    def _work(self):
        if getattr(self, "_ws", None) is None:
            ws = []
            for _ in range(4):
                Y = self.Y.copy()
                ws.append((Y, Y[:, self.iq], Y[:, self.iv]))
            self._ws = ws
        return self._ws

    @property
    def time_s(self) -> np.ndarray:
        return self.step_index * self.dt


def harmonic_solution_rows(msys: LinearSystem, rpm: float):
    """1x harmonic solution of the PHYSICAL system behind a modal one, reduced to what the split
    needs: per shaft ``(ratio, w, h.U per mesh, sensor rows @ U, orbit rows @ U)``."""
    from .harmonic import harmonic_parts

    ps = msys.physical
    out = []
    for _, r, w, U in harmonic_parts(ps, rpm):
        dU = np.array([m.h @ U for m in ps.meshes])
        sU = ps.sensor_rows @ U
        oU = np.concatenate([m.orbit_rows @ U for m in ps.meshes]) if ps.meshes else np.zeros(0, complex)
        out.append((r, w, dU, sU, oU))
    return out
