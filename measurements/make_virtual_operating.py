"""Build the bundled VIRTUAL operating measurement of the as-built housing (synthetic, labelled so).

The paper's running tests (three casing accelerometers, x, y, z, at a series of speeds) are not
public.  This script makes a stand-in: the gear-rotor-casing simulator (``emacorr.sim``, the
NASA rig of ``emacorr/data/rig_nasa.toml``) run on the AS-BUILT housing of the virtual modal
test (``make_virtual_test.as_built_config()``: thinner top plate, thicker side walls, two
fittings, another mesh), its casing modes solved in the simulator's automatic band, at
500-6000 rpm in 500 rpm steps, 4 recorded revolutions per speed -- then "acquired" as a
data-acquisition system would:

* the simulated steady response (periodic in the shaft angle) is re-sampled at **25.6 kHz**
  along a shaft angle with a **speed fluctuation**: the mean speed off the set point by a seeded
  0-0.3 % and a 0.25 % (0-pk) sinusoidal ripple at 1.3-2.1 Hz (the response follows the angle
  quasi-statically: the ripple's effect on the resonances is not modelled);
* an anti-alias low-pass: lines above 10 kHz are dropped (a DAQ's filter at 0.39 fs);
* **sensor noise**: white Gaussian, RMS 1 % of each channel's RMS plus a 0.01 m/s^2 floor;
* a **tachometer** channel: one 5 V pulse per revolution (10 % duty, tanh edges of 0.1 ms 10-90 %,
  about 3 samples, as the anti-alias filter leaves them), its rising edge at shaft angle 2 pi n,
  with 0.02 V noise.  (A step the sampling does not resolve would time each pulse only to
  +-half a sample: at 5500 rpm that costs order 84 about 4 % of its amplitude.)

Output ``measurements/data/operating_asbuilt.h5`` (HDF5 run layout, docs/operating.md: one group
per set speed, float32, channels ``acc_end`` ``acc_side`` ``acc_top`` (m/s^2, DOF labels of the
nominal model's sensors) and ``tacho`` (V); attribute ``set_speed_rpm``, NOT ``speed_rpm``: the
speed comes from the tachometer), and ``operating_asbuilt_info.json`` (seed, parameters, the
true mean speeds and the as-built mesh-order amplitudes before noise, file size).

Run: ``.venv/bin/python measurements/make_virtual_operating.py [--out DIR]`` (a few minutes: an FE
solve and a 12-speed sweep).  Seeded (19920706).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SEED = 19920706
SPEEDS = "500:6000:500"
REVOLUTIONS = 4
FS_HZ = 25600.0
F_CUT_HZ = 10000.0
MIN_REVS, MIN_S = 16, 0.5
RIPPLE = 0.0025
NOISE_REL, NOISE_FLOOR = 0.01, 0.01
FILE = "operating_asbuilt.h5"
MESH_HARMONICS = (1, 2, 3)

log = logging.getLogger("make_virtual_operating")


def acquire(rec: np.ndarray, revs: int, rpm: float, rng, *, fs: float = FS_HZ):
    """Sample the periodic record ``rec`` (n_s, R * spr; R = ``revs`` revolutions) along a
    fluctuating shaft angle at ``fs``; returns (signals, tacho, theta, mean rpm)."""
    from scipy.interpolate import CubicSpline

    n = rec.shape[-1]
    # band limit: orders above F_CUT at the highest instantaneous speed are dropped
    X = np.fft.rfft(rec, axis=-1)
    order = np.arange(X.shape[-1]) / revs
    X[:, order * rpm * (1 + 2 * RIPPLE) / 60 > F_CUT_HZ] = 0.0
    up = 8
    fine = np.fft.irfft(X, n=n * up, axis=-1) * up  # exact interpolation of the periodic, band-limited record
    ang_f = 2 * np.pi * revs * np.arange(n * up + 1) / (n * up)
    spline = CubicSpline(ang_f, np.concatenate([fine, fine[:, :1]], axis=1), axis=-1, bc_type="periodic")
    offset = rng.uniform(0.0, 0.003)
    f_rip = rng.uniform(1.3, 2.1)
    ph = rng.uniform(0, 2 * np.pi)
    rpm_mean = rpm * (1 + offset)
    w = 2 * np.pi * rpm_mean / 60
    dur = max(MIN_REVS * 60 / rpm, MIN_S)
    t = np.arange(int(round(dur * fs))) / fs
    theta0 = -rng.uniform(0.3, 1.0)
    theta = theta0 + w * t + RIPPLE * w / (2 * np.pi * f_rip) * (np.sin(2 * np.pi * f_rip * t + ph) - np.sin(ph))
    x = spline(np.mod(theta, 2 * np.pi * revs))
    rms = np.sqrt(np.mean(x**2, axis=1, keepdims=True))
    x = x + (NOISE_REL * rms + NOISE_FLOOR) * rng.standard_normal(x.shape)
    psi = np.mod(theta + np.pi, 2 * np.pi) - np.pi
    edge = w * 50e-6  # edges of about 0.1 ms (10-90 %): smoothed as by the DAQ's anti-alias filter
    tacho = 2.5 * (np.tanh(psi / edge) - np.tanh((psi - 0.2 * np.pi) / edge)) + 0.02 * rng.standard_normal(len(t))
    return x, tacho, theta, t


def make(out_dir: Path, *, seed: int = SEED) -> dict:
    sys.path.insert(0, str(HERE))
    from make_virtual_test import as_built_config

    from emacorr.dofs import Dofs
    from emacorr.fe import build_housing, load_config
    from emacorr.operating.files import write_run_hdf5
    from emacorr.sim import assemble, build_rig, load_rig, parse_speeds, reduce, sweep
    from emacorr.sim.spectra import order_amplitude
    from emacorr.timedata import TimeSet

    spec = load_rig()
    speeds = parse_speeds(SPEEDS)
    log.info("as-built casing: FE solve and assembly")
    cfg = build_rig(spec, housing=as_built_config(), speeds_rpm=speeds)
    msys = reduce(assemble(cfg), spec.rotor_mode_cutoff_hz)
    log.info("sweep: %d speeds x %d revolutions", len(speeds), REVOLUTIONS)
    res = sweep(msys, speeds, replace(spec.run, record_revolutions=REVOLUTIONS), workers=2)
    nominal = build_housing(load_config())  # the sensors' DOF labels in the nominal model's numbering
    sensors = [s["name"] for s in spec.raw["casing"]["sensors"]]
    dirs = [s["direction"] for s in spec.raw["casing"]["sensors"]]
    labels = [f"{nominal.sensors[n]}:+{d}" for n, d in zip(sensors, dirs)] + ["0:S"]
    rng = np.random.default_rng(seed)
    records, truth = [], []
    z = float(res.mesh_orders[0])
    for g in res.groups:
        for b, rpm in enumerate(g.speeds_rpm):
            rec = g.sensor_acc_m_s2[b]
            x, tacho, theta, t = acquire(rec, g.record_revolutions, float(rpm), rng)
            ts = TimeSet(np.vstack([x, tacho[None]]), FS_HZ, (*g.sensor_names, "tacho"),
                         ("m/s^2",) * len(g.sensor_names) + ("V",), dofs=Dofs.from_labels(labels))
            records.append((ts, None, {"set_speed_rpm": float(rpm)}))
            n0, n1 = np.ceil(theta[0] / (2 * np.pi)), np.floor(theta[-1] / (2 * np.pi))
            ta, tb = np.interp(2 * np.pi * np.array([n0, n1]), theta, t)
            truth.append({"set_speed_rpm": float(rpm), "mean_speed_rpm": float(60 * (n1 - n0) / (tb - ta)),
                          "mesh_order_0pk_m_s2": {f"{k * z:g}": dict(zip(g.sensor_names, order_amplitude(
                              rec, g.record_revolutions, k * z).tolist())) for k in MESH_HARMONICS}})
    out_dir.mkdir(parents=True, exist_ok=True)
    p = out_dir / FILE
    attrs = {"synthetic": 1, "description": "SYNTHETIC virtual operating measurement of the as-built housing "
             "(emacorr simulator + simulated acquisition), not a real test; measurements/make_virtual_operating.py",
             "seed": seed, "speeds_rpm": SPEEDS}
    write_run_hdf5(p, records, attrs=attrs, dtype=np.float32)
    os.chmod(p, 0o644)
    info = {"file": FILE, "synthetic": True, "script": "measurements/make_virtual_operating.py", "seed": seed,
            "housing": "as-built (make_virtual_test.as_built_config)", "simulated_revolutions": REVOLUTIONS,
            "sample_rate_hz": FS_HZ, "anti_alias_cut_hz": F_CUT_HZ, "speed_ripple_0pk": RIPPLE,
            "noise": {"relative_rms": NOISE_REL, "floor_m_s2": NOISE_FLOOR}, "tacho": "1 pulse/rev, 5 V",
            "channels": [*sensors, "tacho"], "dofs": labels, "casing_modes": int(cfg.casing.n_modes),
            "casing_band_hz": float(np.max(cfg.casing.frequency_hz)),
            "records": truth, "size_bytes": p.stat().st_size}
    (out_dir / "operating_asbuilt_info.json").write_text(json.dumps(info, indent=1) + "\n")
    return info


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "data", help="output directory (default measurements/data)")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    info = make(args.out)
    print(json.dumps({k: v for k, v in info.items() if k != "records"}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
