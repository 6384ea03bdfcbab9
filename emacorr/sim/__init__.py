"""emacorr.sim: the gear-rotor-casing transient simulator (the paper's Eqs. 1-20).

Modules (one job each):

* ``gear`` (facade over ``gear_geometry``, ``gear_table``, ``gear_contact``), ``mesh_stiffness`` --
  involute geometry, tooth-pair stiffness, contact law, static TE (the gear-mesh side; docs/gear.md);
* ``rotor`` -- Timoshenko shaft elements and rigid disks, 6 DOF per node (X, theta_x, Y, theta_y, Z, theta_t);
* ``bearings`` -- 3-D bearing stiffness/damping, K_A averaging (Eq. 9);
* ``casing`` -- the casing modal model (bores, sensors) from the FE housing, a mode file or known truth;
  ``casing_residual`` -- its static residual flexibility; ``bores`` -- bore rings from centre/axis/radius;
* ``meshlink`` -- the mesh force laws as the simulator sees them (tooth-pair or linear);
* ``system`` -- the LinearSystem type; ``model`` -- configuration types, physical assembly, modal
  reduction with a static split (Eqs. 16-19); ``condense`` -- static condensation (residual flexibility);
* ``harmonic`` -- static and 1x frequency-domain solutions (the linear-limit oracle and the start state);
* ``integrate`` -- step choice and the batched RK4 over many speeds; ``mesh_tables`` -- the contact
  law on tabulated mesh states (with residual flexibility), shared by both integrators;
* ``simulate`` -- run-in until periodic, records, derived outputs;  ``runup`` -- speed ramps (run-ups
  and run-downs, several in one batched loop: ``run_ups``);
* ``spectra`` -- amplitude spectra on integer revolutions;  ``sweep`` -- parallel speed sweeps;
* ``config`` -- simulator TOML files (default: the NASA rig in the FE housing);
* ``peaks`` -- converged resonance peaks; ``orders`` -- mesh-order lines for a casing mode set
  (``casing_order_amplitudes``, the call behind mode selection); ``summary`` -- the ``--json`` dict.

Quick start::

    from emacorr.sim import load_rig, build_rig, assemble, reduce, sweep, run_ups
    spec = load_rig()                          # emacorr/data/rig_nasa.toml
    msys = reduce(assemble(build_rig(spec)), spec.rotor_mode_cutoff_hz)
    res = sweep(msys, spec.speeds_rpm, spec.run, workers=2)
    res.mesh_amplitude(1)                      # (n_speeds, n_sensors) 0-pk m/s^2 at the mesh frequency
    up, down = run_ups(msys, [(1000, 3000, 1.0), (3000, 1000, 1.0)])   # RunUpResult per ramp, one loop
"""

from .config import build_rig, load_rig, parse_speeds
from .model import Bow, Drive, GearboxConfig, Imbalance, MeshSpec, assemble, reduce
from .runup import Ramp, RunUpResult, run_up, run_ups
from .simulate import RunOptions, SimulationResult, run_batch
from .sweep import SweepResult, sweep

__all__ = [
    "Bow",
    "Drive",
    "GearboxConfig",
    "Imbalance",
    "MeshSpec",
    "Ramp",
    "RunOptions",
    "RunUpResult",
    "SimulationResult",
    "SweepResult",
    "assemble",
    "build_rig",
    "load_rig",
    "parse_speeds",
    "reduce",
    "run_batch",
    "run_up",
    "run_ups",
    "sweep",
]
