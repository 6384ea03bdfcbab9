"""Test-to-FE DOF mapping: labels, nodes, elements, local frames, rigid fit, bad input."""

import numpy as np
import pytest

from emacorr import CoordinateSystem, Dofs, ElementBlock, Geometry, ModeSet
from emacorr.correlate.core import check_modes, correlate
from emacorr.correlate.mapping import check_geometry_scale, map_dofs, rigid_fit
from emacorr.errors import DimensionError, ParameterError

from .synth import plate, plate_modes, random_rotations


def linear_field(xyz, A, c):
    """u(x) = A x + c: reproduced exactly by linear and bilinear shape functions on flat,
    straight-edged elements (the patch-test property of isoparametric elements)."""
    return xyz @ A.T + c


def test_label_mapping_with_signs_and_local_vectors():
    """Synthetic truth: with no geometry, '3:-Y' reads minus the FE Y value, and a sensor with a
    rotated vector v reads v . u at its node."""
    fe_dofs = Dofs.grid([1, 2, 3], ["X", "Y", "Z", "RX", "RY", "RZ"])
    rng = np.random.default_rng(0)
    phi = rng.standard_normal((18, 4))
    test = Dofs.from_labels(["3:-Y", "1:+Z", "2:RX"])
    dm = map_dofs(test, fe_dofs)
    got = dm.project(phi)
    np.testing.assert_allclose(got[0], -phi[13])
    np.testing.assert_allclose(got[1], phi[2])
    np.testing.assert_allclose(got[2], phi[9])
    v = np.array([[0.0, np.sqrt(0.5), np.sqrt(0.5)]])
    tv = Dofs([2], [2], [1], v)
    got = map_dofs(tv, fe_dofs).project(phi)
    np.testing.assert_allclose(got[0], np.sqrt(0.5) * (phi[7] + phi[8]))
    assert map_dofs(test, fe_dofs).method.tolist() == ["label"] * 3


def test_label_mapping_partial_fe_frame():
    """An FE node that only carries Z is matched by exact label; a missing one is reported."""
    fe = Dofs.from_labels(["1:+Z", "2:-Z"])
    dm = map_dofs(Dofs.from_labels(["2:+Z", "1:+X"]), fe)
    np.testing.assert_allclose(dm.project(np.array([[1.0], [5.0]])), [[-5.0]])
    assert dm.matched.tolist() == [True, False]
    assert "1:+X" in dm.unmatched_report()[0]


def test_spatial_node_and_element_mapping_exact_for_linear_fields():
    """Patch test: a linear displacement field on the plate is reproduced exactly at test points
    that sit on FE nodes, at element interiors (quad4 bilinear), on tri3 and beam2 elements,
    for sensors in random local frames (Geometry coordinate systems)."""
    rng = np.random.default_rng(1)
    geom = plate(6, 4)
    A = rng.standard_normal((3, 3))
    c = rng.standard_normal(3)
    U = linear_field(geom.xyz_m, A, c)
    fe_dofs = Dofs.grid(geom.node_ids, ["X", "Y", "Z"])
    phi = U.reshape(-1, 1)
    pts = np.vstack([geom.xyz_m[[0, 7, 20]], [[0.1234, 0.0777, 0.0], [0.2901, 0.1913, 0.0]]])
    R = random_rotations(rng, len(pts))
    tg = Geometry(np.arange(900, 900 + len(pts)), pts, node_cs=np.arange(1, len(pts) + 1),
                  coordinate_systems={i + 1: CoordinateSystem(i + 1, rotation=R[i]) for i in range(len(pts))})
    td = Dofs.grid(tg.node_ids, ["X", "Y", "Z"])
    dm = map_dofs(td, fe_dofs, test_geometry=tg, fe_geometry=geom)
    assert dm.method.tolist() == ["node"] * 9 + ["element"] * 6
    expect = np.einsum("nji,nj->ni", R, linear_field(pts, A, c)).reshape(-1, 1)
    np.testing.assert_allclose(dm.project(phi), expect, atol=1e-12)
    # the same through triangles (each quad split in two) and through beams along an edge
    q = geom.elements[0].connectivity
    tris = ElementBlock("tri3", np.arange(2 * len(q)), np.vstack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]]))
    gt = Geometry(geom.node_ids, geom.xyz_m, elements=(tris,))
    np.testing.assert_allclose(map_dofs(td, fe_dofs, test_geometry=tg, fe_geometry=gt).project(phi), expect, atol=1e-12)
    edge = geom.node_ids[np.isclose(geom.xyz_m[:, 1], 0)]
    beams = ElementBlock("beam2", np.arange(len(edge) - 1), np.column_stack([edge[:-1], edge[1:]]))
    gb = Geometry(geom.node_ids, geom.xyz_m, elements=(beams,))
    pb = Geometry([1], [[0.1234, 0.0, 0.0]])
    dmb = map_dofs(Dofs.grid([1], ["X", "Y", "Z"]), fe_dofs, test_geometry=pb, fe_geometry=gb)
    assert dmb.method.tolist() == ["element"] * 3
    np.testing.assert_allclose(dmb.project(phi).ravel(), linear_field(pb.xyz_m, A, c).ravel(), atol=1e-12)


