"""The files of ``emacorr simulate --out`` (and of the study's simulate stage).

* ``summary.csv``: per speed the mesh frequency, the 0-pk casing acceleration at it per sensor,
  the dynamic factor (blank where undefined: zero load) and the DTE peak-to-peak;
* ``mesh_orders.csv``: per speed, sensor and mesh harmonic k = 1..3 the order (k x teeth), its
  frequency and the 0-pk acceleration (m/s^2) and level (dB re 1 µm/s^2), at full precision;
* ``spectra.npz``: the full casing acceleration spectra, compressed (numpy ``savez_compressed``):
  ``speeds_rpm`` (n,), ``sensors`` (n_s,), ``df_hz`` (n,) and ``n_lines`` (n,) (line k of speed b
  is at ``k * df_hz[b]``), ``amplitude_db`` (n, n_s, max n_lines) float16 levels in dB re 1 µm/s^2
  (0-pk; NaN past a speed's last line; 0.06 dB resolution at 100 dB), read back with
  :func:`load_spectra`;
* ``waterfall_<sensor>.png``: the speed x frequency colour map in dB with the mesh orders and the
  casing modes marked (:func:`emacorr.report.sim_plots.plot_speed_map`), up to the casing model's
  band; ``mesh_orders.png``: mesh-order amplitude against speed, one panel per sensor;
  ``orbits.png`` (µm, every speed in the legend); ``dynamic_factor.png``.

The long ``spectra.csv`` of before (every line of every speed as text; 47 MB for the default
sweep) is no longer written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["HARMONICS", "load_spectra", "map_band_hz", "write_outputs"]

#: mesh harmonics written to mesh_orders.csv and drawn in the pictures
HARMONICS = 3


def map_band_hz(res, msys) -> float:
    """The colour map's frequency axis: to 1.15 x the highest casing mode (what the model can
    resolve), at least 1.15 x the highest mesh frequency, never past the spectra's last line."""
    last = float(min(f[-1] for f, _ in res.spectra()))
    top_mesh = float(np.max(res.mesh_orders)) * float(np.max(res.speeds_rpm)) / 60.0
    casing = _casing_hz(msys)
    band = 1.15 * max(float(np.max(casing)) if len(casing) else 0.0, top_mesh)
    return min(last, band) if band > 0 else last


def _casing_hz(msys) -> np.ndarray:
    casing = getattr(getattr(msys, "config", None), "casing", None)
    f = getattr(casing, "frequency_hz", None)
    return np.asarray(f, float).reshape(-1) if f is not None else np.zeros(0)


def save_spectra(path: Path, res) -> Path:
    """Write ``spectra.npz`` (see the module text) atomically."""
    from .._atomic import atomic_path
    from ..report.sim_plots import to_db

    spectra = res.spectra()
    n_lines = np.array([len(f) for f, _ in spectra])
    df = np.array([float(f[1] - f[0]) if len(f) > 1 else 0.0 for f, _ in spectra])
    amp = np.full((len(spectra), len(res.sensor_names), int(n_lines.max())), np.nan, np.float16)
    for b, (_, a) in enumerate(spectra):
        amp[b, :, : a.shape[1]] = to_db(a).astype(np.float16)
    with atomic_path(path, suffix=".npz") as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, speeds_rpm=np.asarray(res.speeds_rpm, float), sensors=np.array(res.sensor_names),
                            df_hz=df, n_lines=n_lines, amplitude_db=amp, db_ref_m_s2=np.array(1e-6))
    return path


def load_spectra(path) -> dict:
    """``spectra.npz`` back: {"speeds_rpm", "sensors", "spectra": [(frequency_hz, amplitude (n_s, n_f)
    m/s^2 0-pk), ...]} (the amplitudes to the float16 dB resolution, 0.7 % at most)."""
    with np.load(path, allow_pickle=False) as z:
        db = z["amplitude_db"].astype(float)
        ref = float(z["db_ref_m_s2"])
        out = []
        for b, (df, n) in enumerate(zip(z["df_hz"], z["n_lines"])):
            out.append((np.arange(int(n)) * float(df), ref * 10.0 ** (db[b, :, : int(n)] / 20.0)))
        return {"speeds_rpm": z["speeds_rpm"].copy(), "sensors": [str(s) for s in z["sensors"]], "spectra": out}


