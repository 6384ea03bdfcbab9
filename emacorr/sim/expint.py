"""Exponential time differencing (ETDRK4) in modal coordinates, many speeds at once.

Why: the fixed-step RK4 of :mod:`emacorr.sim.integrate` must keep ``omega dt`` of the
highest retained mode inside its stability region, so the converged bases of issue #13
(rotor modes to 12 kHz, casing modes to 8.4 kHz) set its step, not the mesh period.  Here
the linear part of the equations of motion is integrated exactly and only the mesh-law
remainder is treated explicitly, so the step follows the mesh period again.

Method.  Per speed ``Omega_b`` the first-order system is ``y' = A_b y + F c(t, y)`` with
``y = (q, v)``, ``A_b = [[0, I], [-K, -(C + Omega_b G)]]`` (identity modal mass; ``K`` holds
the mean mesh stiffness the residual coordinates were condensed with, condense.py), and the
remainder ``F c``: the static load, the 1x loads, and per mesh the generalised forces
``G4 = [-W + k_m (D - ...), F_f, M_d, M_n]`` of the implicit contact law
(:func:`~emacorr.sim.mesh_tables.residual_mesh_forces`) on the rows ``Map``.  ``A_b`` is
diagonalised once, ``y = V_b z``, and the fourth-order exponential Runge-Kutta scheme of
Cox & Matthews (2002, J. Comput. Phys. 176, 430-455, "ETDRK4"), with the phi-functions
evaluated by Taylor series near zero as Kassam & Trefethen (2005, SIAM J. Sci. Comput. 26,
1214-1233) discuss, advances ``z``.  Its stages sit at ``t``, ``t + h/2``, ``t + h/2``,
``t + h``, the same half steps as RK4, so the tabulated excitation and mesh states are shared.

The explicit part still has a stability limit, but only through what the mesh law adds
beyond the mean stiffness: with contact loss (``k = 0``) and at the largest tooth-pair
stiffness.  :func:`plan_exponential` bounds ``omega_N dt`` with
``omega_N^2 = max |k_eff - k_mean| h.h`` (``h`` the modal mesh row, ``k_eff`` the series
stiffness of the teeth and the residual compliance) by the RK4 limit times the safety factor.

Only systems whose meshes carry residual flexibility (the default, ``reduce`` with the rotor
residual) or that have no mesh use this integrator; others keep RK4 (:mod:`emacorr.sim.integrate`).
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from ..errors import ParameterError, SolverError
from .integrate import RK4_LIMIT, Integrator, StepPlan, _check_speeds, step_multiple
from .mesh_tables import residual_mesh_forces
from .system import LinearSystem

__all__ = ["ExponentialIntegrator", "amplification_radius", "etdrk4_coefficients", "exponential_supported",
           "phi_functions", "plan_exponential"]

SERIES_RADIUS = 1.0     # |z| below which the phi-functions are summed as Taylor series
SERIES_TERMS = 30
RIGID_BAND = 1e-3       # amplification eigenvalues this close to 1: rigid-body motions (amplification_radius)


def phi_functions(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``phi_1, phi_2, phi_3`` of ``z`` (any shape, complex): ``phi_k(z) = sum_j z^j / (j + k)!``."""
    z = np.asarray(z, complex)
    small = np.abs(z) < SERIES_RADIUS
    zs = np.where(small, z, 0.0)
    zb = np.where(small, 1.0, z)
    out = []
    ez = np.exp(zb)
    for k in (1, 2, 3):
        # series: sum_j zs^j / (j + k)!
        term = np.full_like(zs, 1.0 / math.factorial(k))
        acc = term.copy()
        for j in range(1, SERIES_TERMS):
            term = term * zs / (j + k)
            acc = acc + term
        # direct: (e^z - sum_{j<k} z^j / j!) / z^k
        head = sum(zb**j / math.factorial(j) for j in range(k))
        direct = (ez - head) / zb**k
        out.append(np.where(small, acc, direct))
    return out[0], out[1], out[2]


def exponential_supported(sys: LinearSystem) -> bool:
    """True when every mesh carries residual flexibility (or there is no mesh)."""
    return len(sys.meshes) == 0 or sys.residual is not None


