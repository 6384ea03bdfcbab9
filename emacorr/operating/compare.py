"""Measured against predicted order amplitudes: sensor matching, ratios, dB, peak speeds, sentences.

Sensors are matched by DOF label: a measured channel ``5:-Z`` is the predicted sensor at node 5
in Z; where the signs differ the measured signal is turned round (its complex order amplitude
negated; amplitudes are unchanged).  Channels without DOFs are matched by name.  Speeds: each
predicted speed is compared with the measured record nearest in speed, if that is within
``speed_tol_pct`` of it; predicted speeds with none are left out (listed in ``dropped_rpm``).

``ratio = predicted / measured``, ``dB = 20 log10(ratio)``; the paper's form (AIAA-92-3494:
"the predicted amplitude at the gear mesh frequency at 1500 rpm is only 3 % above the measured
value") is ``"at 1500 rpm predicted 3.0 % above measured"``.  Peak speeds: the speed of the
largest amplitude in each of measured and predicted, over the compared speeds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DimensionError, ParameterError
from .orders import OrderTrack

__all__ = ["Comparison", "compare_orders", "match_sensors", "sentence"]


def match_sensors(measured: OrderTrack, predicted: OrderTrack, *, measured_name: str = "measured",
                  predicted_name: str = "predicted") -> list[tuple[int, int, int]]:
    """(measured channel, predicted sensor, sign) per matched pair, in the predicted order.

    Raises :class:`DimensionError` naming both sides when nothing matches."""
    pairs = []
    used = set()
    md, pd = measured.dofs, predicted.dofs
    if md is not None and pd is not None:
        mk = md.keys()
        for j, key in enumerate(pd.keys()):
            if key in mk:
                i = mk.index(key)
                pairs.append((i, j, int(md.sign[i] * pd.sign[j])))
                used.add(i)
    names = [c.lower() for c in measured.channels]
    for j, s in enumerate(predicted.channels):
        if any(p[1] == j for p in pairs):
            continue
        if s.lower() in names and names.index(s.lower()) not in used:
            i = names.index(s.lower())
            if md is not None and pd is not None and md.keys()[i] != pd.keys()[j] and md.keys()[i][1] != 0:
                continue  # same name, another DOF: not the same sensor
            pairs.append((i, j, 1))
            used.add(i)
    if not pairs and md is not None and pd is not None:
        # no DOF label agrees: the same sensors under another FE mesh's node numbers (a study on
        # another element size) -- matched by name where the direction agrees, said in a warning
        mk, pk = md.keys(), pd.keys()
        for j, sname in enumerate(predicted.channels):
            if sname.lower() in names:
                i = names.index(sname.lower())
                if mk[i][1] == pk[j][1] and mk[i][1] != 0 and i not in used:
                    pairs.append((i, j, int(md.sign[i] * pd.sign[j])))
                    used.add(i)
        if pairs:
            import warnings

            from ..errors import EmacorrWarning

            warnings.warn(EmacorrWarning(
                f"{measured_name}: no DOF label matches a predicted sensor of {predicted_name}; matched "
                f"{len(pairs)} sensor(s) by name and direction ({', '.join(predicted.channels[j] for _, j, _ in pairs)}): "
                "the node numbers differ (the prediction is on another FE mesh?)"), stacklevel=3)
    if not pairs:
        ml = md.labels() if md is not None else ["no DOFs"]
        pl = pd.labels() if pd is not None else ["no DOFs"]
        same = sorted({c.lower() for c in measured.channels} & {c.lower() for c in predicted.channels})
        hint = (f"; the names {same} agree but the DOF labels do not: are the measured labels node numbers of "
                "another FE mesh?") if same and md is not None and pd is not None else ""
        raise DimensionError(
            f"{measured_name}: no channel matches a predicted sensor of {predicted_name} (by DOF label node:direction, "
            f"or by name): measured channels {list(measured.channels)} ({', '.join(ml)}), predicted sensors "
            f"{list(predicted.channels)} ({', '.join(pl)}){hint}")
    return sorted(pairs, key=lambda p: p[1])


def sentence(rpm: float, ratio: float) -> str:
    """``"at 1500 rpm predicted 3.0 % above measured"`` (or below)."""
    pct = (ratio - 1.0) * 100.0
    return f"at {rpm:.0f} rpm predicted {abs(pct):.1f} % {'above' if pct >= 0 else 'below'} measured"


@dataclass(frozen=True, eq=False)
class Comparison:
    """``measured[o, i, s]`` / ``predicted[o, i, s]`` 0-pk at ``speeds_rpm[i]`` (the predicted speeds
    compared), order ``orders[o]``, sensor ``sensors[s]`` (predicted names); ``measured_rpm[i]``
    the speed of the measured record used; ``sign[s]`` the direction factor applied to the measurement."""

    speeds_rpm: np.ndarray
    measured_rpm: np.ndarray
    orders: tuple[float, ...]
    sensors: tuple[str, ...]
    measured_channels: tuple[str, ...]
    sign: tuple[int, ...]
    measured: np.ndarray
    predicted: np.ndarray
    measured_complex: np.ndarray
    predicted_complex: np.ndarray
    dropped_rpm: tuple[float, ...] = ()
    unit: str = "m/s^2"
    #: measured record speeds that no compared speed used (outside the prediction's speeds)
    unused_measured_rpm: tuple[float, ...] = ()
    #: ``floor[o, i, s]``: the measured amplitude half an order above ``orders[o]`` (no periodic
    #: content of the shaft falls there: an estimate of the noise floor), or None
    floor: np.ndarray | None = None

    def near_floor(self, margin_db: float = 10.0) -> np.ndarray:
        """(n_orders, n_speeds, n_sensors) True where the measured amplitude is within ``margin_db``
        of the noise floor (its ratio says nothing about the prediction)."""
        if self.floor is None:
            return np.zeros(self.measured.shape, bool)
        return self.measured < self.floor * 10 ** (margin_db / 20.0)

    def peak_at_edge(self, which: str) -> np.ndarray:
        """(n_orders, n_sensors) True where the largest amplitude lies at the first or last compared
        speed: the peak may lie outside the compared range."""
        a = self.measured if which == "measured" else self.predicted
        i = np.argmax(a, axis=1)
        return (len(self.speeds_rpm) > 2) & ((i == 0) | (i == len(self.speeds_rpm) - 1))

    @property
    def ratio(self) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.predicted / self.measured

    @property
    def db(self) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return 20.0 * np.log10(self.ratio)

    def peak_rpm(self, which: str) -> np.ndarray:
        """(n_orders, n_sensors) speed of the largest measured / predicted amplitude."""
        a = self.measured if which == "measured" else self.predicted
        return self.speeds_rpm[np.argmax(a, axis=1)]

    @staticmethod
    def order_key(k: float) -> str:
        return f"{k:g}"

    def to_json(self) -> dict:
        """The ``--json`` object of ``emacorr compare`` (issue #14's layout), amplitudes 0-pk."""
        mp, pp = self.peak_rpm("measured"), self.peak_rpm("predicted")
        sens = {}
        for s, name in enumerate(self.sensors):
            sens[name] = {self.order_key(k): {
                "measured": self.measured[o, :, s].tolist(), "predicted": self.predicted[o, :, s].tolist(),
                "ratio": self.ratio[o, :, s].tolist(), "measured_peak_rpm": float(mp[o, s]),
                "predicted_peak_rpm": float(pp[o, s])} for o, k in enumerate(self.orders)}
        return {"speeds_rpm": self.speeds_rpm.tolist(), "sensors": sens}

    def rows(self) -> list[dict]:
        """One row per sensor, order and speed: amplitudes, ratio, dB, sentence, peak flags."""
        out = []
        mp, pp = self.peak_rpm("measured"), self.peak_rpm("predicted")
        for s, name in enumerate(self.sensors):
            for o, k in enumerate(self.orders):
                for i, r in enumerate(self.speeds_rpm):
                    q = float(self.ratio[o, i, s])
                    out.append({"sensor": name, "order": self.order_key(k), "speed_rpm": float(r),
                                "measured_rpm": float(self.measured_rpm[i]),
                                "frequency_hz": float(k * r / 60.0),
                                "measured_0pk": float(self.measured[o, i, s]),
                                "predicted_0pk": float(self.predicted[o, i, s]), "ratio": q,
                                "db": float(20 * np.log10(q)) if q > 0 and np.isfinite(q) else float("nan"),
                                "peak": ("measured " if r == mp[o, s] else "") + ("predicted" if r == pp[o, s] else ""),
                                "sentence": sentence(r, q) if np.isfinite(q) else ""})
        return out

    def peak_lines(self) -> list[str]:
        """Per sensor and order: the peak speeds and the paper's sentence at each."""
        lines = []
        mp, pp = self.peak_rpm("measured"), self.peak_rpm("predicted")
        for s, name in enumerate(self.sensors):
            for o, k in enumerate(self.orders):
                im = int(np.argmax(self.measured[o, :, s]))
                ip = int(np.argmax(self.predicted[o, :, s]))
                txt = (f"{name} order {k:g}: measured peak {mp[o, s]:.0f} rpm ({self.measured[o, im, s]:.4g} {self.unit}), "
                       f"predicted peak {pp[o, s]:.0f} rpm ({self.predicted[o, ip, s]:.4g} {self.unit}); "
                       f"{sentence(mp[o, s], self.ratio[o, im, s])}")
                if ip != im:
                    txt += f"; {sentence(pp[o, s], self.ratio[o, ip, s])}"
                edges = [w for w in ("measured", "predicted") if self.peak_at_edge(w)[o, s]]
                if edges:
                    txt += (f" ({' and '.join(edges)} peak at the edge of the compared speeds "
                            f"{self.speeds_rpm[0]:.0f}-{self.speeds_rpm[-1]:.0f} rpm: the true peak may lie outside)")
                if self.near_floor()[o, im, s]:
                    txt += " (measured at the noise floor)"
                lines.append(txt)
        return lines


def compare_orders(measured: OrderTrack, predicted: OrderTrack, *, speed_tol_pct: float = 2.0,
                   measured_name: str = "measured", predicted_name: str = "predicted",
                   floor: OrderTrack | None = None) -> Comparison:
    """Compare order tracks (module docstring).  The orders must be the same in both; ``floor``,
    the measurement tracked half an order above each order, gives the noise floor."""
    if tuple(measured.orders) != tuple(predicted.orders):
        raise ParameterError(f"orders differ: measured {measured.orders}, predicted {predicted.orders}")
    if not (np.isfinite(speed_tol_pct) and speed_tol_pct > 0):
        raise ParameterError(f"--speed-tol-pct: expected > 0, found {speed_tol_pct}")
    pairs = match_sensors(measured, predicted, measured_name=measured_name, predicted_name=predicted_name)
    ms = np.asarray(measured.speeds_rpm, float)
    keep, near, dropped = [], [], []
    for i, r in enumerate(predicted.speeds_rpm):
        j = int(np.argmin(np.abs(ms - r)))
        if abs(ms[j] - r) <= speed_tol_pct / 100.0 * r:
            keep.append(i)
            near.append(j)
        else:
            dropped.append(float(r))
    if not keep:
        raise ParameterError(
            f"{measured_name}: no measured record within {speed_tol_pct:g} % of a predicted speed (measured "
            f"{ms.min():.0f}-{ms.max():.0f} rpm, predicted {predicted.speeds_rpm.min():.0f}-"
            f"{predicted.speeds_rpm.max():.0f} rpm); see --speed-tol-pct")
    mi = [p[0] for p in pairs]
    pj = [p[1] for p in pairs]
    units = measured.units or ("",) * len(measured.channels)
    bad = [f"{measured.channels[i]} ({units[i]})" for i in mi if units[i] and units[i] != "m/s^2"]
    if bad:
        raise DimensionError(f"{measured_name}: channels {', '.join(bad)} are not accelerations in m/s^2; the "
                             "prediction is casing acceleration")
    sign = np.array([p[2] for p in pairs])
    mc = measured.amplitude[:, near][:, :, mi] * sign[None, None, :]
    pc = predicted.amplitude[:, keep][:, :, pj]
    fl = None if floor is None else np.abs(floor.amplitude[:, near][:, :, mi])
    unused = tuple(float(r) for j, r in enumerate(ms) if j not in set(near))
    return Comparison(np.asarray(predicted.speeds_rpm, float)[keep], ms[near], tuple(predicted.orders),
                      tuple(predicted.channels[j] for j in pj), tuple(measured.channels[i] for i in mi),
                      tuple(int(x) for x in sign), np.abs(mc), np.abs(pc), mc, pc, tuple(dropped),
                      unused_measured_rpm=unused, floor=fl)

