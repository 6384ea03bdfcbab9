"""Steady running at constant speeds: start, run-in until periodic, record, derived outputs.

``run_batch(msys, speeds_rpm, options)`` integrates every speed of the batch together:

1. start from the static solution under the load torque (mesh law at ``s = 0``) plus,
   by default, the frequency-domain 1x response to imbalance and bow (``initial =
   "harmonic"``; ``"static"`` starts at rest in the static deflection).  With
   ``harmonic_split`` (default) the 1x response of the FULL physical model (mean mesh) is
   carried analytically, ``u = u_s + Re[U e^{jwt}] + T q``, and only the remainder driven by
   the mesh law is integrated: truncation then does not distort the 1x lines either;
2. run in one system period at a time (``period_revs`` input revolutions: the smallest
   number after which every shaft has turned an integer number of times) until the
   sensor accelerations and mesh compressions of two successive periods differ by less
   than ``periodic_tolerance`` (relative to their peak), for every speed, or until
   ``max_runin_revolutions`` (then ``periodic`` is False for the rows that did not settle);
3. record ``record_revolutions`` (rounded up to a whole number of periods).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .._blas import blas_threads
from .._validate import integer_at_least
from ..errors import EmacorrWarning, ParameterError
from .expint import ExponentialIntegrator, exponential_supported, plan_exponential
from .harmonic import harmonic_solution, static_solution
from .integrate import Integrator, StepPlan, plan_steps
from .spectra import amplitude_spectrum, order_amplitude
from .system import LinearSystem

__all__ = ["INTEGRATORS", "RunOptions", "SimulationResult", "dynamic_factor", "make_plan", "nominal_mesh_forces", "run_batch", "system_period_revs", "uses_exponential"]


INTEGRATORS = ("auto", "etdrk4", "rk4")


@dataclass(frozen=True)
class RunOptions:
    record_revolutions: int = 20
    max_runin_revolutions: int = 40
    min_runin_revolutions: int = 1
    periodic_tolerance: float = 0.01
    steps_per_rev: int | None = None
    min_steps_per_mesh_cycle: int = 40
    initial: str = "harmonic"
    stability_safety: float = 0.9
    harmonic_split: bool = True
    integrator: str = "auto"

    def __post_init__(self) -> None:
        for k in ("record_revolutions", "max_runin_revolutions", "min_steps_per_mesh_cycle"):
            integer_at_least(k, getattr(self, k), 1)
        if self.steps_per_rev is not None:
            integer_at_least("steps_per_rev", self.steps_per_rev, 1)
        if not isinstance(self.min_runin_revolutions, (int, np.integer)) or self.min_runin_revolutions < 0:
            raise ParameterError(f"min_runin_revolutions: expected an integer >= 0, found {self.min_runin_revolutions!r}")
        t = float(self.periodic_tolerance)
        if not (np.isfinite(t) and t > 0):
            raise ParameterError(f"periodic_tolerance: expected > 0, found {self.periodic_tolerance}")
        sf = float(self.stability_safety)
        if not (np.isfinite(sf) and 0 < sf <= 1):
            raise ParameterError(f"stability_safety: expected 0 < safety <= 1, found {self.stability_safety}")
        if self.integrator not in INTEGRATORS:
            raise ParameterError(f"integrator: expected one of {list(INTEGRATORS)}, found {self.integrator!r}")
        if self.initial not in ("harmonic", "static"):
            raise ParameterError(f"initial: expected 'harmonic' or 'static', found {self.initial!r}")


def system_period_revs(ratios, *, max_revs: int = 64) -> int:
    """Input revolutions after which every shaft has turned a whole number of times."""
    p = 1
    for r in ratios:
        fr = Fraction(abs(float(r))).limit_denominator(1000)
        if abs(float(fr) - abs(float(r))) > 1e-9:
            raise ParameterError(f"shaft speed ratio {r}: not a rational number of small denominator")
        p = p * fr.denominator // math.gcd(p, fr.denominator)
    if p > max_revs:
        raise ParameterError(f"shaft speed ratios {list(ratios)}: the system period is {p} input revolutions (> {max_revs})")
    return int(p)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Records of a batch of constant speeds over an integer number of input revolutions.

    Arrays are (B, ..., n_samples) with ``n_samples = record_revolutions * steps_per_rev``;
    sample rate of row b: ``steps_per_rev * rpm_b / 60``.
    """

    speeds_rpm: np.ndarray
    steps_per_rev: int
    record_revolutions: int
    runin_revolutions: int
    periodic: np.ndarray
    periodic_error: np.ndarray
    sensor_names: tuple[str, ...]
    sensor_acc_m_s2: np.ndarray       # (B, n_s, n)
    mesh_names: tuple[str, ...]
    mesh_orders: np.ndarray           # mesh cycles per input revolution
    mesh_delta_m: np.ndarray          # (B, n_m, n) composite compression along the line of action
    mesh_force_n: np.ndarray          # (B, n_m, n) normal mesh force W
    orbits_m: np.ndarray              # (B, n_m, 4, n) driver X, Y, driven X, Y (rotor frame)
    static_mesh_force_n: np.ndarray   # (n_m,) static W at s = 0, friction included
    static_delta_m: np.ndarray        # (n_m,)
    n_modes: int
    omega_max_rad_s: float
    max_omega_dt: float
    steps_total: int
    elapsed_s: float
    nominal_mesh_force_n: np.ndarray | None = None  # (n_m,) torque balance T / r_b (static, no friction)
    integrator: str = "rk4"                         # the one that ran: "etdrk4" or "rk4" (RunOptions.integrator)

    @property
    def sample_rate_hz(self) -> np.ndarray:
        return self.steps_per_rev * self.speeds_rpm / 60.0

    @property
    def mesh_frequency_hz(self) -> np.ndarray:
        """(B, n_m)"""
        return self.speeds_rpm[:, None] / 60.0 * self.mesh_orders[None, :]

    @property
    def steps_per_second(self) -> float:
        """Speed-steps per wall-clock second (every row of the batch counts)."""
        return self.steps_total * len(self.speeds_rpm) / max(self.elapsed_s, 1e-12)

    def sensor_spectrum(self, b: int):
        return amplitude_spectrum(self.sensor_acc_m_s2[b], self.sample_rate_hz[b], unit="m/s^2")

    def mesh_amplitude(self, harmonic: int = 1, mesh: int = 0) -> np.ndarray:
        """(B, n_s) 0-pk sensor acceleration at the given harmonic of a mesh frequency."""
        return order_amplitude(self.sensor_acc_m_s2, self.record_revolutions, harmonic * self.mesh_orders[mesh])

    def dynamic_factor(self, *, warn: bool = True) -> np.ndarray:
        """(B, n_m) peak dynamic mesh force over the nominal mesh force ``T / r_b`` (the static
        force of the torque balance without friction).  Undefined -- NaN, with one
        :class:`EmacorrWarning` saying why -- for a mesh that carries no static load (zero load torque)."""
        return dynamic_factor(self.mesh_force_n.max(axis=-1), self.reference_mesh_force_n, warn=warn)

    @property
    def reference_mesh_force_n(self) -> np.ndarray:
        """(n_m,) the dynamic factor's reference: ``nominal_mesh_force_n`` (T / r_b) where known."""
        return self.static_mesh_force_n if self.nominal_mesh_force_n is None else self.nominal_mesh_force_n

    def contact_loss_fraction(self) -> np.ndarray:
        """(B, n_m) fraction of the recorded samples in which no tooth pair of the mesh touches
        (drive flank; the mesh law has no back-flank contact, docs/sim.md)."""
        return np.mean(self.mesh_force_n == 0.0, axis=-1)

    def dte_harmonic_m(self, harmonic: int = 1, mesh: int = 0) -> np.ndarray:
        """(B,) 0-pk of the dynamic transmission error of a mesh at a harmonic of its mesh frequency."""
        return order_amplitude(self.mesh_delta_m[:, mesh], self.record_revolutions, harmonic * self.mesh_orders[mesh])

    def dte_peak_to_peak_m(self) -> np.ndarray:
        """(B, n_m) peak-to-peak dynamic transmission error (compression along the line of action)."""
        return np.ptp(self.mesh_delta_m, axis=-1)


