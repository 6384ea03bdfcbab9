"""3-D mode-shape pictures with pyvista, rendered off-screen.

For a test-FE pair: the test shape on the left (wireframe on the trace lines,
or points when the geometry has none) and the FE shape on the right (its
quad4/tri3 surface coloured by displacement magnitude, beam2 elements as
lines), each over the grey undeformed outline.  :func:`plot_mode_pair`
draws into a (new or given) ``pv.Plotter`` and returns it;
:func:`write_pair_png` and :func:`write_pair_gif` write files atomically.

Node displacements come from the DOFs' global direction vectors
(:func:`node_displacements`), so local sensor frames and partial
measurements (e.g. only Z at a node) are handled by least squares per node.
"""

from __future__ import annotations

import contextlib
import os
import warnings
from pathlib import Path

import numpy as np

from .._atomic import atomic_path
from ..errors import DimensionError, MissingDependencyError, ParameterError
from ..geometry import Geometry
from ..modes import ModeSet

__all__ = ["mode_mesh", "node_displacements", "plot_mode_pair", "write_geometry_png", "write_pair_gif", "write_pair_png"]


def _pv():
    try:
        with warnings.catch_warnings():
            # pyvista imports pooch, which imports tqdm.auto: in a Jupyter kernel without ipywidgets
            # that warns "IProgress not found" into the notebook (no progress bar is ever drawn here)
            warnings.filterwarnings("ignore", message="IProgress not found")
            import pyvista as pv
    except ImportError as exc:  # pragma: no cover - pyvista is a core dependency
        raise MissingDependencyError("3-D shape pictures need pyvista (pip install pyvista)") from exc
    if not os.environ.get("DISPLAY"):
        # off-screen without X: VTK tries the X server first and logs "bad X server connection"
        # before it falls back to off-screen rendering; only its errors are worth showing then
        with contextlib.suppress(ImportError, AttributeError):
            from vtkmodules.vtkCommonCore import vtkLogger

            vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)
    return pv


def node_displacements(modes: ModeSet, mode: int, geometry: Geometry) -> tuple[np.ndarray, np.ndarray]:
    """(node ids, (n, 3) global displacement) of one mode at the nodes that carry translations.

    Each node's displacement is the least-squares solution of ``V u = r`` over
    its translational DOFs (rows of ``V`` are the DOF global vectors, ``r`` the
    readings); components not measured stay zero (minimum-norm solution).
    """
    if not 0 <= mode < len(modes):
        raise ParameterError(f"node_displacements: mode index {mode} out of range for {len(modes)} modes")
    d = modes.dofs
    tr = np.flatnonzero((d.direction >= 1) & (d.direction <= 3))
    if tr.size == 0:
        raise DimensionError("node_displacements: the mode set has no translational DOFs")
    sub = d[tr]
    if sub.vector is not None:
        V = sub.global_vectors()
    else:
        have = geometry.node_index(sub.node, missing="ignore") >= 0
        V = sub.global_vectors().astype(float).copy()
        if np.any(have):
            V[have] = geometry.dof_vectors(sub[np.flatnonzero(have)])
    r = np.asarray(modes.real_shapes())[tr, mode]
    nodes, inv = np.unique(sub.node, return_inverse=True)
    A = np.zeros((len(nodes), 3, 3))
    b = np.zeros((len(nodes), 3))
    np.add.at(A, inv, V[:, :, None] * V[:, None, :])
    np.add.at(b, inv, V * r[:, None])
    u = np.einsum("nij,nj->ni", np.linalg.pinv(A, hermitian=True), b)
    return nodes, u


