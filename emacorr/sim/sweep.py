"""Speed sweeps: the batch of speeds split into groups run in parallel processes (or on Dask).

Every group is ONE batched integration (:func:`emacorr.sim.simulate.run_batch`).  A group's
step count per revolution is set by its slowest speed (stability) or its fastest mesh (mesh
period), so the speeds are split, in increasing order, at the point that minimises the
estimated cost of the slowest group, ``max_g N_g * (c0 + c1 * B_g)`` (c0, c1 measured on
this machine's class: a batched step costs about the same for 1 and 12 speeds).
Default: ``workers`` processes of :class:`concurrent.futures.ProcessPoolExecutor`;
``dask_address`` runs the groups on a ``dask.distributed`` cluster instead.
"""

from __future__ import annotations

import itertools
import time
import warnings
from dataclasses import dataclass

import numpy as np

from .._blas import blas_threads
from .._progress import progress
from ..errors import EmacorrWarning, MissingDependencyError, ParameterError
from .integrate import speed_eigenvalues
from .simulate import RunOptions, SimulationResult, dynamic_factor, make_plan, run_batch, uses_exponential
from .system import LinearSystem

__all__ = ["SweepResult", "merge_results", "split_speeds", "sweep"]

_C0, _C1 = 1.0, 0.04  # relative cost of a batched step: c0 + c1 * B


def split_speeds(msys: LinearSystem, rpm: np.ndarray, groups: int, options: RunOptions):
    """Contiguous groups of the sorted speeds minimising the estimated slowest-group cost,
    with each group's step plan: list of ``(speeds, plan)``."""
    rpm = np.sort(np.asarray(rpm, float))
    lams = None if uses_exponential(msys, options) else speed_eigenvalues(msys, rpm)

    def plan_of(i, j, verify=False):
        # candidates are estimated; the chosen groups' plans are verified (ETDRK4's stability check)
        return make_plan(msys, rpm[i:j], options, eigenvalues=None if lams is None else lams[i:j], verify=verify)

    if groups <= 1 or len(rpm) == 1:
        return [(rpm, plan_of(0, len(rpm), True))]
    groups = min(groups, len(rpm))
    if groups == 2:
        best, cut = None, 1
        for i in range(1, len(rpm)):
            a = plan_of(0, i).steps_per_rev
            b = plan_of(i, len(rpm)).steps_per_rev
            cost = max(a * (_C0 + _C1 * i), b * (_C0 + _C1 * (len(rpm) - i)))
            if best is None or cost < best:
                best, cut = cost, i
        return [(rpm[:cut], plan_of(0, cut, True)), (rpm[cut:], plan_of(cut, len(rpm), True))]
    bounds = np.cumsum([0] + [len(g) for g in np.array_split(rpm, groups)])
    return [(rpm[a:b], plan_of(a, b, True)) for a, b in itertools.pairwise(bounds) if b > a]


def _pool_context():
    """The start method of the sweep's worker processes: a fork server where there is one.

    Plain ``fork`` copies a process that may hold other threads (pLSCF workers, VTK, a dask
    client, BLAS pools) and with them locks that no thread will release in the child: a
    sweep started after such work can hang.  The fork server is a fresh single-threaded
    process, started once, that has already imported the simulator; workers forked from it
    start fast and clean.  Elsewhere ``spawn``.
    """
    import multiprocessing as mp

    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["emacorr.sim.sweep"])
        return ctx
    return mp.get_context("spawn")


def _worker(args):
    msys, g, opts, plan = args
    return run_batch(msys, g, opts, plan=plan)


def merge_results(parts: list[SimulationResult], elapsed_s: float) -> SweepResult:
    return SweepResult(tuple(parts), elapsed_s)


@dataclass(frozen=True, eq=False)
class SweepResult:
    """The groups' results (each a :class:`SimulationResult` with its own step) and the wall time."""

    groups: tuple[SimulationResult, ...]
    elapsed_s: float

    @property
    def speeds_rpm(self) -> np.ndarray:
        return np.concatenate([g.speeds_rpm for g in self.groups])

    @property
    def sensor_names(self) -> tuple[str, ...]:
        return self.groups[0].sensor_names

    @property
    def mesh_orders(self) -> np.ndarray:
        return self.groups[0].mesh_orders

    def mesh_amplitude(self, harmonic: int = 1, mesh: int = 0) -> np.ndarray:
        """(n_speeds, n_sensors) 0-pk casing acceleration at a mesh harmonic."""
        return np.concatenate([g.mesh_amplitude(harmonic, mesh) for g in self.groups], axis=0)

    def dynamic_factor(self, *, warn: bool = True) -> np.ndarray:
        """(n_speeds, n_meshes) max W / (T / r_b); NaN with one warning at zero load (see
        :meth:`SimulationResult.dynamic_factor`)."""
        peak = np.concatenate([g.mesh_force_n.max(axis=-1) for g in self.groups], axis=0)
        return dynamic_factor(peak, self.groups[0].reference_mesh_force_n, warn=warn)

    def contact_loss_fraction(self) -> np.ndarray:
        """(n_speeds, n_meshes) fraction of the record with no tooth pair in contact."""
        return np.concatenate([g.contact_loss_fraction() for g in self.groups], axis=0)

    def dte_harmonic_m(self, harmonic: int = 1, mesh: int = 0) -> np.ndarray:
        """(n_speeds,) 0-pk DTE at a mesh harmonic."""
        return np.concatenate([g.dte_harmonic_m(harmonic, mesh) for g in self.groups], axis=0)

    def dte_peak_to_peak_m(self) -> np.ndarray:
        return np.concatenate([g.dte_peak_to_peak_m() for g in self.groups], axis=0)

    def spectra(self):
        """Per speed: (frequency_hz, amplitude_0pk (n_s, n_f)) of the casing accelerations."""
        out = []
        for g in self.groups:
            for b in range(len(g.speeds_rpm)):
                sp = g.sensor_spectrum(b)
                out.append((sp.frequency_hz, sp.amplitude_0pk))
        return out

    @property
    def speed_steps_total(self) -> int:
        return int(sum(g.steps_total * len(g.speeds_rpm) for g in self.groups))

    @property
    def steps_per_second(self) -> float:
        """Speed-steps per wall-clock second over the whole sweep."""
        return self.speed_steps_total / max(self.elapsed_s, 1e-12)


