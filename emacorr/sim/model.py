"""The global gear-rotor-casing model: configuration, physical assembly, modal reduction.

Physical coordinates are the rotor DOFs (6 per shaft node, paper order, plus one torsion
DOF per motor/dynamometer inertia) followed by the casing modal coordinates (the casing
is known only through its modes, Eqs. 12-15).  ``assemble`` builds

    M u'' + (C + Omega G) u' + Omega_dot G u + K u = f_static + f_1x(t) - sum_m h_m W_m + friction

with bearings coupling rotor nodes to the bore means of the casing modes (Eqs. 1, 3),
``Omega`` the input speed (G is per unit input speed, every shaft's spin ratio and sign
folded in), the bow force ``K_s W_d(t)`` and imbalance ``m e Omega^2`` at 1x of each shaft.

``reduce`` transforms the rotor part to modal coordinates (Eqs. 16-19).  The basis is the
undamped rotor on the average bearing stiffness ``K_A`` (Eq. 9) against a rigid casing,
with the mean mesh stiffness of every mesh included so that the mesh modes are in the
basis; all remaining terms (``K_b - K_A``, bearing damping, casing coupling, the mesh
forces) are projected on that basis, densely.  With all modes kept the transformation is
exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla

from ..errors import ParameterError
from .bearings import Bearing
from .casing import CasingModel, rigid_casing
from .condense import condense
from .harmonic import static_solution
from .meshlink import LinearMesh, ToothMesh, standard_geometry
from .rotor import DOF_NAMES, Shaft, build_shaft
from .system import LinearSystem, MeshCoupling

__all__ = [
    "DEFAULT_ROTOR_CUTOFF_HZ",
    "Bow",
    "Drive",
    "GearboxConfig",
    "Imbalance",
    "LinearSystem",
    "MeshSpec",
    "assemble",
    "reduce",
    "shaft_speed_ratios",
]


@dataclass(frozen=True)
class MeshSpec:
    """A gear mesh between node ``driver_node`` of shaft ``driver`` and ``driven_node`` of ``driven``.

    ``gear`` is a :class:`emacorr.sim.gear.GearPairSpec` (the tooth-pair model) or None with
    ``linear_stiffness_n_per_m`` set (constant-stiffness linear mesh, for checks).
    """

    name: str
    driver: str
    driver_node: int
    driven: str
    driven_node: int
    gear: object | None = None
    linear_stiffness_n_per_m: float | None = None
    teeth: tuple[int, int] = (28, 28)          # used by the linear mesh only
    module_m: float = 3.175e-3                 # linear mesh only
    pressure_angle_deg: float = 20.0           # linear mesh only
    damping_ratio: float = 0.05                # c_m = 2 zeta sqrt(k_mean m_e)


@dataclass(frozen=True)
class Drive:
    """Input at ``input_shaft``/``input_node``, load torque at ``load_shaft``/``load_node``.

    ``motor_inertia_kg_m2`` None: constant input speed (the coupling's far end follows the
    nominal rotation exactly).  Otherwise a motor inertia behind the coupling, held at speed
    by a speed controller modelled as a torsional spring-damper to the nominal angle
    (``speed_control_stiffness_nm_per_rad``, ``speed_control_damping_nm_s_per_rad``).
    ``dyno_inertia_kg_m2`` None: the load torque acts on the load node; otherwise on a
    dynamometer inertia behind the load coupling.
    """

    input_shaft: str
    input_node: int
    load_shaft: str
    load_node: int
    load_torque_nm: float = 71.77
    input_coupling_nm_per_rad: float = 2.0e4
    input_coupling_damping_nm_s_per_rad: float = 2.0
    load_coupling_nm_per_rad: float = 2.0e4
    load_coupling_damping_nm_s_per_rad: float = 2.0
    motor_inertia_kg_m2: float | None = None
    dyno_inertia_kg_m2: float | None = None
    speed_control_stiffness_nm_per_rad: float = 5.0e3
    speed_control_damping_nm_s_per_rad: float = 50.0


@dataclass(frozen=True)
class Imbalance:
    """Mass imbalance ``unbalance_kg_m`` (m e) on a shaft node at angle ``phase_deg`` (1x)."""

    shaft: str
    node: int
    unbalance_kg_m: float
    phase_deg: float = 0.0


@dataclass(frozen=True)
class Bow:
    """Residual shaft bow: a half sine between the shaft's outer bearings, ``amplitude_m`` at
    ``node`` (the paper: 0.05 mm at the driver gear), rotating with the shaft at ``phase_deg``.
    Enters as ``K_s W_d`` with ``K_s`` the shaft's own stiffness."""

    shaft: str
    node: int
    amplitude_m: float = 0.05e-3
    phase_deg: float = 0.0