def test_unmatched_reported_and_tolerance():
    """A test node 5 cm above a plate with 5 cm mesh is beyond the default tolerance (half the mesh
    size) and reported; with tol_m=0.06 it maps to the element below."""
    geom = plate(6, 4)
    fe_dofs = Dofs.grid(geom.node_ids, ["X", "Y", "Z"])
    tg = Geometry([1, 2], [[0.1, 0.1, 0.0], [0.1, 0.1, 0.05]])
    td = Dofs.grid([1, 2], ["Z"])
    dm = map_dofs(td, fe_dofs, test_geometry=tg, fe_geometry=geom)
    assert dm.matched.tolist() == [True, False]
    rep = dm.unmatched_report()
    assert len(rep) == 1 and rep[0].startswith("2:+Z") and "0.05 m away" in rep[0]
    dm2 = map_dofs(td, fe_dofs, test_geometry=tg, fe_geometry=geom, tol_m=0.06)
    assert dm2.matched.all() and dm2.distance_m[1] == pytest.approx(0.05)


def test_rigid_fit_recovers_known_transform_and_alignment_maps():
    """Synthetic truth: Kabsch recovers a known rotation and translation to 1e-12; mapping a
    test geometry given in a rotated, shifted frame with that alignment equals the aligned case."""
    rng = np.random.default_rng(3)
    geom = plate(6, 4)
    R = random_rotations(rng, 1)[0]
    t = np.array([1.0, -2.0, 0.5])
    pts_fe = geom.xyz_m[[0, 5, 17, 30, 34]]
    pts_test = (pts_fe - t) @ R  # inverse transform: x_test = R^T (x_fe - t)
    tr = rigid_fit(pts_test, pts_fe)
    np.testing.assert_allclose(tr.rotation, R, atol=1e-12)
    np.testing.assert_allclose(tr.translation_m, t, atol=1e-12)
    assert tr.rms_residual_m < 1e-12
    fe_modes = plate_modes(geom, 4)
    tg = Geometry([11, 12, 13, 14, 15], pts_test)
    td = Dofs.grid(tg.node_ids, ["X", "Y", "Z"])
    dm = map_dofs(td, fe_modes.dofs, test_geometry=tg, fe_geometry=geom, alignment=tr)
    direct = map_dofs(td, fe_modes.dofs, test_geometry=Geometry(tg.node_ids, pts_fe), fe_geometry=geom)
    # test axes are the rotated frame's axes, so the readings are R^T u
    u = direct.project(fe_modes.shapes).reshape(5, 3, -1)
    np.testing.assert_allclose(dm.project(fe_modes.shapes).reshape(5, 3, -1), np.einsum("ji,njm->nim", R, u), atol=1e-9)
    with pytest.raises(ParameterError, match="collinear"):
        rigid_fit(np.c_[np.arange(4.0), np.zeros(4), np.zeros(4)], np.c_[np.arange(4.0), np.zeros(4), np.zeros(4)])


def test_mismatched_units_detected():
    """A test geometry in millimetres read as metres is 1000x the FE model: clear error naming mm."""
    geom = plate(6, 4)
    fe_modes = plate_modes(geom, 3)
    tg = Geometry([1, 2, 3], geom.xyz_m[[0, 10, 34]] * 1000.0)
    td = Dofs.grid([1, 2, 3], ["Z"])
    with pytest.raises(ParameterError, match=r"mismatched units.*mm read as m"):
        map_dofs(td, fe_modes.dofs, test_geometry=tg, fe_geometry=geom)
    assert check_geometry_scale(geom.xyz_m, geom.xyz_m) == pytest.approx(1.0)