def etdrk4_coefficients(lam: np.ndarray, h: float) -> np.ndarray:
    """``(E, E2, Q, f1, f2, f3)`` of Cox & Matthews' ETDRK4 for eigenvalues ``lam`` and step ``h``:
    ``E = e^{h lam}``, ``E2 = e^{h lam / 2}``, ``Q = h/2 phi_1(h lam / 2)``,
    ``f1 = h (phi_1 - 3 phi_2 + 4 phi_3)``, ``f2 = h (phi_2 - 2 phi_3)``, ``f3 = h (4 phi_3 - phi_2)``."""
    z = np.asarray(lam, complex) * h
    p1, p2, p3 = phi_functions(z)
    q1, _, _ = phi_functions(z / 2)
    return np.stack([np.exp(z), np.exp(z / 2), 0.5 * h * q1, h * (p1 - 3 * p2 + 4 * p3), h * (p2 - 2 * p3),
                     h * (4 * p3 - p2)])


def _modal_parts(K: np.ndarray, C: np.ndarray, *, halve: bool = True):
    """Eigen-decomposition of ``A = [[0, I], [-K, -C]]``: ``(lam, Vw, Vinv)`` with ``y = Re(Vw z)``,
    ``z = Vinv y``.  The state is real, so of each conjugate pair only the eigenvalue with
    ``Im > 0`` is kept and its column doubled (``halve``); real eigenvalues are kept once."""
    n = K.shape[0]
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -K
    A[n:, n:] = -C
    lam, V = np.linalg.eig(A)
    Vinv = np.linalg.inv(V)
    if not (np.all(np.isfinite(V)) and np.all(np.isfinite(Vinv))):  # pragma: no cover - defective matrix
        raise SolverError("ExponentialIntegrator: the linear part of the system is not diagonalisable")
    if not halve:
        return lam, V, Vinv
    tol = 1e-9 * max(float(np.max(np.abs(lam))), 1.0)
    pos = np.flatnonzero(lam.imag > tol)
    neg = np.flatnonzero(lam.imag < -tol)
    real = np.flatnonzero(np.abs(lam.imag) <= tol)
    if len(pos) != len(neg):  # pragma: no cover - not a real matrix's spectrum
        return lam, V, Vinv
    keep = np.concatenate([pos, real])
    w = np.concatenate([np.full(len(pos), 2.0), np.ones(len(real))])
    return lam[keep], V[:, keep] * w[None, :], Vinv[keep]


def _mean_mesh_stiffness(sys: LinearSystem) -> np.ndarray:
    """``sum_m k_m h_m h_m^T``: the mean mesh stiffness of the dynamic coordinates, moved into the
    exactly integrated linear part (the condensed ``K`` leaves it to the mesh law, condense.py)."""
    Km = np.zeros((sys.n, sys.n))
    if sys.meshes:
        for km, m in zip(sys.residual.k_mean, sys.meshes):
            Km += float(km) * np.outer(m.hf, m.h)
    return Km


def _stiffness_states(m) -> tuple[float, ...]:
    """The extreme tooth stiffnesses of mesh ``m``'s law: contact loss and the stiffest state for a
    tooth mesh; a linear mesh (constant stiffness, never out of contact) has only its own."""
    from .meshlink import LinearMesh

    if isinstance(m.law, LinearMesh):
        return (float(m.law.stiffness_n_per_m),)
    return (0.0, float(m.law.k_max_n_per_m))


def _explicit_omega(sys: LinearSystem) -> float:
    """``omega_N`` of the module docstring (rad/s): the largest frequency the mesh-law remainder adds.

    With the residual law ``a0 D + gam W = b`` (mesh_tables) and a tooth stiffness ``k``, the
    remainder's stiffness along ``h`` is ``(k - k_m) / (a0 + gam k)``: ``k_m / a0`` at contact loss,
    ``(k_max - k_m) / (a0 + gam k_max)`` at the stiffest state."""
    if not sys.meshes:
        return 0.0
    R = sys.residual
    w2 = 0.0
    for j, m in enumerate(sys.meshes):
        km = float(R.k_mean[j])
        gam = float(R.delta[j, j, 0])
        a0 = 1.0 - gam * km
        dk = max(abs((k - km) / (a0 + gam * k)) for k in _stiffness_states(m))
        w2 = max(w2, dk * float(np.linalg.norm(m.hf) * np.linalg.norm(m.h)))
    return math.sqrt(w2)


_F_MAX: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _linear_frequency_max(sys: LinearSystem) -> float:
    """The highest undamped natural frequency (Hz) of the exactly integrated linear part, plus 5 %
    for the gyroscopic spread at speed and the damping (cached per system)."""
    if sys not in _F_MAX:
        ev = np.linalg.eigvals(sys.K + _mean_mesh_stiffness(sys))
        _F_MAX[sys] = 1.05 * math.sqrt(max(float(np.max(ev.real)), 0.0)) / (2 * np.pi)
    return _F_MAX[sys]


