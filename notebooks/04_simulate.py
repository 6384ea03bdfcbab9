# ---
# jupyter:
#   jupytext:
#     cell_metadata_filter: -all
#     formats: ipynb,py:percent
#     notebook_metadata_filter: -jupytext.text_representation.jupytext_version
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 4. Gear noise: the gear pair, the speed sweep and the resonances
#
# The last step of the paper's chain: the NASA gear-noise rig (two 28-tooth spur gears on two
# shafts in four rolling bearings, 71.8 N m) is simulated in the time domain with the housing
# represented by its reduced casing mode set (notebook 3), and the casing accelerations at the
# three accelerometers are computed over the speed range. The paper found mesh-frequency
# peaks at about 1500 and 5500 rpm, where 28 x rpm / 60 crosses housing modes.
#
# The housing test behind the reduced set is **synthetic** (notebook 2).

# %%
# %matplotlib inline
import warnings
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from emacorr.sim.config import build_rig, load_rig
from emacorr.sim.gear import build_mesh_table, mesh_frequency_hz, mesh_geometry, static_transmission_error

ROOT = next(p for p in (Path.cwd(), *Path.cwd().parents) if (p / "measurements" / "data").is_dir())
DATA = ROOT / "measurements" / "data"

rig = load_rig()  # emacorr/data/rig_nasa.toml: the NASA rig in the bundled FE housing
print(rig.name, "| speeds in the file:", rig.speeds_rpm.min(), "-", rig.speeds_rpm.max(), "rpm")

# %% [markdown]
# ## The gear pair
#
# Table 1 of the paper: 28/28 teeth, module 3.175 mm, 20 deg pressure angle, 6.35 mm face,
# tip relief 23/25 um from 24 deg roll angle. The involute geometry follows from those; the
# values in brackets are the ones derived independently in `tests/reference/FACTS.md`.

# %%
from emacorr.sim.gear import GearPairSpec

gear = GearPairSpec(**rig.raw["meshes"][0].get("gear", {}))  # the rig file's [meshes.gear] over the Table 1 defaults
g = mesh_geometry(gear)
pd.DataFrame([
    ("pitch radius (mm)", 1e3 * g.pitch_radius_driver_m, 44.450),
    ("base radius (mm)", 1e3 * g.base_radius_driver_m, 41.769),
    ("tip radius (mm)", 1e3 * g.tip_radius_driver_m, 47.625),
    ("centre distance (mm)", 1e3 * g.center_distance_m, 88.900),
    ("base pitch (mm)", 1e3 * g.base_pitch_m, 9.373),
    ("path of contact (mm)", 1e3 * g.path_of_contact_m, 15.353),
    ("contact ratio", g.contact_ratio, 1.638),
    ("roll angle, start of active profile (deg)", g.roll_start_active_deg, 10.32),
    ("roll angle, highest single contact (deg)", g.roll_highest_single_deg, 23.18),
    ("roll angle, tip (deg)", g.roll_tip_deg, 31.38),
], columns=["quantity", "emacorr", "FACTS.md"]).round(3)

# %% [markdown]
# ## Mesh stiffness and static transmission error
#
# The tooth-pair stiffness along the path of contact (ISO 6336 here, the rig's default)
# summed over the pairs in contact: double contact near the start and end of each mesh
# cycle, single contact in the middle. Under load the teeth deflect: the static transmission
# error (STE) is the deflection along the line of action that carries the load. Without
# relief it jumps at every change of contact; the tip relief, sized for the nominal torque,
# smooths it. At a quarter of the torque the relief is too much and the STE gets worse: a
# relief is right for one load only.

# %%
from emacorr.report.gear_plots import plot_mesh_stiffness, plot_static_te

no_relief = replace(gear, tip_relief_driver_m=0.0, tip_relief_driven_m=0.0)
torque = float(rig.raw["drive"]["load_torque_nm"])
fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4), layout="constrained")
plot_mesh_stiffness(build_mesh_table(gear), ax=a1)
rows = []
for spec, name in ((no_relief, "no relief"), (gear, "23/25 um relief")):
    for t in (torque, 0.25 * torque):
        ste = static_transmission_error(spec, t)
        if t == torque:
            plot_static_te(ste, ax=a2, label=f"{name}, {t:.1f} N m")
        rows.append({"gear": name, "torque (N m)": round(t, 2), "STE p-p (um)": round(1e6 * ste.peak_to_peak_m, 2),
                     "mesh harmonic 0-pk (um)": round(1e6 * ste.harmonic_amplitudes_m[0], 2)})
