"""FEModel and build_housing: mesh + pyfe3d elements + supports -> sparse K, M with labelled DOFs."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..dofs import Dofs
from ..errors import ParameterError
from ..geometry import ElementBlock, Geometry
from .config import HousingConfig
from .elements import beam_matrices, point_mass_matrix, shell_matrices, spring_matrices, to_csr
from .mesh import mesh_housing

__all__ = ["BeamSection", "Bore", "Boundary", "FEModel", "build_housing", "model_from_arrays"]

DOF = 6


@dataclass(frozen=True, eq=False)
class Bore:
    """A bearing bore: ring of nodes on the bore circle in an end wall.

    ``name`` e.g. "shaft1_front"; ``shaft`` 0 or 1 (shaft 1 at the smaller y);
    ``wall`` "end_x-" (front) or "end_x+" (rear); ``centre_m`` (3,) global;
    ``node_ids`` the ring nodes in angular order; ``radius_m``.
    """

    name: str
    shaft: int
    wall: str
    centre_m: np.ndarray
    node_ids: np.ndarray
    radius_m: float


@dataclass(frozen=True, eq=False)
class Boundary:
    """Supports: ``kind`` "clamped" / "springs" / "free" / "custom"; ``fixed_dofs`` the
    indices (into ``FEModel.dofs``) held at zero; ``support_node_ids`` the bolted nodes;
    ``ground_node_ids`` the fixed ends of the mounting springs; ``description`` text."""

    kind: str
    fixed_dofs: np.ndarray
    support_node_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    ground_node_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    description: str = ""

    @property
    def is_supported(self) -> bool:
        return len(self.fixed_dofs) > 0


@dataclass(frozen=True, eq=False)
class BeamSection:
    """Cross section of a block of beam elements (for export): rectangle ``width_m`` (element
    local z) x ``height_m`` (local y), orientation vector (global) lying in the local x-y plane."""

    name: str
    element_ids: np.ndarray
    width_m: float
    height_m: float
    orientation: np.ndarray


@dataclass(frozen=True, eq=False)
class FEModel:
    """An assembled FE model (SI units, 6 DOFs per node, global frame).

    ``K``, ``M``: (n_dof, n_dof) CSR over ``dofs`` (node-major, labels "n:+X".."n:+RZ").
    ``geometry``: nodes (m) and element blocks "quad4", "beam2", "spring", "point".
    ``boundary``: the supports; ``free`` the indices of the unconstrained DOFs.
    ``bores``, ``sensors`` (name -> node id), ``shaft_axis`` (unit vector, +X).
    ``shell_thickness_m`` per quad4 element, ``beam_sections``, ``point_masses``
    ((node ids, kg)), ``springs`` ((element ids, (n, 3) kx, ky, kz in N/m per spring)), material in
    ``material`` = (E Pa, nu, rho kg/m^3), ``damping_ratio`` for the modes.
    """

    K: sp.csr_matrix
    M: sp.csr_matrix
    dofs: Dofs
    geometry: Geometry
    boundary: Boundary
    bores: tuple[Bore, ...] = ()
    sensors: dict[str, int] = field(default_factory=dict)
    shaft_axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    shell_thickness_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    beam_sections: tuple[BeamSection, ...] = ()
    point_masses: tuple[np.ndarray, np.ndarray] = field(default_factory=lambda: (np.zeros(0, np.int64), np.zeros(0)))
    springs: tuple[tuple[np.ndarray, np.ndarray], ...] = ()
    material: tuple[float, float, float] = (207e9, 0.3, 7850.0)
    damping_ratio: float = 0.01
    config: HousingConfig | None = None
    name: str = "housing"

    @property
    def n_nodes(self) -> int:
        return self.geometry.n_nodes

    @property
    def n_dof(self) -> int:
        return len(self.dofs)

    @property
    def n_elements(self) -> int:
        return int(sum(len(b) for b in self.geometry.elements))

    @property
    def free(self) -> np.ndarray:
        mask = np.ones(self.n_dof, bool)
        mask[self.boundary.fixed_dofs] = False
        return np.flatnonzero(mask)

    @property
    def free_dofs(self) -> Dofs:
        return self.dofs[self.free]

    def reduced(self) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """K and M restricted to the free DOFs."""
        f = self.free
        return self.K[f][:, f].tocsr(), self.M[f][:, f].tocsr()

    @property
    def total_mass_kg(self) -> float:
        """Translational mass (sum of the X-X block of M), for checks."""
        ix = np.flatnonzero(self.dofs.direction == 1)
        return float(self.M[ix][:, ix].sum())

    def __repr__(self) -> str:
        return (f"FEModel({self.name!r}: {self.n_nodes} nodes, {self.n_dof} DOFs "
                f"({len(self.free)} free), {self.n_elements} elements, {self.boundary.kind})")


def _node_dofs(node_ids: np.ndarray) -> Dofs:
    n = len(node_ids)
    return Dofs(np.repeat(node_ids, DOF), np.tile(np.arange(1, 7), n), np.ones(n * DOF, np.int64))


def _rect_torsion(a: float, b: float) -> float:
    """Saint-Venant torsion constant of an a x b rectangle (Roark approximation)."""
    a, b = max(a, b), min(a, b)
    return a * b**3 * (1.0 / 3.0 - 0.21 * (b / a) * (1 - (b / a) ** 4 / 12.0))


def _line_segments(xyz, quads, mask_nodes, along: int) -> np.ndarray:
    """Consecutive node pairs (row indices) along axis ``along`` among ``mask_nodes`` that are quad edges."""
    nodes = np.flatnonzero(mask_nodes)
    if len(nodes) < 2:
        return np.zeros((0, 2), np.int64)
    nodes = nodes[np.argsort(xyz[nodes, along], kind="stable")]
    pairs = np.column_stack([nodes[:-1], nodes[1:]])
    n = len(xyz)
    edges = np.vstack([quads[:, [0, 1]], quads[:, [1, 2]], quads[:, [2, 3]], quads[:, [3, 0]]])
    ekey = np.unique(np.minimum(edges[:, 0], edges[:, 1]) * n + np.maximum(edges[:, 0], edges[:, 1]))
    pkey = np.minimum(pairs[:, 0], pairs[:, 1]) * n + np.maximum(pairs[:, 0], pairs[:, 1])
    return pairs[np.isin(pkey, ekey)]


def _tributary_lengths(xyz, edge_masks, edges) -> np.ndarray:
    """Per node: half the length of the adjacent bolt-line segments (summed over the edges)."""
    out = np.zeros(len(xyz))
    for e in edges:
        nodes = np.flatnonzero(edge_masks[e])
        along = 1 if e.startswith("x") else 0
        nodes = nodes[np.argsort(xyz[nodes, along], kind="stable")]
        seg = np.diff(xyz[nodes, along])
        half = np.zeros(len(nodes))
        half[:-1] += 0.5 * seg
        half[1:] += 0.5 * seg
        out[nodes] += half
    return out


def build_housing(cfg: HousingConfig | None = None) -> FEModel:
    """Mesh and assemble the housing of ``cfg`` (None: the NASA-rig defaults).

    Node ids run 1..n in mesh order; spring ground nodes (mounting "springs")
    follow.  Elements: quad4 shells (walls, bosses), beam2 (flanges, ribs),
    spring (mounting), point (bearing and lumped masses).
    """
    from .config import load_config

    cfg = load_config() if cfg is None else cfg
    mesh = mesh_housing(cfg)
    E, nu, rho = cfg.youngs_modulus_pa, cfg.poisson_ratio, cfg.density_kg_m3
    xyz = mesh.xyz_m
    n_mesh = len(xyz)
    L, W = cfg.length_x_m, cfg.width_y_m
    tol = 1e-9

    # bolt-line nodes: bottom edges
    bottom = np.abs(xyz[:, 2]) < tol
    edge_masks = {
        "x-": bottom & (np.abs(xyz[:, 0] + L / 2) < tol),
        "x+": bottom & (np.abs(xyz[:, 0] - L / 2) < tol),
        "y-": bottom & (np.abs(xyz[:, 1] + W / 2) < tol),
        "y+": bottom & (np.abs(xyz[:, 1] - W / 2) < tol),
    }
    bolt_mask = np.zeros(n_mesh, bool)
    for e in cfg.bolt_edges:
        bolt_mask |= edge_masks[e]
    bolt_rows = np.flatnonzero(bolt_mask)

    # ground nodes for springs
    ground_rows = np.zeros(0, np.int64)
    if cfg.mounting == "springs":
        ground_rows = n_mesh + np.arange(len(bolt_rows))
        xyz = np.vstack([xyz, xyz[bolt_rows]])
    n_nodes = len(xyz)
    node_ids = np.arange(1, n_mesh + 1, dtype=np.int64)
    if len(ground_rows):
        base = 10 ** len(str(n_mesh))
        node_ids = np.concatenate([node_ids, base + 1 + np.arange(len(ground_rows))])
    n_dof = DOF * n_nodes

    Kparts, Mparts = [], []
    ks, ms = shell_matrices(xyz, mesh.quads, mesh.quad_thickness_m, youngs_modulus_pa=E, poisson_ratio=nu, density_kg_m3=rho)
    Kparts.append(ks)
    Mparts.append(ms)
    blocks = []
    next_id = 1
    quad_ids = np.arange(next_id, next_id + len(mesh.quads))
    next_id += len(mesh.quads)
    blocks.append(ElementBlock("quad4", quad_ids, node_ids[mesh.quads], fe_descriptor=94, properties=mesh.quad_wall))

    beam_conn, beam_secs = [], []
    wall_axis = {"top": (2, cfg.height_z_m), "bottom": (2, 0.0), "side_y-": (1, -W / 2), "side_y+": (1, W / 2),
                 "end_x-": (0, -L / 2), "end_x+": (0, L / 2)}
    axis_code = {"x": 0, "y": 1, "z": 2}
    lines = []
    if cfg.flange_width_m > 0:
        for e in cfg.bolt_edges:
            along = 1 if e.startswith("x") else 0
            lines.append((f"flange_{e}", edge_masks[e], along, cfg.flange_width_m, cfg.flange_thickness_m, np.array([0.0, 0.0, 1.0])))
    for k, rib in enumerate(cfg.ribs):
        wa, wv = wall_axis[rib.wall]
        along = axis_code[rib.along]
        across = ({0, 1, 2} - {wa, along}).pop()
        m = (np.abs(xyz[:n_mesh, wa] - wv) < tol) & (np.abs(xyz[:n_mesh, across] - rib.position_m) < 1e-7)
        normal = np.zeros(3)
        normal[wa] = 1.0
        lines.append((f"rib{k + 1}_{rib.wall}", m, along, rib.width_m, rib.height_m, normal))
    for name, mask, along, width, height, orient in lines:
        seg = _line_segments(xyz[:n_mesh], mesh.quads, mask[:n_mesh], along)
        if len(seg) == 0:
            raise ParameterError(f"HousingConfig: {name} finds no mesh line to lie on")
        A = width * height
        izz = width * height**3 / 12.0  # bending about local z: height along local y (= orient)
        iyy = height * width**3 / 12.0
        kb, mb = beam_matrices(xyz, seg, area_m2=A, iyy_m4=iyy, izz_m4=izz, j_m4=_rect_torsion(width, height),
                               orientation=orient, youngs_modulus_pa=E, poisson_ratio=nu, density_kg_m3=rho)
        Kparts.append(kb)
        Mparts.append(mb)
        ids = np.arange(next_id, next_id + len(seg))
        next_id += len(seg)
        beam_conn.append((ids, seg))
        beam_secs.append(BeamSection(name, ids, width, height, orient))
    if beam_conn:
        blocks.append(ElementBlock("beam2", np.concatenate([b[0] for b in beam_conn]),
                                   node_ids[np.vstack([b[1] for b in beam_conn])], fe_descriptor=21))

    springs = ()
    if cfg.mounting == "springs":
        conn = np.column_stack([bolt_rows, ground_rows])
        trib = _tributary_lengths(xyz[:n_mesh], edge_masks, cfg.bolt_edges)[bolt_rows]
        kn = trib[:, None] * np.asarray(cfg.spring_stiffness_n_m2, float)[None, :]
        Kparts.append(spring_matrices(conn, kn))
        ids = np.arange(next_id, next_id + len(conn))
        next_id += len(conn)
        blocks.append(ElementBlock("spring", ids, node_ids[conn], fe_descriptor=136))
        springs = ((ids, kn),)

    # lumped masses: bearings on the rings, user masses at nearest nodes
    pm_rows, pm_mass = [], []
    for ring in mesh.bore_rings:
        if cfg.bearing_mass_kg > 0:
            pm_rows.append(ring)
            pm_mass.append(np.full(len(ring), cfg.bearing_mass_kg / len(ring)))
    for lm in cfg.masses:
        d = np.linalg.norm(xyz[:n_mesh] - np.asarray(lm.xyz_m)[None, :], axis=1)
        _check_snap(d, cfg, f"[[masses]] {lm.name!r}", lm.xyz_m)
        pm_rows.append(np.array([int(np.argmin(d))]))
        pm_mass.append(np.array([lm.mass_kg]))
    if pm_rows:
        rows = np.concatenate(pm_rows)
        mass = np.concatenate(pm_mass)
        # combine masses on the same node
        urows, inv = np.unique(rows, return_inverse=True)
        umass = np.bincount(inv, weights=mass)
        Mparts.append(point_mass_matrix(urows, umass))
        ids = np.arange(next_id, next_id + len(urows))
        next_id += len(urows)
        blocks.append(ElementBlock("point", ids, node_ids[urows][:, None], fe_descriptor=161))
        point_masses = (node_ids[urows], umass)
    else:
        point_masses = (np.zeros(0, np.int64), np.zeros(0))

    K = to_csr(Kparts, n_dof)
    M = to_csr(Mparts, n_dof)
    K = ((K + K.T) * 0.5).tocsr()
    M = ((M + M.T) * 0.5).tocsr()

    if cfg.mounting == "clamped":
        fixed = (DOF * bolt_rows[:, None] + np.arange(DOF)[None, :]).ravel()
        desc = f"clamped: all 6 DOFs of {len(bolt_rows)} nodes on bottom edges {list(cfg.bolt_edges)}"
    elif cfg.mounting == "springs":
        fixed = (DOF * ground_rows[:, None] + np.arange(DOF)[None, :]).ravel()
        # the ground nodes have no rotational stiffness: fixing all their DOFs keeps K regular
        desc = (f"springs: {len(bolt_rows)} bottom-edge nodes on {list(cfg.bolt_edges)} to fixed ground nodes, "
                f"k = {cfg.spring_stiffness_n_m2} N/m per m of bolt line")
    else:
        fixed = np.zeros(0, np.int64)
        desc = "free-free"
    boundary = Boundary(cfg.mounting, np.sort(fixed).astype(np.int64), node_ids[bolt_rows],
                        node_ids[ground_rows] if len(ground_rows) else np.zeros(0, np.int64), desc)

    bores = tuple(
        Bore(name, shaft, wall, centre, node_ids[ring], 0.5 * cfg.bore_diameter_m)
        for (name, shaft, wall, centre), ring in zip(mesh.bore_info, mesh.bore_rings)
    )
    sensors = {}
    for s in cfg.sensors:
        d = np.linalg.norm(xyz[:n_mesh] - np.asarray(s.xyz_m)[None, :], axis=1)
        _check_snap(d, cfg, f"[[sensors]] {s.name!r}", s.xyz_m)
        sensors[s.name] = int(node_ids[int(np.argmin(d))])
    geometry = Geometry(node_ids, xyz, elements=tuple(blocks), name=cfg.name)
    return FEModel(
        K=K, M=M, dofs=_node_dofs(node_ids), geometry=geometry, boundary=boundary, bores=bores, sensors=sensors,
        shaft_axis=np.array([1.0, 0.0, 0.0]), shell_thickness_m=mesh.quad_thickness_m.copy(),
        beam_sections=tuple(beam_secs), point_masses=point_masses, springs=springs,
        material=(E, nu, rho), damping_ratio=cfg.damping_ratio, config=cfg, name=cfg.name,
    )


def model_from_arrays(xyz_m, *, quads=None, thickness_m=None, beams=None, beam_section=None,
                      fixed_dofs=None, material=(207e9, 0.3, 7850.0), name="model") -> FEModel:
    """A small general model from arrays (row indices), for verification problems.

    ``quads`` (n,4) with ``thickness_m``; ``beams`` (n,2) with ``beam_section``
    = dict(width_m, height_m, orientation); ``fixed_dofs`` indices into the
    6-per-node DOFs.
    """
    xyz = np.asarray(xyz_m, float)
    E, nu, rho = material
    n = len(xyz)
    node_ids = np.arange(1, n + 1)
    Kp, Mp, blocks = [], [], []
    nid = 1
    thick = np.zeros(0)
    secs = ()
    if quads is not None and len(quads):
        quads = np.asarray(quads, np.int64)
        thick = np.broadcast_to(np.asarray(thickness_m, float), (len(quads),)).copy()
        k, m = shell_matrices(xyz, quads, thick, youngs_modulus_pa=E, poisson_ratio=nu, density_kg_m3=rho)
        Kp.append(k)
        Mp.append(m)
        blocks.append(ElementBlock("quad4", np.arange(nid, nid + len(quads)), node_ids[quads]))
        nid += len(quads)
    if beams is not None and len(beams):
        beams = np.asarray(beams, np.int64)
        bs = dict(beam_section)
        w, h = bs["width_m"], bs["height_m"]
        k, m = beam_matrices(xyz, beams, area_m2=w * h, iyy_m4=h * w**3 / 12, izz_m4=w * h**3 / 12,
                             j_m4=_rect_torsion(w, h), orientation=bs["orientation"], youngs_modulus_pa=E,
                             poisson_ratio=nu, density_kg_m3=rho)
        Kp.append(k)
        Mp.append(m)
        ids = np.arange(nid, nid + len(beams))
        blocks.append(ElementBlock("beam2", ids, node_ids[beams]))
        secs = (BeamSection("beam", ids, w, h, np.asarray(bs["orientation"], float)),)
    K = to_csr(Kp, DOF * n)
    M = to_csr(Mp, DOF * n)
    K = ((K + K.T) * 0.5).tocsr()
    M = ((M + M.T) * 0.5).tocsr()
    fixed = np.unique(np.asarray(fixed_dofs if fixed_dofs is not None else [], np.int64))
    return FEModel(K=K, M=M, dofs=_node_dofs(node_ids), geometry=Geometry(node_ids, xyz, elements=tuple(blocks), name=name),
                   boundary=Boundary("custom" if len(fixed) else "free", fixed), shell_thickness_m=thick,
                   beam_sections=secs, material=(E, nu, rho), name=name)


def _check_snap(dist_m: np.ndarray, cfg, what: str, xyz_m) -> None:
    """A point placed at the nearest mesh node must lie on the housing: within two element sizes
    of a node (a point on a wall is within about 0.7 of one)."""
    tol = 2.0 * cfg.element_size_m
    d = float(np.min(dist_m))
    if d > tol:
        src = getattr(cfg, "source", "") or "housing configuration"
        raise ParameterError(
            f"{src}: {what} xyz_m = {tuple(float(x) for x in xyz_m)}: expected a point on the housing (within "
            f"{tol * 1e3:.4g} mm, two element sizes, of a mesh node), found the nearest node {d * 1e3:.4g} mm away")