ZERO_LOAD_WARNING = ("dynamic factor undefined: the mesh carries no static load (load torque 0), so max W / (T / r_b) "
                     "has no value (null in JSON, blank in CSV). Spectra, DTE and orbits are computed; contact loss "
                     "on the drive flank is modelled (contact_loss_fraction), back-flank contact (backlash) is not: "
                     "a gear that leaves contact moves freely until the drive flanks meet again")


def dynamic_factor(peak_force_n, reference_force_n, *, warn: bool = True) -> np.ndarray:
    """``peak / reference`` per mesh; NaN (and one warning) where the reference force is zero."""
    peak = np.asarray(peak_force_n, float)
    ref = np.asarray(reference_force_n, float)
    scale = np.maximum(np.max(np.abs(peak), initial=0.0), 1e-300)
    undefined = ~(np.abs(ref) > 1e-9 * scale)
    if np.any(undefined) and warn:
        warnings.warn(ZERO_LOAD_WARNING, EmacorrWarning, stacklevel=3)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(undefined[None, :], np.nan, peak / np.where(undefined, 1.0, ref)[None, :])


def _initial_state(msys: LinearSystem, rpm: np.ndarray, initial: str):
    u0 = static_solution(msys)
    B = len(rpm)
    q = np.tile(u0, (B, 1))
    v = np.zeros_like(q)
    if initial == "harmonic":
        for b, r in enumerate(rpm):
            for w, U in harmonic_solution(msys, r):
                q[b] += U.real
                v[b] += -w * U.imag
    return u0, q, v


