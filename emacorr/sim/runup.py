"""Run-ups and run-downs: linear speed ramps through the speed range, RK4 at a fixed step,
several ramps in one batched time loop.

``Omega(t) = Omega_0 + alpha t``, input angle ``phi = Omega_0 t + alpha t^2 / 2``.  The
equations gain the angular-acceleration term of Eq. 1, ``alpha G q`` (G per unit input
speed, as in the gyroscopic term ``Omega(t) G q'``), and the imbalance its tangential part
``-m e theta_s'' (-sin, cos)`` (the mass's inertia resists the acceleration), and the
drive train its inertia torque: the coordinates are measured from the nominal rotation
``theta_s = r_s phi`` of every shaft (and of the motor and dynamometer inertias), whose angular
acceleration ``alpha r_s`` enters as the d'Alembert load ``-alpha M rho`` (``rho`` the nominal
rotation per unit input angle, :func:`inertia_load`): ``J alpha`` per inertia, carried by the
input coupling and, on the load side, by the mesh.

The mesh positions differ from step to step in a way that is not periodic, so the tooth-pair
states are looked up (``MeshTable.evaluate``) at every stage, one row per ramp, and the contact
law of :mod:`emacorr.sim.mesh_tables` is applied to them -- the same functions as the
constant-speed integrator (:mod:`emacorr.sim.integrate`) applies to its tabulated states.  So is
residual flexibility (the condensed static coordinates of :mod:`emacorr.sim.condense`): the
implicit contact law per stage, the static response to the 1x loads (with the ramp's tangential
imbalance part) and to the inertia load (``ResidualMaps.load_delta``, constant along a ramp) in
the compressions, and the sensor displacement of the static coordinates, whose acceleration is
its second time derivative -- by finite differences (5 points, relative error ``(w dt)^4 / 90``:
2e-4 at the 2nd mesh harmonic with 40 steps per mesh cycle), a ramp not being periodic.

Batches (:func:`run_ups`): every ramp is a row of the state ``(q, v)`` (B, n) and keeps ITS OWN
step (the one :func:`run_up` would take for it alone: stable at its top speed, at least
``min_steps_per_mesh_cycle`` per mesh cycle there), so a batch returns, ramp by ramp, the
single-ramp results; rows are dropped from the batch as their ramps end.  A common ``dt_s`` may
be given instead.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .._blas import blas_threads
from .._validate import integer_at_least
from ..errors import ParameterError, SolverError
from .harmonic import static_solution
from .integrate import RK4_LIMIT, _check, speed_eigenvalues
from .mesh_tables import _at_positions, _mesh_table, _tab_forces, _with_residual, residual_law, residual_mesh_forces
from .system import LinearSystem

__all__ = ["Ramp", "RunUpResult", "inertia_load", "run_up", "run_ups"]

_ALL = slice(None)   # mesh-table rows: one state per row of the batch


def _physical_inertia_load(msys: LinearSystem) -> np.ndarray:
    """(n_physical,) ``-M rho`` in the physical model behind ``msys``."""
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
    return -(ps.M @ rho)


def inertia_load(msys: LinearSystem) -> np.ndarray:
    """(n,) generalised load per unit input angular acceleration: ``-T^T M rho`` with ``rho`` the
    nominal rigid rotation per unit input angle (each shaft's torsional DOFs its signed speed
    ratio, the motor and dynamometer inertias those of the input and load shafts) in the physical
    model behind ``msys``."""
    f = _physical_inertia_load(msys)
    return f @ msys.T if msys.T is not None else f


@dataclass(frozen=True)
class Ramp:
    """A linear speed ramp from ``rpm_start`` to ``rpm_end`` over ``duration_s`` (a run-down when
    ``rpm_end < rpm_start``)."""

    rpm_start: float
    rpm_end: float
    duration_s: float

    def __post_init__(self) -> None:
        for name in ("rpm_start", "rpm_end"):
            x = float(getattr(self, name))
            if not (np.isfinite(x) and x > 0):
                raise ParameterError(f"{name}: expected a speed > 0 rpm, found {x}")
        if not (np.isfinite(self.duration_s) and self.duration_s > 0):
            raise ParameterError(f"duration_s: expected > 0 s, found {self.duration_s}")


@dataclass(frozen=True, eq=False)
class RunUpResult:
    time_s: np.ndarray
    speed_rpm: np.ndarray
    sensor_names: tuple[str, ...]
    sensor_acc_m_s2: np.ndarray   # (n_s, n)
    mesh_delta_m: np.ndarray      # (n_m, n) compression (with the residual part, if any)
    mesh_force_n: np.ndarray      # (n_m, n)
    dt_s: float
    elapsed_s: float              # wall time of the whole batch the ramp was integrated in
    n_steps: int = 0              # RK4 steps of this ramp
    batch_size: int = 1           # ramps integrated together


def run_up(msys: LinearSystem, rpm_start: float, rpm_end: float, duration_s: float, *,
           min_steps_per_mesh_cycle: int = 40, safety: float = 0.9, dt_s: float | None = None,
           record_every: int = 1) -> RunUpResult:
    """Integrate a linear speed ramp from ``rpm_start`` to ``rpm_end`` over ``duration_s`` (a run-down
    when ``rpm_end < rpm_start``): :func:`run_ups` with one ramp."""
    return run_ups(msys, [Ramp(rpm_start, rpm_end, duration_s)], min_steps_per_mesh_cycle=min_steps_per_mesh_cycle,
                   safety=safety, dt_s=dt_s, record_every=record_every)[0]


def run_ups(msys: LinearSystem, ramps, *, min_steps_per_mesh_cycle: int = 40, safety: float = 0.9,
            dt_s=None, record_every: int = 1) -> list[RunUpResult]:
    """Integrate several ramps (``Ramp`` or ``(rpm_start, rpm_end, duration_s)``) in one batched time
    loop; one :class:`RunUpResult` per ramp, in order.  ``dt_s``: None (each ramp its own step, the
    one :func:`run_up` takes), one step for all, or one per ramp."""
    rs = [r if isinstance(r, Ramp) else Ramp(*r) for r in ramps]
    if not rs:
        raise ParameterError("ramps: expected at least one ramp, found none")
    if not np.allclose(msys.M, np.eye(msys.n), atol=1e-8):
        raise ParameterError("run_up: expected a modal system with identity mass (use model.reduce)")
    if msys.residual is not None and msys.meshes and msys.residual.load_delta is None:
        raise ParameterError("run_up: the system's residual flexibility lacks the static-load map (load_delta); "
                             "reduce it again with this version of model.reduce")
    integer_at_least("record_every", record_every, 1)
    # (outside review: safety 5 took five times the stable RK4 step and returned 1e55 m/s^2 silently)
    if not (isinstance(safety, (int, float, np.floating)) and np.isfinite(safety) and 0 < safety <= 1):
        raise ParameterError(f"safety: expected a fraction of the RK4 stability limit in (0, 1], found {safety!r}")
    integer_at_least("min_steps_per_mesh_cycle", min_steps_per_mesh_cycle, 1)
    if dt_s is None or np.ndim(dt_s) == 0:
        dts = [dt_s] * len(rs)
    else:
        dts = list(dt_s)
        if len(dts) != len(rs):
            raise ParameterError(f"dt_s: expected one step or {len(rs)} (one per ramp), found {len(dts)}")
    with blas_threads(1):
        return _run_ups(msys, rs, min_steps_per_mesh_cycle, safety, dts, int(record_every))


def _ramp_step(msys, r: Ramp, nmin, safety, dt_user, lams) -> float:
    """The ramp's step: stable at its top and bottom speeds and ``nmin`` per mesh cycle at the top."""
    rmax = max(r.rpm_start, r.rpm_end)
    wmax = max(float(np.max(np.abs(l))) for l in lams)
    if dt_user is None:
        order = float(np.max(msys.mesh_orders)) if len(msys.meshes) else 1.0
        return min(60.0 / (rmax * order * nmin), RK4_LIMIT * safety / wmax)
    dt = float(dt_user)
    if not (np.isfinite(dt) and dt > 0):
        raise ParameterError(f"dt_s: expected a step > 0 s, found {dt_user}")
    ok, worst = _check(lams, np.array([dt] * len(lams)))
    if not ok:
        raise ParameterError(f"dt_s: {dt:g} s gives omega_max*dt = {worst:.3g} > 2.78 (omega_max = {wmax:.4g} "
                             f"rad/s): unstable RK4 step; expected dt_s <= {RK4_LIMIT / wmax:.3g} s")
    return dt