@dataclass(frozen=True, eq=False)
class GearboxConfig:
    shafts: tuple[Shaft, ...]
    bearings: tuple[Bearing, ...]
    meshes: tuple[MeshSpec, ...]
    drive: Drive
    casing: CasingModel | None = None
    imbalances: tuple[Imbalance, ...] = ()
    bows: tuple[Bow, ...] = ()
    rotor_damping_ratio: float = 0.02
    casing_to_rotor: np.ndarray | None = None   # 3x3: rows = rotor X, Y, Z axes in casing coordinates
    name: str = "gearbox"

    def __post_init__(self) -> None:
        names = [s.name for s in self.shafts]
        if len(set(names)) != len(names) or not names:
            raise ParameterError(f"shafts: expected unique, non-empty names, found {names}")
        z = float(self.rotor_damping_ratio)
        if not (np.isfinite(z) and 0 <= z < 1):
            raise ParameterError(f"rotor_damping_ratio: expected 0 <= zeta < 1, found {self.rotor_damping_ratio}")

        def chk(what, shaft, node):
            if shaft not in names:
                raise ParameterError(f"{what}: shaft {shaft!r} not among the shafts {names}")
            n = self.shaft(shaft).n_nodes
            if not 0 <= int(node) < n:
                raise ParameterError(f"{what}: node {node} out of range 0..{n - 1} on shaft {shaft!r}")

        for b in self.bearings:
            chk(f"bearing {b.name!r}", b.shaft, b.node)
        for m in self.meshes:
            chk(f"mesh {m.name!r} driver", m.driver, m.driver_node)
            chk(f"mesh {m.name!r} driven", m.driven, m.driven_node)
            if m.gear is None and m.linear_stiffness_n_per_m is None:
                raise ParameterError(f"mesh {m.name!r}: expected a gear spec or linear_stiffness_n_per_m")
            if m.linear_stiffness_n_per_m is not None and not (np.isfinite(m.linear_stiffness_n_per_m) and m.linear_stiffness_n_per_m > 0):
                raise ParameterError(f"mesh {m.name!r}.linear_stiffness_n_per_m: expected > 0, found {m.linear_stiffness_n_per_m}")
        d = self.drive
        chk("drive input", d.input_shaft, d.input_node)
        chk("drive load", d.load_shaft, d.load_node)
        for key in ("load_torque_nm", "input_coupling_nm_per_rad", "load_coupling_nm_per_rad"):
            x = float(getattr(d, key))
            if key == "load_torque_nm" and np.isfinite(x) and x < 0:
                raise ParameterError(
                    f"drive.load_torque_nm: expected a finite value >= 0, found {x:g}: a reversed load puts the "
                    "coast flanks in contact, which the mesh law does not model (one flank, no backlash; docs/sim.md). "
                    "For power flowing the other way, swap input_shaft/input_node with load_shaft/load_node in "
                    "[drive] and driver/driven (with their nodes) in [[meshes]], and give a positive torque")
            if not np.isfinite(x) or x < 0:
                raise ParameterError(f"drive.{key}: expected a finite value >= 0, found {x}")
        for i in self.imbalances:
            chk("imbalance", i.shaft, i.node)
            if not np.isfinite(i.unbalance_kg_m) or not np.isfinite(i.phase_deg):
                raise ParameterError(f"imbalance on {i.shaft!r}: unbalance_kg_m and phase_deg must be finite")
        for b in self.bows:
            chk("bow", b.shaft, b.node)
            if not np.isfinite(b.amplitude_m) or not np.isfinite(b.phase_deg):
                raise ParameterError(f"bow on {b.shaft!r}: amplitude_m and phase_deg must be finite")
        cas = self.casing if self.casing is not None else rigid_casing(sorted({b.bore for b in self.bearings}))
        missing = [b.bore for b in self.bearings if b.bore not in cas.bore_shapes]
        if missing:
            raise ParameterError(f"bearings: bores {missing} not in the casing model (bores: {sorted(cas.bore_shapes)})")
        object.__setattr__(self, "casing", cas)

    def shaft(self, name: str) -> Shaft:
        for s in self.shafts:
            if s.name == name:
                return s
        raise ParameterError(f"shaft {name!r}: not among {[s.name for s in self.shafts]}")