def amplification_radius(sys: LinearSystem, rpm: float, steps_per_rev: int) -> float:
    """Spectral radius of one ETDRK4 step on the system linearised about each extreme mesh state
    (every mesh at contact loss, ``k = 0``, and every mesh at its largest stiffness ``k_max``, with
    the mesh damping while in contact), at ``rpm`` and ``steps_per_rev``; the larger of the two.
    The remainder's stiffness along ``h`` is ``(k_m - k) / (a0 + gam k)`` (:func:`_explicit_omega`).
    Eigenvalues within ``RIGID_BAND`` of 1 are the images of rigid-body motions (``|lambda h| <
    1e-3``; a mode with any frequency or damping above that lies farther from 1) and are not counted."""
    n = sys.n
    w = 2 * np.pi * float(rpm) / 60
    h = 60.0 / float(rpm) / int(steps_per_rev)
    lam, V, Vinv = _modal_parts(sys.K + _mean_mesh_stiffness(sys), sys.C + w * sys.G, halve=False)
    E, E2, Q, f1, f2, f3 = (np.diag(c) for c in etdrk4_coefficients(lam, h))
    worst = 0.0
    R = sys.residual
    for state in (0, -1):
        J = np.zeros((2 * n, 2 * n))
        for j, m in enumerate(sys.meshes):
            km = float(R.k_mean[j])
            gam = float(R.delta[j, j, 0])
            a0 = 1.0 - gam * km
            k = _stiffness_states(m)[state]
            hh = np.outer(m.hf, m.h)
            J[n:, :n] += (km - k) / (a0 + gam * k) * hh
            if k > 0:
                J[n:, n:] -= float(m.law.damping_n_s_per_m) / (a0 + gam * k) * hh
        Jz = Vinv @ J @ V
        a = E2 + Q @ Jz
        b = E2 + Q @ (Jz @ a)
        c = E2 @ a + Q @ (2.0 * Jz @ b - Jz)
        M = E + f1 @ Jz + 2.0 * f2 @ (Jz @ (a + b)) + f3 @ (Jz @ c)
        ev = np.linalg.eigvals(M)
        # rigid-body motions (free rotation at contact loss) map to eigenvalues at 1, where a
        # Jordan block splits by rounding into 1 +- 1e-4: they are left out
        ev = ev[np.abs(ev - 1.0) > RIGID_BAND]
        if len(ev):
            worst = max(worst, float(np.max(np.abs(ev))))
    return worst


STABLE_RADIUS = 1.0 + 1e-9
MIN_USER_STEPS_PER_MESH_CYCLE = 16   # a user steps_per_rev below this (or below a mode's period) is refused


