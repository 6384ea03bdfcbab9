"""The predicted side: the simulator's time output, written and read back as order tracks.

``emacorr simulate --out DIR --time-histories`` writes ``DIR/time_histories.h5`` in the HDF5
run layout of :mod:`emacorr.operating.files`: one group per speed with the recorded casing
accelerations (m/s^2) of every sensor over the recorded whole revolutions, the sample rate
``steps_per_rev * rpm / 60``, the sensor names and DOF labels, the attribute ``speed_rpm`` and
``revolutions``; the root attributes ``source = "emacorr simulate"``, ``mesh_orders`` (mesh
cycles per input revolution) and ``kind = "prediction"``.  The same file is a measurement file
for :func:`emacorr.operating.read_run` (the round trip of the tests).

:func:`read_predicted` reads it back; :func:`predicted_orders` gives the order amplitudes by
the simulator's own convention (:mod:`emacorr.sim.spectra`: rectangular window over the whole
record of integer revolutions, order ``k`` on line ``k R``, exact).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..dofs import Dofs
from ..errors import EmacorrFileError, FileFormatError, ParameterError
from ..timedata import TimeSet
from .orders import OrderTrack

__all__ = ["TIME_FILE", "PredictedRun", "predicted_orders", "read_predicted", "sweep_records", "write_sweep_time"]

TIME_FILE = "time_histories.h5"


@dataclass(frozen=True, eq=False)
class PredictedRun:
    """Simulated records: ``records[i]`` a TimeSet of whole revolutions ``revolutions[i]`` at ``speeds_rpm[i]``."""

    speeds_rpm: np.ndarray
    records: tuple[TimeSet, ...]
    revolutions: np.ndarray
    mesh_orders: np.ndarray
    source: str

    @property
    def sensors(self) -> tuple[str, ...]:
        return self.records[0].channels

    @property
    def dofs(self) -> Dofs | None:
        return self.records[0].dofs


def sweep_records(res, sensor_dofs: Dofs | None = None) -> list[tuple[TimeSet, float, int]]:
    """(TimeSet, speed_rpm, revolutions) per speed of a :class:`~emacorr.sim.sweep.SweepResult`
    (or a :class:`~emacorr.sim.simulate.SimulationResult`)."""
    groups = getattr(res, "groups", (res,))
    out = []
    for g in groups:
        for b, rpm in enumerate(g.speeds_rpm):
            ts = TimeSet(g.sensor_acc_m_s2[b], float(g.sample_rate_hz[b]), tuple(g.sensor_names),
                         ("m/s^2",) * len(g.sensor_names), dofs=sensor_dofs, name=f"{rpm:g} rpm")
            out.append((ts, float(rpm), int(g.record_revolutions)))
    return out


def write_sweep_time(path, res, sensor_dofs: Dofs | None = None, *, attrs: dict | None = None) -> Path:
    """Write a sweep's sensor accelerations as ``time_histories.h5`` (module docstring)."""
    from .files import write_run_hdf5

    recs = sweep_records(res, sensor_dofs)
    meta = {"source": "emacorr simulate", "kind": "prediction",
            "mesh_orders": np.asarray(res.mesh_orders, float)}
    meta.update(attrs or {})
    return write_run_hdf5(path, [(ts, rpm, {"revolutions": revs}) for ts, rpm, revs in recs], attrs=meta)


def _group_names(fh) -> list[str]:
    return sorted((k for k in fh if "data" in fh[k]), key=lambda k: (float(fh[k].attrs.get("speed_rpm", 0.0)), k))


def read_predicted(folder) -> PredictedRun:
    """Read ``time_histories.h5`` of a simulator output folder (or the file itself)."""
    import h5py

    p = Path(folder)
    f = p / TIME_FILE if p.is_dir() else p
    if not f.exists():
        raise EmacorrFileError(
            f"--predicted {p}: holds no {TIME_FILE}; expected the output folder of 'emacorr simulate --out {p} "
            "--time-histories' (the recorded sensor accelerations)")
    try:
        fh = h5py.File(f, "r")
    except OSError as exc:
        raise FileFormatError(f"{f}: not a readable HDF5 file ({exc})") from exc
    recs, speeds, revs = [], [], []
    with fh:
        mesh = np.asarray(fh.attrs.get("mesh_orders", []), float).reshape(-1)
        for name in _group_names(fh):
            g = fh[name]
            if "speed_rpm" not in g.attrs or "revolutions" not in g.attrs:
                raise FileFormatError(f"{f}: group {name}: expected attributes 'speed_rpm' and 'revolutions' (the "
                                      "simulator's time output)")
            names = tuple(x.decode() for x in g["channel_names"][()])
            labels = [x.decode() for x in g["dofs"][()]] if "dofs" in g else None
            ts = TimeSet(np.asarray(g["data"][()], float), float(g["sample_rate"][()]), names,
                         tuple(x.decode() for x in g["units"][()]),
                         dofs=Dofs.from_labels(labels) if labels else None, name=f"{f.name} [{name}]")
            recs.append(ts)
            speeds.append(float(g.attrs["speed_rpm"]))
            revs.append(int(g.attrs["revolutions"]))
    if not recs:
        raise FileFormatError(f"{f}: no speed groups (expected groups with 'data' and 'speed_rpm')")
    return PredictedRun(np.array(speeds), tuple(recs), np.array(revs), mesh, str(f))


def predicted_orders(pred: PredictedRun, orders) -> OrderTrack:
    """Complex 0-pk order amplitudes of the prediction (module docstring)."""
    orders = tuple(float(k) for k in orders)
    amp = np.zeros((len(orders), len(pred.records), len(pred.sensors)), complex)
    for i, (ts, R) in enumerate(zip(pred.records, pred.revolutions)):
        n = ts.n_samples
        m = np.arange(n)
        for o, k in enumerate(orders):
            kk = k * R
            if abs(kk - round(kk)) > 1e-9:
                raise ParameterError(f"--orders {k:g}: not on a line of the {R}-revolution prediction records of "
                                     f"{pred.source} (order x revolutions must be an integer)")
            if not round(kk) < n // 2:
                raise ParameterError(f"--orders {k:g}: above the Nyquist limit of the prediction at "
                                     f"{pred.speeds_rpm[i]:g} rpm ({ts.sample_rate_hz:g} Hz)")
            amp[o, i] = 2.0 * (ts.data @ np.exp(-2j * np.pi * round(kk) * m / n)) / n
    return OrderTrack(pred.speeds_rpm, orders, pred.sensors, amp, pred.revolutions, pred.dofs,
                      pred.records[0].units, (pred.source,))