def sweep(msys: LinearSystem, speeds_rpm, options: RunOptions = RunOptions(), *, workers: int = 2,  # noqa: B008 - frozen
          dask_address: str | None = None) -> SweepResult:
    """Run a speed sweep (see the module docstring)."""
    rpm = np.asarray(speeds_rpm, float).reshape(-1)
    if rpm.size == 0 or not np.all(np.isfinite(rpm)) or np.any(rpm <= 0):
        raise ParameterError(f"speeds_rpm: expected finite speeds > 0 rpm, found {rpm.tolist()}")
    if not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ParameterError(f"workers: expected an integer >= 1, found {workers!r}")
    t0 = time.perf_counter()
    n_groups = workers if dask_address is None else max(workers, 2)
    with blas_threads(1):
        groups = split_speeds(msys, rpm, n_groups, options)
    _warn_long(groups, options, workers)
    if dask_address is not None:
        try:
            from dask.distributed import Client
        except ImportError as exc:
            raise MissingDependencyError("--dask needs dask.distributed: pip install 'emacorr[dask]'") from exc
        client = Client(dask_address) if isinstance(dask_address, str) else dask_address
        try:
            futs = client.map(_worker, [(msys, g, options, p) for g, p in groups], pure=False)
            parts = [f.result() for f in progress(futs, desc=f"sweep: {rpm.size} speeds (dask tasks)", unit="task")]
        finally:
            if isinstance(dask_address, str):
                client.close()
    elif len(groups) == 1 or workers == 1:
        parts = [run_batch(msys, g, options, plan=p)
                 for g, p in progress(groups, desc=f"sweep: {rpm.size} speeds", unit="group")]
    else:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=min(workers, len(groups)), mp_context=_pool_context()) as ex:
            futs = [ex.submit(_worker, (msys, g, options, p)) for g, p in groups]
            parts = [f.result() for f in progress(futs, desc=f"sweep: {rpm.size} speeds", unit="group")]
    result = SweepResult(tuple(parts), time.perf_counter() - t0)
    _warn_unsettled(result, options)
    return result


#: measured cost of one speed-step in a batch (BENCHMARKS.md, simulator: 0.0374 ms on the default NASA
#: rig, 144 modal DOF) and the estimated duration above which a sweep says what it is about to do
SPEED_STEP_S = 4e-5
LONG_SWEEP_S = 120.0


def _warn_long(groups, options: RunOptions, workers: int) -> None:
    """One warning, before the work, when the sweep would integrate for minutes: how many speed-steps,
    about how long, and which speed asks for them (the RK4 step is set by the stiffest mode, so a low
    speed needs many steps per revolution)."""
    revs = options.max_runin_revolutions + options.record_revolutions
    work = [(len(g) * p.steps_per_rev * revs, float(np.min(g)), p.steps_per_rev) for g, p in groups]
    total = sum(w for w, _, _ in work)
    est = total * SPEED_STEP_S / max(1, min(workers, len(groups)))
    if est <= LONG_SWEEP_S:
        return
    _, slow_rpm, n_rev = max(work)
    warnings.warn(f"sweep: about {total / 1e6:.0f} million speed-steps (at most {revs} revolutions per speed), "
                  f"roughly {est / 60:.0f} min at about {SPEED_STEP_S * 1e6:g} us per speed-step (the default rig): the speeds "
                  f"from {slow_rpm:g} rpm take {n_rev} steps per revolution (the RK4 step follows the stiffest "
                  f"mode, not the speed); fewer or higher speeds, fewer revolutions or a lower rotor/casing "
                  f"cutoff shorten it", EmacorrWarning, stacklevel=3)


def _warn_unsettled(result: SweepResult, options: RunOptions) -> None:
    """One warning naming the speeds whose run-in did not reach a periodic response."""
    bad = [(float(r), int(g.runin_revolutions)) for g in result.groups for r, ok in zip(g.speeds_rpm, g.periodic) if not ok]
    if not bad:
        return
    revs = max(n for _, n in bad)
    speeds = ", ".join(f"{r:g}" for r, _ in bad[:12]) + (" ..." if len(bad) > 12 else "")
    warnings.warn(
        f"{len(bad)} of {result.speeds_rpm.size} speeds did not settle to a periodic response within the run-in "
        f"(max_runin_revolutions = {options.max_runin_revolutions}; {revs} revolutions run, changes between periods above "
        f"periodic_tolerance = {options.periodic_tolerance:g} or fewer than two system periods): {speeds} rpm; their "
        f"amplitudes are of a transient ('periodic' false in the JSON). Raise [run] max_runin_revolutions (to at least "
        f"2 x the system period for tooth counts with a long common period)", EmacorrWarning, stacklevel=2)