def plan_exponential(sys: LinearSystem, speeds_rpm, *, steps_per_rev: int | None = None,
                     min_steps_per_mesh_cycle: int = 40, safety: float = 0.9, verify: bool = True) -> StepPlan:
    """The step plan of a batch for :class:`ExponentialIntegrator`: the mesh-period criterion of
    :func:`~emacorr.sim.integrate.plan_steps`, and ``omega_N dt <= 2.78 safety`` (module docstring)
    confirmed by :func:`amplification_radius` <= 1 at the slowest speed (``N`` raised by 5 % until it is).
    ``verify=False`` skips that confirmation (0.1-0.3 s per check): the estimate the sweep uses to
    split its speeds into groups, whose final plans are verified."""
    if not exponential_supported(sys):
        raise ParameterError("plan_exponential: the system's meshes carry no residual flexibility; use plan_steps (RK4)")
    rpm = np.asarray(speeds_rpm, float).reshape(-1)
    _check_speeds(rpm)
    t_rev = 60.0 / rpm
    slow = float(np.min(rpm))
    order = float(np.max(sys.mesh_orders)) if len(sys.meshes) else 1.0
    wN = _explicit_omega(sys)
    n_stab = int(math.ceil(np.max(t_rev) * wN / (RK4_LIMIT * safety))) if wN > 0 else 1
    # no retained mode's period shorter than the step (where e^{lam h} returns to 1 the explicit
    # coupling can resonate, and the mesh law is sampled too coarsely for the modes it drives)
    f_max = _linear_frequency_max(sys)
    n_res = int(math.ceil(np.max(t_rev) * f_max))
    if steps_per_rev is None:
        mult = step_multiple(sys)
        N = max(int(math.ceil(min_steps_per_mesh_cycle * order)), n_stab, n_res, 8)
        N = int(math.ceil(N / mult) * mult)
        if sys.meshes and verify:
            for _ in range(100):
                if amplification_radius(sys, slow, N) <= STABLE_RADIUS:
                    break
                N = int(math.ceil(N * 1.05 / mult) * mult)
            else:  # pragma: no cover
                raise SolverError("plan_exponential: no stable ETDRK4 step found")
    else:
        if isinstance(steps_per_rev, bool) or not isinstance(steps_per_rev, (int, np.integer)) or steps_per_rev < 1:
            raise ParameterError(f"steps_per_rev: expected an integer >= 1, found {steps_per_rev!r}")
        N = int(steps_per_rev)
        floor = max(n_res, int(math.ceil(MIN_USER_STEPS_PER_MESH_CYCLE * order)))
        if floor > N:
            raise ParameterError(
                f"steps_per_rev: {N} steps per revolution is too coarse for ETDRK4 at {slow:g} rpm: the step "
                f"({np.max(t_rev) / N * 1e6:.4g} us) must not exceed the period of the highest retained mode "
                f"({f_max:.5g} Hz) and must give at least {MIN_USER_STEPS_PER_MESH_CYCLE} steps per mesh cycle; "
                f"expected >= {floor} steps per revolution (leave steps_per_rev unset for the automatic plan)")
        r = amplification_radius(sys, slow, N) if (sys.meshes and verify) else 0.0
        if r > STABLE_RADIUS:
            need = plan_exponential(sys, [slow], min_steps_per_mesh_cycle=1, safety=1.0).steps_per_rev
            raise ParameterError(
                f"steps_per_rev: {N} steps per revolution makes the ETDRK4 step unstable at {slow:g} rpm "
                f"(amplification {r:.4g} > 1 with the mesh law at contact loss or at its stiffest; "
                f"omega_N = {wN:.4g} rad/s); expected >= {need} steps per revolution")
    dts = t_rev / N
    return StepPlan(N, dts, wN, float(np.max(dts) * wN), N / order)


