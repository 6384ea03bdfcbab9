"""The linear part of the gear-rotor-casing model plus its mesh couplings (:class:`LinearSystem`),
in physical or modal coordinates; built by :func:`emacorr.sim.model.assemble` and
:func:`emacorr.sim.model.reduce`, used by the harmonic, static and time solvers."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["LinearSystem", "MeshCoupling", "ResidualMaps"]


@dataclass(frozen=True, eq=False)
class MeshCoupling:
    """One mesh in system coordinates: delta = h . u; generalised forces -h_f W + p F_f + gd M_d + gn M_n,
    with ``h_f = h_force`` (None: ``h``).  They differ only after a static condensation of a system
    whose stiffness is not symmetric (cross-coupled bearings, condense.py): the compression is an
    output row, condensed with ``K_ss^-1 K_sd``; the normal force's direction a force row, condensed
    with ``K_ss^-T K_ds^T``."""

    name: str
    law: object            # LinearMesh | ToothMesh
    h: np.ndarray
    p_friction: np.ndarray
    g_driver: np.ndarray
    g_driven: np.ndarray
    order: float           # mesh cycles per input revolution
    orbit_rows: np.ndarray  # (4, n): driver X, Y, driven X, Y
    delta0: float = 0.0     # compression offset: delta = delta0 + h . u (static part of a modal system)
    orbit0: np.ndarray = field(default_factory=lambda: np.zeros(4))
    h_force: np.ndarray | None = None

    @property
    def hf(self) -> np.ndarray:
        """The normal force's generalised-force row (``h_force``, or ``h`` where they are the same)."""
        return self.h if self.h_force is None else self.h_force


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """Matrices of the linear part plus the mesh couplings, in physical or modal coordinates.

    Excitation ``f_static + sum_s [cos(r_s phi) (Omega^2 Pi_c + Pb_c) + sin(r_s phi) (Omega^2 Pi_s + Pb_s)]``
    with ``phi`` the input angle and ``r_s`` each shaft's signed ratio (rows of ``harmonic_ratio``).
    """

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    f_static: np.ndarray
    harmonic_ratio: np.ndarray
    P_imb_c: np.ndarray
    P_imb_s: np.ndarray
    P_bow_c: np.ndarray
    P_bow_s: np.ndarray
    meshes: tuple[MeshCoupling, ...]
    sensor_rows: np.ndarray        # (n_s, n) acceleration rows
    sensor_names: tuple[str, ...]
    n_rotor: int
    rotor_labels: tuple[str, ...]
    T: np.ndarray | None = None    # physical <- modal (None for a physical system)
    basis_frequency_hz: np.ndarray | None = None
    config: object | None = None  # the GearboxConfig
    physical: LinearSystem | None = None  # the physical system a modal one was reduced from
    static_mask: np.ndarray | None = None  # physical: coordinates without mass (residual flexibility)
    residual: ResidualMaps | None = None   # modal: what the condensed static coordinates add (condense.py)

    @property
    def n(self) -> int:
        return self.K.shape[0]

    @property
    def mesh_orders(self) -> np.ndarray:
        return np.array([m.order for m in self.meshes])


@dataclass(frozen=True, eq=False)
class ResidualMaps:
    """The static (condensed) coordinates of a modal system, seen through the meshes.

    With ``G4_m = [-W + k_m (D - delta_s) + c delta_1x', F_f, M_d, M_n]`` the generalised force
    components of mesh m (rows h, p, g_driver, g_driven), the static coordinates add
    ``rho_m = sum_m' delta[m, m'] . G4_m'`` to the compression of mesh m,
    ``sensor[:, m', :] . G4_m'`` to the sensor displacements and ``orbit[m, :, m', :] . G4_m'``
    to the orbits.  ``delta_c`` (n_m,) is the constant compression of the static coordinates
    under the modal static load; ``k_mean`` the mean mesh stiffness each mesh was condensed with.
    """

    delta: np.ndarray      # (n_m, n_m, 4)
    sensor: np.ndarray     # (n_s, n_m, 4)
    orbit: np.ndarray      # (n_m, 4, n_m, 4)
    delta_c: np.ndarray    # (n_m,)
    k_mean: np.ndarray     # (n_m,)
    n_static: int
    n_rotor_static: int
    forcing: dict | None = None  # {"delta"|"sensor"|"orbit": (4, n_out, n_shafts)} static response to the
                                 # 1x loads P_bow_c, P_bow_s, P_imb_c, P_imb_s (rows of each family)
    load_delta: np.ndarray | None = None  # (n_m, n_physical): compression of the static coordinates per unit
                                          # static PHYSICAL load f (h_s K'_ss^-1 T_s^T f; the run-up's inertia load)
