"""Pictures: MAC matrix, frequency plot, 3-D shape pairs (PNG, GIF) are written and not blank."""

import numpy as np
import pytest

from emacorr import Geometry, TraceLine
from emacorr.correlate.core import correlate
from emacorr.report.correlation_plots import plot_frequencies, plot_mac, save_figure
from emacorr.report.shapes3d import node_displacements, write_pair_gif, write_pair_png

from .synth import plate, plate_modes, subsample_test


def _img(path):
    import imageio.v2 as imageio

    return np.asarray(imageio.imread(path)).astype(float)[..., :3]


def _check_nonblank(img, min_std=8.0):
    """Non-blank: overall pixel std above a threshold and both halves carry content."""
    assert img.std() > min_std
    _h, w = img.shape[:2]
    assert img[:, : w // 2].std() > min_std / 2
    assert img[:, w // 2:].std() > min_std / 2


@pytest.fixture(scope="module")
def corr():
    rng = np.random.default_rng(7)
    geom = plate(12, 8)
    fe = plate_modes(geom, 6)
    test, tgeom, _ = subsample_test(rng, fe, geom, n_nodes=40, between=0.0)
    return correlate(test, fe, test_geometry=tgeom, fe_geometry=geom), tgeom, geom


def test_mac_and_frequency_plots(tmp_path, corr):
    """PNG files of the expected pixel size (inches x dpi) with content in both halves."""
    c, _, _ = corr
    ax = plot_mac(c.mac, test_hz=c.test.frequency_hz, fe_hz=c.fe.frequency_hz,
                  pairs=list(zip(c.pairing.test_index, c.pairing.fe_index)))
    p = save_figure(ax, tmp_path / "mac.png", dpi=100)
    img = _img(p)
    w, h = ax.figure.get_size_inches() * 100
    assert img.shape[:2] == (round(h), round(w))
    _check_nonblank(img)
    ax2 = plot_frequencies(c.pairing.test_hz, c.pairing.fe_hz, mac=c.pairing.mac)
    img2 = _img(save_figure(ax2, tmp_path / "frequencies.png", dpi=100))
    assert img2.shape[:2] == (500, 550)
    _check_nonblank(img2)
    assert ax2.get_xlim() == ax2.get_ylim()
    assert not list(tmp_path.glob(".*"))


def test_node_displacements_resolve_local_frames(corr):
    """Synthetic truth: least squares over the three local-frame DOFs recovers the global FE
    displacement at a test node that sits on an FE node (noise 2 %, so to a few % of the max)."""
    c, tgeom, geom = corr
    nodes, u = node_displacements(c.test, 0, tgeom)
    assert u.shape == (40, 3)
    i0 = 0
    _fe_nodes, ufe = node_displacements(c.fe, int(c.pairing.fe_index[0]), geom)
    # the test mode 0's source: the FE mode paired with it
    k = np.flatnonzero(c.pairing.test_index == 0)[0]
    _fe_nodes, ufe = node_displacements(c.fe, int(c.pairing.fe_index[k]), geom)
    near = geom.node_index([c.dofmap.fe_node[c.test.dofs.node == nodes[i0]][0]])[0]
    s = np.sign(np.dot(u[i0], ufe[near])) or 1.0
    assert np.linalg.norm(u[i0] - s * ufe[near]) < 0.1 * np.abs(ufe).max()


def test_shape_pair_png_with_trace_lines_and_points(tmp_path, corr):
    """Side-by-side pyvista render, off-screen: size as requested, both halves non-blank; with
    trace lines (wireframe) and without (points)."""
    c, tgeom, geom = corr
    i, j = int(c.pairing.test_index[0]), int(c.pairing.fe_index[0])
    p = write_pair_png(tmp_path / "pair_points.png", c.test, tgeom, i, c.fe, geom, j, window_size=(800, 400),
                       mac=float(c.pairing.mac[0]))
    img = _img(p)
    assert img.shape[:2] == (400, 800)
    _check_nonblank(img)
    ids = tgeom.node_ids[np.lexsort((tgeom.xyz_m[:, 1], tgeom.xyz_m[:, 0]))]
    tl = Geometry(tgeom.node_ids, tgeom.xyz_m, tgeom.node_cs, tgeom.coordinate_systems,
                  trace_lines=(TraceLine(1, tuple(int(x) for x in ids)),))
    img2 = _img(write_pair_png(tmp_path / "pair_lines.png", c.test, tl, i, c.fe, geom, j, window_size=(800, 400)))
    _check_nonblank(img2)
    assert np.abs(img2 - img).mean() > 1.0  # the wireframe differs from the points picture


def test_shape_pair_gif(tmp_path, corr):
    """Animated GIF: the requested number of frames, frames differ (it moves)."""
    import imageio.v3 as iio

    c, tgeom, geom = corr
    p = write_pair_gif(tmp_path / "pair.gif", c.test, tgeom, 0, c.fe, geom, int(c.pairing.fe_index[0]),
                       n_frames=4, window_size=(400, 200))
    frames = iio.imread(p, index=None)
    assert frames.shape[0] == 4 and frames.shape[1:3] == (200, 400)
    assert np.abs(frames[0].astype(float) - frames[2].astype(float)).mean() > 0.5


def test_plots_carry_the_numbers(corr):
    """Synthetic truth (the objects passed in): the MAC image holds the MAC matrix itself on a 0..1
    colour scale; the frequency plot's points are the paired (test, FE) frequencies coloured by
    their MAC, and its shaded band is FE = test x (1 -+ 0.05)."""
    c, _, _ = corr
    p = c.pairing
    ax = plot_mac(c.mac, test_hz=c.test.frequency_hz, fe_hz=c.fe.frequency_hz,
                  pairs=list(zip(p.test_index, p.fe_index)))
    im = ax.images[0]
    np.testing.assert_allclose(np.asarray(im.get_array()), c.mac)
    assert im.get_clim() == (0.0, 1.0)
    ax2 = plot_frequencies(p.test_hz, p.fe_hz, mac=p.mac)
    sc = ax2.collections[-1]
    np.testing.assert_allclose(sc.get_offsets(), np.c_[p.test_hz, p.fe_hz])
    np.testing.assert_allclose(sc.get_array(), p.mac)
    band = ax2.collections[0].get_paths()[0].vertices
    x = band[:, 0]
    top = x > 0
    ratio = band[top, 1] / x[top]
    np.testing.assert_allclose(sorted(set(np.round(ratio, 12))), [0.95, 1.05])


def test_shape_pictures_have_a_colour_scale(corr):
    """Issue #17 item 6: each half of a pair picture carries its colour scale (displacement magnitude / max)."""
    from emacorr.report.shapes3d import plot_mode_pair

    c, tgeom, geom = corr
    pl = plot_mode_pair(c.test, tgeom, 0, c.fe, geom, 0, window_size=(600, 300))
    try:
        assert set(pl.scalar_bars.keys()) == {"test: displacement magnitude / max", "FE: displacement magnitude / max"}
    finally:
        pl.close()