def _mesh_teeth(m: MeshSpec) -> tuple[int, int]:
    if m.gear is not None:
        return int(m.gear.teeth_driver), int(m.gear.teeth_driven)
    return int(m.teeth[0]), int(m.teeth[1])


def shaft_speed_ratios(cfg: GearboxConfig) -> dict[str, float]:
    """Signed spin speed of every shaft per unit input speed (+ = about rotor +Z); external meshes
    reverse the direction and scale by the tooth ratio."""
    r = {cfg.drive.input_shaft: 1.0}
    for _ in range(len(cfg.meshes) + 1):
        for m in cfg.meshes:
            z1, z2 = _mesh_teeth(m)
            if m.driver in r and m.driven not in r:
                r[m.driven] = -r[m.driver] * z1 / z2
            elif m.driven in r and m.driver not in r:
                r[m.driver] = -r[m.driven] * z2 / z1
    for s in cfg.shafts:
        if s.name not in r:
            raise ParameterError(f"shaft {s.name!r}: not connected to the input shaft {cfg.drive.input_shaft!r} by any mesh")
    return r


def _law(m: MeshSpec, dist: float, j1: float, j2: float):
    """The force law of one mesh at the actual centre distance, with its mesh damping."""
    if m.gear is not None:
        spec = m.gear
        if getattr(spec, "center_distance_m", None) is None:
            spec = replace(spec, center_distance_m=dist)
        elif abs(spec.center_distance_m - dist) > 1e-5:
            raise ParameterError(f"mesh {m.name!r}.center_distance_m: {spec.center_distance_m:g} m but the shaft "
                                 f"centres are {dist:g} m apart")
        law = ToothMesh.from_spec(spec)
    else:
        z1, z2 = m.teeth
        rb1, rb2, alpha = standard_geometry(z1, z2, m.module_m, m.pressure_angle_deg, dist)
        law = LinearMesh(float(m.linear_stiffness_n_per_m), 0.0, z1, z2, rb1, rb2, alpha)
    me = 1.0 / (law.base_radius_driver_m**2 / j1 + law.base_radius_driven_m**2 / j2)
    zeta = m.damping_ratio if m.gear is None else getattr(m.gear, "mesh_damping_ratio", m.damping_ratio)
    return law.with_damping(2 * zeta * math.sqrt(law.k_mean_n_per_m * me))


def assemble(cfg: GearboxConfig) -> LinearSystem:
    """The physical system (rotor DOFs + casing modal coordinates)."""
    from .._blas import blas_threads

    with blas_threads(1):
        return _assemble(cfg)