def _faces(geometry: Geometry, idx_of) -> tuple[np.ndarray, np.ndarray]:
    faces, lines = [], []
    for blk in geometry.elements:
        con = blk.connectivity
        if blk.type in ("quad4", "tri3") and len(blk):
            ix = idx_of(con)
            ok = np.all(ix >= 0, axis=1)
            faces.append(np.hstack([np.full((ok.sum(), 1), con.shape[1]), ix[ok]]).ravel())
        elif blk.type == "beam2" and len(blk):
            ix = idx_of(con)
            ok = np.all(ix >= 0, axis=1)
            lines.append(np.hstack([np.full((ok.sum(), 1), 2), ix[ok]]).ravel())
    f = np.concatenate(faces) if faces else np.zeros(0, np.int64)
    ln = np.concatenate(lines) if lines else np.zeros(0, np.int64)
    return f, ln


def mode_mesh(modes: ModeSet, mode: int, geometry: Geometry, *, scale: float | None = None, amplitude_frac: float = 0.08,
              factor: float = 1.0):
    """(undeformed, deformed) pyvista PolyData of one mode on ``geometry``.

    Surfaces from quad4/tri3 elements, lines from beam2 elements and from trace
    lines; point data ``"displacement"`` (magnitude, normalised to 1).  The
    deformation is scaled so that the largest displacement is ``amplitude_frac``
    of the model size, unless ``scale`` is given; ``factor`` multiplies the
    deformation afterwards (the phase of an animation frame).
    """
    pv = _pv()
    nodes, u = node_displacements(modes, mode, geometry)
    gi = geometry.node_index(nodes, missing="ignore")
    if np.all(gi < 0):
        raise DimensionError(f"mode_mesh: none of the mode's nodes are in the geometry {geometry.name!r}")
    U = np.zeros((geometry.n_nodes, 3))
    U[gi[gi >= 0]] = u[gi >= 0]
    xyz = geometry.xyz_m
    size = float(np.linalg.norm(xyz.max(axis=0) - xyz.min(axis=0))) or 1.0
    umax = float(np.max(np.linalg.norm(U, axis=1)))
    if scale is None:
        scale = amplitude_frac * size / umax if umax > 0 else 0.0

    def idx_of(con):
        return geometry.node_index(con.ravel(), missing="ignore").reshape(con.shape)

    faces, lines = _faces(geometry, idx_of)
    tl = []
    for line in geometry.trace_lines:
        for a, b in line.segments():
            tl.append((a, b))
    if tl:
        ix = idx_of(np.array(tl))
        ix = ix[np.all(ix >= 0, axis=1)]
        lines = np.concatenate([lines, np.hstack([np.full((len(ix), 1), 2), ix]).ravel()])
    kw = {}
    if faces.size:
        kw["faces"] = faces
    if lines.size:
        kw["lines"] = lines
    base = pv.PolyData(xyz.copy(), **kw) if kw else pv.PolyData(xyz.copy())
    deformed = base.copy()
    deformed.points = xyz + factor * scale * U
    mag = np.linalg.norm(U, axis=1) * abs(factor)
    deformed.point_data["displacement"] = mag / umax if umax > 0 else mag
    return base, deformed


def _bar(title: str) -> dict:
    """The colour scale of a shape picture: |displacement| over the mode's largest, 0-1."""
    return {"title": title, "n_labels": 3, "fmt": "%.1f", "color": "black", "vertical": False,
            "position_x": 0.25, "position_y": 0.04, "width": 0.5, "height": 0.06, "title_font_size": 12,
            "label_font_size": 10}