def _write_summary(path: Path, res, df) -> Path:
    from .._atomic import atomic_open

    amp = res.mesh_amplitude(1)
    dte = res.dte_peak_to_peak_m()

    def num(x):  # undefined (NaN: dynamic factor at zero load) -> blank
        return f"{x:.8g}" if x == x else ""

    with atomic_open(path, "w", newline="") as fh:
        fh.write("speed_rpm,mesh_frequency_hz," + ",".join(f"{s}_mesh_0pk_m_s2" for s in res.sensor_names)
                 + "," + ",".join(f"dynamic_factor_{j + 1}" for j in range(df.shape[1]))
                 + "," + ",".join(f"dte_pp_m_{j + 1}" for j in range(df.shape[1])) + "\n")
        for i, r in enumerate(res.speeds_rpm):
            fh.write(f"{r:.6g},{r / 60 * res.mesh_orders[0]:.8g}," + ",".join(f"{x:.8g}" for x in amp[i]) + ","
                     + ",".join(num(x) for x in df[i]) + "," + ",".join(f"{x:.8g}" for x in dte[i]) + "\n")
    return path


def mesh_order_amplitudes(res, mesh: int = 0) -> np.ndarray:
    """(HARMONICS, n_speeds, n_sensors) 0-pk casing acceleration at k x the mesh frequency."""
    return np.stack([res.mesh_amplitude(k, mesh) for k in range(1, HARMONICS + 1)])


def _write_mesh_orders(path: Path, res) -> Path:
    from .._atomic import atomic_open
    from ..report.sim_plots import to_db

    with atomic_open(path, "w", newline="") as fh:
        fh.write("speed_rpm,sensor,mesh,harmonic,order,frequency_hz,amplitude_0pk_m_s2,level_db_re_1um_s2\n")
        for m, teeth in enumerate(res.mesh_orders):
            amp = mesh_order_amplitudes(res, m)
            for b, r in enumerate(res.speeds_rpm):
                for i, s in enumerate(res.sensor_names):
                    for k in range(HARMONICS):
                        a = float(amp[k, b, i])
                        fh.write(f"{r:.6g},{s},{m + 1},{k + 1},{(k + 1) * teeth:g},{(k + 1) * teeth * r / 60:.8g},"
                                 f"{a:.10g},{float(to_db(a)):.4f}\n")
    return path


def write_outputs(out, res, msys, df=None) -> list[Path]:
    """Write every file of ``simulate --out`` into the folder ``out``; returns their paths."""
    if df is None:
        df = res.dynamic_factor()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .._atomic import atomic_path
    from ..report.sim_plots import plot_dynamic_factor, plot_mesh_orders, plot_orbits, plot_speed_map

    out = Path(out)
    rpm = res.speeds_rpm
    files = [_write_summary(out / "summary.csv", res, df), _write_mesh_orders(out / "mesh_orders.csv", res),
             save_spectra(out / "spectra.npz", res)]

    def save(fig, name):
        with atomic_path(out / name) as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
        files.append(out / name)

    spectra = res.spectra()
    casing = _casing_hz(msys)
    fmax = map_band_hz(res, msys)
    for i, s in enumerate(res.sensor_names):
        ax = plot_speed_map(rpm, spectra, res.mesh_orders, sensor=i, f_max_hz=fmax, casing_hz=casing,
                            harmonics=HARMONICS, title=f"casing acceleration, {s}")
        save(ax.figure, f"waterfall_{s}.png")
    axes = plot_mesh_orders(rpm, mesh_order_amplitudes(res), list(res.sensor_names), float(res.mesh_orders[0]),
                            casing_hz=casing)
    save(axes[0].figure, "mesh_orders.png")
    # one recorded revolution about the mean, 360 points per revolution (groups differ in step)
    parts = []
    for g in res.groups:
        o = g.orbits_m[:, 0]
        n = g.steps_per_rev
        idx = np.linspace(o.shape[-1] - n, o.shape[-1] - 1, 360).round().astype(int)
        parts.append(o[..., idx] - o.mean(axis=-1, keepdims=True))
    orb = np.concatenate(parts, axis=0)
    sel = np.unique(np.linspace(0, len(rpm) - 1, min(6, len(rpm))).round().astype(int))
    ax = plot_orbits(orb[sel], rpm[sel], title="gear-centre orbits (one revolution, about the mean)")
    save(np.atleast_1d(ax)[0].figure, "orbits.png")
    ax = plot_dynamic_factor(rpm, df, res.dte_peak_to_peak_m())
    save(ax.figure, "dynamic_factor.png")
    return files