def _assemble(cfg: GearboxConfig) -> LinearSystem:
    models = [build_shaft(s) for s in cfg.shafts]
    ratios = shaft_speed_ratios(cfg)
    offs = {}
    o = 0
    labels = []
    for mdl in models:
        offs[mdl.shaft.name] = o
        labels += [f"{mdl.shaft.name}:{k}:{d}" for k in range(mdl.shaft.n_nodes) for d in DOF_NAMES]
        o += mdl.K.shape[0]
    d = cfg.drive
    aux = []
    if d.motor_inertia_kg_m2 is not None:
        aux.append(("motor", float(d.motor_inertia_kg_m2)))
    if d.dyno_inertia_kg_m2 is not None:
        aux.append(("dyno", float(d.dyno_inertia_kg_m2)))
    for nm, J in aux:
        if not (np.isfinite(J) and J > 0):
            raise ParameterError(f"drive.{nm}_inertia_kg_m2: expected > 0, found {J}")
    aux_idx = {nm: o + i for i, (nm, _) in enumerate(aux)}
    labels += [f"{nm}:theta_t" for nm, _ in aux]
    nr = o + len(aux)
    cas = cfg.casing
    nc = cas.n_modes
    nz = cas.n_static  # residual-flexibility coordinates: unit stiffness, no mass, no damping
    n = nr + nc + nz

    def idx(shaft, node, dof):
        return offs[shaft] + 6 * int(node) + DOF_NAMES.index(dof)

    M = np.zeros((n, n))
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    G = np.zeros((n, n))
    Ks = np.zeros((nr, nr))  # shaft-only stiffness for the bow
    for mdl in models:
        s = slice(offs[mdl.shaft.name], offs[mdl.shaft.name] + mdl.K.shape[0])
        M[s, s] = mdl.M
        K[s, s] = mdl.K
        Ks[s, s] = mdl.K
        G[s, s] = mdl.G * ratios[mdl.shaft.name]
    for nm, J in aux:
        M[aux_idx[nm], aux_idx[nm]] = J

    def spring(i, j, k, c):
        for a, b, sg in ((i, i, 1), (j, j, 1), (i, j, -1), (j, i, -1)):
            if a is None or b is None:
                continue
            K[a, b] += sg * k
            C[a, b] += sg * c

    tin = idx(d.input_shaft, d.input_node, "theta_t")
    if "motor" in aux_idx:
        spring(tin, aux_idx["motor"], d.input_coupling_nm_per_rad, d.input_coupling_damping_nm_s_per_rad)
        spring(aux_idx["motor"], None, d.speed_control_stiffness_nm_per_rad, d.speed_control_damping_nm_s_per_rad)
    else:
        spring(tin, None, d.input_coupling_nm_per_rad, d.input_coupling_damping_nm_s_per_rad)
    tld = idx(d.load_shaft, d.load_node, "theta_t")
    f_static = np.zeros(n)
    load_sign = -np.sign(ratios[d.load_shaft])
    if "dyno" in aux_idx:
        spring(tld, aux_idx["dyno"], d.load_coupling_nm_per_rad, d.load_coupling_damping_nm_s_per_rad)
        f_static[aux_idx["dyno"]] = load_sign * d.load_torque_nm
    else:
        f_static[tld] = load_sign * d.load_torque_nm

    # casing modes
    if nc:
        wc = 2 * np.pi * cas.frequency_hz
        s = slice(nr, nr + nc)
        K[s, s] += np.diag(wc**2)
        C[s, s] += np.diag(2 * cas.damping_ratio * wc)
        M[s, s] += np.eye(nc)
    if nz:
        K[nr + nc:, nr + nc:] += np.eye(nz)
    R = _casing_to_rotor(cfg)
    Kr0 = K[:nr, :nr].copy()
    KA = np.zeros((nr, nr))
    for b in cfg.bearings:
        D = np.zeros((3, n))
        for a, dof in enumerate(("X", "Y", "Z")):
            D[a, idx(b.shaft, b.node, dof)] = 1.0
        D[:, nr:nr + nc] = -R @ cas.bore_shapes[b.bore]
        Dc = D.copy()  # the bearing damper acts on the modal part of the bore motion
        if nz:
            D[:, nr + nc:] = -R @ cas.residual.bore_shapes[b.bore]
        K += D.T @ b.stiffness_n_per_m @ D
        C += Dc.T @ b.damping_n_s_per_m @ Dc
        Dr = D[:, :nr]
        KA += Dr.T @ b.average_stiffness @ Dr

    # meshes
    couplings = []
    centre = {s.name: np.array(s.centre_xy_m) for s in cfg.shafts}
    for m in cfg.meshes:
        c1, c2 = centre[m.driver], centre[m.driven]
        dist = float(np.linalg.norm(c2 - c1))
        if dist <= 0:
            raise ParameterError(f"mesh {m.name!r}: shafts {m.driver!r} and {m.driven!r} have the same centre")
        it1, it2 = idx(m.driver, m.driver_node, "theta_t"), idx(m.driven, m.driven_node, "theta_t")
        law = _law(m, dist, M[it1, it1], M[it2, it2])
        e12 = (c2 - c1) / dist
        t = np.array([-e12[1], e12[0]])
        sig = float(np.sign(ratios[m.driver]))
        a = law.pressure_angle_rad
        nvec = sig * math.cos(a) * t + math.sin(a) * e12
        pvec = np.array([-nvec[1], nvec[0]])  # in-plane normal to the line of action (sliding direction)
        h = np.zeros(n)
        p = np.zeros(n)
        gd = np.zeros(n)
        gn = np.zeros(n)
        ix1, iy1 = idx(m.driver, m.driver_node, "X"), idx(m.driver, m.driver_node, "Y")
        ix2, iy2 = idx(m.driven, m.driven_node, "X"), idx(m.driven, m.driven_node, "Y")
        h[[ix1, iy1]] = nvec
        h[[ix2, iy2]] = -nvec
        h[it1] = sig * law.base_radius_driver_m
        h[it2] = sig * law.base_radius_driven_m
        # Friction (gear.py convention): F_f acts on the driver tooth along tau = sig * (z x n),
        # the driver surface's direction of motion normal to the line of action, and -F_f on the
        # driven tooth; the moments are positive in each gear's own sense of rotation
        # (driver sig, driven -sig about +Z).
        p[[ix1, iy1]] = sig * pvec
        p[[ix2, iy2]] = -sig * pvec
        gd[it1] = sig
        gn[it2] = -sig
        orbit = np.zeros((4, n))
        orbit[0, ix1] = orbit[1, iy1] = orbit[2, ix2] = orbit[3, iy2] = 1.0
        z1, _ = _mesh_teeth(m)
        couplings.append(MeshCoupling(m.name, law, h, p, gd, gn, z1 * abs(ratios[m.driver]), orbit))

    # excitation at 1x of each shaft
    names = [s.name for s in cfg.shafts]
    ns = len(names)
    Pic, Pis, Pbc, Pbs = (np.zeros((ns, n)) for _ in range(4))
    for im in cfg.imbalances:
        k = names.index(im.shaft)
        ph = math.radians(im.phase_deg)
        ix, iy = idx(im.shaft, im.node, "X"), idx(im.shaft, im.node, "Y")
        r = ratios[im.shaft]
        me = im.unbalance_kg_m * r * r  # force per Omega_input^2
        # F = me Omega_s^2 (cos(r phi + ph), sin(r phi + ph))
        Pic[k, ix] += me * math.cos(ph)
        Pic[k, iy] += me * math.sin(ph)
        Pis[k, ix] += -me * math.sin(ph)
        Pis[k, iy] += me * math.cos(ph)
    for bw in cfg.bows:
        k = names.index(bw.shaft)
        sh = cfg.shaft(bw.shaft)
        shape, slope = _bow_shape(cfg, sh, bw)
        wc = np.zeros(nr)
        ws = np.zeros(nr)
        ph = math.radians(bw.phase_deg)
        base = offs[bw.shaft]
        for j in range(sh.n_nodes):
            # W_d = a(z) (cos(r phi + ph), sin(r phi + ph)) in X, Y with slopes a'(z)
            for dof, val in (("X", shape[j]), ("theta_x", slope[j])):
                i = base + 6 * j + DOF_NAMES.index(dof)
                wc[i] += val * math.cos(ph)
                ws[i] += -val * math.sin(ph)
            for dof, val in (("Y", shape[j]), ("theta_y", slope[j])):
                i = base + 6 * j + DOF_NAMES.index(dof)
                wc[i] += val * math.sin(ph)
                ws[i] += val * math.cos(ph)
        Pbc[k, :nr] += Ks @ wc
        Pbs[k, :nr] += Ks @ ws
    hr = np.array([ratios[s] for s in names])

    # rotor modal damping: C += M Phi diag(2 zeta w) Phi^T M on the full basis
    w_all, Phi = _rotor_basis(Kr0, KA, M[:nr, :nr], couplings, nr)
    if cfg.rotor_damping_ratio > 0:
        Mp = M[:nr, :nr] @ Phi
        C[:nr, :nr] += Mp @ np.diag(2 * cfg.rotor_damping_ratio * w_all) @ Mp.T

    sens = np.zeros((len(cas.sensor_names), n))
    sens[:, nr:nr + nc] = cas.sensor_shapes
    if nz:
        sens[:, nr + nc:] = cas.residual.sensor_shapes
    static = np.zeros(n, bool)
    static[nr + nc:] = True
    return LinearSystem(M, K, C, G, f_static, hr, Pic, Pis, Pbc, Pbs, tuple(couplings), sens,
                        cas.sensor_names, nr, tuple(labels), None, None, cfg, static_mask=static)