def _draw(pl, modes, mode, geometry, *, surface: bool, title: str, factor: float = 1.0,
          bar_title: str = "displacement magnitude / max") -> list:
    """Draw one mode into the current subplot with its colour scale (``bar_title``: unique per
    subplot); returns the moving meshes as (mesh, p0, dp, mag) so that an animation can set
    ``points = p0 + c * dp`` without rebuilding the scene."""
    pv = _pv()
    bar = _bar(bar_title)
    base, deformed = mode_mesh(modes, mode, geometry, factor=factor)
    mag = np.asarray(deformed.point_data["displacement"]).copy()
    moving = [deformed]
    if surface and base.faces.size:
        pl.add_mesh(base, color="lightgrey", style="wireframe", opacity=0.3, line_width=0.5)
        pl.add_mesh(deformed, scalars="displacement", cmap="jet", clim=(0, 1), show_edges=False,
                    scalar_bar_args=bar, smooth_shading=False)
    elif base.lines.size:
        pl.add_mesh(base, color="grey", style="wireframe", line_width=1, opacity=0.5)
        pl.add_mesh(deformed, scalars="displacement", cmap="jet", clim=(0, 1), style="wireframe", line_width=3,
                    scalar_bar_args=bar)
        dots = pv.PolyData(np.array(deformed.points))
        pl.add_mesh(dots, color="black", point_size=5, render_points_as_spheres=True)
        moving.append(dots)
    else:
        pl.add_mesh(pv.PolyData(base.points), color="grey", point_size=6, render_points_as_spheres=True, opacity=0.5)
        pts = pv.PolyData(np.array(deformed.points))
        pts.point_data["displacement"] = mag
        pl.add_mesh(pts, scalars="displacement", cmap="jet", clim=(0, 1), point_size=10,
                    render_points_as_spheres=True, scalar_bar_args=bar)
        moving = [pts]
    pl.add_text(title, font_size=10, color="black")
    pl.view_isometric()
    pl.reset_camera()
    p0 = np.array(base.points)
    return [(m, p0, (np.array(m.points) - p0) / (factor if factor else 1.0), mag / (abs(factor) or 1.0))
            for m in moving]


def plot_mode_pair(
    test_modes: ModeSet,
    test_geometry: Geometry,
    test_index: int,
    fe_modes: ModeSet,
    fe_geometry: Geometry,
    fe_index: int,
    *,
    plotter=None,
    window_size=(1200, 560),
    fe_sign: float = 1.0,
    mac: float | None = None,
    test_label: str | None = None,
    fe_label: str | None = None,
    phase_factor: float = 1.0,
):
    """Test shape (left) beside FE shape (right) in an off-screen 1 x 2 plotter; returns it.

    ``fe_sign`` = -1 flips the FE shape to the test's phase (sign of the modal scale factor);
    ``phase_factor`` (-1..1) scales both deformations (animation frames).
    """
    return _pair(test_modes, test_geometry, test_index, fe_modes, fe_geometry, fe_index, plotter=plotter,
                 window_size=window_size, fe_sign=fe_sign, mac=mac, test_label=test_label, fe_label=fe_label,
                 phase_factor=phase_factor)[0]


def _pair(test_modes, test_geometry, test_index, fe_modes, fe_geometry, fe_index, *, plotter, window_size,
          fe_sign, mac, test_label, fe_label, phase_factor):
    pv = _pv()
    if plotter is None:
        plotter = pv.Plotter(off_screen=True, shape=(1, 2), window_size=list(window_size), border=False)
    plotter.set_background("white")
    tl = test_label or f"test mode {test_index + 1}: {test_modes.frequency_hz[test_index]:.1f} Hz"
    fl = fe_label or f"FE mode {fe_index + 1}: {fe_modes.frequency_hz[fe_index]:.1f} Hz" + (
        "" if mac is None else f"  (MAC {mac:.2f})")
    plotter.subplot(0, 0)
    moving = _draw(plotter, test_modes, test_index, test_geometry, surface=False, title=tl, factor=phase_factor,
                   bar_title="test: displacement magnitude / max")
    plotter.subplot(0, 1)
    moving += _draw(plotter, fe_modes, fe_index, fe_geometry, surface=True, title=fl, factor=phase_factor * fe_sign,
                    bar_title="FE: displacement magnitude / max")
    return plotter, moving