plt.show()
pd.DataFrame(rows)

# %% [markdown]
# ## The casing: the reduced mode set
#
# The chain of notebooks 2 and 3 in one cell: identify the test modes, solve the FE housing,
# correlate, keep the FE modes paired within 5 % (the paper's rule; the fit at order 90 as the
# bundled study file). The simulator couples
# them to the shafts at the bearing bores, adds the static residual flexibility of the FE
# modes left out, and reads the casing acceleration at the three accelerometer positions.

# %%
import emacorr.io
from emacorr.correlate import correlate
from emacorr.ema import fit
from emacorr.fe import build_housing, load_config, solve_band
from emacorr.select import choose_modes
from emacorr.sim import assemble, reduce

test = emacorr.io.read_many([DATA / "housing_test_frf.uff", DATA / "housing_test_geometry.uff"])
model = build_housing(load_config())
fe_modes = solve_band(model, 0.0, 3000.0)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # the order-90 note and the base-plate modes no sensor sees (notebook 2)
    corr = correlate(fit(test.frf, band_hz=(400.0, 3000.0), max_order=90).normal_modes, fe_modes,
                     test_geometry=test.geometry, fe_geometry=model.geometry)
reduced = choose_modes(fe_modes, corr, freq_tol_pct=5.0, min_mac=0.6).modes
gearbox = build_rig(rig, casing_modes=reduced)
system = reduce(assemble(gearbox), rig.rotor_mode_cutoff_hz)
print(f"{len(reduced)} casing modes:", np.round(reduced.frequency_hz, 0))
print(f"reduced system: {system.M.shape[0]} coordinates (rotor modes up to {rig.rotor_mode_cutoff_hz:g} Hz, casing "
      f"modes, static residual coordinates)")

# %% [markdown]
# ## The speed sweep
#
# 500-6000 rpm in 500 rpm steps, as the bundled study (`measurements/nasa_rig_study.toml`):
# at each constant speed the model runs in until the response is periodic, then 4 revolutions
# are recorded. The speeds are split over two worker processes.

# %%
from emacorr.sim import sweep

speeds = np.arange(500.0, 6001.0, 500.0)
result = sweep(system, speeds, replace(rig.run, record_revolutions=4), workers=2)
amp = result.mesh_amplitude(1)
mesh_hz = mesh_frequency_hz(gear.teeth_driver, result.speeds_rpm)
print(f"{result.speed_steps_total} integration steps in {result.elapsed_s:.1f} s")
table = pd.DataFrame(amp, columns=[f"{s} (m/s^2)" for s in result.sensor_names])
table.insert(0, "mesh (Hz)", mesh_hz.round(1))
table.insert(0, "speed (rpm)", result.speeds_rpm)
table["dynamic factor"] = result.dynamic_factor()[:, 0]
table.round(3)

# %%
from emacorr.report.sim_plots import plot_mesh_amplitude

fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
plot_mesh_amplitude(result.speeds_rpm, amp, result.sensor_names, ax=ax,
                    title="casing acceleration at the mesh frequency (0-pk)")
plt.show()

# %% [markdown]
# ## The waterfall
#
# One spectrum per speed, drawn at its speed, with the mesh-order lines (28x, 56x, 84x).
# Where a line crosses a casing mode the response grows.

# %%
from emacorr.report.sim_plots import plot_waterfall

spectra = result.spectra()
fig, axes = plt.subplots(1, 2, figsize=(14, 6), layout="constrained")
for ax, name in zip(axes, ("acc_top", "acc_end")):
    plot_waterfall(result.speeds_rpm, spectra, result.mesh_orders, sensor=result.sensor_names.index(name),
                   f_max_hz=9000.0, ax=ax, title=f"waterfall, {name}")
    for f in reduced.frequency_hz:
        ax.axvline(f, color="0.85", lw=0.6, zorder=0)