def _run_ups(msys, rs, nmin, safety, dts, every):
    t_start = time.perf_counter()
    speeds = sorted({x for r in rs for x in (float(r.rpm_start), float(r.rpm_end))})
    lam = dict(zip(speeds, speed_eigenvalues(msys, speeds)))
    dt = np.array([_ramp_step(msys, r, nmin, safety, d, [lam[max(r.rpm_start, r.rpm_end)], lam[min(r.rpm_start, r.rpm_end)]])
                   for r, d in zip(rs, dts)])
    short = [(r, d) for r, d in zip(rs, dt) if r.duration_s < 2 * d]
    if short:
        r, d = short[0]
        raise ParameterError(f"duration_s: {r.duration_s:g} s is shorter than two time steps ({d:.3g} s each) of the "
                             f"ramp {r.rpm_start:g} -> {r.rpm_end:g} rpm; expected a longer ramp")
    w0 = np.array([2 * np.pi * r.rpm_start / 60 for r in rs])
    alpha = np.array([2 * np.pi * (r.rpm_end - r.rpm_start) / 60 / r.duration_s for r in rs])
    n_steps = np.array([int(math.ceil(r.duration_s / d)) for r, d in zip(rs, dt)])
    batch = _RampBatch(msys, w0, alpha, dt)
    recs = batch.integrate(static_solution(msys), n_steps, every)
    elapsed = time.perf_counter() - t_start
    out = []
    for b, (acc, dl, w, t) in enumerate(recs):
        rpm = (w0[b] + alpha[b] * t) * 60 / (2 * np.pi)
        out.append(RunUpResult(t, rpm, msys.sensor_names, acc, dl, w, float(dt[b]), elapsed, int(n_steps[b]), len(rs)))
    return out


