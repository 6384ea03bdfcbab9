"""Pictures fit for a report: units on every axis, colour scales, the speed-frequency map, mesh orders.

Oracles (issue #17 item 6 and the definitions): a level is 20 log10(a / 1 µm/s^2) dB (ISO 1683
reference); the k-th mesh order lies at f = k x teeth x rpm / 60; a casing mode meets the first mesh
order at rpm = 60 f / teeth; the map keeps each bin's largest line (a line spectrum's peak is not
averaged away); every speed has a legend entry on the orbit plot.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from emacorr import Dofs, FRFSet
from emacorr.report.ema_plots import frf_unit, plot_cmif, plot_frf_overlay
from emacorr.report.sim_plots import map_grid, plot_mesh_orders, plot_orbits, plot_speed_map, to_db


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _line_spectra(speeds, teeth=28, revs=2):
    """Per speed a line spectrum with one line at the mesh frequency of amplitude rpm/1000 m/s^2."""
    out = []
    for r in speeds:
        df = r / 60 / revs
        f = np.arange(0, 4000, df)
        a = np.full((2, f.size), 1e-9)
        k = int(round(teeth * r / 60 / df))
        a[:, k] = r / 1000.0
        out.append((f, a))
    return out


def test_levels_in_db_re_1_um_s2():
    assert to_db(1.0) == pytest.approx(120.0)
    assert to_db(1e-6) == pytest.approx(0.0)
    edges, g = map_grid([(np.array([0.0, 10.0, 11.0, 30.0]), np.array([[1.0, 2.0, 5.0, 3.0]]))], f_max_hz=40,
                        n_bins=4)
    assert list(edges) == [0, 10, 20, 30, 40]
    assert g.tolist() == [[1.0, 5.0, 0.0, 3.0]]  # bin 10-20 Hz keeps its largest line


def test_speed_map_colour_scale_orders_and_casing_modes():
    speeds = [1000.0, 1500.0, 2000.0]
    spectra = _line_spectra(speeds)
    ax = plot_speed_map(speeds, spectra, (28,), sensor=1, f_max_hz=3000.0, casing_hz=(674.0, 2554.0, 5000.0))
    fig = ax.figure
    cbar = next(a for a in fig.axes if a is not ax)
    assert cbar.get_ylabel() == "casing acceleration, dB re 1 µm/s² (0-pk)"
    assert ax.get_xlabel() == "frequency (Hz)" and ax.get_ylabel() == "input speed (rpm)"
    mesh = ax.collections[0]
    level = np.asarray(mesh.get_array()).reshape(len(speeds), -1)
    assert level.max() == pytest.approx(to_db(2.0))  # 2000 rpm: 2 m/s^2 -> 126 dB
    assert mesh.get_clim() == pytest.approx((to_db(2.0) - 60.0, to_db(2.0)))
    orders = [ln for ln in ax.get_lines() if ln.get_label().endswith("x rpm/60)")]
    assert len(orders) == 3
    for k, ln in enumerate(orders, start=1):
        np.testing.assert_allclose(ln.get_xdata(), k * 28 * np.asarray(ln.get_ydata()) / 60.0)
    verticals = [ln for ln in ax.get_lines() if ln.get_color() == "orange"]
    assert sorted(ln.get_xdata()[0] for ln in verticals) == [674.0, 2554.0]  # 5000 Hz is past the axis
    # rows stop at the midpoints between speeds: no speed's row runs into the next
    assert ax.get_ylim() == (750.0, 2250.0)


def test_mesh_order_amplitude_per_sensor():
    speeds = np.array([1000.0, 1500.0, 2000.0])
    amp = np.stack([np.outer(speeds / 1000, [1.0, 2.0]) * h for h in (1.0, 0.1, 0.01)])  # (3, n, 2)
    axes = plot_mesh_orders(speeds, amp, ["acc_top", "acc_end"], 28, casing_hz=(674.0, 9000.0))
    assert len(axes) == 2
    assert [a.get_ylabel() for a in axes] == ["acc_top\n(m/s², 0-pk)", "acc_end\n(m/s², 0-pk)"]
    assert axes[-1].get_xlabel() == "input speed (rpm)"
    assert axes[0].get_yscale() == "log"
    curves = [ln for ln in axes[1].get_lines() if ln.get_label().endswith("mesh frequency")]
    np.testing.assert_allclose(curves[0].get_ydata(), amp[0, :, 1])
    marks = [ln for ln in axes[0].get_lines() if ln.get_color() == "orange"]
    assert [m.get_xdata()[0] for m in marks] == [pytest.approx(60 * 674.0 / 28)]  # 1444 rpm; 9000 Hz off range


def test_orbits_in_micrometres_with_every_speed_in_the_legend():
    t = np.linspace(0, 2 * np.pi, 90)
    speeds = [500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0]
    orb = np.stack([np.stack([1e-5 * np.cos(t), 1e-5 * np.sin(t)] * 2) for _ in speeds])
    axes = plot_orbits(orb, speeds)
    assert axes[0].get_xlabel() == "X (µm)" and axes[1].get_ylabel() == "Y (µm)"
    legend = axes[0].figure.legends[0]
    assert [t.get_text() for t in legend.get_texts()] == [f"{s:g} rpm" for s in speeds]
    assert np.max(axes[0].get_lines()[0].get_xdata()) == pytest.approx(10.0)  # 1e-5 m = 10 µm


def test_frf_overlay_and_cmif_axes_carry_units():
    f = np.linspace(0, 100, 11)
    h = (1 + 0.1j) * np.ones((2, 1, 11))
    frf = FRFSet(f, h, Dofs.from_labels(["1:+Z", "2:+Z"]), Dofs.from_labels(["3:+Z"]), kind="accelerance")
    assert frf_unit("accelerance") == "m/s²/N" and frf_unit("receptance") == "m/N"
    ax = plot_frf_overlay(frf, h)
    assert ax.get_ylabel() == "|H|, accelerance (m/s²/N)" and ax.get_xlabel() == "frequency (Hz)"
    ax = plot_cmif(f, np.abs(h[:, 0]), unit=frf_unit(frf.kind))
    assert ax.get_ylabel() == "CMIF: singular values of H (m/s²/N)"
