"""Synthetic operating signals of known tones and orders (the closed forms of the tests)."""

from __future__ import annotations

import numpy as np

from emacorr.dofs import Dofs
from emacorr.timedata import TimeSet

FS = 25600.0


def tacho_signal(theta: np.ndarray, *, width_rad: float = 0.5, edge_rad: float = 0.01, volts: float = 5.0):
    """One pulse per revolution: high for shaft angle (mod 2 pi) in [0, width), smooth edges of about
    ``edge_rad``; the rising edge crosses the mid level exactly at angle 2 pi n."""
    psi = np.mod(theta + np.pi, 2 * np.pi) - np.pi  # in [-pi, pi)
    up = 0.5 * (1 + np.tanh(psi / edge_rad))
    down = 0.5 * (1 + np.tanh((psi - width_rad) / edge_rad))
    return volts * (up - down)


def constant_speed(rpm: float, duration_s: float, orders: dict, tones: dict, *, fs: float = FS, theta0: float = -1.0,
                   noise: float = 0.0, seed: int = 1, tacho: bool = False):
    """(TimeSet, theta) of two sensors: ``orders`` {k: (amp0, amp1, phase)} cos(k theta + phase),
    ``tones`` {f_hz: amp} at both sensors; optional tachometer channel."""
    t = np.arange(int(round(duration_s * fs))) / fs
    theta = theta0 + 2 * np.pi * rpm / 60 * t
    x = np.zeros((2, len(t)))
    for k, (a0, a1, ph) in orders.items():
        x[0] += a0 * np.cos(k * theta + ph)
        x[1] += a1 * np.cos(k * theta + ph)
    for f, a in tones.items():
        x += a * np.cos(2 * np.pi * f * t + 0.7)
    if noise:
        x += noise * np.random.default_rng(seed).standard_normal(x.shape)
    names, units, dofs = ["acc_end", "acc_top"], ["m/s^2", "m/s^2"], ["5:+X", "9:-Z"]
    if tacho:
        x = np.vstack([x, tacho_signal(theta)])
        names.append("tacho")
        units.append("V")
        dofs.append("0:S")
    return TimeSet(x, fs, tuple(names), tuple(units), dofs=Dofs.from_labels(dofs)), theta


def linear_runup(rpm0: float, rpm1: float, duration_s: float, *, fs: float = FS, theta0: float = -1.0,
                 noise: float = 0.0, seed: int = 2):
    """A linear run-up with a tachometer: order 28 of amplitude ``1 + rpm / 3000`` (sensor 0) and
    order 56 of 0.5 (sensor 0) / 0.25 (sensor 1); returns (TimeSet, theta(t), rpm(t), t)."""
    t = np.arange(int(round(duration_s * fs))) / fs
    f0, f1 = rpm0 / 60, rpm1 / 60
    alpha = (f1 - f0) / duration_s
    theta = theta0 + 2 * np.pi * (f0 * t + 0.5 * alpha * t**2)
    rpm = 60 * (f0 + alpha * t)
    x = np.zeros((2, len(t)))
    x[0] = (1 + rpm / 3000) * np.cos(28 * theta + 0.4) + 0.5 * np.cos(56 * theta - 1.0)
    x[1] = 0.25 * np.cos(56 * theta - 1.0)
    if noise:
        x += noise * np.random.default_rng(seed).standard_normal(x.shape)
    x = np.vstack([x, tacho_signal(theta)])
    ts = TimeSet(x, fs, ("acc_end", "acc_top", "tacho"), ("m/s^2", "m/s^2", "V"),
                 dofs=Dofs.from_labels(["5:+X", "9:-Z", "0:S"]))
    return ts, theta, rpm, t
