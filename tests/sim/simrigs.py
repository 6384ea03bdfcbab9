"""Small gearbox models for the simulator tests (built in code, deterministic)."""

from __future__ import annotations

import numpy as np

from emacorr.sim.bearings import Bearing
from emacorr.sim.casing import synthetic_casing
from emacorr.sim.model import Bow, Drive, GearboxConfig, Imbalance, MeshSpec
from emacorr.sim.rotor import Disk, Shaft

CD = 0.0889  # centre distance of the 28/28 NASA pair (m)


def two_shaft(*, mesh="linear", casing_freqs=(700.0, 1900.0, 2600.0), n_nodes=7, friction=0.0,
              imbalance=2e-5, bow=0.05e-3, casing_damping=0.01, bearing_k=(2e8, 1.5e8, 5e7), casing_modal_mass=5.0,
              **gear_kw):
    z = np.linspace(-0.15, 0.15, n_nodes)
    mid = n_nodes // 2
    g1 = Disk.solid(mid, 0.04445, 0.00635, inner_radius_m=0.015, name="g1")
    g2 = Disk.solid(mid, 0.04445, 0.00635, inner_radius_m=0.015, name="g2")
    s1 = Shaft("driver", z, 0.03, centre_xy_m=(-CD / 2, 0.0), disks=(g1,))
    s2 = Shaft("driven", z, 0.03, centre_xy_m=(CD / 2, 0.0), disks=(g2,))
    kb = np.diag(bearing_k)
    kb[0, 1] = 1e7  # a cross-coupling term
    brs = tuple(Bearing(f"{s}_{e}", s, n, f"{s}_{e}", kb) for s in ("driver", "driven")
                for e, n in (("front", 1), ("rear", n_nodes - 2)))
    cas = None
    if casing_freqs:
        cas = synthetic_casing(casing_freqs, [b.bore for b in brs], 3, damping_ratio=casing_damping, seed=3,
                               modal_mass_kg=casing_modal_mass)
    if mesh == "linear":
        ms = MeshSpec("m1", "driver", mid, "driven", mid, linear_stiffness_n_per_m=1.15e8)
    else:
        from emacorr.sim.gear import GearPairSpec

        ms = MeshSpec("m1", "driver", mid, "driven", mid, gear=GearPairSpec(friction_coefficient=friction, **gear_kw))
    imb = (Imbalance("driver", mid, imbalance, 30.0),) if imbalance else ()
    bows = (Bow("driver", mid, bow, 0.0),) if bow else ()
    return GearboxConfig((s1, s2), brs, (ms,), Drive("driver", 0, "driven", n_nodes - 1), cas, imb, bows)


def idler_train(*, n_nodes=5, friction=0.05, casing_freqs=(700.0, 1900.0)):
    """Three shafts in a row, driver -> idler -> driven, two 28/28 tooth meshes (two meshes for the
    multi-mesh paths: the residual flexibility's cross terms), imbalance and bow on the driver."""
    from emacorr.sim.gear import GearPairSpec

    z = np.linspace(-0.15, 0.15, n_nodes)
    mid = n_nodes // 2
    names = ("driver", "idler", "driven")
    shafts = tuple(Shaft(nm, z, 0.03, centre_xy_m=(CD * (i - 1), 0.0),
                         disks=(Disk.solid(mid, 0.04445, 0.00635, inner_radius_m=0.015, name=f"g{i}"),))
                   for i, nm in enumerate(names))
    kb = np.diag((2e8, 1.5e8, 5e7))
    brs = tuple(Bearing(f"{s}_{e}", s, n, f"{s}_{e}", kb) for s in names for e, n in (("front", 1), ("rear", n_nodes - 2)))
    cas = synthetic_casing(casing_freqs, [b.bore for b in brs], 3, seed=3) if casing_freqs else None
    meshes = tuple(MeshSpec(f"m{i + 1}", a, mid, b, mid, gear=GearPairSpec(friction_coefficient=friction))
                   for i, (a, b) in enumerate((("driver", "idler"), ("idler", "driven"))))
    return GearboxConfig(shafts, brs, meshes, Drive("driver", 0, "driven", n_nodes - 1), cas,
                         (Imbalance("driver", mid, 2e-5, 30.0),), (Bow("driver", mid, 0.05e-3, 0.0),))


def ramp_at_constant_speed(ms, rpm: float, n: int):
    """(run-up result, mesh compressions, mesh forces) of a 'ramp' with rpm_start = rpm_end and of the
    constant-speed integrator from rest, both over ``n`` steps of the integrator's own step."""
    from emacorr.sim.integrate import Integrator, plan_steps
    from emacorr.sim.runup import run_up

    plan = plan_steps(ms, [rpm])
    dt = plan.dt_s[0]
    ru = run_up(ms, rpm, rpm, n * dt, dt_s=dt)
    it = Integrator(ms, [rpm], plan)
    it.set_state(np.zeros(ms.n), np.zeros(ms.n))
    _, _, dl, W = it.run(n)
    return ru, dl, W
