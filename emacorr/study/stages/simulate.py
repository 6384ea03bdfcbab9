"""Stage ``simulate``: gear-rotor-casing transient over the study's speeds with the reduced casing modes.

Library calls as ``emacorr simulate --casing-modes``: :func:`emacorr.sim.config.load_rig` /
``build_rig`` (the casing from the ``select`` entry's modes on the study's own housing),
:func:`emacorr.sim.model.assemble` / ``reduce``, :func:`emacorr.sim.sweep.sweep`; the outputs of
``emacorr simulate --out`` (``summary.csv``, ``mesh_orders.csv``, ``spectra.npz``, the
speed-frequency maps ``waterfall_<sensor>.png``, ``mesh_orders.png``, ``orbits.png``,
``dynamic_factor.png``; :mod:`emacorr.cli._sim_outputs`) plus ``simulation.npz`` and
``time_histories.h5`` (the records, as ``--time-histories``: what the ``operating`` stage compares).  At zero
load torque the dynamic factor is undefined: null in the summary, "-" in the report.
"""

from __future__ import annotations

from ..schema import Option, StudyError
from ..stage import Stage
from ._common import figures_of, study_error

SIMULATE = (
    Option("rig", "path", None, "", "simulator TOML (default: the bundled NASA rig, emacorr/data/rig_nasa.toml)"),
    Option("speeds_rpm", "speeds", None, "rpm", "input speeds: \"start:stop:step\" (stop included), \"a,b,c\" or a "
           "list (default: the rig's run.speeds_rpm)"),
    Option("revolutions", "int", None, "", "recorded revolutions per speed (default: the rig's "
           "run.record_revolutions)", lo=1),
    Option("workers", "int", None, "", "parallel processes (default: the rig's run.workers)", lo=1),
    Option("dask", "str", None, "", "address of a dask.distributed scheduler to run the speed groups on"),
)


def _spec(study):
    from ...sim.config import load_rig

    with study_error(study.where("simulate", "rig")):
        return load_rig(study.options["simulate"]["rig"])


def _speeds(study, spec):
    import numpy as np

    s = study.options["simulate"]["speeds_rpm"]
    return spec.speeds_rpm if s is None else np.asarray(s, float)


def _input_mesh_orders(spec) -> list[int]:
    """Teeth of the gears on the input shaft (mesh orders of the input speed) from the raw configuration."""
    from ...sim.gear import GearPairSpec

    inp = spec.raw.get("drive", {}).get("input_shaft")
    out = []
    for m in spec.raw.get("meshes", []):
        g = GearPairSpec()
        gear = m.get("gear", {})
        if m.get("driver") == inp:
            out.append(int(gear.get("teeth_driver", g.teeth_driver)))
        elif m.get("driven") == inp:
            out.append(int(gear.get("teeth_driven", g.teeth_driven)))
    return out


def check(study) -> None:
    spec = _spec(study)
    rpm = _speeds(study, spec)
    top = study.probe.get("fe_band_hz", (0.0, 3000.0))[1]
    for z in _input_mesh_orders(spec):
        f = float(rpm.max()) / 60.0 * z
        if f > top:
            key = "speeds_rpm" if study.options["simulate"]["speeds_rpm"] is not None else "rig"
            raise StudyError(f"{study.where('simulate', key)}: expected speeds whose mesh frequency ({z} x rpm / 60) "
                             f"stays inside the FE band (fe.band_hz up to {top:g} Hz: the casing has no modes "
                             f"above it), found {rpm.max():g} rpm -> {f:g} Hz; highest speed allowed "
                             f"{60.0 * top / z:g} rpm")