def write_pair_png(path: str | Path, *args, **kwargs) -> Path:
    """Render :func:`plot_mode_pair` to a PNG file (atomically) and close the plotter."""
    pl = plot_mode_pair(*args, **kwargs)
    p = Path(path)
    try:
        with atomic_path(p, suffix=".png") as tmp:
            pl.screenshot(str(tmp))
    finally:
        pl.close()
    return p


def write_pair_gif(path: str | Path, test_modes: ModeSet, test_geometry: Geometry, test_index: int,
                   fe_modes: ModeSet, fe_geometry: Geometry, fe_index: int, *, n_frames: int = 16,
                   fe_sign: float = 1.0, window_size=(900, 420), fps: int = 10) -> Path:
    """An animated GIF of the pair oscillating through one period (imageio)."""
    try:
        import imageio.v2 as imageio
    except ImportError as exc:  # pragma: no cover
        raise MissingDependencyError("GIF output needs imageio (pip install imageio)") from exc
    if n_frames < 2:
        raise ParameterError(f"write_pair_gif: n_frames must be >= 2, found {n_frames}")
    pl, moving = _pair(test_modes, test_geometry, test_index, fe_modes, fe_geometry, fe_index, plotter=None,
                       window_size=window_size, fe_sign=fe_sign, mac=None, test_label=None, fe_label=None,
                       phase_factor=1.0)
    frames = []
    try:
        # one scene, camera fixed by the full-amplitude frame; each frame moves the points
        for ph in np.linspace(0, 2 * np.pi, n_frames, endpoint=False):
            c = float(np.cos(ph))
            for mesh, p0, dp, mag in moving:
                mesh.points = p0 + c * dp
                if "displacement" in mesh.point_data:
                    mesh.point_data["displacement"] = mag * abs(c)
            pl.render()
            frames.append(pl.screenshot(return_img=True))
    finally:
        pl.close()
    p = Path(path)
    with atomic_path(p, suffix=".gif") as tmp:
        imageio.mimsave(tmp, frames, duration=1.0 / fps, loop=0)
    return p


def write_geometry_png(path: str | Path, geometry: Geometry, *, title: str = "", window_size=(900, 620),
                       label_nodes: bool = False) -> Path:
    """The undeformed geometry (trace lines, element surfaces, node dots) as a PNG, off-screen."""
    pv = _pv()
    if geometry.n_nodes == 0:
        raise DimensionError("write_geometry_png: the geometry has no nodes")
    xyz = geometry.xyz_m

    def idx_of(con):
        return geometry.node_index(con.ravel(), missing="ignore").reshape(con.shape)

    faces, lines = _faces(geometry, idx_of)
    tl = [seg for line in geometry.trace_lines for seg in line.segments()]
    if tl:
        ix = idx_of(np.array(tl))
        ix = ix[np.all(ix >= 0, axis=1)]
        lines = np.concatenate([lines, np.hstack([np.full((len(ix), 1), 2), ix]).ravel()])
    pl = pv.Plotter(off_screen=True, window_size=list(window_size))
    try:
        pl.set_background("white")
        if faces.size:
            pl.add_mesh(pv.PolyData(xyz.copy(), faces=faces), color="lightsteelblue", show_edges=True,
                        edge_color="grey", line_width=0.3)
        if lines.size:
            pl.add_mesh(pv.PolyData(xyz.copy(), lines=lines), color="dimgrey", line_width=2)
        pl.add_mesh(pv.PolyData(xyz.copy()), color="crimson", point_size=6 if geometry.n_nodes < 500 else 2,
                    render_points_as_spheres=True)
        if label_nodes and geometry.n_nodes <= 200:
            pl.add_point_labels(xyz, [str(i) for i in geometry.node_ids], font_size=8, point_size=1,
                                shape_opacity=0.0, show_points=False)
        if title:
            pl.add_text(title, font_size=10, color="black")
        pl.view_isometric()
        pl.reset_camera()
        p = Path(path)
        with atomic_path(p, suffix=".png") as tmp:
            pl.screenshot(str(tmp))
    finally:
        pl.close()
    return p