def uses_exponential(msys: LinearSystem, options: RunOptions) -> bool:
    """Whether ``options.integrator`` runs ``msys`` with ETDRK4 (:mod:`emacorr.sim.expint`): ``"auto"``
    does when the meshes carry residual flexibility (the default model) or there is none, else RK4."""
    if options.integrator == "rk4":
        return False
    ok = exponential_supported(msys)
    if options.integrator == "etdrk4" and not ok:
        raise ParameterError("integrator: 'etdrk4' needs residual flexibility at the meshes (model.reduce with the "
                             "rotor residual); this system has none: use 'rk4' or 'auto'")
    return ok


def make_plan(msys: LinearSystem, speeds_rpm, options: RunOptions, *, eigenvalues=None,
              verify: bool = True) -> StepPlan:
    """The step plan of one batch for the integrator ``options`` choose (:func:`uses_exponential`);
    ``verify=False``: ETDRK4's estimate without the stability confirmation (``plan_exponential``)."""
    if uses_exponential(msys, options):
        return plan_exponential(msys, speeds_rpm, steps_per_rev=options.steps_per_rev,
                                min_steps_per_mesh_cycle=options.min_steps_per_mesh_cycle,
                                safety=options.stability_safety, verify=verify)
    return plan_steps(msys, speeds_rpm, steps_per_rev=options.steps_per_rev,
                      min_steps_per_mesh_cycle=options.min_steps_per_mesh_cycle,
                      safety=options.stability_safety, eigenvalues=eigenvalues)


def run_batch(msys: LinearSystem, speeds_rpm, options: RunOptions = RunOptions(), *,
              plan: StepPlan | None = None) -> SimulationResult:
    """Integrate a batch of constant speeds (one process); see the module docstring."""
    with blas_threads(1):
        return _run_batch(msys, speeds_rpm, options, plan)