class ExponentialIntegrator(Integrator):
    """ETDRK4 (module docstring) on the tables of :class:`~emacorr.sim.integrate.Integrator`;
    same constructor, ``set_state``/``run`` interface and records.  Not a value type."""

    def __init__(self, sys: LinearSystem, speeds_rpm, plan: StepPlan, *, period_revs: int = 1,
                 harmonic_split: bool = False):
        if not exponential_supported(sys):
            raise ParameterError("ExponentialIntegrator: the system's meshes carry no residual flexibility; use Integrator")
        super().__init__(sys, speeds_rpm, plan, period_revs=period_revs, harmonic_split=harmonic_split)
        n, nm, B = self.n, self.nm, self.B
        Big = self.Big
        o = 3 * n
        na4 = self.it_all.stop - self.it_all.start
        # the remainder's force basis (n, k): static load, the 1x loads' rows, the mesh rows
        cols = [Big[-1, :n]] + [Big[o + i, :n] for i in range(na4)]
        cols += [tab.Map[r] for tab in self.mesh_tabs for r in range(4)]
        F = np.stack(cols, axis=1)
        self.k0 = 1 + na4
        k = F.shape[1]
        # constant and 1x parts of the compressions, per half step (P, B, nm)
        self.Lc = self.trig_rows @ Big[self.it_all, n:n + nm] + Big[-1, n:n + nm]
        H = self.H
        ns = self.ST.shape[1]
        no = self.OT.shape[1]
        Kl = sys.K + _mean_mesh_stiffness(sys)
        self.km = np.asarray(sys.residual.k_mean, float) if nm else np.zeros(0)
        parts = [_modal_parts(Kl, sys.C + w * sys.G) for w in self.om]
        m2 = max(len(p[0]) for p in parts)
        if any(len(p[0]) != m2 for p in parts):
            # the conjugate halving kept different counts at different speeds: keep every eigenvalue
            parts = [_modal_parts(Kl, sys.C + w * sys.G, halve=False) for w in self.om]
            m2 = 2 * n
        self.WF = np.empty((B, m2, k), complex)
        self.OUT = np.empty((B, 2 * nm + ns + no, m2), complex)
        self.Vw = np.empty((B, 2 * n, m2), complex)
        self.Vinv = np.empty((B, m2, 2 * n), complex)
        coef = np.empty((6, B, m2), complex)
        for b, (lam, Vw, Vinv) in enumerate(parts):
            self.Vw[b], self.Vinv[b] = Vw, Vinv
            self.WF[b] = Vinv[:, n:] @ F
            self.OUT[b, :nm] = H.T @ Vw[:n]
            self.OUT[b, nm:2 * nm] = H.T @ Vw[n:]
            self.OUT[b, 2 * nm:2 * nm + ns] = self.ST.T @ (Vw[n:] * lam[None, :])
            self.OUT[b, 2 * nm + ns:] = self.OT.T @ Vw[:n]
            coef[:, b] = etdrk4_coefficients(lam, self.dt[b])
        self.E, self.E2, self.Q, self.f1, self.f2, self.f3 = coef
        self.FS = np.ascontiguousarray(F.T @ self.ST)      # (k, ns): forces straight to sensor accelerations
        self.c = np.zeros((B, k))
        self.c[:, 0] = 1.0
        self.cm = self.c[:, self.k0:].reshape(B, nm, 4) if nm else None
        if nm:
            assert np.shares_memory(self.cm, self.c)
        self.z = np.zeros((B, m2), complex)

    def set_state(self, q, v) -> None:
        super().set_state(q, v)
        y = np.concatenate([self.q, self.v], axis=1)
        self.z = np.matmul(self.Vinv, y[:, :, None].astype(complex))[:, :, 0]

    def _forces(self, z: np.ndarray, hidx: int) -> np.ndarray:
        """The remainder in modal coordinates ``V^-1 F c`` (B, 2n) at state ``z``, half step ``hidx``."""
        nm = self.nm
        c = self.c
        c[:, 1:self.k0] = self.trig_rows[hidx]
        if nm:
            LL = np.matmul(self.OUT[:, :2 * nm], z[:, :, None])[:, :, 0].real
            L = LL[:, :nm] + self.Lc[hidx]
            Ld = LL[:, nm:]
            sd = sf = None
            if self.split:
                L += self.s_delta[hidx]
                Ld += self.s_ddot[hidx]
                sd, sf = self.s_ddot[hidx], self.s_force[hidx]
            Ls = self.Ls_tab[hidx] if self.Ls_tab is not None else None
            residual_mesh_forces(self.rlaw, self.mesh_tabs, hidx, L, Ld, None, self.G4s, self.D, self.W, sd, sf, Ls,
                                 coeffs=self.cm)
            self.cm[:, :, 0] += self.km * LL[:, :nm]   # the mean stiffness is in the linear part
        return np.matmul(self.WF, c[:, :, None])[:, :, 0]

    def run(self, n_steps: int, *, record: bool = True):
        """Advance ``n_steps`` steps; the records of :meth:`Integrator.run`."""
        B, nm = self.B, self.nm
        ns = self.ST.shape[1]
        nrec = n_steps if record else 0
        acc_rec = np.empty((nrec, B, ns))
        res = self.res is not None
        self.disp_rec = np.empty((nrec, B, ns)) if res else None
        orb_rec = np.empty((nrec, B, self.OT.shape[1]))
        del_rec = np.empty((nrec, B, nm))
        w_rec = np.empty((nrec, B, nm))
        P = self.period
        k = self.step_index
        E, E2, Q, f1, f2, f3 = self.E, self.E2, self.Q, self.f1, self.f2, self.f3
        OUTr = self.OUT[:, 2 * nm:]
        z = self.z
        for i in range(n_steps):
            h0 = (2 * k) % P
            h1 = h0 + 1
            h2i = (h0 + 2) % P
            Nu = self._forces(z, h0)
            if record:
                out = np.matmul(OUTr, z[:, :, None])[:, :, 0].real
                acc_rec[i] = out[:, :ns] + self.c @ self.FS
                orb_rec[i] = out[:, ns:] + self.orbit0
                w_rec[i] = self.W
                self._record_extras(i, h0, acc_rec, orb_rec, del_rec)
            Ez = E2 * z
            a = Ez + Q * Nu
            Na = self._forces(a, h1)
            b = Ez + Q * Na
            Nb = self._forces(b, h1)
            c = E2 * a + Q * (2.0 * Nb - Nu)
            Nc = self._forces(c, h2i)
            z = E * z + f1 * Nu + 2.0 * f2 * (Na + Nb) + f3 * Nc
            k += 1
        if not np.all(np.isfinite(z)):
            raise SolverError("ETDRK4 integration diverged (NaN/inf in the state); the step or the model is unstable")
        self.z = z
        y = np.matmul(self.Vw, z[:, :, None])[:, :, 0].real
        self.q, self.v = y[:, :self.n].copy(), y[:, self.n:].copy()
        self.step_index = k
        return acc_rec, orb_rec, del_rec, w_rec