plt.show()

# %% [markdown]
# ## The resonances near 1500 and 5500 rpm
#
# The speed at which the mesh frequency meets a casing mode is 60 f / 28. The largest
# mesh-frequency responses of the sweep, and the casing modes they sit next to:

# %%
for name in ("acc_top", "acc_end"):
    s = result.sensor_names.index(name)
    k = int(np.argmax(amp[:, s]))
    near = int(np.argmin(np.abs(reduced.frequency_hz - mesh_hz[k])))
    f_mode = reduced.frequency_hz[near]
    print(f"{name}: largest mesh-frequency line {amp[k, s]:.2f} m/s^2 at {result.speeds_rpm[k]:.0f} rpm "
          f"(mesh {mesh_hz[k]:.0f} Hz); nearest casing mode {f_mode:.0f} Hz, crossed at {60 * f_mode / 28:.0f} rpm")

fig, axes = plt.subplots(1, 2, figsize=(13, 4), layout="constrained")
for ax, rpm in zip(axes, (1500.0, 5500.0)):
    f, a = spectra[int(np.flatnonzero(result.speeds_rpm == rpm)[0])]
    for s, name in enumerate(result.sensor_names):
        ax.semilogy(f, a[s], lw=0.8, label=name)
    for k in (1, 2, 3):
        ax.axvline(k * mesh_frequency_hz(28, rpm), color="k", ls=":", lw=0.7)
    ax.set_xlim(0, 3.5 * mesh_frequency_hz(28, rpm))
    ax.set_ylim(1e-4, None)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("acceleration 0-pk (m/s^2)")
    ax.set_title(f"casing spectra at {rpm:.0f} rpm (dotted: 1st-3rd mesh harmonics)")
    ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# ## Against operating data
#
# The paper compared its predicted spectra with accelerometer measurements during operation.
# Those are not public; `measurements/data/operating_asbuilt.h5` is a **synthetic** operating
# measurement instead: the simulator run on the as-built housing's modes (the housing of the
# virtual modal test), sampled at 25.6 kHz with sensor noise, a small speed ripple and a
# tachometer (recipe in `measurements/README.md`). So the comparison below shows what the
# nominal model's errors (notebook 2) do to the predicted noise. The measured records are
# order-tracked with the tachometer (resampled to the shaft angle), the prediction is this
# notebook's sweep, and sensors are matched by their DOF labels.

# %%
import tempfile

from emacorr.operating import order_track, read_run
from emacorr.operating.compare import compare_orders
from emacorr.operating.plots import plot_order_comparison
from emacorr.operating.predicted import predicted_orders, read_predicted, write_sweep_time

measured = read_run(DATA / "operating_asbuilt.h5")  # speed of each record from its tachometer channel
print(measured)
orders = (28.0, 56.0)  # the 1st and 2nd mesh orders
prediction = Path(tempfile.mkdtemp(prefix="emacorr-nb04-")) / "time_histories.h5"
write_sweep_time(prediction, result, gearbox.casing.sensor_dofs)  # as `emacorr simulate --time-histories`
comparison = compare_orders(order_track(measured, orders), predicted_orders(read_predicted(prediction), orders))
for line in comparison.peak_lines():
    print(line)
fig, axes = plt.subplots(1, 3, figsize=(15, 4), layout="constrained")
for ax, name in zip(axes, comparison.sensors):
    plot_order_comparison(comparison, comparison.sensors.index(name), 0, ax=ax)
    ax.set_yscale("log")
plt.show()

# %% [markdown]
# The sweep's 500 rpm grid samples each resonance somewhere on its flank, so the amplitudes
# above are not the peak values (`emacorr simulate --refine-peaks` converges them), and the
# response at the mesh lines rests on the estimated mesh friction (mu = 0.05) and damping:
# docs/sim.md shows how much they matter. Against the (synthetic) operating data the nominal
# model puts the top plate's first resonance where the nominal FE model has its first mode, about
# 4 % above the as-built one: the measured peak is elsewhere, which is why notebook 2 updates
# the FE model before the simulation is trusted.