def test_no_common_dofs_and_nan():
    """Bad input: disjoint node ids without geometry -> DimensionError saying 'no common DOFs';
    a mode set with NaN (built around the validator) -> ParameterError naming it."""
    fe = plate_modes(plate(4, 3), 3)
    test = ModeSet([10.0], 0.01, np.ones((3, 1)), Dofs.grid([9999], ["X", "Y", "Z"]))
    with pytest.raises(DimensionError, match="no common DOFs"):
        correlate(test, fe)
    bad = ModeSet([10.0], 0.01, np.ones((3, 1)), Dofs.grid([1], ["X", "Y", "Z"]))
    arr = np.array(bad.shapes)
    arr[1, 0] = np.nan
    object.__setattr__(bad, "shapes", arr)
    with pytest.raises(ParameterError, match=r"test modes shapes.*NaN"):
        check_modes("test modes", bad)
    with pytest.raises(ParameterError, match="NaN"):
        ModeSet([10.0], 0.01, arr, Dofs.grid([1], ["X", "Y", "Z"]))


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=15, derandomize=True, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_mapping_rows_follow_test_dof_order(seed):
    """Property: permuting the test DOFs permutes the rows of T and nothing else (spatial mapping
    with points on nodes and inside elements, random local frames)."""
    rng = np.random.default_rng(seed)
    geom = plate(6, 4)
    fe_dofs = Dofs.grid(geom.node_ids, ["X", "Y", "Z"])
    pts = np.column_stack([rng.uniform(0, 0.3, 8), rng.uniform(0, 0.2, 8), np.zeros(8)])
    pts[:3] = geom.xyz_m[rng.choice(geom.n_nodes, 3, replace=False)]
    R = random_rotations(rng, 8)
    tg = Geometry(np.arange(1, 9), pts, node_cs=np.arange(1, 9),
                  coordinate_systems={i + 1: CoordinateSystem(i + 1, rotation=R[i]) for i in range(8)})
    td = Dofs.grid(tg.node_ids, ["X", "Y", "Z"])
    perm = rng.permutation(len(td))
    a = map_dofs(td, fe_dofs, test_geometry=tg, fe_geometry=geom).T.toarray()
    b = map_dofs(td[perm], fe_dofs, test_geometry=tg, fe_geometry=geom).T.toarray()
    np.testing.assert_allclose(b, a[perm], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(a.reshape(8, 3, -1, 3).sum(axis=2), axis=2), 1.0, atol=1e-9)


def test_correlate_warns_about_unmatched_and_tam_checks_sizes():
    """A test node far from the plate is left out with an EmacorrWarning naming it; the TAM helper
    refuses K/M that are not on the FE mode set's DOFs."""
    import warnings

    from emacorr import EmacorrWarning
    from emacorr.correlate.tam import tam_mass_at_test

    geom = plate(6, 4)
    fe = plate_modes(geom, 4)
    tg = Geometry([1, 2, 3], [[0.1, 0.1, 0.0], [0.2, 0.1, 0.0], [0.1, 0.1, 0.5]])
    rng = np.random.default_rng(0)
    test = ModeSet([10.0, 20.0], 0.01, rng.standard_normal((9, 2)), Dofs.grid([1, 2, 3], ["X", "Y", "Z"]))
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        c = correlate(test, fe, test_geometry=tg, fe_geometry=geom, min_mac=0.0)
    msg = [str(w.message) for w in rec if issubclass(w.category, EmacorrWarning)]
    # random shapes at min_mac 0 also give ambiguous pairs (every MAC is allowed): their own warning
    msg = [m for m in msg if "ambiguous pair" not in m]
    assert len(msg) == 2 and "3 of 9 test DOFs" in msg[0] and "3:+X" in msg[0]
    # plate pattern (1, 2) has a nodal line through both kept test points (y = b/2, x = a/3, 2a/3):
    # what is left there is round-off (sin(pi) = 1.2e-16), and it is said so
    assert "1 FE mode(s) do not move the test DOFs" in msg[1] and "2 (" in msg[1]
    assert len(c.test.dofs) == 6
    with pytest.raises(DimensionError, match=r"model\.reduced"):
        tam_mass_at_test(c.dofmap, K=np.eye(5), M=np.eye(5))