def _run_batch(msys, speeds_rpm, options, plan):
    t_start = time.perf_counter()
    rpm = np.asarray(speeds_rpm, float).reshape(-1)
    if plan is None:
        plan = make_plan(msys, rpm, options)
    p = system_period_revs(msys.harmonic_ratio)
    N = plan.steps_per_rev
    exp = uses_exponential(msys, options)
    cls = ExponentialIntegrator if exp else Integrator
    it = cls(msys, rpm, plan, period_revs=p, harmonic_split=options.harmonic_split)
    u0, q, v = _initial_state(msys, rpm, "static" if it.split else options.initial)
    it.set_state(q, v)
    B = len(rpm)
    prev = None
    err = np.full(B, np.inf)
    done = np.zeros(B, bool)
    revs = 0
    steps = 0
    while revs < options.max_runin_revolutions:
        acc, _, dl, _ = it.run(N * p)
        steps += N * p
        revs += p
        cur = np.concatenate([acc, dl], axis=2)  # (n, B, ch)
        if prev is not None:
            scale = np.max(np.abs(cur), axis=0)  # (B, ch)
            diff = np.max(np.abs(cur - prev), axis=0)
            e = np.max(diff / np.where(scale > 0, scale, 1.0), axis=1)
            err = e
            done |= e < options.periodic_tolerance
            if revs >= options.min_runin_revolutions and np.all(done):
                break
        prev = cur
    n_rec_revs = int(math.ceil(options.record_revolutions / p) * p)
    acc, orb, dl, W = it.run(N * n_rec_revs)
    steps += N * n_rec_revs
    if it.disp_rec is not None:  # sensor displacement of the static coordinates -> its acceleration
        acc = acc + second_derivative_periodic(it.disp_rec, it.dt)
    sdelta = np.array([m.h @ u0 + m.delta0 for m in msys.meshes])
    sforce = np.array([m.law.forces(np.zeros(1), np.array([d]), np.zeros(1))[0][0] for m, d in zip(msys.meshes, sdelta)])
    nominal = nominal_mesh_forces(msys)
    nm = len(msys.meshes)
    elapsed = time.perf_counter() - t_start
    return SimulationResult(
        speeds_rpm=rpm, steps_per_rev=N, record_revolutions=n_rec_revs, runin_revolutions=revs,
        periodic=done.copy(), periodic_error=err, sensor_names=msys.sensor_names,
        sensor_acc_m_s2=np.ascontiguousarray(acc.transpose(1, 2, 0)),
        mesh_names=tuple(m.name for m in msys.meshes), mesh_orders=msys.mesh_orders,
        mesh_delta_m=np.ascontiguousarray(dl.transpose(1, 2, 0)),
        mesh_force_n=np.ascontiguousarray(W.transpose(1, 2, 0)),
        orbits_m=np.ascontiguousarray(orb.transpose(1, 2, 0).reshape(B, nm, 4, -1)),
        static_mesh_force_n=sforce, static_delta_m=sdelta, n_modes=msys.n,
        omega_max_rad_s=plan.omega_max_rad_s, max_omega_dt=plan.max_omega_dt, steps_total=steps,
        elapsed_s=elapsed, nominal_mesh_force_n=nominal, integrator="etdrk4" if exp else "rk4",
    )


def second_derivative_periodic(x: np.ndarray, dt_s: np.ndarray) -> np.ndarray:
    """d^2 x / dt^2 of records (n, B, ...) that span whole periods, row b sampled every ``dt_s[b]``:
    spectrally, ``-(2 pi f)^2`` per DFT line (exact for a periodic band-limited record; the
    Nyquist line, which has no defined derivative, is dropped)."""
    n = x.shape[0]
    # what is left of the run-in transient makes the record end a little off its start: remove that
    # jump (extrapolated one step past the end) as a ramp, whose second derivative is zero, so the
    # wrap does not spread over every line
    jump = (2 * x[-1] - x[-2] - x[0]) if n > 2 else np.zeros_like(x[0])
    x = x - jump[None] * (np.arange(n) / n).reshape((n,) + (1,) * (x.ndim - 1))
    X = np.fft.rfft(x, axis=0)
    k = np.arange(X.shape[0], dtype=float)
    if n % 2 == 0:
        k[-1] = 0.0
    w = 2 * np.pi * k[:, None] / (n * np.asarray(dt_s, float)[None, :])   # (n_f, B)
    X *= -(w**2).reshape(w.shape + (1,) * (x.ndim - 2))
    return np.fft.irfft(X, n=n, axis=0)


def nominal_mesh_forces(msys: LinearSystem) -> np.ndarray:
    """(n_m,) static mesh forces of the torque balance without friction (``T / r_b`` per mesh),
    from the full physical model behind a modal one."""
    ps = msys.physical if msys.physical is not None else msys
    u = static_solution(ps, friction=False)
    return np.array([m.law.forces(np.zeros(1), np.array([m.h @ u + m.delta0]), np.zeros(1))[0][0] for m in ps.meshes])