def run(ctx) -> dict:
    import time
    from dataclasses import replace

    import numpy as np

    from ...cli._simulate import _write_outputs, sweep_summary
    from ...sim.config import build_rig
    from ...sim.model import assemble, reduce
    from ...sim.sweep import sweep
    from ..store import load_modes, save_arrays
    from .fe import housing_config

    t0 = time.perf_counter()
    study = ctx.study
    o = ctx.options("simulate")
    spec = _spec(study)
    speeds = _speeds(study, spec)
    opts = spec.run if o["revolutions"] is None else replace(spec.run, record_revolutions=o["revolutions"])
    workers = spec.workers if o["workers"] is None else o["workers"]
    modes = load_modes(ctx.entry("select").path("reduced.npz"))
    with study_error(study.where("simulate", "rig")):
        cfg = build_rig(spec, casing_modes=modes, housing=housing_config(study))
        msys = reduce(assemble(cfg), spec.rotor_mode_cutoff_hz)
    res = sweep(msys, speeds, opts, workers=workers, dask_address=o["dask"])
    _write_outputs(ctx.out, res, msys)
    from ...operating.predicted import TIME_FILE, write_sweep_time

    write_sweep_time(ctx.out / TIME_FILE, res, cfg.casing.sensor_dofs)  # the predicted side of [operating]
    amp = res.mesh_amplitude(1)
    save_arrays(ctx.out / "simulation.npz", {"speeds_rpm": res.speeds_rpm, "mesh_amplitude": amp,
                                             "sensors": np.array(res.sensor_names),
                                             "dynamic_factor": res.dynamic_factor(),
                                             "mesh_orders": np.asarray(res.mesh_orders)})
    summary = sweep_summary(res, msys, time.perf_counter() - t0)
    summary["n_casing_modes"] = len(modes)
    return summary


def report(entry, study, entries) -> list:
    import numpy as np
    import pandas as pd

    from ...report.html import Section, Table

    s = entry.summary
    rpm = np.asarray(s["speeds_rpm"])
    df = pd.DataFrame({"Speed (rpm)": rpm, "Mesh (Hz)": np.asarray(s["mesh_frequency_hz"])})
    for name in s["sensors"]:
        df[f"{name} (m/s² 0-pk)"] = [f"{x:.4g}" for x in s["mesh_amplitude"][name]]
    df["Dynamic factor"] = ["-" if x is None else f"{x:.3f}" for x in s["dynamic_factor"]]  # None: zero load
    peaks = []
    for name in s["sensors"]:
        a = np.asarray(s["mesh_amplitude"][name])
        k = int(np.argmax(a))
        peaks.append(f"{name}: {a[k]:.3g} m/s² at {rpm[k]:g} rpm (mesh {s['mesh_frequency_hz'][k]:.0f} Hz)")
    facts = [("speeds", f"{len(rpm)}: {rpm.min():g}-{rpm.max():g} rpm"),
             ("casing modes", str(s.get("n_casing_modes", ""))),
             ("periodic", f"{sum(s['periodic'])} of {len(s['periodic'])} speeds reached a periodic response"),
             ("gear", f"contact ratio {s['gear']['contact_ratio']:.3f}, mean mesh stiffness "
                      f"{s['gear']['mean_mesh_stiffness_n_per_m']:.4g} N/m"),
             ("largest mesh-frequency response", "; ".join(peaks))]
    caps = {"mesh_orders.png": "Casing acceleration at 1, 2 and 3 x the mesh frequency against speed, per sensor",
            "dynamic_factor.png": "Dynamic factor and dynamic transmission error",
            "orbits.png": "Gear-centre orbits (µm), one revolution per speed"}
    figs = figures_of(entry, ["mesh_orders.png"], captions=caps, group="mesh_amplitude")
    falls = sorted(n for n in entry.files() if n.startswith("waterfall_") and n.endswith(".png"))
    figs += figures_of(entry, falls, captions={n: f"Speed against frequency, {n[10:-4]}: level in dB re 1 µm/s², "
                                               f"mesh orders dashed, casing modes dotted" for n in falls},
                       group="waterfall")
    figs += figures_of(entry, ["dynamic_factor.png"], captions=caps, group="dynamic_factor")
    figs += figures_of(entry, ["orbits.png"], captions=caps, group="orbits")
    return [Section("simulation", "Simulation", facts=tuple(facts),
                    tables=(Table("Mesh-frequency response", df, id="simulation"),), figures=tuple(figs))]


def _inputs(study) -> list:
    from ...sim.config import default_rig_path

    return [] if study.options["simulate"]["rig"] else [default_rig_path()]


STAGE = Stage(name="simulate", title="Gear-rotor-casing simulation", sections={"simulate": SIMULATE},
              depends=("fe", "select"), run=run, check=check, inputs=_inputs, report=report)
