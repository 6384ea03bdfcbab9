"""Simulator figures: speed-frequency colour map (Campbell-style), mesh-order amplitude against speed,
waterfall, spectra, orbits, dynamic factor.

Every function takes data (numpy arrays) and an optional matplotlib ``ax`` and returns
the axes; none calls ``show()``.  Use the Agg backend in scripts.  Units on every axis:
acceleration in m/s^2 (levels in dB re 1 µm/s^2, 0-pk), displacement in µm, speed in rpm.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DB_REF_M_S2", "map_grid", "plot_dynamic_factor", "plot_mesh_amplitude", "plot_mesh_orders", "plot_orbits",
           "plot_spectrum", "plot_speed_map", "plot_waterfall", "to_db"]

#: reference of the acceleration levels: dB re 1 µm/s^2 (ISO 1683)
DB_REF_M_S2 = 1e-6


def to_db(amplitude, floor_m_s2: float = 1e-12) -> np.ndarray:
    """Acceleration amplitude (m/s^2) -> level in dB re 1 µm/s^2 (amplitudes below ``floor_m_s2`` clipped)."""
    return 20.0 * np.log10(np.maximum(np.asarray(amplitude, float), floor_m_s2) / DB_REF_M_S2)


def map_grid(spectra, *, sensor: int = 0, f_max_hz: float, n_bins: int = 600) -> tuple[np.ndarray, np.ndarray]:
    """(bin edges (n_bins + 1,) in Hz, (n_speeds, n_bins) amplitude): each spectrum's lines put in
    common frequency bins, keeping the largest line of each bin (a peak is never averaged away)."""
    edges = np.linspace(0.0, float(f_max_hz), int(n_bins) + 1)
    out = np.zeros((len(spectra), int(n_bins)))
    for b, (f, a) in enumerate(spectra):
        f = np.asarray(f, float)
        amp = np.asarray(a, float)[sensor]
        keep = f <= f_max_hz
        k = np.clip(np.searchsorted(edges, f[keep], side="right") - 1, 0, int(n_bins) - 1)
        np.maximum.at(out[b], k, amp[keep])
    return edges, out


def plot_speed_map(speeds_rpm, spectra, mesh_orders=(28,), *, sensor: int = 0, f_max_hz: float | None = None,
                   casing_hz=(), harmonics: int = 3, range_db: float = 60.0, n_bins: int = 300, ax=None,
                   title: str = ""):
    """Speed against frequency as a colour map of the casing acceleration in dB re 1 µm/s^2 (0-pk),
    with the mesh orders ``f = k * order * rpm / 60`` (dashed) and the casing modes (dotted
    verticals) marked: where an order line crosses a mode line the casing resonates.

    ``spectra``: sequence of ``(frequency_hz, amplitude (n_s, n_f))`` per speed (m/s^2).
    """
    import matplotlib.pyplot as plt

    ax = _ax(ax, figsize=(8.5, 5.5))
    speeds = np.asarray(speeds_rpm, float)
    order = np.argsort(speeds)
    speeds = speeds[order]
    spectra = [spectra[i] for i in order]
    fmax = float(f_max_hz or max(float(f[-1]) for f, _ in spectra))
    edges, grid = map_grid(spectra, sensor=sensor, f_max_hz=fmax, n_bins=n_bins)
    level = to_db(grid)
    top = float(np.max(level))
    if len(speeds) > 1:
        mid = 0.5 * (speeds[1:] + speeds[:-1])
        y = np.concatenate([[speeds[0] - (mid[0] - speeds[0])], mid, [speeds[-1] + (speeds[-1] - mid[-1])]])
    else:
        y = np.array([speeds[0] * 0.95, speeds[0] * 1.05])
    mesh = ax.pcolormesh(edges, y, level, cmap="viridis", vmin=top - range_db, vmax=top, shading="flat")
    ax.figure.colorbar(mesh, ax=ax, label="casing acceleration, dB re 1 µm/s² (0-pk)")
    rr = np.linspace(y[0], y[-1], 50)
    styles = ("--", "-.", ":")
    for j, o in enumerate(np.atleast_1d(mesh_orders)):
        for k in range(1, harmonics + 1):
            ax.plot(k * o * rr / 60.0, rr, ls=styles[(k - 1) % 3], lw=1.0, color="white" if j == 0 else f"C{j + 1}",
                    label=f"{k} x mesh frequency ({k * o:g} x rpm/60)" + (f", mesh {j + 1}" if j else ""))
    for n, fc in enumerate(np.asarray(casing_hz, float)):
        if fc <= fmax:
            ax.axvline(fc, color="orange", lw=0.6, ls=":", label="casing modes" if n == 0 else None)
    ax.set_xlim(0, fmax)
    ax.set_ylim(y[0], y[-1])
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("input speed (rpm)")
    ax.set_title(title or "casing acceleration against speed and frequency")
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)
    plt.setp(ax.get_legend().get_texts(), color="black")
    return ax


def plot_mesh_orders(speeds_rpm, amplitude, sensors, mesh_order: float = 28, *, casing_hz=(), harmonics=None,
                     axes=None, title: str = ""):
    """Mesh-order amplitude against speed, one panel per sensor: ``amplitude`` (n_harmonics, n_speeds,
    n_sensors) in m/s^2 0-pk (harmonic k = k x mesh frequency).  The speeds at which the first
    mesh harmonic meets a casing mode (``rpm = 60 f / order``) are marked."""
    import matplotlib.pyplot as plt

    a = np.asarray(amplitude, float)
    if a.ndim == 2:
        a = a[None]
    n_h = a.shape[0] if harmonics is None else min(int(harmonics), a.shape[0])
    if axes is None:
        _, axes = plt.subplots(len(sensors), 1, figsize=(8, 2.3 * len(sensors) + 0.6), sharex=True, squeeze=False)
        axes = axes[:, 0]
    axes = np.atleast_1d(axes)
    rpm = np.asarray(speeds_rpm, float)
    cross = [60.0 * f / mesh_order for f in np.asarray(casing_hz, float)]
    for i, (axi, s) in enumerate(zip(axes, sensors)):
        for k in range(n_h):
            axi.semilogy(rpm, np.maximum(a[k, :, i], 1e-12), "o-", ms=3, lw=1.0, label=f"{k + 1} x mesh frequency")
        for n, c in enumerate(cross):
            if rpm.min() <= c <= rpm.max():
                axi.axvline(c, color="orange", lw=0.6, ls=":", label="mesh frequency = a casing mode" if n == 0 else None)
        axi.set_ylabel(f"{s}\n(m/s², 0-pk)")
        axi.grid(True, which="major", lw=0.3)
    axes[0].legend(fontsize=7, loc="upper left")
    axes[-1].set_xlabel("input speed (rpm)")
    axes[0].set_title(title or "casing acceleration at the mesh orders against speed")
    axes[0].figure.tight_layout()
    return axes


def _ax(ax, **kw):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(**kw)
    return ax


def plot_waterfall(speeds_rpm, spectra, mesh_orders=(28,), *, sensor: int = 0, f_max_hz: float | None = None,
                   harmonics: int = 3, scale: float | None = None, ax=None, title: str = ""):
    """Waterfall: one amplitude spectrum per speed, drawn at its speed (y) with height
    proportional to amplitude, and the mesh-order lines ``f = k * order * rpm / 60``.

    ``spectra``: sequence of ``(frequency_hz, amplitude (n_s, n_f))`` per speed.
    """
    ax = _ax(ax, figsize=(8, 6))
    speeds = np.asarray(speeds_rpm, float)
    step = np.min(np.diff(np.sort(speeds))) if len(speeds) > 1 else max(speeds[0] * 0.1, 1.0)
    peak = max(float(np.max(a[sensor])) for _, a in spectra) or 1.0
    sc = scale if scale is not None else 0.9 * step / peak  # the largest peak stops short of the next row
    fmax = f_max_hz or max(float(f[-1]) for f, _ in spectra)
    for rpm, (f, a) in sorted(zip(speeds, spectra), key=lambda t: -t[0]):
        keep = f <= fmax
        y = rpm + sc * a[sensor][keep]
        ax.fill_between(f[keep], rpm, y, color="white", zorder=2)
        ax.plot(f[keep], y, color="k", lw=0.6, zorder=3)
    rr = np.linspace(speeds.min(), speeds.max(), 50)
    for j, order in enumerate(np.atleast_1d(mesh_orders)):
        for k in range(1, harmonics + 1):
            ax.plot(k * order * rr / 60.0, rr, ls="--", lw=0.8, color=f"C{j}", zorder=1,
                    label=f"{k} x mesh {j + 1} ({k * order:g}x)" if k <= harmonics else None)
    ax.set_xlim(0, fmax)
    # amplitude scale: a bar of half the largest peak, at the upper right
    bar = 0.5 * peak
    x0 = 0.97 * fmax
    ax.plot([x0, x0], [speeds.max(), speeds.max() + sc * bar], color="crimson", lw=2, zorder=4)
    ax.annotate(f"{bar:.3g} m/s²", (x0, speeds.max() + sc * bar), xytext=(-4, 0), textcoords="offset points",
                ha="right", va="center", fontsize=7, color="crimson")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("speed (rpm); trace height: acceleration 0-pk (scale bar)")
    ax.set_title(title or "casing acceleration waterfall")
    ax.legend(loc="lower right", fontsize=7)
    return ax


def plot_spectrum(frequency_hz, amplitude, *, labels=(), ax=None, log: bool = True, title: str = ""):
    ax = _ax(ax, figsize=(8, 4))
    a = np.atleast_2d(amplitude)
    for i, row in enumerate(a):
        ax.plot(frequency_hz, row, lw=0.8, label=labels[i] if i < len(labels) else None)
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("acceleration, 0-pk (m/s²)")
    ax.set_title(title)
    if labels:
        ax.legend(fontsize=8)
    return ax


def plot_orbits(orbits_m, speeds_rpm, *, names=("driver gear", "driven gear"), ax=None, title: str = ""):
    """Gear-centre orbits in µm: ``orbits_m`` (n_speeds, 4, n) = driver X, Y, driven X, Y (m); one
    colour per speed, every speed in the legend (below the panels)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(1, 2, figsize=(10, 5.4))
    axes = np.atleast_1d(ax)
    o = np.asarray(orbits_m, float)
    cmap = plt.get_cmap("viridis")
    handles = []
    for g in range(min(2, len(axes))):
        a = axes[g]
        for b, rpm in enumerate(speeds_rpm):
            (h,) = a.plot(1e6 * o[b, 2 * g], 1e6 * o[b, 2 * g + 1], lw=0.8,
                          color=cmap(b / max(len(speeds_rpm) - 1, 1)), label=f"{rpm:g} rpm")
            if g == 0:
                handles.append(h)
        a.set_aspect("equal", adjustable="datalim")
        a.set_xlabel("X (µm)")
        a.set_ylabel("Y (µm)")
        a.set_title(names[g])
        a.grid(True, lw=0.3)
    fig = axes[0].figure
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 8), fontsize=8, frameon=False)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.06 + 0.04 * ((len(handles) - 1) // 8), 1, 1))
    return ax


def plot_dynamic_factor(speeds_rpm, dynamic_factor, dte_pp_m=None, *, ax=None, title: str = ""):
    ax = _ax(ax, figsize=(8, 4))
    df = np.atleast_2d(np.asarray(dynamic_factor, float).T).T
    for j in range(df.shape[1]):
        ax.plot(speeds_rpm, df[:, j], "o-", ms=3, label=f"dynamic factor, mesh {j + 1}")
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("dynamic factor: max dynamic / static mesh force (-)")
    if dte_pp_m is not None:
        ax2 = ax.twinx()
        d = np.atleast_2d(np.asarray(dte_pp_m, float).T).T
        for j in range(d.shape[1]):
            ax2.plot(speeds_rpm, 1e6 * d[:, j], "s--", ms=3, color=f"C{j + 3}", label=f"DTE p-p, mesh {j + 1}")
        ax2.set_ylabel("dynamic transmission error p-p (µm)")
        ax2.legend(loc="upper right", fontsize=8)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or "dynamic factor and transmission error")
    return ax


def plot_mesh_amplitude(speeds_rpm, amplitude, sensors, *, ax=None, title: str = ""):
    ax = _ax(ax, figsize=(8, 4))
    a = np.asarray(amplitude, float)
    for i, s in enumerate(sensors):
        ax.plot(speeds_rpm, a[:, i], "o-", ms=3, label=s)
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("acceleration at mesh frequency, 0-pk (m/s^2)")
    ax.set_title(title or "casing response at the mesh frequency")
    ax.legend(fontsize=8)
    return ax
