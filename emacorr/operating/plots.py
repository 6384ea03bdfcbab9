"""Figures of operating data: order amplitude against speed (measured and predicted on one axes),
spectrum overlays at a speed, and the colour map (speed x frequency, dB).  Each function takes
data and an optional ``ax``, returns the axes and never calls ``show()``."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_colour_map", "plot_order_comparison", "plot_spectrum_overlay"]


def _ax(ax, figsize=(7.0, 4.0)):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax


def plot_order_comparison(cmp, sensor: int, order: int, *, ax=None):
    """Measured and predicted 0-pk amplitude of one order against speed, peak speeds marked."""
    ax = _ax(ax)
    r = cmp.speeds_rpm
    m, p = cmp.measured[order, :, sensor], cmp.predicted[order, :, sensor]
    ax.plot(r, m, "o-", color="C0", label="measured")
    ax.plot(r, p, "s--", color="C3", label="predicted")
    im, ip = int(np.argmax(m)), int(np.argmax(p))
    ax.annotate(f"{r[im]:.0f} rpm", (r[im], m[im]), textcoords="offset points", xytext=(4, 6), color="C0", fontsize=8)
    ax.annotate(f"{r[ip]:.0f} rpm", (r[ip], p[ip]), textcoords="offset points", xytext=(4, -12), color="C3", fontsize=8)
    ax.set_xlabel("shaft speed (rpm)")
    ax.set_ylabel(f"order {cmp.orders[order]:g}, 0-pk ({cmp.unit})")
    ax.set_title(f"{cmp.sensors[sensor]}: order {cmp.orders[order]:g}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_spectrum_overlay(f_meas, a_meas, f_pred, a_pred, *, title: str = "", unit: str = "m/s^2",
                          f_max_hz: float | None = None, marks_hz=(), ax=None):
    """Measured (averaged, flat-top) and predicted (rectangular, whole revolutions) 0-pk spectra."""
    ax = _ax(ax)
    ax.semilogy(f_meas, np.maximum(a_meas, 1e-12), color="C0", lw=0.8, label="measured")
    ax.semilogy(f_pred, np.maximum(a_pred, 1e-12), color="C3", lw=0.8, alpha=0.8, label="predicted")
    for f in marks_hz:
        ax.axvline(f, color="0.5", ls=":", lw=0.8)
    if f_max_hz:
        ax.set_xlim(0, f_max_hz)
    top = max(float(np.max(a_meas)), float(np.max(a_pred)))
    ax.set_ylim(top * 1e-5, top * 2)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"0-pk ({unit})")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_colour_map(wf, sensor: int, *, orders=(), f_max_hz: float | None = None, ax=None):
    """The waterfall of a run as a colour map: speed x frequency, 0-pk in dB re 1 unit; order lines dashed."""
    ax = _ax(ax)
    a = wf.amplitude_0pk[:, sensor]
    db = 20 * np.log10(np.maximum(a, 1e-12))
    top = float(db.max())
    r = wf.speeds_rpm
    edges = np.concatenate([[r[0] - 0.5 * (r[1] - r[0]) if len(r) > 1 else r[0] - 50],
                            0.5 * (r[1:] + r[:-1]),
                            [r[-1] + 0.5 * (r[-1] - r[-2]) if len(r) > 1 else r[0] + 50]])
    f = wf.frequency_hz
    df = f[1] - f[0] if len(f) > 1 else 1.0
    fe = np.concatenate([f - 0.5 * df, [f[-1] + 0.5 * df]])
    m = ax.pcolormesh(fe, edges, db, vmin=top - 80, vmax=top, shading="flat", cmap="viridis")
    ax.figure.colorbar(m, ax=ax, label=f"0-pk (dB re 1 {wf.unit or 'unit'})")
    for k in orders:
        ax.plot(k * r / 60, r, "w--", lw=0.7)
    ax.set_xlim(0, f_max_hz or wf.frequency_hz[-1])
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("shaft speed (rpm)")
    ax.set_title(f"{wf.channels[sensor]}: spectra against speed ({wf.window} window)")
    return ax