def _bow_shape(cfg, sh: Shaft, bw: Bow):
    nodes = sorted(b.node for b in cfg.bearings if b.shaft == sh.name)
    z = sh.node_z_m
    if len(nodes) >= 2:
        za, zb = z[nodes[0]], z[nodes[-1]]
    else:
        za, zb = z[0], z[-1]
    L = zb - za
    arg = np.pi * (z - za) / L
    ref = math.sin(np.pi * (z[bw.node] - za) / L)
    if abs(ref) < 1e-6:
        raise ParameterError(f"bow on {sh.name!r}: node {bw.node} is at a bearing; the bow amplitude must be "
                             f"given at a node between the bearings")
    a = bw.amplitude_m / ref
    return a * np.sin(arg), a * np.pi / L * np.cos(arg)


def _casing_to_rotor(cfg: GearboxConfig) -> np.ndarray:
    return casing_to_rotor(cfg.casing, cfg.casing_to_rotor)


def casing_to_rotor(casing: CasingModel, override=None) -> np.ndarray:
    """3x3 matrix taking casing-frame vectors to the rotor frame: rotor +Z = the casing's shaft
    axis, rotor +X = the casing axis most perpendicular to it (orthogonalised), +Y = Z x X.
    For the default housing (+X along the shafts): rotor X = casing Y, rotor Y = casing Z."""
    if override is not None:
        R = np.asarray(override, float)
        if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-9):
            raise ParameterError("casing_to_rotor: expected a 3x3 rotation matrix")
        return R
    ez = np.asarray(casing.shaft_axis, float)
    # rotor X: the casing axis most perpendicular to the shaft axis, made orthogonal
    cand = np.eye(3)[np.argmin(np.abs(ez))]
    ex = cand - ez * (cand @ ez)
    ex /= np.linalg.norm(ex)
    ey = np.cross(ez, ex)
    return np.vstack([ex, ey, ez])