class _RampBatch:
    """Batched RK4 over linear ramps, one row per ramp: ONE matrix product per stage,
    ``[q, v, Omega v + alpha q, loads, 1, alpha] @ Big`` (accelerations and mesh compressions),
    then the contact law at each row's own mesh positions.  Not a value type."""

    def __init__(self, msys: LinearSystem, w0, alpha, dt):
        self.msys = msys
        n = self.n = msys.n
        meshes = msys.meshes
        nm = self.nm = len(meshes)
        fams = (msys.P_bow_c, msys.P_bow_s, msys.P_imb_c, msys.P_imb_s)
        act = np.flatnonzero(np.any(np.stack(fams) != 0, axis=(0, 2)))
        na = self.na = len(act)
        r = np.asarray(msys.harmonic_ratio, float)[act]
        self.r = r[None, :]
        self.rinv = np.divide(1.0, r, out=np.zeros_like(r), where=r != 0)[None, :]  # no tangential part at r = 0
        o = self.o = 3 * n
        w = o + 4 * na + 2
        Big = np.zeros((w, n + 2 * nm))     # accelerations, compressions, their rates
        Big[:n, :n] = -msys.K.T
        Big[n:2 * n, :n] = -msys.C.T
        Big[2 * n:3 * n, :n] = -msys.G.T     # G (Omega v + alpha q)
        for f, P in enumerate(fams):
            Big[o + f * na:o + (f + 1) * na, :n] = P[act]
        f_in = _physical_inertia_load(msys)
        Big[-2, :n] = msys.f_static
        Big[-1, :n] = f_in @ msys.T if msys.T is not None else f_in
        self.tabs = [_mesh_table(m, np.zeros(1)) for m in meshes]   # tooth states replaced at every stage
        if nm:
            H = np.stack([m.h for m in meshes], axis=1)
            Big[:n, n:n + nm] = H
            Big[n:2 * n, n + nm:n + 2 * nm] = H
            Big[-2, n:n + nm] = [m.delta0 for m in meshes]
        self.res = msys.residual if nm else None
        self.rP_sens = self.rFd = None
        if self.res is not None:
            R = self.res
            Big[-2, n:n + nm] += R.delta_c
            self.ld_in = R.load_delta @ f_in   # (n_m,) compression of the static coordinates per unit alpha
            Big[-1, n:n + nm] += self.ld_in
            self.rlaw = residual_law(R, meshes)
            self.gvec = [R.delta[j, j] for j in range(nm)]
            self.tabs = [_with_residual(t, self.gvec[j], self.rlaw.a0[j]) if t.linear else t for j, t in enumerate(self.tabs)]
            self.r_sens_T = np.ascontiguousarray(R.sensor.reshape(R.sensor.shape[0], 4 * nm).T)  # (4 nm, n_s)
            if na and R.forcing is not None:
                Fd, Fs = (R.forcing[k][:, :, act] for k in ("delta", "sensor"))
                for f in range(4):
                    Big[o + f * na:o + (f + 1) * na, n:n + nm] += Fd[f].T
                self.rP_sens = np.ascontiguousarray(np.concatenate([Fs[f].T for f in range(4)], axis=0))  # (4na, n_s)
                self.rFd = np.ascontiguousarray(np.concatenate([Fd[f].T for f in range(4)], axis=0))      # (4na, n_m)
        self.Big = np.ascontiguousarray(Big)
        self.w = w
        self.ST = np.ascontiguousarray(msys.sensor_rows.T)
        self.orders = [float(m.order) for m in meshes]
        self.dt_all = np.asarray(dt, float)
        self._rows(np.asarray(w0, float), np.asarray(alpha, float), np.asarray(dt, float), np.arange(len(w0)))

    def _rows(self, w0, alpha, dt, ids) -> None:
        """Set the batch to the ramps ``ids`` (per-row parameters and work arrays)."""
        B = len(ids)
        self.ids, self.w0, self.alpha, self.dt = ids, w0, alpha, dt
        self.alpha_col = alpha[:, None]
        self.W = np.zeros((B, self.nm))
        self.D = np.zeros((B, self.nm))
        self.G4s = np.zeros((B, self.nm, 4))
        self.Ls = alpha[:, None] * self.ld_in[None, :] if self.res is not None else None
        self.Ys = []
        for _ in range(4):
            Y = np.zeros((B, self.w))
            Y[:, -2] = 1.0
            Y[:, -1] = alpha
            self.Ys.append((Y, Y[:, :self.n], Y[:, self.n:2 * self.n]))

    def _keep(self, keep: np.ndarray) -> None:
        """Drop the rows of the ramps that have ended (the others' last mesh forces carry over: the
        Gauss-Seidel pass over several meshes starts from them)."""
        last = (self.W[keep], self.D[keep], self.G4s[keep])
        self._rows(self.w0[keep], self.alpha[keep], self.dt[keep], self.ids[keep])
        self.W, self.D, self.G4s = last

    def _acc(self, Y: np.ndarray, t: np.ndarray):
        """Accelerations (B, n) and mesh compressions (B, n_m; with the residual part, if any) of the
        stage whose (q, v) are in ``Y``, at times ``t`` (B,)."""
        n, nm, na, o = self.n, self.nm, self.na, self.o
        om = self.w0 + self.alpha * t
        phi = self.w0 * t + 0.5 * self.alpha * t * t
        gy = Y[:, 2 * n:3 * n]
        np.multiply(om[:, None], Y[:, n:2 * n], out=gy)
        gy += self.alpha_col * Y[:, :n]
        if na:
            ang = phi[:, None] * self.r
            c, s = np.cos(ang), np.sin(ang)
            om2 = (om * om)[:, None]
            ar = self.alpha_col * self.rinv
            Y[:, o:o + na] = c
            Y[:, o + na:o + 2 * na] = s
            # tangential imbalance part: -m e theta_s'' (-sin, cos) = (alpha / r) (sin P_c - cos P_s)
            Y[:, o + 2 * na:o + 3 * na] = om2 * c + ar * s
            Y[:, o + 3 * na:o + 4 * na] = om2 * s - ar * c
        Z = Y @ self.Big
        a = Z[:, :n]
        L, Ld = Z[:, n:n + nm], Z[:, n + nm:]
        tabs = self.tabs
        if any(not t.linear for t in tabs):
            tabs = list(tabs)
            for j, m in enumerate(self.msys.meshes):
                if not tabs[j].linear:
                    tab = _at_positions(tabs[j], m.law, _mesh_position(self.orders[j] * phi / (2 * np.pi)))
                    tabs[j] = _with_residual(tab, self.gvec[j], self.rlaw.a0[j]) if self.res is not None else tab
        if self.res is not None:
            Ls = self.Ls if self.rFd is None else self.Ls + Y[:, o:o + 4 * na] @ self.rFd
            residual_mesh_forces(self.rlaw, tabs, _ALL, L, Ld, a, self.G4s, self.D, self.W, Ls=Ls)
            return a, self.D
        for j, tab in enumerate(tabs):
            Wj, G4 = _tab_forces(tab, _ALL, L[:, j], Ld[:, j])
            if tab.linear:
                a -= Wj[:, None] * tab.h
            else:
                a += G4 @ tab.Map
            self.W[:, j] = Wj
        return a, L

    def integrate(self, q0: np.ndarray, n_steps: np.ndarray, every: int):
        """Run every ramp its ``n_steps`` from ``(q0, 0)``; per ramp ``(acc, delta, W, t)`` records."""
        Bt = len(n_steps)
        nrec = n_steps // every
        nr = int(nrec.max())
        ns = self.ST.shape[1]
        acc_rec = np.zeros((Bt, ns, nr))
        d_rec = np.zeros((Bt, self.nm, nr))
        w_rec = np.zeros((Bt, self.nm, nr))
        t_rec = np.zeros((Bt, nr))
        res = self.res is not None
        u_rec = np.zeros((Bt, ns, int(n_steps.max()))) if res else None   # static coordinates' sensor displacement
        q = np.tile(q0, (Bt, 1))
        v = np.zeros_like(q)
        i = 0
        while len(self.ids):
            i_end = int(n_steps[self.ids].min())
            q, v = self._segment(q, v, i, i_end, every, nrec, acc_rec, d_rec, w_rec, t_rec, u_rec)
            if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
                raise SolverError("run_up: the integration diverged (NaN/inf)")
            keep = n_steps[self.ids] > i_end
            q, v = q[keep], v[keep]
            self._keep(keep)
            i = i_end
        out = []
        for b in range(Bt):
            acc = acc_rec[b, :, :nrec[b]]
            if res:
                acc = acc + second_derivative(u_rec[b, :, :n_steps[b]], float(self.dt_all[b]))[:, ::every][:, :nrec[b]]
            out.append((acc, d_rec[b, :, :nrec[b]], w_rec[b, :, :nrec[b]], t_rec[b, :nrec[b]]))
        return out

    def _segment(self, q, v, i0, i1, every, nrec, acc_rec, d_rec, w_rec, t_rec, u_rec):
        """Steps ``i0 .. i1 - 1`` of the rows in the batch."""
        ids = self.ids
        nrec_b = nrec[ids]
        dt = self.dt
        dtc = dt[:, None]
        h2 = 0.5 * dtc
        h6 = dtc / 6.0
        (Y1, Y1q, Y1v), (Y2, Y2q, Y2v), (Y3, Y3q, Y3v), (Y4, Y4q, Y4v) = self.Ys
        ST, acc = self.ST, self._acc
        res = self.res is not None
        for i in range(i0, i1):
            t = i * dt
            Y1q[...] = q
            Y1v[...] = v
            a1, d1 = acc(Y1, t)
            if res:
                u = self.G4s.reshape(len(ids), -1) @ self.r_sens_T
                if self.rP_sens is not None:
                    u += Y1[:, self.o:self.o + 4 * self.na] @ self.rP_sens
                u_rec[ids, :, i] = u
            ri = i // every
            sel = ri < nrec_b
            if i % every == 0 and sel.any():
                rows = ids if sel.all() else ids[sel]
                acc_rec[rows, :, ri] = (a1 @ ST)[sel]
                d_rec[rows, :, ri] = d1[sel]
                w_rec[rows, :, ri] = self.W[sel]
                t_rec[rows, ri] = t[sel]
            np.multiply(v, h2, out=Y2q)
            Y2q += q
            np.multiply(a1, h2, out=Y2v)
            Y2v += v
            a2, _ = acc(Y2, t + 0.5 * dt)
            np.multiply(Y2v, h2, out=Y3q)
            Y3q += q
            np.multiply(a2, h2, out=Y3v)
            Y3v += v
            a3, _ = acc(Y3, t + 0.5 * dt)
            np.multiply(Y3v, dtc, out=Y4q)
            Y4q += q
            np.multiply(a3, dtc, out=Y4v)
            Y4v += v
            a4, _ = acc(Y4, t + dt)
            q = q + h6 * (v + 2 * Y2v + 2 * Y3v + Y4v)
            v = v + h6 * (a1 + 2 * a2 + 2 * a3 + a4)
        return q, v


def _mesh_position(x: np.ndarray) -> np.ndarray:
    """Position in the mesh cycle, ``x mod 1``, with ``x`` within round-off below a whole number taken
    as the start of the next cycle: the tooth-pair table is not continuous there (the entering pair
    starts at s = 0 with the full tip relief, which a compression above the relief overcomes), and
    the constant-speed integrator, whose positions are exact fractions, is on that side."""
    s = np.mod(x, 1.0)
    return np.where(s > 1.0 - 64 * np.finfo(float).eps * np.maximum(np.abs(x), 1.0), 0.0, s)


def second_derivative(u: np.ndarray, dt: float) -> np.ndarray:
    """d^2 u / dt^2 of samples every ``dt`` along the last axis: 5-point central differences
    (relative error ``(w dt)^4 / 90`` at angular frequency w), 3-point next to the ends, one-sided
    second-order at the ends."""
    d = np.zeros_like(u)
    n = u.shape[-1]
    if n < 4:
        return d
    c = 1.0 / (dt * dt)
    d[..., 2:-2] = (c / 12) * (-u[..., :-4] + 16 * u[..., 1:-3] - 30 * u[..., 2:-2] + 16 * u[..., 3:-1] - u[..., 4:])
    d[..., 1] = c * (u[..., 0] - 2 * u[..., 1] + u[..., 2])
    d[..., -2] = c * (u[..., -3] - 2 * u[..., -2] + u[..., -1])
    d[..., 0] = c * (2 * u[..., 0] - 5 * u[..., 1] + 4 * u[..., 2] - u[..., 3])
    d[..., -1] = c * (2 * u[..., -1] - 5 * u[..., -2] + 4 * u[..., -3] - u[..., -4])
    return d