def _basis_stiffness(Kr, KA, couplings, nr):
    Kb = Kr + KA
    for c in couplings:
        h = c.h[:nr]
        Kb = Kb + c.law.k_mean_n_per_m * np.outer(h, h)
    return 0.5 * (Kb + Kb.T)


def _rotor_basis(Kr, KA, Mr, couplings, nr):
    Kb = _basis_stiffness(Kr, KA, couplings, nr)
    w2, Phi = sla.eigh(Kb, Mr)
    w2 = np.clip(w2, 0, None)
    return np.sqrt(w2), Phi


DEFAULT_ROTOR_CUTOFF_HZ = 12000.0
"""Default rotor basis cut-off (``[run] rotor_mode_cutoff_hz``), measured against the converged
reference of the NASA rig sweep (tests/sim/test_sim_convergence.py, docs/sim.md "Basis
convergence"): with the casing band at 1.5 x the highest line, 8 / 10 / 12 / 16 kHz leave the worst
mesh line 7.1 / 5.3 / 5.3 / 5.0 % off (ETDRK4; RK4: 7.7 / 6.0 / 6.5 / 5.5 %) and the DTE 5.3 / 3.0 /
1.7 % (8-12 kHz, RK4; ETDRK4's step at 1000 rpm sets its DTE error, 3.7-3.9 %); the former 8 kHz
with the 1.25 band, 21 %."""


def reduce(sys: LinearSystem, cutoff_hz: float | None = DEFAULT_ROTOR_CUTOFF_HZ, *, min_modes: int = 1,
           rotor_residual: bool = True) -> LinearSystem:
    """Modal reduction of the rotor part: keep rotor basis modes up to ``cutoff_hz`` (None: all).

    Static + dynamic split: the physical static equilibrium ``u_s`` under the load torque
    (nonlinear mesh law at ``s = 0``) is solved in the FULL physical model, and only the
    motion about it, ``u = u_s + T q``, is reduced.  The modal load is ``T^T (f - K u_s)``
    and each mesh compression is ``delta = delta_s + h^T T q``; so truncation never spoils
    the static torque balance ``W_s = T_load / r_b``.

    Residual flexibility (``rotor_residual``, default on): the rotor modes above the cut-off are
    kept as static coordinates and condensed (:mod:`emacorr.sim.condense`) together with the
    casing's residual coordinates, so their static compliance at the mesh and bearings stays in
    the model; ``rotor_residual=False`` drops them (the plain truncation).
    """
    from .._blas import blas_threads

    with blas_threads(1):
        return _reduce(sys, cutoff_hz, min_modes, rotor_residual)


def _reduce(sys: LinearSystem, cutoff_hz, min_modes, rotor_residual=True) -> LinearSystem:
    if sys.T is not None:
        raise ParameterError("reduce: the system is already modal")
    nr = sys.n_rotor
    KA = np.zeros((nr, nr))
    cfg = sys.config
    # rebuild K_A exactly as in assemble (bearing rows of the rotor part)
    labels = {lab: i for i, lab in enumerate(sys.rotor_labels)}
    for b in cfg.bearings:
        D = np.zeros((3, nr))
        for a, dof in enumerate(("X", "Y", "Z")):
            D[a, labels[f"{b.shaft}:{b.node}:{dof}"]] = 1.0
        KA += D.T @ b.average_stiffness @ D
    Kr_only = _rotor_only_stiffness(sys, cfg)
    w, Phi = _rotor_basis(Kr_only, KA, sys.M[:nr, :nr], sys.meshes, nr)
    trunc = np.zeros(0, int)
    if cutoff_hz is not None:
        if not (np.isfinite(cutoff_hz) and cutoff_hz > 0):
            raise ParameterError(f"rotor_mode_cutoff_hz: expected > 0, found {cutoff_hz}")
        keep = np.flatnonzero(w / (2 * np.pi) <= cutoff_hz)
        if len(keep) < min_modes:
            keep = np.arange(min(min_modes, len(w)))
        trunc = np.setdiff1d(np.arange(len(w)), keep) if rotor_residual else trunc
    else:
        keep = np.arange(len(w))
    stat = np.zeros(sys.n, bool) if sys.static_mask is None else np.asarray(sys.static_mask, bool)
    cas_dyn = np.flatnonzero(~stat[nr:]) + nr
    cas_st = np.flatnonzero(stat[nr:]) + nr
    nk, nt = len(keep), len(trunc)
    cols = nk + len(cas_dyn) + nt + len(cas_st)
    T = np.zeros((sys.n, cols))
    T[:nr, :nk] = Phi[:, keep]
    T[cas_dyn, nk + np.arange(len(cas_dyn))] = 1.0
    T[:nr, nk + len(cas_dyn):nk + len(cas_dyn) + nt] = Phi[:, trunc]
    T[cas_st, nk + len(cas_dyn) + nt + np.arange(len(cas_st))] = 1.0
    static = np.zeros(cols, bool)
    static[nk + len(cas_dyn):] = True

    us = static_solution(sys)

    def pr(A):
        return T.T @ A @ T

    def pv(P):
        return P @ T

    meshes = tuple(replace(c, h=c.h @ T, p_friction=c.p_friction @ T, g_driver=c.g_driver @ T, g_driven=c.g_driven @ T,
                           orbit_rows=c.orbit_rows @ T, delta0=c.delta0 + float(c.h @ us),
                           orbit0=c.orbit0 + c.orbit_rows @ us) for c in sys.meshes)
    f_mod = (sys.f_static - sys.K @ us) @ T
    out = LinearSystem(pr(sys.M), pr(sys.K), pr(sys.C), pr(sys.G), f_mod, sys.harmonic_ratio,
                       pv(sys.P_imb_c), pv(sys.P_imb_s), pv(sys.P_bow_c), pv(sys.P_bow_s), meshes,
                       sys.sensor_rows @ T, sys.sensor_names, nk, sys.rotor_labels, T, w[keep] / (2 * np.pi), cfg,
                       sys)
    return condense(out, static, nt)


def _rotor_only_stiffness(sys: LinearSystem, cfg: GearboxConfig) -> np.ndarray:
    """Rotor block of K without the bearings (shafts and drive springs)."""
    nr = sys.n_rotor
    K = np.array(sys.K[:nr, :nr])
    labels = {lab: i for i, lab in enumerate(sys.rotor_labels)}
    for b in cfg.bearings:
        D = np.zeros((3, nr))
        for a, dof in enumerate(("X", "Y", "Z")):
            D[a, labels[f"{b.shaft}:{b.node}:{dof}"]] = 1.0
        K -= D.T @ b.stiffness_n_per_m @ D
    return K
